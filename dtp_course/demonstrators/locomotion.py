"""Linear ARS demonstrators for Hopper, HalfCheetah and Walker2d (MuJoCo, v5).

``train(robot)`` runs ARS (:mod:`.ars`) with the robot's settings and writes
the whole run, every iteration's starting policy included, to
``data/demonstrators/<robot>-ars.npz`` (tens of kB, committed) plus a JSON
summary. From that file:

* the **expert** is the evaluated checkpoint with the best return;
* the **medium** policy is the first evaluated checkpoint whose return
  reaches ``MEDIUM_FRACTION`` of the expert's, as D4RL's medium policies are
  early stops of the expert's training run;
* the **medium-replay** data are the training rollouts of every iteration
  before the medium checkpoint, replayed exactly (:func:`.ars.replay_rollouts`).

Python only (``train(robot)``, seeded, one core): ``dtp-course demonstrators train`` now trains the SAC
demonstrators (:mod:`.sac_robots`) that are to replace these.
"""

import json
from dataclasses import asdict, dataclass, replace

import numpy as np

from ..config import REPO_ROOT
from ..errors import UnknownDatasetError
from .ars import ARSConfig, ARSRun, _make_env, episode_returns, train_ars

MEDIUM_FRACTION = 0.4   # medium return / expert return (D4RL: roughly one third to one half)
CARD_EPISODES = 20      # episodes behind the returns on the card


@dataclass(frozen=True)
class Robot:
    env_id: str
    config: ARSConfig
    seed: int
    expert_target: float  # the bar for the expert's mean return


# Step sizes and noise follow Mania et al. (2018), Table 9 (V2-t); budgets fit one core here.
ROBOTS = {
    "hopper": Robot("Hopper-v5", ARSConfig(n_directions=8, top_directions=4, step_size=0.01, noise=0.025,
                                           alive_bonus=1.0, total_steps=5_000_000, eval_every=5), 0, 3000),
    "halfcheetah": Robot("HalfCheetah-v5", ARSConfig(n_directions=32, top_directions=4, step_size=0.02, noise=0.03,
                                                     total_steps=6_000_000, eval_every=2), 0, 6000),
    "walker2d": Robot("Walker2d-v5", ARSConfig(n_directions=16, top_directions=8, step_size=0.02, noise=0.025,
                                               alive_bonus=1.0, total_steps=8_000_000, eval_every=4), 0, 4000),
}


def _robot(name):
    if name not in ROBOTS:
        raise UnknownDatasetError(f"unknown robot {name!r}; choose from {sorted(ROBOTS)}")
    return ROBOTS[name]


def run_path(name):
    return REPO_ROOT / "data" / "demonstrators" / f"{name}-ars.npz"


def train(name, total_steps=None, seed=None, progress=True):
    """Train robot ``name``'s demonstrator and write its run file and summary.

    Returns
    -------
    dict, the summary also written to ``<robot>-ars.json``.
    """
    robot = _robot(name)
    config = robot.config if total_steps is None else replace(robot.config, total_steps=total_steps)
    run = train_ars(robot.env_id, config, seed=robot.seed if seed is None else seed, progress=progress)
    path = run_path(name)
    path.parent.mkdir(parents=True, exist_ok=True)
    run.save(path)
    return write_summary(name, run)


def write_summary(name, run=None):
    """Evaluate the chosen checkpoints and write ``<robot>-ars.json``; returns the summary."""
    summary = summarize(name, run or load_run(name))
    run_path(name).with_suffix(".json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def load_run(name):
    path = run_path(name)
    if not path.exists():
        raise FileNotFoundError(f"{path} is missing: restore it from git (git checkout -- {path})")
    return ARSRun.load(path)


def checkpoints(run):
    """``{"expert": iteration, "medium": iteration}`` chosen from the run's evaluations."""
    best = int(np.argmax(run.eval_return))
    reached = np.flatnonzero((run.eval_return >= MEDIUM_FRACTION * run.eval_return[best]) & (run.eval_iteration > 0))
    if best == 0 or len(reached) == 0:
        raise ValueError(f"the {run.env_id} run never improved on its starting policy: train it longer")
    return {"expert": int(run.eval_iteration[best]), "medium": int(run.eval_iteration[reached[0]])}


def demonstrator(name, level):
    """The ``"medium"`` or ``"expert"`` linear policy of robot ``name``."""
    run = load_run(name)
    return run.policy(checkpoints(run)[level])


def summarize(name, run):
    chosen = checkpoints(run)
    summary = {"robot": name, "env_id": run.env_id, "method": "ARS V2-t, linear policy",
               "seed": run.seed, "config": asdict(run.config), "iterations": len(run.steps),
               "train_steps": int(run.steps[-1]), "wall_seconds": round(run.wall_seconds, 1)}
    env = _make_env(run.env_id)
    for level, iteration in chosen.items():
        returns = episode_returns(env, run.policy(iteration), CARD_EPISODES, 5_000_000, horizon=1000)
        summary[level] = {"iteration": iteration, "train_steps_before": int(run.steps[iteration - 1]) if iteration else 0,
                          "return_mean": round(float(returns.mean()), 1), "return_std": round(float(returns.std()), 1),
                          "episodes": CARD_EPISODES}
    env.close()
    return summary


# ---------------------------------------------------------------------------
# The four D4RL-style datasets of one robot
# ---------------------------------------------------------------------------

DATA_STEPS = 1_000_000        # medium and expert, as D4RL
QUICK_DATA_STEPS = 20_000
# Std of the Gaussian noise on data actions (stands in for SAC's sampled actions). HalfCheetah's linear
# expert loses 12% of its return at 0.02 and 60% at 0.1 (it flips), so it gets less.
ACTION_NOISE = {"hopper": 0.1, "halfcheetah": 0.02, "walker2d": 0.1}
QUICK_REPLAY_STRIDE = 10      # quick mode replays every 10th training iteration only


class Demonstrator:
    """``robot``'s ``level`` policy, loaded from its run file on first call."""

    def __init__(self, robot, level):
        self.robot, self.level, self._policy = robot, level, None
        self.__name__ = f"ARS {level} ({robot})"

    def __call__(self, observation):
        if self._policy is None:
            self._policy = demonstrator(self.robot, self.level)
        return self._policy(observation)

    def __repr__(self):
        return f"Demonstrator({self.robot!r}, {self.level!r})"


def make_episodes(robot, kind, seed, progress=True):
    """Episodes (Minari ``EpisodeBuffer``) of dataset ``dtp/<robot>/<kind>-v0``.

    * ``medium`` / ``expert``: ``DATA_STEPS`` steps of that policy with
      Gaussian action noise of std ``ACTION_NOISE[robot]``.
    (``medium-expert`` is the two concatenated, made by the store from its recipe.)
    * ``medium-replay``: every training rollout before the medium checkpoint.
    """
    import gymnasium as gym

    from ..config import pick
    from ..minari_io import episode_buffer
    from ..rollout import rollout_steps
    from .ars import replay_rollouts
    from .classic_control import GaussianNoise

    env_id = ROBOTS[robot].env_id
    if kind in ("medium", "expert"):
        space = gym.make(env_id).action_space
        behaviour = GaussianNoise(Demonstrator(robot, kind), space, sigma_range=(ACTION_NOISE[robot],) * 2)
        offset = {"medium": 0, "expert": 500_000}[kind]
        return rollout_steps(env_id, behaviour, pick(DATA_STEPS, QUICK_DATA_STEPS), seed + offset,
                             progress=progress, desc=f"{robot} {kind}")
    if kind == "medium-replay":
        run = load_run(robot)
        iterations = range(0, checkpoints(run)["medium"], pick(1, QUICK_REPLAY_STRIDE))
        return [episode_buffer(i, ep.observations, ep.actions, ep.rewards, ep.terminated, seed=ep.seed)
                for i, (_, ep) in enumerate(replay_rollouts(run, iterations, progress=progress))]
    raise ValueError(f"unknown locomotion dataset kind {kind!r}")


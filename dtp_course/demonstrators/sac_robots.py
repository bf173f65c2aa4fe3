"""SAC demonstrators of the three MuJoCo robots and the Adroit pen: settings, checkpoint folders, a checked ``train``.

Each robot has one SAC run (:mod:`.sac`) with fixed settings and seed,
checkpointed in ``data/checkpoints/<robot>-sac/`` (not committed). The command
``dtp-course demonstrators train ROBOT [--steps N] [--seed S] [--resume]``
calls :func:`train`, which checks everything before it writes anything:

* ``--steps`` must be a positive integer and ``--seed`` an integer >= 0;
* a new run never replaces a checkpoint: pass ``--resume`` to continue it
  (or delete the folder to start afresh), and ``--resume`` needs one;
* a resumed checkpoint must be readable, of this robot's env, with these
  settings and this seed, and no further than ``--steps``;
* one process trains a folder at a time (a lock file, and a live ``pid`` file
  left by whoever started a run in the background).

A refused call leaves every file as it was. The committed ARS runs
(:mod:`.locomotion`, ``dtp-course demonstrators show ROBOT``) are another thing.

The pen (:data:`HAND_ROBOTS`) trains the same way (``dtp-course demonstrators train pen``), on D4RL's
100-step pen episodes: the scripted pen controller of :mod:`.adroit` only holds the pen, and a learned
policy is the attempt at one that turns it to the goal. :func:`export` is for the locomotion robots only;
:func:`export_pen` chooses the pen's actor by its success rate.
"""

import contextlib
import csv
import json
import os
from dataclasses import asdict, dataclass, replace
from pathlib import Path

from ..atomic import atomic_target
from ..config import REPO_ROOT
from ..errors import CorruptFileError, DTPError, InvalidInputError
from ..envs.adroit import PEN_ENV_ID
from .sac import CHECKPOINT_VERSION, SACConfig

__all__ = ["ROBOTS", "HAND_ROBOTS", "SACRobot", "train", "checkpoint_dir", "checkpoint_meta", "status", "export",
           "pen_success", "export_pen", "compact_replay", "replay_episodes"]

MAX_SEED = 2 ** 31 - 1  # JAX's PRNGKey takes a 32-bit seed


@dataclass(frozen=True)
class SACRobot:
    """One robot's SAC run.

    Attributes
    ----------
    env_id : str, the gymnasium id (actions in [-1, 1])
    target : float, the expert return the run aims for
    config : SACConfig
    seed : int
    """

    env_id: str
    target: float
    config: SACConfig = SACConfig(hidden=256, total_steps=1_000_000)
    seed: int = 0


# Exactly these settings: the runs in data/checkpoints/ were started with them.
ROBOTS = {
    "hopper": SACRobot("Hopper-v5", 3200),
    "halfcheetah": SACRobot("HalfCheetah-v5", 7000),
    "walker2d": SACRobot("Walker2d-v5", 3500),
}
# The pen, on D4RL's 100-step episodes; its target is D4RL's pen expert reference return (the aim that matters is
# the success rate: the pen held at the goal orientation for 20 steps of an episode, envs.adroit.episode_success).
HAND_ROBOTS = {
    "pen": SACRobot(PEN_ENV_ID, 3076.8, SACConfig(hidden=256, total_steps=1_000_000, episode_steps=100,
                                                  eval_episodes=10)),
}

CHECKPOINTS = REPO_ROOT / "data" / "checkpoints"


def checkpoint_dir(robot):
    """``data/checkpoints/<robot>-sac``: the run's checkpoint, curve and actors."""
    return Path(CHECKPOINTS) / f"{robot}-sac"


def _robot(name):
    robots = {**ROBOTS, **HAND_ROBOTS}
    if name not in robots:
        raise InvalidInputError(f"unknown robot {name!r}; choose one of {', '.join(sorted(robots))}")
    return robots[name]


def _check_int(value, name, low, high=None):
    if isinstance(value, bool) or not isinstance(value, int) or value < low or (high is not None and value > high):
        what = "a positive integer" if low == 1 else f"an integer in [{low}, {high}]"
        raise InvalidInputError(f"{name} must be {what} (got {value!r})")


def checkpoint_meta(path):
    """The settings part of a checkpoint (version, env, config, seed, counters), read without JAX.

    Raises
    ------
    CorruptFileError if the file cannot be read as a checkpoint.
    """
    import numpy as np

    try:
        with np.load(path) as data:
            meta = json.loads(bytes(data["meta"]).decode())
        if not isinstance(meta, dict) or not isinstance(meta.get("counters"), dict) \
                or not isinstance(meta.get("config"), dict):
            raise ValueError("no settings inside")
        int(meta["counters"]["step"])
    except Exception as error:  # zip, pickle or JSON damage all mean the same to the user
        raise CorruptFileError(f"checkpoint {path} is unreadable ({type(error).__name__}: {error}); "
                               f"delete {Path(path).parent} to start the run afresh") from None
    return meta


def _check_resumable(path, robot, config, seed):
    """Refuse (before anything is written) a checkpoint that ``train_sac`` could not continue as asked."""
    meta = checkpoint_meta(path)
    folder = Path(path).parent
    if meta.get("version") != CHECKPOINT_VERSION:
        raise CorruptFileError(f"checkpoint {path} has version {meta.get('version')!r}, this code reads "
                               f"{CHECKPOINT_VERSION}; delete {folder} to start the run afresh")
    if meta.get("env_id") != robot.env_id:
        raise DTPError(f"checkpoint {path} is a {meta.get('env_id')} run, not {robot.env_id}; "
                       f"move or delete {folder}")
    changed = {k: (v, meta["config"].get(k)) for k, v in asdict(config).items()
               if k != "total_steps" and meta["config"].get(k) != v}
    if changed:
        raise DTPError(f"checkpoint {path} was trained with other settings ({changed}, ours vs stored); "
                       f"move or delete {folder} to start a run with these")
    if meta.get("seed") != seed:
        raise DTPError(f"checkpoint {path} is a run of seed {meta.get('seed')}, not {seed}; "
                       f"resume it with --seed {meta.get('seed')} (or without --seed)")
    step = int(meta["counters"]["step"])
    if step > config.total_steps:
        raise DTPError(f"checkpoint {path} is at step {step} already, beyond --steps {config.total_steps}; "
                       f"pass --steps {step} or more")
    return meta


def _running_pid(folder):
    """The pid in ``folder/pid`` if that process is alive and not this one, else None."""
    try:
        pid = int((Path(folder) / "pid").read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return None
    if pid == os.getpid():
        return None
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return None
    except PermissionError:
        return pid
    return pid


@contextlib.contextmanager
def _exclusive(folder):
    """Hold ``folder/.lock`` for the run; refuse at once if another process holds it."""
    import fcntl

    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / ".lock", "w") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise DTPError(f"another process is training in {folder}; wait for it to finish") from None
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def train(robot, total_steps=None, seed=None, resume=False, progress=True):
    """Train robot ``robot``'s SAC demonstrator, or resume its run.

    Parameters
    ----------
    robot : str, one of :data:`ROBOTS`
    total_steps : int >= 1, optional
        Env steps of the whole run (default: the robot's 1,000,000).
    seed : int >= 0, optional
        Default: the robot's seed (0). A resumed run keeps the seed it started with.
    resume : bool
        Continue the checkpoint in :func:`checkpoint_dir`; without it, an
        existing checkpoint is refused rather than replaced.
    progress : bool
        Show a progress bar.

    Returns
    -------
    dict, :func:`status` of the run once training stops.

    Raises
    ------
    InvalidInputError, DTPError, CorruptFileError
        Before anything is written, for any of the refusals in the module docstring.
    """
    spec = _robot(robot)
    if total_steps is not None:
        _check_int(total_steps, "--steps (total_steps)", low=1)
    if seed is not None:
        _check_int(seed, "--seed (seed)", low=0, high=MAX_SEED)
    if not isinstance(resume, bool):
        raise InvalidInputError(f"resume must be True or False (got {resume!r})")
    if not isinstance(progress, bool):
        raise InvalidInputError(f"progress must be True or False (got {progress!r})")
    config = spec.config if total_steps is None else replace(spec.config, total_steps=total_steps)
    seed = spec.seed if seed is None else seed
    folder = checkpoint_dir(robot)
    checkpoint = folder / "checkpoint.npz"
    if checkpoint.exists() and not resume:
        raise DTPError(f"{folder} holds a {robot} run already; pass --resume to continue it, "
                       f"or delete that folder to start afresh")
    if resume and not checkpoint.exists():
        raise DTPError(f"--resume: there is no checkpoint in {folder}; start the run without --resume")
    if resume:
        _check_resumable(checkpoint, spec, config, seed)
    pid = _running_pid(folder)
    if pid is not None:
        raise DTPError(f"process {pid} is training in {folder} (its pid file says so); wait for it, "
                       f"or delete {folder / 'pid'} if that process is not a training")

    from .sac import train_sac

    with _exclusive(folder):
        train_sac(spec.env_id, config, seed, folder, progress=progress)
    return status(robot)


def status(robot):
    """Where robot ``robot``'s SAC run stands: steps, episodes and its last evaluation (None without a run)."""
    spec = _robot(robot)
    folder = checkpoint_dir(robot)
    checkpoint = folder / "checkpoint.npz"
    if not checkpoint.exists():
        return None
    meta = checkpoint_meta(checkpoint)
    summary = {"robot": robot, "env_id": spec.env_id, "method": "SAC", "seed": meta.get("seed"),
               "checkpoint": str(checkpoint), "step": int(meta["counters"]["step"]),
               "total_steps": meta["config"].get("total_steps"), "episodes": meta["counters"].get("episodes"),
               "target_return": spec.target}
    curve = folder / "curve.csv"
    if curve.exists():
        with open(curve, newline="") as handle:
            rows = list(csv.DictReader(handle))
        if rows:
            summary["last_eval"] = {"step": int(rows[-1]["step"]), "return_mean": float(rows[-1]["eval_return_mean"])}
    return summary


# ----------------------------------------------------------------------------- from a run to committed demonstrators

DEMONSTRATORS = REPO_ROOT / "data" / "demonstrators"
CARD_SEED = 5_000_000        # env seeds of the noise-free evaluations on the card, as for the ARS runs
CARD_EPISODES = 20
MEDIUM_FRACTION = 1 / 3      # D4RL's medium policies: about a third of the expert's return


def _evaluate(spec, actor, episodes):
    import gymnasium as gym

    from .sac import evaluate_actor

    env = gym.make(spec.env_id, max_episode_steps=spec.config.episode_steps)
    try:
        return evaluate_actor(env, actor, episodes, seed=CARD_SEED)
    finally:
        env.close()


def _actor_file(folder, step):
    """The actor the run saved at env step ``step``."""
    return folder / "actors" / f"step_{step:07d}.npz"


def _evaluations(folder):
    """The run's training-time evaluations (``curve.csv``): a list of ``{"step": int, "eval": mean return}``."""
    with open(folder / "curve.csv", newline="") as handle:
        return [{"step": int(r["step"]), "eval": float(r["eval_return_mean"])} for r in csv.DictReader(handle)]


def pen_success(actor_file, episodes=CARD_EPISODES, seed=CARD_SEED):
    """How often a saved pen actor turns the pen to the goal: DAPG/D4RL's success, noise-free play.

    Parameters
    ----------
    actor_file : path of an ``actors/step_*.npz`` of the pen's run
    episodes : int, env seeds ``seed + i``

    Returns
    -------
    dict: ``success_rate`` (fraction of episodes with ``info["success"]`` held for 20 steps), ``return_mean``,
    ``episodes``.
    """
    import gymnasium as gym
    import numpy as np

    from ..envs.adroit import episode_success
    from ..rollout import run_episode
    from .sac import load_actor, numpy_actor_action

    spec = HAND_ROBOTS["pen"]
    actor = load_actor(actor_file)
    env = gym.make(spec.env_id, max_episode_steps=spec.config.episode_steps)
    try:
        runs = [run_episode(lambda obs: numpy_actor_action(actor, obs), env, seed + i, keep_infos=True)
                for i in range(episodes)]
    finally:
        env.close()
    successes = [episode_success([info.get("success", False) for info in run.infos[1:]], "pen") for run in runs]
    return {"success_rate": float(np.mean(successes)), "return_mean": float(np.mean([r.total_reward for r in runs])),
            "episodes": episodes}


def compact_replay(buffer):
    """A replay prefix without the ``next_observations`` that repeat the next row's observation.

    Parameters
    ----------
    buffer : dict of ndarrays, the run's transitions in order: ``observations`` (N, obs_dim), ``actions``
        (N, act_dim), ``rewards`` (N,), ``next_observations`` (N, obs_dim), ``terminated`` and ``truncated`` (N,).
        The prefix may end inside an episode; that episode then counts as truncated.

    Returns
    -------
    dict with ``observations``, ``actions``, ``rewards``, ``terminated``, ``episode_ends`` (bool, N) and
    ``final_observations`` (one row per episode: the observation after its last step); about half the bytes.
    """
    import numpy as np

    ends = (buffer["terminated"] | buffer["truncated"]).copy()
    ends[-1] = True                     # the prefix ends where the medium checkpoint was taken
    inside = ~ends[:-1]
    if not np.array_equal(buffer["next_observations"][:-1][inside], buffer["observations"][1:][inside]):
        raise CorruptFileError("the replay buffer's transitions do not chain within episodes")
    return {"observations": buffer["observations"], "actions": buffer["actions"], "rewards": buffer["rewards"],
            "terminated": buffer["terminated"], "episode_ends": ends,
            "final_observations": buffer["next_observations"][ends]}


def replay_episodes(path, max_steps=None):
    """The episodes of a compact replay file (:func:`compact_replay`), in order.

    Parameters
    ----------
    path : str or Path, a ``<robot>-sac-replay.npz``
    max_steps : int, optional: stop after this many steps (the last episode cut there, counted as truncated)

    Returns
    -------
    list of (observations (T + 1, obs_dim), actions (T, act_dim), rewards (T,), terminated: bool)
    """
    import numpy as np

    with np.load(path) as data:
        replay = {name: data[name] for name in data.files}
    n = len(replay["rewards"]) if max_steps is None else min(int(max_steps), len(replay["rewards"]))
    episodes, start = [], 0
    for k, end in enumerate(np.flatnonzero(replay["episode_ends"])):
        if start >= n:
            break
        stop = min(end + 1, n)
        cut = stop < end + 1
        final = replay["observations"][stop] if cut else replay["final_observations"][k]
        observations = np.concatenate([replay["observations"][start:stop], final[None]])
        terminated = bool(replay["terminated"][stop - 1]) and not cut
        episodes.append((observations, replay["actions"][start:stop], replay["rewards"][start:stop], terminated))
        start = stop
    return episodes


def _choose_medium(spec, rows, actors, expert_step, expert_return, episodes, candidates):
    """The medium actor: of the ``candidates`` checkpoints before the expert whose training-time evaluation
    (5 episodes) lies closest to ``MEDIUM_FRACTION`` of the expert's return, the one whose mean over
    ``episodes`` noise-free episodes does. Five episodes are too few to pick it by: a checkpoint that
    happened to score a third of the expert there may average a fifth."""
    goal = MEDIUM_FRACTION * expert_return
    earlier = [row for row in rows if row["step"] < expert_step] or rows[:1]
    nearest = sorted(earlier, key=lambda row: abs(row["eval"] - goal))[:candidates]
    scored = {row["step"]: _evaluate(spec, actors[row["step"]], episodes) for row in nearest}
    step = min(scored, key=lambda s: (abs(scored[s][0] - goal), s))
    return step, scored[step]


def export(robot, candidates=5, episodes=CARD_EPISODES, destination=None):
    """Choose a run's expert and medium checkpoints and write the small files the datasets are made from.

    * **expert**: of the ``candidates`` checkpoints with the best training-time evaluations (5 episodes each),
      the one with the best mean return over ``episodes`` noise-free episodes (env seeds ``CARD_SEED + i``);
    * **medium**: of the ``candidates`` checkpoints before the expert whose training-time evaluations lie closest
      to ``MEDIUM_FRACTION`` of the expert's return, the one whose re-evaluated mean lies closest
      (:func:`_choose_medium`), evaluated the same way;
    * **replay**: every transition the run stored before the medium checkpoint, actions as taken.

    Writes, each atomically, into ``destination`` (default ``data/demonstrators/``):
    ``<robot>-sac.npz`` (both actors), ``<robot>-sac.json`` (steps and returns) and ``<robot>-sac-replay.npz``
    (the replay prefix, compressed). Returns the summary written to the JSON file.
    """
    import numpy as np

    from .sac import _actor_arrays, _atomic_savez, load_actor

    if robot in HAND_ROBOTS:
        raise InvalidInputError(f"export makes the locomotion datasets' demonstrators; {robot!r} is not one "
                                f"(choose one of {', '.join(sorted(ROBOTS))})")
    spec = _robot(robot)
    folder = checkpoint_dir(robot)
    if not (folder / "curve.csv").exists() or not (folder / "checkpoint.npz").exists():
        raise DTPError(f"{folder} holds no SAC run to export (it needs curve.csv and checkpoint.npz): "
                       f"run `dtp-course demonstrators train {robot}` first")
    rows = _evaluations(folder)
    if len(rows) < 2:
        raise DTPError(f"{folder} has {len(rows)} evaluations: train longer before exporting")
    actors = {row["step"]: load_actor(_actor_file(folder, row["step"])) for row in rows}
    scored = {}
    for row in sorted(rows, key=lambda r: -r["eval"])[:candidates]:
        scored[row["step"]] = _evaluate(spec, actors[row["step"]], episodes)
    expert_step = max(scored, key=lambda step: scored[step][0])
    expert_return = scored[expert_step][0]
    medium_step, (medium_return, medium_std) = _choose_medium(spec, rows, actors, expert_step, expert_return,
                                                              episodes, candidates)

    destination = Path(destination) if destination is not None else DEMONSTRATORS
    prefix = destination / f"{robot}-sac"
    arrays = {f"{level}/{key}": value for level, step in (("expert", expert_step), ("medium", medium_step))
              for key, value in _actor_arrays(actors[step]).items()}
    _atomic_savez(prefix.with_suffix(".npz"), **arrays)
    with np.load(folder / "checkpoint.npz") as checkpoint:
        buffer = {name: checkpoint[f"buffer/{name}"][:medium_step]
                  for name in ("observations", "actions", "rewards", "next_observations", "terminated", "truncated")}
    replay_path = prefix.parent / f"{robot}-sac-replay.npz"
    replay = compact_replay(buffer)
    with atomic_target(replay_path) as tmp, open(tmp, "wb") as handle:
        np.savez_compressed(handle, **replay)
    summary = {"robot": robot, "env_id": spec.env_id, "method": "SAC", "seed": spec.seed,
               "config": asdict(spec.config), "evaluation": {"episodes": episodes, "first_env_seed": CARD_SEED,
                                                             "noise": "none (tanh of the mean action)"},
               "expert": {"step": expert_step, "return_mean": round(expert_return, 1),
                          "return_std": round(scored[expert_step][1], 1),
                          "candidates": {str(step): round(value[0], 1) for step, value in scored.items()}},
               "medium": {"step": medium_step, "return_mean": round(medium_return, 1),
                          "return_std": round(medium_std, 1)},
               "replay": {"steps": medium_step, "episodes": len(replay["final_observations"]),
                          "bytes": replay_path.stat().st_size},
               "target_return": spec.target, "target_met": bool(expert_return >= spec.target)}
    with atomic_target(prefix.with_suffix(".json")) as tmp:
        tmp.write_text(json.dumps(summary, indent=2) + "\n")
    return summary


PEN_SUCCESS_BAR = 0.5   # the pen demonstrator must turn the pen to the goal in at least half of the episodes
PEN_TEST_SEED = 9_000_000   # env seeds of the pen's reported success, disjoint from CARD_SEED's choosing block
# (6M-8M: blocks looked at while the export rule was being set, data/cards/adroit.md)
PEN_TEST_EPISODES = 200


def export_pen(candidates=8, episodes=200, test_episodes=PEN_TEST_EPISODES, destination=None):
    """Choose the pen run's expert actor by its success rate and write it beside the locomotion demonstrators.

    Chosen and reported on two disjoint blocks of env seeds, as the grids are: of the ``candidates`` saved actors
    with the best training-time evaluations, the one that turns the pen to the goal most often over ``episodes``
    noise-free episodes of the choosing block (:func:`pen_success`, env seeds ``CARD_SEED + i``; ties go to the
    higher return) is exported, and its success is then measured on ``test_episodes`` episodes of the test block
    (env seeds ``PEN_TEST_SEED + i``), which nothing chose on. The best of several candidates on one block
    overstates that block's rate: the reported rate and ``bar_met`` (against :data:`PEN_SUCCESS_BAR`) are the test
    block's.

    Writes, each atomically, ``pen-sac.npz`` (the actor, under ``expert/``) and ``pen-sac.json`` (its step, both
    blocks' success rates and returns, every candidate's choosing-block numbers) into ``destination`` (default
    ``data/demonstrators/``). Returns the summary.
    """
    from .sac import _actor_arrays, _atomic_savez, load_actor

    if min(candidates, episodes, test_episodes) < 1:
        raise DTPError(f"candidates, episodes and test_episodes must be >= 1 (got {candidates}, {episodes}, "
                       f"{test_episodes})")
    if CARD_SEED + episodes > PEN_TEST_SEED:
        raise DTPError(f"{episodes} choosing episodes from env seed {CARD_SEED:,} would reach the test block "
                       f"({PEN_TEST_SEED:,}): choose on fewer")
    spec = HAND_ROBOTS["pen"]
    folder = checkpoint_dir("pen")
    if not (folder / "curve.csv").exists():
        raise DTPError(f"{folder} holds no pen run to export: run `dtp-course demonstrators train pen` first")
    rows = _evaluations(folder)
    if not rows:
        raise DTPError(f"{folder} has no evaluations yet: train longer before exporting")
    scored = {row["step"]: pen_success(_actor_file(folder, row["step"]), episodes=episodes)
              for row in sorted(rows, key=lambda r: -r["eval"])[:candidates]}
    step = max(scored, key=lambda s: (scored[s]["success_rate"], scored[s]["return_mean"]))
    actor_file = _actor_file(folder, step)
    tested = pen_success(actor_file, episodes=test_episodes, seed=PEN_TEST_SEED)
    actor = load_actor(actor_file)
    destination = Path(destination) if destination is not None else DEMONSTRATORS
    prefix = destination / "pen-sac"
    _atomic_savez(prefix.with_suffix(".npz"), **{f"expert/{key}": value for key, value in _actor_arrays(actor).items()})
    chosen = scored[step]
    summary = {"robot": "pen", "env_id": spec.env_id, "method": "SAC", "seed": spec.seed,
               "config": asdict(spec.config),
               "evaluation": {"noise": "none (tanh of the mean action)",
                              "success": "info['success'] held for 20 steps (D4RL's pen rule)",
                              "choosing_block": {"episodes": episodes, "first_env_seed": CARD_SEED},
                              "test_block": {"episodes": test_episodes, "first_env_seed": PEN_TEST_SEED}},
               "expert": {"step": step, "success_rate": tested["success_rate"],
                          "return_mean": round(tested["return_mean"], 1),
                          "choosing_block": {"success_rate": chosen["success_rate"],
                                             "return_mean": round(chosen["return_mean"], 1)},
                          "candidates": {str(s): {"success_rate": v["success_rate"],
                                                  "return_mean": round(v["return_mean"], 1)}
                                         for s, v in scored.items()}},
               "success_bar": PEN_SUCCESS_BAR, "bar_met": bool(tested["success_rate"] >= PEN_SUCCESS_BAR),
               "trained_steps": max(r["step"] for r in rows)}
    with atomic_target(prefix.with_suffix(".json")) as tmp:
        tmp.write_text(json.dumps(summary, indent=2) + "\n")
    return summary

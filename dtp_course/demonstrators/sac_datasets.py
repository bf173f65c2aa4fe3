"""The four D4RL-style datasets of one robot, made from its SAC run's committed files.

D4RL (Fu et al., 2020) defines, for each MuJoCo robot, from one SAC run:

* **expert**: 1M steps of the final (here: the best evaluated) policy;
* **medium**: 1M steps of a policy stopped at about a third of the expert's return;
* **medium-replay**: every transition the run stored in its replay buffer until the medium policy, with the
  actions as taken (random ones first, then the learning policy's samples);
* **medium-expert**: medium followed by expert (made by the store from its recipe).

Both policies act as SAC's data do: each action is a sample ``tanh(mean + std * noise)`` of the actor's
Gaussian, the noise drawn from the episode's seeded generator. The reference "expert" score is the same actor
without noise (``tanh(mean)``). The files, written by :func:`.sac_robots.export` and committed:

* ``data/demonstrators/<robot>-sac.npz``: the expert and medium actors (a few hundred kB);
* ``data/demonstrators/<robot>-sac.json``: their steps and returns;
* ``data/demonstrators/<robot>-sac-replay.npz``: the replay prefix (compressed; its size is in the JSON file).

The Adroit pen (:data:`HANDS`) has an expert actor only (:func:`.sac_robots.export_pen`, chosen by its success
rate): ``dtp/pen/expert-v1`` is its own Gaussian samples, made by the store like the other Adroit sets.
"""

import json

import numpy as np

from ..config import REPO_ROOT, pick
from ..errors import DTPError

__all__ = ["SACActor", "make_episodes", "summary", "required_files", "DATA_STEPS", "QUICK_DATA_STEPS", "HANDS"]

DEMONSTRATORS = REPO_ROOT / "data" / "demonstrators"
DATA_STEPS = 1_000_000        # medium and expert, as D4RL
QUICK_DATA_STEPS = 20_000     # each of medium, expert and medium-replay in quick mode (replay: its first steps)
ROBOTS = ("hopper", "halfcheetah", "walker2d")
HANDS = ("pen",)              # an expert actor only: no medium actor, no replay prefix


def _paths(robot):
    if robot not in ROBOTS + HANDS:
        raise DTPError(f"no SAC run for {robot!r}: use one of {', '.join(ROBOTS + HANDS)}")
    prefix = DEMONSTRATORS / f"{robot}-sac"
    return prefix.with_suffix(".npz"), prefix.with_suffix(".json"), DEMONSTRATORS / f"{robot}-sac-replay.npz"


def required_files(robot):
    """The committed files ``dtp/<robot>/*-v1`` are made from: actors, summary, replay prefix (the pen: no replay)."""
    return _paths(robot) if robot in ROBOTS else _paths(robot)[:2]


def summary(robot):
    """The exported run's summary (``data/demonstrators/<robot>-sac.json``): steps, returns, replay size."""
    path = _paths(robot)[1]
    if not path.exists():
        raise DTPError(f"{path} is missing: export the SAC run first "
                       f"(dtp_course.demonstrators.sac_robots.export({robot!r}))")
    return json.loads(path.read_text())


class SACActor:
    """``robot``'s exported ``level`` actor ("expert" or "medium"), a :class:`~dtp_course.protocols.Demonstrator`.

    Parameters
    ----------
    robot : one of ``ROBOTS`` or ``HANDS``
    level : "expert" or "medium" (the pen: "expert" only)
    sample : bool
        True: SAC's own sampled actions, the noise from the generator ``start_episode`` hands it (the data);
        False: the deterministic ``tanh(mean)`` (the reference score).
    """

    def __init__(self, robot, level, sample=True):
        if level not in ("expert", "medium"):
            raise DTPError(f"level must be 'expert' or 'medium' (got {level!r})")
        if robot in HANDS and level != "expert":
            raise DTPError(f"the {robot} run exports an expert actor only (got level {level!r})")
        self.robot, self.level, self.sample = robot, level, sample
        self._actor, self._rng = None, None
        self.__name__ = f"SAC {level} ({robot}){'' if sample else ', noise-free'}"

    def _load(self):
        path = _paths(self.robot)[0]
        if not path.exists():
            raise DTPError(f"{path} is missing: export the SAC run first")
        from .sac import load_actor

        self._actor = [{name: array.astype(np.float64) for name, array in layer.items()}
                       for layer in load_actor(path, prefix=f"{self.level}/")]

    def start_episode(self, rng):
        self._rng = rng

    def __call__(self, observation):
        from .sac import numpy_actor_action

        if self._actor is None:
            self._load()
        noise = None
        if self.sample:
            if self._rng is None:
                raise DTPError("call start_episode(rng) before sampling actions")
            noise = self._rng.standard_normal(len(self._actor[-1]["b"]) // 2)
        return numpy_actor_action(self._actor, observation, noise)

    def __repr__(self):
        return f"SACActor({self.robot!r}, {self.level!r}, sample={self.sample})"


def make_episodes(robot, env_id, kind, seed, progress=True):
    """Episodes (Minari ``EpisodeBuffer``) of dataset ``dtp/<robot>/<kind>-v1``.

    Parameters
    ----------
    robot : "hopper", "halfcheetah" or "walker2d"
    env_id : str, the robot's gymnasium id
    kind : "medium", "expert" or "medium-replay" (medium-expert is assembled by the store)
    seed : int, first env seed; the expert's episodes start 500,000 seeds later than the medium's
    """
    from ..minari_io import episode_buffer
    from ..rollout import rollout_steps
    from .sac_robots import replay_episodes

    if kind in ("medium", "expert"):
        offset = {"medium": 0, "expert": 500_000}[kind]
        return rollout_steps(env_id, SACActor(robot, kind), pick(DATA_STEPS, QUICK_DATA_STEPS), seed + offset,
                             progress=progress, desc=f"{robot} {kind} (SAC)")
    if kind == "medium-replay":
        path = _paths(robot)[2]
        if not path.exists():
            raise DTPError(f"{path} is missing: export the SAC run first")
        episodes = replay_episodes(path, max_steps=pick(None, QUICK_DATA_STEPS))
        return [episode_buffer(i, observations, actions, rewards, terminated)
                for i, (observations, actions, rewards, terminated) in enumerate(episodes)]
    raise DTPError(f"unknown locomotion dataset kind {kind!r}")

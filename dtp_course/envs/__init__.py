"""Every gymnasium env id this course makes, registered once by :func:`register_envs`.

Our own envs, under the ``dtp`` namespace:

- ``dtp/Racecar-v0`` (:mod:`.racecar`, pybullet): the MIT racecar on a closed track, lidar + speed in,
  ``[steering, motor]`` out, reward = fraction of a lap gained, 500 steps. Keyword ``track=``
  picks ``"kidney"`` (training, the default), ``"oval"``, ``"lshape"`` or ``"wavy"`` (:mod:`.tracks`).
- ``dtp/Hover-v0`` (:mod:`.drone`, pybullet): a Crazyflie hovering at ``z_target`` (default 1 m) after
  gym-pybullet-drones' HoverAviary, 240 steps of 1/30 s.
- ``dtp/HoverGoal-v0`` (:mod:`.drone`): the same with z replaced by ``z_target - z`` in the observation.
- ``dtp/Maze2d_UMaze-v0``, ``dtp/Maze2d_Medium-v0``, ``dtp/Maze2d_Large-v0`` (:mod:`.maze2d`): D4RL's
  maze2d on gymnasium-robotics' PointMaze, goal fixed, flat observation, 300 / 600 / 800 steps.
- ``dtp/FrankaKitchen-v0`` (:mod:`.kitchen`): FrankaKitchen-v1 with D4RL's target set, its 30 joint
  positions as the observation, 400 steps; ``dtp/FrankaKitchenMixed-v0`` the same with D4RL's *mixed*
  target set (microwave, kettle, bottom burner, light switch).
- ``dtp/AdroitHandPen100-v1`` (:mod:`.adroit`): AdroitHandPen-v1 cut to D4RL's 100 steps.

and the gymnasium-robotics ids the course uses (``AdroitHand{Door,Hammer,Relocate,Pen}-v1``,
``FrankaKitchen-v1``, ``PointMaze_{UMaze,Medium,Large}-v3``), so they work without importing
gymnasium-robotics first (:mod:`.robotics`).

Importing this package registers them all and imports neither pybullet nor MuJoCo nor
gymnasium-robotics: every entry point is a string, loaded when an env is made.
``gym.make("dtp/Racecar-v0", track="wavy")`` keeps the id, so a policy trained on the
training track can be evaluated zero-shot elsewhere
(``evaluate(policy, functools.partial(gym.make, "dtp/Racecar-v0", track="wavy"))``).
"""

import re
import warnings

from gymnasium.envs.registration import register, registry

from . import adroit, kitchen, maze2d
from .robotics import ENTRY_POINT_PREFIX, GYMNASIUM_ROBOTICS_ENVS

__all__ = ["RACECAR_ID", "HOVER_ID", "HOVER_GOAL_ID", "ENVS", "register_envs"]

RACECAR_ID = "dtp/Racecar-v0"
HOVER_ID = "dtp/Hover-v0"
HOVER_GOAL_ID = "dtp/HoverGoal-v0"

# id -> (entry point, max_episode_steps, kwargs) of every env this course registers.
ENVS = {
    RACECAR_ID: ("dtp_course.envs.racecar:RacecarEnv", 500, {}),
    HOVER_ID: ("dtp_course.envs.drone:HoverEnv", 240, {}),
    HOVER_GOAL_ID: ("dtp_course.envs.drone:HoverGoalEnv", 240, {}),
    **{maze2d.ENV_IDS[maze]: ("dtp_course.envs.maze2d:make_env", maze2d.EPISODE_STEPS[maze], {"maze": maze})
       for maze in maze2d.MAZES},
    kitchen.ENV_ID: ("dtp_course.envs.kitchen:make_env", kitchen.EPISODE_STEPS, {}),
    kitchen.MIXED_ENV_ID: ("dtp_course.envs.kitchen:make_env", kitchen.EPISODE_STEPS,
                           {"tasks_to_complete": kitchen.MIXED_TARGET_TASKS}),
    # gymnasium-robotics' pen env; 100 steps as in D4RL.
    adroit.PEN_ENV_ID: (f"{ENTRY_POINT_PREFIX}AdroitHandPen-v1", adroit.TASKS["pen"][1], {}),
    # Stand-ins for gymnasium-robotics' ids until it is imported (see .robotics).
    **{env_id: (f"{ENTRY_POINT_PREFIX}{env_id}", steps, kwargs)
       for env_id, (_, steps, kwargs) in GYMNASIUM_ROBOTICS_ENVS.items()},
}

# gymnasium's warning when gymnasium-robotics, imported after register_envs(), registers its ids over our stand-ins.
_OVERRIDE_WARNING = r".*Overriding environment (?:{}) already in registry".format(
    "|".join(re.escape(env_id) for env_id in GYMNASIUM_ROBOTICS_ENVS))


def register_envs():
    """Register every id of ``ENVS`` that is not registered yet (idempotent).

    Ids gymnasium-robotics has registered already (it was imported before)
    keep gymnasium-robotics' own specs. If stand-ins were registered,
    gymnasium's "Overriding environment" warning for them is ignored from
    then on: gymnasium-robotics replaces them with its own specs, for the
    same envs, when it is imported.

    Returns
    -------
    list of str, the ids this call registered.
    """
    added = []
    for env_id, (entry_point, max_episode_steps, kwargs) in ENVS.items():
        if env_id not in registry:
            register(id=env_id, entry_point=entry_point, max_episode_steps=max_episode_steps, kwargs=dict(kwargs))
            added.append(env_id)
    if any(env_id in GYMNASIUM_ROBOTICS_ENVS for env_id in added):
        warnings.filterwarnings("ignore", message=_OVERRIDE_WARNING)
    return added


register_envs()

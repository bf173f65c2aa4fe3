"""Our own gymnasium environments on pybullet, registered under the ``dtp`` namespace.

- ``dtp/Racecar-v0`` (:mod:`.racecar`): the MIT racecar on a closed track, lidar + speed in,
  ``[steering, motor]`` out, reward = fraction of a lap gained, 500 steps. Keyword ``track=``
  picks ``"kidney"`` (training, the default), ``"oval"``, ``"lshape"`` or ``"wavy"`` (:mod:`.tracks`).
- ``dtp/Hover-v0`` (:mod:`.drone`): a Crazyflie hovering at ``z_target`` (default 1 m) after
  gym-pybullet-drones' HoverAviary, 240 steps of 1/30 s.
- ``dtp/HoverGoal-v0`` (:mod:`.drone`): the same with z replaced by ``z_target - z`` in the observation.

Importing this package only registers the ids; pybullet is imported when an
env is made. ``gym.make("dtp/Racecar-v0", track="wavy")`` keeps the id, so a
policy trained on the training track can be evaluated zero-shot elsewhere
(``evaluate(policy, functools.partial(gym.make, "dtp/Racecar-v0", track="wavy"))``).
"""

from gymnasium.envs.registration import register, registry

__all__ = ["RACECAR_ID", "HOVER_ID", "HOVER_GOAL_ID"]

RACECAR_ID = "dtp/Racecar-v0"
HOVER_ID = "dtp/Hover-v0"
HOVER_GOAL_ID = "dtp/HoverGoal-v0"

_ENVS = {
    RACECAR_ID: ("dtp_course.envs.racecar:RacecarEnv", 500),
    HOVER_ID: ("dtp_course.envs.drone:HoverEnv", 240),
    HOVER_GOAL_ID: ("dtp_course.envs.drone:HoverGoalEnv", 240),
}

for _env_id, (_entry_point, _steps) in _ENVS.items():
    if _env_id not in registry:
        register(id=_env_id, entry_point=_entry_point, max_episode_steps=_steps)

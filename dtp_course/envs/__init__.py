"""Our own gymnasium environments on pybullet, registered under the ``dtp`` namespace.

====================  =====================================================  ======================
id                    what                                                   module
====================  =====================================================  ======================
``dtp/Racecar-v0``    MIT racecar on a closed track (``track=`` kidney,       :mod:`.racecar`
                      oval, lshape, wavy); lidar + speed; 500 steps
``dtp/Hover-v0``      Crazyflie hovering at z = 1 (after HoverAviary)         :mod:`.drone`
``dtp/HoverGoal-v0``  the same with z replaced by ``z_target - z``            :mod:`.drone`
                      (``z_target=`` keyword, default 1.0)
====================  =====================================================  ======================

Importing this package only registers the ids; pybullet is imported when an
env is made. ``gym.make("dtp/Racecar-v0", track="wavy")`` keeps the id, so a
policy trained on the training track can be evaluated zero-shot elsewhere.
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

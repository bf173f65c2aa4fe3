"""Franka Kitchen env: ``dtp/FrankaKitchen-v0``, FrankaKitchen-v1 seen through its 30 joint positions.

``FrankaKitchen-v1`` (gymnasium-robotics) drives the 7-joint Panda arm and
its two fingers with *position servos* (kp 870 on joints 1-4, 120 on 5-7,
500 on the fingers, joint damping 100 / 10), but its action is a joint
*velocity*: the env sets each servo's target to ``q_observed + 2 * a * dt``
(a in [-1, 1], ``VELOCITY_SCALE`` = 2 rad/s per unit, ``DT`` = 0.08 s: 40
substeps of 2 ms).

The data env ``dtp/FrankaKitchen-v0`` (:func:`make_env`, registered by
:func:`dtp_course.envs.register_envs`) is ``FrankaKitchen-v1`` with
``tasks_to_complete`` = the target set (microwave, kettle, light switch,
slide cabinet), 400 steps (D4RL: 280), and as its observation the 30 joint
positions of the env's flat ``observation`` (robot 9, objects 21), without its
29 velocities. D4RL's kitchen observation holds the same 30 positions (plus a
constant 30-dim goal) and no velocities either. With the velocities, tree
policies fitted to these data stall: a slow arm shows small velocities, and in
the data small velocities go with small actions (RWDTP on *complete*: score 5
with them, 50 without, same data otherwise). Its reward is the env's own: one
for each target task the step completes (each counts once per episode), and
the episode terminates when all four are done.

``dtp/FrankaKitchenMixed-v0`` (``MIXED_ENV_ID``) is the same env with D4RL's *mixed* target set
(``MIXED_TARGET_TASKS``: microwave, kettle, bottom burner, light switch). D4RL registers ``kitchen-mixed-v0``
on ``KitchenMicrowaveKettleBottomBurnerLightV0``, not on the complete / partial set; our ``mixed-v0`` data used
the complete / partial set, ``mixed-v1`` uses D4RL's.

The scripted controllers that make the data are :mod:`dtp_course.demonstrators.kitchen`.
"""

import gymnasium as gym
import numpy as np

from .robotics import import_gymnasium_robotics

__all__ = ["ENV_ID", "MIXED_ENV_ID", "EPISODE_STEPS", "TARGET_TASKS", "MIXED_TARGET_TASKS", "ALL_TASKS", "DT", "VELOCITY_SCALE", "BONUS_THRESH",
           "OBSERVATION_NAMES", "POSITIONS", "object_qpos", "completed_tasks", "FlatKitchen", "make_env"]

ENV_ID = "dtp/FrankaKitchen-v0"
MIXED_ENV_ID = "dtp/FrankaKitchenMixed-v0"
EPISODE_STEPS = 400  # D4RL evaluates 280 steps; our scripted chain needs about 270-300 for the four targets
TARGET_TASKS = ("microwave", "kettle", "light switch", "slide cabinet")  # D4RL's target set, in D4RL's order
MIXED_TARGET_TASKS = ("microwave", "kettle", "bottom burner", "light switch")  # D4RL's kitchen-mixed-v0 target set
ALL_TASKS = ("microwave", "kettle", "bottom burner", "top burner", "light switch", "slide cabinet", "hinge cabinet")
DT = 0.08            # s per env step (frame_skip 40 x 2 ms)
VELOCITY_SCALE = 2.0  # rad/s per unit of action

# qpos addresses (= observation index - 9 for the objects) of the parts, and what "done" means here:
# the env's rule, distance to OBS_ELEMENT_GOALS < 0.3 (BONUS_THRESH), read from gymnasium-robotics 1.4.2.
_GOALS = {
    "bottom burner": ([11, 12], [-0.88, -0.01]),
    "top burner": ([15, 16], [-0.92, -0.01]),
    "light switch": ([17, 18], [-0.69, -0.05]),
    "slide cabinet": ([19], [0.37]),
    "hinge cabinet": ([20, 21], [0.0, 1.45]),
    "microwave": ([22], [-0.75]),
    "kettle": ([23, 24, 25, 26, 27, 28, 29], [-0.23, 0.75, 1.62, 0.99, 0.0, 0.0, -0.06]),
}
BONUS_THRESH = 0.3

OBSERVATION_NAMES = tuple(
    [f"joint {i} angle" for i in range(1, 8)] + ["finger 1", "finger 2"]
    + ["bottom right knob", "bottom right burner", "bottom left knob", "bottom left burner",
       "top right knob", "top right burner", "top left knob", "top left burner", "light switch", "light",
       "slide cabinet", "left hinge door", "right hinge door", "microwave door",
       "kettle x", "kettle y", "kettle z", "kettle qw", "kettle qx", "kettle qy", "kettle qz"])
POSITIONS = np.r_[0:9, 18:39]  # the joint positions within FrankaKitchen-v1's flat 59-dim observation


def object_qpos(observation):
    """All 30 qpos of the model (robot 9, objects 21) from an observation (shape (30,)): they are the same."""
    return np.asarray(observation, dtype=np.float64)[:30]


def completed_tasks(observation, tasks=ALL_TASKS):
    """The ``tasks`` whose parts are within the env's threshold of their goals in ``observation``."""
    qpos = object_qpos(observation)
    return [task for task in tasks
            if np.linalg.norm(qpos[_GOALS[task][0]] - np.array(_GOALS[task][1])) < BONUS_THRESH]


class FlatKitchen(gym.ObservationWrapper):
    """``FrankaKitchen-v1`` seen through the 30 joint positions of its flat ``observation`` (shape (30,))."""

    def __init__(self, env):
        super().__init__(env)
        flat = env.observation_space["observation"]
        self.observation_space = gym.spaces.Box(flat.low[POSITIONS], flat.high[POSITIONS], dtype=np.float64)

    def observation(self, observation):
        return np.array(observation["observation"][POSITIONS], dtype=np.float64)


def make_env(tasks_to_complete=TARGET_TASKS, render_mode=None, **kwargs):
    """The kitchen with ``tasks_to_complete`` and a flat observation (no time limit; ``gym.make(ENV_ID)`` adds it)."""
    import_gymnasium_robotics()
    from gymnasium_robotics.envs.franka_kitchen.kitchen_env import KitchenEnv

    env = KitchenEnv(tasks_to_complete=list(tasks_to_complete), render_mode=render_mode, **kwargs)
    return FlatKitchen(env)

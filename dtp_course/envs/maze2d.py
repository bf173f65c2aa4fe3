"""Maze2d envs: D4RL's maze2d tasks rebuilt on gymnasium-robotics' PointMaze v3.

``dtp/Maze2d_UMaze-v0``, ``dtp/Maze2d_Medium-v0``, ``dtp/Maze2d_Large-v0``
(:func:`make_env`, registered by :func:`dtp_course.envs.register_envs`):
PointMaze v3 on the same maps as D4RL (``PointMaze_{UMaze,Medium,Large}-v3``),
sparse reward 1 when within 0.45 m of the goal, continuing (the goal is never
moved), with the goal fixed in D4RL's goal cell (uniform noise of +-0.25 m
per axis, PointMaze's own) and a random start cell. The dict observation is
reduced to the flat ``OBSERVATION_NAMES`` (x, y, vx, vy), as in D4RL.
Episodes last 300 / 600 / 800 steps (D4RL's evaluation lengths).

The planner that makes the data is :mod:`dtp_course.demonstrators.maze2d`.
"""

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..errors import InvalidInputError
from .robotics import import_gymnasium_robotics

__all__ = ["MAZES", "ENV_IDS", "EPISODE_STEPS", "GOAL_CELLS", "OBSERVATION_NAMES", "maze_map",
           "FlatMazeObservation", "make_env"]

MAZES = ("umaze", "medium", "large")
ENV_IDS = {"umaze": "dtp/Maze2d_UMaze-v0", "medium": "dtp/Maze2d_Medium-v0", "large": "dtp/Maze2d_Large-v0"}
EPISODE_STEPS = {"umaze": 300, "medium": 600, "large": 800}   # D4RL's maze2d evaluation lengths
GOAL_CELLS = {"umaze": (1, 1), "medium": (6, 6), "large": (7, 9)}  # D4RL's evaluation goals (row, col)
OBSERVATION_NAMES = ("x (m)", "y (m)", "x velocity (m/s)", "y velocity (m/s)")


def maze_map(maze):
    """The maze as a list of rows, 1 = wall, 0 = free (gymnasium-robotics' maps, same as D4RL's)."""
    import_gymnasium_robotics()
    from gymnasium_robotics.envs.maze import maps

    layouts = {"umaze": maps.U_MAZE, "medium": maps.MEDIUM_MAZE, "large": maps.LARGE_MAZE}
    if maze not in layouts:
        raise InvalidInputError(f"unknown maze {maze!r}; choose from {MAZES}")
    return [list(row) for row in layouts[maze]]


class FlatMazeObservation(gym.ObservationWrapper):
    """Keep only PointMaze's ``observation`` entry: (x, y, vx, vy), float32, shape (4,)."""

    def __init__(self, env):
        super().__init__(env)
        self.observation_space = spaces.Box(-np.inf, np.inf, (4,), np.float32)

    def observation(self, observation):
        return np.asarray(observation["observation"], dtype=np.float32)


def make_env(maze="umaze", render_mode=None):
    """PointMaze v3 with the goal fixed in D4RL's goal cell and a flat observation.

    Without a time limit; ``gym.make(ENV_IDS[maze])`` adds D4RL's episode length.
    """
    import_gymnasium_robotics()
    from gymnasium_robotics.envs.maze.point_maze import PointMazeEnv

    layout = maze_map(maze)
    row, col = GOAL_CELLS[maze]
    layout[row][col] = "g"  # the only goal cell; every other free cell is a start cell
    env = PointMazeEnv(maze_map=layout, reward_type="sparse", continuing_task=True, reset_target=False,
                       render_mode=render_mode)
    return FlatMazeObservation(env)

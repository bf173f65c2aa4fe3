"""Maze2d: a point mass in PointMaze, driven by a cell planner, with D4RL's sparse reward.

D4RL's maze2d data (Fu et al., 2020) came from a planner that drove a point
mass to randomly chosen goals in one continuing stream; the rewards were then
relabelled against the maze's *fixed* evaluation goal (1 within reach of it,
else 0), and the observation holds no goal at all. We rebuild that on
gymnasium-robotics' ``PointMaze_{UMaze,Medium,Large}-v3`` (same maps as D4RL):

* **Envs** ``dtp/Maze2d_UMaze-v0``, ``dtp/Maze2d_Medium-v0``, ``dtp/Maze2d_Large-v0``
  (:mod:`dtp_course.envs.maze2d`, whose names this module also exports):
  PointMaze v3 with the goal fixed in D4RL's goal cell, a random start cell
  and the flat observation (x, y, vx, vy). Episodes last 300 / 600 / 800 steps.
* **Planner** :class:`MazePlanner`: breadth-first search over maze cells to
  the target cell, then PD control ``a = 10 (waypoint - pos) - 1 vel``
  (clipped to [-1, 1]) towards the centre of the next cell on the path, or of
  the target cell once in it; optional Gaussian action noise.
* **Data** :func:`make_stream`: one continuing run of the planner to random
  target cells (a new one each time it comes within ``REACHED`` of the
  target's centre); the env's reward is relative to the fixed evaluation goal.
  The stream is cut into episodes, which returns, returns-to-go, timesteps
  and top-x% selections use, in one of two ways:

  - ``"arrivals"`` (the ``-v2`` sets), as D4RL's generation script
    (``scripts/generation/generate_maze2d_datasets.py``) marks its episode
    ends: an episode ends when the planner reaches its target, or after the
    evaluation episode length without reaching one. Each episode has one
    target; its return counts the goal steps before that target is reached
    (an episode that starts where the last one reached the goal earns while
    it leaves);
  - ``"fixed"`` (the ``-v0`` and ``-v1`` sets): fixed-length segments of the
    evaluation episode length, whatever the planner's targets.
"""

from collections import deque

import gymnasium as gym
import numpy as np

from ..envs import register_envs  # noqa: F401  (the ids are registered on import; kept for old callers)
from ..envs.maze2d import (  # noqa: F401  (the env's names, kept importable from here)
    ENV_IDS,
    EPISODE_STEPS,
    GOAL_CELLS,
    MAZES,
    OBSERVATION_NAMES,
    FlatMazeObservation,
    make_env,
    maze_map,
)

P_GAIN, D_GAIN = 10.0, 1.0     # a = P_GAIN * (waypoint - pos) - D_GAIN * vel
ACTION_NOISE = 0.5             # std of the Gaussian action noise in the data (actions clip to [-1, 1])
REACHED = 0.25                 # m from the target cell's centre at which the data planner picks a new target


# ----------------------------------------------------------------------------- planning

def cell_centre(maze, cell):
    """(x, y) in m of the centre of ``cell`` = (row, col), in PointMaze's frame (scaling 1)."""
    layout = maze_map(maze)
    return np.array([cell[1] + 0.5 - len(layout[0]) / 2, len(layout) / 2 - cell[0] - 0.5])


def cell_of(maze, position):
    """(row, col) of the cell holding ``position`` (x, y) in m."""
    layout = maze_map(maze)
    return (int(np.floor(len(layout) / 2 - position[1])), int(np.floor(position[0] + len(layout[0]) / 2)))


def free_cells(maze):
    """All free (row, col) cells, in row-major order."""
    return [(r, c) for r, row in enumerate(maze_map(maze)) for c, v in enumerate(row) if v != 1]


def next_cells(maze, target):
    """Breadth-first search from ``target``: for each free cell, the neighbour one step closer to it.

    Returns
    -------
    dict (row, col) -> (row, col); the target maps to itself.
    """
    layout = maze_map(maze)
    step_towards = {tuple(target): tuple(target)}
    queue = deque([tuple(target)])
    while queue:
        cell = queue.popleft()
        for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            neighbour = (cell[0] + dr, cell[1] + dc)
            if layout[neighbour[0]][neighbour[1]] != 1 and neighbour not in step_towards:
                step_towards[neighbour] = cell
                queue.append(neighbour)
    return step_towards


class MazePlanner:
    """BFS over cells plus PD control to the next cell's centre.

    ``action = planner(observation)`` with observation (x, y, vx, vy); the
    action (2,) is a force in [-1, 1]. ``set_target(cell)`` changes the target
    cell; by default it is D4RL's evaluation goal, so the planner is the
    expert reference. ``noise`` is the std of Gaussian action noise drawn
    from the generator given to ``start_episode(rng)``.
    """

    def __init__(self, maze="umaze", noise=0.0):
        self.maze = maze
        self.noise = noise
        self.rng = np.random.default_rng(0)
        self._paths = {}
        self.set_target(GOAL_CELLS[maze])

    def __repr__(self):
        return f"MazePlanner({self.maze!r}, noise={self.noise})"

    @property
    def __name__(self):
        return "planner"

    def start_episode(self, rng):
        self.rng = rng

    def set_target(self, cell):
        self.target = tuple(cell)
        if self.target not in self._paths:
            self._paths[self.target] = next_cells(self.maze, self.target)

    def waypoint(self, position):
        """Centre of the next cell on the way to the target (m)."""
        cell = cell_of(self.maze, position)
        step = self._paths[self.target].get(cell, cell)  # pushed into a wall cell: aim at its centre
        return cell_centre(self.maze, step)

    def __call__(self, observation):
        position, velocity = np.asarray(observation[:2]), np.asarray(observation[2:4])
        action = P_GAIN * (self.waypoint(position) - position) - D_GAIN * velocity
        if self.noise:
            action = action + self.noise * self.rng.standard_normal(2)
        return np.clip(action, -1.0, 1.0).astype(np.float32)


# ----------------------------------------------------------------------------- the data stream

def run_stream(maze, n_steps, seed, noise=ACTION_NOISE, progress=True):
    """Run the planner to random target cells for ``n_steps`` steps, one continuing stream.

    Returns
    -------
    dict of arrays: ``observations`` (n_steps + 1, 4), ``actions`` (n_steps, 2),
    ``rewards`` (n_steps,) w.r.t. the fixed evaluation goal, ``targets``
    (n_steps, 2) the planner's target cell at each step, ``arrivals`` (n_steps,) bool, True where the planner
    reached its target and took a new one before acting, ``goals_reached`` (int, their count).
    """
    from tqdm.auto import tqdm

    env = make_env(maze)
    rng = np.random.default_rng(seed)
    planner = MazePlanner(maze, noise=noise)
    planner.start_episode(rng)
    cells = free_cells(maze)
    observation, _ = env.reset(seed=seed)
    planner.set_target(cells[rng.integers(len(cells))])
    observations, actions, rewards, targets, arrivals = [observation], [], [], [], []
    for _ in tqdm(range(n_steps), desc=f"maze2d {maze} stream", unit="step", disable=not progress):
        arrived = bool(np.linalg.norm(observation[:2] - cell_centre(maze, planner.target)) < REACHED)
        if arrived:
            planner.set_target(cells[rng.integers(len(cells))])
        arrivals.append(arrived)
        action = planner(observation)
        targets.append(planner.target)
        observation, reward, _, _, _ = env.step(action)
        observations.append(observation)
        actions.append(action)
        rewards.append(reward)
    env.close()
    return {"observations": np.asarray(observations, np.float32), "actions": np.asarray(actions, np.float32),
            "rewards": np.asarray(rewards, np.float64), "targets": np.asarray(targets),
            "arrivals": np.asarray(arrivals, bool), "goals_reached": int(np.sum(arrivals))}


def arrival_starts(arrivals, max_steps):
    """Episode starts of a stream cut as D4RL's maze2d script cuts it: bool array, the shape of ``arrivals``.

    Step 0 starts an episode; so does each step at which the planner took a new target (``arrivals``), and the
    step ``max_steps`` steps after the last start when no arrival came in between.
    """
    starts = np.zeros(len(arrivals), bool)
    since = 0
    for i, arrived in enumerate(arrivals):
        if i == 0 or arrived or since >= max_steps:
            starts[i], since = True, 0
        since += 1
    return starts


def cut_stream(stream, episode_steps, cut="fixed"):
    """Cut a stream into episodes, as an ``EpisodeBuffer`` list; every one ends truncated (the task never ends).

    ``cut="fixed"``: segment ``i`` covers steps ``i * episode_steps`` to ``(i + 1) * episode_steps - 1`` (the
    last one may be shorter). ``cut="arrivals"``: an episode ends where the planner reached its target, or after
    ``episode_steps`` steps without (:func:`arrival_starts`).
    """
    from ..minari_io import episode_buffer

    n = len(stream["rewards"])
    if cut == "fixed":
        starts = np.arange(0, n, episode_steps)
    elif cut == "arrivals":
        starts = np.flatnonzero(arrival_starts(stream["arrivals"], episode_steps))
    else:
        from ..errors import InvalidInputError

        raise InvalidInputError(f"cut must be 'fixed' or 'arrivals' (got {cut!r})")
    ends = np.append(starts[1:], n)
    return [episode_buffer(index, stream["observations"][start:end + 1], stream["actions"][start:end],
                           stream["rewards"][start:end], terminated=False)
            for index, (start, end) in enumerate(zip(starts, ends))]


DATA_STEPS = {"umaze": 150_000, "medium": 240_000, "large": 320_000}   # the v0 sets
D4RL_STEPS = {"umaze": 1_000_000, "medium": 2_000_000, "large": 4_000_000}  # the v1 sets: D4RL's sizes
QUICK_SEGMENTS = 10                                                   # quick mode: 10 evaluation lengths


def make_episodes(maze, seed, progress=True, steps=DATA_STEPS, cut="fixed"):
    """Episodes of ``dtp/maze2d/<maze>-v0`` (``steps=DATA_STEPS``), ``-v1`` (``steps=D4RL_STEPS``) or ``-v2``
    (``steps=D4RL_STEPS, cut="arrivals"``): the planner stream of ``steps[maze]`` steps (quick mode: 10 evaluation
    lengths) cut into episodes by :func:`cut_stream`."""
    from ..config import pick

    n_steps = pick(steps[maze], QUICK_SEGMENTS * EPISODE_STEPS[maze])
    return cut_stream(run_stream(maze, n_steps, seed, progress=progress), EPISODE_STEPS[maze], cut=cut)


def success_rate(maze, episodes=10, seed=0, noise=0.0):
    """Fraction of evaluation episodes in which the planner gets within 0.45 m of the goal, and their mean return."""
    from ..rollout import rollout_episodes

    runs = rollout_episodes(ENV_IDS[maze], MazePlanner(maze, noise=noise), episodes, seed, progress=False)
    returns = np.array([run.rewards.sum() for run in runs])
    return float((returns > 0).mean()), float(returns.mean())


def rollout_positions(policy, maze, episodes=3, seed=0):
    """(x, y) paths of ``policy`` in evaluation episodes of ``maze``, for plots.

    ``policy`` is a Policy (``reset``, ``act``, ``observe``: RWDTP, RCDTP, d3rlpy
    baselines) or a Demonstrator (``action = policy(observation)``); see
    :func:`dtp_course.rollout.run_episode`.

    Returns
    -------
    list of ndarray of shape (EPISODE_STEPS[maze] + 1, 2), in m; and the returns (episodes,).
    """
    from ..rollout import run_episode

    env = gym.make(ENV_IDS[maze])
    runs = [run_episode(policy, env, seed + episode) for episode in range(episodes)]
    env.close()
    return [run.observations[:, :2] for run in runs], np.array([run.total_reward for run in runs])

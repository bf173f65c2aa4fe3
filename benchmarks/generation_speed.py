"""Dataset generation speed against the raw simulator, measured in the same run.

For each robot with an exported SAC run, three rates in env steps per second, one after another in one process:

* **raw MuJoCo**: ``mujoco.mj_step`` on the env's model, ``frame_skip`` times per env step (the physics alone);
* **env, random actions**: ``gymnasium.make(env_id).step`` with uniform random actions (physics + gymnasium);
* **dataset maker**: :func:`dtp_course.rollout.rollout_steps` with the SAC expert sampling its actions, the code
  path of ``dtp/<robot>/expert-v1`` (physics + gymnasium + the actor's numpy MLP + episode buffers).

With ``--mazes``, the same three rates for maze2d: raw MuJoCo on PointMaze's model, the course's maze env
(PointMaze v3 with the flat observation) with random actions, and the data stream
(:func:`dtp_course.demonstrators.maze2d.run_stream`: the env + the cell planner's BFS and PD control + noise),
the code path of ``dtp/maze2d/*-v2``.

    python benchmarks/generation_speed.py [--steps 20000] [--robots halfcheetah hopper walker2d] [--mazes large]

The machine is shared and noisy: compare the rates of one run with each other, not across runs.
"""

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from dtp_course.demonstrators import maze2d  # noqa: E402
from dtp_course.demonstrators.sac_datasets import SACActor, summary  # noqa: E402
from dtp_course.errors import DTPError  # noqa: E402
from dtp_course.rollout import rollout_steps  # noqa: E402


def raw_mujoco(env_id, steps, make=gym.make):
    env = make(env_id)
    physics = getattr(env.unwrapped, "point_env", env.unwrapped)  # PointMaze keeps its MuJoCo env inside
    model, data, frame_skip = physics.model, physics.data, physics.frame_skip
    start = time.perf_counter()
    for _ in range(steps):
        for _ in range(frame_skip):
            mujoco.mj_step(model, data)
    seconds = time.perf_counter() - start
    env.close()
    return steps / seconds


def env_random(env_id, steps, make=gym.make):
    env = make(env_id)
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    low, high = env.action_space.low, env.action_space.high
    start = time.perf_counter()
    for i in range(steps):
        _, _, terminated, truncated, _ = env.step(rng.uniform(low, high))
        if terminated or truncated:
            env.reset(seed=i)
    seconds = time.perf_counter() - start
    env.close()
    return steps / seconds


def dataset_maker(robot, env_id, steps):
    start = time.perf_counter()
    rollout_steps(env_id, SACActor(robot, "expert"), steps, seed=0, progress=False)
    return steps / (time.perf_counter() - start)


def maze_stream(maze, steps):
    start = time.perf_counter()
    maze2d.run_stream(maze, steps, seed=0, progress=False)
    return steps / (time.perf_counter() - start)


def print_rates(name, rates, maker="maker"):
    print(f"{name:12s} {rates[0]:12,.0f} {rates[1]:12,.0f} {rates[2]:14,.0f}  "
          f"({maker} at {rates[2] / rates[0]:.0%} of raw MuJoCo, {rates[2] / rates[1]:.0%} of the env)", flush=True)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20_000)
    parser.add_argument("--robots", nargs="*", default=["halfcheetah", "hopper", "walker2d"],
                        help="SAC robots to time (none: --robots with no names)")
    parser.add_argument("--mazes", nargs="*", default=[], choices=list(maze2d.MAZES),
                        help="also time maze2d's stream on these mazes (raw MuJoCo, env, planner stream)")
    args = parser.parse_args(argv)
    print(f"{'robot':12s} {'raw MuJoCo':>12s} {'env, random':>12s} {'dataset maker':>14s}  (env steps per second, "
          f"{args.steps} steps each, load {os.getloadavg()[0]:.2f})")
    for robot in args.robots:
        try:
            env_id = summary(robot)["env_id"]
        except DTPError as error:
            print(f"{robot:12s} skipped: {error}")
            continue
        print_rates(robot, (raw_mujoco(env_id, args.steps), env_random(env_id, args.steps),
                            dataset_maker(robot, env_id, args.steps)))
    for maze in args.mazes:
        print_rates(f"maze2d {maze}", (raw_mujoco(maze, args.steps, maze2d.make_env),
                                       env_random(maze, args.steps, maze2d.make_env),
                                       maze_stream(maze, args.steps)), maker="stream")


if __name__ == "__main__":
    main()

"""Does the way the maze2d stream is cut into episodes decide RCDTP's score? One maze, the validation block.

    OMP_NUM_THREADS=1 python dev/experiments/maze2d_segments.py [umaze|medium|large]

The course's maze2d sets cut the planner's continuing stream into fixed-length segments of the evaluation
episode length. D4RL's generation script (``scripts/generation/generate_maze2d_datasets.py``) instead ends an
episode each time the planner reaches its random target (``done`` from the waypoint controller), or after
``max_episode_steps`` steps without one. A segment then has one target, and its return-to-go says whether that
target is the evaluation goal: a cleaner signal for return conditioning than goal passes of several random targets.

This script rebuilds the ``-v1`` set's stream from its seed (checking it equals the stored observations and
actions), cuts the same steps at the planner's arrivals (and every evaluation length without one), and fits on
each cut the maze2d grid's candidates: RWDTP at each (gamma, p) of ``grids.MAZE2D_RWDTP_CANDIDATES`` and one RCDTP
(K = 1000, D = 6) asked for each start target of ``grids.MAZE2D_RCDTP_TARGETS`` (computed from that cut's own
segment returns), plus ``EXTRA_RWDTP`` and ``EXTRA_TARGETS``. Each is played on the validation block (env seeds 20,000,000 + i, 20
episodes; never the test block), so each cut's best candidate is chosen the way the grid chooses.

Prints one row per (cut, policy, target): validation score (our scale) ± standard error over the episodes, the
number of segments and their mean return, and the fit seconds; writes them to
``results/maze2d_segments.csv`` (umaze; ``_medium`` / ``_large`` for the other mazes). A dev experiment (a
measurement for the card and lesson 05), not a grid: nothing here chooses a setting of the test grids.
"""

import dataclasses
import sys
import time

import numpy as np
import pandas as pd

from dtp_course import RCDTP, RWDTP, evaluate, load_dataset
from dtp_course.config import REPO_ROOT
from dtp_course.demonstrators import maze2d
from dtp_course.experiments import grids
from dtp_course.experiments.grid import BLOCKS, cell_settings, start_target
from dtp_course.recipes import recipes
from dtp_course.returns import episode_timesteps


EXTRA_TARGETS = ("q100+800",)   # beyond the grid's highest target: does asking for still more help?
EXTRA_RWDTP = ({"gamma": 0.99, "p": 1.0},)   # a milder power than the grid's 4 and 8


def recut(dataset, starts):
    """``dataset`` (one stream laid end to end) with new episode boundaries ``starts``."""
    last = np.append(starts[1:], True)
    return dataclasses.replace(dataset, dataset_id=dataset.dataset_id.replace("-v1", "-arrivals"),
                               episode_starts=starts, timesteps=episode_timesteps(starts), truncations=last)


def main(maze="umaze"):
    dataset_id = f"dtp/maze2d/{maze}-v1"
    dataset = load_dataset(dataset_id, progress=False)
    stream = maze2d.run_stream(maze, len(dataset.rewards), recipes()[dataset_id].seed, progress=True)
    if not (np.array_equal(stream["observations"][:-1], dataset.observations)
            and np.array_equal(stream["actions"], dataset.actions)):
        raise SystemExit(f"the rebuilt stream differs from {dataset_id} as stored: is the set from this code?")
    cuts = {"fixed length (v1)": dataset,
            "at the planner's arrivals (v2, D4RL's script)": recut(dataset, maze2d.arrival_starts(
                stream["arrivals"], maze2d.EPISODE_STEPS[maze]))}
    seed, episodes = BLOCKS["validation"][0], BLOCKS["validation"][1][0]
    rw_cell = {"dataset_id": dataset_id, "algorithm": "rwdtp"}                        # the trees' K, D, bins
    rw_settings = {k: v for k, v in sorted(cell_settings(rw_cell).items())
                   if k in ("n_estimators", "max_depth", "max_bin")}
    policies = {"rcdtp": lambda: RCDTP(n_estimators=1000, max_depth=6, max_bin=64, verbose=False)}
    for candidate in grids.MAZE2D_RWDTP_CANDIDATES + EXTRA_RWDTP:
        settings = {**rw_settings, **candidate}
        policies[f"rwdtp {settings}"] = lambda settings=settings: RWDTP(**settings, verbose=False)
    rows = []
    for cut, data in cuts.items():
        returns = data.episode_returns()
        for name, make in policies.items():
            start = time.perf_counter()
            policy = make().fit(data)
            seconds = time.perf_counter() - start
            rules = {rule: start_target(data, rule) for rule in grids.MAZE2D_RCDTP_TARGETS + EXTRA_TARGETS} \
                if name == "rcdtp" else {"": None}
            for rule, target in rules.items():
                result = evaluate(policy, data, episodes=episodes, seed=seed, target_return=target, progress=False)
                rows.append({"cut": cut, "policy": name,
                             "target": rule, "target_return": None if target is None else round(float(target), 1),
                             "score": round(result.mean_score, 1), "score_sem": round(result.score_sem, 1),
                             "segments": len(returns), "segment_return_mean": round(float(returns.mean()), 2),
                             "segments_with_reward": round(float(np.mean(returns > 0)), 3),
                             "fit_seconds": round(seconds, 1)})
                print(rows[-1], flush=True)
    table = pd.DataFrame(rows).assign(dataset_id=dataset_id, episodes=episodes, first_env_seed=seed,
                                      block="validation")
    print(table.to_string(index=False))
    table.to_csv(REPO_ROOT / f"results/maze2d_segments{'' if maze == 'umaze' else '_' + maze}.csv", index=False)


if __name__ == "__main__":
    main(*sys.argv[1:])

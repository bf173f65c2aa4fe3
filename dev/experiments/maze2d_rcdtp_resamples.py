"""How much RCDTP's umaze score depends on which episodes it is fitted on: fits on resamples, validation block.

    OMP_NUM_THREADS=1 python dev/experiments/maze2d_rcdtp_resamples.py [umaze|medium|large] [--resamples 4]
    OMP_NUM_THREADS=1 python dev/experiments/maze2d_rcdtp_resamples.py umaze --kinds stream --resamples 3

On ``maze2d-test`` (v2), RCDTP's three umaze fits scored far apart: the data as stored against two bootstrap
resamples of its episodes (``results/maze2d_test.csv``). This asks, on the *validation* block only (env seeds
20,000,000 + i, 20 episodes; the test block is not played here), whether the stored data's fit is one draw among
many or whether resampling itself costs score:

* ``bootstrap k`` (k = 1 ... n): the grid's resample (:func:`dtp_course.experiments.grid.bootstrap_episodes`,
  episodes drawn with replacement, about 63 % of them distinct);
* ``subsample k``: 63 % of the episodes drawn *without* replacement (seed k), so the fit loses episodes as a
  bootstrap does but sees none twice;
* ``stream k``: a new planner stream of the same length from another seed (the recipe's seed + k), cut at
  arrivals as v2 is: data that differ by the data seed, as a regenerated dataset would;
* ``stored``: the data as stored (the grid's fit 0).

``--kinds`` runs some of them; rows of the kinds run replace their old rows in the CSV, the others stay.

Every fit uses the test grid's RCDTP settings and start-target rule (chosen on validation by ``maze2d-validation``).
Prints and writes ``results/maze2d_rcdtp_resamples[_MAZE].csv``: one row per fit with the validation score (our
scale and D4RL's) ± the standard error over episodes, the fit's distinct episodes, and how many of them start
inside the goal's reward circle (the episodes that hold most rewarded steps, ``data/cards/maze2d.md``). A dev
experiment (a measurement for the card and lesson 05), not a grid: nothing here chooses a setting.
"""

import argparse
import time

import numpy as np
import pandas as pd

from dtp_course import RCDTP, evaluate, load_dataset
from dtp_course.dataset import OfflineDataset
from dtp_course.config import REPO_ROOT
from dtp_course.experiments import grids, paper
from dtp_course.experiments.grid import BLOCKS, bootstrap_episodes, cell_settings, start_target

SUBSAMPLE_FRACTION = 1 - np.exp(-1)   # the expected share of distinct episodes in a bootstrap resample


def subsample_episodes(dataset, k, fraction=SUBSAMPLE_FRACTION):
    """``fraction`` of the episodes of ``dataset``, drawn without replacement with seed ``k``, in stored order."""
    rng = np.random.default_rng([k, 0x5AB5])
    picked = np.sort(rng.choice(dataset.n_episodes, size=round(fraction * dataset.n_episodes), replace=False))
    return dataset.select_episodes(picked, suffix=f"[subsample {k}]")


def new_stream(dataset, maze, k):
    """A v2-style dataset from the planner stream of seed (the recipe's seed + ``k``), as long as ``dataset``."""
    from dtp_course.demonstrators import maze2d
    from dtp_course.recipes import recipes

    seed = recipes()[dataset.dataset_id].seed + k
    stream = maze2d.run_stream(maze, len(dataset.rewards), seed, progress=False)
    starts = maze2d.arrival_starts(stream["arrivals"], maze2d.EPISODE_STEPS[maze])
    return OfflineDataset.from_arrays(stream["observations"][:-1], stream["actions"], stream["rewards"], starts,
                                      dataset.action_space, env_id=dataset.env_id,
                                      dataset_id=f"{dataset.dataset_id}[stream seed {seed}]",
                                      observation_names=dataset.observation_names)


def starts_at_goal(dataset):
    """Per episode: True where its first step already earns the goal reward (it starts inside the circle)."""
    return dataset.rewards[dataset.episode_starts] > 0


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("maze", nargs="?", default="umaze", choices=["umaze", "medium", "large"])
    parser.add_argument("--resamples", type=int, default=4, help="fits of each kind but the stored one")
    parser.add_argument("--kinds", nargs="+", default=["stored", "bootstrap", "subsample"],
                        choices=["stored", "bootstrap", "subsample", "stream"])
    args = parser.parse_args(argv)

    dataset = load_dataset(f"dtp/maze2d/{args.maze}-v2", progress=False)
    cell = next(c for c in grids.maze2d_test_cells((0,))
                if c["algorithm"] == "rcdtp" and c["dataset_id"] == dataset.dataset_id)
    settings, rule = cell_settings(cell), cell["target"]
    seed, episodes = BLOCKS["validation"][0], BLOCKS["validation"][1][0]
    print(f"{dataset}; RCDTP {settings}, start target {rule}; validation block: {episodes} episodes from "
          f"env seed {seed}", flush=True)
    make = {"bootstrap": bootstrap_episodes, "subsample": subsample_episodes,
            "stream": lambda data, k: new_stream(data, args.maze, k)}
    fits = [("stored", 0)] if "stored" in args.kinds else []
    fits += [(kind, k) for kind in make if kind in args.kinds for k in range(1, args.resamples + 1)]
    rows = []
    for kind, k in fits:
        data = dataset if kind == "stored" else make[kind](dataset, k)
        start = time.perf_counter()
        policy = RCDTP(**settings, verbose=False).fit(data)
        seconds = time.perf_counter() - start
        result = evaluate(policy, dataset, episodes=episodes, seed=seed, target_return=start_target(data, rule),
                          progress=False)
        at_goal = starts_at_goal(data)
        rows.append({"data": kind, "k": k, "score": round(result.mean_score, 1), "score_sem": round(result.score_sem, 1),
                     "score_d4rl": round(float(paper.d4rl_score(dataset.dataset_id, result.returns).mean()), 1),
                     "episodes": data.n_episodes, "starting_at_goal": int(at_goal.sum()),
                     "fit_seconds": round(seconds, 1)})
        print(rows[-1], flush=True)
    table = pd.DataFrame(rows).assign(dataset_id=dataset.dataset_id, target=rule, first_env_seed=seed,
                                      block="validation", eval_episodes=episodes)
    path = REPO_ROOT / f"results/maze2d_rcdtp_resamples{'' if args.maze == 'umaze' else '_' + args.maze}.csv"
    if path.exists():   # keep the kinds not run this time
        old = pd.read_csv(path)
        table = pd.concat([old[~old["data"].isin(args.kinds)], table], ignore_index=True)
    table = table.sort_values("data", key=lambda c: c.map({"stored": 0, "bootstrap": 1, "subsample": 2,
                                                           "stream": 3}), kind="stable")
    print(table.to_string(index=False))
    print(table.groupby("data", sort=False)["score"].agg(["mean", "std", "min", "max"]).round(1).to_string())
    table.to_csv(path, index=False)


if __name__ == "__main__":
    main()

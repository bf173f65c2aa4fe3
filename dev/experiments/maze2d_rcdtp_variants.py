"""Why RCDTP trails RWDTP on maze2d: three variants of RCDTP on one maze, on the validation block.

    OMP_NUM_THREADS=1 python dev/experiments/maze2d_rcdtp_variants.py [umaze|medium|large]

Each variant is fitted once on the data as stored and played on the validation block (env seeds 20,000,000 + i,
20 episodes; never the test block) at the start target q100 (the best segment's return) and q100+200:

* ``rcdtp``: the grid's RCDTP (K = 1000, depth 6; features: state, return-to-go, timestep);
* ``rcdtp, no clock``: the same with the timestep held at 0, in the fit and in play. A segment is a fixed-length
  cut of one planner stream, so its timestep says nothing about where the point mass is;
* ``rcdtp, RWDTP's trees``: K = 100 trees of depth 11, as RWDTP uses (RWDTP scores near the paper here: are
  6-deep trees too coarse for a maze?);
* ``rcdtp, discounted``: conditioned on the *discounted* return ahead, ``G_t = r_t + gamma G_{t+1}`` with
  RWDTP's chosen gamma (0.99 on umaze: a horizon of about 100 steps), the target updated in play as
  ``G <- (G - r) / gamma``; start targets the best discounted return at a segment's start, and twice it.
  RWDTP's weights discount, RCDTP's undiscounted return-to-go counts goal steps anywhere in the rest of the
  segment: does the horizon make the difference?
* ``rwdtp``: the grid's chosen RWDTP, for scale.

``python dev/experiments/maze2d_rcdtp_variants.py umaze "rcdtp, discounted"`` runs only the variants named.

Prints one row per (variant, target): validation score (our scale) ± standard error over the episodes, and the
fit seconds, and writes them (when every variant ran) to ``results/maze2d_rcdtp_variants.csv`` for umaze, the
lesson 05 table (``_medium`` / ``_large`` for the other mazes). The RWDTP row prints its settings. The raised
targets differ in kind: ``q100+200`` is the best segment's return plus twice the returns' range, the discounted
variant's is twice its best discounted return. A dev experiment (a measurement for the card and lesson 05), not a grid: nothing here chooses a
setting of the test grids.
"""

import dataclasses
import sys
import time

import numpy as np
import pandas as pd

from dtp_course import RCDTP, RWDTP, evaluate, load_dataset
from dtp_course.config import REPO_ROOT
from dtp_course.experiments import grids
from dtp_course.experiments.grid import BLOCKS, cell_settings, start_target
from dtp_course.policies import rcdtp_features
from dtp_course.returns import discounted_returns


class RCDTPNoClock(RCDTP):
    """RCDTP whose timestep feature is always 0 (fit and play): state and return-to-go only."""

    def fit(self, dataset):
        return super().fit(dataclasses.replace(dataset, timesteps=np.zeros_like(dataset.timesteps)))

    def observe(self, reward):
        super().observe(reward)
        self.timestep = np.zeros_like(self.timestep)
        return self


class RCDTPDiscounted(RCDTP):
    """RCDTP on the discounted return ahead (``horizon_gamma``; XGBoost's own ``gamma`` is another thing)."""

    def __init__(self, *, horizon_gamma=0.99, n_estimators=1000, max_depth=6, seed=0, verbose=True, **xgb_params):
        super().__init__(n_estimators=n_estimators, max_depth=max_depth, seed=seed, verbose=verbose, **xgb_params)
        self.horizon_gamma = horizon_gamma

    def fit(self, dataset):
        self._check_params()
        self._check_dataset(dataset)
        ahead = discounted_returns(dataset.rewards, dataset.episode_starts, gamma=self.horizon_gamma)
        self._fit_trees(dataset, rcdtp_features(dataset.observations, ahead, dataset.timesteps), weights=None)
        self.max_return_ = float(ahead[dataset.episode_starts].max())
        return self

    def observe(self, reward):
        super().observe(reward)                       # G - r, t + 1
        self.target_return = self.target_return / self.horizon_gamma
        return self


def main(maze="umaze", *names):
    dataset = load_dataset(f"dtp/maze2d/{maze}-v1", progress=False)
    seed, (episodes, _) = BLOCKS["validation"][0], BLOCKS["validation"][1]
    chosen = grids._chosen_on_validation("maze2d-v1", grids.maze2d_v1_validation_cells())   # v1 grid's choice
    rw_cell = {"dataset_id": dataset.dataset_id, "algorithm": "rwdtp", **chosen[(dataset.dataset_id, "rwdtp")]}
    rw_settings = {k: v for k, v in sorted(cell_settings(rw_cell).items())
                   if k in ("gamma", "p", "n_estimators", "max_depth", "max_bin")}
    variants = {
        "rcdtp": lambda: RCDTP(n_estimators=1000, max_depth=6, max_bin=64, verbose=False),
        "rcdtp, no clock": lambda: RCDTPNoClock(n_estimators=1000, max_depth=6, max_bin=64, verbose=False),
        "rcdtp, RWDTP's trees": lambda: RCDTP(n_estimators=100, max_depth=11, max_bin=64, verbose=False),
        "rcdtp, discounted": lambda: RCDTPDiscounted(horizon_gamma=rw_settings["gamma"], n_estimators=1000,
                                                     max_depth=6, max_bin=64, verbose=False),
        "rwdtp": lambda: RWDTP(**rw_settings, verbose=False),
    }
    rows = []
    for name, make in variants.items():
        if names and name not in names:
            continue
        start = time.perf_counter()
        policy = make().fit(dataset)
        seconds = time.perf_counter() - start
        if name == "rcdtp, discounted":
            rules = {"best discounted": policy.max_return_, "2 x best discounted": 2 * policy.max_return_}
        elif name.startswith("rcdtp"):
            rules = {rule: start_target(dataset, rule) for rule in ("q100", "q100+200")}
        else:
            rules = {"": None}
        for rule, target in rules.items():
            result = evaluate(policy, dataset, episodes=episodes, seed=seed, target_return=target, progress=False)
            rows.append({"variant": name if name != "rwdtp" else f"rwdtp {rw_settings}", "target": rule, "score": round(result.mean_score, 1),
                         "score_sem": round(result.score_sem, 1), "fit_seconds": round(seconds, 1)})
            print(rows[-1], flush=True)
    table = pd.DataFrame(rows).assign(dataset_id=dataset.dataset_id, episodes=episodes, first_env_seed=seed,
                                      block="validation")
    print(table.to_string(index=False))
    if not names:
        table.to_csv(REPO_ROOT / f"results/maze2d_rcdtp_variants{'' if maze == 'umaze' else '_' + maze}.csv", index=False)


if __name__ == "__main__":
    main(*sys.argv[1:])

"""Fit time of RWDTP (K=100, D=11) and RCDTP (K=1000, D=6), beside plain XGBRegressor defaults in the same run.

    python benchmarks/fit_time.py                                  # dtp/hopper/expert-v1 (1M steps)
    python benchmarks/fit_time.py --variants course "1 thread" --episodes 5

For each policy it prints one row per setting: fit seconds and the normalized score the fitted policy reaches
(evaluation episodes from env seed 123), so a faster setting that loses score shows it. The first rows are the
baseline: a plain ``xgboost.XGBRegressor`` with its defaults (256 bins) and the same K and D, fitted on the same
features, targets and weights. The "course" row is what the grids use (``max_bin=64``), checked against the bars:
RWDTP under 60 s and RCDTP under 180 s on a 2-core machine. Run it alone: a second busy process on a 2-core machine
slows XGBoost many times over (the load average is printed).
"""

import argparse
import dataclasses
import os
import platform
import time

import numpy as np
import xgboost as xgb

from dtp_course.evaluation import evaluate
from dtp_course.policies import RCDTP, RWDTP, rcdtp_features, rwdtp_weights
from dtp_course.returns import episode_timesteps, returns_to_go
from dtp_course.store import load_dataset

SIZES = {"rwdtp": dict(n_estimators=100, max_depth=11), "rcdtp": dict(n_estimators=1000, max_depth=6)}
BARS = {"rwdtp": 60.0, "rcdtp": 180.0}  # seconds, the course setting on 2 cores
# What each variant changes, relative to XGBoost's defaults for `hist` trees.
VARIANTS = {
    "course (max_bin=64)": {"max_bin": 64},
    "defaults (256 bins, one tree per action dim)": {},
    "float32 observations": {"_float32": True},
    "1 thread": {"n_jobs": 1, "max_bin": 64},
    "max_bin=64 + multi_output_tree": {"max_bin": 64, "multi_strategy": "multi_output_tree"},
}
POLICIES = {"rwdtp": lambda **kw: RWDTP(gamma=1.0, p=4.0, **SIZES["rwdtp"], verbose=False, **kw),
            "rcdtp": lambda **kw: RCDTP(**SIZES["rcdtp"], verbose=False, **kw)}


def plain_xgboost(name, dataset):
    """Fit seconds of a plain XGBRegressor (defaults but K and D) on the policy's own features and targets."""
    if name == "rwdtp":
        features = dataset.observations
        weights = rwdtp_weights(dataset.rewards, dataset.episode_starts, gamma=1.0, p=4.0)
    else:
        rtg = returns_to_go(dataset.rewards, dataset.episode_starts)
        features = rcdtp_features(dataset.observations, rtg, episode_timesteps(dataset.episode_starts))
        weights = None
    model = xgb.XGBRegressor(tree_method="hist", **SIZES[name])
    start = time.perf_counter()
    model.fit(features, dataset.actions, sample_weight=weights)
    return time.perf_counter() - start


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", default="dtp/hopper/expert-v1")
    parser.add_argument("--policies", nargs="+", default=list(POLICIES), choices=list(POLICIES))
    parser.add_argument("--variants", nargs="+", default=["course (max_bin=64)"], choices=list(VARIANTS),
                        help="settings to time besides plain XGBoost (default: the course's)")
    parser.add_argument("--episodes", type=int, default=10)
    args = parser.parse_args()

    dataset = load_dataset(args.dataset)
    print(f"{dataset}\nxgboost {xgb.__version__}, {platform.machine()}, {os.cpu_count()} cores, "
          f"{platform.processor() or platform.platform()}, load average {os.getloadavg()[0]:.2f}, "
          f"OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS', 'unset')}")
    print(f"{'policy':6s}  {'setting':46s} {'fit s':>7s} {'score':>7s}  bar")
    for name in args.policies:
        print(f"{name:6s}  {'plain XGBRegressor, defaults, same K and D':46s} {plain_xgboost(name, dataset):7.1f} "
              f"{'':>7s}", flush=True)
        for variant in args.variants:
            params = dict(VARIANTS[variant])
            data = dataset
            if params.pop("_float32", False):
                data = dataclasses.replace(dataset, observations=dataset.observations.astype(np.float32))
            policy = POLICIES[name](**params)
            start = time.perf_counter()
            policy.fit(data)
            fit_seconds = time.perf_counter() - start
            result = evaluate(policy, dataset, episodes=args.episodes, seed=123, progress=False)
            bar = ""
            if variant.startswith("course"):
                bar = f"{'met' if fit_seconds < BARS[name] else 'NOT met'} (< {BARS[name]:.0f} s)"
            print(f"{name:6s}  {variant:46s} {fit_seconds:7.1f} {result.mean_score:7.1f}  {bar}", flush=True)


if __name__ == "__main__":
    main()

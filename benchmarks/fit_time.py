"""Fit time of RWDTP (K=100, D=11) and RCDTP (K=1000, D=6) under XGBoost settings.

    python benchmarks/fit_time.py                      # dtp/hopper/expert-v0, all variants
    python benchmarks/fit_time.py --policies rwdtp --episodes 5

Prints one row per (policy, setting): fit seconds and the normalized score
the fitted policy reaches (10 evaluation episodes), so a faster setting that
loses score shows it. Run it alone: a second busy process on a 2-core
machine slows XGBoost many times over.
"""

import argparse
import dataclasses
import os
import platform
import time

import numpy as np
import xgboost as xgb

from dtp_course.store import load_dataset
from dtp_course.evaluation import evaluate
from dtp_course.policies import RCDTP, RWDTP

# What each variant changes, relative to XGBoost's defaults for `hist` trees.
VARIANTS = {
    "defaults (256 bins, one tree per action dim)": {},
    "float32 observations": {"_float32": True},
    "1 thread": {"n_jobs": 1},
    "max_bin=64": {"max_bin": 64},
    "multi_output_tree": {"multi_strategy": "multi_output_tree"},
    "max_bin=64 + multi_output_tree": {"max_bin": 64, "multi_strategy": "multi_output_tree"},
}
POLICIES = {"rwdtp": lambda **kw: RWDTP(gamma=0.99, p=1.0, n_estimators=100, max_depth=11, verbose=False, **kw),
            "rcdtp": lambda **kw: RCDTP(n_estimators=1000, max_depth=6, verbose=False, **kw)}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", default="dtp/hopper/expert-v0")
    parser.add_argument("--policies", nargs="+", default=list(POLICIES), choices=list(POLICIES))
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    parser.add_argument("--episodes", type=int, default=10)
    args = parser.parse_args()

    dataset = load_dataset(args.dataset)
    print(f"{dataset}\nxgboost {xgb.__version__}, {platform.machine()}, {os.cpu_count()} cores, "
          f"{platform.processor() or platform.platform()}")
    print(f"{'policy':6s}  {'setting':46s} {'fit s':>7s} {'score':>7s}")
    for name in args.policies:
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
            print(f"{name:6s}  {variant:46s} {fit_seconds:7.1f} {result.mean_score:7.1f}", flush=True)


if __name__ == "__main__":
    main()

"""Fit time, per-action inference and score: the trees against d3rlpy's neural baselines.

    python benchmarks/speed.py                            # hopper expert, 300 s per neural baseline
    python benchmarks/speed.py --seconds 60 --only rwdtp rcdtp bc

For each of RWDTP (K=100, D=11), RCDTP (K=1000, D=6), BC, CQL, IQL and the Decision Transformer on the same
dataset: the wall-clock fit time (the neural ones stop at a step or wall-clock budget, printed), seconds per
action for one observation (``act``; for the trees also ``XGBRegressor.predict`` on one row), the normalized score
over 10 evaluation episodes, and for the trees how long ``evaluate`` takes against the simulator alone replaying
the same actions. Prints a table, appends rows to ``results/speed.csv`` (with the machine and its load), and prints
the ratios against RWDTP, measured in this one run.
"""

import argparse
import csv
import time
from pathlib import Path

import numpy as np
import pandas as pd

from dtp_course import evaluate, experiments, load_dataset, speed
from dtp_course.baselines import train_baseline
from dtp_course.policies import RCDTP, rcdtp_features

ALL = ("rwdtp", "rcdtp", "bc", "cql", "iql", "dt")


def fit(name, data, args):
    if name in ("rwdtp", "rcdtp"):
        from dtp_course.experiments.settings import LOCOMOTION
        from dtp_course.policies import RWDTP

        Policy = RCDTP if name == "rcdtp" else RWDTP
        policy = Policy(**LOCOMOTION.tree(name), seed=0, verbose=False).fit(data)
        return policy, f"K={policy.n_estimators} D={policy.max_depth}", None
    steps = args.dt_steps if name == "dt" else args.steps
    policy = train_baseline(name, data, steps=steps, seconds=args.seconds, seed=0,
                            batch_size=64 if name == "dt" else 256)
    return policy, f"{steps} steps or {args.seconds:.0f} s", policy.steps_


def predict_one_row_seconds(policy, observation):
    """The slow path the fast one is measured against: the fitted XGBRegressor's predict on one row."""
    if isinstance(policy, RCDTP):
        row = rcdtp_features(observation[None], [policy.max_return_], [0])
    else:
        row = speed.one_row(observation[None])
    return speed.per_call_seconds(lambda: policy.model_.predict(row), repeats=200)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", default="dtp/hopper/expert-v0")
    parser.add_argument("--only", nargs="+", choices=ALL, default=list(ALL))
    parser.add_argument("--seconds", type=float, default=300, help="wall-clock budget per neural baseline")
    parser.add_argument("--steps", type=int, default=100_000, help="gradient-step budget (BC, CQL, IQL)")
    parser.add_argument("--dt-steps", type=int, default=5_000, help="gradient-step budget (DT)")
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--out", default=str(experiments.results_dir() / "speed.csv"))
    args = parser.parse_args()

    data = load_dataset(args.dataset)
    observation = data.observations[0].astype(np.float32)
    rows = []
    for name in args.only:
        policy, budget, steps = fit(name, data, args)
        row = {"algorithm": name, "dataset_id": data.dataset_id, "budget": budget, "gradient_steps": steps,
               "fit_seconds": round(policy.fit_time_, 2)}
        repeats = 200 if name == "dt" else 2000
        row["act_us"] = round(1e6 * speed.per_action_seconds(policy, observation, repeats=repeats), 1)
        if name in ("rwdtp", "rcdtp"):
            row["predict_one_row_us"] = round(1e6 * predict_one_row_seconds(policy, observation), 1)
            overhead = speed.evaluation_overhead(policy, data, episodes=args.episodes)
            row["evaluate_over_simulator"] = round(overhead["ratio"], 2)
        result = evaluate(policy, data, episodes=args.episodes, seed=0, progress=False)
        row.update(score=round(result.mean_score, 1), score_std=round(float(result.normalized_scores.std()), 1),
                   machine=speed.machine(), date=time.strftime("%Y-%m-%d %H:%M"))
        print(row, flush=True)
        rows.append(row)
        out = Path(args.out)
        new = not out.exists()
        with out.open("a", newline="") as handle:
            writer = csv.DictWriter(handle, fieldnames=["algorithm", "dataset_id", "budget", "gradient_steps",
                                                        "fit_seconds", "act_us", "predict_one_row_us",
                                                        "evaluate_over_simulator", "score", "score_std",
                                                        "machine", "date"])
            if new:
                writer.writeheader()
            writer.writerow(row)
    table = pd.DataFrame(rows).set_index("algorithm")
    if "rwdtp" in table.index:
        table["fit / RWDTP"] = (table["fit_seconds"] / table.loc["rwdtp", "fit_seconds"]).round(1)
        table["act / RWDTP"] = (table["act_us"] / table.loc["rwdtp", "act_us"]).round(1)
    print(table.drop(columns=["machine", "date", "dataset_id"]).to_string())
    print(f"rows appended to {args.out}")


if __name__ == "__main__":
    main()

"""Fit time, per-action inference and score: the trees against d3rlpy's neural baselines.

    python benchmarks/speed.py                            # hopper expert-v1, 3 fits each, 20 minutes per network
    python benchmarks/speed.py --seconds 60 --only rwdtp rcdtp bc --fits 0
    python benchmarks/speed.py --run 20261224-0305         # resume that run: skip its methods and fits done

For each of RWDTP, RCDTP, BC, CQL, IQL and the Decision Transformer on the same
dataset, in one run on one machine, and for each of ``--fits`` (0: the data as stored; 1, 2, ...: bootstrap
resamples of its episodes, as the protocol grids make them):

- the wall-clock fit time. The trees use the settings the two validation stages chose for the dataset
  (``table1-validation``: RWDTP's gamma and p, RCDTP's start-target rule; ``table1-size-validation``: K and D,
  the paper's unless another size beat them beyond the noise). The neural baselines train until their
  validation score (5 episodes of the validation block) stops improving for ``--patience`` checks in a row, or
  their step or wall-clock budget runs out, and keep their best validated parameters; the row says which ended
  it and after how many gradient steps;
- seconds per action for one observation (``act``; for the trees also ``XGBRegressor.predict`` on one row);
- the score over ``--episodes`` episodes of the test block (never used to choose anything), on our references
  and on D4RL's, with its standard error over episodes;
- for the trees, how long ``evaluate`` takes against the simulator alone replaying the same actions.

Prints a table, adds the rows to ``results/speed.csv`` (with the machine and its load average, and the run's
id in ``run``) and prints the means over fits with their ratios against RWDTP, measured in this one run. A run
with every method at three fits takes about 3 hours on one core, so a run resumes: ``--run ID`` skips the methods
and fits that run already has rows for. Two halves of one run can share a two-core machine, one core each
(``OMP_NUM_THREADS=1``): start both with the same ``--run`` and split the methods with ``--only``; rows are added
under a lock, so both can write to the same CSV.
"""

import argparse
import time
from pathlib import Path

import numpy as np
import pandas as pd

from dtp_course import evaluate, experiments, load_dataset, speed
from dtp_course.baselines import train_baseline
from dtp_course.experiments import grids, paper
from dtp_course.experiments.grid import BLOCKS, add_row, bootstrap_episodes, committed_results, start_target
from dtp_course.policies import RCDTP, RWDTP, rcdtp_features

ALL = ("rwdtp", "rcdtp", "bc", "cql", "iql", "dt")
VALIDATION_SEED, TEST_SEED = BLOCKS["validation"][0], BLOCKS["test"][0]


def chosen_tree_settings(dataset_id):
    """``{"rwdtp": overrides, "rcdtp": overrides}``: what the two validation stages chose for ``dataset_id``
    (``grids.table1_chosen``, from the committed CSVs)."""
    with committed_results():
        chosen = grids.table1_chosen()
    return {tree: chosen[(dataset_id, tree)] for tree in ("rwdtp", "rcdtp")}


def fit(name, data, args, chosen):
    """(policy, budget text, gradient steps or None, what ended training, RCDTP's start-target rule or None)."""
    if name in ("rwdtp", "rcdtp"):
        from dtp_course.experiments.settings import LOCOMOTION

        Policy = RCDTP if name == "rcdtp" else RWDTP
        overrides = dict(chosen[name])
        rule = overrides.pop("target", None)
        policy = Policy(**{**LOCOMOTION.tree(name), **overrides}, seed=0, verbose=False).fit(data)
        chosen_text = "".join(f" {k}={v}" for k, v in overrides.items())
        return policy, f"K={policy.n_estimators} D={policy.max_depth}{chosen_text}", None, "fit", rule
    steps = args.dt_steps if name == "dt" else args.steps
    every = args.dt_validate_every if name == "dt" else args.validate_every
    validate = lambda policy: evaluate(policy, data, episodes=5, seed=VALIDATION_SEED,  # noqa: E731
                                       progress=False).mean_score
    policy = train_baseline(name, data, steps=steps, seconds=args.seconds, seed=0, progress=False,
                            validate=validate, validate_every=every, patience=args.patience)
    budget = f"{steps} steps or {args.seconds:.0f} s, patience {args.patience} x {every} steps"
    return policy, budget, policy.steps_, policy.stopped_, None


def pairs_left(out, run, names, fits):
    """The (method, fit) pairs of run ``run`` that the CSV ``out`` has no row for yet, in order."""
    done = set()
    if Path(out).exists():
        old = pd.read_csv(out)
        if "run" in old:
            part = old[old["run"].astype(str) == str(run)]
            done = set(zip(part["algorithm"], part["fit"].fillna(0).astype(int)))
    return [(name, fit) for name in names for fit in fits if (name, fit) not in done]


def predict_one_row_seconds(policy, observation):
    """The slow path the fast one is measured against: the fitted XGBRegressor's predict on one row."""
    if isinstance(policy, RCDTP):
        row = rcdtp_features(observation[None], [policy.max_return_], [0])
    else:
        row = speed.one_row(observation[None])
    return speed.per_call_seconds(lambda: policy.model_.predict(row), repeats=200)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", default="dtp/hopper/expert-v1")
    parser.add_argument("--only", nargs="+", choices=ALL, default=list(ALL))
    parser.add_argument("--seconds", type=float, default=1200, help="wall-clock budget per neural baseline")
    parser.add_argument("--steps", type=int, default=1_000_000, help="gradient-step budget (BC, CQL, IQL)")
    parser.add_argument("--dt-steps", type=int, default=1_000_000, help="gradient-step budget (DT)")
    parser.add_argument("--validate-every", type=int, default=2_000, help="gradient steps between validations")
    parser.add_argument("--dt-validate-every", type=int, default=250)
    parser.add_argument("--patience", type=int, default=5, help="validations without gain before stopping")
    parser.add_argument("--episodes", type=int, default=BLOCKS["test"][1][0], help="test-block episodes")
    parser.add_argument("--fits", type=int, nargs="+", default=[0, 1, 2],
                        help="0: the data as stored; N > 0: bootstrap resample N of its episodes")
    parser.add_argument("--out", default=str(experiments.results_dir() / "speed.csv"))
    parser.add_argument("--run", help="resume the run with this id (the CSV's run column): its methods and fits "
                                      "with rows already are skipped; default: a new run")
    args = parser.parse_args(argv)
    run = args.run or time.strftime("%Y%m%d-%H%M%S")

    stored = load_dataset(args.dataset)
    chosen = chosen_tree_settings(stored.dataset_id)
    observation = stored.observations[0].astype(np.float32)
    out = Path(args.out)
    todo = pairs_left(out, run, args.only, args.fits)
    print(f"run {run}: {len(todo)} of {len(args.only) * len(args.fits)} methods x fits to do", flush=True)
    for name, fit_number in todo:
        data = bootstrap_episodes(stored, fit_number)
        policy, budget, steps, stopped, rule = fit(name, data, args, chosen)
        target = start_target(data, rule)
        row = {"run": run, "algorithm": name, "dataset_id": stored.dataset_id, "fit": fit_number, "budget": budget,
               "stopped": stopped, "gradient_steps": steps, "fit_seconds": round(policy.fit_time_, 2),
               **({"target": rule, "start_target": round(target, 1)} if rule else {})}
        repeats = 200 if name == "dt" else 2000
        row["act_us"] = round(1e6 * speed.per_action_seconds(policy, observation, repeats=repeats), 1)
        if name in ("rwdtp", "rcdtp"):
            row["predict_one_row_us"] = round(1e6 * predict_one_row_seconds(policy, observation), 1)
            overhead = speed.evaluation_overhead(policy, data, episodes=10, seed=TEST_SEED)
            row["evaluate_over_simulator"] = round(overhead["ratio"], 2)
        result = evaluate(policy, stored, episodes=args.episodes, seed=TEST_SEED, target_return=target,
                          progress=False)
        d4rl = paper.d4rl_score(stored.dataset_id, result.returns)
        row.update(block="test", episodes=args.episodes, score=round(result.mean_score, 1),
                   score_sem=round(result.score_sem, 1), score_d4rl=round(float(d4rl.mean()), 1),
                   score_d4rl_sem=round(float(d4rl.std(ddof=1) / np.sqrt(len(d4rl))), 1),
                   machine=speed.machine(), date=time.strftime("%Y-%m-%d %H:%M"))
        print(row, flush=True)
        add_row(out, row)
    frame = pd.read_csv(out) if out.exists() else pd.DataFrame(columns=["run"])
    try:
        _, table = speed.summarize_run(frame[frame["dataset_id"] == stored.dataset_id], run)
    except (ValueError, KeyError):
        print(f"run {run} has no rows in {out}")
        return
    print(table[[c for c in ("fits", "fit_seconds", "act_us", "predict_one_row_us", "evaluate_over_simulator",
                             "score", "score_d4rl", "score_d4rl sd over fits", "fit / RWDTP", "act / RWDTP")
                 if c in table]].round(2).to_string())
    print(f"rows added to {args.out}")


if __name__ == "__main__":
    main()

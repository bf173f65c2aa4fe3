"""Experiment grids behind the locomotion notebooks: ``dtp-course reproduce ...``.

Each grid is a list of *cells* (dataset, algorithm, seed, settings). A cell
fits one policy, evaluates it and becomes one CSV row. Rows already in the
CSV are skipped, so a grid that takes hours can be stopped and resumed.

    dtp-course reproduce table1   [--seeds 0 1 2 3 4]   -> results/table1.csv
    dtp-course reproduce delayed  [--seeds ...]         -> results/delayed_rewards.csv
    dtp-course reproduce p-sweep  [--seeds ...]         -> results/p_sweep.csv
    dtp-course reproduce trees    [--seeds ...]         -> results/trees_sweep.csv
    dtp-course reproduce adroit   [--seeds ...]         -> results/adroit.csv
"""

import csv
import json
import os
import platform
import time
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

from .config import REPO_ROOT, pick, quick_mode
from .data import load_dataset
from .evaluate import evaluate
from .policies import RCDTP, RWDTP
from .returns import delay_rewards

ROBOTS = ("halfcheetah", "hopper", "walker2d")
KINDS = ("medium", "medium-replay", "medium-expert", "expert")

# The paper's Table 1 (D4RL v2 data, not ours): normalized score, RWDTP / RCDTP.
PAPER_TABLE1 = {
    ("halfcheetah", "medium"): (42.11, 41.44), ("halfcheetah", "medium-replay"): (40.03, 40.08),
    ("halfcheetah", "medium-expert"): (85.40, 86.22), ("halfcheetah", "expert"): (90.70, 91.24),
    ("hopper", "medium"): (55.01, 61.52), ("hopper", "medium-replay"): (84.10, 83.88),
    ("hopper", "medium-expert"): (111.24, 111.13), ("hopper", "expert"): (111.39, 110.92),
    ("walker2d", "medium"): (79.48, 79.62), ("walker2d", "medium-replay"): (60.96, 75.02),
    ("walker2d", "medium-expert"): (109.16, 85.99), ("walker2d", "expert"): (108.60, 108.15),
}
# The paper's delayed-reward hopper results (RWDTP, RCDTP), all reward at the episode's last step.
PAPER_DELAYED = {"medium": (53.96, 49.78), "medium-replay": (78.89, 52.91),
                 "medium-expert": (110.37, 46.65), "expert": (110.67, 111.92)}

# Locomotion settings of the two policies: the paper's K and D. For RWDTP, gamma = 1 and p = 4 (measured on
# hopper medium-expert, 1 seed: 36.2 at gamma 0.99 / p 1, 37.0 at 0.99 / 4, 66.3 at 1 / 1, 97.5 at 1 / 4).
RWDTP_PARAMS = dict(gamma=1.0, p=4.0, n_estimators=100, max_depth=11)
RCDTP_PARAMS = dict(n_estimators=1000, max_depth=6)
FAST_XGB = dict(max_bin=64)  # see benchmarks/fit_time.py and the README


def results_dir():
    return REPO_ROOT / "results" / ("quick" if quick_mode() else "")


def policy_settings(algorithm, **params):
    """The full settings a cell's policy is built with (defaults of this module, then ``params``)."""
    if algorithm == "rcdtp":
        return {**RCDTP_PARAMS, **FAST_XGB, **params}
    settings = {**RWDTP_PARAMS, **FAST_XGB, **params}
    if algorithm == "dtp-bc":
        settings["p"] = 0.0
    return settings


def make_policy(algorithm, seed, **params):
    """``"rwdtp"``, ``"rcdtp"`` or ``"dtp-bc"`` (RWDTP with p = 0)."""
    Policy = RCDTP if algorithm == "rcdtp" else RWDTP
    return Policy(**policy_settings(algorithm, **params), seed=seed, verbose=False)


def run_cell(dataset, algorithm, seed, episodes, **params):
    """Fit one policy on ``dataset`` and evaluate it: one result row (dict)."""
    policy = make_policy(algorithm, seed, **params)
    policy.fit(dataset)
    result = evaluate(policy, dataset, episodes=episodes, seed=10_000 + seed, progress=False)
    return {"fit_seconds": round(policy.fit_time_, 2), "return_mean": round(result.mean_return, 1),
            "return_std": round(float(np.std(result.returns)), 1), "score": round(result.mean_score, 2),
            "episodes": episodes}


def run_grid(cells, out, progress=True):
    """Run every cell not yet in ``out`` (CSV) and append its row.

    Parameters
    ----------
    cells : list of dict
        Each with ``dataset_id``, ``algorithm``, ``seed`` and optional
        ``rewards`` ("original"/"delayed") and policy settings.
    out : path of the CSV.

    Returns
    -------
    pandas.DataFrame of the whole CSV.
    """
    import pandas as pd

    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    done = set()
    if out.exists():
        done = {row["key"] for row in csv.DictReader(out.open())}
    todo = [cell for cell in cells if _key(cell) not in done]  # the key holds the full settings
    datasets = {}
    machine = f"{platform.machine()} {os.cpu_count()} cores"
    for cell in tqdm(todo, desc=out.stem, unit="run", disable=not progress):
        settings = _settings(cell)
        if cell["dataset_id"] not in datasets:
            datasets = {cell["dataset_id"]: load_dataset(cell["dataset_id"], progress=False)}
        dataset = datasets[cell["dataset_id"]]
        if cell.get("rewards", "original") == "delayed":
            dataset = dataset.with_rewards(delay_rewards(dataset.rewards, dataset.episode_starts))
        row = {"key": _key(cell), **{k: cell.get(k, "") for k in ("dataset_id", "algorithm", "seed", "rewards")},
               "settings": json.dumps(policy_settings(cell["algorithm"], **settings), sort_keys=True),
               **run_cell(dataset, cell["algorithm"], cell["seed"], pick(10, 2), **settings),
               "quick_mode": quick_mode(), "machine": machine,
               "threads": os.environ.get("OMP_NUM_THREADS", os.cpu_count()), "date": time.strftime("%Y-%m-%d")}
        new_file = not out.exists()
        with out.open("a", newline="") as handle:
            writer = csv.DictWriter(handle, fieldnames=list(row))
            if new_file:
                writer.writeheader()
            writer.writerow(row)
    return pd.read_csv(out)


def _settings(cell):
    """The policy settings a cell overrides (everything but what names the cell)."""
    return {k: v for k, v in cell.items() if k not in ("dataset_id", "algorithm", "seed", "rewards")}


def _key(cell):
    return json.dumps({**cell, **policy_settings(cell["algorithm"], **_settings(cell))}, sort_keys=True)


def table1_cells(seeds, robots=ROBOTS, kinds=KINDS, algorithms=("rwdtp", "rcdtp")):
    return [{"dataset_id": f"dtp/{robot}/{kind}-v0", "algorithm": algorithm, "seed": seed}
            for robot in robots for kind in kinds for seed in seeds for algorithm in algorithms]


def delayed_cells(seeds, kinds=KINDS, algorithms=("dtp-bc", "rwdtp", "rcdtp")):
    return [{"dataset_id": f"dtp/hopper/{kind}-v0", "algorithm": algorithm, "seed": seed, "rewards": rewards}
            for kind in kinds for algorithm in algorithms
            for rewards in ("original", "delayed") for seed in seeds]


def p_sweep_cells(seeds, ps=(0, 0.5, 1, 2, 3, 4, 5), kinds=KINDS):
    return [{"dataset_id": f"dtp/walker2d/{kind}-v0", "algorithm": "rwdtp", "seed": seed, "p": float(p)}
            for kind in kinds for p in ps for seed in seeds]


def trees_sweep_cells(seeds, n_estimators=(25, 50, 100, 200), max_depths=(4, 7, 11, 14)):
    return [{"dataset_id": "dtp/walker2d/medium-replay-v0", "algorithm": "rwdtp", "seed": seed,
             "n_estimators": k, "max_depth": d}
            for k in n_estimators for d in max_depths for seed in seeds]


ADROIT_TASKS = ("door", "hammer", "relocate", "pen")


def adroit_cells(seeds, tasks=ADROIT_TASKS, algorithms=("rwdtp", "rcdtp")):
    """Adroit expert-v0: RWDTP with the paper's Adroit K = 50, RCDTP with its defaults."""
    return [{"dataset_id": f"dtp/{task}/expert-v0", "algorithm": algorithm, "seed": seed,
             **({"n_estimators": 50} if algorithm == "rwdtp" else {})}
            for task in tasks for seed in seeds for algorithm in algorithms]


GRIDS = {
    "table1": (table1_cells, "table1.csv"),
    "delayed": (delayed_cells, "delayed_rewards.csv"),
    "p-sweep": (p_sweep_cells, "p_sweep.csv"),
    "trees": (trees_sweep_cells, "trees_sweep.csv"),
    "adroit": (adroit_cells, "adroit.csv"),
}


def summarize(frame, by=("dataset_id", "algorithm")):
    """Mean and std over seeds of ``score`` and ``fit_seconds``."""
    table = frame.groupby(list(by)).agg(score=("score", "mean"), score_std=("score", "std"),
                                        fit_seconds=("fit_seconds", "mean"), seeds=("seed", "nunique"))
    return table.round(2).reset_index()


def table1_with_paper(frame):
    """:func:`summarize` of a table1 CSV plus the paper's score for each cell.

    Returns
    -------
    DataFrame with columns robot, kind, dataset ("hopper medium"...), algorithm,
    score, score_std, fit_seconds, seeds, paper.
    """
    table = summarize(frame)
    parts = table["dataset_id"].str.extract(r"dtp/(?P<robot>[a-z0-9]+)/(?P<kind>[a-z-]+)-v0")
    table = table.join(parts)
    table["dataset"] = table["robot"] + " " + table["kind"]
    column = {"rwdtp": 0, "rcdtp": 1}
    table["paper"] = [PAPER_TABLE1.get((robot, kind), (np.nan, np.nan))[column[algorithm]]
                      if algorithm in column else np.nan
                      for robot, kind, algorithm in zip(table["robot"], table["kind"], table["algorithm"])]
    order = {(robot, kind): i for i, (robot, kind) in enumerate((r, k) for r in ROBOTS for k in KINDS)}
    table["_order"] = [order.get((r, k), 99) for r, k in zip(table["robot"], table["kind"])]
    table = table.sort_values(["_order", "algorithm"], ascending=[True, False]).drop(columns="_order")
    return table[["robot", "kind", "dataset", "algorithm", "score", "score_std", "paper", "fit_seconds", "seeds"]]

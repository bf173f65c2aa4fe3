"""Report tables of the grid CSVs: mean and spread per cell, with the paper's numbers beside ours."""

import json

import numpy as np

from . import paper
from .grids import ADROIT_TASKS, KINDS, KITCHEN_KINDS, MAZES, ROBOTS


def describe_datasets(datasets):
    """One row per dataset, as the data cards give them: steps, episodes, mean / max / top-10 % mean episode
    return, and the mean return on our scale (``score``) and on D4RL's (``score_d4rl``, NaN where D4RL has none).

    Parameters
    ----------
    datasets : iterable of OfflineDataset

    Returns
    -------
    pandas.DataFrame
    """
    import pandas as pd

    rows = []
    for dataset in datasets:
        returns = np.sort(dataset.episode_returns())
        mean = float(returns.mean())
        rows.append({"dataset_id": dataset.dataset_id, "steps": len(dataset), "episodes": dataset.n_episodes,
                     "return_mean": mean, "return_max": float(returns[-1]),
                     "return_top10_mean": float(returns[-max(1, len(returns) // 10):].mean()),
                     "score": float(dataset.normalized_score(mean)),
                     "score_d4rl": float(paper.d4rl_score(dataset.dataset_id, [mean])[0]),
                     "ref_min_score": dataset.ref_min_score, "ref_max_score": dataset.ref_max_score})
    return pd.DataFrame(rows)


def summarize(frame, by=("dataset_id", "algorithm")):
    """Mean and std over seeds of ``score`` (our references), ``score_d4rl`` (D4RL's, where the CSV has it)
    and ``fit_seconds``."""
    extra = {"score_d4rl": ("score_d4rl", "mean")} if "score_d4rl" in frame else {}
    table = frame.groupby(list(by), dropna=False).agg(score=("score", "mean"), score_std=("score", "std"), **extra,
                                        fit_seconds=("fit_seconds", "mean"), seeds=("seed", "nunique"))
    return table.round(2).reset_index()


def summarize_fits(frame, by=("dataset_id", "algorithm")):
    """The held-out protocol's summary of test-block rows: per cell, the mean score over its fits, the std over
    fits (training variance and evaluation noise), the mean standard error over the block's episodes, and counts;
    with ``score_d4rl`` rows, its mean and std over fits too (the two scales have other references, so each
    scale's spread is its own)."""
    test = frame[frame["block"] == "test"] if "block" in frame else frame.iloc[0:0]
    extra = ({"score_d4rl": ("score_d4rl", "mean"), "score_d4rl_std_over_fits": ("score_d4rl", "std")}
             if "score_d4rl" in test else {})
    table = test.groupby(list(by)).agg(score=("score", "mean"), score_std_over_fits=("score", "std"), **extra,
                                       score_sem=("score_sem", "mean"), fits=("fit", "nunique"),
                                       episodes=("episodes", "first"), fit_seconds=("fit_seconds", "mean"))
    return table.reset_index()   # unrounded: a table rounded twice (here, then for display) can flip a digit


# A cell's training budget (neural baselines, critics): quick mode shrinks it, so it is no part of which cell it is.
BUDGET_KEYS = frozenset({"seconds", "steps", "patience", "validate_every", "validate_episodes"})


def _identity(key):
    """A row key (JSON, :func:`~dtp_course.experiments.grid.row_key`) without its fit and its training budget."""
    cell = json.loads(key)
    return json.dumps({k: v for k, v in cell.items() if k != "fit" and k not in BUDGET_KEYS}, sort_keys=True)


def _planned_identities(grid_name, seeds):
    """The identities (:func:`_identity`) of the full-mode grid's cells, built from the committed validation rows."""
    from .grid import committed_results, row_key
    from .grids import GRIDS

    with committed_results():
        cells = GRIDS[grid_name][0](seeds)
    return [_identity(row_key(cell)) for cell in cells]


def planned_rows(grid_name, rows, seeds=(0, 1, 2)):
    """The rows of ``rows`` (a frame read from grid ``grid_name``'s CSV) that belong to one of its planned cells.

    A row belongs when its key matches a cell's but for the fit and the training budget (as in :func:`unfinished`).
    The rest are rows of settings the grid no longer plays, such as a tree size the validation stages have since
    replaced; a lesson that averages by dataset and algorithm must not mix them in.
    """
    if not len(rows):
        return rows
    planned = set(_planned_identities(grid_name, seeds))
    return rows[[_identity(key) in planned for key in rows["key"]]]


def unfinished(grid_name, rows, seeds=(0, 1, 2)):
    """The cells of grid ``grid_name`` that ``rows`` (a frame read from its CSV) does not yet hold in full.

    Returns ``{(dataset_id, label): (fits found, fits planned)}``, empty once the grid is complete; ``label`` is
    the algorithm, with the settings that tell its cells apart where one dataset has several (``"bc (top 0.1)"``).
    The planned cells are the full-mode grid's, built from the committed validation rows. A row counts for a cell
    when its key matches the cell's but for the fit and the training budget (``BUDGET_KEYS``), so quick mode
    (smaller budgets, the same cells) reads the committed CSVs alike, and a row of other settings counts for none.
    """
    from collections import Counter, defaultdict

    planned = Counter(_planned_identities(grid_name, seeds))
    if "block" in rows:
        rows = rows[rows["block"] == "test"]
    found = Counter(_identity(key) for key in rows["key"]) if len(rows) else Counter()
    # per (dataset, algorithm), the settings whose values differ between its cells name them apart
    values = defaultdict(lambda: defaultdict(set))
    for identity in planned:
        cell = json.loads(identity)
        for k, v in cell.items():
            values[(cell["dataset_id"], cell["algorithm"])][k].add(json.dumps(v))
    missing = {}
    for identity, count in planned.items():
        if found[identity] < count:
            cell = json.loads(identity)
            varying = [k for k, v in values[(cell["dataset_id"], cell["algorithm"])].items() if len(v) > 1]
            label = cell["algorithm"] + (f" ({', '.join(f'{k} {cell[k]}' for k in sorted(varying))})" if varying else "")
            missing[(cell["dataset_id"], label)] = (min(found[identity], count), count)
    return missing


def unfinished_note(grid_name, rows, seeds=(0, 1, 2)):
    """One sentence for a lesson: which cells of ``grid_name`` are still running, and that the means shown are
    over the fits run so far; ``""`` once the grid is complete."""
    missing = unfinished(grid_name, rows, seeds)
    if not missing:
        return ""
    names = [f"{dataset_id.split('/', 1)[1].rsplit('-v', 1)[0].replace('/', ' ')} {label}: {found} of {planned}"
             for (dataset_id, label), (found, planned) in missing.items()]
    return (f"`{grid_name}` is still running: {len(missing)} of its cells have fewer fits than planned ("
            + "; ".join(names) + "). Its means in this lesson are over the fits run so far; a cell with one fit has "
            "no spread over fits, so no gap to it counts as beyond the noise.")


def beyond_noise(a, b):
    """True where cell ``a``'s mean score exceeds cell ``b``'s by more than two standard errors of the difference.

    ``a`` and ``b`` are rows of :func:`summarize_fits` (``score``, ``score_std_over_fits``, ``fits``); each cell's
    standard error is its sd over fits divided by the square root of its number of fits.
    """
    import numpy as np

    se = np.hypot(a["score_std_over_fits"] / np.sqrt(a["fits"]), b["score_std_over_fits"] / np.sqrt(b["fits"]))
    return bool(a["score"] - b["score"] > 2 * se)


def with_paper(table, paper_score, order):
    """A :func:`summarize` table with a ``paper`` column, sorted.

    ``paper_score(row)`` gives the paper's score for a row (a dict), NaN where the paper has none;
    ``order(row)`` gives the sort key.
    """
    table = table.copy()
    rows = table.to_dict("records")
    table["paper"] = [paper_score(row) for row in rows]
    table["_order"] = [order(row) for row in rows]
    return table.sort_values("_order").drop(columns="_order").reset_index(drop=True)


def _index(names, name):
    return names.index(name) if name in names else len(names)


def table1_with_paper(frame):
    """:func:`summarize` of a table1 CSV plus the paper's score for each cell.

    Returns
    -------
    DataFrame with columns robot, kind, dataset ("hopper medium"...), algorithm,
    score, score_std, paper, fit_seconds, seeds.
    """
    table = summarize(frame)
    table = table.join(table["dataset_id"].str.extract(r"dtp/(?P<robot>[a-z0-9]+)/(?P<kind>[a-z-]+)-v0"))
    table["dataset"] = table["robot"] + " " + table["kind"]
    table = with_paper(table,
                       lambda row: paper.tree_score(paper.TABLE1.get((row["robot"], row["kind"])), row["algorithm"]),
                       order=lambda row: (_index(ROBOTS, row["robot"]), _index(KINDS, row["kind"]),
                                          row["algorithm"] != "rwdtp", row["algorithm"]))
    return table[["robot", "kind", "dataset", "algorithm", "score", "score_std", "paper", "fit_seconds", "seeds"]]


def maze2d_with_paper(frame):
    """Mean score over seeds per (maze, method) of a maze2d CSV, with the paper's score.

    ``method`` is the algorithm, with the BC share of episodes: ``bc-10``, ``bc-50``, ``bc-100``.

    Returns
    -------
    DataFrame with columns maze, method, score, score_std, paper, fit_seconds, seeds.
    """
    frame = frame.copy()
    tops = [json.loads(s).get("top") for s in frame["settings"]]
    frame["method"] = [f"{a}-{round(100 * t)}" if a == "bc" else a for a, t in zip(frame["algorithm"], tops)]
    frame["maze"] = frame["dataset_id"].str.extract(r"dtp/maze2d/([a-z]+)-v0", expand=False)
    table = summarize(frame, by=("maze", "method"))
    methods = ("rwdtp", "rcdtp", "dtp-bc", "bc-10", "bc-50", "bc-100", "dt")
    table = with_paper(table, lambda row: paper.MAZE2D[row["method"]][MAZES.index(row["maze"])]
                       if row["method"] in paper.MAZE2D and row["maze"] in MAZES else np.nan,
                       order=lambda row: (_index(MAZES, row["maze"]), _index(methods, row["method"])))
    return table[["maze", "method", "score", "score_std", "paper", "fit_seconds", "seeds"]]


def kitchen_with_paper(frame):
    """:func:`summarize` of a kitchen CSV with the paper's score (D4RL data) beside ours.

    Returns
    -------
    DataFrame with columns data, algorithm, score, score_std, paper, fit_seconds, seeds.
    """
    table = summarize(frame)
    table["data"] = table["dataset_id"].str.extract(r"dtp/kitchen/([a-z]+)-v\d+", expand=False)
    table = with_paper(table, lambda row: paper.tree_score(paper.KITCHEN.get(row["data"]), row["algorithm"]),
                       order=lambda row: (_index(KITCHEN_KINDS, row["data"]), row["algorithm"] != "rwdtp"))
    return table[["data", "algorithm", "score", "score_std", "paper", "fit_seconds", "seeds"]]


def adroit_with_paper(frame):
    """:func:`summarize` of an Adroit CSV with the paper's score (D4RL data) beside ours."""
    table = summarize(frame)
    table["task"] = table["dataset_id"].str.extract(r"dtp/([a-z]+)/expert-v\d+", expand=False)
    table = with_paper(table, lambda row: paper.tree_score(paper.ADROIT.get(row["task"]), row["algorithm"]),
                       order=lambda row: (_index(ADROIT_TASKS, row["task"]), row["algorithm"] != "rwdtp"))
    return table[["task", "algorithm", "score", "score_std", "paper", "fit_seconds", "seeds"]]


def maze2d_support_path(maze, block="validation", suffix="", agreement=False):
    """Where lesson 05's support experiment (``dev/experiments/maze2d_rcdtp_support.py``) keeps its plays of
    RCDTP on ``maze`` ("umaze", "medium", "large") and ``block`` ("validation", "test"), or with ``agreement``
    its probe of how far the fits agree; ``suffix`` names a variant (``"_noclock"``, ``"_k16"``, ...). The committed ``results/`` in quick mode too: the experiment runs
    only in full. One place for the names the script writes and the lessons read."""
    from ..config import REPO_ROOT
    from ..errors import InvalidInputError

    if maze not in MAZES or block not in ("validation", "test"):
        raise InvalidInputError(f"no support plays for maze {maze!r} and block {block!r}: mazes {MAZES}, "
                                "blocks 'validation' and 'test'")
    return REPO_ROOT / "results" / (f"maze2d_rcdtp_support{'_agreement' if agreement else ''}"
                                    f"{'_test' if block == 'test' else ''}"
                                    f"{'' if maze == 'umaze' else '_' + maze}{suffix}.csv")


def maze2d_support_plays(maze, block="test"):
    """The support experiment's plays on ``maze`` and ``block``: one row per fit and conditioning ("as the
    grid", "capped at the data", "return and clock capped"), with ``score`` (our scale) and ``score_d4rl``;
    None until the experiment has run there."""
    import pandas as pd

    path = maze2d_support_path(maze, block)
    return pd.read_csv(path) if path.exists() else None

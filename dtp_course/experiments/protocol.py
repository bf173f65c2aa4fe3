"""Choose on validation episodes, report on a disjoint test block: the held-out protocol as two grids.

1. **Validation** (``dtp-course reproduce table1-validation``): every candidate setting of each
   (dataset, algorithm) is fitted on the dataset as stored and evaluated on the validation block
   (env seeds from 20,000,000; 20 episodes). RWDTP's candidates are (gamma, p); RCDTP's are start-target
   rules that read the data alone (quantiles of its episode returns, and one above its best). One RCDTP fit
   serves all its rules: the fit is cached by data and settings, and the rule only changes the evaluation.
2. **Choice** (:func:`choose`): per (dataset, algorithm) the candidate with the best mean validation score;
   ties go to the earlier candidate in the lists below.
3. **Test** (``dtp-course reproduce table1 --seeds 0 1 2``): each chosen setting is fitted on three data
   (fit 0: the dataset as stored; fit k > 0: a bootstrap resample of its episodes, seed k) and evaluated on
   the test block (env seeds from 30,000,000; 50 episodes), which nothing in steps 1-2 looked at. For these
   grids the numbers given to ``--seeds`` are the fits.

DTP-BC (RWDTP with p = 0) is reported beside them at RWDTP's chosen gamma.

The trees' size (K trees of depth D) has a second validation stage, ``table1-size-validation``
(:func:`size_cells`, :func:`choose_size`): at the setting step 2 chose, a smaller and a larger size are fitted
and played on the same validation episodes. The paper's K and D stay unless one of them beats them there by
more than two standard errors of the difference (over the validation episodes): a default that only a clear
gain displaces, so the noise of 20 episodes does not pick the size.
"""

import json
import math

from ..errors import DTPError

ROBOTS = ("halfcheetah", "hopper", "walker2d")
KINDS = ("medium", "medium-replay", "medium-expert", "expert")
DATA_VERSION = "v1"  # the SAC-made sets

RWDTP_CANDIDATES = ({"gamma": 1.0, "p": 1.0}, {"gamma": 1.0, "p": 4.0},
                    {"gamma": 0.99, "p": 1.0}, {"gamma": 0.99, "p": 4.0})
RCDTP_TARGETS = ("q50", "q90", "q100", "q100+10")
CHOICE_KEYS = ("gamma", "p", "n_estimators", "max_depth", "target")
# Stage 2: the trees' size, beside the paper's (settings.TREE_DEFAULTS: RWDTP K = 100, D = 11; RCDTP K = 1000,
# D = 6): one smaller and one larger per policy.
SIZE_CANDIDATES = {"rwdtp": ({"n_estimators": 50, "max_depth": 8}, {"n_estimators": 200, "max_depth": 14}),
                   "rcdtp": ({"n_estimators": 500, "max_depth": 4}, {"n_estimators": 1000, "max_depth": 8})}


def locomotion_ids(robots=ROBOTS, kinds=KINDS):
    return [f"dtp/{robot}/{kind}-{DATA_VERSION}" for robot in robots for kind in kinds]


def _no_base(dataset_id, algorithm):
    return {}


def validation_cells(dataset_ids, rwdtp_candidates=RWDTP_CANDIDATES, rcdtp_targets=RCDTP_TARGETS, base=_no_base):
    """Every candidate of RWDTP and RCDTP on each dataset, on the validation block, fitted on the stored data.

    ``base(dataset_id, algorithm)`` gives the settings a domain fixes (K, D, gamma, ...); the candidates change
    what is chosen (for RWDTP a dict of settings each, for RCDTP a start-target rule each).
    """
    cells = []
    for dataset_id in dataset_ids:
        cell = {"dataset_id": dataset_id, "seed": 0, "block": "validation", "fit": 0}
        cells += [{**cell, "algorithm": "rwdtp", **base(dataset_id, "rwdtp"), **candidate}
                  for candidate in rwdtp_candidates]
        cells += [{**cell, "algorithm": "rcdtp", **base(dataset_id, "rcdtp"), "target": target}
                  for target in rcdtp_targets]
    return cells


def choose(rows, cells, validation_grid="table1-validation"):
    """The chosen overrides of each (dataset, algorithm): the best validation score among ``cells``' rows.

    Parameters
    ----------
    rows : list of dict, the validation CSV's rows
    cells : list of dict, the validation cells (their order breaks ties)
    validation_grid : str, the grid that makes the rows (named in the error when some are missing)

    Returns
    -------
    dict ``{(dataset_id, algorithm): overrides}``; raises DTPError naming what is missing if a cell has no row.
    """
    from .grid import row_key

    scores = {row["key"]: float(row["score"]) for row in rows if row.get("block") == "validation"}
    missing = [cell for cell in cells if row_key(cell) not in scores]
    if missing:
        raise DTPError(f"{len(missing)} of {len(cells)} validation cells have no row yet (first: "
                       f"{missing[0]['dataset_id']} {missing[0]['algorithm']}); run "
                       f"`dtp-course reproduce {validation_grid}` to finish them")
    chosen, best = {}, {}
    for cell in cells:
        group, score = (cell["dataset_id"], cell["algorithm"]), scores[row_key(cell)]
        if group not in best or score > best[group]:
            best[group] = score
            chosen[group] = {k: cell[k] for k in CHOICE_KEYS if k in cell}
    return chosen


def _validation_cell(dataset_id, algorithm, overrides, base=_no_base):
    return {"dataset_id": dataset_id, "seed": 0, "block": "validation", "fit": 0, "algorithm": algorithm,
            **base(dataset_id, algorithm), **overrides}


def size_cells(chosen, candidates=SIZE_CANDIDATES, base=_no_base):
    """Stage 2: each (dataset, algorithm) of ``chosen`` (:func:`choose`) at its chosen setting, with each other
    size of ``candidates[algorithm]`` (``n_estimators``, ``max_depth``), on the validation block."""
    return [_validation_cell(dataset_id, algorithm, {**overrides, **size}, base)
            for (dataset_id, algorithm), overrides in chosen.items() for size in candidates.get(algorithm, ())]


def size_scores(rows, chosen, candidates=SIZE_CANDIDATES, base=_no_base, validation_grid="table1-size-validation"):
    """The validation score of every size of stage 2, per group, the paper's first.

    Parameters
    ----------
    rows : list of dict, the rows of both validation stages (the paper's size's row is stage 1's)
    chosen : dict ``{(dataset_id, algorithm): overrides}`` from :func:`choose`
    candidates, base : as :func:`size_cells` was given them

    Returns
    -------
    dict ``{(dataset_id, algorithm): [entry, ...]}``, each entry a dict: ``size`` (``{}`` for the paper's K
    and D, else a candidate's ``{"n_estimators", "max_depth"}``), ``score`` and ``score_sem`` (our scale; the se
    is 0 if the row has none) and ``score_d4rl`` (NaN if absent). Raises DTPError naming ``validation_grid`` if a
    row is missing.
    """
    from .grid import row_key

    by_key = {row["key"]: row for row in rows if row.get("block") == "validation"}
    cells = size_cells(chosen, candidates, base)
    missing = [cell for cell in cells if row_key(cell) not in by_key]
    if missing:
        raise DTPError(f"{len(missing)} of {len(cells)} size cells have no row yet (first: "
                       f"{missing[0]['dataset_id']} {missing[0]['algorithm']}); run "
                       f"`dtp-course reproduce {validation_grid}` to finish them")
    scores = {}
    for (dataset_id, algorithm), overrides in chosen.items():
        for size in ({}, *candidates.get(algorithm, ())):
            row = by_key[row_key(_validation_cell(dataset_id, algorithm, {**overrides, **size}, base))]
            scores.setdefault((dataset_id, algorithm), []).append(
                {"size": dict(size), "score": float(row["score"]), "score_sem": float(row.get("score_sem") or 0.0),
                 "score_d4rl": float(row["score_d4rl"]) if row.get("score_d4rl") not in (None, "") else math.nan})
    return scores


def choose_size(rows, chosen, candidates=SIZE_CANDIDATES, base=_no_base, validation_grid="table1-size-validation"):
    """``chosen`` with each group's trees' size decided on validation: the paper's stays unless another beats it.

    Parameters: as :func:`size_scores`.

    Returns
    -------
    dict like ``chosen``; a group's overrides gain ``n_estimators`` and ``max_depth`` where a candidate's
    validation score exceeds the paper's by more than twice ``hypot(se, se_paper)`` (the rows' ``score_sem``),
    the best such candidate if several do. Raises DTPError naming the grid if a row is missing.
    """
    decided = {}
    for group, (paper, *others) in size_scores(rows, chosen, candidates, base, validation_grid).items():
        best, size = paper["score"], {}
        for other in others:
            beyond_noise = other["score"] - paper["score"] > 2 * math.hypot(other["score_sem"], paper["score_sem"])
            if beyond_noise and other["score"] > best:
                best, size = other["score"], other["size"]
        decided[group] = {**chosen[group], **size}
    return decided


def trees_size(overrides):
    """The ``n_estimators`` and ``max_depth`` that ``overrides`` sets (none where the paper's size was kept)."""
    return {k: overrides[k] for k in ("n_estimators", "max_depth") if k in overrides}


def test_cells(chosen, fits=(0, 1, 2), with_dtp_bc=True, base=_no_base):
    """The chosen settings on the test block, one cell per fit (and DTP-BC at RWDTP's chosen gamma and trees'
    size, so that the two differ by the weighting alone).

    ``base`` is the one :func:`validation_cells` was given, so a test cell is its validation cell's settings.
    """
    cells = []
    for (dataset_id, algorithm), overrides in chosen.items():
        cell = {"dataset_id": dataset_id, "seed": 0, "block": "test"}
        cells += [{**cell, "algorithm": algorithm, "fit": fit, **base(dataset_id, algorithm), **overrides}
                  for fit in fits]
        if with_dtp_bc and algorithm == "rwdtp":
            cells += [{**cell, "algorithm": "dtp-bc", "fit": fit, **base(dataset_id, "dtp-bc"),
                       "gamma": overrides.get("gamma", base(dataset_id, "rwdtp").get("gamma", 1.0)),
                       **trees_size(overrides)}
                      for fit in fits]
    return cells


def chosen_table(chosen):
    """The choices as rows (for a notebook or a card): dataset, algorithm and the chosen settings as JSON."""
    return [{"dataset_id": d, "algorithm": a, "chosen": json.dumps(o, sort_keys=True)} for (d, a), o in chosen.items()]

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
"""

import json

from ..errors import DTPError

ROBOTS = ("halfcheetah", "hopper", "walker2d")
KINDS = ("medium", "medium-replay", "medium-expert", "expert")
DATA_VERSION = "v1"  # the SAC-made sets

RWDTP_CANDIDATES = ({"gamma": 1.0, "p": 1.0}, {"gamma": 1.0, "p": 4.0},
                    {"gamma": 0.99, "p": 1.0}, {"gamma": 0.99, "p": 4.0})
RCDTP_TARGETS = ("q50", "q90", "q100", "q100+10")
CHOICE_KEYS = ("gamma", "p", "n_estimators", "max_depth", "target")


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


def test_cells(chosen, fits=(0, 1, 2), with_dtp_bc=True, base=_no_base):
    """The chosen settings on the test block, one cell per fit (and DTP-BC at RWDTP's chosen gamma).

    ``base`` is the one :func:`validation_cells` was given, so a test cell is its validation cell's settings.
    """
    cells = []
    for (dataset_id, algorithm), overrides in chosen.items():
        cell = {"dataset_id": dataset_id, "seed": 0, "block": "test"}
        cells += [{**cell, "algorithm": algorithm, "fit": fit, **base(dataset_id, algorithm), **overrides}
                  for fit in fits]
        if with_dtp_bc and algorithm == "rwdtp":
            cells += [{**cell, "algorithm": "dtp-bc", "fit": fit, **base(dataset_id, "dtp-bc"),
                       "gamma": overrides.get("gamma", base(dataset_id, "rwdtp").get("gamma", 1.0))}
                      for fit in fits]
    return cells


def chosen_table(chosen):
    """The choices as rows (for a notebook or a card): dataset, algorithm and the chosen settings as JSON."""
    return [{"dataset_id": d, "algorithm": a, "chosen": json.dumps(o, sort_keys=True)} for (d, a), o in chosen.items()]

"""Fitted tree policies kept on disk, so the grids fit each one only once.

Table 1, the delayed-reward grid, the IQL grid and extra evaluation seeds often
need the same fit: the same trees on the same data. A fit is named by
everything that determines it:

* the data: :func:`dtp_course.dataset.content_hash` of every array the fit
  reads (observations included). RWDTP with p = 0 (behaviour cloning) weighs
  every sample 1, so its rewards are left out: the delayed-reward grid's DTP-BC
  cells share one fit;
* the policy (``"rwdtp"`` / ``"rcdtp"``) and every setting;
* the seed, **only when the settings make XGBoost random** (row or column
  subsampling). Without them XGBoost's ``hist`` method grows the same trees
  whatever the seed;
* :data:`CACHE_VERSION` and the XGBoost version, so a change of either is a new fit.

Files go to ``data/models/`` (quick mode ``data/models-quick/``), beside the
datasets and, like them, git-ignored.
"""

import hashlib
import json
import os
from pathlib import Path

from .config import datasets_root, quick_mode
from .dataset import content_hash
from .errors import CorruptFileError

CACHE_VERSION = 2  # 2: keyed on the data's content hash and the XGBoost version
RANDOM_XGB_PARAMS = ("subsample", "colsample_bytree", "colsample_bylevel", "colsample_bynode")


def seed_matters(settings):
    """True if these XGBoost settings make the fit depend on the seed."""
    return any(float(settings.get(name, 1.0)) < 1.0 for name in RANDOM_XGB_PARAMS)


def models_root():
    """Folder of the cached fits: ``DTP_MODELS_DIR`` if set, else next to the dataset store."""
    if os.environ.get("DTP_MODELS_DIR"):
        return Path(os.environ["DTP_MODELS_DIR"])
    return datasets_root().parent / ("models-quick" if quick_mode() else "models")


def rewards_matter(algorithm, settings):
    """False for RWDTP with p = 0: every weight ``Rtilde ** 0`` is 1, whatever the rewards."""
    return not (algorithm == "rwdtp" and float(settings.get("p", 1.0)) == 0.0)


def fit_path(dataset, algorithm, seed, settings):
    """Where the fit of ``algorithm`` (``"rwdtp"`` / ``"rcdtp"``) with ``settings`` on ``dataset`` is kept."""
    import xgboost

    exclude = () if rewards_matter(algorithm, settings) else ("rewards",)
    name = {"data": content_hash(dataset, exclude=exclude), "dataset_id": dataset.dataset_id,
            "algorithm": algorithm, "settings": settings, "seed": seed if seed_matters(settings) else None,
            "cache_version": CACHE_VERSION, "xgboost": xgboost.__version__}
    digest = hashlib.sha256(json.dumps(name, sort_keys=True).encode()).hexdigest()[:20]
    return models_root() / f"{dataset.dataset_id.replace('/', '_')}-{algorithm}-{digest}.policy.json"


def fit_or_load(policy, dataset, path):
    """``policy.fit(dataset)``, or the same fit read back from ``path`` (:func:`fit_path`) if one was kept.

    ``fit_time_`` of a loaded policy is the time of the original fit.
    """
    from .policies import load_policy

    if path.exists():
        try:
            return load_policy(path, env_id=dataset.env_id)
        except CorruptFileError:
            path.unlink()  # damaged: fit again
    policy.fit(dataset)
    path.parent.mkdir(parents=True, exist_ok=True)
    policy.save(path)  # atomic: a reader never sees half a file
    return policy

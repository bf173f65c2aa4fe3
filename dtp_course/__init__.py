"""dtp-course: decision tree policies (RWDTP, RCDTP) for offline reinforcement learning.

A thin helper package for the course notebooks: Minari dataset loading and
making, return computation, the two policies, evaluation and plots.

Importing the package is cheap: it registers the course's env ids
(:func:`dtp_course.envs.register_envs`) and nothing else; the names below are
imported from their modules on first use (PEP 562), so
``from dtp_course import RWDTP`` costs what ``dtp_course.policies`` costs.

| layer | modules |
|---|---|
| data | ``dataset`` (the container), ``minari_io`` (files), ``store`` (load / make), ``recipes`` |
| makers | ``demonstrators``, ``envs``, ``rollout`` |
| learners | ``returns``, ``policies`` (``trees``, ``fast_trees``), ``guided``, ``baselines`` |
| scoring | ``evaluation``, ``experiments`` (settings, grids, tables), ``fit_cache``, ``plots`` |
"""

import importlib
import os as _os

if not _os.environ.get("DISPLAY"):  # headless (CI, servers): render MuJoCo frames offscreen
    _os.environ.setdefault("MUJOCO_GL", "egl")

from . import envs  # noqa: E402,F401  (registers every dtp/... env id; imports nothing heavy)
from .errors import DTPError  # noqa: E402

__version__ = "0.1.0"

_EXPORTS = {
    "OfflineDataset": "dataset", "top_episodes": "dataset",
    "load_dataset": "store", "make_dataset": "store", "list_datasets": "store",
    "RWDTP": "policies", "RCDTP": "policies", "load_policy": "policies",
    "evaluate": "evaluation", "EvaluationResult": "evaluation",
    "Policy": "protocols", "Demonstrator": "protocols",
}
_SUBMODULES = {"plots", "experiments", "speed", "baselines", "guided", "returns", "policies", "dataset", "store",
               "evaluation", "rollout", "recipes", "demonstrators", "fit_cache", "config", "minari_io", "trees",
               "fast_trees", "protocols"}

__all__ = ["DTPError", *_EXPORTS]


def __getattr__(name):
    if name in _EXPORTS:
        value = getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    elif name in _SUBMODULES:
        value = importlib.import_module(f".{name}", __name__)
    else:
        raise AttributeError(f"module 'dtp_course' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_EXPORTS) | _SUBMODULES)

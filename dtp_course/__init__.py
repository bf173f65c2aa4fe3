"""dtp-course: decision tree policies (RWDTP, RCDTP) for offline reinforcement learning.

A thin helper package for the course notebooks: Minari dataset loading and
making, return computation, the two policies, evaluation and plots.
"""

import contextlib as _contextlib
import io as _io
import os as _os

if not _os.environ.get("DISPLAY"):  # headless (CI, servers): render MuJoCo frames offscreen
    _os.environ.setdefault("MUJOCO_GL", "egl")

with _contextlib.redirect_stderr(_io.StringIO()):
    # gymnasium-robotics prints a notice on import about the *Dense* Adroit rewards, which we do not use
    import gymnasium_robotics as _gymnasium_robotics  # noqa: F401

from . import envs  # registers dtp/Racecar-v0, dtp/Hover-v0, dtp/HoverGoal-v0 (pybullet loads on make)
from .data import OfflineDataset, list_datasets, load_dataset, make_dataset
from .errors import DTPError
from .evaluate import EvaluationResult, evaluate
from .policies import RCDTP, RWDTP, load_policy

__version__ = "0.1.0"

__all__ = [
    "OfflineDataset", "list_datasets", "load_dataset", "make_dataset",
    "RWDTP", "RCDTP", "load_policy",
    "evaluate", "EvaluationResult",
    "DTPError",
]

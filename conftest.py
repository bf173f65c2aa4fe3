"""Quick mode for every pytest run, whatever paths it is given.

``DTP_QUICK=1`` is set before any test or notebook runs, so the notebooks nbval
executes (their kernels inherit this environment) use small datasets, also when
pytest is asked for notebooks only (``pytest notebooks/05_maze2d.ipynb``).
"""

import os

os.environ["DTP_QUICK"] = "1"
os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen rendering for the notebooks that show MuJoCo frames  # no retries against a network we do not have

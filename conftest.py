"""Quick mode for every pytest run, whatever paths it is given.

``DTP_QUICK=1`` is set before any test or notebook runs, so the notebooks nbval
executes (their kernels inherit this environment) use small datasets, also when
pytest is asked for notebooks only (``pytest notebooks/05_maze2d.ipynb``).
"""

import os

os.environ["DTP_QUICK"] = "1"
os.environ.setdefault("HF_HUB_OFFLINE", "1")  # no retries against a network we do not have
os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen rendering for the notebooks that show MuJoCo frames
if os.environ.get("PYTEST_XDIST_WORKER"):
    # pytest-xdist runs one worker per core (pyproject.toml): one thread each for XGBoost, torch and BLAS, or the
    # workers fight over the cores and the trees slow down many times over.
    os.environ.setdefault("OMP_NUM_THREADS", "1")


def pytest_collection_modifyitems(config, items):
    """Mark every item ``notebook`` (an nbval cell) or ``unit`` (a test in tests/), so either runs alone:
    ``pytest -m unit`` or ``pytest -m notebook``."""
    import pytest

    for item in items:
        is_notebook = str(item.fspath).endswith(".ipynb")
        item.add_marker(pytest.mark.notebook if is_notebook else pytest.mark.unit)

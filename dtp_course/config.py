"""Run-wide settings: quick mode and where datasets live.

``DTP_QUICK=1`` shrinks datasets and evaluations so every notebook runs in
CI in under two minutes; it changes sizes, never the code path.

Generated datasets go to ``data/minari/`` in the repository (quick-mode
versions to ``data/minari-quick/``), unless ``MINARI_DATASETS_PATH`` names
another folder (then quick-mode versions go to ``<that folder>-quick``).
"""

import os
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]


def quick_mode() -> bool:
    """True when the environment variable ``DTP_QUICK`` is set to 1/true/yes."""
    return os.environ.get("DTP_QUICK", "").strip().lower() in {"1", "true", "yes"}


def pick(full, quick):
    """Return ``quick`` in quick mode and ``full`` otherwise (sizes only)."""
    return quick if quick_mode() else full


def datasets_root() -> Path:
    """Folder that holds the Minari datasets this run reads and writes."""
    base = os.environ.get("MINARI_DATASETS_PATH")
    if base:
        root = Path(base)
        return root.with_name(root.name + "-quick") if quick_mode() else root
    if (REPO_ROOT / "pyproject.toml").exists():
        return REPO_ROOT / "data" / ("minari-quick" if quick_mode() else "minari")
    # Installed as a plain package: use Minari's own default location.
    root = Path.home() / ".minari" / "datasets"
    return root.with_name("datasets-quick") if quick_mode() else root

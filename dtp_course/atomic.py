"""The one rule for every file the package writes: write beside the target, then ``os.replace``.

    with atomic_target(path) as tmp:
        tmp.write_text(...)          # or np.savez(tmp, ...), open(tmp, "w"), ...

The temporary file sits in the target's folder (so the replace is atomic on one
file system) and is removed if the block fails: an older file at ``path``
survives any failure, and a reader never sees half a file.
"""

import contextlib
import os
from pathlib import Path

__all__ = ["atomic_target"]


@contextlib.contextmanager
def atomic_target(path):
    """Yield a temporary path beside ``path``; on success move it over ``path``, on failure delete it."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)

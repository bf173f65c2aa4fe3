"""One private pybullet physics server per env, opened without pybullet's console chatter.

pybullet prints its build time on import and ``argv[0]=`` on every connect,
from C, straight to file descriptor 1; in a notebook that lands in cell
outputs. ``new_client`` silences that descriptor for the two calls only.
"""

import contextlib
import ctypes
import os
import sys


@contextlib.contextmanager
def _quiet_stdout():
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), 1)
            yield
            ctypes.CDLL(None).fflush(None)  # C's stdout buffer goes to /dev/null too, not to a later cell
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def new_client():
    """A ``BulletClient`` in DIRECT mode (no GUI) with ``pybullet_data`` on its search path."""
    with _quiet_stdout():
        import pybullet
        import pybullet_data
        from pybullet_utils.bullet_client import BulletClient

        client = BulletClient(connection_mode=pybullet.DIRECT)
    client.setAdditionalSearchPath(pybullet_data.getDataPath())
    return client

"""One private pybullet physics server per env, opened without pybullet's console chatter.

pybullet prints its build time on import (to file descriptor 2) and, in some
builds and modes, ``argv[0]=`` on connect (descriptor 1), from C, past
Python's ``sys.stdout``; in a notebook that lands in cell outputs.
``new_client`` silences both descriptors for the two calls only.
"""

import contextlib
import ctypes
import os
import sys


@contextlib.contextmanager
def _quiet_c_output(descriptors=(1, 2)):
    sys.stdout.flush()
    sys.stderr.flush()
    saved = {fd: os.dup(fd) for fd in descriptors}
    try:
        with open(os.devnull, "w") as devnull:
            for fd in descriptors:
                os.dup2(devnull.fileno(), fd)
            yield
            ctypes.CDLL(None).fflush(None)  # C's buffers go to /dev/null too, not to a later cell
    finally:
        for fd, copy in saved.items():
            os.dup2(copy, fd)
            os.close(copy)


def new_client():
    """A ``BulletClient`` in DIRECT mode (no GUI) with ``pybullet_data`` on its search path."""
    with _quiet_c_output():
        import pybullet
        import pybullet_data
        from pybullet_utils.bullet_client import BulletClient

        client = BulletClient(connection_mode=pybullet.DIRECT)
    client.setAdditionalSearchPath(pybullet_data.getDataPath())
    return client

"""PyBullet, connected without its start-up chatter.

When PyBullet is imported and when a client connects, its C code prints ``pybullet build time:
...`` and ``argv[0]=`` to the process's descriptors 1 and 2: the lines land between progress bars
and in every worker's log, and Python's ``sys.stdout`` / ``sys.stderr`` redirection cannot catch
them. Both descriptors are pointed at ``/dev/null`` only for those two moments; a failed import or
connection still raises its exception, and everything PyBullet writes later is kept.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
from collections.abc import Iterator

_LIBC = ctypes.CDLL(None)


@contextlib.contextmanager
def silenced_c_output() -> Iterator[None]:
    """Send what C code writes to descriptors 1 and 2 to /dev/null inside the block."""
    sys.stdout.flush()
    sys.stderr.flush()
    try:
        saved = [os.dup(1), os.dup(2)]
    except OSError:  # no descriptors to silence (some embedded interpreters)
        yield
        return
    try:
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), 1)
            os.dup2(devnull.fileno(), 2)
            yield
    finally:
        _LIBC.fflush(None)  # C stdio buffers what it prints when stdout is a pipe: drop it here
        for fd, copy in zip((1, 2), saved):
            os.dup2(copy, fd)
            os.close(copy)


with silenced_c_output():
    import pybullet
    from pybullet_utils import bullet_client


def connect(gui: bool = False) -> bullet_client.BulletClient:
    """A new PyBullet client (DIRECT, or the GUI), connected quietly."""
    with silenced_c_output():
        return bullet_client.BulletClient(connection_mode=pybullet.GUI if gui else pybullet.DIRECT)


__all__ = ["pybullet", "bullet_client", "connect", "silenced_c_output"]

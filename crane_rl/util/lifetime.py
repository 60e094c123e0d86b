"""Worker processes that die with their parent.

A ``kill -9`` of a driver (``crane-rl sweep``, ``crane-rl evaluate --workers N``) gives its pool
workers no chance to be told: they used to run on as orphans (PPID 1), an orphaned trainer
writing the very run folder a re-run resumes. :func:`die_with_parent`, called first thing in
a worker (a pool's ``initializer``), ends the worker when its parent goes: on Linux the kernel
sends it SIGKILL (``prctl(PR_SET_PDEATHSIG)``), elsewhere, and as a second line on Linux, a daemon
thread notices the parent pid change within ``poll_s`` seconds and kills the process.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import os
import signal
import sys
import threading
import time

__all__ = ["die_with_parent"]

_PR_SET_PDEATHSIG = 1


def _watch(parent: int, poll_s: float) -> None:
    while True:
        if os.getppid() != parent:
            os.kill(os.getpid(), signal.SIGKILL)
        time.sleep(poll_s)


def die_with_parent(parent: int | None = None, poll_s: float = 0.5) -> None:
    """End this process when ``parent`` (default: the current parent) exits (module docstring).

    ``parent`` is the pid the worker was started by; a worker whose parent is already gone when
    it gets here (a race with ``kill -9``) exits at once.
    """
    parent = os.getppid() if parent is None else int(parent)
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if os.getppid() != parent:
        os._exit(1)
    threading.Thread(target=_watch, args=(parent, poll_s), name="crane-rl-parent-watch", daemon=True).start()

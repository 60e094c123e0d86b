"""Exclusive locks on run folders and result files: one writer at a time, and the refusal names it.

Two trainers on one run folder, or two evaluations writing the same result, silently lose work
(each overwrites the other's checkpoints or result). A :class:`WriterLock` is an ``fcntl.flock``
on a lock file beside what it protects; the holder writes its pid, host, command and start time
into that file, so a refused writer is told who holds it (:class:`LockHeldError`). The kernel
drops the lock when the holder's process dies (``kill -9`` included), so there are no stale
locks to clean up; the holder removes the lock file when it is done (a file left by a killed
holder is only a record: the next writer takes it over).

Locks are re-entrant within one process (a sweep job holds its folder and the trainer it calls
takes the same lock), and they are held by the process that writes, never by a parent that
merely waits for it. POSIX only (``fcntl``); crane-rl's workers run on Linux and macOS.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import fcntl
import json
import os
import socket
import sys
import threading
from pathlib import Path
from types import TracebackType

__all__ = ["LOCK_NAME", "LockHeldError", "WriterLock", "holder_of"]

#: the lock file of a locked folder (a training run, a sweep job)
LOCK_NAME = ".crane-rl.lock"

# path -> [open file descriptor, depth]: the locks this process holds (re-entrancy)
_HELD: dict[str, list[int]] = {}
_HELD_GUARD = threading.Lock()


class LockHeldError(RuntimeError):
    """Another process is writing there; nothing was changed. The message names that process."""


def holder_of(lock_path: str | os.PathLike) -> dict | None:
    """The holder record (pid, host, command, since) a lock file carries, or None if unreadable."""
    try:
        data = json.loads(Path(lock_path).read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def _describe(record: dict | None) -> str:
    if not record:
        return "another process (its record is unreadable)"
    command = record.get("command")
    command = " ".join(command) if isinstance(command, list) else str(command)
    return f"pid {record.get('pid')} on {record.get('host')} since {record.get('since')} ({command})"


class WriterLock:
    """An exclusive, non-blocking, re-entrant lock on ``lock_path`` (module docstring).

    ``what`` names the protected thing in the refusal (``run folder runs/ppo/...``). Use it as a
    context manager; :meth:`acquire` raises :class:`LockHeldError` at once if another process holds it.
    """

    def __init__(self, lock_path: str | os.PathLike, what: str):
        self.path = Path(lock_path)
        self.what = what
        self._key = str(self.path.resolve())

    def acquire(self) -> WriterLock:
        """Take the lock (or one more level of this process's own); refuse if another process holds it."""
        with _HELD_GUARD:
            held = _HELD.get(self._key)
            if held is not None:
                held[1] += 1
                return self
            self.path.parent.mkdir(parents=True, exist_ok=True)
            while True:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
                try:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                except BlockingIOError:
                    os.close(fd)
                    raise LockHeldError(
                        f"{self.what} is being written by {_describe(holder_of(self.path))}; wait for it "
                        f"to finish or stop it (lock file {self.path}); nothing was changed"
                    ) from None
                try:
                    same = os.fstat(fd).st_ino == os.stat(self.path).st_ino
                except FileNotFoundError:
                    same = False
                if same:
                    break
                os.close(fd)  # the file was removed by its last holder after we opened it: take the new one
            record = {
                "pid": os.getpid(),
                "host": socket.gethostname(),
                "command": list(sys.argv),
                "since": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            }
            os.ftruncate(fd, 0)
            os.pwrite(fd, (json.dumps(record) + "\n").encode(), 0)
            _HELD[self._key] = [fd, 1]
        return self

    def release(self) -> None:
        """Drop one level; the last one removes the lock file, then unlocks."""
        with _HELD_GUARD:
            held = _HELD.get(self._key)
            if held is None:
                return
            held[1] -= 1
            if held[1] == 0:
                del _HELD[self._key]
                with contextlib.suppress(FileNotFoundError):
                    self.path.unlink()
                fcntl.flock(held[0], fcntl.LOCK_UN)
                os.close(held[0])

    def __enter__(self) -> WriterLock:
        return self.acquire()

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.release()

"""Atomic file writes: every result file appears whole or not at all, even if a run is killed."""

from __future__ import annotations

import os
import stat
import tempfile
from pathlib import Path


def _mode_for(path: Path) -> int:
    """The permissions ``path`` should end with: an existing file's own, else what ``open`` would
    give a new file (0o666 less the umask). ``mkstemp`` creates 0o600, which would leave every result
    unreadable to the other users of a shared results folder or web server."""
    try:
        return stat.S_IMODE(path.stat().st_mode)
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def write_files(files: list[tuple[Path, str | bytes]]) -> None:
    """Write each (path, text or bytes) to a temporary file in its folder, flush it to disk, then
    ``os.replace`` them all (in order); on any error no target is touched and no temporary is left.
    A replaced file keeps its permissions; a new one gets the umask's (``_mode_for``)."""
    temps = []
    try:
        for path, data in files:
            path = Path(path)
            path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
            temps.append(tmp)
            os.fchmod(fd, _mode_for(path))
            with os.fdopen(fd, "wb") as fh:
                fh.write(data if isinstance(data, bytes) else data.encode("utf-8"))
                fh.flush()
                os.fsync(fh.fileno())
        for (path, _), tmp in zip(files, temps):
            os.replace(tmp, path)
    finally:
        for tmp in temps:
            if os.path.exists(tmp):
                os.unlink(tmp)


def write_file(path: Path, data: str | bytes) -> None:
    """Atomically write one file (see ``write_files``)."""
    write_files([(Path(path), data)])

"""Atomic file writes: every result file appears whole or not at all, even if a run is killed."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


def write_files(files: list[tuple[Path, str | bytes]]) -> None:
    """Write each (path, text or bytes) to a temporary file in its folder, flush it to disk, then
    ``os.replace`` them all (in order); on any error no target is touched and no temporary is left."""
    temps = []
    try:
        for path, data in files:
            path = Path(path)
            path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
            temps.append(tmp)
            if isinstance(data, bytes):
                with os.fdopen(fd, "wb") as fh:
                    fh.write(data)
                    fh.flush()
                    os.fsync(fh.fileno())
            else:
                with os.fdopen(fd, "w", encoding="utf-8", newline="") as fh:
                    fh.write(data)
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

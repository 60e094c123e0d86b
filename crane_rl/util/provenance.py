"""The git state of the crane_rl checkout, for the provenance of every result file."""

from __future__ import annotations

import subprocess
from pathlib import Path


def _git(*args: str) -> str | None:
    try:
        out = subprocess.run(
            ["git", *args], cwd=Path(__file__).resolve().parent, capture_output=True, text=True, timeout=10
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def git_state() -> tuple[str | None, bool | None]:
    """``(commit, dirty)`` of the checkout that holds crane_rl; ``(None, None)`` outside one.

    Dirty means uncommitted edits to tracked files outside ``results/``: untracked files and the
    outputs under results/ being rewritten (tools/evaluate_all.sh) are not code.
    """
    commit = _git("rev-parse", "HEAD")
    if not commit:
        return None, None
    status = _git("status", "--porcelain", "--untracked-files=no", "--", ":(top,exclude)results")
    return commit, (bool(status) if status is not None else None)

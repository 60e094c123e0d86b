"""Provenance of every file crane-rl writes: which code, on which libraries, made it.

One builder (:func:`provenance`) serves evaluation results, training runs and the reports, so
every file names the package version under the same key (``crane_rl_version``) and a reader
never has to know which command wrote it.
"""

from __future__ import annotations

import datetime as _dt
import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path
from typing import Any

#: the libraries whose versions can change a number crane-rl publishes (import name -> distribution)
LIBRARIES = {
    "numpy": "numpy",
    "scipy": "scipy",
    "pandas": "pandas",
    "gymnasium": "gymnasium",
    "pybullet": "pybullet",
    "torch": "torch",
    "stable_baselines3": "stable-baselines3",
    "pyyaml": "pyyaml",
}


def package_version() -> str:
    """The installed crane-rl distribution's version (pyproject.toml is its one source)."""
    try:
        return metadata.version("crane-rl")
    except metadata.PackageNotFoundError:  # running from an uninstalled source tree
        return "0+unknown"


def library_versions() -> dict[str, str | None]:
    """Versions of :data:`LIBRARIES`; ``None`` for one that is not installed."""
    versions: dict[str, str | None] = {}
    for name, dist in LIBRARIES.items():
        try:
            versions[name] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return versions


def numpy_simd() -> list[str] | None:
    """The SIMD targets numpy dispatches to on this CPU (e.g. ``["X86_V3"]`` on an AVX2 machine,
    ``[..., "AVX512_SKX"]`` on an AVX-512 one); None where numpy does not say.

    Why it is recorded: numpy picks its kernels by the CPU at run time, and kernels of different
    widths round differently in the last bit, so a result is bit-exact only on a CPU with the same
    targets (README, "Reproducibility"). A reader comparing two results can tell the machines apart.
    """
    try:
        from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__  # noqa: PLC0415 - private, may move
    except ImportError:
        return None
    return [target for target in __cpu_dispatch__ if __cpu_features__.get(target)]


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


def provenance(**extra: Any) -> dict[str, Any]:
    """Package version, git state, interpreter, platform, library versions, time and command line.

    :param extra: fields of the writer's own (a seed, the metric hash, a source hash), added last.
    """
    commit, dirty = git_state()
    return {
        "package": "crane-rl",
        "crane_rl_version": package_version(),
        "git_commit": commit,
        "git_dirty": dirty,
        "timestamp": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "command": list(sys.argv),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "numpy_simd": numpy_simd(),
        "libraries": library_versions(),
        **extra,
    }

"""A run's validation-score log (``scores.csv``) and its model selection (``best/selection.json``).

Why a file of its own: the learning curves in the benchmark's score (``crane-rl curves``) and the
campaign's plateau rule read it, and a resumed run must continue it, not restart it. One row per
validation: ``env_steps, wall_s, iqm_score, mean_score, mean_return, episodes``; ``wall_s`` is
the training's wall-clock seconds summed over its segments (a resume continues from the last row
kept, so the time between that row and a kill is not counted). The whole file is rewritten
atomically at every row (``crane_rl.util.atomic``), so a kill at any line leaves the previous,
complete log. A resume from a checkpoint at T drops the rows after T (their policies were lost
with the kill; the resumed run scores its own).
"""

from __future__ import annotations

import csv
import io
import json
from dataclasses import asdict, dataclass
from pathlib import Path

from crane_rl.util.atomic import write_file

__all__ = [
    "COLUMNS",
    "SCORE_LOG",
    "SELECTION_FILE",
    "Plateau",
    "ScoreRow",
    "plateau",
    "read_scores",
    "read_selection",
    "write_scores",
]

SCORE_LOG = "scores.csv"
#: beside the selected model (``best/``): which step and score it was selected at, and by what
SELECTION_FILE = "selection.json"
COLUMNS = ("env_steps", "wall_s", "iqm_score", "mean_score", "mean_return", "episodes")


@dataclass(frozen=True)
class ScoreRow:
    env_steps: int
    wall_s: float
    iqm_score: float
    mean_score: float
    mean_return: float
    episodes: int


def write_scores(path: Path, rows: list[ScoreRow]) -> None:
    """Rewrite the whole log atomically."""
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: repr(v) if isinstance(v, float) else v for k, v in asdict(row).items()})
    write_file(Path(path), buf.getvalue())


def read_scores(path: Path) -> list[ScoreRow]:
    """The rows of a log (none when it does not exist); a malformed log is a ValueError naming it."""
    path = Path(path)
    if not path.exists():
        return []
    with path.open(newline="") as fh:
        reader = csv.DictReader(fh)
        if tuple(reader.fieldnames or ()) != COLUMNS:
            raise ValueError(f"{path}: columns {reader.fieldnames} are not {list(COLUMNS)}")
        try:
            return [
                ScoreRow(int(r["env_steps"]), float(r["wall_s"]), float(r["iqm_score"]), float(r["mean_score"]),
                         float(r["mean_return"]), int(r["episodes"]))
                for r in reader
            ]  # fmt: skip
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{path}: unreadable row ({exc})") from None


def read_selection(folder: Path) -> dict | None:
    """``selection.json`` of a model folder (``best/``), or None."""
    path = Path(folder) / SELECTION_FILE
    return json.loads(path.read_text()) if path.is_file() else None


@dataclass(frozen=True)
class Plateau:
    """The campaign's stopping rule on one log (:func:`plateau`)."""

    reached: bool
    improvement: float
    """best score's gain over the last fifth of the steps, relative (see :func:`plateau`)"""
    env_steps: int


def plateau(rows: list[ScoreRow], min_steps: int, fraction: float = 0.2, tolerance: float = 0.02) -> Plateau:
    """Whether a run has plateaued (issue 15): at least ``min_steps`` env steps, and the best IQM
    score improved by less than ``tolerance`` over the last ``fraction`` of the steps.

    The gain is ``(best - best before the window) / max(|best before the window|, 1)``: relative
    at and above DPF's level (1), on the score's own scale below it (where 2% of a score near 0
    would be no threshold at all)."""
    if not rows:
        return Plateau(False, float("inf"), 0)
    last = rows[-1].env_steps
    before = [r.iqm_score for r in rows if r.env_steps <= (1.0 - fraction) * last]
    best = max(r.iqm_score for r in rows)
    if not before:
        return Plateau(False, float("inf"), last)
    gain = (best - max(before)) / max(abs(max(before)), 1.0)
    return Plateau(last >= min_steps and gain < tolerance, gain, last)

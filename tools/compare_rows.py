"""How far one set of leaderboard rows is from another, episode by episode (issue 15's rows on one commit).

    python tools/compare_rows.py OLD_EVAL NEW_EVAL [--commit PREFIX] [--columns rms_sway_deg tracking_rms_m ...]

For every ``<suite>/<run>.csv`` present in both ``results/v1/eval``-style folders (only the NEW rows whose
JSON provenance names a commit starting with ``--commit``, if given), pairs the episodes by ``scenario_id``
and reports the largest relative difference per column (``|new - old| / max(|old|, 1e-9)``), then a
summary: how many rows are identical in every metric, and the worst row per column. A row whose
scenarios differ is reported as such, not compared. Used to show that the re-evaluation of every row on one
commit reproduces the rows it replaces (``results/v1/one_commit.md``).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

DEFAULT_COLUMNS = ("rms_sway_deg", "tracking_rms_m", "sign_changes_per_s", "workability", "episode_return")
#: how a row names its run, not what its episodes measured (a row made with ``--seed-label`` records its seed here)
IDENTITY_COLUMNS = ("run", "label", "seed_label", "policy", "suite")


def row_difference(old_csv: Path, new_csv: Path, columns: tuple[str, ...]) -> dict[str, float] | str:
    """Largest relative difference per column (and ``"every metric"``: all numeric columns but the run's
    identity), or why the rows cannot be paired."""
    old = pd.read_csv(old_csv).set_index("scenario_id").sort_index()
    new = pd.read_csv(new_csv).set_index("scenario_id").sort_index()
    if not old.index.equals(new.index):
        return "different scenarios"
    numeric = [c for c in old.columns if old[c].dtype.kind in "fi" and c in new.columns and c not in IDENTITY_COLUMNS]

    def worst(cols: list[str]) -> float:
        a, b = new[cols].to_numpy(float), old[cols].to_numpy(float)
        both_nan = np.isnan(a) & np.isnan(b)
        diff = np.where(both_nan, 0.0, np.abs(a - b) / np.maximum(np.abs(b), 1e-9))
        return float(np.nan_to_num(diff, nan=np.inf).max()) if diff.size else 0.0

    result = {c: worst([c]) for c in columns if c in numeric}
    result["every metric"] = worst(numeric)
    return result


def compare(old_eval: Path, new_eval: Path, commit: str | None, columns: tuple[str, ...]) -> list[tuple[str, object]]:
    """(``suite/run``, difference or reason) for every row of ``new_eval`` that ``old_eval`` also has."""
    found = []
    for new_json in sorted(new_eval.glob("*/*.json")):
        name = f"{new_json.parent.name}/{new_json.stem}"
        old_csv = old_eval / new_json.parent.name / f"{new_json.stem}.csv"
        if commit is not None:
            provenance = json.loads(new_json.read_text()).get("provenance") or {}
            if not str(provenance.get("git_commit") or "").startswith(commit):
                continue
        if not old_csv.is_file() or not new_json.with_suffix(".csv").is_file():
            found.append((name, "missing on one side"))
            continue
        found.append((name, row_difference(old_csv, new_json.with_suffix(".csv"), columns)))
    return found


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("old_eval", type=Path)
    parser.add_argument("new_eval", type=Path)
    parser.add_argument("--commit", help="compare only the NEW rows made at a commit starting with this")
    parser.add_argument("--columns", nargs="+", default=list(DEFAULT_COLUMNS))
    args = parser.parse_args(argv)
    columns = tuple(args.columns)
    found = compare(args.old_eval, args.new_eval, args.commit, columns)
    if not found:
        print("compare_rows: no row to compare", file=sys.stderr)
        return 1
    header = ["row", *columns, "every metric"]
    print("| " + " | ".join(header) + " |\n|" + "---|" * len(header))
    for name, diff in found:
        cells = [diff.get(c, float("nan")) for c in (*columns, "every metric")] if isinstance(diff, dict) else None
        print(f"| {name} | " + (" | ".join(f"{v:.1e}" for v in cells) if cells else diff) + " |")
    compared = [d for _, d in found if isinstance(d, dict)]
    identical = sum(d["every metric"] == 0 for d in compared)
    print(f"\n{len(found)} rows: {len(compared)} compared, {identical} identical in every metric")
    for column in (*columns, "every metric"):
        values = [(d[column], n) for n, d in found if isinstance(d, dict) and column in d]
        if values:
            value, name = max(values)
            print(f"largest relative difference in {column}: {value:.1e} ({name})")
    return 0


if __name__ == "__main__":
    sys.exit(main())

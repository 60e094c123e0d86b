"""Is a leaderboard row already the current commit's? Exit 0 if so, 1 if it must be (re-)evaluated.

    python tools/row_at_commit.py POLICY SUITE [--out results/v1/eval]
    python tools/row_at_commit.py --tally COMMIT [--out results/v1/eval]   # rows per suite made at COMMIT

``tools/evaluate_all.sh --resume`` asks this before each row, so that re-evaluating every published row
on one commit (issue 15's "all rows on one commit", many CPU-hours) can be spread over sessions: a row
counts as done when ``<out>/<SUITE>/<run>.json`` (the run named as ``crane-rl evaluate`` names it) is
complete, covers the whole suite, its CSV is there, and its provenance names this checkout's commit with
no uncommitted code. Anything else (missing, partial, another commit, a dirty checkout, unreadable) is
re-run: nothing read back is trusted further than that.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from crane_rl.evaluation.evaluate import default_label
from crane_rl.util.provenance import git_state


def row_is_current(policy: str, suite: str, out: Path) -> tuple[bool, str]:
    """(current?, why) for the row of ``policy`` on ``suite`` under ``out``."""
    commit, dirty = git_state()
    if commit is None or dirty is not False:
        return False, "this checkout's commit is unknown or has uncommitted code"
    row = out / suite / f"{default_label(policy)}.json"
    try:
        summary = json.loads(row.read_text())
    except (OSError, ValueError) as exc:
        return False, f"{row}: {type(exc).__name__}"
    if not isinstance(summary, dict):
        return False, f"{row}: not a result"
    provenance = summary.get("provenance") or {}
    if not (summary.get("complete") is True and summary.get("n_episodes") == summary.get("n_scenarios_suite")):
        return False, f"{row}: partial"
    if not row.with_suffix(".csv").is_file():
        return False, f"{row}: its CSV is missing"
    if provenance.get("git_commit") != commit or provenance.get("git_dirty") is not False:
        return False, f"{row}: from {str(provenance.get('git_commit'))[:8]}, not {commit[:8]}"
    return True, f"{row}: at {commit[:8]}"


def tally(commit: str, out: Path) -> dict[str, tuple[int, int]]:
    """Per suite folder of ``out``: (complete rows whose provenance names a commit starting with ``commit``,
    rows)."""
    counts: dict[str, tuple[int, int]] = {}
    for row in sorted(out.glob("*/*.json")):
        try:
            summary = json.loads(row.read_text())
            made = str((summary.get("provenance") or {}).get("git_commit") or "")
            done = summary.get("complete") is True and made.startswith(commit)
        except (OSError, ValueError, AttributeError):
            done = False
        at, total = counts.get(row.parent.name, (0, 0))
        counts[row.parent.name] = (at + done, total + 1)
    return counts


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("policy", nargs="?")
    parser.add_argument("suite", nargs="?")
    parser.add_argument("--tally", metavar="COMMIT", help="count the rows made at COMMIT (a prefix), per suite")
    parser.add_argument("--out", type=Path, default=Path("results/v1/eval"))
    args = parser.parse_args(argv)
    if args.tally:
        counts = tally(args.tally, args.out)
        for suite, (at, total) in counts.items():
            print(f"{suite}: {at} of {total} rows at {args.tally}")
        at, total = sum(a for a, _ in counts.values()), sum(t for _, t in counts.values())
        print(f"all: {at} of {total} rows at {args.tally}")
        return 0 if total and at == total else 1
    if not (args.policy and args.suite):
        parser.error("POLICY and SUITE are required (or --tally COMMIT)")
    current, why = row_is_current(args.policy, args.suite, args.out)
    print(why)
    return 0 if current else 1


if __name__ == "__main__":
    sys.exit(main())

"""A candidate's seeds pooled on one suite beside the committed references and entries (issue 15).

    python tools/val_pool.py SUITE ROWS [ROWS ...] [--entries ENTRY ...] [--results results/v1/eval]

A sweep evaluates each selected model on the val suite (``<sweep out>/eval/<suite>/<label>-seed<N>.json``,
or the copies under ``results/campaign/<entry>/seed<N>/``); the campaign's rules (results/campaign/PLAN.md)
decide on those rows pooled over the seeds, against the committed rows of zero, DPF, tuned DPF and the
entry the candidate must beat. This puts them in one scratch results folder (the rows are copied as
they are: renaming one would change its checked CSV), builds the leaderboard there with the same checks
and bootstrap as ``crane-rl leaderboard``, prints the suite's rows (with each seed's own IQM), and deletes
the folder.

ROWS: evaluation summaries (``.json``, their CSVs beside them) or folders searched for them; only
those on SUITE are used. ``--entries``: committed entries (``results/v1/eval/SUITE/<entry>-seed<N>``)
to put beside them; zero, DPF and tuned DPF are always there (the score's anchors).
"""

from __future__ import annotations

import argparse
import json
import shutil
import tempfile
from pathlib import Path

import numpy as np

from crane_rl.evaluation.leaderboard import LeaderboardError, build_leaderboard
from crane_rl.scoring import stats

REFERENCES = ("zero", "dpf", "dpf-tuned")


def _summaries(paths: list[str], suite: str) -> list[Path]:
    found = []
    for path in map(Path, paths):
        candidates = sorted(path.rglob("*.json")) if path.is_dir() else [path]
        for p in candidates:
            try:
                data = json.loads(p.read_text())
            except (OSError, ValueError) as exc:
                raise SystemExit(f"{p}: not a readable evaluation summary ({exc})") from None
            if (
                isinstance(data, dict)
                and data.get("format", "").startswith("crane-rl-eval/")
                and data.get("suite") == suite
            ):
                found.append(p)
    return found


def _copy_run(summary: Path, into: Path) -> None:
    """A summary and the CSV it names, under the summary's own file name (the run's name). A missing file
    or a CSV name that leaves the summary's folder is refused by name; the rows' contents are the
    leaderboard's to check."""
    try:
        csv_name = json.loads(summary.read_text()).get("csv", summary.with_suffix(".csv").name)
    except (OSError, ValueError, AttributeError) as exc:
        raise SystemExit(f"{summary}: not a readable evaluation summary ({exc})") from None
    if not isinstance(csv_name, str) or Path(csv_name).name != csv_name:
        raise SystemExit(f"{summary}: its 'csv' entry {csv_name!r} is not a file name beside it")
    if not (summary.parent / csv_name).is_file():
        raise SystemExit(f"{summary}: the CSV it names, {summary.parent / csv_name}, is missing")
    if (into / summary.name).exists():
        raise SystemExit(f"two rows named {summary.stem} (one is {summary}): pass each candidate's rows once")
    shutil.copy2(summary, into / summary.name)
    shutil.copy2(summary.parent / csv_name, into / csv_name)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("suite")
    p.add_argument("rows", nargs="+", help="evaluation summaries or folders holding them")
    p.add_argument("--entries", nargs="*", default=[], help="committed entries to put beside them")
    p.add_argument("--results", default="results/v1/eval", help="where the committed rows are")
    p.add_argument("--n-boot", type=int, default=2000)
    args = p.parse_args(argv)
    committed = Path(args.results) / args.suite
    rows = _summaries(args.rows, args.suite)
    if not rows:
        raise SystemExit(f"no evaluation summary on {args.suite} under {args.rows}")
    with tempfile.TemporaryDirectory(prefix="val_pool_") as tmp:
        scratch = Path(tmp) / "eval" / args.suite
        scratch.mkdir(parents=True)
        for name in REFERENCES:
            _copy_run(committed / f"{name}.json", scratch)
        for entry in args.entries:
            seeds = sorted(committed.glob(f"{entry}-seed*.json"))
            if not seeds:
                raise SystemExit(f"no committed rows of {entry!r} in {committed}")
            for summary in seeds:
                _copy_run(summary, scratch)
        for summary in rows:
            _copy_run(summary, scratch)
        try:
            board = build_leaderboard(Path(tmp) / "eval", out_dir=None, n_boot=args.n_boot, plots=False)
        except LeaderboardError as exc:  # a row the leaderboard would refuse (tampered, partial, stale)
            raise SystemExit(f"val_pool: {exc}") from None
    print(
        "| entry | seeds | IQM score [95% CI] | per seed | IQM - tuned DPF [paired 95% CI] | failed | "
        "median tracking (m) | sign changes / s |\n|---|---|---|---|---|---|---|---|"
    )
    for r in board["rows"]:
        per_seed = " / ".join(
            f"{x:.3f}" for x in np.atleast_1d(stats.iqm(board["scores"][args.suite][r["entry"]], axis=1))
        )
        print(
            f"| {r['entry']} | {r['seeds']} | {r['iqm_score']:.3f} [{r['ci_low']:.3f}, {r['ci_high']:.3f}] | {per_seed} | "
            f"{r['iqm_diff_vs_dpf_tuned']:+.3f} [{r['diff_tuned_ci_low']:+.3f}, {r['diff_tuned_ci_high']:+.3f}] | "
            f"{r['n_failed']}/{r['n_episodes']} | {r['median_tracking_rms_m']:.3f} | {r['median_sign_changes_per_s']:.2f} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

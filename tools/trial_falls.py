"""How far each trial of an Optuna study fell from its best validation by its last one.

    python tools/trial_falls.py STUDY_DIR/trials.csv [--params n_steps n_epochs ...] [--by n_steps]

A ``crane-rl tune`` trial's value is its best val score, so a trial that peaks and falls (the ship's
PPO from scratch does) scores like one that holds its level; the study's objective cannot see the fall.
This reads the validations each trial recorded (``trials.csv``'s ``intermediate_values_<steps>``
columns) and prints, per complete or pruned trial with at least ``--min-evals`` of them (a trial pruned
late has a real curve: the median pruner stops a falling trial at its last validations), its state, the
best score and its env step, the last score and the fall (best - last), beside the hyperparameters named
by ``--params``;
``--by PARAM`` adds the median fall and the count of trials per value of one of them. A table to read,
not a test: which settings fall is a hypothesis for a longer run to check.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd

PREFIX = "intermediate_values_"


def falls(trials: pd.DataFrame, params: list[str], min_evals: int = 3) -> pd.DataFrame:
    """One row per complete or pruned trial with >= ``min_evals`` validations: state, best, best_at, last,
    fall, params."""
    absent = [c for c in ("number", "state") if c not in trials.columns]
    if absent:
        raise ValueError(f"not a study's trials table: no {absent[0]!r} column")
    curve_cols = sorted((c for c in trials.columns if c.startswith(PREFIX)), key=lambda c: int(c[len(PREFIX) :]))
    missing = [p for p in params if f"params_{p}" not in trials.columns]
    if missing:
        raise ValueError(f"trials.csv has no parameter {missing[0]!r} (its params: {_param_names(trials)})")
    rows = []
    for _, trial in trials[trials.state.isin(("COMPLETE", "PRUNED"))].iterrows():
        curve = [(int(c[len(PREFIX) :]), float(trial[c])) for c in curve_cols if pd.notna(trial[c])]
        if len(curve) < min_evals:
            continue
        best_at, best = max(curve, key=lambda step_score: step_score[1])
        last = curve[-1][1]
        row = {"trial": int(trial["number"]), "state": trial["state"], "best": best, "best_at": best_at, "last": last}
        row["fall"] = best - last
        rows.append(row | {p: trial[f"params_{p}"] for p in params})
    return pd.DataFrame(rows, columns=["trial", "state", "best", "best_at", "last", "fall", *params])


def _param_names(trials: pd.DataFrame) -> str:
    return ", ".join(c.removeprefix("params_") for c in trials.columns if c.startswith("params_"))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("trials_csv", type=Path, help="a study's trials.csv (crane-rl tune --export-only writes it)")
    parser.add_argument("--params", nargs="*", default=[], help="hyperparameters to show beside each trial")
    parser.add_argument("--by", help="one of --params: median fall and trial count per value")
    parser.add_argument("--min-evals", type=int, default=3, help="validations a trial needs to count (default 3)")
    args = parser.parse_args(argv)
    if not args.trials_csv.is_file():
        print(f"error: {args.trials_csv} is not a file", file=sys.stderr)
        return 2
    params = args.params + ([args.by] if args.by and args.by not in args.params else [])
    try:
        table = falls(pd.read_csv(args.trials_csv), params, args.min_evals)
    except ValueError as exc:  # pandas' parse errors are ValueErrors too
        print(f"error: {args.trials_csv}: {exc}", file=sys.stderr)
        return 2
    print(table.to_string(index=False, float_format=lambda x: f"{x:.4g}"))
    if args.by:
        grouped = table.groupby(args.by)["fall"].agg(["median", "count"])
        print(f"\nfall by {args.by}:\n{grouped.to_string(float_format=lambda x: f'{x:.3g}')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

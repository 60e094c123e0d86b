"""The paired IQM difference of one leaderboard entry from any other, per suite (issue 15).

    python tools/paired_difference.py ENTRY OTHER [SUITE ...] [--results results/v1/eval]

The leaderboard compares every entry with tuned DPF; a residual entry's own question is what its
learned part adds to its base (e.g. ``ppo-residual-lqr-filtered`` against ``lqr``). This reads the
same checked results and score matrices as ``crane-rl leaderboard`` (``suite_table``) and prints
``IQM(ENTRY) - IQM(OTHER)`` with the same paired bootstrap (``crane_rl.scoring.stats``; its own random
draws, so an interval end can differ from the leaderboard's in the third decimal), for every
suite holding both (or the suites named).
"""

from __future__ import annotations

import argparse

import numpy as np

from crane_rl.evaluation.leaderboard.runs import collect
from crane_rl.evaluation.leaderboard.table import suite_table
from crane_rl.scoring import stats


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("entry")
    p.add_argument("other")
    p.add_argument("suites", nargs="*")
    p.add_argument("--results", default="results/v1/eval")
    p.add_argument("--n-boot", type=int, default=2000)
    args = p.parse_args(argv)
    print(f"| suite | IQM {args.entry} | IQM {args.other} | difference [paired 95% CI] |\n|---|---|---|---|")
    for suite, runs in sorted(collect(args.results).items()):
        if args.suites and suite not in args.suites:
            continue
        scores = suite_table(suite, runs, n_boot=1, seed=0).scores  # only its score matrices are read
        if args.entry not in scores or args.other not in scores:
            continue
        x, y = scores[args.entry], scores[args.other]
        d, lo, hi = stats.paired_difference_ci(x, y, "iqm", n_boot=args.n_boot, rng=np.random.default_rng(0))
        print(f"| {suite} | {stats.iqm(x):.4f} | {stats.iqm(y):.4f} | {d:+.4f} [{lo:+.4f}, {hi:+.4f}] |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

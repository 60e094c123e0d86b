"""Where the campaign's runs stand: steps, best and last v1 val score, and the plateau rule (issue 15).

Why: the campaign's runs are stopped and resumed across sessions; this says which seeds are done
(plateaued at their minimum budget), which to resume, and what they score, from the runs' own
``scores.csv`` (:mod:`crane_rl.baselines.score_log`), without loading a model.

Usage (from the repository root)::

    python tools/campaign_status.py [ROOT ...]   # default: runs/campaign

The minimum budget is 5e6 env steps for PPO-family runs and 5e5 for SAC (PLAN.md).
"""

from __future__ import annotations

import sys
from pathlib import Path

from crane_rl.baselines.score_log import SCORE_LOG, plateau, read_scores

#: the campaign's minimum env steps per seed before the plateau rule may stop it
MIN_STEPS = {"ppo": 5_000_000, "sac": 500_000}


def main(argv: list[str]) -> int:
    roots = [Path(a) for a in argv] or [Path("runs/campaign")]
    print("| run | env steps | wall h | best score (at) | last score | gain over last fifth | plateau |")
    print("|---|---|---|---|---|---|---|")
    for root in roots:
        for log in sorted(root.rglob(SCORE_LOG)):
            rows = read_scores(log)
            if not rows:
                continue
            run = log.parent
            algo = run.parts[-3].split("-")[0]
            state = plateau(rows, MIN_STEPS.get(algo, MIN_STEPS["ppo"]))
            best = max(rows, key=lambda r: r.iqm_score)
            print(
                f"| {run} | {rows[-1].env_steps} | {rows[-1].wall_s / 3600:.2f} | {best.iqm_score:.4f} "
                f"({best.env_steps}) | {rows[-1].iqm_score:.4f} | {state.improvement:.4f} | "
                f"{'yes' if state.reached else 'no'} |"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))

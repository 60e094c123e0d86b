"""DPF's own offset (eqs. 3.24-3.25) fed through the two offset action modes, scored on a val suite.

Why: a policy trained in an offset mode can only be as good as what the mode lets it express. DPF
is a moving offset tracked with its own rate fed forward (``crane_rl.control.law``). The
``target_offset`` mode feeds forward only the heading's turning, so the tracker follows a moving
offset through its P term, late; ``target_offset_ff`` feeds forward the action's rate too (the
backward difference of successive actions). This probe scores DPF's offset in both modes, with the
scorer model selection uses (:class:`crane_rl.baselines.suite_score.SuiteScorer`, batched backend,
every scenario of the suite), against DPF's 1 in the rate mode by the score's definition.

Usage (from the repository root)::

    python tools/probe_offset_modes.py ship_v1_val
"""

from __future__ import annotations

import sys

import gymnasium as gym

from crane_rl.baselines.policies import DPFPolicy
from crane_rl.baselines.suite_score import SuiteScorer
from crane_rl.envs.base import OFFSET_MODES


def main(argv: list[str]) -> int:
    if len(argv) != 1:
        print(__doc__, file=sys.stderr)
        return 2
    suite = argv[0]
    print(f"DPF's offset on {suite} (IQM v1 score; DPF in the rate mode: 1)")
    print("| action mode | IQM v1 score | mean return |")
    print("|---|---|---|")
    for mode in OFFSET_MODES:
        scorer = SuiteScorer(suite, env_kwargs={"action_mode": mode})
        env = scorer.make_env()
        mode_env = gym.make(scorer.suite.env_id, action_mode=mode)  # DPF reads this mode's observation layout
        try:
            result = scorer.score(DPFPolicy(mode_env, offset_in_plain_mode=True), env)
        finally:
            env.close()
            mode_env.close()
        print(f"| {mode} | {result.iqm_score:.3f} | {result.mean_return:.1f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))

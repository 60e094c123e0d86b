"""The references' v1 val score and mean shaped return under a training run's reward.

Why: a run's validation log (``scores.csv``) records the IQM v1 score and the mean return of its
deterministic policy under the run's own reward (``env_kwargs``: e.g. the log sway cost). The score
has its references in the leaderboard; the return needs them under the same reward, so that one can
tell whether an agent below DPF's score is also below DPF's return (an optimisation gap) or above it
(a reward that disagrees with the score). Runs on the batched backend with the scorer model
selection uses (:class:`crane_rl.baselines.suite_score.SuiteScorer`), on every scenario of the suite.

Usage (from the repository root)::

    python tools/reference_returns.py SUITE [ENV_KWARGS_JSON] [--policies zero dpf dpf-tuned lqr]
    python tools/reference_returns.py ship_v1_val '{"reward": {"sway_shape": "log", "sway_ref_deg": 1.0}}'
"""

from __future__ import annotations

import argparse
import json

from crane_rl.baselines import make_policy
from crane_rl.baselines.suite_score import SuiteScorer


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("suite", help="a frozen v1 suite, e.g. ship_v1_val")
    parser.add_argument("env_kwargs", nargs="?", default="{}", help="the run's env_kwargs as JSON (its reward)")
    parser.add_argument("--policies", nargs="+", default=["zero", "dpf", "dpf-tuned", "lqr"])
    args = parser.parse_args(argv)
    env_kwargs = json.loads(args.env_kwargs)
    if not isinstance(env_kwargs, dict):
        parser.error(f"ENV_KWARGS_JSON must be a JSON object, not {args.env_kwargs!r}")
    if "action_mode" in env_kwargs:
        parser.error("ENV_KWARGS_JSON: the references act in the rate mode; leave action_mode out")
    scorer = SuiteScorer(args.suite, env_kwargs=env_kwargs)
    env = scorer.make_env()
    try:
        print(f"{args.suite}, env_kwargs {json.dumps(env_kwargs)}")
        print("| policy | IQM v1 score | mean return |")
        print("|---|---|---|")
        for name in args.policies:
            result = scorer.score(make_policy(name, env), env)
            print(f"| {name} | {result.iqm_score:.3f} | {result.mean_return:.1f} |")
    finally:
        env.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

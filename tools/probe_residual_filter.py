"""Probe: trained models with a low-pass on their output, scored on a val suite.

    python tools/probe_residual_filter.py tower_v1_val results/models/ppo-residual-tuned/tower/seed0 [...]

For each model (a weights-only folder) and each filter time constant, the IQM v1 score on the suite
and the median sign changes / total variation of the correction per second, with the references for
scale. A residual model's residual is filtered; any other model's whole output, as a residual of
scale 1 on the zero policy (in its own action mode). Each time constant replaces the model's own
(0: none), applied after training: a probe of how much of the chatter is sample-to-sample noise, not a
leaderboard entry.
"""

from __future__ import annotations

import sys

import gymnasium as gym
import numpy as np

import crane_rl  # noqa: F401  (registers the ids)
from crane_rl.baselines.policies import make_reference
from crane_rl.baselines.residual import compose_residual
from crane_rl.baselines.safe_model import load_weights, model_env_kwargs
from crane_rl.baselines.suite_score import SuiteScorer

TIME_CONSTANTS_S = (0.0, 0.05, 0.1, 0.2, 0.4)


def _row(name: str, result) -> str:
    signs = np.median([e["sign_changes_per_s"] for e in result.episodes])
    tv = np.median([e["correction_tv_per_s"] for e in result.episodes])
    return f"| {name} | {result.iqm_score:.4f} | {signs:.2f} | {tv:.3f} |"


def main(suite: str, models: list[str]) -> None:
    scorer = SuiteScorer(suite)
    env = scorer.make_env()
    print("| policy | IQM v1 score | median sign changes / s | median correction TV / s |\n|---|---|---|---|")
    for ref in ("dpf", "dpf-tuned", "lqr"):
        print(_row(ref, scorer.score(make_reference(ref, env), env)), flush=True)
    for folder in models:
        kwargs = model_env_kwargs(folder)
        model_scorer = SuiteScorer(suite, env_kwargs=kwargs) if kwargs else scorer
        model_env = model_scorer.make_env()
        with gym.make(scorer.suite.env_id, **kwargs) as check_env:
            policy = load_weights(folder, check_env)
        learned = getattr(policy, "residual", policy)  # a held model's hold stays inside the filter
        record = getattr(learned, "inner", learned).manifest["residual"] or {"base": "zero", "scale": 1.0}
        for tau in TIME_CONSTANTS_S:
            composed = compose_residual({**record, "filter_s": tau}, learned, model_env)
            print(_row(f"{folder} filter {tau} s", model_scorer.score(composed, model_env)), flush=True)
        model_env.close()


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2:])

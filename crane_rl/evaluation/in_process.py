"""``crane_rl.evaluate_policy``: score a policy object in this process, as the leaderboard would.

``crane-rl evaluate`` takes a policy *name* (it rebuilds the policy in worker processes and writes
files), so a researcher with a model in memory would have to export it first. This scores the
object itself: every scenario of a frozen suite, pinned exactly as ``crane-rl evaluate`` pins it
(:func:`~crane_rl.evaluation.evaluate.run_episode`, so the per-episode metrics are the same
numbers), and the zero and DPF references on the same scenarios, in the same process, so the
normalised score needs no published results. The score is the leaderboard's own
(:func:`~crane_rl.evaluation.leaderboard.table.suite_table`: v1 fails episodes that abandon the
operator's target), so what you see here is what a submission would get on that suite.

Accepted policies: anything with SB3's ``predict`` (a ``make_policy`` result, a weights-only
:class:`~crane_rl.baselines.safe_model.WeightsPolicy`, an SB3 model; an SB3 model's
``VecNormalize`` is taken from ``model.get_vec_normalize_env()`` or passed as ``vec_normalize=``
and applied in eval mode without touching its statistics), or a plain callable ``obs -> action``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pandas as pd

from crane_rl.baselines import make_policy
from crane_rl.baselines.factory import policy_env_kwargs
from crane_rl.evaluation.evaluate import EvaluationError, run_episode
from crane_rl.evaluation.leaderboard.runs import Run
from crane_rl.evaluation.leaderboard.table import REFERENCES, suite_table
from crane_rl.scoring.versions import metric_module
from crane_rl.tasks.suites import Suite, load_suite

__all__ = ["PolicyScore", "as_predictor", "evaluate_policy"]

#: the entry name of the evaluated policy in the score table (must not be a reference's)
ENTRY = "policy"


@dataclass(frozen=True)
class PolicyScore:
    """The result of :func:`evaluate_policy`.

    ``episodes``: one row per scenario (``scenario_id``, ``episode_seed``, every metric of the
    suite's benchmark version, ``score``); ``references``: the zero and DPF episodes the score was
    normalised with (same columns plus ``entry``); ``summary``: the policy's leaderboard row
    (IQM and its 95% interval, probability of improvement over DPF, failures, medians).
    """

    suite: str
    env_id: str
    episodes: pd.DataFrame
    references: pd.DataFrame
    summary: dict[str, Any]

    @property
    def iqm_score(self) -> float:
        """IQM of the per-episode scores (0 = zero policy, 1 = DPF)."""
        return float(self.summary["iqm_score"])

    @property
    def ci(self) -> tuple[float, float]:
        """95% stratified-bootstrap interval of :attr:`iqm_score`."""
        return float(self.summary["ci_low"]), float(self.summary["ci_high"])


class _Predictor:
    """SB3's ``predict`` signature around a model with an optional VecNormalize, or a callable."""

    def __init__(self, act: Callable[..., Any], vec_normalize: Any = None, sb3: bool = False):
        self.act, self.vec_normalize, self.sb3 = act, vec_normalize, sb3

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        obs = np.asarray(obs, dtype=np.float32)
        if self.vec_normalize is not None:
            obs = self.vec_normalize.normalize_obs(obs)  # uses the statistics, never updates them
        if self.sb3:
            return self.act(obs, state=state, episode_start=episode_start, deterministic=deterministic)
        return np.asarray(self.act(obs), dtype=np.float32), state


def as_predictor(policy: Any, vec_normalize: Any = None) -> Any:
    """``policy`` with SB3's ``predict`` on RAW observations (the module docstring lists what works).

    An SB3 model is recognised by its ``get_vec_normalize_env``; its VecNormalize (given or its
    own) normalises the observations the way training saw them.
    """
    if hasattr(policy, "get_vec_normalize_env"):
        vn = vec_normalize if vec_normalize is not None else policy.get_vec_normalize_env()
        return _Predictor(policy.predict, vn, sb3=True)
    if hasattr(policy, "predict"):
        return policy if vec_normalize is None else _Predictor(policy.predict, vec_normalize, sb3=True)
    if callable(policy):
        return _Predictor(policy, vec_normalize)
    raise EvaluationError(f"cannot evaluate a {type(policy).__name__}: it has no predict() and is not callable")


def _frozen(suite: str | Suite) -> Suite:
    s = suite if isinstance(suite, Suite) else load_suite(suite)
    if s.kind != "frozen":
        raise EvaluationError(f"suite {s.name!r} is a training sampler, not a frozen suite; use *_val, *_test, ...")
    return s


def _reference_env_kwargs(name: str, env_kwargs: dict[str, Any] | None) -> dict[str, Any]:
    """A reference's ``gym.make`` keywords: the policy's, but in the reference's own action mode.

    ``action_mode`` is the policy's interface, not the task: DPF drives rates and refuses the
    ``target_offset`` mode, and the leaderboard's reference rows run in their own mode
    (``policy_env_kwargs``). Every other keyword (an episode length, ...) shapes the task, so the
    references share it and the score compares like with like."""
    task = {key: value for key, value in (env_kwargs or {}).items() if key != "action_mode"}
    return {**task, **policy_env_kwargs(name)}


def evaluate_policy(
    policy: Any,
    suite: str | Suite,
    *,
    vec_normalize: Any = None,
    env_kwargs: dict[str, Any] | None = None,
    n_boot: int = 2000,
    seed: int = 0,
) -> PolicyScore:
    """Run ``policy`` on every scenario of ``suite`` and score it against zero and DPF (module docstring).

    :param policy: an object with SB3's ``predict`` or a callable ``obs -> action`` (raw observations)
    :param suite: a frozen suite's name (``tower_v1_quick``, ``ship_v1_test``, ...) or a loaded Suite
    :param vec_normalize: the SB3 VecNormalize the policy was trained behind (default: the model's own)
    :param env_kwargs: ``gym.make`` keywords, as the suite's env was built for the policy
        (default none: the benchmark's env, as the leaderboard evaluates it); the references share
        them except ``action_mode`` (they run in their own)
    :param n_boot: bootstrap replicates of the interval
    :param seed: bootstrap seed
    """
    s = _frozen(suite)
    metrics = metric_module(s.env_id)
    predictor = as_predictor(policy, vec_normalize)
    envs = {ENTRY: gym.make(s.env_id, **(env_kwargs or {}))}
    try:
        for name in REFERENCES:
            envs[name] = gym.make(s.env_id, **_reference_env_kwargs(name, env_kwargs))
        policies = {ENTRY: predictor, **{name: make_policy(name, envs[name]) for name in REFERENCES}}
        episodes = {
            name: {
                sid: run_episode(envs[name], p, scenario, seed_, name, metrics)
                for sid, scenario, seed_ in zip(s.scenario_ids, s.scenarios, s.seeds)
            }
            for name, p in policies.items()
        }
    finally:
        for env in envs.values():
            env.close()
    runs = [
        Run(path=Path("<in-process>"), run=name, entry=name, seed=None, suite=s.name, summary={}, episodes=eps)
        for name, eps in episodes.items()
    ]
    table = suite_table(s.name, runs, n_boot, seed)
    frames = {}
    for name in policies:
        frame = pd.DataFrame([{"scenario_id": sid, **row} for sid, row in episodes[name].items()])
        frame.insert(1, "episode_seed", [int(x) for x in s.seeds])
        frame["score"] = table.scores[name][0]
        frames[name] = frame
    references = pd.concat([frames[n].assign(entry=n) for n in REFERENCES], ignore_index=True)
    summary = next(r for r in table.rows if r["entry"] == ENTRY)
    return PolicyScore(s.name, s.env_id, frames[ENTRY], references, summary)

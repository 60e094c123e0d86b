"""Benchmark v1's score of a policy on a frozen suite, in this process: model selection during training.

Why: the leaderboard ranks by the v1 score (an IQM over the suite's scenarios of the normalised RMS
sway, an episode that abandons the operator's target clipped to <= 0), not by the shaped training
return; a checkpoint chosen by return need not be the one with the best score. Selecting by the
score needs each validation episode's v1 metrics and the zero and DPF references' metrics on the
same scenarios, so :class:`SuiteScorer` runs the references once (deterministic) and then scores
any policy against them, every scenario of the suite at once on the batched NumPy backend
(``crane_rl.envs.batched``, pinned to the PyBullet envs to ~1e-13 deg): 64 tower episodes take
about a second. A policy runs in its own action mode (``rate`` or an offset mode); the
references always run on the benchmark's rate-mode env, as the leaderboard's do.

Every number is the leaderboard's: the per-episode metrics are ``crane_rl.scoring.metrics_v1``'s
on the same per-step records, the normalisation and the failure rule those of
``crane_rl.evaluation.leaderboard.table.suite_table`` (``tests/test_suite_score.py`` pins the score
against ``crane_rl.evaluate_policy`` on the PyBullet env). This module sits below the evaluation
layer (training imports it), so it restates that short computation from ``crane_rl.scoring``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass

import gymnasium as gym
import numpy as np

from crane_rl.baselines.policies import make_reference
from crane_rl.scoring import metrics as metrics_v0
from crane_rl.scoring import metrics_v1, stats
from crane_rl.scoring.versions import benchmark_version
from crane_rl.tasks.suites import Suite, load_suite

__all__ = ["SuiteResult", "SuiteScorer", "run_suite"]

#: the per-step ``info`` keys the v1 metrics read (``metrics._STEP_KEYS`` and ``metrics_v1``'s own)
STEP_KEYS = (
    "sway_in_deg",
    "sway_out_deg",
    "tracking_error",
    "action",
    "drive_rate",
    "operator_rate",
    "drive_saturated",
    "diverged",
    "rate_command",
    "saturated_rate",
    "saturated_accel",
    "saturated_travel",
)


@dataclass(frozen=True)
class SuiteResult:
    """One policy on the scored scenarios: per-episode v1 scores, metrics and returns."""

    scores: np.ndarray
    episodes: list[dict[str, float]]
    returns: np.ndarray

    @property
    def iqm_score(self) -> float:
        """IQM of the per-episode scores (0 = zero policy, 1 = DPF): the selection criterion."""
        return float(stats.iqm(self.scores))

    @property
    def mean_return(self) -> float:
        """Mean shaped return over the episodes (what return-based selection maximises)."""
        return float(np.mean(self.returns))


def run_suite(env, policy, scenarios: Sequence[dict], seeds: Sequence[int]) -> tuple[list[dict], np.ndarray]:
    """Every scenario once, sub-env i pinned to ``scenarios[i]`` with reset seed ``seeds[i]`` (as
    ``crane-rl evaluate`` pins its episodes): (v1 metrics per episode, return per episode).

    ``env``: a batched env of ``len(scenarios)`` sub-envs; ``policy``:
    SB3's ``predict`` on a batch of raw observations, deterministic. Sub-envs that finished keep
    stepping with zero actions (the batched backend autoresets them) and are not recorded."""
    n = len(scenarios)
    if env.num_envs != n or len(seeds) != n:
        raise ValueError(f"run_suite needs one sub-env and one seed per scenario: {env.num_envs}, {len(seeds)}, {n}")
    obs, _ = env.reset(seed=[int(s) for s in seeds], options={"scenario": [dict(s) for s in scenarios]})
    records: list[list[dict]] = [[] for _ in range(n)]
    returns = np.zeros(n)
    active = np.ones(n, dtype=bool)
    start = np.ones(n, dtype=bool)
    state = None
    while active.any():
        action, state = policy.predict(obs, state=state, episode_start=start, deterministic=True)
        start = np.zeros(n, dtype=bool)
        action = np.where(active[:, None], np.asarray(action, dtype=np.float64).reshape(n, -1), 0.0)
        if not np.isfinite(action).all():
            raise ValueError(
                f"the policy returned a non-finite action on scenario {int(np.flatnonzero(~np.isfinite(action).all(axis=1))[0])}"
            )
        obs, reward, terminated, truncated, info = env.step(action)
        for i in np.flatnonzero(active):
            step = {key: info[key][i] for key in STEP_KEYS}
            step["reward"] = float(reward[i])
            records[i].append(step)
        returns[active] += reward[active]
        active &= ~(terminated | truncated)
    rate_limits = np.asarray(env.crane.drive_limits.rate_max, dtype=float)
    episodes = [
        metrics_v1.episode_metrics(
            records[i], dt=env.control_dt, duration_s=float(scenarios[i]["duration_s"]), rate_limits=rate_limits
        )
        for i in range(n)
    ]
    return episodes, returns


class SuiteScorer:
    """Scores policies on (the first ``n_episodes`` scenarios of) a frozen v1 suite (module docstring).

    :param suite: a frozen suite of a v1 env (``tower_v1_val``, ...) or its name
    :param n_episodes: score only the first N scenarios (None: all)
    :param env_kwargs: ``gym.make`` keywords of the policies' env (``action_mode`` included); the
        references run on the benchmark env with the same keywords but the rate action mode
    """

    def __init__(self, suite: str | Suite, n_episodes: int | None = None, env_kwargs: dict | None = None):
        s = suite if isinstance(suite, Suite) else load_suite(suite)
        if s.kind != "frozen":
            raise ValueError(f"suite {s.name!r} is a training sampler, not a frozen suite; score on *_val")
        if benchmark_version(s.env_id) < 1:
            raise ValueError(f"suite {s.name!r} is benchmark v0's ({s.env_id}); the v1 score needs a v1 suite")
        if n_episodes is not None and not 1 <= n_episodes:
            raise ValueError(f"n_episodes must be >= 1 or None, got {n_episodes!r}")
        self.suite = dataclasses.replace(s, scenarios=s.scenarios[:n_episodes], seeds=s.seeds[:n_episodes])
        kwargs = dict(env_kwargs or {})
        self.action_mode = kwargs.pop("action_mode", "rate")
        self.env_kwargs = {**kwargs, "action_mode": self.action_mode}
        env = self._batched(kwargs)
        try:
            zero, _ = run_suite(env, make_reference("zero", env), self.suite.scenarios, self.suite.seeds)
            dpf, _ = run_suite(env, make_reference("dpf", env), self.suite.scenarios, self.suite.seeds)
        finally:
            env.close()
        self.s_zero = _column(zero, metrics_v1.SCORE_METRIC)
        self.track_zero = _column(zero, "tracking_rms_m")
        self.gap = metrics_v0.reference_gap(self.s_zero, _column(dpf, metrics_v1.SCORE_METRIC))

    def _batched(self, kwargs: dict):
        return gym.make_vec(
            self.suite.env_id, num_envs=len(self.suite), vectorization_mode="vector_entry_point", **kwargs
        )

    def make_env(self):
        """The batched env the scored policies run on, in their action mode."""
        return self._batched(self.env_kwargs)

    def score(self, policy, env=None) -> SuiteResult:
        """``policy`` (SB3's ``predict`` on batches of raw observations) on the suite's scenarios.

        ``env``: one from :meth:`make_env`, reused across calls (None: built and closed here)."""
        own = env is None
        env = self.make_env() if own else env
        try:
            episodes, returns = run_suite(env, policy, self.suite.scenarios, self.suite.seeds)
        finally:
            if own:
                env.close()
        return self.result(episodes, returns)

    def result(self, episodes: list[dict], returns: np.ndarray) -> SuiteResult:
        """Per-episode v1 scores of ``episodes`` (the leaderboard's normalisation and failure rule)."""
        s = _column(episodes, metrics_v1.SCORE_METRIC)
        failed = metrics_v1.tracking_failed(_column(episodes, "tracking_rms_m"), self.track_zero, self.suite.crane)
        return SuiteResult(metrics_v1.scores(s, self.s_zero, self.gap, failed), episodes, np.asarray(returns))


def _column(episodes: list[dict], key: str) -> np.ndarray:
    return np.array([float(e[key]) for e in episodes])

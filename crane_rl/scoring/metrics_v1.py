"""Benchmark v1's episode metrics and score: what the leaderboard publishes for the ``-v1`` envs.

v1 keeps v0's per-episode metrics (:mod:`crane_rl.scoring.metrics`, frozen, unchanged) and its
score metric S (RMS sway, lower is better), and adds what v0 let an entry ignore:

**The operator's job.** An episode *fails* when its boom-tip / trolley tracking error (RMS of
the horizontal distance of the suspension point from the operator's target, eqs. 3.22-3.23 and
3.26-3.27) exceeds the operator-only crane's on the same scenario by more than the crane's
:data:`TRACKING_MARGIN_M`. A failed episode scores at most 0 (its score is ``min(score, 0)``):
it can never beat the uncontrolled crane, however little it sways. The margins leave a damping
controller room to move the suspension point by the order of ``k L sin(mu)`` (the thesis's DPF
moves it by that much), and fail a policy that abandons the target:

- ship crane, 2.0 m: a third of the 20 ft container's width, the load still over its landing spot;
- tower crane (1:24 scale model, 1 m cable), 0.15 m: 60% of the scaled container's length, a
  quarter of the trolley's travel in the tasks: a crane that ignores a trolley move exceeds it.

**Smoothness.** Sensor noise made v0's DPF chatter. Two numbers per episode, from the controller's
correction ``c = rate command - operator rate`` (per drive, normalised by the drive's rate limit):

- ``correction_tv_per_s``: its total variation per simulated second, averaged over the drives;
- ``sign_changes_per_s``: its sign changes per simulated second, averaged over the drives; samples
  with ``|c|`` under :data:`SIGN_DEADBAND` (1% of the rate limit) carry no sign, so a controller
  that holds still is not counted as chattering.

**Saturation, split.** ``saturation_rate``, ``saturation_accel``, ``saturation_travel``: fraction
of steps in which any drive hit that limit (the v0 ``saturation`` is any of them).

**Early termination.** The metric side is v0's (unsimulated time counts as sway at the limit);
the v1 envs also charge it in the reward (their env cards say how).

Frozen by a declared version, not by file bytes: :data:`METRICS_HASH` is the sha256 of
:data:`METRICS_VERSION`, and ``tests/test_metrics_v1.py`` pins every output of this module on
fixed records (golden values). A change that moves any output fails that test and must bump the
version, which makes the leaderboard refuse every result computed before it. Formatting and
documentation stay free.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from crane_rl.scoring import metrics as v0

__all__ = [
    "METRICS_VERSION",
    "METRICS_HASH",
    "METRIC_NAMES",
    "SCORE_METRIC",
    "TRACKING_MARGIN_M",
    "SIGN_DEADBAND",
    "episode_metrics",
    "tracking_failed",
    "scores",
]

METRICS_VERSION = "crane-rl-metrics/1"
#: written into every v1 result file; the leaderboard refuses results with another one
METRICS_HASH = hashlib.sha256(METRICS_VERSION.encode()).hexdigest()

SCORE_METRIC = v0.SCORE_METRIC
#: largest excess of an episode's tracking RMS over the operator-only crane's (m), per crane
TRACKING_MARGIN_M = {"ship": 2.0, "tower": 0.15}
#: |correction| / rate limit under which a sample has no sign (for ``sign_changes_per_s``)
SIGN_DEADBAND = 0.01

_V1_NAMES = (
    "correction_tv_per_s",
    "sign_changes_per_s",
    "saturation_rate",
    "saturation_accel",
    "saturation_travel",
)
#: every key :func:`episode_metrics` returns, in CSV column order (v0's first)
METRIC_NAMES = (*v0.METRIC_NAMES, *_V1_NAMES)

_V1_STEP_KEYS = ("rate_command", "saturated_rate", "saturated_accel", "saturated_travel")


def _stack(steps: Iterable[Mapping[str, Any]]) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    rows = list(steps)
    extra = {}
    for key in _V1_STEP_KEYS:
        dtype = float if key == "rate_command" else bool
        extra[key] = np.array([np.asarray(r[key], dtype=dtype).reshape(-1) for r in rows], dtype=dtype).reshape(
            len(rows), -1
        )
    return v0.stack_records(rows), extra


def _sign_changes(c: np.ndarray) -> np.ndarray:
    """Sign changes per column of ``c`` (rows = steps), skipping samples inside the deadband."""
    counts = np.zeros(c.shape[1])
    for d in range(c.shape[1]):
        signs = np.sign(c[:, d])[np.abs(c[:, d]) > SIGN_DEADBAND]
        counts[d] = np.count_nonzero(signs[1:] != signs[:-1])
    return counts


def episode_metrics(
    steps: Iterable[Mapping[str, Any]],
    *,
    dt: float,
    duration_s: float,
    rate_limits: Sequence[float],
    sway_bound_deg: float = v0.WORKABILITY_BOUND_DEG,
) -> dict[str, float]:
    """v0's metrics of one episode plus v1's smoothness and split saturation (module docstring).

    :param steps: the per-step ``info`` records of a v1 env (each with ``"reward"``), in order
    :param dt: control period (s)
    :param duration_s: the scenario's duration (s)
    :param rate_limits: the drives' rate limits, in the units of ``info["drive_rate"]``
    :param sway_bound_deg: the workability bound (deg)
    """
    rec, extra = _stack(steps)
    out = v0.episode_metrics(rec, dt=dt, duration_s=duration_s, rate_limits=rate_limits, sway_bound_deg=sway_bound_deg)
    limits = np.asarray(rate_limits, dtype=float).reshape(-1)
    valid = ~rec["diverged"]
    command = extra["rate_command"][valid]
    correction = (command - rec["operator_rate"][valid]) / limits if len(command) else np.zeros((0, limits.size))
    simulated_s = max(len(correction), 1) * dt
    out["correction_tv_per_s"] = float(np.abs(np.diff(correction, axis=0)).sum(axis=0).mean() / simulated_s)
    out["sign_changes_per_s"] = float(_sign_changes(correction).mean() / simulated_s)
    for kind in ("rate", "accel", "travel"):
        flags = extra[f"saturated_{kind}"][valid]
        out[f"saturation_{kind}"] = float(np.mean(np.any(flags, axis=1))) if len(flags) else float("nan")
    return out


def tracking_failed(tracking_rms_m: np.ndarray, tracking_rms_zero_m: Sequence[float], crane: str) -> np.ndarray:
    """Which episodes abandon the operator's target (module docstring); scenarios on the last axis.

    :param tracking_rms_m: the entry's ``tracking_rms_m``, shape (..., n_scenarios)
    :param tracking_rms_zero_m: the operator-only crane's on the same scenarios, shape (n_scenarios,)
    :param crane: ``"ship"`` or ``"tower"`` (the key of :data:`TRACKING_MARGIN_M`)
    """
    if crane not in TRACKING_MARGIN_M:
        raise ValueError(f"unknown crane {crane!r}; valid cranes are {sorted(TRACKING_MARGIN_M)}")
    excess = np.asarray(tracking_rms_m, dtype=float) - np.asarray(tracking_rms_zero_m, dtype=float)
    # a diverged episode has no tracking error to speak of: NaN fails
    return ~(excess <= TRACKING_MARGIN_M[crane])


def scores(s: np.ndarray, s_zero: Sequence[float], gap: float, failed: np.ndarray) -> np.ndarray:
    """v1 per-episode scores: v0's normalised score, at most 0 where the episode failed its job.

    :param s: the entry's score metric S, shape (..., n_scenarios)
    :param s_zero: the operator-only crane's S on the same scenarios
    :param gap: ``1 - r_DPF`` of the suite (:func:`crane_rl.scoring.metrics.reference_gap`)
    :param failed: :func:`tracking_failed` of the entry, the shape of ``s``
    """
    raw = v0.normalised_scores(s, s_zero, gap)
    return np.where(np.asarray(failed, dtype=bool), np.minimum(raw, 0.0), raw)

"""Episode metrics and the leaderboard's score: ONE frozen module (DESIGN section 7).

Every result file records :data:`METRICS_HASH`, the sha256 of this file's source, and the
leaderboard refuses results computed with another version. Change anything here (even a
comment) and every stored evaluation must be re-run: that is the point. Keep edits rare.

Per-episode metrics (:func:`episode_metrics`), computed from the per-step ``info`` records of
an episode (one record per control step, as ``env.step`` returns them, plus the step's
``reward``). Angles in degrees (as in ``info``), lengths in m, times in s.

===========================  ======================================================================
``peak_sway_deg``            max over the episode of max(|sway_in|, |sway_out|)
``peak_sway_in_deg``/``out``  max |sway_in|, max |sway_out|
``rms_sway_deg``             sqrt(mean(sway_in^2 + sway_out^2)): RMS of the sway magnitude (the
                             quantity the reward's ``sway_cost`` penalises). **The score metric S.**
``rms_sway_in_deg``/``out``   RMS per plane
``residual_sway_deg``        ``rms_sway_deg`` over the last 25% of the scenario's duration
                             (:data:`RESIDUAL_FRACTION`): what is left once the controller had time
``workability``              fraction of the scenario's duration with max(|in|, |out|) below
                             ``sway_bound_deg`` (default :data:`WORKABILITY_BOUND_DEG` = 2 deg: a
                             convention for "the load can be placed", not a value from the thesis;
                             the bound used is stored with every result)
``tracking_rms_m``/``max``   horizontal distance of the suspension point (boom tip / trolley) from
                             the operator's target (eqs. 3.22-3.23, 3.26-3.27), RMS and max
``effort_action``            mean |a|^2 of the policy's action (a in [-1, 1]^2)
``effort_rate``              mean over steps and drives of |drive rate| / rate limit
``correction_rate``          mean over steps and drives of |drive rate - operator rate| / rate limit
                             (the part of the drive motion the controller adds)
``peak_rate_0``/``1``        max |drive rate| / rate limit per drive (0: luff or jib; 1: slew or trolley)
``saturation``               fraction of steps with any drive rate- or acceleration-saturated
``diverged``                 the physics blew up (``info["diverged"]``)
``sway_limit``               terminated because the sway passed the env's limit (80 deg)
``completed``                fraction of the scenario's duration actually simulated
``episode_return``           sum of rewards
``episode_steps``            control steps simulated
===========================  ======================================================================

Early termination (sway limit or blow-up) must not look good: the time that was not simulated
counts as sway at the env's limit (:data:`TERMINATION_SWAY_DEG`, both planes, so the magnitude
is 80 sqrt(2) deg) in the RMS and residual sway and as unworkable time; the peak sway is then at
least the limit. The step that diverged is not used (its state is garbage).

Leaderboard score (per suite, i.e. per task). DESIGN: ``(S - S_zero) / (S_DPF - S_zero)``,
0 = uncontrolled, 1 = the thesis's DPF, higher is better. S is ``rms_sway_deg``, lower is
better. Because the suites are paired (every policy meets the same seas), we measure S relative
to the uncontrolled crane on the same scenario, ``r = S / S_zero(scenario)`` (so S_zero = 1 on
every scenario and scenarios of very different severity become comparable), and take S_DPF as the
suite's interquartile mean of DPF's relative sway, ``r_DPF = IQM_j(S_DPF,j / S_zero,j)``. The
per-episode normalised score is then

    score = (1 - r) / (1 - r_DPF) = (S_zero,j - S) / (S_zero,j * (1 - r_DPF)).

Zero scores exactly 0 on every episode and, because the IQM is affine-equivariant, DPF's IQM is
exactly 1. Unlike normalising every scenario by its own DPF gap (S_zero,j - S_DPF,j) this never
divides by a near-zero or negative gap on a scenario where DPF happens not to help. It needs DPF
to reduce the sway on the typical scenario of the suite (r_DPF < 1); :func:`reference_gap`
refuses otherwise.
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import numpy as np
from scipy.stats import trim_mean

__all__ = ["METRICS_HASH", "METRIC_NAMES", "SCORE_METRIC", "SCORE_LOWER_IS_BETTER", "WORKABILITY_BOUND_DEG",
           "RESIDUAL_FRACTION", "TERMINATION_SWAY_DEG", "episode_metrics", "stack_records", "reference_gap",
           "normalised_scores"]

#: sha256 of this module's source file; written into every result file.
METRICS_HASH = hashlib.sha256(Path(__file__).read_bytes()).hexdigest()

#: The per-episode scalar the leaderboard scores (lower is better).
SCORE_METRIC = "rms_sway_deg"
SCORE_LOWER_IS_BETTER = True
#: Workability bound (deg): time with max(|in|, |out|) under it is "workable".
WORKABILITY_BOUND_DEG = 2.0
#: Residual sway is measured over this last fraction of the scenario's duration.
RESIDUAL_FRACTION = 0.25
#: Sway (deg, each plane) charged for the time after an early termination.
TERMINATION_SWAY_DEG = 80.0

#: Every key :func:`episode_metrics` returns, in CSV column order.
METRIC_NAMES = ("rms_sway_deg", "peak_sway_deg", "peak_sway_in_deg", "peak_sway_out_deg", "rms_sway_in_deg",
                "rms_sway_out_deg", "residual_sway_deg", "workability", "tracking_rms_m", "tracking_max_m",
                "effort_action", "effort_rate", "correction_rate", "peak_rate_0", "peak_rate_1", "saturation",
                "diverged", "sway_limit", "completed", "episode_return", "episode_steps")

_STEP_KEYS = ("sway_in_deg", "sway_out_deg", "tracking_error", "action", "drive_rate", "operator_rate",
              "drive_saturated", "diverged", "reward")


def stack_records(steps: Iterable[Mapping[str, Any]]) -> dict[str, np.ndarray]:
    """Per-step records (``info`` dicts with ``reward``) -> arrays, one row per step.

    ``diverged`` defaults to False and ``reward`` to NaN when a record lacks them.
    """
    rows = list(steps)
    out: dict[str, np.ndarray] = {}
    for key in _STEP_KEYS:
        if key == "diverged":
            out[key] = np.array([bool(r.get("diverged", False)) for r in rows], dtype=bool)
        elif key == "reward":
            out[key] = np.array([float(r.get("reward", np.nan)) for r in rows], dtype=float)
        elif key == "drive_saturated":
            out[key] = np.array([np.asarray(r[key], dtype=bool).reshape(-1) for r in rows], dtype=bool).reshape(len(rows), -1)
        elif key in ("action", "drive_rate", "operator_rate"):
            out[key] = np.array([np.asarray(r[key], dtype=float).reshape(-1) for r in rows], dtype=float).reshape(len(rows), -1)
        else:
            out[key] = np.array([float(r[key]) for r in rows], dtype=float)
    return out


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(x))) if x.size else float("nan")


def episode_metrics(steps: Iterable[Mapping[str, Any]] | Mapping[str, np.ndarray], *, dt: float, duration_s: float,
                    rate_limits: Sequence[float], sway_bound_deg: float = WORKABILITY_BOUND_DEG) -> dict[str, float]:
    """Metrics of one episode (see the module docstring for every key).

    ``steps``: the per-step records of the episode (one per ``env.step``: its ``info`` plus
    ``"reward"``), or the output of :func:`stack_records`. ``dt``: control period (s);
    ``duration_s``: the scenario's duration; ``rate_limits``: the drives' rate limits (same units
    as ``info["drive_rate"]``).
    """
    rec = steps if isinstance(steps, Mapping) else stack_records(steps)
    if dt <= 0 or duration_s <= 0:
        raise ValueError(f"dt and duration_s must be positive, got dt={dt}, duration_s={duration_s}")
    limits = np.asarray(rate_limits, dtype=float).reshape(-1)
    if np.any(limits <= 0):
        raise ValueError(f"rate_limits must be positive, got {limits.tolist()}")
    n_steps = len(rec["sway_in_deg"])
    n_total = max(int(round(duration_s / dt)), n_steps)
    valid = ~rec["diverged"]
    sin, sout = rec["sway_in_deg"][valid], rec["sway_out_deg"][valid]
    n_valid = int(valid.sum())
    n_missing = n_total - n_valid
    lim = TERMINATION_SWAY_DEG
    # Sway over the whole scenario duration: simulated steps, then the charged remainder.
    in_full = np.concatenate([sin, np.full(n_missing, lim)])
    out_full = np.concatenate([sout, np.full(n_missing, lim)])
    mag2 = in_full**2 + out_full**2
    peak = np.maximum(np.abs(in_full), np.abs(out_full))
    n_res = max(1, int(round(RESIDUAL_FRACTION * n_total)))

    track = rec["tracking_error"][valid]
    track = track[np.isfinite(track)]
    action = rec["action"][valid] if rec["action"].size else np.zeros((0, limits.size))
    rate = rec["drive_rate"][valid] if rec["drive_rate"].size else np.zeros((0, limits.size))
    op_rate = rec["operator_rate"][valid] if rec["operator_rate"].size else np.zeros((0, limits.size))
    sat = rec["drive_saturated"][valid] if rec["drive_saturated"].size else np.zeros((0, limits.size), bool)
    if rate.shape[1:] != limits.shape:
        raise ValueError(f"drive_rate has {rate.shape[1:]} drives but rate_limits has {limits.size}")
    rate_n = np.abs(rate) / limits
    corr_n = np.abs(rate - op_rate) / limits
    peak_rate = rate_n.max(axis=0) if len(rate_n) else np.full(limits.size, np.nan)
    reward = rec["reward"]
    return {
        "rms_sway_deg": _rms(mag2),
        "peak_sway_deg": float(peak.max()) if peak.size else float("nan"),
        "peak_sway_in_deg": float(np.abs(in_full).max()) if in_full.size else float("nan"),
        "peak_sway_out_deg": float(np.abs(out_full).max()) if out_full.size else float("nan"),
        "rms_sway_in_deg": _rms(in_full**2),
        "rms_sway_out_deg": _rms(out_full**2),
        "residual_sway_deg": _rms(mag2[-n_res:]),
        "workability": float(np.mean(peak < sway_bound_deg)) if peak.size else float("nan"),
        "tracking_rms_m": _rms(track**2),
        "tracking_max_m": float(track.max()) if track.size else float("nan"),
        "effort_action": float(np.mean(np.sum(action**2, axis=1))) if len(action) else float("nan"),
        "effort_rate": float(rate_n.mean()) if rate_n.size else float("nan"),
        "correction_rate": float(corr_n.mean()) if corr_n.size else float("nan"),
        "peak_rate_0": float(peak_rate[0]),
        "peak_rate_1": float(peak_rate[1]) if peak_rate.size > 1 else float("nan"),
        "saturation": float(np.mean(np.any(sat, axis=1))) if len(sat) else float("nan"),
        "diverged": bool(rec["diverged"].any()),
        "sway_limit": bool(n_missing > 0 and not rec["diverged"].any()),
        "completed": float(min(1.0, n_valid / n_total)),
        "episode_return": float(np.nansum(reward)),
        "episode_steps": int(n_steps),
    }


def _iqm(x: np.ndarray) -> float:
    return float(trim_mean(np.asarray(x, dtype=float).ravel(), 0.25))


def reference_gap(s_zero: Sequence[float], s_dpf: Sequence[float]) -> float:
    """``1 - r_DPF`` with ``r_DPF = IQM_j(S_DPF,j / S_zero,j)``, over the suite's scenarios j
    (arrays aligned by scenario). Refuses a suite where DPF does not reduce S typically."""
    z = np.asarray(s_zero, dtype=float)
    d = np.asarray(s_dpf, dtype=float)
    if z.shape != d.shape or z.ndim != 1 or z.size == 0:
        raise ValueError(f"s_zero and s_dpf must be 1-D, aligned by scenario and non-empty; got {z.shape}, {d.shape}")
    if not np.all(np.isfinite(z)) or np.any(z <= 0):
        raise ValueError("the uncontrolled reference S_zero must be positive and finite on every scenario")
    gap = 1.0 - _iqm(d / z)
    if not gap > 0.0:
        raise ValueError(f"DPF does not reduce {SCORE_METRIC} on this suite (IQM of S_DPF / S_zero = {1 - gap:.3f} "
                         ">= 1): the normalised score (S - S_zero) / (S_DPF - S_zero) is undefined")
    return float(gap)


def normalised_scores(s: np.ndarray, s_zero: Sequence[float], gap: float) -> np.ndarray:
    """Per-episode normalised scores ``(S_zero,j - S) / (S_zero,j * gap)``; ``s`` has the
    scenarios on its last axis, aligned with ``s_zero``. Higher is better; zero 0, DPF IQM 1."""
    z = np.asarray(s_zero, dtype=float)
    return (z - np.asarray(s, dtype=float)) / (z * gap)

"""A causal predictor of the ship's motion: direct linear multi-horizon prediction of the MRU's rates.

The MPC needs the ship's velocity at the suspension point over its horizon (it decides how much
of the drives' rate the ship's motion will take). Wave-induced ship motion is narrow-band, so
its recent past predicts its next seconds well. For each of the six pose-rate channels (sway,
surge, heave, roll, pitch, yaw rates, as the MRU gives them), the prediction ``horizons`` ahead is
a linear function of that channel's last ``lags`` samples, ``lag_step`` seconds apart:

    rate(t + h_j) ~ W_c[j] . (rate(t), rate(t - lag_step), ..., rate(t - (lags - 1) lag_step)).

One weight row per horizon (the "direct" strategy: no compounding of one-step errors), fitted by
ridge-regularised least squares over ship motions drawn from the *training* distribution only
(:func:`fit_wave_predictor`; ``crane-rl fit-wave-predictor`` writes the packaged coefficients and
its error on the val suite's motions, ``crane_rl.reports.wave_predictor``). Linear, so it does not
care about the sea's scale. Samples before the episode's start count as zero (the scenes ramp the
motion in from rest).
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from crane_rl.util.atomic import write_file
from crane_rl.util.checks import require_range

__all__ = ["WavePredictor", "WavePredictorState", "fit_wave_predictor", "lagged_features"]

FORMAT = "crane-rl wave predictor"
N_CHANNELS = 6


def lagged_features(series: np.ndarray, stride: int, lags: int) -> np.ndarray:
    """Rows ``(x[k], x[k - stride], ..., x[k - (lags - 1) stride])`` for every sample ``k`` of ``series``
    (T,), samples before the start as zero: shape (T, lags)."""
    padded = np.concatenate([np.zeros(stride * (lags - 1)), series])
    offset = stride * (lags - 1)
    return np.stack([padded[offset - i * stride : offset - i * stride + len(series)] for i in range(lags)], axis=1)


@dataclass(frozen=True)
class WavePredictor:
    """Weights ``weights[c, j]`` (6, n_horizons, lags) of the module docstring at ``sample_dt`` s per
    sample of the measured series (the control period); ``stride`` samples per lag."""

    weights: np.ndarray
    sample_dt: float
    stride: int
    horizon_steps: np.ndarray  # (n_horizons,) ahead, in samples
    provenance: dict[str, Any]

    def __post_init__(self) -> None:
        w = np.asarray(self.weights, dtype=float)
        if w.ndim != 3 or w.shape[0] != N_CHANNELS or w.shape[1] != len(self.horizon_steps):
            raise ValueError(
                f"wave predictor weights must have shape (6, n_horizons = {len(self.horizon_steps)}, lags), got {w.shape}"
            )
        if not np.all(np.isfinite(w)):
            raise ValueError("wave predictor weights contain NaN or inf")
        require_range("sample_dt", self.sample_dt, 0.0, None, low_inclusive=False)
        require_range("stride", self.stride, 1, None)
        object.__setattr__(self, "weights", w)
        object.__setattr__(self, "horizon_steps", np.asarray(self.horizon_steps, dtype=int))

    @property
    def lags(self) -> int:
        return self.weights.shape[2]

    @property
    def horizons_s(self) -> np.ndarray:
        return self.horizon_steps * self.sample_dt

    @property
    def history_samples(self) -> int:
        """How many of the newest samples a prediction reads."""
        return self.stride * (self.lags - 1) + 1

    def predict(self, history: np.ndarray) -> np.ndarray:
        """Predicted rates (n_horizons, 6) at ``horizons_s`` after the newest row of ``history``
        (T, 6), oldest first; missing older samples count as zero."""
        h = np.asarray(history, dtype=float)
        need = self.history_samples
        if len(h) < need:
            h = np.concatenate([np.zeros((need - len(h), N_CHANNELS)), h])
        lagged = h[len(h) - 1 :: -self.stride][: self.lags]  # (lags, 6), newest first
        return np.einsum("cjl,lc->jc", self.weights, lagged)

    def predict_at(self, history: np.ndarray, times_s: np.ndarray) -> np.ndarray:
        """Predicted rates (len(times_s), 6) at arbitrary times ahead (s), linear between the fitted
        horizons (0 ahead is the newest sample); beyond the last horizon: an error."""
        times = np.asarray(times_s, dtype=float)
        if np.any(times > self.horizons_s[-1] + 1e-9) or np.any(times < 0):
            raise ValueError(
                f"the wave predictor predicts 0 to {self.horizons_s[-1]:.2f} s ahead; asked for "
                f"{times.min():.2f} to {times.max():.2f} s"
            )
        newest = np.asarray(history, dtype=float)[-1]
        grid = np.concatenate([[0.0], self.horizons_s])
        values = np.vstack([newest, self.predict(history)])
        return np.stack([np.interp(times, grid, values[:, c]) for c in range(N_CHANNELS)], axis=1)

    # -- files -------------------------------------------------------------------------------
    def to_json(self) -> str:
        return json.dumps(
            {
                "format": FORMAT,
                "sample_dt": self.sample_dt,
                "stride": self.stride,
                "horizon_steps": self.horizon_steps.tolist(),
                "weights": np.round(self.weights, 12).tolist(),
                "provenance": self.provenance,
            },
            indent=1,
        )

    def save(self, path: str | Path) -> None:
        write_file(Path(path), self.to_json() + "\n")

    @classmethod
    def load(cls, path) -> WavePredictor:
        """Read a coefficient file; a corrupt or foreign file is a ValueError that names it."""
        try:
            data = json.loads(Path(str(path)).read_text() if not hasattr(path, "read_text") else path.read_text())
            if data.get("format") != FORMAT:
                raise ValueError(f"not a {FORMAT} file (format {data.get('format')!r})")
            return cls(
                weights=np.array(data["weights"], dtype=float),
                sample_dt=float(data["sample_dt"]),
                stride=int(data["stride"]),
                horizon_steps=np.array(data["horizon_steps"], dtype=int),
                provenance=dict(data.get("provenance", {})),
            )
        except (OSError, json.JSONDecodeError, KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"cannot read the wave predictor {path}: {exc}") from exc


class WavePredictorState:
    """The measured rate history of one episode, for :class:`WavePredictor` (the controller's memory)."""

    def __init__(self, predictor: WavePredictor):
        self.predictor = predictor
        self._buffer = np.zeros((predictor.history_samples, N_CHANNELS))
        self._count = 0

    def reset(self) -> None:
        self._buffer[:] = 0.0
        self._count = 0

    def push(self, rate: np.ndarray) -> None:
        """Append this step's measured pose rates (6,)."""
        self._buffer[:-1] = self._buffer[1:]
        self._buffer[-1] = rate
        self._count += 1

    def predict_at(self, times_s: np.ndarray) -> np.ndarray:
        return self.predictor.predict_at(self._buffer, times_s)


def fit_wave_predictor(
    records: Iterable[np.ndarray],
    sample_dt: float,
    lag_step_s: float = 0.25,
    lags: int = 32,
    horizon_s: float = 8.0,
    ridge: float = 1e-6,
    provenance: dict[str, Any] | None = None,
) -> WavePredictor:
    """Fit the module docstring's weights on ``records`` (each (T, 6): pose rates every ``sample_dt`` s).

    ``ridge`` is relative to the mean diagonal of the normal equations (a channel that never moves
    gets zero weights instead of a singular solve)."""
    stride = max(1, int(round(lag_step_s / sample_dt)))
    n_horizons = int(math.floor(horizon_s / (stride * sample_dt) + 1e-9))
    if n_horizons < 1:
        raise ValueError(f"horizon_s = {horizon_s} is shorter than one lag step ({stride * sample_dt} s)")
    horizon_steps = stride * np.arange(1, n_horizons + 1)
    gram = np.zeros((N_CHANNELS, lags, lags))
    cross = np.zeros((N_CHANNELS, lags, n_horizons))
    n_records = 0
    for record in records:
        r = np.asarray(record, dtype=float)
        usable = len(r) - horizon_steps[-1]
        if usable <= 0:
            continue
        n_records += 1
        for c in range(N_CHANNELS):
            x = lagged_features(r[:, c], stride, lags)[:usable]
            y = np.stack([r[k : k + usable, c] for k in horizon_steps], axis=1)
            gram[c] += x.T @ x
            cross[c] += x.T @ y
    if n_records == 0:
        raise ValueError(f"no record is longer than the horizon ({horizon_s} s): nothing to fit")
    weights = np.zeros((N_CHANNELS, n_horizons, lags))
    for c in range(N_CHANNELS):
        scale = np.trace(gram[c]) / lags
        if scale <= 0:
            continue
        weights[c] = np.linalg.solve(gram[c] + ridge * scale * np.eye(lags), cross[c]).T
    info = dict(provenance or {}, records=n_records, lag_step_s=stride * sample_dt, lags=lags, ridge=ridge)
    return WavePredictor(weights, float(sample_dt), stride, horizon_steps, info)

"""Rate- and acceleration-limited crane drives (luff, slew, jib rotation, trolley).

The thesis assumes drives "strong enough to move the boom rapidly" but respects their speed
limits (section 3.3); it gives no numbers. We model each drive as a velocity source whose
commanded rate is clipped to a maximum rate, whose rate may change by at most
``accel_max * dt`` per control step, and whose position stays inside a travel range (the rate
is cut at an end stop). Every clip is reported, by kind (:data:`SATURATION_KINDS`), so that
metrics can count saturation time.

A drive may also respond late: ``set_lag(T)`` passes the commanded rate through a first-order lag
of time constant T (s) before the limits (a real drive's speed loop does not follow its set point
at once); T = 0, the default, is the thesis's ideal drive and skips the lag altogether.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Kinds of limit a drive can hit, in the order of the rows of ``RateLimitedDrives.saturation``.
SATURATION_KINDS = ("rate", "accel", "travel")


@dataclass
class DriveLimits:
    """Limits of the drives, one entry per drive (SI: rad or m, per s, per s^2)."""

    rate_max: np.ndarray
    accel_max: np.ndarray
    position_min: np.ndarray
    position_max: np.ndarray


class RateLimitedDrives:
    """Integrates commanded drive rates under rate, acceleration and travel limits.

    Positions are integrated exactly for a rate that ramps linearly over the control period
    (the drive accelerates at a constant rate towards the new command), so the suspension point
    moves smoothly. End stops are checked at the times asked for (the scenes ask for the period's
    end and one physics substep before it); a reversal just inside a stop can overshoot it in
    mid-period by at most accel_max dt^2 / 8 unflagged.

    ``saturation`` (shape (3, n_drives), rows :data:`SATURATION_KINDS`) says which limit clipped
    each drive in the last step; ``saturated`` is their OR.
    """

    def __init__(self, limits: DriveLimits, dt: float):
        self.limits = limits
        self.dt = float(dt)
        # per-drive limits as floats: largest rate, largest rate change in one control step, travel
        self._rate_max = np.asarray(limits.rate_max, dtype=float).tolist()
        self._max_change = (np.asarray(limits.accel_max, dtype=float) * self.dt).tolist()
        self._low = np.asarray(limits.position_min, dtype=float).tolist()
        self._high = np.asarray(limits.position_max, dtype=float).tolist()
        n = len(limits.rate_max)
        self.position = np.zeros(n)
        self.rate = np.zeros(n)
        self.saturation = np.zeros((len(SATURATION_KINDS), n), dtype=bool)
        self.saturated = np.zeros(n, dtype=bool)
        self.lag_s = 0.0
        self._lag_gain = 1.0
        self._lagged = [0.0] * n

    def set_lag(self, lag_s: float) -> None:
        """First-order lag (time constant ``lag_s``, s) of the commanded rates; 0 turns it off.

        The lag is discretised exactly for a command held over the control period:
        ``y <- y + (1 - exp(-dt / T)) (u - y)``.
        """
        if not (math.isfinite(lag_s) and lag_s >= 0.0):
            raise ValueError(f"drive lag must be a non-negative number of seconds, got {lag_s!r}")
        self.lag_s = float(lag_s)
        self._lag_gain = -math.expm1(-self.dt / self.lag_s) if self.lag_s > 0 else 1.0

    def reset(self, position: np.ndarray, rate: np.ndarray | None = None) -> None:
        self.position = np.array(position, dtype=float)
        self.rate = np.zeros_like(self.position) if rate is None else np.array(rate, dtype=float)
        self.saturation = np.zeros((len(SATURATION_KINDS), len(self.position)), dtype=bool)
        self.saturated = np.zeros(len(self.position), dtype=bool)
        self._lagged = self.rate.tolist()  # the lag starts settled on the drives' rates

    def advance(self, rate_command: np.ndarray, substep_fractions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Apply one control step; return the drive positions and rates at the given times.

        ``substep_fractions`` are times within the control period as fractions in [0, 1] (the
        scenes ask for one physics substep before the end, and the end). Returns arrays of shape
        (len(substep_fractions), n_drives).
        """
        # Scalar arithmetic per drive (two drives; numpy's per-call cost dominated this method).
        fractions = [float(f) for f in substep_fractions]
        rows_position = [[0.0] * len(self.rate) for _ in fractions]
        rows_rate = [[0.0] * len(self.rate) for _ in fractions]
        commands = np.asarray(rate_command, dtype=float).tolist()
        if self.lag_s > 0:
            gain = self._lag_gain
            commands = self._lagged = [y + gain * (u - y) for u, y in zip(commands, self._lagged)]
        new_rates, flags = [], ([], [], [])
        for i, (command, start_rate, position, rate_max, max_change, low, high) in enumerate(
            zip(
                commands,
                self.rate.tolist(),
                self.position.tolist(),
                self._rate_max,
                self._max_change,
                self._low,
                self._high,
            )
        ):
            clipped = min(max(command, -rate_max), rate_max)
            new_rate = min(max(clipped, start_rate - max_change), start_rate + max_change)
            new_rate_limited = new_rate != clipped
            travel = False
            for j, f in enumerate(fractions):
                change = (new_rate - start_rate) * f
                x = position + (self.dt * f) * (start_rate + 0.5 * change)
                # End stops: hold the drive at its travel limit and cut its rate.
                if x < low or x > high:
                    rows_position[j][i], rows_rate[j][i] = min(max(x, low), high), 0.0
                    travel = True
                    if j == len(fractions) - 1:
                        new_rate = 0.0
                else:
                    rows_position[j][i], rows_rate[j][i] = x, start_rate + change
            new_rates.append(new_rate)
            for kind, flagged in zip(flags, (clipped != command, new_rate_limited, travel)):
                kind.append(flagged)
        positions, rates = np.array(rows_position), np.array(rows_rate)
        self.position = positions[-1].copy()
        self.rate = np.array(new_rates)
        self.saturation = np.array(flags, dtype=bool)
        self.saturated = self.saturation.any(axis=0)
        return positions, rates

"""Rate- and acceleration-limited crane drives (luff, slew, jib rotation, trolley).

The thesis assumes drives "strong enough to move the boom rapidly" but respects their speed
limits (section 3.3); it gives no numbers. We model each drive as a velocity source whose
commanded rate is clipped to a maximum rate, whose rate may change by at most
``accel_max * dt`` per control step, and whose position stays inside a travel range (the rate
is cut at an end stop). Every clip is reported so that metrics can count saturation time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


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
    """

    def __init__(self, limits: DriveLimits, dt: float):
        self.limits = limits
        self.dt = float(dt)
        self._max_change = limits.accel_max * self.dt  # largest rate change in one control step
        self._rate_min = -np.asarray(limits.rate_max, dtype=float)
        n = len(limits.rate_max)
        self.position = np.zeros(n)
        self.rate = np.zeros(n)
        self.saturated = np.zeros(n, dtype=bool)

    def reset(self, position: np.ndarray, rate: np.ndarray | None = None) -> None:
        self.position = np.array(position, dtype=float)
        self.rate = np.zeros_like(self.position) if rate is None else np.array(rate, dtype=float)
        self.saturated = np.zeros(len(self.position), dtype=bool)

    def advance(self, rate_command: np.ndarray, substep_fractions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Apply one control step; return the drive positions and rates at the given times.

        ``substep_fractions`` are times within the control period as fractions in [0, 1] (the
        scenes ask for one physics substep before the end, and the end). Returns arrays of shape
        (len(substep_fractions), n_drives).
        """
        lim = self.limits
        command = np.asarray(rate_command, dtype=float)
        clipped = np.minimum(np.maximum(command, self._rate_min), lim.rate_max)
        start_rate = self.rate
        new_rate = np.minimum(np.maximum(clipped, start_rate - self._max_change), start_rate + self._max_change)
        saturated = (clipped != command) | (new_rate != clipped)
        frac = substep_fractions[:, None]
        change = (new_rate - start_rate) * frac
        rates = start_rate + change
        positions = self.position + (self.dt * frac) * (start_rate + 0.5 * change)
        # End stops: hold the drive at its travel limit and cut its rate.
        low, high = lim.position_min, lim.position_max
        hit = (positions < low) | (positions > high)
        if hit.any():
            positions = np.clip(positions, low, high)
            rates = np.where(hit, 0.0, rates)
            stopped = hit[-1]
            new_rate = np.where(stopped, 0.0, new_rate)
            saturated |= hit.any(axis=0)
        self.position = positions[-1].copy()
        self.rate = new_rate
        self.saturated = saturated
        return positions, rates

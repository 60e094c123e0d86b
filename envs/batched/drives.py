"""The crane drives of a batch of envs: ``crane_rl.physics.drives.RateLimitedDrives`` on (N, n_drives) arrays.

The same limits in the same order (rate clip, acceleration clip, first-order lag before them, end
stops checked at the asked-for times, a rate cut at a stop), so the batched envs' drives follow the
scalar scenes' to rounding. The scalar class keeps its own per-drive float arithmetic: it is what
the archived v0 rows were recorded with, and numpy's per-call cost would slow the PyBullet envs.
"""

from __future__ import annotations

import math

import numpy as np

from crane_rl.physics.drives import SATURATION_KINDS, DriveLimits


class BatchedDrives:
    """Rate-, acceleration- and travel-limited drives, one row per sub-env."""

    def __init__(self, limits: DriveLimits, dt: float, n: int):
        self.dt = float(dt)
        self.rate_max = np.asarray(limits.rate_max, dtype=float)
        self._max_change = np.asarray(limits.accel_max, dtype=float) * self.dt
        self._low = np.asarray(limits.position_min, dtype=float)
        self._high = np.asarray(limits.position_max, dtype=float)
        shape = (n, len(self.rate_max))
        self.position, self.rate, self._lagged = np.zeros(shape), np.zeros(shape), np.zeros(shape)
        self.saturation = np.zeros((n, len(SATURATION_KINDS), shape[1]), dtype=bool)
        self.lag_gain = np.ones(n)
        self.lagging = np.zeros(n, dtype=bool)

    def reset(self, i: int, position: np.ndarray, lag_s: float) -> None:
        """Sub-env ``i`` at rest at ``position``, with a first-order command lag of ``lag_s`` s (0: none)."""
        if not (math.isfinite(lag_s) and lag_s >= 0.0):
            raise ValueError(f"drive lag must be a non-negative number of seconds, got {lag_s!r}")
        self.position[i], self.rate[i], self._lagged[i] = position, 0.0, 0.0
        self.saturation[i] = False
        self.lagging[i] = lag_s > 0
        self.lag_gain[i] = -math.expm1(-self.dt / lag_s) if lag_s > 0 else 1.0

    def advance(self, rate_command: np.ndarray, fractions: np.ndarray) -> np.ndarray:
        """One control step for every sub-env; the positions at the given fractions of the period,
        shape (N, len(fractions), n_drives) (``RateLimitedDrives.advance``)."""
        lagged = self._lagged + self.lag_gain[:, None] * (rate_command - self._lagged)
        self._lagged = np.where(self.lagging[:, None], lagged, self._lagged)
        command = np.where(self.lagging[:, None], lagged, rate_command)
        clipped = np.minimum(np.maximum(command, -self.rate_max), self.rate_max)
        start = self.rate
        new_rate = np.minimum(np.maximum(clipped, start - self._max_change), start + self._max_change)
        f = np.asarray(fractions, dtype=float)[None, :, None]
        change = (new_rate - start)[:, None, :] * f
        x = self.position[:, None, :] + (self.dt * f) * (start[:, None, :] + 0.5 * change)
        outside = (x < self._low) | (x > self._high)
        positions = np.minimum(np.maximum(x, self._low), self._high)
        self.saturation = np.stack([clipped != command, new_rate != clipped, outside.any(axis=1)], axis=1)
        self.rate = np.where(outside[:, -1], 0.0, new_rate)
        self.position = positions[:, -1].copy()
        return positions

    @property
    def saturated(self) -> np.ndarray:
        """Which drives any limit clipped in the last step, (N, n_drives)."""
        return self.saturation.any(axis=1)

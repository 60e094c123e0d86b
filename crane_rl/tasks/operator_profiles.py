"""Operator command profiles: what the crane driver asks for, as functions of time.

The thesis routes the operator's luff/slew (or jib/trolley) commands through the DPF controller
"transparently" (seed sections 3.3-3.4): the operator commands *rates*, the controller integrates
them into operator angles (eqs. 3.22-3.23 use "the integrated operator-commanded luffing and
slewing rates"). Each profile here is a small declarative dataclass that gives, at time ``t``,
both the commanded rate and its exact integral (the operator angle or trolley radius), so no
numerical integration error creeps into the operator target.

Profiles (one axis each; SI units, radians or metres):

* :class:`Hold` -- a constant position, zero rate.
* :class:`SinusoidalSweep` -- ``start + amplitude (1 - cos(2 pi t / period)) / 2``: out through
  ``amplitude`` and back every ``period`` seconds (seed Fig. 4.4: 90 deg every 40 s; scale model
  Fig. 5.3: every 8 s).
* :class:`Trapezoid` -- a point-to-point move with a trapezoidal velocity profile: constant
  acceleration, cruise, constant deceleration (seed 5.4, Figs. 5.6 and 5.9); it degenerates to a
  triangle when the distance is too short to reach the cruise rate.

:class:`OperatorProfile` bundles two axes (luff and slew, or jib angle and trolley radius) and
returns an :class:`OperatorCommand` (position and rate arrays of shape (2,)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from crane_rl.util.checks import require_range

__all__ = ["Hold", "SinusoidalSweep", "Trapezoid", "OperatorCommand", "OperatorProfile"]


@dataclass(frozen=True)
class OperatorCommand:
    """The operator's command at one instant: integrated positions and commanded rates, shape (2,)."""

    position: np.ndarray
    rate: np.ndarray


@dataclass(frozen=True)
class Hold:
    """Hold ``position`` (rad or m): zero commanded rate."""

    position: float = 0.0

    def __call__(self, t: float | np.ndarray) -> tuple[np.ndarray | float, np.ndarray | float]:
        if np.ndim(t) == 0:
            return 0.0, self.position
        t = np.asarray(t, dtype=float)
        return np.zeros_like(t) + 0.0, np.zeros_like(t) + self.position

    @property
    def duration(self) -> float:
        return 0.0


@dataclass(frozen=True)
class SinusoidalSweep:
    """``start + amplitude (1 - cos(2 pi (t - t_start)/period)) / 2`` for t >= t_start.

    Starts at rest (zero rate) at ``start``, reaches ``start + amplitude`` at half a period and is
    back at ``start`` after each full period. ``cycles`` limits the number of periods (None: forever);
    before ``t_start`` and after the last cycle it holds ``start``.
    """

    start: float
    amplitude: float
    period: float
    t_start: float = 0.0
    cycles: float | None = None

    def __post_init__(self) -> None:
        require_range("period", self.period, 0.0, None, low_inclusive=False)
        require_range("amplitude", self.amplitude)
        if self.cycles is not None:
            require_range("cycles", self.cycles, 0.0, None)

    def __call__(self, t: float | np.ndarray) -> tuple[np.ndarray | float, np.ndarray | float]:
        tau = np.asarray(t, dtype=float) - self.t_start
        active = tau >= 0.0
        if self.cycles is not None:
            active &= tau <= self.cycles * self.period
        w = 2.0 * math.pi / self.period
        rate = np.where(active, 0.5 * self.amplitude * w * np.sin(w * tau), 0.0)
        pos = self.start + np.where(active, 0.5 * self.amplitude * (1.0 - np.cos(w * tau)), 0.0)
        return rate, pos

    @property
    def peak_rate(self) -> float:
        return abs(0.5 * self.amplitude * 2.0 * math.pi / self.period)

    @property
    def peak_accel(self) -> float:
        return abs(0.5 * self.amplitude * (2.0 * math.pi / self.period) ** 2)


@dataclass(frozen=True)
class Trapezoid:
    """Point-to-point move from ``start`` by ``distance`` with a trapezoidal velocity profile.

    Constant acceleration ``accel`` up to ``cruise_rate``, cruise, constant deceleration to rest;
    a triangle if ``distance`` is too short to reach the cruise rate. Starts at ``t_start``.
    """

    start: float
    distance: float
    cruise_rate: float
    accel: float
    t_start: float = 0.0

    def __post_init__(self) -> None:
        require_range("cruise_rate", self.cruise_rate, 0.0, None, low_inclusive=False)
        require_range("accel", self.accel, 0.0, None, low_inclusive=False)
        require_range("distance", self.distance)

    @property
    def _phases(self) -> tuple[float, float, float]:
        """(acceleration time, cruise time, peak rate)."""
        d = abs(self.distance)
        t_acc = self.cruise_rate / self.accel
        if self.accel * t_acc**2 >= d:  # triangle
            t_acc = math.sqrt(d / self.accel)
            return t_acc, 0.0, self.accel * t_acc
        return t_acc, (d - self.accel * t_acc**2) / self.cruise_rate, self.cruise_rate

    @property
    def duration(self) -> float:
        t_acc, t_cruise, _ = self._phases
        return 2.0 * t_acc + t_cruise

    @property
    def t_end(self) -> float:
        return self.t_start + self.duration

    def __call__(self, t: float | np.ndarray) -> tuple[np.ndarray | float, np.ndarray | float]:
        t_acc, t_cruise, v = self._phases
        a = self.accel
        sign = 1.0 if self.distance >= 0 else -1.0
        t1, t2, t3 = t_acc, t_acc + t_cruise, 2.0 * t_acc + t_cruise
        d1 = 0.5 * a * t1**2
        d2 = d1 + v * t_cruise
        if np.ndim(t) == 0:  # the env's per-step call: the same arithmetic without np.select's cost
            tau = max(float(t) - self.t_start, 0.0)
            s = tau - t2
            if tau < t1:
                rate, dist = a * tau, 0.5 * a * (tau * tau)
            elif tau < t2:
                rate, dist = v, d1 + v * (tau - t1)
            elif tau < t3:
                rate, dist = v - a * s, d2 + v * s - 0.5 * a * (s * s)
            else:
                rate, dist = 0.0, abs(self.distance)
            return sign * rate, self.start + sign * dist
        tau = np.clip(np.asarray(t, dtype=float) - self.t_start, 0.0, None)
        rate = np.select([tau < t1, tau < t2, tau < t3], [a * tau, v + 0.0 * tau, v - a * (tau - t2)], 0.0)
        s = tau - t2
        dist = np.select(
            [tau < t1, tau < t2, tau < t3],
            [0.5 * a * tau**2, d1 + v * (tau - t1), d2 + v * s - 0.5 * a * s**2],
            abs(self.distance),
        )
        return sign * rate, self.start + sign * dist


AxisProfile = Hold | SinusoidalSweep | Trapezoid


@dataclass(frozen=True)
class OperatorProfile:
    """Two-axis operator command: (luff, slew) for the ship crane, (jib angle, trolley) for the tower."""

    axis0: AxisProfile
    axis1: AxisProfile

    def __call__(self, t: float) -> OperatorCommand:
        r0, p0 = self.axis0(t)
        r1, p1 = self.axis1(t)
        return OperatorCommand(position=np.array([float(p0), float(p1)]), rate=np.array([float(r0), float(r1)]))

    @classmethod
    def hold(cls, position0: float, position1: float) -> OperatorProfile:
        return cls(Hold(position0), Hold(position1))

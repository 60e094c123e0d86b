"""Delayed-position feedback (DPF) control law of the seed thesis, chapter 3.

Structure (seed Fig. 3.5, sections 3.3-3.4)::

    operator luff/slew (or jib/trolley) -- integrated operator rates
        -> inertial target of the suspension point as for a stationary ship   (eqs. 3.22-3.23 / 3.26-3.27)
        +  gain x delayed horizontal payload offset from the suspension point   (eqs. 3.24-3.25)
        -> inverse kinematics with the *measured* ship pose                     (eqs. 3.20-3.21 / 3.26-3.27)
        -> reference luff/slew (jib/trolley) -> PD tracking -> drive rate commands

The delayed payload offset is resolved along the slew heading h (ship yaw + slew, or the jib
angle): with e_r = (cos h, sin h) and e_t = (-sin h, cos h)::

    offset = k_in L sin(mu_in(t - tau_in)) cos(mu_out(t - tau_in)) e_r + k_out L sin(mu_out(t - tau_out)) e_t

(the OCR'd eqs. 3.24-3.25 lose the minus sign of e_t's x component). With e_r along the boom this
is the thesis's eqs. (3.1)-(3.2) in the boom frame, so the linearised loop is eq. (3.10).

Pure law, thin state
--------------------
The law is a *pure function* of the current measurements and a window of past sway angles:
``ShipCraneDPF.command(measurement, sway_history)`` and ``TowerCraneDPF.command(...)`` keep no
state. ``sway_history`` is an array of shape (N, 2) -- columns (in-plane, out-of-plane) inertial
sway angles in rad, sampled every ``history_dt`` seconds, the LAST row the newest sample (the
current measurement) -- with at least ``law.history_samples`` rows. An environment can therefore
hand a policy an observation holding that window and evaluate DPF from the observation alone.
:class:`DPFController` is the stateful wrapper used for simulations: it keeps the window in a
:class:`DelayLine` and estimates the ship-pose rate and acceleration from the last three poses.

Sensors: the law reads only what a real crane measures (seed 3.3: cable angles, luff and slew
angles and rates, ship motion sensors, cable length). It never reads the payload position or
velocity. The ship-pose *rate* and *acceleration* (MRU outputs) are optional inputs: without the
rate, the feedforward of the ship-motion part of the reference rate is dropped and only the
proportional term tracks it, which on the worst case leaves the tip ~4 cm (no acceleration) or
~1.5 m (no rate; uncompensated: 1.6 m) off its target, so an observation for DPF should carry them (or the last three
poses, from which :meth:`DPFController.pose_derivatives` estimates them).

PD tracking
-----------
The drives are velocity sources (rate commands, rate- and acceleration-limited by the scene). A
PD law on the position error then reads ``u = Kd q_ref' + Kp (q_ref - q)`` with Kd = 1: the
feedforward of the reference rate is the "D" part and makes tracking exact for an ideal drive.
``q_ref'`` is the exact time derivative of the reference, from the Jacobians of the kinematics:
``q_ref' = J_q^{-1} (target' - d tip/d pose . pose')``, where ``target'`` holds the operator rates
and the rate of the delayed offset (sway rates at t - tau by central differences of the window,
plus the turning of e_r, e_t with the slew heading). Cable-length changes are not fed forward.
Look-ahead: a drive reaches a commanded rate by a linear ramp over one control period, so its
position lags a rate command by about one period. The law therefore evaluates the reference for
t + lead (lead = one control period by default): the delayed part exactly, by reading the window
at tau - lead; the operator target and the ship pose by extrapolation with their rates (and the
ship's acceleration, if measured or estimated). The proportional term compares that reference with
the drive position extrapolated by its measured rate. Without it, the achieved delay is tau plus
one period and the zero-gain boom tip misses its inertial target by ~4 cm in the worst case; with
it, by < 5 mm, and the tower crane's measured decay rate agrees with eq. 3.10 to ~1 %
(tests/test_dpf.py).
The proportional term is limited by a braking curve ``|p| <= sqrt(2 b a_max |e|)`` (b = 0.5 by
default) so a large error is closed without the rate overshooting what the drive's acceleration
limit ``a_max`` can take back. Default gains (``configs/dpf_gains.yaml``): Kp = 0.2 1/s for the
full-scale ship crane and 1 1/s for its scale model (about a third of the pendulation frequency;
with the exact feedforward the P term only corrects drift, and a stiffer loop runs away when a
drive saturates in acceleration: with 1 deg/s^2 ship drives the worst-case peak sway is 2.2 deg at
Kp = 0.2 1/s, 14 deg at 0.5 and 62 deg at 1.0), Kp = 2 1/s for the tower crane's unsaturated lab
drives.
The command is not clipped here: the scene's drives clip rates, accelerations and travel and
report saturation.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from crane_rl.physics.kinematics import (
    boom_tip_inertial,
    boom_tip_target_stationary,
    closest_luff_slew,
    polar_target,
    solve_luff_slew,
    solve_radius_angle,
)
from crane_rl.tasks.operator_profiles import OperatorCommand

__all__ = [
    "delayed_value",
    "delayed_rate",
    "DelayLine",
    "DPFGains",
    "TrackingGains",
    "DPFMeasurement",
    "DPFOutput",
    "ShipCraneDPF",
    "TowerCraneDPF",
    "OperatorOnly",
    "DPFController",
    "load_dpf_gains",
    "load_dpf_settings",
    "DEFAULT_GAINS_FILE",
]

_INDEX_EPS = 1e-9


# --------------------------------------------------------------------------------------------
# fractional delay line
# --------------------------------------------------------------------------------------------
def _check_delay(n: int, dt: float, delay: float) -> None:
    if not (math.isfinite(dt) and dt > 0):
        raise ValueError(f"sample spacing dt must be a positive number, got {dt}")
    if n < 1:
        raise ValueError("the history is empty: it needs at least one sample")
    if not math.isfinite(delay) or delay < 0:
        raise ValueError(f"delay must be a finite number >= 0 s, got {delay}")
    span = (n - 1) * dt
    if delay > span * (1 + _INDEX_EPS) + 1e-12:
        raise ValueError(
            f"delay {delay:.6g} s is longer than the history window: {n} samples at dt = {dt:.6g} s "
            f"span only {span:.6g} s (need at least {math.ceil(delay / dt - _INDEX_EPS) + 1} samples)"
        )


def delayed_value(history: np.ndarray, dt: float, delay: float) -> np.ndarray | float:
    """Value ``delay`` seconds before the newest sample, by linear interpolation.

    ``history`` has shape (N,) or (N, ...) with the LAST element the newest sample and a spacing
    of ``dt`` seconds. The delay need not be a multiple of dt (the thesis's delay line is
    fractional). Exact for signals that are linear between samples. Raises ValueError for
    ``delay < 0`` or ``delay > (N - 1) dt``.
    """
    h = np.asarray(history, dtype=float)
    n = h.shape[0] if h.ndim else 0
    _check_delay(n, float(dt), float(delay))
    x = (n - 1) - float(delay) / float(dt)
    r = round(x)
    if abs(x - r) < _INDEX_EPS * max(1.0, n):
        x = float(r)
    x = min(max(x, 0.0), n - 1.0)
    i = int(math.floor(x))
    if i >= n - 1:
        return h[n - 1].copy() if h.ndim > 1 else float(h[n - 1])
    frac = x - i
    out = h[i] * (1.0 - frac) + h[i + 1] * frac
    return out if h.ndim > 1 else float(out)


def delayed_rate(history: np.ndarray, dt: float, delay: float) -> np.ndarray | float:
    """Time derivative of the history at ``delay`` s before the newest sample.

    Central difference of :func:`delayed_value` over ``[delay - dt/2, delay + dt/2]`` (shifted to
    a one-sided difference at the ends of the window); exact for quadratics sampled at dt when the
    delay is a whole number of samples plus a half, and second-order accurate otherwise.
    """
    h = np.asarray(history, dtype=float)
    n = h.shape[0] if h.ndim else 0
    _check_delay(n, float(dt), float(delay))
    if n < 2:
        return np.zeros(h.shape[1:]) if h.ndim > 1 else 0.0
    span = (n - 1) * dt
    half = 0.5 * dt
    lo, hi = delay - half, delay + half
    if lo < 0.0:
        lo, hi = 0.0, min(dt, span)
    elif hi > span:
        lo, hi = max(span - dt, 0.0), span
    # older sample is at the larger delay
    return (delayed_value(h, dt, lo) - delayed_value(h, dt, hi)) / (hi - lo)


class DelayLine:
    """Ring buffer of the last ``capacity_s`` seconds of a signal sampled every ``dt`` seconds.

    ``push(x)`` appends the newest sample; ``read(delay)`` interpolates with :func:`delayed_value`
    on :meth:`window`. Before the buffer has filled, the missing past is the *first* pushed value
    held constant (the payload hung at its initial angle before t = 0), so a read never fails
    for a delay within the capacity.
    """

    def __init__(self, capacity_s: float, dt: float):
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"DelayLine: dt must be a positive number, got {dt}")
        if not (math.isfinite(capacity_s) and capacity_s >= 0):
            raise ValueError(f"DelayLine: capacity_s must be a finite number >= 0, got {capacity_s}")
        self.dt = float(dt)
        self.capacity_s = float(capacity_s)
        self.size = int(math.ceil(capacity_s / dt - _INDEX_EPS)) + 1
        self._buf: np.ndarray | None = None
        self._head = 0  # index of the newest sample

    @classmethod
    def with_samples(cls, n_samples: int, dt: float) -> DelayLine:
        line = cls((int(n_samples) - 1) * dt, dt)
        line.size = int(n_samples)
        return line

    def reset(self, x0: np.ndarray | float | None = None) -> None:
        """Forget the past; with ``x0`` fill the whole window with it."""
        self._buf = None
        self._head = 0
        if x0 is not None:
            self.push(x0)

    def push(self, x: np.ndarray | float) -> None:
        x = np.asarray(x, dtype=float)
        if self._buf is None:
            self._buf = np.repeat(x[None, ...], self.size, axis=0)
            self._head = self.size - 1
            return
        if x.shape != self._buf.shape[1:]:
            raise ValueError(f"DelayLine.push: sample shape {x.shape} differs from {self._buf.shape[1:]}")
        self._head = (self._head + 1) % self.size
        self._buf[self._head] = x

    def window(self) -> np.ndarray:
        """The stored samples, oldest first, newest last: shape (size, ...)."""
        if self._buf is None:
            raise ValueError("DelayLine is empty: push a sample first")
        return np.roll(self._buf, self.size - 1 - self._head, axis=0)

    def read(self, delay: float) -> np.ndarray | float:
        return delayed_value(self.window(), self.dt, delay)

    def __len__(self) -> int:
        return self.size


# --------------------------------------------------------------------------------------------
# gains
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class DPFGains:
    """Gains and delays (s) of the in-plane and out-of-plane loops (eqs. 3.24-3.25).

    |k| < 1 is required: eq. 3.10 is a neutral delay equation whose difference operator is unstable
    for |k| >= 1 (ValueError). Whether a pair is *stable* depends on the pendulum; use
    :meth:`check` (the controllers call it) to get the predicted decay rates and an
    ``UnstableGainWarning`` with the growth rate for unstable pairs.
    """

    k_in: float
    k_out: float
    tau_in: float
    tau_out: float

    def __post_init__(self) -> None:
        for name in ("k_in", "k_out", "tau_in", "tau_out"):
            v = getattr(self, name)
            if not isinstance(v, (int, float, np.floating, np.integer)) or not math.isfinite(float(v)):
                raise ValueError(f"DPFGains.{name} must be a finite number, got {v!r}")
        for name in ("k_in", "k_out"):
            if abs(getattr(self, name)) >= 1.0:
                raise ValueError(
                    f"DPFGains.{name} = {getattr(self, name)}: |k| must be < 1. The controlled pendulum "
                    "(eq. 3.10) is a neutral delay equation; for |k| >= 1 its difference operator "
                    "mu'(t) + k mu'(t - tau) is unstable and no delay stabilises the loop"
                )
        for name in ("tau_in", "tau_out"):
            if getattr(self, name) < 0:
                raise ValueError(f"DPFGains.{name} must be >= 0 s, got {getattr(self, name)}")

    @classmethod
    def uniform(cls, k: float, tau: float) -> DPFGains:
        return cls(k, k, tau, tau)

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> DPFGains:
        values = dict(values)
        if set(values) == {"k", "tau"}:
            return cls.uniform(float(values["k"]), float(values["tau"]))
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - names)
        missing = sorted(names - set(values))
        if unknown or missing:
            raise ValueError(
                f"DPF gains: unknown keys {unknown}, missing keys {missing}; give {sorted(names)} or just k and tau"
            )
        return cls(**{k: float(v) for k, v in values.items()})

    @property
    def max_delay(self) -> float:
        return max(self.tau_in, self.tau_out)

    def check(self, omega_n: float, c: float = 0.0, history_s: float | None = None) -> tuple[float, float]:
        """Predicted decay rates (1/s) of the in-plane and out-of-plane loops (eq. 3.10).

        Uses :func:`crane_rl.control.stability.check_gain_delay`: ValueError if a delay exceeds
        ``history_s``, ``UnstableGainWarning`` (with the growth rate) for an unstable pair.
        """
        from crane_rl.control.stability import check_gain_delay

        rates = []
        for k, tau in ((self.k_in, self.tau_in), (self.k_out, self.tau_out)):
            if k == 0.0:  # no feedback: the open pendulum decays at c
                if history_s is not None and tau > history_s:
                    raise ValueError(f"delay tau={tau} s exceeds the available history of {history_s} s")
                rates.append(float(c))
            else:
                rates.append(float(check_gain_delay(k, tau, omega_n, c, history_s)))
        return rates[0], rates[1]


@dataclass(frozen=True)
class TrackingGains:
    """PD tracking of the reference drive positions (see module docstring).

    ``kp``: proportional gains (1/s) for the two drives; ``feedforward``: add the exact reference
    rate (the PD's derivative part); ``brake_fraction``: fraction b of each drive's acceleration
    limit used by the braking curve |p| <= sqrt(2 b a_max |e|) (0 disables it); ``lead_s``: look-ahead
    (s) compensating the drives' response, None = one control period (see the module docstring).
    """

    kp: tuple[float, float] = (2.0, 2.0)
    feedforward: bool = True
    brake_fraction: float = 0.5
    lead_s: float | None = None

    def __post_init__(self) -> None:
        kp = tuple(float(v) for v in np.broadcast_to(np.asarray(self.kp, dtype=float), (2,)))
        object.__setattr__(self, "kp", kp)
        if not all(math.isfinite(v) and v >= 0 for v in kp):
            raise ValueError(f"TrackingGains.kp must be two finite numbers >= 0 (1/s), got {self.kp}")
        if not (math.isfinite(self.brake_fraction) and 0.0 <= self.brake_fraction <= 1.0):
            raise ValueError(f"TrackingGains.brake_fraction must be in [0, 1], got {self.brake_fraction}")
        if self.lead_s is not None and not (math.isfinite(self.lead_s) and self.lead_s >= 0):
            raise ValueError(f"TrackingGains.lead_s must be None or a finite number >= 0 s, got {self.lead_s}")

    @classmethod
    def from_dict(cls, values: Mapping[str, Any] | None) -> TrackingGains:
        values = dict(values or {})
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - names)
        if unknown:
            raise ValueError(f"tracking gains: unknown keys {unknown}; valid keys are {sorted(names)}")
        if "kp" in values:
            values["kp"] = tuple(np.broadcast_to(np.asarray(values["kp"], dtype=float), (2,)))
        return cls(**values)


# --------------------------------------------------------------------------------------------
# measurements and outputs
# --------------------------------------------------------------------------------------------
def _vec(x, n: int, name: str) -> np.ndarray:
    a = np.asarray(x, dtype=float).reshape(-1)
    if a.shape != (n,):
        raise ValueError(f"{name} must have {n} components, got shape {np.shape(x)}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite, got {a.tolist()}")
    return a


@dataclass(frozen=True)
class DPFMeasurement:
    """What the controller measures at one instant (sway angles come separately, as a window).

    ``operator_position``/``operator_rate``: the operator's integrated command and rate,
    (luff, slew) in rad for the ship crane, (jib angle rad, trolley radius m) for the tower crane.
    ``drive_position``/``drive_rate``: the drive encoders, same order. ``platform_pose``: ship
    (sway, surge, heave, roll, pitch, yaw), zero for a land crane; ``platform_rate`` and
    ``platform_accel``: its first and second time derivatives (an MRU measures both), or None if not
    measured (the acceleration only refines the look-ahead of the ship-motion feedforward).
    """

    operator_position: np.ndarray
    operator_rate: np.ndarray
    drive_position: np.ndarray
    drive_rate: np.ndarray
    cable_length: float
    platform_pose: np.ndarray = field(default_factory=lambda: np.zeros(6))
    platform_rate: np.ndarray | None = None
    platform_accel: np.ndarray | None = None

    def __post_init__(self) -> None:
        for name in ("operator_position", "operator_rate", "drive_position", "drive_rate"):
            object.__setattr__(self, name, _vec(getattr(self, name), 2, name))
        object.__setattr__(self, "platform_pose", _vec(self.platform_pose, 6, "platform_pose"))
        if self.platform_rate is not None:
            object.__setattr__(self, "platform_rate", _vec(self.platform_rate, 6, "platform_rate"))
        if self.platform_accel is not None:
            object.__setattr__(self, "platform_accel", _vec(self.platform_accel, 6, "platform_accel"))
        if not (math.isfinite(self.cable_length) and self.cable_length > 0):
            raise ValueError(f"cable_length must be a positive number, got {self.cable_length}")

    @classmethod
    def from_state(
        cls,
        state,
        operator: OperatorCommand,
        platform_rate: np.ndarray | None = None,
        platform_accel: np.ndarray | None = None,
    ) -> DPFMeasurement:
        """From a scene's ``SceneState`` (its sensor fields only) and the operator command."""
        return cls(
            operator_position=operator.position,
            operator_rate=operator.rate,
            drive_position=state.drive_position,
            drive_rate=state.drive_rate,
            cable_length=float(state.cable_length),
            platform_pose=state.platform_pose,
            platform_rate=platform_rate,
            platform_accel=platform_accel,
        )


@dataclass(frozen=True)
class DPFOutput:
    """Everything one evaluation of the law produced (SI; inertial xy; references and targets are for
    t + lead, see the module docstring)."""

    rate_command: np.ndarray  # drive rate commands (rad/s, or m/s for the trolley)
    reference_position: np.ndarray  # reference drive positions from the inverse kinematics
    reference_rate: np.ndarray  # their time derivative (the feedforward)
    operator_target: np.ndarray  # eqs. 3.22-3.23 / 3.26-3.27
    offset: np.ndarray  # gain x delayed payload offset, eqs. 3.24-3.25
    target: np.ndarray  # operator_target + offset
    delayed_sway: np.ndarray  # (mu_in(t - tau_in), mu_out(t - tau_in), mu_out(t - tau_out))
    clipped: bool = False  # the reference was clipped to the drive's travel (tower trolley)


# --------------------------------------------------------------------------------------------
# the laws
# --------------------------------------------------------------------------------------------
def _braked_p(err: np.ndarray, tracking: TrackingGains, accel_max: np.ndarray) -> np.ndarray:
    """Proportional term Kp e, limited by the braking curve sqrt(2 b a_max |e|) (a_max may be inf)."""
    p = np.asarray(tracking.kp) * err
    if tracking.brake_fraction > 0:
        a = np.asarray(accel_max, dtype=float)
        finite = np.isfinite(a)
        limit = np.full_like(p, np.inf)
        limit[finite] = np.sqrt(2.0 * tracking.brake_fraction * a[finite] * np.abs(err[finite]))
        p = np.sign(p) * np.minimum(np.abs(p), limit)
    return p


class _DPFLaw:
    """Shared parts: history handling, delayed offset, PD tracking."""

    def __init__(
        self,
        gains: DPFGains,
        tracking: TrackingGains | None,
        history_dt: float,
        accel_max: np.ndarray,
        omega_n: float,
        damping: float,
        check_stability: bool,
    ):
        if not isinstance(gains, DPFGains):
            raise TypeError(f"gains must be a DPFGains, got {type(gains).__name__}")
        if not (math.isfinite(history_dt) and history_dt > 0):
            raise ValueError(f"history_dt must be a positive number of seconds, got {history_dt}")
        self.gains = gains
        self.tracking = tracking or TrackingGains()
        self.history_dt = float(history_dt)
        self.accel_max = np.asarray(accel_max, dtype=float)
        self.omega_n = float(omega_n)
        self.damping = float(damping)
        self.lead = self.history_dt if self.tracking.lead_s is None else float(self.tracking.lead_s)
        # window: the longest delay plus half a sample for the central-difference rate
        self.history_samples = int(math.ceil(gains.max_delay / self.history_dt + 0.5 - _INDEX_EPS)) + 1
        self.predicted_decay_rate = (
            gains.check(self.omega_n, self.damping) if check_stability else (float("nan"), float("nan"))
        )

    @property
    def history_s(self) -> float:
        return (self.history_samples - 1) * self.history_dt

    def _history(self, sway_history: np.ndarray) -> np.ndarray:
        h = np.asarray(sway_history, dtype=float)
        if h.ndim != 2 or h.shape[1] != 2:
            raise ValueError(
                f"sway_history must have shape (N, 2) (in-plane, out-of-plane; newest last), got {h.shape}"
            )
        if h.shape[0] < self.history_samples:
            raise ValueError(
                f"sway_history holds {h.shape[0]} samples ({(h.shape[0] - 1) * self.history_dt:.4g} s at "
                f"dt = {self.history_dt:.4g} s) but the delays (tau_in = {self.gains.tau_in} s, "
                f"tau_out = {self.gains.tau_out} s) need {self.history_samples} samples"
            )
        if not np.all(np.isfinite(h[-self.history_samples :])):
            raise ValueError("sway_history contains NaN or inf within the delay window")
        return h[-self.history_samples :]

    def _offset(
        self, h: np.ndarray, length: float, heading: float, heading_rate: float
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Gain x delayed payload offset (eqs. 3.24-3.25), its rate, and the delayed angles."""
        g, dt = self.gains, self.history_dt
        # evaluated for t + lead: the delayed part is read exactly from the window at tau - lead
        t_in, t_out = max(g.tau_in - self.lead, 0.0), max(g.tau_out - self.lead, 0.0)
        heading = heading + self.lead * heading_rate
        mi, mo = delayed_value(h, dt, t_in)
        mi_r, mo_r = delayed_rate(h, dt, t_in)
        mo2 = float(delayed_value(h[:, 1], dt, t_out))
        mo2_r = float(delayed_rate(h[:, 1], dt, t_out))
        a_in = math.sin(mi) * math.cos(mo)
        a_in_r = math.cos(mi) * math.cos(mo) * mi_r - math.sin(mi) * math.sin(mo) * mo_r
        a_out = math.sin(mo2)
        a_out_r = math.cos(mo2) * mo2_r
        e_r = np.array([math.cos(heading), math.sin(heading)])
        e_t = np.array([-e_r[1], e_r[0]])
        radial, tangential = g.k_in * length * a_in, g.k_out * length * a_out
        offset = radial * e_r + tangential * e_t
        rate = (
            g.k_in * length * a_in_r * e_r
            + g.k_out * length * a_out_r * e_t
            + heading_rate * (radial * e_t - tangential * e_r)
        )
        return offset, rate, np.array([mi, mo, mo2])

    def _pd(self, ref: np.ndarray, ref_rate: np.ndarray, position: np.ndarray, rate: np.ndarray) -> np.ndarray:
        """PD tracking; ``ref``/``ref_rate`` are for t + lead, compared with the drive extrapolated to then."""
        tr = self.tracking
        err = ref - (position + self.lead * rate)
        return (ref_rate if tr.feedforward else 0.0) + _braked_p(err, tr, self.accel_max)

    def command(self, measurement: DPFMeasurement, sway_history: np.ndarray) -> np.ndarray:
        """Drive rate commands (pure function of the measurement and the sway window)."""
        return self.evaluate(measurement, sway_history).rate_command

    def evaluate(self, measurement: DPFMeasurement, sway_history: np.ndarray) -> DPFOutput:
        raise NotImplementedError


class ShipCraneDPF(_DPFLaw):
    """DPF for the ship-mounted boom crane (seed 3.3, Fig. 3.5). Drives: (luff, slew), rad."""

    def __init__(
        self,
        gains: DPFGains,
        config=None,
        tracking: TrackingGains | None = None,
        history_dt: float | None = None,
        check_stability: bool = True,
        strict_reach: bool = True,
    ):
        """``strict_reach=False``: an unreachable boom-tip target is replaced by the closest reachable
        one (bounded least squares, ``DPFOutput.clipped``) instead of raising -- what a policy in a
        benchmark must do in heavy seas."""
        from crane_rl.physics.scenes.ship_crane import ShipCraneConfig

        self.strict_reach = strict_reach
        self.config = config or ShipCraneConfig()
        cfg = self.config
        self.boom_base = np.asarray(cfg.boom_base, dtype=float)
        self.boom_length = float(cfg.boom_length)
        super().__init__(
            gains,
            tracking,
            1.0 / cfg.control_hz if history_dt is None else history_dt,
            np.radians([cfg.luff_accel_max_deg, cfg.slew_accel_max_deg]),
            math.sqrt(cfg.gravity / cfg.cable_length),
            cfg.damping,
            check_stability,
        )

    def _tip_xy(self, q: np.ndarray, pose: np.ndarray) -> np.ndarray:
        return boom_tip_inertial(q[0], q[1], pose, self.boom_base, self.boom_length)[:2]

    def operator_target(
        self, luff: float, slew: float, luff_rate: float = 0.0, slew_rate: float = 0.0
    ) -> tuple[np.ndarray, np.ndarray]:
        """Eqs. 3.22-3.23 and their time derivative."""
        xy = boom_tip_target_stationary(luff, slew, self.boom_base, self.boom_length)
        lb, cl, sl, cs, ss = self.boom_length, math.cos(luff), math.sin(luff), math.cos(slew), math.sin(slew)
        rate = lb * np.array([-sl * cs * luff_rate - cl * ss * slew_rate, -sl * ss * luff_rate + cl * cs * slew_rate])
        return xy, rate

    def evaluate(self, measurement: DPFMeasurement, sway_history: np.ndarray) -> DPFOutput:
        m = measurement
        h = self._history(sway_history)
        lead = self.lead
        # ship pose and its rate extrapolated to t + lead
        pose, pose_rate = m.platform_pose, m.platform_rate
        if pose_rate is not None:
            accel = m.platform_accel if m.platform_accel is not None else np.zeros(6)
            pose = pose + lead * pose_rate + 0.5 * lead**2 * accel
            pose_rate = pose_rate + lead * accel
        op = m.operator_position + lead * m.operator_rate
        x_i, x_i_rate = self.operator_target(*op, *m.operator_rate)
        heading = m.platform_pose[5] + m.drive_position[1]
        heading_rate = m.drive_rate[1] + (m.platform_rate[5] if m.platform_rate is not None else 0.0)
        offset, offset_rate, delayed = self._offset(h, m.cable_length, heading, heading_rate)
        target = x_i + offset
        try:
            q_ref = np.array(
                solve_luff_slew(target, pose, self.boom_base, self.boom_length, initial=tuple(m.drive_position))
            )
        except ValueError as exc:
            if not self.strict_reach:
                cfg = self.config
                q_ref = np.array(
                    closest_luff_slew(
                        target,
                        pose,
                        self.boom_base,
                        self.boom_length,
                        tuple(m.drive_position),
                        (math.radians(cfg.luff_min_deg), math.radians(cfg.luff_max_deg)),
                    )
                )
                return DPFOutput(
                    rate_command=self._pd(q_ref, np.zeros(2), m.drive_position, m.drive_rate),
                    reference_position=q_ref,
                    reference_rate=np.zeros(2),
                    operator_target=x_i,
                    offset=offset,
                    target=target,
                    delayed_sway=delayed,
                    clipped=True,
                )
            raise ValueError(
                f"DPF boom-tip target {np.round(target, 3).tolist()} m (operator target "
                f"{np.round(x_i, 3).tolist()} m + delayed-offset {np.round(offset, 3).tolist()} m) is out "
                f"of the boom's reach for ship pose {np.round(pose, 4).tolist()}: {exc}"
            ) from exc
        # Jacobians by central differences (the kinematics are smooth; O(eps^2) error ~ 1e-12).
        eps = 1e-6
        jac = np.column_stack(
            [
                (self._tip_xy(q_ref + d, pose) - self._tip_xy(q_ref - d, pose)) / (2 * eps)
                for d in (np.array([eps, 0.0]), np.array([0.0, eps]))
            ]
        )
        target_rate = x_i_rate + offset_rate
        if pose_rate is not None and np.any(pose_rate):
            ship_rate = (self._tip_xy(q_ref, pose + eps * pose_rate) - self._tip_xy(q_ref, pose - eps * pose_rate)) / (
                2 * eps
            )
            target_rate = target_rate - ship_rate
        q_ref_rate = np.linalg.solve(jac, target_rate)
        return DPFOutput(
            rate_command=self._pd(q_ref, q_ref_rate, m.drive_position, m.drive_rate),
            reference_position=q_ref,
            reference_rate=q_ref_rate,
            operator_target=x_i,
            offset=offset,
            target=target,
            delayed_sway=delayed,
        )


class TowerCraneDPF(_DPFLaw):
    """DPF for the tower crane (seed 3.4). Drives: (jib angle rad, trolley radius m)."""

    def __init__(
        self,
        gains: DPFGains,
        config=None,
        tracking: TrackingGains | None = None,
        history_dt: float | None = None,
        check_stability: bool = True,
    ):
        from crane_rl.physics.scenes.tower_crane import TowerCraneConfig

        self.config = config or TowerCraneConfig()
        cfg = self.config
        super().__init__(
            gains,
            tracking or TrackingGains(kp=(10.0, 10.0)),
            1.0 / cfg.control_hz if history_dt is None else history_dt,
            np.array([math.radians(cfg.slew_accel_max_deg), cfg.trolley_accel_max]),
            math.sqrt(cfg.gravity / cfg.cable_length),
            cfg.damping,
            check_stability,
        )

    def evaluate(self, measurement: DPFMeasurement, sway_history: np.ndarray) -> DPFOutput:
        m, cfg = measurement, self.config
        h = self._history(sway_history)
        theta_i, r_i = m.operator_position + self.lead * m.operator_rate
        theta_i_rate, r_i_rate = m.operator_rate
        x_i = polar_target(r_i, theta_i)
        e_r_i = np.array([math.cos(theta_i), math.sin(theta_i)])
        x_i_rate = r_i_rate * e_r_i + r_i * theta_i_rate * np.array([-e_r_i[1], e_r_i[0]])
        offset, offset_rate, delayed = self._offset(h, m.cable_length, m.drive_position[0], m.drive_rate[0])
        target = x_i + offset
        target_rate = x_i_rate + offset_rate
        radius, angle = solve_radius_angle(target, reference_angle=m.drive_position[0])
        if radius < 1e-6:
            raise ValueError(
                f"DPF trolley target {target.tolist()} m lies on the slew axis: the jib angle is undefined there"
            )
        e_r = np.array([math.cos(angle), math.sin(angle)])
        e_t = np.array([-e_r[1], e_r[0]])
        ref_rate = np.array([float(e_t @ target_rate) / radius, float(e_r @ target_rate)])
        clipped = not (cfg.trolley_min <= radius <= cfg.trolley_max)
        if clipped:
            radius = min(max(radius, cfg.trolley_min), cfg.trolley_max)
            ref_rate[1] = 0.0
        ref = np.array([angle, radius])
        return DPFOutput(
            rate_command=self._pd(ref, ref_rate, m.drive_position, m.drive_rate),
            reference_position=ref,
            reference_rate=ref_rate,
            operator_target=x_i,
            offset=offset,
            target=target,
            delayed_sway=delayed,
            clipped=clipped,
        )


class OperatorOnly:
    """The uncontrolled crane: the drives track the operator's own (ship-frame) positions.

    Same PD tracking as DPF (``u = operator_rate + Kp (operator_position - q)``) but no inertial
    target and no feedback, i.e. the thesis's "controller turned off". Pure, like the DPF laws.
    """

    history_samples = 1

    def __init__(
        self, tracking: TrackingGains | None = None, accel_max: np.ndarray | None = None, history_dt: float = 1.0
    ):
        self.tracking = tracking or TrackingGains()
        self.accel_max = np.full(2, np.inf) if accel_max is None else np.asarray(accel_max, dtype=float)
        self.history_dt = float(history_dt)
        self.lead = self.history_dt if self.tracking.lead_s is None else float(self.tracking.lead_s)

    @classmethod
    def for_law(cls, law: _DPFLaw) -> OperatorOnly:
        """Operator-only tracking with the same PD gains and drive limits as ``law``."""
        return cls(law.tracking, law.accel_max, law.history_dt)

    def evaluate(self, measurement: DPFMeasurement, sway_history: np.ndarray | None = None) -> DPFOutput:
        m = measurement
        err = m.operator_position + self.lead * m.operator_rate - (m.drive_position + self.lead * m.drive_rate)
        p = _braked_p(err, self.tracking, self.accel_max)
        z = np.zeros(2)
        return DPFOutput(
            rate_command=m.operator_rate + p,
            reference_position=m.operator_position,
            reference_rate=m.operator_rate,
            operator_target=z,
            offset=z,
            target=z,
            delayed_sway=np.zeros(3),
        )

    def command(self, measurement: DPFMeasurement, sway_history: np.ndarray | None = None) -> np.ndarray:
        return self.evaluate(measurement, sway_history).rate_command


class DPFController:
    """Stateful wrapper for simulations: keeps the sway window and estimates the ship-pose rate.

    ``reset(state)`` fills the window with the initial sway angles (constant pre-history);
    ``controller(state, operator)`` pushes the newest angles and returns the law's rate command.
    The ship-pose rate and acceleration, when not given, are estimated from the last three measured
    poses: the derivatives at the newest sample of the quadratic through them (a second-order
    backward difference for the rate; first order on the second step, zero on the first).
    """

    def __init__(self, law: _DPFLaw | OperatorOnly, estimate_platform_rate: bool = True):
        self.law = law
        self.estimate_platform_rate = estimate_platform_rate
        self.dt = law.history_dt
        self.line = DelayLine.with_samples(max(law.history_samples, 2), self.dt)
        self._poses: list[np.ndarray] = []
        self.last_output: DPFOutput | None = None

    def reset(self, state) -> None:
        self.line.reset(np.array([state.sway_in, state.sway_out]))
        self._poses = [np.asarray(state.platform_pose, dtype=float).copy()]
        self.last_output = None

    def pose_derivatives(self) -> tuple[np.ndarray | None, np.ndarray | None]:
        """Estimated (rate, acceleration) of the ship pose at the newest sample."""
        p, dt = self._poses, self.dt
        if not self.estimate_platform_rate:
            return None, None
        if len(p) >= 3:
            return (3 * p[-1] - 4 * p[-2] + p[-3]) / (2 * dt), (p[-1] - 2 * p[-2] + p[-3]) / dt**2
        if len(p) == 2:
            return (p[-1] - p[-2]) / dt, np.zeros(6)
        return np.zeros(6), np.zeros(6)

    def __call__(
        self,
        state,
        operator: OperatorCommand,
        platform_rate: np.ndarray | None = None,
        platform_accel: np.ndarray | None = None,
        push: bool = True,
    ) -> np.ndarray:
        if push:
            self.observe(state)
        if platform_rate is None:
            platform_rate, est_accel = self.pose_derivatives()
            platform_accel = est_accel if platform_accel is None else platform_accel
        measurement = DPFMeasurement.from_state(state, operator, platform_rate, platform_accel)
        self.last_output = self.law.evaluate(measurement, self.line.window())
        return self.last_output.rate_command

    def observe(self, state) -> None:
        """Record a measurement without computing a command (e.g. while the controller is off)."""
        self.line.push(np.array([state.sway_in, state.sway_out]))
        self._poses = (self._poses + [np.asarray(state.platform_pose, dtype=float).copy()])[-3:]


# --------------------------------------------------------------------------------------------
# configuration
# --------------------------------------------------------------------------------------------
DEFAULT_GAINS_FILE = Path(__file__).resolve().parents[2] / "configs" / "dpf_gains.yaml"


def _gains_file(path: str | Path | None) -> Path | Any:
    if path is not None:
        p = Path(path)
        if not p.is_file():
            raise FileNotFoundError(f"DPF gains file '{p}' not found")
        return p
    try:  # installed package: configs/ ships as the data package crane_rl.configs
        from importlib.resources import files

        res = files("crane_rl.configs") / "dpf_gains.yaml"
        if res.is_file():
            return res
    except (ModuleNotFoundError, TypeError):
        pass
    return DEFAULT_GAINS_FILE


def _load_yaml(path: str | Path | None) -> dict:
    import yaml

    data = yaml.safe_load(_gains_file(path).read_text())
    if not isinstance(data, dict):
        raise ValueError("DPF gains file must map crane names to gain settings")
    return data


def load_dpf_entry(name: str, path: str | Path | None = None) -> tuple[DPFGains, TrackingGains, float | None]:
    """Gains, tracking gains and optional ``delay_fraction`` of one crane's entry.

    ``delay_fraction`` (tuned entries only): the delays become that fraction of the measured
    cable's natural period 2 pi sqrt(L/g) instead of fixed seconds, so one setting serves every
    cable length (the best delay is a fixed fraction of T, Fig. 3.2).
    """
    data = _load_yaml(path)
    if name not in data:
        raise ValueError(f"unknown DPF gain set '{name}'; available: {sorted(data)}")
    entry = dict(data[name])
    entry.pop("description", None)
    entry.pop("tuning", None)
    fraction = entry.pop("delay_fraction", None)
    tracking = TrackingGains.from_dict(entry.pop("tracking", None))
    return DPFGains.from_dict(entry), tracking, None if fraction is None else float(fraction)


def load_dpf_settings(name: str, path: str | Path | None = None) -> tuple[DPFGains, TrackingGains]:
    """Gains and tracking gains of one crane (``ship_crane``, ``ship_scale_model``, ``tower_crane``)."""
    gains, tracking, _ = load_dpf_entry(name, path)
    return gains, tracking


def load_dpf_gains(name: str, path: str | Path | None = None) -> DPFGains:
    """The seed's default gains for ``name`` from ``configs/dpf_gains.yaml`` (or ``path``)."""
    return load_dpf_settings(name, path)[0]

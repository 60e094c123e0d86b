"""Delayed-position feedback (DPF) control law of the thesis, chapter 3: the pure ship and tower laws.

Structure (thesis Fig. 3.5, sections 3.3-3.4)::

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

Pure law
--------
The law is a *pure function* of the current measurements and a window of past sway angles:
``ShipCraneDPF.command(measurement, sway_history)`` and ``TowerCraneDPF.command(...)`` keep no
state. ``sway_history`` is an array of shape (N, 2) -- columns (in-plane, out-of-plane) inertial
sway angles in rad, sampled every ``history_dt`` seconds, the LAST row the newest sample (the
current measurement) -- with at least ``law.history_samples`` rows. An environment can therefore
hand a policy an observation holding that window and evaluate DPF from the observation alone
(``crane_rl.control.controller.DPFController`` keeps the window for simulations).
``evaluate`` computes the delayed offset (eqs. 3.24-3.25) and hands it to ``track(measurement,
offset, offset_rate)``, the tracking half alone (inverse kinematics, PD): any other offset of the
inertial target can be tracked the same way.

Sensors: the law reads only what a real crane measures (thesis 3.3: cable angles, luff and slew
angles and rates, ship motion sensors, cable length). It never reads the payload position or
velocity. The ship-pose *rate* and *acceleration* (MRU outputs) are optional inputs: without the
rate, the feedforward of the ship-motion part of the reference rate is dropped and only the
proportional term tracks it, so the boom tip drifts off its target (without the acceleration,
slightly; ``tests/test_dpf.py::test_zero_gain_holds_the_operator_target_under_ship_motion``
measures the tip error with both). An observation for DPF should therefore carry them (or the
last three poses, from which ``DPFController.pose_derivatives`` estimates them).

Measurement filter
------------------
The encoders' sway angles carry sensor noise; central differences of the window turn it into a
rate noise of about sqrt(2) sigma / dt, which the reference-rate feedforward passes straight to
the drives (sign changes several times a second, saturation). With ``gains.filter_half_width_s``
> 0 the delayed angles and rates are read through a cubic Savitzky-Golay fit centred on the
delayed point (``crane_rl.control.delay_line.filtered_value_rate``): centred, so no phase lag;
the filter's taps are extra delays of eq. 3.10, analysed by
``crane_rl.control.stability.filtered_decay_rate`` (``predicted_decay_rate``).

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
one period and the zero-gain boom tip lags its inertial target; with it, the tip holds the target
and the tower crane's decay rate follows eq. 3.10 (``tests/test_dpf.py``:
``test_zero_gain_holds_the_operator_target_under_ship_motion``,
``test_tower_decay_matches_the_delay_equation``).
The proportional term is limited by a braking curve ``|p| <= sqrt(2 b a_max |e|)`` (b = 0.5 by
default) so a large error is closed without the rate overshooting what the drive's acceleration
limit ``a_max`` can take back. Default gains (``configs/dpf_gains.yaml``): a low Kp for the ship
crane (about a third of the pendulation frequency or less; with the exact feedforward the P term
only corrects drift, and a stiffer loop runs away when a drive saturates in acceleration), a
stiffer one for the tower crane's unsaturated lab drives.
The command is not clipped here: the scene's drives clip rates, accelerations and travel and
report saturation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from crane_rl.control.delay_line import INDEX_EPS, filtered_value_rate
from crane_rl.control.gains import DPFGains, TrackingGains
from crane_rl.physics.crane_config import CraneConfig, ShipCraneConfig, TowerCraneConfig
from crane_rl.physics.kinematics import (
    boom_tip_inertial,
    boom_tip_target_stationary,
    closest_luff_slew,
    polar_target,
    solve_luff_slew,
    solve_radius_angle,
)
from crane_rl.tasks.operator_profiles import OperatorCommand

__all__ = ["DPFMeasurement", "DPFOutput", "DPFLaw", "ShipCraneDPF", "TowerCraneDPF", "braked_p"]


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


def braked_p(err: np.ndarray, tracking: TrackingGains, accel_max: np.ndarray) -> np.ndarray:
    """Proportional term Kp e, limited by the braking curve sqrt(2 b a_max |e|) (a_max may be inf);
    ``err`` is (2,) or a batch of rows (N, 2)."""
    p = np.asarray(tracking.kp) * err
    if tracking.brake_fraction > 0:
        a = np.asarray(accel_max, dtype=float)
        finite = np.isfinite(a)
        limit = np.full_like(p, np.inf)
        limit[..., finite] = np.sqrt(2.0 * tracking.brake_fraction * a[finite] * np.abs(err[..., finite]))
        p = np.sign(p) * np.minimum(np.abs(p), limit)
    return p


class DPFLaw:
    """Shared parts: history handling, delayed offset, PD tracking.

    A subclass names its crane's config class and default tracking gains; the law reads the
    control period, the drives' acceleration limits, the pendulum's frequency and the damping off the
    config. ``history_dt`` defaults to the control period (the env's history samples).
    """

    config_cls: type[CraneConfig]
    default_tracking: TrackingGains

    def __init__(
        self,
        gains: DPFGains,
        config: CraneConfig | None = None,
        tracking: TrackingGains | None = None,
        history_dt: float | None = None,
        check_stability: bool = True,
    ):
        if not isinstance(gains, DPFGains):
            raise TypeError(f"gains must be a DPFGains, got {type(gains).__name__}")
        self.config = cfg = config or self.config_cls()
        history_dt = 1.0 / cfg.control_hz if history_dt is None else history_dt
        if not (math.isfinite(history_dt) and history_dt > 0):
            raise ValueError(f"history_dt must be a positive number of seconds, got {history_dt}")
        self.gains = gains
        self.tracking = tracking or self.default_tracking
        self.history_dt = float(history_dt)
        self.accel_max = np.asarray(cfg.drive_limits().accel_max, dtype=float)
        self.omega_n = math.sqrt(cfg.gravity / cfg.cable_length)
        self.damping = float(cfg.damping)
        self.lead = self.history_dt if self.tracking.lead_s is None else float(self.tracking.lead_s)
        # window: the longest delay plus half a sample for the central-difference rate
        self.history_samples = int(math.ceil(gains.max_delay / self.history_dt + 0.5 - INDEX_EPS)) + 1
        # measurement filter: centred on the read point tau - lead, so it needs m older samples
        self.filter_samples = int(round(gains.filter_half_width_s / self.history_dt))
        if self.filter_samples:
            newest_read = max(gains.max_delay - self.lead, 0.0) / self.history_dt
            self.history_samples = max(
                self.history_samples, int(math.ceil(newest_read + 0.5 - INDEX_EPS)) + self.filter_samples + 1
            )
        self.predicted_decay_rate = (
            gains.check(
                self.omega_n, self.damping, sampling=(self.history_dt, self.lead, float(np.mean(self.tracking.kp)))
            )
            if check_stability
            else (float("nan"), float("nan"))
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
        (mi, mo), (mi_r, mo_r) = filtered_value_rate(h, dt, t_in, self.filter_samples)
        mo2, mo2_r = filtered_value_rate(h[:, 1], dt, t_out, self.filter_samples)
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
        return (ref_rate if tr.feedforward else 0.0) + braked_p(err, tr, self.accel_max)

    def command(self, measurement: DPFMeasurement, sway_history: np.ndarray) -> np.ndarray:
        """Drive rate commands (pure function of the measurement and the sway window)."""
        return self.evaluate(measurement, sway_history).rate_command

    def evaluate(self, measurement: DPFMeasurement, sway_history: np.ndarray) -> DPFOutput:
        """The delayed offset from the sway window (eqs. 3.24-3.25), resolved along the crane's
        :meth:`heading`, then :meth:`track`."""
        heading, heading_rate = self.heading(measurement)
        offset, offset_rate, delayed = self._offset(
            self._history(sway_history), measurement.cable_length, heading, heading_rate
        )
        return self.track(measurement, offset, offset_rate, delayed)

    def heading(self, measurement: DPFMeasurement) -> tuple[float, float]:
        """The slew heading h (rad) the offset is resolved along (e_r = (cos h, sin h)), and its rate."""
        raise NotImplementedError

    def track(
        self,
        measurement: DPFMeasurement,
        offset: np.ndarray,
        offset_rate: np.ndarray,
        delayed_sway: np.ndarray | None = None,
    ) -> DPFOutput:
        """DPF's tracking half: the suspension point to ``operator target + offset`` (inertial xy, m).

        Inverse kinematics with the measured ship pose (eqs. 3.20-3.21 / 3.26-3.27) gives the
        reference drive positions, PD with the reference rate's feedforward the rate command (module
        docstring). ``offset``/``offset_rate`` are for t + lead. :meth:`evaluate` passes DPF's delayed
        offset; anything else may move the suspension point (an env's ``target_offset`` action mode).
        ``delayed_sway`` is recorded in the output (NaN when None: no sway feedback)."""
        raise NotImplementedError


class ShipCraneDPF(DPFLaw):
    """DPF for the ship-mounted boom crane (seed 3.3, Fig. 3.5). Drives: (luff, slew), rad."""

    config_cls = ShipCraneConfig
    default_tracking = TrackingGains()

    def __init__(
        self,
        gains: DPFGains,
        config: ShipCraneConfig | None = None,
        tracking: TrackingGains | None = None,
        history_dt: float | None = None,
        check_stability: bool = True,
        strict_reach: bool = True,
    ):
        """``strict_reach=False``: an unreachable boom-tip target is replaced by the closest reachable
        one (bounded least squares, ``DPFOutput.clipped``) instead of raising -- what a policy in a
        benchmark must do in heavy seas."""
        self.strict_reach = strict_reach
        super().__init__(gains, config, tracking, history_dt, check_stability)
        self.boom_base = np.asarray(self.config.boom_base, dtype=float)
        self.boom_length = float(self.config.boom_length)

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

    def heading(self, m: DPFMeasurement) -> tuple[float, float]:
        """Slew heading in the inertial frame (ship yaw + slew) and its rate."""
        heading_rate = m.drive_rate[1] + (m.platform_rate[5] if m.platform_rate is not None else 0.0)
        return m.platform_pose[5] + m.drive_position[1], heading_rate

    def track(
        self,
        measurement: DPFMeasurement,
        offset: np.ndarray,
        offset_rate: np.ndarray,
        delayed_sway: np.ndarray | None = None,
    ) -> DPFOutput:
        m = measurement
        lead = self.lead
        # ship pose and its rate extrapolated to t + lead
        pose, pose_rate = m.platform_pose, m.platform_rate
        if pose_rate is not None:
            accel = m.platform_accel if m.platform_accel is not None else np.zeros(6)
            pose = pose + lead * pose_rate + 0.5 * lead**2 * accel
            pose_rate = pose_rate + lead * accel
        op = m.operator_position + lead * m.operator_rate
        x_i, x_i_rate = self.operator_target(*op, *m.operator_rate)
        delayed = np.full(3, np.nan) if delayed_sway is None else delayed_sway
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


class TowerCraneDPF(DPFLaw):
    """DPF for the tower crane (seed 3.4). Drives: (jib angle rad, trolley radius m)."""

    config_cls = TowerCraneConfig
    default_tracking = TrackingGains(kp=(10.0, 10.0))

    def heading(self, m: DPFMeasurement) -> tuple[float, float]:
        """The jib angle and its rate."""
        return m.drive_position[0], m.drive_rate[0]

    def track(
        self,
        measurement: DPFMeasurement,
        offset: np.ndarray,
        offset_rate: np.ndarray,
        delayed_sway: np.ndarray | None = None,
    ) -> DPFOutput:
        m, cfg = measurement, self.config
        theta_i, r_i = m.operator_position + self.lead * m.operator_rate
        theta_i_rate, r_i_rate = m.operator_rate
        x_i = polar_target(r_i, theta_i)
        e_r_i = np.array([math.cos(theta_i), math.sin(theta_i)])
        x_i_rate = r_i_rate * e_r_i + r_i * theta_i_rate * np.array([-e_r_i[1], e_r_i[0]])
        delayed = np.full(3, np.nan) if delayed_sway is None else delayed_sway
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

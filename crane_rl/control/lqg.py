"""A causal LQG sway controller: a Kalman filter on the linear sway model and an LQR designed on it.

One control step (``command``), for each horizontal inertial axis with the same matrices
(``crane_rl.control.sway_model``):

1. *Measure*: the payload offset ``d`` from the encoders' sway angles (eq. 2.1 projected), the
   suspension point's position and velocity from the drive encoders and the MRU's ship pose and
   rate (``crane_rl.control.suspension``), the operator's target and its rate; ``o`` and ``z`` are
   the suspension point relative to that target.
2. *Estimate*: a steady-state Kalman filter on ``(d, d', e)`` (``e`` a random-walk disturbance
   acceleration: gusts, the parametric excitation of heave, model error), driven by the measured
   acceleration of the suspension point over the last step, corrects with the measured ``d``. It
   replaces DPF's delayed, differentiated angles: the rate comes from the model, not from
   differences of noisy samples.
3. *Regulate*: ``z = -K (d - e / omega_n^2, d', o, z_now)`` with the LQR gain of the stage cost
   (sway, tracking, the drives' acceleration): the suspension point's velocity relative to the
   target at the end of the step. The offset is taken about the disturbance's equilibrium: a steady
   force leans the payload by ``e / omega_n^2`` wherever the suspension point is, and an LQR that
   regulates the absolute offset moves the suspension point downwind to chase that lean (on
   tower_v1_ood's 3-5 N gusts it abandoned the target in 47 of 64 episodes). Subclasses
   (``crane_rl.control.mpc``) replace this step.
4. *Realise*: the drive rates that give the suspension point that velocity, the ship's own
   contribution fed forward: ``q' = J^-1 (z + x_op' - v_ship)`` with ``J`` the drives' Jacobian and
   the ship's velocity extrapolated to the end of the step with the MRU's acceleration (as DPF
   looks ahead by one period, ``crane_rl.control.law``).

Gains are designed per cable length (cached per centimetre: the observation carries the length)
on the crane config's damping factor; the design noise levels are :class:`EstimatorNoise`.
The controller keeps the filter's state between steps: ``reset`` at every episode start.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from crane_rl.control.law import DPFMeasurement
from crane_rl.control.suspension import suspension_for, sway_offset
from crane_rl.control.sway_model import (
    AxisModel,
    SwayWeights,
    axis_model,
    estimator_transition,
    kalman_gain,
    lqr_gain,
    stage_cost,
)
from crane_rl.physics.crane_config import CraneConfig
from crane_rl.util.checks import require_range

__all__ = ["EstimatorNoise", "LQGController", "StepContext"]


@dataclass(frozen=True)
class EstimatorNoise:
    """The noise levels the Kalman filter is designed for (not the scenario's, which it cannot know).

    ``angle_sd_deg``: the sway encoders' noise (the suites draw 0-0.2 deg); ``accel_sd``: white
    acceleration noise on ``d''`` as a fraction of g (unmodelled forces); ``disturbance_sd``: the
    random-walk step of the disturbance acceleration per second, as a fraction of g."""

    angle_sd_deg: float = 0.1
    accel_sd: float = 0.002
    disturbance_sd: float = 0.002

    def __post_init__(self) -> None:
        require_range("angle_sd_deg", self.angle_sd_deg, 0.0, None, low_inclusive=False)
        require_range("accel_sd", self.accel_sd, 0.0, None, low_inclusive=False)
        require_range("disturbance_sd", self.disturbance_sd, 0.0, None)


@dataclass(frozen=True)
class StepContext:
    """What one step measured, for the regulator: the drives' Jacobian ``jacobian`` (2, 2) and its
    inverse, the operator target's rate, the ship's velocity at the suspension point now and
    extrapolated to the end of the step, the drive rates and the step's time ``t`` (s, from the
    episode's start)."""

    jacobian: np.ndarray
    jacobian_inverse: np.ndarray
    operator_rate: np.ndarray
    ship_velocity: np.ndarray
    ship_velocity_next: np.ndarray
    operator_drive_rate: np.ndarray
    drive_rate: np.ndarray
    drive_position: np.ndarray
    t: float


class LQGController:
    """The causal LQG controller of the module docstring for one crane ``config`` at ``control_dt``."""

    def __init__(
        self,
        config: CraneConfig,
        control_dt: float,
        weights: SwayWeights | None = None,
        noise: EstimatorNoise | None = None,
        tracking_ref: float = 1.0,
    ):
        require_range("control_dt", control_dt, 0.0, None, low_inclusive=False)
        require_range("tracking_ref", tracking_ref, 0.0, None, low_inclusive=False)
        self.config = config
        self.dt = float(control_dt)
        self.weights = weights or SwayWeights()
        self.noise = noise or EstimatorNoise()
        self.tracking_ref = float(tracking_ref)
        self.suspension = suspension_for(config)
        limits = config.drive_limits()
        self.rate_max = np.asarray(limits.rate_max, dtype=float)
        self.accel_max = np.asarray(limits.accel_max, dtype=float)
        self.gravity = float(config.gravity)
        self._designs: dict[float, tuple] = {}
        self.reference_scales = self.scales(*self.suspension.nominal_configuration(config))
        self.reset()

    # -- design ------------------------------------------------------------------------------
    def scales(self, q: np.ndarray, pose: np.ndarray) -> tuple[float, float]:
        """Reference acceleration and velocity of the suspension point (m/s^2, m/s): what the weaker
        drive gives at configuration ``q`` (the columns of the Jacobian times the limits). The
        design uses the crane's nominal configuration, so the gains depend on the cable alone."""
        columns = np.linalg.norm(self.suspension.jacobian(q, pose), axis=0)
        return float(np.min(columns * self.accel_max)), float(np.min(columns * self.rate_max))

    def design(self, cable_length: float) -> tuple[AxisModel, np.ndarray, np.ndarray, np.ndarray]:
        """The control-step model, its LQR gain and cost-to-go, and the Kalman gain, for this cable."""
        key = round(float(cable_length), 2)
        cached = self._designs.get(key)
        if cached is None:
            length = max(key, 1e-2)
            model = axis_model(math.sqrt(self.gravity / length), float(self.config.damping), self.dt)
            q, r, n = stage_cost(self.weights, length, self.tracking_ref, *self.reference_scales, self.dt)
            k, p = lqr_gain(model, q, r, n)
            g = self.gravity
            kf = kalman_gain(
                model,
                measurement_sd=length * math.radians(self.noise.angle_sd_deg),
                accel_noise_sd=self.noise.accel_sd * g,
                disturbance_sd=self.noise.disturbance_sd * g * math.sqrt(self.dt),
            )
            cached = self._designs[key] = (model, k, p, kf)
        return cached

    # -- running -----------------------------------------------------------------------------
    def reset(self) -> None:
        """Forget the episode: the next ``command`` starts the filter from its measurement."""
        self._estimate: np.ndarray | None = None  # (2 axes, 3): d, d', e
        self._support_velocity: np.ndarray | None = None
        self._t = 0.0

    def command(self, m: DPFMeasurement, sway: np.ndarray) -> np.ndarray:
        """Drive rate commands (2,) for this step's measurement and measured sway angles (rad)."""
        su = self.suspension
        q, pose = m.drive_position, m.platform_pose
        pose_rate = m.platform_rate if m.platform_rate is not None else np.zeros(6)
        pose_accel = m.platform_accel if m.platform_accel is not None else np.zeros(6)
        model, k, _, kf = self.design(m.cable_length)
        jac = su.jacobian(q, pose)
        ship_velocity = su.ship_velocity(q, pose, pose_rate)
        support_velocity = jac @ m.drive_rate + ship_velocity
        target, target_rate = su.operator_target(m.operator_position, m.operator_rate)
        d_measured = sway_offset(sway, m.cable_length, su.heading(q, pose))
        self._filter(model, kf, d_measured, support_velocity)
        self._support_velocity = support_velocity
        o = su.position(q, pose) - target
        z_now = support_velocity - target_rate
        # regulate about the disturbance's equilibrium, d = e / omega_n^2: a steady gust leans the
        # payload whatever the suspension point does, and chasing that lean only abandons the target
        deviation = self._estimate[:, 0] - self._estimate[:, 2] / model.omega_n**2
        x = np.column_stack([deviation, self._estimate[:, 1], o, z_now])  # (2 axes, 4)
        dt = self.dt
        next_pose = pose + dt * pose_rate + 0.5 * dt * dt * pose_accel
        next_q = q + dt * m.drive_rate
        context = StepContext(
            jacobian=jac,
            jacobian_inverse=np.linalg.inv(su.jacobian(next_q, next_pose)),
            operator_rate=target_rate,
            ship_velocity=ship_velocity,
            ship_velocity_next=su.ship_velocity(next_q, next_pose, pose_rate + dt * pose_accel),
            operator_drive_rate=m.operator_rate,
            drive_rate=m.drive_rate,
            drive_position=q,
            t=self._t,
        )
        z = self.regulate(x, self._estimate[:, 2], m.cable_length, context)
        self._t += dt
        return context.jacobian_inverse @ (z + target_rate - context.ship_velocity_next)

    def regulate(self, x: np.ndarray, disturbance: np.ndarray, cable_length: float, context: StepContext) -> np.ndarray:
        """The suspension point's velocity relative to the target at the end of the step (2,): the LQR."""
        _, k, _, _ = self.design(cable_length)
        return -(x @ k)

    def _filter(self, model: AxisModel, gain: np.ndarray, d_measured: np.ndarray, support_velocity: np.ndarray) -> None:
        """One Kalman step per axis: predict with the measured support acceleration, correct with ``d``."""
        if self._estimate is None:
            self._estimate = np.column_stack([d_measured, np.zeros(2), np.zeros(2)])
            return
        accel = (support_velocity - self._support_velocity) / self.dt
        predicted = self._estimate @ estimator_transition(model).T - np.outer(
            accel, np.concatenate([model.pendulum_input, [0.0]])
        )
        self._estimate = predicted + np.outer(d_measured - predicted[:, 0], gain)

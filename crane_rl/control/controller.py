"""Controllers built on the pure laws: the uncontrolled crane and the stateful DPF wrapper.

:class:`OperatorOnly` is the thesis's "controller turned off": the drives track the operator's
own positions with the same PD tracking as DPF (``crane_rl.control.law``). :class:`DPFController`
runs a pure law in a simulation: it keeps the sway window in a
:class:`~crane_rl.control.delay_line.DelayLine` and estimates the ship-pose rate and
acceleration from the last three poses.
"""

from __future__ import annotations

import numpy as np

from crane_rl.control.delay_line import DelayLine
from crane_rl.control.gains import TrackingGains
from crane_rl.control.law import DPFLaw, DPFMeasurement, DPFOutput, braked_p
from crane_rl.tasks.operator_profiles import OperatorCommand

__all__ = ["OperatorOnly", "DPFController"]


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
    def for_law(cls, law: DPFLaw) -> OperatorOnly:
        """Operator-only tracking with the same PD gains and drive limits as ``law``."""
        return cls(law.tracking, law.accel_max, law.history_dt)

    def evaluate(self, measurement: DPFMeasurement, sway_history: np.ndarray | None = None) -> DPFOutput:
        m = measurement
        err = m.operator_position + self.lead * m.operator_rate - (m.drive_position + self.lead * m.drive_rate)
        p = braked_p(err, self.tracking, self.accel_max)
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

    def __init__(self, law: DPFLaw | OperatorOnly, estimate_platform_rate: bool = True):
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

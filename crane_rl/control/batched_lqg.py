"""The causal LQG controller (``crane_rl.control.lqg``) on a batch of cranes at once, for training.

A residual trained on LQG asks its base for a command at every step of every sub-env; row by row,
the scalar controller's kinematics (a dozen small numpy calls per row) took about 94% of a batched
ship training step. :class:`BatchedLQG` runs the same four stages of ``LQGController.command`` on
all rows in one pass of array operations:

1. *Measure*: the suspension point's position and Jacobian, the ship's contribution to its velocity
   (eqs. 3.19-3.21 for the boom tip, through :func:`~crane_rl.physics.kinematics.boom_tip_xy_batch`,
   with the scalar controller's central differences; eqs. 3.26-3.27 in closed form for the trolley),
   the operator's target and its rate (eqs. 3.22-3.23), the payload offset (eq. 2.1 projected);
2. *Estimate*: the steady-state Kalman step, each row with its own cable length's gains;
3. *Regulate*: the LQR about the disturbance's equilibrium;
4. *Realise*: the drive rates through the inverse Jacobian at the end of the step.

The designs (the gains per centimetre of cable) are the scalar controller's own cache, so the two
cannot drift apart in what they design; ``tests/test_batched_lqg.py`` pins the commands row for row
to the scalar controller's through whole episodes and resets. The scalar controller keeps its
``math`` arithmetic: the leaderboard's ``lqr`` rows were recorded with it. Only the LQR regulator
is batched; the MPC (``crane_rl.control.mpc``) overrides ``regulate`` and stays per row.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from crane_rl.control.lqg import LQGController
from crane_rl.control.suspension import ShipSuspension, TowerSuspension
from crane_rl.control.sway_model import estimator_transition
from crane_rl.physics.kinematics import (
    boom_tip_target_stationary_batch,
    boom_tip_xy_batch,
    boom_tip_xy_jacobian_batch,
    boom_tip_xy_ship_velocity_batch,
)

__all__ = ["BatchedLQG"]


class _ShipKinematics:
    """The boom tip of ``ShipSuspension`` on rows: q (N, 2) = (luff, slew), pose (N, 6)."""

    def __init__(self, su: ShipSuspension):
        self.boom_base, self.boom_length = su.boom_base, su.boom_length

    def position(self, q: np.ndarray, pose: np.ndarray) -> np.ndarray:
        return boom_tip_xy_batch(q, pose, self.boom_base, self.boom_length)

    def jacobian(self, q: np.ndarray, pose: np.ndarray) -> np.ndarray:
        return boom_tip_xy_jacobian_batch(q, pose, self.boom_base, self.boom_length)

    def ship_velocity(self, q: np.ndarray, pose: np.ndarray, pose_rate: np.ndarray) -> np.ndarray:
        return boom_tip_xy_ship_velocity_batch(q, pose, pose_rate, self.boom_base, self.boom_length)

    def operator_target(self, q_op: np.ndarray, q_op_rate: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return boom_tip_target_stationary_batch(q_op, np.asarray(q_op_rate, float), self.boom_base, self.boom_length)

    @staticmethod
    def heading(q: np.ndarray, pose: np.ndarray) -> np.ndarray:
        return pose[:, 5] + q[:, 1]


class _TowerKinematics:
    """The trolley of ``TowerSuspension`` on rows: q (N, 2) = (jib angle, trolley radius)."""

    @staticmethod
    def position(q: np.ndarray, pose: np.ndarray) -> np.ndarray:
        return np.stack([q[:, 1] * np.cos(q[:, 0]), q[:, 1] * np.sin(q[:, 0])], axis=1)

    @staticmethod
    def jacobian(q: np.ndarray, pose: np.ndarray) -> np.ndarray:
        c, s = np.cos(q[:, 0]), np.sin(q[:, 0])
        return np.stack([np.stack([-q[:, 1] * s, c], axis=1), np.stack([q[:, 1] * c, s], axis=1)], axis=1)

    @staticmethod
    def ship_velocity(q: np.ndarray, pose: np.ndarray, pose_rate: np.ndarray) -> np.ndarray:
        return np.zeros((len(q), 2))

    def operator_target(self, q_op: np.ndarray, q_op_rate: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self.position(q_op, None), np.einsum("nij,nj->ni", self.jacobian(q_op, None), q_op_rate)

    @staticmethod
    def heading(q: np.ndarray, pose: np.ndarray) -> np.ndarray:
        return q[:, 0]


def _kinematics(controller: LQGController) -> _ShipKinematics | _TowerKinematics:
    su = controller.suspension
    if isinstance(su, ShipSuspension):
        return _ShipKinematics(su)
    if isinstance(su, TowerSuspension):
        return _TowerKinematics()
    raise TypeError(f"no batched kinematics for {type(su).__name__}")


def _sway_offsets(sway: np.ndarray, cable_length: np.ndarray, heading: np.ndarray) -> np.ndarray:
    """``sway_offset`` on rows: the payload's inertial xy offset (N, 2) from sway angles (N, 2)."""
    radial = cable_length * np.sin(sway[:, 0]) * np.cos(sway[:, 1])
    across = cable_length * np.sin(sway[:, 1])
    c, s = np.cos(heading), np.sin(heading)
    return np.stack([radial * c - across * s, radial * s + across * c], axis=1)


class BatchedLQG:
    """``n`` LQG controllers sharing ``controller``'s crane, step and designs (module docstring).

    ``reset(rows)`` forgets the episodes of the rows where the mask is true (all rows: ``None``);
    ``command(fields, sway)`` steps every row, ``fields`` as for
    :func:`crane_rl.control.batched_law.batched_command`, ``sway`` (N, 2) the measured angles (rad).
    """

    def __init__(self, controller: LQGController, n: int):
        if type(controller).regulate is not LQGController.regulate:
            raise TypeError(f"{type(controller).__name__} replaces the LQR regulator; only LQG is batched")
        self.controller = controller
        self.n = int(n)
        self.dt = controller.dt
        self.kinematics = _kinematics(controller)
        self.estimate = np.zeros((self.n, 2, 3))  # per row and axis: d, d', e
        self.support_velocity = np.zeros((self.n, 2))
        self.fresh = np.ones(self.n, dtype=bool)
        self._design_rows: tuple[np.ndarray | None, tuple[np.ndarray, ...]] = (None, ())

    def reset(self, rows: np.ndarray | None = None) -> None:
        mask = np.ones(self.n, dtype=bool) if rows is None else np.asarray(rows, dtype=bool)
        if mask.shape != (self.n,):
            raise ValueError(f"reset takes a mask of this batch's {self.n} rows, got shape {mask.shape}")
        self.fresh |= mask

    def _designs(self, cable_length: np.ndarray) -> tuple[np.ndarray, ...]:
        """Per row: the estimator transition (3, 3), the input of the measured support acceleration
        (3,), the Kalman gain (3,), the LQR gain (4,) and omega_n, from the scalar controller's cache
        (the rows' arrays are kept while the cables are those of the last call: within episodes)."""
        last, arrays = self._design_rows
        if last is not None and np.array_equal(last, cable_length):
            return arrays
        designs = {}
        for length in {round(float(x), 2) for x in cable_length}:
            model, k, _, kf = self.controller.design(length)
            accel_input = np.concatenate([model.pendulum_input, [0.0]])
            designs[length] = (estimator_transition(model), accel_input, kf, k, model.omega_n)
        rows = [designs[round(float(x), 2)] for x in cable_length]
        arrays = tuple(np.array([row[i] for row in rows]) for i in range(5))
        self._design_rows = (cable_length.copy(), arrays)
        return arrays

    def command(self, fields: Mapping[str, np.ndarray], sway: np.ndarray) -> np.ndarray:
        """Drive rate commands (N, 2) of every row (``LQGController.command`` row by row)."""
        kin, dt = self.kinematics, self.dt
        q = np.asarray(fields["drive_position"], float)
        if q.shape != (self.n, 2):
            raise ValueError(f"this batch has {self.n} rows of 2 drives; got drive_position of shape {q.shape}")
        q_rate, length = np.asarray(fields["drive_rate"], float), np.asarray(fields["cable_length"], float)
        if length.shape != (self.n,) or np.shape(sway) != (self.n, 2):
            raise ValueError(
                f"this batch has {self.n} rows: cable_length must have shape ({self.n},) and sway ({self.n}, 2), "
                f"got {length.shape} and {np.shape(sway)}"
            )
        zeros = np.zeros((len(q), 6))
        pose = np.asarray(fields.get("platform_pose", zeros), float)
        pose_rate = np.asarray(fields.get("platform_rate", zeros), float)
        pose_accel = np.asarray(fields.get("platform_accel", zeros), float)
        transition, accel_input, kalman, lqr, omega_n = self._designs(length)

        jac = kin.jacobian(q, pose)
        ship_velocity = kin.ship_velocity(q, pose, pose_rate)
        support_velocity = np.einsum("nij,nj->ni", jac, q_rate) + ship_velocity
        target, target_rate = kin.operator_target(
            np.asarray(fields["operator_position"], float), fields["operator_rate"]
        )
        d_measured = _sway_offsets(np.asarray(sway, float), length, kin.heading(q, pose))

        accel = (support_velocity - self.support_velocity) / dt
        predicted = np.einsum("naj,nij->nai", self.estimate, transition) - accel[:, :, None] * accel_input[:, None, :]
        corrected = predicted + (d_measured - predicted[:, :, 0])[:, :, None] * kalman[:, None, :]
        first = np.concatenate([d_measured[:, :, None], np.zeros((self.n, 2, 2))], axis=2)
        self.estimate = np.where(self.fresh[:, None, None], first, corrected)
        self.fresh[:] = False
        self.support_velocity = support_velocity

        o = kin.position(q, pose) - target
        z_now = support_velocity - target_rate
        deviation = self.estimate[:, :, 0] - self.estimate[:, :, 2] / omega_n[:, None] ** 2
        x = np.stack([deviation, self.estimate[:, :, 1], o, z_now], axis=2)  # (N, 2 axes, 4)
        next_pose = pose + dt * pose_rate + 0.5 * dt * dt * pose_accel
        next_q = q + dt * q_rate
        jacobian_inverse = np.linalg.inv(kin.jacobian(next_q, next_pose))
        ship_velocity_next = kin.ship_velocity(next_q, next_pose, pose_rate + dt * pose_accel)
        z = -np.einsum("nai,ni->na", x, lqr)
        return np.einsum("nij,nj->ni", jacobian_inverse, z + target_rate - ship_velocity_next)

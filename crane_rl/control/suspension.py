"""The suspension point's kinematics as the model-based references need them, per crane.

The linear sway model (``crane_rl.control.sway_model``) controls the suspension point's inertial
horizontal position relative to the operator's target; these classes map it to and from the
drives: the measured position and velocity (eqs. 3.19-3.21 for the boom tip on the moving ship,
3.26-3.27 for the trolley), the operator's target and its rate (eqs. 3.22-3.23 / 3.26-3.27), the
drives' Jacobian (inertial xy per unit drive motion, the ship pose held) and the velocity the
ship's own motion gives the suspension point (the drives held). Everything is measured: drive
encoders, the MRU's pose and rate; nothing reads the payload.
"""

from __future__ import annotations

import math

import numpy as np

from crane_rl.physics.crane_config import CraneConfig, ShipCraneConfig, TowerCraneConfig
from crane_rl.physics.kinematics import boom_tip_in_ship_rate, boom_tip_inertial, boom_tip_target_stationary

__all__ = ["ShipSuspension", "Suspension", "TowerSuspension", "suspension_for", "sway_offset"]

_EPS = 1e-6  # central differences of smooth kinematics: O(eps^2) ~ 1e-12 relative error


def sway_offset(sway: np.ndarray, cable_length: float, heading: float) -> np.ndarray:
    """The payload's horizontal offset from the suspension point, inertial xy (m), from the inertial
    in-plane / out-of-plane angles and the slew heading (eq. 2.1 projected; the offset of eqs. 3.24-3.25)."""
    mu_in, mu_out = float(sway[0]), float(sway[1])
    radial = cable_length * math.sin(mu_in) * math.cos(mu_out)
    across = cable_length * math.sin(mu_out)
    c, s = math.cos(heading), math.sin(heading)
    return np.array([radial * c - across * s, radial * s + across * c])


class Suspension:
    """Kinematics of one crane's suspension point (module docstring); drive order as the env's."""

    def position(self, q: np.ndarray, pose: np.ndarray) -> np.ndarray:
        """Inertial xy (m) of the suspension point at drive positions ``q`` and ship pose ``pose``."""
        raise NotImplementedError

    def jacobian(self, q: np.ndarray, pose: np.ndarray) -> np.ndarray:
        """d position / d q (2, 2), the ship pose held."""
        columns = []
        for i in range(2):
            dq = np.zeros(2)
            dq[i] = _EPS
            columns.append((self.position(q + dq, pose) - self.position(q - dq, pose)) / (2 * _EPS))
        return np.column_stack(columns)

    def ship_velocity(self, q: np.ndarray, pose: np.ndarray, pose_rate: np.ndarray) -> np.ndarray:
        """The suspension point's inertial xy velocity (m/s) from the ship's motion alone (drives held)."""
        return (self.position(q, pose + _EPS * pose_rate) - self.position(q, pose - _EPS * pose_rate)) / (2 * _EPS)

    def operator_target(self, q_op: np.ndarray, q_op_rate: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The operator's inertial target (m) and its rate (m/s)."""
        raise NotImplementedError

    def nominal_configuration(self, config: CraneConfig) -> tuple[np.ndarray, np.ndarray]:
        """Drive positions and ship pose mid-way in the crane's working range (the design point of scales)."""
        raise NotImplementedError

    def heading(self, q: np.ndarray, pose: np.ndarray) -> float:
        """The slew heading the sway angles are resolved along (rad from inertial x)."""
        raise NotImplementedError


class ShipSuspension(Suspension):
    """The boom tip of the ship crane (drives: luff, slew; eqs. 3.19-3.23)."""

    def __init__(self, config: ShipCraneConfig):
        self.boom_base = np.asarray(config.boom_base, dtype=float)
        self.boom_length = float(config.boom_length)

    def position(self, q: np.ndarray, pose: np.ndarray) -> np.ndarray:
        return boom_tip_inertial(q[0], q[1], pose, self.boom_base, self.boom_length)[:2]

    def operator_target(self, q_op: np.ndarray, q_op_rate: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        xy = boom_tip_target_stationary(q_op[0], q_op[1], self.boom_base, self.boom_length)
        rate = boom_tip_in_ship_rate(q_op[0], q_op[1], q_op_rate[0], q_op_rate[1], self.boom_length)[:2]
        return xy, rate

    def nominal_configuration(self, config: ShipCraneConfig) -> tuple[np.ndarray, np.ndarray]:
        return np.array([math.radians(0.5 * (config.luff_min_deg + config.luff_max_deg)), 0.0]), np.zeros(6)

    def heading(self, q: np.ndarray, pose: np.ndarray) -> float:
        return float(pose[5] + q[1])


class TowerSuspension(Suspension):
    """The trolley of the tower crane (drives: jib angle, trolley radius; eqs. 3.26-3.27)."""

    def position(self, q: np.ndarray, pose: np.ndarray) -> np.ndarray:
        return np.array([q[1] * math.cos(q[0]), q[1] * math.sin(q[0])])

    def jacobian(self, q: np.ndarray, pose: np.ndarray) -> np.ndarray:
        c, s = math.cos(q[0]), math.sin(q[0])
        return np.array([[-q[1] * s, c], [q[1] * c, s]])

    def ship_velocity(self, q: np.ndarray, pose: np.ndarray, pose_rate: np.ndarray) -> np.ndarray:
        return np.zeros(2)

    def operator_target(self, q_op: np.ndarray, q_op_rate: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self.position(q_op, np.zeros(6)), self.jacobian(q_op, np.zeros(6)) @ q_op_rate

    def nominal_configuration(self, config: TowerCraneConfig) -> tuple[np.ndarray, np.ndarray]:
        return np.array([0.0, 0.5 * (config.trolley_min + config.trolley_max)]), np.zeros(6)

    def heading(self, q: np.ndarray, pose: np.ndarray) -> float:
        return float(q[0])


def suspension_for(config: CraneConfig) -> Suspension:
    """The suspension-point kinematics of the crane ``config`` describes."""
    if isinstance(config, ShipCraneConfig):
        return ShipSuspension(config)
    if isinstance(config, TowerCraneConfig):
        return TowerSuspension()
    raise TypeError(f"no suspension kinematics for {type(config).__name__}; expected a ship or tower crane config")

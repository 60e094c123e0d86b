"""Ship-mounted boom crane (the thesis's T-ACS crane, location 2) on a six-DOF motion platform.

Geometry from the seed's Table 4.1 converted to metres (``ShipCraneConfig``). The ship moves as its
motion record prescribes (origin O at its centre of gravity, attitude ``Rz(yaw) Rx(pitch) Ry(roll)``,
the thesis's eq. (3.19) sequence); the slew ring turns about the ship's z axis at the boom base R;
the boom luffs about the slew frame's -y axis (positive luff raises the tip), with its foot on
the slew axis as in eqs. (3.20)-(3.21). The cable hangs from the boom tip, whose inertial position
and velocity come from these kinematics; PyBullet simulates the pendulum (``scenes.base``).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from crane_rl.physics.bullet import pybullet
from crane_rl.physics.crane_config import ShipCraneConfig
from crane_rl.physics.kinematics import boom_tip_in_ship, boom_tip_in_ship_rate, rot_y, rot_z, ship_rotation_and_rate
from crane_rl.physics.scenes.base import CraneScene, SceneState
from crane_rl.physics.sea.records import MotionRecord
from crane_rl.util.checks import require_range


class ShipCraneScene(CraneScene):
    """PyBullet scene of the ship crane. Drives: (luff, slew) in rad; hoist sets the cable length."""

    def __init__(self, config: ShipCraneConfig | None = None, gui: bool = False):
        self.config = config or ShipCraneConfig()
        cfg = self.config
        self.motion: MotionRecord | None = None
        self._boom_base = np.array(cfg.boom_base, dtype=float)
        super().__init__(cfg, gui)

    # -- episode -------------------------------------------------------------------------------
    def reset(
        self,
        motion: MotionRecord,
        luff: float,
        slew: float,
        cable_length: float | None = None,
        sway_in: float = 0.0,
        sway_out: float = 0.0,
        payload_mass: float | None = None,
    ) -> SceneState:
        """Place the crane at t = motion.t0 with the payload at the given inertial sway angles (rad).

        Raises ValueError naming the field for a luff or slew outside the drive's range, a cable
        length outside [cable_length_min, cable_length_max] or sway angles beyond +-89 deg.
        """
        cfg = self.config
        require_range("luff (deg)", np.degrees(luff), cfg.luff_min_deg, cfg.luff_max_deg)
        require_range("slew (deg)", np.degrees(slew), cfg.slew_min_deg, cfg.slew_max_deg)
        length = cfg.cable_length if cable_length is None else float(cable_length)
        self.motion = motion
        self.t = motion.t0
        # Evaluate the record once on the whole control grid: stepping then only indexes arrays.
        n_steps = int(np.floor((motion.t_end - motion.t0) / self.control_dt + 1e-9))
        grid = motion.t0 + self.control_dt * np.arange(n_steps + 1)
        self._pose, self._rate, self._accel = motion.evaluate(grid)
        self._rotation, self._rotation_rate = ship_rotation_and_rate(self._pose[:, 3:], self._rate[:, 3:])
        # The ship one physics substep before each control instant (the backward difference there;
        # only its attitude matrices are needed, so the rates passed are zeros).
        before = motion.position(np.maximum(grid - self.physics_dt, motion.t0))
        self._before_position = before[:, :3]
        self._before_rotation = ship_rotation_and_rate(before[:, 3:], np.zeros_like(before[:, 3:]))[0]
        self._step_index = 0
        self.drives.reset(np.array([luff, slew]))
        r, r_rate = self._boom_in_ship(self.drives.position, self.drives.rate)
        tip, velocity = self._boom_tip(0, r, r_rate)
        return self._reset_pendulum(tip, velocity, length, sway_in, sway_out, payload_mass)

    def _boom_in_ship(self, position: np.ndarray, rate: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Boom tip in the ship frame and its rate for drive (luff, slew) positions and rates."""
        cfg = self.config
        return (
            boom_tip_in_ship(position[0], position[1], self._boom_base, cfg.boom_length),
            boom_tip_in_ship_rate(position[0], position[1], rate[0], rate[1], cfg.boom_length),
        )

    def _boom_tip(self, k: int, r: np.ndarray, r_rate: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Inertial boom-tip position and velocity at control step k (eqs. 3.19-3.21 and their rate)."""
        rotation = self._rotation[k]
        tip = self._pose[k, :3] + rotation @ r
        velocity = self._rate[k, :3] + self._rotation_rate[k] @ r + rotation @ r_rate
        return tip, velocity

    def _suspension_at_step_end(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        k = self._step_index + 1
        if k >= len(self._pose):
            raise ValueError(
                f"the ship-motion record ends at {self.motion.t_end:.2f} s; "
                f"the simulation reached {self.t + self.control_dt:.2f} s"
            )
        self._step_index = k
        positions, _ = self.drives.advance(self.drive_command, self._end_fractions)
        before = boom_tip_in_ship(positions[0, 0], positions[0, 1], self._boom_base, self.config.boom_length)
        tip_before = self._before_position[k] + self._before_rotation[k] @ before
        tip, velocity = self._boom_tip(k, *self._boom_in_ship(self.drives.position, self.drives.rate))
        return tip_before, tip, velocity

    def _heading(self) -> float:
        # Thesis eqs. (3.24)-(3.25): the in-plane axis is the slew heading in the horizontal plane.
        return float(self._pose[self._step_index, 5] + self.drives.position[1])

    def _platform_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        k = self._step_index
        return self._pose[k].copy(), self._rate[k].copy(), self._accel[k].copy()

    # -- display -------------------------------------------------------------------------------
    def _create_visuals(self) -> None:
        cfg = self.config
        v = self.client.createVisualShape
        hull = v(
            pybullet.GEOM_BOX,
            halfExtents=[11.58, 96.47, 6.0],
            rgbaColor=[0.35, 0.4, 0.45, 1],
            visualFramePosition=[0, 0, -6.648 + 6.0 - 2.0],
        )
        house = v(
            pybullet.GEOM_CYLINDER,
            radius=2.5,
            length=4.0,
            rgbaColor=[0.9, 0.7, 0.1, 1],
            visualFramePosition=[0, 0, -2.0],
        )
        boom = v(
            pybullet.GEOM_BOX,
            halfExtents=[cfg.boom_length / 2, 0.5, 0.5],
            rgbaColor=[0.9, 0.6, 0.1, 1],
            visualFramePosition=[cfg.boom_length / 2, 0, 0],
        )
        self._hull, self._house, self._boom = (self._visual_body(shape) for shape in (hull, house, boom))

    def _place_visuals(self) -> None:
        if self.motion is None:
            return
        c, k = self.client, self._step_index
        luff, slew = self.drives.position
        ship = self._rotation[k]
        origin = self._pose[k, :3]
        house = ship @ rot_z(slew)
        foot = origin + ship @ self._boom_base
        for body, position, rotation in (
            (self._hull, origin, ship),
            (self._house, foot, house),
            (self._boom, foot, house @ rot_y(-luff)),
        ):
            c.resetBasePositionAndOrientation(
                body, position.tolist(), Rotation.from_matrix(rotation).as_quat().tolist()
            )

    def _camera(self):
        focus = self._tip - np.array([0.0, 0.0, 0.5 * self.cable_length])
        return (focus + np.array([70.0, -70.0, 30.0])).tolist(), focus.tolist(), [0.0, 0.0, 1.0]

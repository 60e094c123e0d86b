"""Ship-mounted boom crane (the thesis's T-ACS crane, location 2) on a six-DOF motion platform.

Geometry from the seed's Table 4.1 converted to metres (DESIGN section 3). The ship moves as its
motion record prescribes (origin O at its centre of gravity, attitude ``Rz(yaw) Rx(pitch) Ry(roll)``,
the thesis's eq. (3.19) sequence); the slew ring turns about the ship's z axis at the boom base R;
the boom luffs about the slew frame's -y axis (positive luff raises the tip), with its foot on
the slew axis as in eqs. (3.20)-(3.21). The cable hangs from the boom tip, whose inertial position
and velocity come from these kinematics; PyBullet simulates the pendulum (``scenes.base``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet
from scipy.spatial.transform import Rotation

from crane_rl.physics.drives import DriveLimits, RateLimitedDrives
from crane_rl.physics.kinematics import boom_tip_in_ship, boom_tip_in_ship_rate, rot_y, rot_z, ship_rotation_and_rate
from crane_rl.physics.scenes.base import CraneScene, SceneState
from crane_rl.physics.sea.records import MotionRecord
from crane_rl.util.checks import from_mapping, require_divides, require_range


@dataclass(frozen=True)
class ShipCraneConfig:
    """Parameters of the ship crane scene. Angles in degrees here (it is a user-facing config).

    Drive limits are not in the thesis, which assumes drives strong enough to follow the controller
    (section 3.3). Ours: luff 3 deg/s, slew 3 deg/s, both 2 deg/s^2. Holding the boom tip against
    the chapter 4 worst case (2 deg roll at 0.096 Hz moves the 40.7 m high tip by 1.4 m) alone
    needs about 1.9 deg/s and 1.1 deg/s^2 of luff with this geometry, so the DESIGN's example of
    2 deg/s and 1 deg/s^2 saturates the thesis's own design point (measured: 48% of the time,
    peak sway 2.5 deg instead of 1.0 deg). The thesis reports < 1 deg/s luff, which its stated
    geometry does not seem to allow; see results/reproduction.

    ``solver_iterations``: Bullet's constraint iterations; the only constraint left is the hoist
    motor (one row), which converges in one.
    """

    boom_base: tuple[float, float, float] = (8.281, 18.136, 14.636)
    boom_length: float = 36.881
    cable_length: float = 27.1
    payload_mass: float = 20000.0
    payload_size: tuple[float, float, float] = (2.438, 6.096, 2.438)
    damping: float = 0.002
    luff_min_deg: float = 5.0
    luff_max_deg: float = 80.0
    slew_min_deg: float = -180.0
    slew_max_deg: float = 180.0
    luff_rate_max_deg: float = 3.0
    slew_rate_max_deg: float = 3.0
    luff_accel_max_deg: float = 2.0
    slew_accel_max_deg: float = 2.0
    hoist_rate_max: float = 1.0
    cable_length_min: float = 1.0
    cable_length_max: float = 60.0
    physics_hz: float = 240.0
    control_hz: float = 20.0
    solver_iterations: int = 10
    gravity: float = 9.81

    def __post_init__(self) -> None:
        require_range("boom_length", self.boom_length, 0.0, None, low_inclusive=False)
        require_range("cable_length_min", self.cable_length_min, 0.0, None, low_inclusive=False)
        require_range("cable_length_max", self.cable_length_max, self.cable_length_min, None)
        require_range("cable_length", self.cable_length, self.cable_length_min, self.cable_length_max)
        require_range("payload_mass", self.payload_mass, 0.0, None, low_inclusive=False)
        require_range("damping", self.damping, 0.0, None)
        require_range("luff_min_deg", self.luff_min_deg, 0.0, 89.0)
        require_range("luff_max_deg", self.luff_max_deg, self.luff_min_deg, 89.0)
        require_range("slew_max_deg", self.slew_max_deg, self.slew_min_deg, None)
        for name in (
            "luff_rate_max_deg",
            "slew_rate_max_deg",
            "luff_accel_max_deg",
            "slew_accel_max_deg",
            "hoist_rate_max",
            "gravity",
        ):
            require_range(name, getattr(self, name), 0.0, None, low_inclusive=False)
        require_range("solver_iterations", self.solver_iterations, 1, 1000)
        if len(self.boom_base) != 3 or len(self.payload_size) != 3:
            raise ValueError("boom_base and payload_size must have three components (x, y, z)")
        require_divides(self.physics_hz, self.control_hz)

    @classmethod
    def from_dict(cls, values: dict | None) -> ShipCraneConfig:
        values = dict(values or {})
        for key in ("boom_base", "payload_size"):
            if key in values:
                values[key] = tuple(values[key])
        return from_mapping(cls, values, "ship crane config")

    @property
    def natural_period(self) -> float:
        return 2.0 * np.pi * np.sqrt(self.cable_length / self.gravity)


class ShipCraneScene(CraneScene):
    """PyBullet scene of the ship crane. Drives: (luff, slew) in rad; hoist sets the cable length."""

    def __init__(self, config: ShipCraneConfig | None = None, gui: bool = False):
        self.config = config or ShipCraneConfig()
        cfg = self.config
        drives = RateLimitedDrives(
            DriveLimits(
                rate_max=np.radians([cfg.luff_rate_max_deg, cfg.slew_rate_max_deg]),
                accel_max=np.radians([cfg.luff_accel_max_deg, cfg.slew_accel_max_deg]),
                position_min=np.radians([cfg.luff_min_deg, cfg.slew_min_deg]),
                position_max=np.radians([cfg.luff_max_deg, cfg.slew_max_deg]),
            ),
            1.0 / cfg.control_hz,
        )
        self.motion: MotionRecord | None = None
        self._boom_base = np.array(cfg.boom_base, dtype=float)
        super().__init__(
            cfg.physics_hz,
            cfg.control_hz,
            cfg.damping,
            cfg.payload_mass,
            cfg.payload_size,
            cfg.cable_length,
            (cfg.hoist_rate_max, cfg.cable_length_min, cfg.cable_length_max),
            drives,
            cfg.solver_iterations,
            cfg.gravity,
            gui,
        )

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

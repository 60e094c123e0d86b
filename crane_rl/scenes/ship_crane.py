"""Ship-mounted boom crane (the thesis's T-ACS crane, location 2) on a six-DOF motion platform.

Geometry from the seed's Table 4.1 converted to metres (DESIGN section 3). The ship is a chain of
driven joints from a fixed world base: sway (x), surge (y), heave (z), yaw (z), pitch (x), roll
(y) — so the ship attitude is ``Rz(yaw) Rx(pitch) Ry(roll)``, the thesis's eq. (3.19) sequence.
On the ship body (origin O at its centre of gravity) the slew ring turns about the ship's z axis
at the boom base R; the boom luffs about the slew frame's -y axis (positive luff raises the tip),
with its foot on the slew axis as in eqs. (3.20)-(3.21). The cable hangs from the boom tip.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet

from crane_rl.actuators import DriveLimits, RateLimitedDrives
from crane_rl.kinematics import boom_tip_inertial
from crane_rl.motion import MotionRecord
from crane_rl.scenes.base import CraneScene, LinkSpec, SceneState
from crane_rl.validation import from_mapping, require_divides, require_range

# Record channel order (sway, surge, heave, roll, pitch, yaw) -> platform joint order
# (sway, surge, heave, yaw, pitch, roll).
_PLATFORM_ORDER = np.array([0, 1, 2, 5, 4, 3])
_PLATFORM_LINKS = ("sway", "surge", "heave", "yaw", "pitch", "ship")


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

    ``solver_iterations`` = 10: against 50 it moves the worst-case sway by 0.0006 deg over the
    first 30 s and the 200 s peak by 0.01%, and makes a step about 30% cheaper (the driven joints'
    motor constraints dominate Bullet's cost).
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
        for name in ("luff_rate_max_deg", "slew_rate_max_deg", "luff_accel_max_deg", "slew_accel_max_deg",
                     "hoist_rate_max", "gravity"):
            require_range(name, getattr(self, name), 0.0, None, low_inclusive=False)
        require_range("solver_iterations", self.solver_iterations, 1, 1000)
        if len(self.boom_base) != 3 or len(self.payload_size) != 3:
            raise ValueError("boom_base and payload_size must have three components (x, y, z)")
        require_divides(self.physics_hz, self.control_hz)

    @classmethod
    def from_dict(cls, values: dict | None) -> "ShipCraneConfig":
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

    cable_parent = "boom"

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
        super().__init__(cfg.physics_hz, cfg.control_hz, cfg.damping, cfg.payload_mass,
                         (cfg.hoist_rate_max, cfg.cable_length_min, cfg.cable_length_max), drives,
                         cfg.solver_iterations, cfg.gravity, gui)
        li = self.link_index
        self._platform_ids = [li[name] for name in _PLATFORM_LINKS]
        self._drive_ids = [li["boom"], li["slew"]]
        self._driven_ids = self._platform_ids + self._drive_ids + [self.payload]
        self.motion: MotionRecord | None = None

    # -- construction -------------------------------------------------------------------------
    def _link_specs(self) -> list[LinkSpec]:
        cfg = self.config
        v = self.client.createVisualShape
        hull = v(pybullet.GEOM_BOX, halfExtents=[11.58, 96.47, 6.0], rgbaColor=[0.35, 0.4, 0.45, 1],
                 visualFramePosition=[0, 0, -6.648 + 6.0 - 2.0])
        house = v(pybullet.GEOM_CYLINDER, radius=2.5, length=4.0, rgbaColor=[0.9, 0.7, 0.1, 1],
                  visualFramePosition=[0, 0, -2.0])
        boom = v(pybullet.GEOM_BOX, halfExtents=[cfg.boom_length / 2, 0.5, 0.5], rgbaColor=[0.9, 0.6, 0.1, 1],
                 visualFramePosition=[cfg.boom_length / 2, 0, 0])
        box = v(pybullet.GEOM_BOX, halfExtents=[s / 2 for s in cfg.payload_size], rgbaColor=[0.7, 0.1, 0.1, 1])
        heavy, heavy_i = 1e5, (1e7, 1e7, 1e7)
        # Cable joint links sit at the pivot: their mass does not swing, but their inertia adds to
        # the pendulum's (m L^2), so both scale with the payload (a 1:24 model must not see 50 kg).
        cable_mass = 2.5e-3 * cfg.payload_mass
        cable = (cable_mass, (cable_mass * 1e-4 * cfg.cable_length**2,) * 3)
        P, R = pybullet.JOINT_PRISMATIC, pybullet.JOINT_REVOLUTE
        zero = (0.0, 0.0, 0.0)
        return [
            LinkSpec("sway", None, P, (1, 0, 0), zero, heavy, heavy_i),
            LinkSpec("surge", "sway", P, (0, 1, 0), zero, heavy, heavy_i),
            LinkSpec("heave", "surge", P, (0, 0, 1), zero, heavy, heavy_i),
            LinkSpec("yaw", "heave", R, (0, 0, 1), zero, heavy, heavy_i),
            LinkSpec("pitch", "yaw", R, (1, 0, 0), zero, heavy, heavy_i),
            LinkSpec("ship", "pitch", R, (0, 1, 0), zero, heavy, heavy_i, hull),
            LinkSpec("slew", "ship", R, (0, 0, 1), tuple(cfg.boom_base), 1e4, (1e5, 1e5, 1e5), house),
            LinkSpec("boom", "slew", R, (0, -1, 0), zero, 1e4, (1e5, 1e6, 1e6), boom),
            LinkSpec("cable_in", "boom", R, (0, -1, 0), (cfg.boom_length, 0.0, 0.0), *cable),
            LinkSpec("cable_out", "cable_in", R, (1, 0, 0), zero, *cable),
            LinkSpec("payload", "cable_out", P, (0, 0, -1), zero, cfg.payload_mass,
                     self._payload_inertia(cfg.payload_mass), box),
        ]

    # -- episode -------------------------------------------------------------------------------
    def reset(self, motion: MotionRecord, luff: float, slew: float, cable_length: float | None = None,
              sway_in: float = 0.0, sway_out: float = 0.0, payload_mass: float | None = None) -> SceneState:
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
        # Evaluate the record once on the whole substep grid: stepping then only slices arrays.
        n_substeps = int(np.floor((motion.t_end - motion.t0) / self.physics_dt + 1e-9))
        grid = motion.t0 + self.physics_dt * np.arange(n_substeps + 1)
        pose, rate, accel = motion.evaluate(grid)
        self._record_pose, self._record_rate = pose[:, _PLATFORM_ORDER], rate[:, _PLATFORM_ORDER]
        self._record_accel = accel
        self._substep_index = 0
        c = self.client
        for j, joint in enumerate(self._platform_ids):
            c.resetJointState(self.body, joint, self._record_pose[0, j], self._record_rate[0, j])
        c.resetJointState(self.body, self.link_index["boom"], luff, 0.0)
        c.resetJointState(self.body, self.link_index["slew"], slew, 0.0)
        self.drives.reset(np.array([luff, slew]))
        self._reset_cable(length, sway_in, sway_out, payload_mass)
        self.state = self.measure()
        return self.state

    def _driven_targets(self) -> tuple[list[int], list, list]:
        start = self._substep_index + 1
        stop = start + self.substeps
        if stop > len(self._record_pose):
            raise ValueError(f"the ship-motion record ends at {self.motion.t_end:.2f} s; "
                             f"the simulation reached {self.t + self.control_dt:.2f} s")
        self._substep_index = stop - 1
        drive_pos, drive_rate = self.drives.advance(self.drive_command, self._substep_fractions)
        lengths, hoist_rates = self._hoist_targets()
        positions = np.column_stack([self._record_pose[start:stop], drive_pos, lengths])
        velocities = np.column_stack([self._record_rate[start:stop], drive_rate, hoist_rates])
        return self._driven_ids, positions.tolist(), velocities.tolist()

    def _drive_joint_ids(self) -> list[int]:
        return self._drive_ids

    def _heading(self, joint_positions: list[float]) -> float:
        # Thesis eqs. (3.24)-(3.25): the in-plane axis is the slew heading in the horizontal plane.
        return joint_positions[self.link_index["yaw"]] + joint_positions[self.link_index["slew"]]

    def _platform_state(self, joints: list) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        # Pose and rate from the platform joints; the acceleration from the record (Bullet does not
        # report joint accelerations, and the platform follows the record exactly).
        pose, rate = np.empty(6), np.empty(6)
        pose[_PLATFORM_ORDER] = [joints[j][0] for j in self._platform_ids]
        rate[_PLATFORM_ORDER] = [joints[j][1] for j in self._platform_ids]
        return pose, rate, self._record_accel[self._substep_index].copy()

    def _camera(self):
        cfg = self.config
        focus = boom_tip_inertial(*self.drives.position, self.state.platform_pose if self.state else np.zeros(6),
                                  np.array(cfg.boom_base), cfg.boom_length)
        focus = focus - np.array([0.0, 0.0, 0.5 * self.cable_length])
        return (focus + np.array([70.0, -70.0, 30.0])).tolist(), focus.tolist(), [0.0, 0.0, 1.0]

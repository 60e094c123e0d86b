"""Tower crane: a rotating jib with a trolley, the cable hanging from the trolley (seed 3.4, 5.3).

The default is the thesis's scale model (section 5.3): trolley up to about 1 m (40 in) from the
slew axis, 1 m cable (0.498 Hz), a 1:24 model of a 20 t container. ``TowerCraneConfig.full_scale``
gives a full-size variant. The drives are (jib rotation, trolley radius); the suspension point
is the trolley, eqs. (3.26)-(3.27).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet

from crane_rl.actuators import DriveLimits, RateLimitedDrives
from crane_rl.scenes.base import CraneScene, LinkSpec, SceneState
from crane_rl.validation import from_mapping, require_divides, require_range

INCH = 0.0254


@dataclass(frozen=True)
class TowerCraneConfig:
    """Tower crane parameters (SI; angles in degrees).

    The scale model's damping factor is not reported in the thesis; 0.01 1/s gives the same
    relative damping (c / Omega = 0.0032) as the thesis's stability chart (Fig. 3.1, 0.0033).
    Drive limits are documented defaults for a servo-driven lab model.
    """

    tower_height: float = 1.6
    jib_length: float = 1.1
    trolley_min: float = 0.2
    trolley_max: float = 1.05
    cable_length: float = 1.0
    payload_mass: float = 1.45
    payload_size: tuple[float, float, float] = (8 * INCH / 2, 20 * INCH / 2, 8 * INCH / 2)
    damping: float = 0.01
    slew_rate_max_deg: float = 45.0
    slew_accel_max_deg: float = 90.0
    trolley_rate_max: float = 0.5
    trolley_accel_max: float = 2.0
    hoist_rate_max: float = 0.2
    cable_length_min: float = 0.2
    cable_length_max: float = 1.5
    physics_hz: float = 240.0
    control_hz: float = 60.0
    solver_iterations: int = 10
    gravity: float = 9.81

    def __post_init__(self) -> None:
        require_range("tower_height", self.tower_height, 0.0, None, low_inclusive=False)
        require_range("jib_length", self.jib_length, 0.0, None, low_inclusive=False)
        require_range("trolley_min", self.trolley_min, 0.0, self.jib_length)
        require_range("trolley_max", self.trolley_max, self.trolley_min, self.jib_length)
        require_range("cable_length_min", self.cable_length_min, 0.0, None, low_inclusive=False)
        require_range("cable_length_max", self.cable_length_max, self.cable_length_min, self.tower_height)
        require_range("cable_length", self.cable_length, self.cable_length_min, self.cable_length_max)
        require_range("payload_mass", self.payload_mass, 0.0, None, low_inclusive=False)
        require_range("damping", self.damping, 0.0, None)
        for name in ("slew_rate_max_deg", "slew_accel_max_deg", "trolley_rate_max", "trolley_accel_max",
                     "hoist_rate_max", "gravity"):
            require_range(name, getattr(self, name), 0.0, None, low_inclusive=False)
        require_range("solver_iterations", self.solver_iterations, 1, 1000)
        require_divides(self.physics_hz, self.control_hz)

    @classmethod
    def from_dict(cls, values: dict | None) -> "TowerCraneConfig":
        values = dict(values or {})
        if "payload_size" in values:
            values["payload_size"] = tuple(values["payload_size"])
        return from_mapping(cls, values, "tower crane config")

    @classmethod
    def full_scale(cls, **overrides) -> "TowerCraneConfig":
        """A full-size tower crane: 60 m jib, 50 m hook height, 20 m cable, 5 t load."""
        values = dict(tower_height=50.0, jib_length=60.0, trolley_min=3.0, trolley_max=57.0, cable_length=20.0,
                      payload_mass=5000.0, payload_size=(2.4, 6.0, 2.4), damping=0.002, slew_rate_max_deg=4.8,
                      slew_accel_max_deg=1.0, trolley_rate_max=1.0, trolley_accel_max=0.5, hoist_rate_max=1.0,
                      cable_length_min=2.0, cable_length_max=45.0, control_hz=20.0)
        values.update(overrides)
        return cls(**values)

    @property
    def natural_period(self) -> float:
        return 2.0 * np.pi * np.sqrt(self.cable_length / self.gravity)


class TowerCraneScene(CraneScene):
    """PyBullet tower crane. Drives: (jib angle in rad, trolley radius in m)."""

    cable_parent = "trolley"

    def __init__(self, config: TowerCraneConfig | None = None, gui: bool = False):
        self.config = config or TowerCraneConfig()
        cfg = self.config
        drives = RateLimitedDrives(
            DriveLimits(
                rate_max=np.array([np.radians(cfg.slew_rate_max_deg), cfg.trolley_rate_max]),
                accel_max=np.array([np.radians(cfg.slew_accel_max_deg), cfg.trolley_accel_max]),
                position_min=np.array([-np.inf, cfg.trolley_min]),
                position_max=np.array([np.inf, cfg.trolley_max]),
            ),
            1.0 / cfg.control_hz,
        )
        super().__init__(cfg.physics_hz, cfg.control_hz, cfg.damping, cfg.payload_mass,
                         (cfg.hoist_rate_max, cfg.cable_length_min, cfg.cable_length_max), drives,
                         cfg.solver_iterations, cfg.gravity, gui)
        li = self.link_index
        self._drive_ids = [li["slew"], li["trolley"]]
        self._driven_ids = self._drive_ids + [self.payload]

    def _link_specs(self) -> list[LinkSpec]:
        cfg = self.config
        v = self.client.createVisualShape
        scale = cfg.jib_length
        jib = v(pybullet.GEOM_BOX, halfExtents=[cfg.jib_length / 2, 0.02 * scale, 0.02 * scale],
                visualFramePosition=[cfg.jib_length / 2, 0, 0.03 * scale], rgbaColor=[0.9, 0.7, 0.1, 1])
        trolley = v(pybullet.GEOM_BOX, halfExtents=[0.03 * scale] * 3, rgbaColor=[0.3, 0.3, 0.3, 1])
        box = v(pybullet.GEOM_BOX, halfExtents=[s / 2 for s in cfg.payload_size], rgbaColor=[0.7, 0.1, 0.1, 1])
        m = cfg.payload_mass
        P, R = pybullet.JOINT_PRISMATIC, pybullet.JOINT_REVOLUTE
        zero = (0.0, 0.0, 0.0)
        heavy = 20.0 * m
        small = 0.05 * m
        return [
            LinkSpec("slew", None, R, (0, 0, 1), (0.0, 0.0, cfg.tower_height), heavy,
                     (heavy * scale**2,) * 3, jib),
            LinkSpec("trolley", "slew", P, (1, 0, 0), zero, heavy, (heavy * 0.01 * scale**2,) * 3, trolley),
            LinkSpec("cable_in", "trolley", R, (0, -1, 0), zero, small, (small * 1e-4 * scale**2,) * 3),
            LinkSpec("cable_out", "cable_in", R, (1, 0, 0), zero, small, (small * 1e-4 * scale**2,) * 3),
            LinkSpec("payload", "cable_out", P, (0, 0, -1), zero, m, self._payload_inertia(m), box),
        ]

    def _base_visual(self) -> int:
        cfg = self.config
        return self.client.createVisualShape(pybullet.GEOM_BOX, halfExtents=[0.03 * cfg.jib_length, 0.03 * cfg.jib_length,
                                                                          cfg.tower_height / 2],
                                             visualFramePosition=[0, 0, cfg.tower_height / 2],
                                             rgbaColor=[0.6, 0.6, 0.6, 1])

    def reset(self, jib_angle: float = 0.0, trolley: float | None = None, cable_length: float | None = None,
              sway_in: float = 0.0, sway_out: float = 0.0, payload_mass: float | None = None) -> SceneState:
        """Place jib, trolley and payload (inertial sway angles in rad) at rest, t = 0."""
        cfg = self.config
        radius = cfg.trolley_max if trolley is None else float(trolley)
        require_range("trolley", radius, cfg.trolley_min, cfg.trolley_max)
        require_range("jib_angle", jib_angle, -1e3, 1e3)
        length = cfg.cable_length if cable_length is None else float(cable_length)
        self.t = 0.0
        c = self.client
        c.resetJointState(self.body, self.link_index["slew"], jib_angle, 0.0)
        c.resetJointState(self.body, self.link_index["trolley"], radius, 0.0)
        self.drives.reset(np.array([jib_angle, radius]))
        self._reset_cable(length, sway_in, sway_out, payload_mass)
        self.state = self.measure()
        return self.state

    def _driven_targets(self) -> tuple[list[int], list, list]:
        drive_pos, drive_rate = self.drives.advance(self.drive_command, self._substep_fractions)
        lengths, hoist_rates = self._hoist_targets()
        positions = np.column_stack([drive_pos, lengths])
        velocities = np.column_stack([drive_rate, hoist_rates])
        return self._driven_ids, positions.tolist(), velocities.tolist()

    def _heading(self, joint_positions: list[float]) -> float:
        return joint_positions[self.link_index["slew"]]

    def _drive_joint_ids(self) -> list[int]:
        return self._drive_ids

    def _camera(self):
        cfg = self.config
        focus = [0.0, 0.0, cfg.tower_height - 0.6 * cfg.cable_length]
        d = 2.2 * cfg.jib_length
        return [d, -d, cfg.tower_height + 0.3 * d], focus, [0.0, 0.0, 1.0]

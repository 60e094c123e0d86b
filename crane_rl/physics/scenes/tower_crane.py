"""Tower crane: a rotating jib with a trolley, the cable hanging from the trolley (seed 3.4, 5.3).

The default is the thesis's scale model (section 5.3): trolley up to about 1 m (40 in) from the
slew axis, 1 m cable (0.498 Hz), a 1:24 model of a 20 t container. ``TowerCraneConfig.full_scale``
gives a full-size variant. The drives are (jib rotation, trolley radius); the suspension point
is the trolley, eqs. (3.26)-(3.27): ``(r cos(theta), r sin(theta), h)``. PyBullet simulates the
pendulum hanging from it (``scenes.base``); tower, jib and trolley are kinematic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet

from crane_rl.physics.drives import DriveLimits, RateLimitedDrives
from crane_rl.physics.scenes.base import CraneScene, SceneState
from crane_rl.util.checks import from_mapping, require_divides, require_range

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
        for name in (
            "slew_rate_max_deg",
            "slew_accel_max_deg",
            "trolley_rate_max",
            "trolley_accel_max",
            "hoist_rate_max",
            "gravity",
        ):
            require_range(name, getattr(self, name), 0.0, None, low_inclusive=False)
        require_range("solver_iterations", self.solver_iterations, 1, 1000)
        require_divides(self.physics_hz, self.control_hz)

    @classmethod
    def from_dict(cls, values: dict | None) -> TowerCraneConfig:
        values = dict(values or {})
        if "payload_size" in values:
            values["payload_size"] = tuple(values["payload_size"])
        return from_mapping(cls, values, "tower crane config")

    @classmethod
    def full_scale(cls, **overrides) -> TowerCraneConfig:
        """A full-size tower crane: 60 m jib, 50 m hook height, 20 m cable, 5 t load."""
        values = dict(
            tower_height=50.0,
            jib_length=60.0,
            trolley_min=3.0,
            trolley_max=57.0,
            cable_length=20.0,
            payload_mass=5000.0,
            payload_size=(2.4, 6.0, 2.4),
            damping=0.002,
            slew_rate_max_deg=4.8,
            slew_accel_max_deg=1.0,
            trolley_rate_max=1.0,
            trolley_accel_max=0.5,
            hoist_rate_max=1.0,
            cable_length_min=2.0,
            cable_length_max=45.0,
            control_hz=20.0,
        )
        values.update(overrides)
        return cls(**values)

    @property
    def natural_period(self) -> float:
        return 2.0 * np.pi * np.sqrt(self.cable_length / self.gravity)


class TowerCraneScene(CraneScene):
    """PyBullet tower crane. Drives: (jib angle in rad, trolley radius in m)."""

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

    def reset(
        self,
        jib_angle: float = 0.0,
        trolley: float | None = None,
        cable_length: float | None = None,
        sway_in: float = 0.0,
        sway_out: float = 0.0,
        payload_mass: float | None = None,
    ) -> SceneState:
        """Place jib, trolley and payload (inertial sway angles in rad) at rest, t = 0."""
        cfg = self.config
        radius = cfg.trolley_max if trolley is None else float(trolley)
        require_range("trolley", radius, cfg.trolley_min, cfg.trolley_max)
        require_range("jib_angle", jib_angle, -1e3, 1e3)
        length = cfg.cable_length if cable_length is None else float(cable_length)
        self.t = 0.0
        self.drives.reset(np.array([jib_angle, radius]))
        tip, tip_velocity = self._trolley(self.drives.position, self.drives.rate)
        return self._reset_pendulum(tip, tip_velocity, length, sway_in, sway_out, payload_mass)

    def _trolley(self, position: np.ndarray, rate: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Inertial trolley position and velocity for drive (angle, radius) states, eqs. (3.26)-(3.27)."""
        (angle, radius), (angle_rate, radius_rate) = position, rate
        c, s = np.cos(angle), np.sin(angle)
        tip = np.array([radius * c, radius * s, self.config.tower_height])
        velocity = np.array([radius_rate * c - radius * s * angle_rate, radius_rate * s + radius * c * angle_rate, 0.0])
        return tip, velocity

    def _suspension_at_step_end(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        positions, rates = self.drives.advance(self.drive_command, self._end_fractions)
        tip_before, _ = self._trolley(positions[0], rates[0])
        return (tip_before, *self._trolley(self.drives.position, self.drives.rate))

    def _heading(self) -> float:
        return float(self.drives.position[0])

    # -- display -------------------------------------------------------------------------------
    def _create_visuals(self) -> None:
        cfg = self.config
        v = self.client.createVisualShape
        scale = cfg.jib_length
        tower = v(
            pybullet.GEOM_BOX,
            halfExtents=[0.03 * scale, 0.03 * scale, cfg.tower_height / 2],
            visualFramePosition=[0, 0, cfg.tower_height / 2],
            rgbaColor=[0.6, 0.6, 0.6, 1],
        )
        jib = v(
            pybullet.GEOM_BOX,
            halfExtents=[cfg.jib_length / 2, 0.02 * scale, 0.02 * scale],
            visualFramePosition=[cfg.jib_length / 2, 0, 0.03 * scale],
            rgbaColor=[0.9, 0.7, 0.1, 1],
        )
        trolley = v(pybullet.GEOM_BOX, halfExtents=[0.03 * scale] * 3, rgbaColor=[0.3, 0.3, 0.3, 1])
        self._visual_body(tower)
        self._jib, self._trolley_body = self._visual_body(jib), self._visual_body(trolley)

    def _place_visuals(self) -> None:
        orientation = self.client.getQuaternionFromEuler([0.0, 0.0, float(self.drives.position[0])])
        self.client.resetBasePositionAndOrientation(self._jib, [0.0, 0.0, self.config.tower_height], orientation)
        self.client.resetBasePositionAndOrientation(self._trolley_body, self._tip.tolist(), orientation)

    def _camera(self):
        cfg = self.config
        focus = [0.0, 0.0, cfg.tower_height - 0.6 * cfg.cable_length]
        d = 2.2 * cfg.jib_length
        return [d, -d, cfg.tower_height + 0.3 * d], focus, [0.0, 0.0, 1.0]

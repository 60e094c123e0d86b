"""Crane parameters: what the scenes build and the DPF law designs for (no PyBullet here).

:class:`CraneConfig` holds what every crane has (the pendulum of section 2.1: payload, cable,
damping of eqs. 2.2-2.3; the hoist; the simulation rates) and its checks;
:class:`ShipCraneConfig` and :class:`TowerCraneConfig` add their geometry and drives and say,
in :meth:`CraneConfig.drive_limits`, what their two drives may do. Control code reads geometry
and limits from here, so it never imports a scene (and with it PyBullet).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from crane_rl.physics.constants import GRAVITY
from crane_rl.physics.drives import DriveLimits
from crane_rl.util.checks import from_mapping, require_divides, require_range

__all__ = ["INCH", "CraneConfig", "ShipCraneConfig", "TowerCraneConfig"]

INCH = 0.0254


@dataclass(frozen=True)
class CraneConfig:
    """Fields and checks shared by both cranes (SI; a subclass gives every field its default).

    ``cable_length`` is the reference cable (the scene's default and the DPF design's pendulum,
    omega_n = sqrt(g / L)); ``damping`` is the thesis's combined friction/air factor c (1/s) of
    eqs. 2.2-2.3. ``physics_hz`` must be a whole multiple of ``control_hz``. ``solver_iterations``:
    Bullet's constraint iterations; the only constraint left is the hoist motor (one row), which
    converges in one.
    """

    cable_length: float
    payload_mass: float
    payload_size: tuple[float, float, float]
    damping: float
    hoist_rate_max: float
    cable_length_min: float
    cable_length_max: float
    control_hz: float
    physics_hz: float = 240.0
    solver_iterations: int = 10
    gravity: float = GRAVITY

    #: how ``from_dict`` names the config in its errors
    label: ClassVar[str] = "crane config"
    #: fields that a mapping (YAML, JSON) gives as lists
    tuple_fields: ClassVar[tuple[str, ...]] = ("payload_size",)
    #: the subclass's positive drive-limit fields
    positive_fields: ClassVar[tuple[str, ...]] = ()

    def __post_init__(self) -> None:
        require_range("cable_length_min", self.cable_length_min, 0.0, None, low_inclusive=False)
        require_range("cable_length_max", self.cable_length_max, self.cable_length_min, None)
        require_range("cable_length", self.cable_length, self.cable_length_min, self.cable_length_max)
        require_range("payload_mass", self.payload_mass, 0.0, None, low_inclusive=False)
        require_range("damping", self.damping, 0.0, None)
        for name in (*self.positive_fields, "hoist_rate_max", "gravity"):
            require_range(name, getattr(self, name), 0.0, None, low_inclusive=False)
        require_range("solver_iterations", self.solver_iterations, 1, 1000)
        if len(self.payload_size) != 3:
            raise ValueError("payload_size must have three components (x, y, z)")
        require_divides(self.physics_hz, self.control_hz)

    @classmethod
    def from_dict(cls, values: dict | None):
        """The config from a mapping (unknown keys are refused with the list of valid ones)."""
        values = dict(values or {})
        for key in cls.tuple_fields:
            if key in values:
                values[key] = tuple(values[key])
        return from_mapping(cls, values, cls.label)

    @property
    def natural_period(self) -> float:
        """Period (s) of the reference pendulum, 2 pi sqrt(L / g)."""
        return 2.0 * np.pi * np.sqrt(self.cable_length / self.gravity)

    def drive_limits(self) -> DriveLimits:
        """Rate, acceleration and travel limits of the two drives (SI: rad or m)."""
        raise NotImplementedError


@dataclass(frozen=True)
class ShipCraneConfig(CraneConfig):
    """The ship crane (the thesis's T-ACS crane, location 2). Angles in degrees (a user-facing config).

    Geometry from the thesis's Table 4.1 converted to metres. Drive limits are not in the thesis,
    which assumes drives strong enough to follow the controller (section 3.3). Ours: luff 3 deg/s,
    slew 3 deg/s, both 2 deg/s^2. Holding the boom tip against the chapter 4 worst case (2 deg roll
    at 0.096 Hz moves the 40.7 m high tip by 1.4 m) alone needs about 1.9 deg/s and 1.1 deg/s^2 of
    luff with this geometry, so weaker drives (luff 2 deg/s, 1 deg/s^2) saturate at the thesis's
    own design point (results/reproduction measures how often and what it costs). The thesis
    reports < 1 deg/s luff, which its stated geometry does not seem to allow; see
    results/reproduction.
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
    control_hz: float = 20.0

    label: ClassVar[str] = "ship crane config"
    tuple_fields: ClassVar[tuple[str, ...]] = ("boom_base", "payload_size")
    positive_fields: ClassVar[tuple[str, ...]] = (
        "luff_rate_max_deg",
        "slew_rate_max_deg",
        "luff_accel_max_deg",
        "slew_accel_max_deg",
    )

    def __post_init__(self) -> None:
        require_range("boom_length", self.boom_length, 0.0, None, low_inclusive=False)
        require_range("luff_min_deg", self.luff_min_deg, 0.0, 89.0)
        require_range("luff_max_deg", self.luff_max_deg, self.luff_min_deg, 89.0)
        require_range("slew_max_deg", self.slew_max_deg, self.slew_min_deg, None)
        if len(self.boom_base) != 3:
            raise ValueError("boom_base must have three components (x, y, z)")
        super().__post_init__()

    def drive_limits(self) -> DriveLimits:
        """(luff, slew) in rad."""
        return DriveLimits(
            rate_max=np.radians([self.luff_rate_max_deg, self.slew_rate_max_deg]),
            accel_max=np.radians([self.luff_accel_max_deg, self.slew_accel_max_deg]),
            position_min=np.radians([self.luff_min_deg, self.slew_min_deg]),
            position_max=np.radians([self.luff_max_deg, self.slew_max_deg]),
        )


@dataclass(frozen=True)
class TowerCraneConfig(CraneConfig):
    """The tower crane (SI; angles in degrees). The default is the thesis's scale model (section 5.3).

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
    control_hz: float = 60.0

    label: ClassVar[str] = "tower crane config"
    positive_fields: ClassVar[tuple[str, ...]] = (
        "slew_rate_max_deg",
        "slew_accel_max_deg",
        "trolley_rate_max",
        "trolley_accel_max",
    )

    def __post_init__(self) -> None:
        require_range("tower_height", self.tower_height, 0.0, None, low_inclusive=False)
        require_range("jib_length", self.jib_length, 0.0, None, low_inclusive=False)
        require_range("trolley_min", self.trolley_min, 0.0, self.jib_length)
        require_range("trolley_max", self.trolley_max, self.trolley_min, self.jib_length)
        require_range("cable_length_max", self.cable_length_max, None, self.tower_height)
        super().__post_init__()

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

    def drive_limits(self) -> DriveLimits:
        """(jib angle in rad, trolley radius in m); the jib turns without end stops."""
        return DriveLimits(
            rate_max=np.array([np.radians(self.slew_rate_max_deg), self.trolley_rate_max]),
            accel_max=np.array([np.radians(self.slew_accel_max_deg), self.trolley_accel_max]),
            position_min=np.array([-np.inf, self.trolley_min]),
            position_max=np.array([np.inf, self.trolley_max]),
        )

"""Scenarios: declarative, serialisable descriptions of one episode (sea, load, task, disturbances).

A scenario pins everything random about an episode, so an evaluation suite is a list of
scenarios and every policy meets exactly the same seas (a paired design). ``sample_*`` draw
from the training distribution with the env's ``np_random``; ``*.from_dict`` refuses unknown
keys with the list of valid ones. Angles are in degrees here (user-facing), SI otherwise.

Realism knobs (both cranes, all no-ops at their defaults, so scenarios written before them load and
replay unchanged): ``latency_steps`` (the drive-rate command reaches the drives that many control
steps late), ``drive_lag_s`` (first-order lag of the drives' commanded rate, before their limits),
``damping_scale`` (the plant's damping factor c of eqs. 2.2-2.3 is the crane config's times this: a
model mismatch for model-based controllers such as DPF, whose stability margin eq. 3.10 reads c),
``cable_length_error`` (relative error of the cable length the sensors report); ship only:
``mru_noise`` and ``mru_bias``, levels of the motion reference unit's white noise and per-episode
bias in multiples of :data:`MRU_SCALE`. The ``robust=True`` samplers add them to the training
distribution from :data:`ROBUST_RANGES`.

Bounds: ``duration_s`` is at most :data:`MAX_DURATION_S` (a :class:`~crane_rl.util.checks.LimitError`
above it: a scenario's ship-motion record and an episode's per-step records grow with it; 1e6 s
once took 23 GiB), the sea is plausible (:data:`HS_RANGE`, :data:`TP_RANGE`), positions, angles,
gusts and their timing are finite and within :data:`TOWER_BOUNDS`; every refusal names the key.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from crane_rl.physics.constants import GRAVITY
from crane_rl.physics.sea import ShipHull, irregular_ship_motion, sample_sea
from crane_rl.physics.sea.records import MotionRecord, worst_case_motion
from crane_rl.tasks.operator_profiles import Hold, OperatorProfile, SinusoidalSweep, Trapezoid
from crane_rl.util.checks import from_mapping, require_at_most, require_range

SEA_KINDS = ("worst_case", "irregular", "still", "csv")
#: longest scenario (s): an hour of crane work; memory grows linearly with it (module docstring)
MAX_DURATION_S = 3600.0
#: significant wave height (m) and peak period (s) a sea may have: beyond WMO sea state 9 / swell
HS_RANGE = (0.0, 20.0)
TP_RANGE = (1.0, 30.0)
#: bounds of the tower scenario's geometry and gusts: trolley radii (m, within the full-scale
#: crane's jib), angles (deg, ten turns), gust force (N, either sign)
TOWER_BOUNDS = {"trolley": (0.0, 100.0), "angle_deg": (-3600.0, 3600.0), "gust_force": (-1000.0, 1000.0)}
SHIP_TASKS = ("hold", "slew", "luff")
TOWER_TASKS = ("hold", "rotate", "trolley", "rotate_trolley")
#: Motion records start with this smooth ramp so the platform does not kick the pendulum.
RAMP_S = 10.0
#: Trolley radii (m) of TowerCrane-v0's training distribution: from 0.4 m out to the thesis's
#: 40 in (section 5.4), where the scale model's manoeuvres start by default.
TOWER_TROLLEY_RANGE = (0.4, 1.016)
#: Standard deviation of a level-1 MRU error per channel: rows pose, rate, acceleration; columns sway,
#: surge, heave (m, m/s, m/s^2) and roll, pitch, yaw (rad, rad/s, rad/s^2). A marine motion reference
#: unit's order of accuracy: 5 cm heave / 0.02 deg attitude, 2 cm/s / 0.01 deg/s, 2 cm/s^2 / 0.01 deg/s^2.
MRU_SCALE = np.array(
    [
        [0.05, 0.05, 0.05, *np.radians([0.02, 0.02, 0.02])],
        [0.02, 0.02, 0.02, *np.radians([0.01, 0.01, 0.01])],
        [0.02, 0.02, 0.02, *np.radians([0.01, 0.01, 0.01])],
    ]
)
#: Ranges of the realism knobs in the robust training distributions (``robust=True``), uniform;
#: ``latency_steps`` an integer in the closed range, ``drive_lag_s`` per crane.
ROBUST_RANGES = {
    "mru_noise": (0.5, 2.0),
    "mru_bias": (0.0, 1.0),
    "latency_steps": (0, 2),
    "drive_lag_s": {"ship": (0.0, 0.3), "tower": (0.0, 0.05)},
    "damping_scale": (0.5, 2.0),
    "cable_length_error": (-0.05, 0.05),
}


def _check_duration(scenario) -> None:
    require_range("duration_s", scenario.duration_s, 0.0, None, low_inclusive=False)
    require_at_most("duration_s", scenario.duration_s, MAX_DURATION_S, "scenarios.MAX_DURATION_S bounds memory")


def _check_realism(scenario) -> None:
    """Validate the realism knobs both scenario classes share (module docstring)."""
    steps = scenario.latency_steps
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or not 0 <= steps <= 100:
        raise ValueError(f"latency_steps must be an integer in [0, 100], got {steps!r}")
    require_range("drive_lag_s", scenario.drive_lag_s, 0.0, 10.0)
    require_range("damping_scale", scenario.damping_scale, 0.0, 100.0)
    require_range("cable_length_error", scenario.cable_length_error, -0.5, 0.5)


def _sample_realism(rng: np.random.Generator, crane: str) -> dict:
    """The shared realism knobs drawn from :data:`ROBUST_RANGES` (``crane``: ``"ship"``/``"tower"``)."""
    r = ROBUST_RANGES
    low, high = r["latency_steps"]
    return {
        "latency_steps": int(rng.integers(low, high + 1)),
        "drive_lag_s": float(rng.uniform(*r["drive_lag_s"][crane])),
        "damping_scale": float(rng.uniform(*r["damping_scale"])),
        "cable_length_error": float(rng.uniform(*r["cable_length_error"])),
    }


@dataclass(frozen=True)
class ShipScenario:
    """One ship-crane episode. ``sea`` is one of SEA_KINDS, ``task`` one of SHIP_TASKS; the realism
    knobs (``mru_noise`` ... ``cable_length_error``) are described in the module docstring."""

    scenario_id: str = "custom"
    duration_s: float = 120.0
    sea: str = "irregular"
    sea_state: int | None = None
    hs: float = 2.0
    tp: float = 8.0
    heading_deg: float = 90.0
    gamma: float = 3.3
    sea_seed: int = 0
    roll_amp_deg: float = 2.0
    pitch_amp_deg: float = 1.0
    heave_amp_m: float = 0.305
    motion_csv: str | None = None
    cable_length: float = 27.1
    payload_mass: float = 20000.0
    luff0_deg: float = 45.0
    slew0_deg: float = 0.0
    task: str = "hold"
    task_amplitude_deg: float = 0.0
    task_period_s: float = 40.0
    sway_in0_deg: float = 0.0
    sway_out0_deg: float = 0.0
    sensor_noise_deg: float = 0.0
    mru_noise: float = 0.0
    mru_bias: float = 0.0
    latency_steps: int = 0
    drive_lag_s: float = 0.0
    damping_scale: float = 1.0
    cable_length_error: float = 0.0

    def __post_init__(self) -> None:
        if self.sea not in SEA_KINDS:
            raise ValueError(f"scenario sea must be one of {SEA_KINDS}, got {self.sea!r}")
        if self.task not in SHIP_TASKS:
            raise ValueError(f"scenario task must be one of {SHIP_TASKS}, got {self.task!r}")
        if self.sea == "csv" and not self.motion_csv:
            raise ValueError("scenario sea 'csv' needs motion_csv (a path to a ship-motion CSV)")
        _check_duration(self)
        require_range("hs", self.hs, *HS_RANGE, low_inclusive=False)
        require_range("tp", self.tp, *TP_RANGE)
        require_range("task_period_s", self.task_period_s, 0.0, MAX_DURATION_S, low_inclusive=False)
        for name in ("heading_deg", "luff0_deg", "slew0_deg", "task_amplitude_deg"):
            require_range(name, getattr(self, name), -3600.0, 3600.0)
        require_range("gamma", self.gamma, 1.0, 10.0)
        for name in ("roll_amp_deg", "pitch_amp_deg"):
            require_range(name, getattr(self, name), -45.0, 45.0)
        require_range("heave_amp_m", self.heave_amp_m, -20.0, 20.0)
        require_range("sensor_noise_deg", self.sensor_noise_deg, 0.0, 10.0)
        require_range("mru_noise", self.mru_noise, 0.0, 100.0)
        require_range("mru_bias", self.mru_bias, 0.0, 100.0)
        _check_realism(self)

    @classmethod
    def from_dict(cls, values: dict) -> ShipScenario:
        return from_mapping(cls, values, "ship scenario")

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    def motion(self, gravity: float = GRAVITY, margin_s: float = 5.0) -> MotionRecord:
        """The ship-motion record of this scenario (its own time grid, ramped in)."""
        duration = self.duration_s + margin_s
        ramp = min(RAMP_S, duration)  # a record shorter than the ramp is ramped in over its whole length
        if self.sea == "worst_case":
            omega = np.sqrt(gravity / self.cable_length)
            return worst_case_motion(
                omega, self.roll_amp_deg, self.pitch_amp_deg, self.heave_amp_m, duration_s=duration, ramp_s=ramp
            )
        if self.sea == "irregular":
            return irregular_ship_motion(
                self.hs,
                self.tp,
                np.radians(self.heading_deg),
                ShipHull(),
                self.gamma,
                duration_s=duration,
                dt=0.05,
                rng=np.random.default_rng(self.sea_seed),
                ramp_s=ramp,
            )
        if self.sea == "csv":
            record = MotionRecord.from_csv(Path(self.motion_csv))
            if record.duration < self.duration_s:
                raise ValueError(
                    f"motion CSV {self.motion_csv} lasts {record.duration:.1f} s, shorter than the "
                    f"scenario's duration_s = {self.duration_s} s"
                )
            return record
        return MotionRecord(np.linspace(0.0, duration, 8), np.zeros((8, 6)))

    def operator(self) -> OperatorProfile:
        """Operator luff and slew commands (rad) for this scenario's task."""
        luff0, slew0 = np.radians(self.luff0_deg), np.radians(self.slew0_deg)
        amp = np.radians(self.task_amplitude_deg)
        if self.task == "slew":
            return OperatorProfile(Hold(luff0), SinusoidalSweep(slew0, amp, self.task_period_s, t_start=RAMP_S))
        if self.task == "luff":
            return OperatorProfile(SinusoidalSweep(luff0, amp, self.task_period_s, t_start=RAMP_S), Hold(slew0))
        return OperatorProfile.hold(luff0, slew0)


def sample_ship_scenario(
    rng: np.random.Generator,
    duration_s: float = 120.0,
    sea_states: tuple[int, ...] = (3, 4, 5, 6),
    scenario_id: str = "sampled",
    robust: bool = False,
) -> ShipScenario:
    """Training distribution of ``ShipCrane-v0`` (documented in the README's env card).

    ``robust=True`` adds the realism knobs from :data:`ROBUST_RANGES`, drawn after the rest, so
    the same generator state gives the same sea, load and task with or without them."""
    code = int(rng.choice(sea_states))
    hs, tp = sample_sea(code, rng)
    task = str(rng.choice(SHIP_TASKS, p=[0.5, 0.3, 0.2]))
    if task == "slew":
        amplitude = float(rng.uniform(30.0, 90.0) * rng.choice([-1.0, 1.0]))
        period = float(rng.uniform(40.0, 80.0))
    elif task == "luff":
        amplitude, period = float(rng.uniform(-15.0, 15.0)), float(rng.uniform(40.0, 80.0))
    else:
        amplitude, period = 0.0, 40.0
    scenario = ShipScenario(
        scenario_id=scenario_id,
        duration_s=duration_s,
        sea="irregular",
        sea_state=code,
        hs=float(hs),
        tp=float(tp),
        heading_deg=float(rng.uniform(0.0, 360.0)),
        sea_seed=int(rng.integers(0, 2**31 - 1)),
        cable_length=float(rng.uniform(15.0, 35.0)),
        payload_mass=float(rng.uniform(5000.0, 30000.0)),
        luff0_deg=float(rng.uniform(30.0, 60.0)),
        slew0_deg=float(rng.uniform(-45.0, 45.0)),
        task=task,
        task_amplitude_deg=amplitude,
        task_period_s=period,
        sway_in0_deg=float(rng.uniform(-5.0, 5.0)),
        sway_out0_deg=float(rng.uniform(-5.0, 5.0)),
        sensor_noise_deg=float(rng.uniform(0.0, 0.2)),
    )
    if not robust:
        return scenario
    return dataclasses.replace(
        scenario,
        mru_noise=float(rng.uniform(*ROBUST_RANGES["mru_noise"])),
        mru_bias=float(rng.uniform(*ROBUST_RANGES["mru_bias"])),
        **_sample_realism(rng, "ship"),
    )


@dataclass(frozen=True)
class TowerScenario:
    """One tower-crane episode. ``task`` is one of TOWER_TASKS; gusts are a constant horizontal
    force on the payload (N) from ``gust_start_s`` for ``gust_duration_s``, at ``gust_heading_deg``.
    The realism knobs (``latency_steps`` ... ``cable_length_error``) are described in the module
    docstring."""

    scenario_id: str = "custom"
    duration_s: float = 20.0
    task: str = "hold"
    jib0_deg: float = 0.0
    trolley0: float = TOWER_TROLLEY_RANGE[1]
    rotation_deg: float = 90.0
    trolley_target: float = TOWER_TROLLEY_RANGE[1]
    cable_length: float = 1.0
    payload_mass: float = 1.45
    sway_in0_deg: float = 0.0
    sway_out0_deg: float = 0.0
    gust_force: float = 0.0
    gust_heading_deg: float = 0.0
    gust_start_s: float = 5.0
    gust_duration_s: float = 2.0
    sensor_noise_deg: float = 0.0
    latency_steps: int = 0
    drive_lag_s: float = 0.0
    damping_scale: float = 1.0
    cable_length_error: float = 0.0

    def __post_init__(self) -> None:
        if self.task not in TOWER_TASKS:
            raise ValueError(f"scenario task must be one of {TOWER_TASKS}, got {self.task!r}")
        _check_duration(self)
        for name in ("trolley0", "trolley_target"):
            require_range(name, getattr(self, name), *TOWER_BOUNDS["trolley"])
        for name in ("jib0_deg", "rotation_deg", "gust_heading_deg"):
            require_range(name, getattr(self, name), *TOWER_BOUNDS["angle_deg"])
        require_range("gust_force", self.gust_force, *TOWER_BOUNDS["gust_force"])
        require_range("gust_start_s", self.gust_start_s, 0.0, MAX_DURATION_S)
        require_range("gust_duration_s", self.gust_duration_s, 0.0, MAX_DURATION_S)
        require_range("sensor_noise_deg", self.sensor_noise_deg, 0.0, 10.0)
        _check_realism(self)

    @classmethod
    def from_dict(cls, values: dict) -> TowerScenario:
        return from_mapping(cls, values, "tower scenario")

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    def operator(
        self, slew_rate: float, slew_accel: float, trolley_rate: float, trolley_accel: float, t_start: float = 1.0
    ) -> OperatorProfile:
        """Trapezoidal jib rotation and/or trolley travel (thesis 5.4) at 60% of the drive limits."""
        jib0 = np.radians(self.jib0_deg)
        jib = Hold(jib0)
        trolley = Hold(self.trolley0)
        if self.task in ("rotate", "rotate_trolley"):
            jib = Trapezoid(jib0, np.radians(self.rotation_deg), 0.6 * slew_rate, 0.6 * slew_accel, t_start)
        if self.task in ("trolley", "rotate_trolley"):
            trolley = Trapezoid(
                self.trolley0, self.trolley_target - self.trolley0, 0.6 * trolley_rate, 0.6 * trolley_accel, t_start
            )
        return OperatorProfile(jib, trolley)

    def gust(self, t: float) -> np.ndarray:
        if self.gust_force and self.gust_start_s <= t < self.gust_start_s + self.gust_duration_s:
            h = np.radians(self.gust_heading_deg)
            return self.gust_force * np.array([np.cos(h), np.sin(h), 0.0])
        return np.zeros(3)


def sample_tower_scenario(
    rng: np.random.Generator,
    duration_s: float = 20.0,
    trolley_range: tuple[float, float] = TOWER_TROLLEY_RANGE,
    scenario_id: str = "sampled",
    robust: bool = False,
) -> TowerScenario:
    """Training distribution of ``TowerCrane-v0`` (documented in the README's env card).

    ``robust=True`` adds the realism knobs from :data:`ROBUST_RANGES` (drawn after the rest, as
    for :func:`sample_ship_scenario`)."""
    task = str(rng.choice(TOWER_TASKS))
    lo, hi = trolley_range
    trolley0 = float(rng.uniform(lo, hi))
    gust = bool(rng.random() < 0.5)
    scenario = TowerScenario(
        scenario_id=scenario_id,
        duration_s=duration_s,
        task=task,
        jib0_deg=float(rng.uniform(-180.0, 180.0)),
        trolley0=trolley0,
        rotation_deg=float(rng.uniform(30.0, 120.0) * rng.choice([-1.0, 1.0])),
        trolley_target=float(rng.uniform(lo, hi)),
        cable_length=float(rng.uniform(0.6, 1.2)),
        payload_mass=float(rng.uniform(1.0, 2.0)),
        sway_in0_deg=float(rng.uniform(-10.0, 10.0)),
        sway_out0_deg=float(rng.uniform(-10.0, 10.0)),
        gust_force=float(rng.uniform(0.5, 3.0)) if gust else 0.0,
        gust_heading_deg=float(rng.uniform(0.0, 360.0)),
        gust_start_s=float(rng.uniform(0.1, 0.7) * duration_s),
        gust_duration_s=float(rng.uniform(0.5, 2.0)),
        sensor_noise_deg=float(rng.uniform(0.0, 0.2)),
    )
    return dataclasses.replace(scenario, **_sample_realism(rng, "tower")) if robust else scenario

"""PyBullet scenes verified against the analytic pendulum and first principles (issue 2)."""

import numpy as np
import pytest

from crane_rl.physics.analytic_pendulum import harmonic_path, simulate_pendulum, spline_path
from crane_rl.physics.constants import GRAVITY
from crane_rl.physics.crane_config import ShipCraneConfig, TowerCraneConfig
from crane_rl.physics.scenes.ship_crane import ShipCraneScene
from crane_rl.physics.scenes.tower_crane import TowerCraneScene
from crane_rl.physics.sea.records import MotionRecord, worst_case_motion
from crane_rl.reports import verification as v
from crane_rl.reports.reproduction import ship_scale_model_config


def test_energy_conserved_with_damping_off():
    assert abs(v.free_swing_energy_drift(duration_s=100.0)) < 5e-3


def test_small_angle_period_matches_theory():
    for name, (measured, theory) in v.small_angle_periods(duration_s=40.0).items():
        assert measured == pytest.approx(theory, rel=2e-4), name


def test_pybullet_matches_analytic_section_2_2():
    cfg = v.section_2_2_config()
    motion = v.section_2_2_motion(61.0)
    pyb = v.run_ship_scene(cfg, motion, 60.0)
    ana = v.analytic_ship(cfg, motion, pyb.t)
    assert v.max_abs_deg(pyb.sway_in) > 10.0  # the resonance really grows
    assert v.max_abs_deg(pyb.sway_in - ana.sway_in) < 0.02
    assert v.max_abs_deg(pyb.sway_out - ana.sway_out) < 0.02


def test_pybullet_matches_analytic_worst_case_first_60s():
    cfg, motion = v.worst_case(duration_s=61.0)
    pyb = v.run_ship_scene(cfg, motion, 60.0)
    ana = v.analytic_ship(cfg, motion, pyb.t)
    assert v.max_abs_deg(pyb.sway_in) > 15.0
    assert v.max_abs_deg((pyb.sway_in - ana.sway_in)[pyb.t <= 30]) < 0.01
    assert v.max_abs_deg(pyb.sway_in - ana.sway_in) < 0.1
    assert v.max_abs_deg(pyb.sway_out - ana.sway_out) < 0.1


def test_two_analytic_formulations_agree():
    """Eqs. (2.2)-(2.3) (re-derived signs) against a Cartesian constrained-particle model."""
    length, omega = 24.849, np.sqrt(GRAVITY / 24.849)
    path = harmonic_path((0.5, 0.25, 0.125), (omega, omega, 2 * omega))
    t = np.linspace(0.0, 100.0, 2001)
    a = simulate_pendulum(path, length, 0.007, t, sway0=(0.2, -0.1), form="angles")
    b = simulate_pendulum(path, length, 0.007, t, sway0=(0.2, -0.1), form="cartesian")
    assert np.degrees(np.abs(a.sway_in - b.sway_in)).max() < 1e-3
    assert np.degrees(np.abs(a.sway_out - b.sway_out)).max() < 1e-3


def test_analytic_energy_conserved_for_still_base():
    path = harmonic_path((0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
    t = np.linspace(0.0, 100.0, 1001)
    sol = simulate_pendulum(path, 10.0, 0.0, t, sway0=(0.6, 0.3), sway_rate0=(0.0, 0.4))
    assert np.ptp(sol.energy) / abs(sol.energy[0]) < 1e-8


@pytest.mark.slow
def test_physics_step_convergence_worst_case():
    """The worst-case peak sway over 200 s converges at first order in the physics step (Bullet's
    semi-implicit Euler), and 240 Hz is within 2.5% of the extrapolated limit (results/verification
    reports the measured changes)."""
    result = v.step_convergence(200.0)
    for plane in ("in", "out"):
        assert 0.7 < result[plane]["order"] < 1.5, plane
        assert result[plane]["rel_error"][0] < 0.025, plane


def test_same_inputs_give_identical_trajectories():
    cfg, motion = v.worst_case(duration_s=21.0)
    a = v.run_ship_scene(cfg, motion, 20.0)
    b = v.run_ship_scene(cfg, motion, 20.0)
    assert np.array_equal(a.sway_in, b.sway_in) and np.array_equal(a.sway_out, b.sway_out)


def test_drives_respect_rate_and_acceleration_limits():
    cfg = ShipCraneConfig()
    scene = ShipCraneScene(cfg)
    still = MotionRecord(np.linspace(0, 20, 5), np.zeros((5, 6)))
    scene.reset(still, np.radians(45), 0.0)
    s = scene.step(np.array([1.0, -1.0]))  # far above the limits
    assert s.drive_saturated.all()
    assert abs(s.drive_rate[0]) <= np.radians(cfg.luff_accel_max_deg) * scene.control_dt * 1.01
    for _ in range(100):
        s = scene.step(np.array([1.0, -1.0]))
    assert np.degrees(s.drive_rate[0]) == pytest.approx(cfg.luff_rate_max_deg, rel=1e-3)
    assert np.degrees(s.drive_rate[1]) == pytest.approx(-cfg.slew_rate_max_deg, rel=1e-3)
    scene.close()


def test_tower_trolley_move_matches_analytic():
    """Prescribed trolley motion: the pendulum with a moving suspension point, both models."""
    cfg = TowerCraneConfig()
    scene = TowerCraneScene(cfg)
    scene.reset(jib_angle=0.0, trolley=0.3)
    rows = []
    for k in range(600):  # 10 s: accelerate, cruise, brake
        t = k * scene.control_dt
        rate = 0.2 if t < 3.0 else 0.0
        s = scene.step(np.array([0.0, rate]))
        rows.append((s.t, *s.suspension_point, s.sway_in, s.sway_out))
    scene.close()
    rows = np.array(rows)
    times = np.concatenate([[0.0], rows[:, 0]])
    points = np.vstack([[0.3, 0.0, cfg.tower_height], rows[:, 1:4]])
    sol = simulate_pendulum(spline_path(times, points), cfg.cable_length, cfg.damping, times)
    assert v.max_abs_deg(rows[:, 4]) > 1.0
    assert v.max_abs_deg(rows[:, 4] - sol.sway_in[1:]) < 0.05


@pytest.mark.parametrize(
    "bad, field",
    [
        ({"cable_length": 0.0}, "cable_length"),
        ({"cable_length": -3.0}, "cable_length"),
        ({"luff_min_deg": 50.0, "luff_max_deg": 40.0}, "luff_max_deg"),
        ({"physics_hz": 240.0, "control_hz": 7.0}, "control_hz"),
        ({"boom_length": 0.0}, "boom_length"),
    ],
)
def test_bad_ship_config_names_the_field(bad, field):
    with pytest.raises(ValueError, match=field):
        ShipCraneConfig(**bad)


@pytest.mark.parametrize("cls", [ShipCraneConfig, TowerCraneConfig])
@pytest.mark.parametrize(
    "bad, field",
    [
        ({"physics_hz": 250.0, "control_hz": 20.0}, "integer multiple"),
        ({"damping": -0.1}, "damping"),
        ({"payload_mass": 0.0}, "payload_mass"),
        ({"hoist_rate_max": 0.0}, "hoist_rate_max"),
        ({"gravity": 0.0}, "gravity"),
    ],
)
def test_shared_crane_config_checks(cls, bad, field):
    """Both cranes' configs run the checks of the shared CraneConfig base."""
    with pytest.raises(ValueError, match=field):
        cls(**bad)


def test_crane_configs_build_the_scenes_drive_limits():
    """A scene's drives enforce exactly its config's ``drive_limits()``."""
    for cfg, scene_cls in ((ShipCraneConfig(), ShipCraneScene), (TowerCraneConfig(), TowerCraneScene)):
        scene = scene_cls(cfg)
        expected = cfg.drive_limits()
        for name in ("rate_max", "accel_max", "position_min", "position_max"):
            assert np.array_equal(getattr(scene.drives.limits, name), getattr(expected, name)), name
        scene.close()
    with pytest.raises(ValueError, match="cable_length_max"):
        TowerCraneConfig(cable_length_max=2.0)  # longer than the tower is high


def test_unknown_config_key_lists_valid_keys():
    with pytest.raises(ValueError, match="valid keys"):
        ShipCraneConfig.from_dict({"boom_lenght": 30.0})
    with pytest.raises(ValueError, match="valid keys"):
        TowerCraneConfig.from_dict({"trolly_max": 1.0})


def test_reset_rejects_impossible_geometry():
    scene = ShipCraneScene()
    still = MotionRecord(np.linspace(0, 20, 5), np.zeros((5, 6)))
    with pytest.raises(ValueError, match="luff"):
        scene.reset(still, np.radians(85.0), 0.0)
    with pytest.raises(ValueError, match="cable_length"):
        scene.reset(still, np.radians(45.0), 0.0, cable_length=0.0)
    scene.close()
    tower = TowerCraneScene()
    with pytest.raises(ValueError, match="trolley"):
        tower.reset(trolley=2.0)
    tower.close()


def test_scale_model_ship_crane_has_the_pendulum_period():
    """A 1:24 ship crane with a 1.45 kg payload on 1 m swings at 2 pi sqrt(L/g): the cable-joint
    links must not add inertia comparable to m L^2 (they once detuned it to 3.1 s)."""
    cfg = ship_scale_model_config(damping=0.0)
    assert cfg.payload_mass < 2.0
    still = MotionRecord(np.linspace(0.0, 21.0, 8), np.zeros((8, 6)))
    run = v.run_ship_scene(cfg, still, 20.0, sway0=(np.radians(0.5), 0.0))
    assert v.measured_period(run) == pytest.approx(cfg.natural_period, rel=1e-3)


def test_tower_moving_drives_match_analytic_and_converge():
    """Slewing and trolley travel at speed: the scene's suspension-frame physics against the analytic
    pendulum on the exact trolley path over 12 s, converging with the physics rate."""
    coarse = v.tower_moving_drives_error(240.0, duration_s=12.0)
    fine = v.tower_moving_drives_error(480.0, duration_s=12.0)
    assert coarse < 0.08
    assert fine < 0.6 * coarse
    # 300 Hz: 5 substeps per control step, split into uneven pieces (2 + 3); on the first-order
    # line through the even cases.
    uneven = v.tower_moving_drives_error(300.0, duration_s=12.0)
    assert fine < uneven < coarse


def test_abrupt_start_matches_analytic():
    """The thesis's sines start at full amplitude (no ramp): the payload, at rest relative to the
    moving boom tip, must not be kicked at t = 0 (the old full-chain model was)."""
    cfg = ShipCraneConfig()
    motion = worst_case_motion(np.sqrt(cfg.gravity / cfg.cable_length), duration_s=12.0)
    pyb = v.run_ship_scene(cfg, motion, 10.0)
    ana = v.analytic_ship(cfg, motion, pyb.t)
    assert v.max_abs_deg(pyb.sway_in) > 5.0
    assert v.max_abs_deg(np.concatenate([pyb.sway_in - ana.sway_in, pyb.sway_out - ana.sway_out])) < 0.002


@pytest.mark.parametrize("physics_hz, control_hz, calls", [(240.0, 60.0, 2), (810.0, 30.0, 27), (420.0, 30.0, 14)])
def test_odd_rates_keep_every_substep(physics_hz, control_hz, calls):
    """At rates where Bullet's time accumulator would round a multi-substep call down (810/30, 420/30
    Hz), the scene steps one substep per call; the small-angle period stays exact either way."""
    cfg = TowerCraneConfig(physics_hz=physics_hz, control_hz=control_hz, damping=0.0)
    scene = TowerCraneScene(cfg)
    scene.reset(sway_in=np.radians(0.5))
    assert scene.calls_per_step == calls
    rows = [(s.t, s.sway_in, s.sway_out) for s in (scene.step(np.zeros(2)) for _ in range(int(20.0 * control_hz)))]
    scene.close()
    period = v.measured_period(v.Trajectory(*np.array(rows).T))
    assert abs(period - cfg.natural_period) / cfg.natural_period < 2e-4


def _steady_force_error_deg(physics_hz: float) -> float:
    cfg = TowerCraneConfig(damping=0.0, physics_hz=physics_hz)
    force = np.array([3.0, 1.0, 0.0])
    accel = -force / cfg.payload_mass
    scene = TowerCraneScene(cfg)
    scene.reset(jib_angle=0.0, trolley=0.6)
    steps = (scene.step(np.zeros(2), external_force=force) for _ in range(int(10.0 * cfg.control_hz)))
    rows = [(s.t, s.sway_in, s.sway_out) for s in steps]
    scene.close()
    t, sway_in, sway_out = np.array(rows).T
    ana = simulate_pendulum(
        lambda s: (0.5 * accel * s * s, accel * s, accel),
        cfg.cable_length,
        0.0,
        np.concatenate([[0.0], t]),
        form="cartesian",
    )
    assert v.max_abs_deg(sway_in) > 20.0
    return v.max_abs_deg(np.concatenate([sway_in - ana.sway_in[1:], sway_out - ana.sway_out[1:]]))


def test_steady_payload_force_equals_support_acceleration():
    """A constant horizontal force F on the payload is the support accelerating at -F/m: the scene
    under a 3 N push (the top of the tower gust range) against the analytic
    pendulum, converging at first order."""
    coarse, fine = _steady_force_error_deg(240.0), _steady_force_error_deg(480.0)
    assert coarse < 0.1
    assert fine < 0.6 * coarse


def test_large_swing_is_the_same_at_any_heading():
    """An 89 deg free swing (0.5 deg out of plane), damping off, is the same motion whichever way
    the jib points: the cable joints' frame is turned to the heading at reset, away from the
    universal joint's singularity. (With a world-fixed frame and the jib at 90 deg the two runs
    differed widely and the energy drifted.)"""
    cfg = TowerCraneConfig(damping=0.0)
    runs = []
    for jib_angle in (0.0, np.pi / 2):
        scene = TowerCraneScene(cfg)
        scene.reset(jib_angle=jib_angle, trolley=0.6, sway_in=np.radians(89.0), sway_out=np.radians(0.5))
        e0 = scene.payload_energy()
        angles = [(s.sway_in, s.sway_out) for s in (scene.step(np.zeros(2)) for _ in range(int(10.0 * cfg.control_hz)))]
        runs.append((np.array(angles), (scene.payload_energy() - e0) / abs(e0)))
        scene.close()
    (a, drift_a), (b, drift_b) = runs
    assert v.max_abs_deg(a - b) < 1e-6
    assert abs(drift_a) < 2e-3 and abs(drift_b) < 2e-3

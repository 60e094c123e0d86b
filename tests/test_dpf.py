"""Delayed-position feedback: delay line, gains, kinematics of the law, PyBullet behaviour.

Fast (a few seconds in all): the PyBullet checks are short runs of the ship and tower scenes.
"""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest

from crane_rl.control.controller import DPFController, OperatorOnly
from crane_rl.control.delay_line import DelayLine, delayed_rate, delayed_value
from crane_rl.control.gains import DPFGains, TrackingGains, load_dpf_gains, load_dpf_settings
from crane_rl.control.law import DPFMeasurement, ShipCraneDPF, TowerCraneDPF
from crane_rl.control.stability import UnstableGainWarning, decay_rate, envelope_growth_rate, simulate_delay_equation
from crane_rl.physics.crane_config import ShipCraneConfig, TowerCraneConfig
from crane_rl.physics.kinematics import boom_tip_inertial, boom_tip_target_stationary, solve_luff_slew
from crane_rl.physics.scenes.ship_crane import ShipCraneScene
from crane_rl.physics.scenes.tower_crane import TowerCraneScene
from crane_rl.physics.sea.records import worst_case_motion
from crane_rl.reports.reproduction import reproduction_ship_config, simulate
from crane_rl.tasks.operator_profiles import Hold, OperatorProfile, SinusoidalSweep, Trapezoid

DEG = math.pi / 180.0


# ---------------------------------------------------------------------------- delay line
@pytest.mark.parametrize("dt", [0.05, 1.0 / 60.0, 0.0137])
def test_linear_signal_reproduced_exactly_for_fractional_delays(dt):
    n = 101
    t = np.arange(n) * dt
    hist = 0.3 - 1.7 * t
    hist2 = np.column_stack([hist, 2.0 * hist + 1.0])
    for delay in [0.0, 0.3 * dt, dt, 2.5 * dt, 17.123 * dt, 0.56, (n - 1) * dt]:
        expected = 0.3 - 1.7 * (t[-1] - delay)
        assert delayed_value(hist, dt, delay) == pytest.approx(expected, abs=1e-12)
        np.testing.assert_allclose(delayed_value(hist2, dt, delay), [expected, 2 * expected + 1], atol=1e-12)
        assert delayed_rate(hist, dt, delay) == pytest.approx(-1.7, abs=1e-9)


def test_sampled_sine_within_interpolation_error():
    dt, omega, amp = 0.05, 0.6, 0.7
    t = np.arange(200) * dt
    hist = amp * np.sin(omega * t)
    bound = amp * omega**2 * dt**2 / 8.0  # linear interpolation error bound max|f''| dt^2 / 8
    worst = 0.0
    for delay in np.linspace(0.0, 9.0, 397):
        err = abs(delayed_value(hist, dt, delay) - amp * np.sin(omega * (t[-1] - delay)))
        worst = max(worst, err)
        assert err <= bound * (1 + 1e-9)
    assert worst > 0.5 * bound  # the bound is tight, so the test has teeth


def test_delay_line_ring_buffer_matches_pure_function():
    dt = 1.0 / 60.0
    line = DelayLine(0.56, dt)
    assert len(line) == math.ceil(0.56 / dt) + 1
    line.push(np.array([0.2, -0.1]))
    # before it fills, the past is the first sample held constant
    np.testing.assert_allclose(line.read(0.5), [0.2, -0.1])
    x = np.column_stack([np.sin(0.3 * np.arange(300)), np.cos(0.2 * np.arange(300))])
    for row in x:
        line.push(row)
    window = line.window()
    np.testing.assert_array_equal(window, x[-len(line) :])
    for delay in [0.0, 0.011, 0.25, 0.56]:
        np.testing.assert_allclose(line.read(delay), delayed_value(x[-len(line) :], dt, delay), atol=0)
    with pytest.raises(ValueError, match="longer than the history"):
        line.read(0.6)


def test_delay_longer_than_history_raises():
    hist = np.zeros(11)
    with pytest.raises(ValueError, match="longer than the history window"):
        delayed_value(hist, 0.1, 1.05)
    with pytest.raises(ValueError, match=">= 0"):
        delayed_value(hist, 0.1, -0.01)
    assert delayed_value(hist, 0.1, 1.0) == 0.0  # exactly the window is fine
    law = ShipCraneDPF(load_dpf_gains("ship_crane"))
    m = DPFMeasurement(np.array([45 * DEG, 0.0]), np.zeros(2), np.array([45 * DEG, 0.0]), np.zeros(2), 27.1)
    short = np.zeros((law.history_samples - 1, 2))
    with pytest.raises(ValueError, match="need"):
        law.command(m, short)
    with pytest.raises(ValueError, match=r"shape \(N, 2\)"):
        law.command(m, np.zeros(law.history_samples))
    with pytest.raises(ValueError, match="exceeds the available history"):
        load_dpf_gains("ship_crane").check(0.6, 0.002, history_s=2.0)


# ---------------------------------------------------------------------------- gains
@pytest.mark.parametrize("k", [1.0, -1.0, 1.3, float("nan")])
def test_gain_at_or_beyond_one_raises(k):
    with pytest.raises(ValueError):
        DPFGains(k, 0.1, 2.5, 2.5)
    with pytest.raises(ValueError):
        DPFGains(0.1, k, 2.5, 2.5)


def test_negative_delay_raises_and_unstable_pair_warns():
    with pytest.raises(ValueError, match=">= 0"):
        DPFGains(0.1, 0.1, -1.0, 2.5)
    cfg = ShipCraneConfig()
    period = cfg.natural_period
    with pytest.warns(UnstableGainWarning, match="growth rate"):
        ShipCraneDPF(DPFGains.uniform(0.5, 0.75 * period), cfg)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        law = ShipCraneDPF(load_dpf_gains("ship_crane"), cfg)
    assert law.predicted_decay_rate[0] == pytest.approx(0.0340, abs=2e-4)  # results/stability design point


def test_default_gains_are_the_thesis_values():
    assert load_dpf_gains("ship_crane") == DPFGains(0.1, 0.1, 2.5, 2.5, filter_half_width_s=1.5)
    assert load_dpf_gains("ship_scale_model") == DPFGains(0.1, 0.1, 0.5, 0.5)
    assert load_dpf_gains("tower_crane") == DPFGains(0.4, 0.4, 0.56, 0.56, filter_half_width_s=0.5)
    gains, tracking = load_dpf_settings("tower_crane")
    assert isinstance(tracking, TrackingGains)
    with pytest.raises(ValueError, match="unknown DPF gain set"):
        load_dpf_gains("gantry")
    with pytest.raises(ValueError, match="unknown keys"):
        DPFGains.from_dict({"k_in": 0.1, "k_out": 0.1, "tau_in": 1, "tau_out": 1, "tau_x": 2})


# ---------------------------------------------------------------------------- kinematics
POSES = [
    np.zeros(6),
    np.array([0.0, 0.0, 0.305, 2 * DEG, 0.0, 0.0]),
    np.array([0.0, 0.0, -0.305, 0.0, -1 * DEG, 0.0]),
    np.array([0.4, -0.3, 0.2, -3 * DEG, 1.5 * DEG, 0.0]),
    np.array([0.0, 0.0, 0.1, 2 * DEG, 1 * DEG, 5 * DEG]),
]


@pytest.mark.parametrize("pose", POSES)
def test_ik_round_trip_under_roll_pitch_heave(pose):
    cfg = ShipCraneConfig()
    base = np.array(cfg.boom_base)
    for luff, slew in [(45 * DEG, 0.0), (30 * DEG, 60 * DEG), (70 * DEG, -120 * DEG)]:
        tip = boom_tip_inertial(luff, slew, pose, base, cfg.boom_length)
        got = solve_luff_slew(tip[:2], pose, base, cfg.boom_length, initial=(luff + 0.05, slew - 0.05))
        np.testing.assert_allclose(got, (luff, slew), atol=1e-9)


@pytest.mark.parametrize("pose", POSES)
def test_zero_gain_reference_puts_tip_on_operator_target(pose):
    """The law's reference angles put the boom tip on eqs. 3.22-3.23 for the measured ship pose."""
    cfg = ShipCraneConfig()
    law = ShipCraneDPF(DPFGains(0.0, 0.0, 2.5, 2.5), cfg, TrackingGains(lead_s=0.0))
    op = np.array([40 * DEG, 20 * DEG])
    m = DPFMeasurement(op, np.zeros(2), op, np.zeros(2), 27.1, platform_pose=pose)
    out = law.evaluate(m, np.zeros((law.history_samples, 2)))
    tip = boom_tip_inertial(*out.reference_position, pose, np.array(cfg.boom_base), cfg.boom_length)
    target = boom_tip_target_stationary(*op, np.array(cfg.boom_base), cfg.boom_length)
    np.testing.assert_allclose(tip[:2], target, atol=1e-8)


def _swing_history(law, t_now, amp_in=0.2, amp_out=0.1):
    dt = law.history_dt
    ts = t_now - dt * np.arange(law.history_samples)[::-1]
    w = law.omega_n
    return np.column_stack([amp_in * np.sin(w * ts), amp_out * np.cos(1.1 * w * ts)])


def test_reference_rate_is_the_time_derivative_of_the_reference():
    """Feedforward check: the law's reference rate equals d/dt of its reference (moving ship,
    moving operator, swinging payload)."""
    cfg = ShipCraneConfig()
    law = ShipCraneDPF(DPFGains(0.1, 0.1, 2.5, 2.5), cfg, TrackingGains(lead_s=0.0), history_dt=1e-3)
    motion = worst_case_motion(law.omega_n, duration_s=40.0)
    op = OperatorProfile(Hold(45 * DEG), SinusoidalSweep(0.0, 90 * DEG, 40.0))

    def evaluate(t, drive_slew_rate=0.0):
        c = op(t)
        m = DPFMeasurement(
            c.position,
            c.rate,
            np.array([45 * DEG, c.position[1]]),
            np.array([0.0, c.rate[1]]),
            27.1,
            motion.position(t),
            motion.velocity(t),
        )
        return law.evaluate(m, _swing_history(law, t))

    h = 1e-3
    for t in [13.0, 21.7, 33.3]:
        # the offset resolves along the *measured* slew heading; make it follow the operator here
        numeric = (evaluate(t + h).reference_position - evaluate(t - h).reference_position) / (2 * h)
        np.testing.assert_allclose(evaluate(t).reference_rate, numeric, rtol=2e-4, atol=1e-7)


def test_passthrough_without_sway_on_a_still_ship():
    cfg = ShipCraneConfig()
    gains = load_dpf_gains("ship_crane")
    law = ShipCraneDPF(gains, cfg)
    hist = np.zeros((law.history_samples, 2))
    for pos, rate in [((45 * DEG, 0.0), (0.0, 0.0)), ((30 * DEG, 50 * DEG), (0.5 * DEG, -2 * DEG))]:
        pos, rate = np.array(pos), np.array(rate)
        m = DPFMeasurement(pos, rate, pos, rate, 27.1, np.zeros(6), np.zeros(6))
        out = law.evaluate(m, hist)
        np.testing.assert_allclose(out.rate_command, rate, atol=1e-10)
        np.testing.assert_allclose(out.offset, 0.0, atol=0)
    tower = TowerCraneDPF(load_dpf_gains("tower_crane"))
    m = DPFMeasurement(np.array([0.3, 0.7]), np.array([0.2, -0.1]), np.array([0.3, 0.7]), np.array([0.2, -0.1]), 1.0)
    np.testing.assert_allclose(tower.command(m, np.zeros((tower.history_samples, 2))), [0.2, -0.1], atol=1e-10)
    np.testing.assert_allclose(OperatorOnly().command(m), [0.2, -0.1], atol=1e-12)


def test_delayed_offset_sign_and_direction():
    """Eqs. 3.24-3.25: the target moves by k L sin(mu_in) along the boom and k L sin(mu_out) across it."""
    law = TowerCraneDPF(DPFGains(0.4, 0.3, 0.56, 0.56), TowerCraneConfig(), TrackingGains(lead_s=0.0))
    hist = np.tile([0.1, 0.05], (law.history_samples, 1))
    jib = 90 * DEG  # boom along +y: e_r = (0, 1), e_t = (-1, 0)
    m = DPFMeasurement(np.array([jib, 0.6]), np.zeros(2), np.array([jib, 0.6]), np.zeros(2), 1.0)
    out = law.evaluate(m, hist)
    np.testing.assert_allclose(out.offset, [-0.3 * math.sin(0.05), 0.4 * math.sin(0.1) * math.cos(0.05)], atol=1e-12)


def test_unreachable_target_raises_clear_error():
    law = ShipCraneDPF(load_dpf_gains("ship_crane"))
    op = np.array([45 * DEG, 0.0])
    m = DPFMeasurement(op, np.zeros(2), op, np.zeros(2), 27.1, platform_pose=np.array([100.0, 0, 0, 0, 0, 0]))
    with pytest.raises(ValueError, match="out of the boom's reach"):
        law.command(m, np.zeros((law.history_samples, 2)))


def test_measurement_validation():
    with pytest.raises(ValueError, match="drive_position"):
        DPFMeasurement(np.zeros(2), np.zeros(2), np.array([np.nan, 0.0]), np.zeros(2), 1.0)
    with pytest.raises(ValueError, match="cable_length"):
        DPFMeasurement(np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2), -1.0)
    with pytest.raises(ValueError, match="platform_pose"):
        DPFMeasurement(np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2), 1.0, platform_pose=np.zeros(3))


# ---------------------------------------------------------------------------- operator profiles
def test_operator_profiles_integrate_their_rates():
    trap = Trapezoid(start=0.254, distance=0.762, cruise_rate=0.25, accel=0.5, t_start=1.0)
    tri = Trapezoid(start=0.0, distance=-0.1, cruise_rate=1.0, accel=0.5)
    sweep = SinusoidalSweep(0.0, 90 * DEG, 40.0)
    for prof, t_end in [(trap, 8.0), (tri, 2.0), (sweep, 80.0)]:
        t = np.linspace(0.0, t_end, 20001)
        rate, pos = prof(t)
        integral = pos[0] + np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(t))])
        np.testing.assert_allclose(pos, integral, atol=1e-6)
    assert trap(100.0)[1] == pytest.approx(0.254 + 0.762)
    assert trap.duration == pytest.approx(0.5 + (0.762 - 0.125) / 0.25 + 0.5)
    assert np.max(trap(np.linspace(0, 10, 1001))[0]) == pytest.approx(0.25)
    assert tri(100.0)[1] == pytest.approx(-0.1) and tri.duration == pytest.approx(2 * math.sqrt(0.2))
    assert sweep(20.0)[1] == pytest.approx(90 * DEG) and sweep(40.0)[1] == pytest.approx(0.0, abs=1e-12)
    assert sweep.peak_rate == pytest.approx(45 * DEG * 2 * math.pi / 40.0)


def test_operator_profiles_scalar_and_array_calls_agree_exactly():
    """The env calls profiles with scalar times (fast paths); suites' numbers must not depend on it."""
    profiles = [
        Trapezoid(start=0.254, distance=0.762, cruise_rate=0.25, accel=0.5, t_start=1.0),
        Trapezoid(start=0.0, distance=-0.1, cruise_rate=1.0, accel=0.5),
        Hold(0.3),
        SinusoidalSweep(0.0, 90 * DEG, 40.0, t_start=2.0),
    ]
    t = np.concatenate([np.linspace(-1.0, 12.0, 1301), [1.0, 1.5, 4.048]])
    for prof in profiles:
        rates, positions = prof(t)
        for ti, ri, pi in zip(t, rates, positions):
            r, p = prof(float(ti))
            assert float(r) == ri and float(p) == pi


# ---------------------------------------------------------------------------- PyBullet
def test_zero_gain_holds_the_operator_target_under_ship_motion():
    """k = 0: DPF reduces to inertial target tracking, so the boom tip stays on eqs. 3.22-3.23 while
    the ship rolls 2 deg, pitches 1 deg and heaves 0.305 m (tolerance 1 cm; the uncompensated tip
    moves by far more)."""
    cfg = reproduction_ship_config()
    law = ShipCraneDPF(DPFGains(0.0, 0.0, 2.5, 2.5), cfg, load_dpf_settings("ship_crane")[1])
    motion = worst_case_motion(law.omega_n, duration_s=32.0, ramp_s=10.0)
    op = OperatorProfile.hold(45 * DEG, 0.0)
    target = boom_tip_target_stationary(45 * DEG, 0.0, np.array(cfg.boom_base), cfg.boom_length)
    errors = {}
    for controlled in (True, False):
        scene = ShipCraneScene(cfg)
        try:
            run = simulate(scene, lambda scene=scene: scene.reset(motion, 45 * DEG, 0.0), op, law, 30.0, controlled)
        finally:
            scene.close()
        errors[controlled] = np.max(np.linalg.norm(run.suspension_xy - target, axis=1))
        if controlled:
            assert not run.drive_saturated.any()
    assert errors[True] < 0.01
    assert errors[False] > 1.0


def test_tower_initial_swing_decays_below_half_degree_within_5s():
    """Seed 5.4 / Fig. 5.11: in- and out-of-plane disturbances drop below 0.5 deg within 5 s."""
    cfg = TowerCraneConfig()
    gains, tracking = load_dpf_settings("tower_crane")
    law = TowerCraneDPF(gains, cfg, tracking)
    scene = TowerCraneScene(cfg)
    try:
        run = simulate(
            scene,
            lambda: scene.reset(0.0, 0.6, sway_in=5 * DEG, sway_out=5 * DEG),
            OperatorProfile.hold(0.0, 0.6),
            law,
            8.0,
            True,
        )
    finally:
        scene.close()
    settle = run.settle_time(0.5)
    assert settle is not None and settle < 5.0
    assert run.peak_deg("in", 5.0) < 0.5 and run.peak_deg("out", 5.0) < 0.5


@pytest.mark.parametrize("which", ["in", "out"])
def test_tower_decay_matches_the_delay_equation(which):
    """PyBullet tower crane under DPF vs the linearised loop eq. 3.10 (crane_rl.control.stability).

    The trolley starts at the DPF target (operator radius + k L sin(mu0)), so the suspension point
    is continuous at t = 0 and the run is eq. 3.10 with a resting history: the trace must follow the
    delay equation's over 8 s, and its envelope slope the rightmost root's decay rate and the slope
    fitted the same way to the delay equation's own trace (tolerances in the asserts). The thesis's
    unfiltered law (the filtered one: tests/test_dpf_filter.py)."""
    cfg = TowerCraneConfig()
    gains, tracking = load_dpf_settings("tower_crane")
    gains = dataclasses.replace(gains, filter_half_width_s=0.0)
    law = TowerCraneDPF(gains, cfg, tracking)
    mu0, r0 = 2 * DEG, 0.8
    k = gains.k_in if which == "in" else gains.k_out
    scene = TowerCraneScene(cfg)
    try:
        if which == "in":

            def reset():
                return scene.reset(0.0, r0 + k * cfg.cable_length * math.sin(mu0), sway_in=mu0)

            operator = OperatorProfile.hold(0.0, r0)
        else:  # the jib turns the trolley across: start it on the target (fixed point in the heading)
            offset, jib0 = k * cfg.cable_length * math.sin(mu0), 0.0
            for _ in range(50):
                jib0 = math.atan2(offset * math.cos(jib0), r0 - offset * math.sin(jib0))
            radius = math.hypot(r0 - offset * math.sin(jib0), offset * math.cos(jib0))

            def reset():
                return scene.reset(jib0, radius, sway_out=mu0)

            operator = OperatorProfile.hold(0.0, r0)
        run = simulate(scene, reset, operator, law, 8.0, True)
    finally:
        scene.close()
    mu = run.sway_in if which == "in" else run.sway_out
    t_ref, mu_ref, _ = simulate_delay_equation(
        k, gains.tau_in, law.omega_n, cfg.damping, mu0, 8.0, 1e-3, history="rest"
    )
    assert np.max(np.abs(mu - np.interp(run.t, t_ref, mu_ref))) < 0.02 * mu0
    fitted = -envelope_growth_rate(run.t, mu, t_start=0.5)
    fitted_ref = -envelope_growth_rate(t_ref, mu_ref, t_start=0.5)
    predicted = decay_rate(k, gains.tau_in, law.omega_n, cfg.damping)
    assert fitted == pytest.approx(predicted, rel=0.03)
    assert fitted == pytest.approx(fitted_ref, rel=0.015)


def test_controller_wrapper_equals_pure_law():
    """The stateful wrapper adds nothing but the window: its command is law.command(measurement, window)."""
    cfg = TowerCraneConfig()
    gains, tracking = load_dpf_settings("tower_crane")
    law = TowerCraneDPF(gains, cfg, tracking)
    ctl = DPFController(law)
    scene = TowerCraneScene(cfg)
    try:
        state = scene.reset(0.0, 0.6, sway_in=3 * DEG)
        ctl.reset(state)
        op = OperatorProfile.hold(0.0, 0.6)
        for _ in range(80):
            u = ctl(state, op(state.t))
            m = DPFMeasurement.from_state(state, op(state.t), *ctl.pose_derivatives())
            np.testing.assert_array_equal(u, law.command(m, ctl.line.window()))
            state = scene.step(u)
    finally:
        scene.close()


def test_unreachable_target_raises_when_strict_and_saturates_otherwise():
    """Heavy seas can carry the boom-tip target out of reach: the stand-alone controller says so,
    the benchmark policy (strict_reach=False) takes the closest reachable reference instead."""
    gains, tracking = load_dpf_settings("ship_crane")
    m = DPFMeasurement(
        operator_position=[np.radians(5.0), 0.0],
        operator_rate=[0.0, 0.0],
        drive_position=[np.radians(5.0), 0.0],
        drive_rate=[0.0, 0.0],
        cable_length=27.1,
        platform_pose=[0, 0, 0, np.radians(-30.0), 0, 0],
    )
    strict = ShipCraneDPF(gains, tracking=tracking)
    history = np.zeros((strict.history_samples, 2))
    history[:, 0] = 0.5
    with pytest.raises(ValueError, match="out of the boom's reach"):
        strict.evaluate(m, history)
    out = ShipCraneDPF(gains, tracking=tracking, strict_reach=False).evaluate(m, history)
    assert out.clipped and np.all(np.isfinite(out.rate_command))
    assert np.degrees(out.reference_position[0]) >= 5.0 - 1e-9

"""DPF's measurement filter: the centred Savitzky-Golay read, its stability analysis, the policy selection.

Fast (a few seconds): two short PyBullet tower runs and a few env steps.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from crane_rl.baselines import make_policy
from crane_rl.baselines.policies import POLICY_NAMES, make_reference
from crane_rl.baselines.safe_model import load_weights
from crane_rl.control.delay_line import delayed_rate, delayed_value, filtered_value_rate, savgol_taps
from crane_rl.control.gains import DPFGains, load_dpf_entry, load_dpf_settings
from crane_rl.control.law import DPFMeasurement, ShipCraneDPF, TowerCraneDPF
from crane_rl.control.stability import (
    decay_rate,
    envelope_growth_rate,
    filtered_characteristic,
    filtered_rightmost_root,
    filtered_taps,
)
from crane_rl.envs.ship_crane import RESONANCE_SCENARIO
from crane_rl.physics.crane_config import TowerCraneConfig
from crane_rl.physics.scenes.tower_crane import TowerCraneScene
from crane_rl.reports.reproduction import simulate
from crane_rl.tasks.operator_profiles import OperatorProfile

DEG = math.pi / 180.0
ROOT = Path(__file__).resolve().parents[1]
DT = 0.05  # the benchmark envs' control period


# ---------------------------------------------------------------------------- the filtered read
@pytest.mark.parametrize("delay", [0.0, 0.5, 0.513, 1.237, 2.45])
def test_half_width_zero_is_the_unfiltered_read_bit_for_bit(delay):
    h = np.random.default_rng(0).standard_normal((60, 2))
    value, rate = filtered_value_rate(h, DT, delay, 0)
    np.testing.assert_array_equal(value, delayed_value(h, DT, delay))
    np.testing.assert_array_equal(rate, delayed_rate(h, DT, delay))


def test_zero_half_width_law_is_the_unfiltered_law_bit_for_bit():
    gains, tracking = load_dpf_settings("ship_crane")
    plain = ShipCraneDPF(dataclasses.replace(gains, filter_half_width_s=0.0), tracking=tracking, history_dt=DT)
    thesis = ShipCraneDPF(
        DPFGains(gains.k_in, gains.k_out, gains.tau_in, gains.tau_out), tracking=tracking, history_dt=DT
    )
    assert plain.history_samples == thesis.history_samples
    rng = np.random.default_rng(1)
    m = DPFMeasurement([0.8, 0.1], [0.01, -0.02], [0.79, 0.11], [0.0, 0.01], 27.1, np.r_[0, 0, 0.2, 0.02, 0.01, 0])
    for _ in range(5):
        window = 0.05 * rng.standard_normal((plain.history_samples, 2))
        np.testing.assert_array_equal(plain.command(m, window), thesis.command(m, window))


@pytest.mark.parametrize("delay", [0.5, 0.5123, 1.0371, 2.45])
def test_cubics_are_read_exactly_at_fractional_delays(delay):
    """The fit is evaluated at the fractional offset: a cubic (the fit's degree) comes back exactly."""
    t = np.arange(100) * DT
    c = (0.3, -1.1, 0.7, -0.2)
    x = np.polyval(c, t)
    te = t[-1] - delay
    value, rate = filtered_value_rate(x, DT, delay, 10)
    assert value == pytest.approx(np.polyval(c, te), abs=1e-10)
    assert rate == pytest.approx(np.polyval(np.polyder(c), te), abs=1e-9)


def test_sampled_sine_has_no_phase_lag():
    """A centred fit adds no phase: over delays the filtered read of a noise-free sine is the exact
    delayed sine times the filter's (real) gain; at the ship's pendulation frequency (0.60 rad/s)
    with the half-width of configs/dpf_gains.yaml the gain is within 0.3% of 1."""
    omega, amp = 0.6, 0.05
    half_width = round(load_dpf_entry("ship_crane")[0].filter_half_width_s / DT)
    t = np.arange(150) * DT
    delays = np.linspace(2.0, 2.45, 37)
    rows = []
    for d in delays:
        v, r = filtered_value_rate(amp * np.sin(omega * t), DT, d, half_width)
        te = t[-1] - d
        rows.append((v, r / omega, math.sin(omega * te), math.cos(omega * te)))
    v, r, s, c = np.array(rows).T
    for y, (inphase, quad) in ((v, (s, c)), (r, (c, -s))):
        gain, lag = np.linalg.lstsq(np.column_stack([inphase, quad]), y / amp, rcond=None)[0]
        assert abs(lag) < 1e-4 * abs(gain)  # phase below 1e-4 rad
        assert gain == pytest.approx(1.0, abs=3e-3)


def test_rate_noise_drops_by_the_taps_norm():
    """On white noise of std sigma the rate's std is sigma |r| (|r| the norm of the rate taps): about
    1-sqrt(2) sigma/dt unfiltered (central differences of interpolated values, by the fractional
    offset), about 10 times less with a 10-sample cubic fit at this delay."""
    rng = np.random.default_rng(2)
    sigma, delay, hw = 0.003, 0.513, 10
    noise = sigma * rng.standard_normal((4000, 40))
    unfiltered = np.array([delayed_rate(noise[i], DT, delay) for i in range(4000)])
    filtered = np.array([filtered_value_rate(noise[i], DT, delay, hw)[1] for i in range(4000)])
    _, _, taps = savgol_taps(40, DT, delay, hw)
    d, w, r = filtered_taps(delay + DT, DT, DT, 0)  # the unfiltered read's taps (lead = dt)
    assert np.std(unfiltered) == pytest.approx(sigma * np.linalg.norm(r), rel=0.05)
    assert np.std(filtered) == pytest.approx(sigma * np.linalg.norm(taps), rel=0.05)
    assert np.std(unfiltered) / np.std(filtered) > 8.0


def test_short_window_raises():
    with pytest.raises(ValueError, match="older than it"):
        filtered_value_rate(np.zeros(20), DT, 0.5, 15)


# ---------------------------------------------------------------------------- stability
def test_unfiltered_sampled_loop_matches_eq_3_10():
    """Half-width 0: the sampled law's taps (interpolation, central differences) reproduce eq. 3.10's
    decay at the tower design point to 0.2% (60 Hz) and 0.5% (20 Hz)."""
    cfg = TowerCraneConfig()
    om = math.sqrt(cfg.gravity / cfg.cable_length)
    exact = decay_rate(0.4, 0.56, om, cfg.damping)
    for dt, tol in ((1 / 60, 2e-3), (DT, 5e-3)):
        root = filtered_rightmost_root(0.4, 0.56, om, cfg.damping, dt, dt, 0, 2.0)
        assert -root.real == pytest.approx(exact, rel=tol)


@pytest.mark.parametrize("half_width", [0, 10, 30])
def test_filtered_roots_satisfy_the_characteristic_equation(half_width):
    cfg = TowerCraneConfig()
    om, dt = math.sqrt(cfg.gravity / cfg.cable_length), 1 / 60
    root = filtered_rightmost_root(0.4, 0.56, om, cfg.damping, dt, dt, half_width, 2.0)
    taps = filtered_taps(0.56, dt, dt, half_width)
    assert abs(filtered_characteristic(root, 0.4, om, cfg.damping, 2.0, taps)) < 1e-8 * om**3


def _tower_decay(gains: DPFGains, duration: float, t_start: float) -> tuple[float, TowerCraneDPF]:
    cfg = TowerCraneConfig()
    _, tracking = load_dpf_settings("tower_crane")
    law = TowerCraneDPF(gains, cfg, tracking)
    mu0, r0 = 2 * DEG, 0.8
    scene = TowerCraneScene(cfg)
    try:
        run = simulate(
            scene,
            lambda: scene.reset(0.0, r0 + gains.k_in * cfg.cable_length * math.sin(mu0), sway_in=mu0),
            OperatorProfile.hold(0.0, r0),
            law,
            duration,
            True,
        )
    finally:
        scene.close()
    return -envelope_growth_rate(run.t, run.sway_in, t_start=t_start), law


def test_tower_decay_with_the_filter_matches_the_filtered_analysis():
    """PyBullet tower crane (60 Hz) with the filter in the loop vs the filtered analysis.

    Design point (k = 0.4, tau = 0.56 s, half-width 0.5 s): the filter barely moves the decay (0.795
    vs eq. 3.10's 0.790); the run matches it as the unfiltered run matches eq. 3.10 (3%). One period
    more delay (tau = 0.56 s + T) with a 1.5 s half-width: eq. 3.10 predicts growth (-0.11 1/s), the
    filter's attenuation at Omega makes the loop decay at 0.214 1/s, and the run decays at that rate
    (envelope fitted from tau + 1 s, past the open-loop start; from 3.0 s it reads 0.229: other roots
    of the filtered loop lie close to the rightmost pair)."""
    cfg = TowerCraneConfig()
    om = math.sqrt(cfg.gravity / cfg.cable_length)
    period = 2 * math.pi / om
    measured, law = _tower_decay(DPFGains(0.4, 0.4, 0.56, 0.56, 0.5), 8.0, 0.5)
    assert law.predicted_decay_rate[0] == pytest.approx(0.7948, abs=1e-3)
    assert measured == pytest.approx(law.predicted_decay_rate[0], rel=0.03)
    tau = 0.56 + period
    assert decay_rate(0.4, tau, om, cfg.damping) < -0.1
    measured, law = _tower_decay(DPFGains(0.4, 0.4, tau, tau, 1.5), 14.0, tau + 1.0)
    assert law.predicted_decay_rate[0] == pytest.approx(0.2136, abs=1e-3)
    assert measured == pytest.approx(law.predicted_decay_rate[0], rel=0.06)


# ---------------------------------------------------------------------------- policies
def _env(crane: str, version: int):
    env = gym.make(f"crane_rl/{crane}-v0").unwrapped
    env.benchmark_version = version
    return env


@pytest.mark.parametrize("crane", ["ShipCrane", "TowerCrane"])
def test_policy_selection_by_benchmark_version(crane):
    env = _env(crane, 0)
    try:
        assert "dpf-unfiltered" in POLICY_NAMES
        name = env.crane.dpf_gains
        filt = load_dpf_entry(name)[0].filter_half_width_s
        assert filt > 0
        assert make_reference("dpf", env).gains.filter_half_width_s == 0.0
        assert make_reference("dpf-tuned", env).gains.filter_half_width_s == 0.0
        assert make_reference("dpf-unfiltered", env).gains.filter_half_width_s == 0.0
        env.benchmark_version = 1
        assert make_reference("dpf", env).gains.filter_half_width_s == filt
        assert make_reference("dpf-tuned", env).gains.filter_half_width_s > 0
        assert make_reference("dpf-unfiltered", env).gains.filter_half_width_s == 0.0
    finally:
        env.close()


@pytest.mark.parametrize("crane", ["ShipCrane", "TowerCrane"])
def test_dpf_unfiltered_equals_the_v0_dpf(crane):
    """On v0 ``dpf`` is today's law; ``dpf-unfiltered`` is that law on every version."""
    env = _env(crane, 0)
    try:
        v0 = make_reference("dpf", env)
        plain = make_reference("dpf-unfiltered", env)
        env.benchmark_version = 1
        plain_v1, filtered = make_reference("dpf-unfiltered", env), make_reference("dpf", env)
        obs, _ = env.reset(seed=3)
        differs = False
        for _ in range(60):
            a = v0.predict(obs)[0]
            np.testing.assert_array_equal(a, plain.predict(obs)[0])
            np.testing.assert_array_equal(a, plain_v1.predict(obs)[0])
            differs |= not np.array_equal(a, filtered.predict(obs)[0])
            obs, *_ = env.step(a)
        assert differs
    finally:
        env.close()


def test_archived_residual_models_name_the_unfiltered_base_and_still_verify():
    folders = sorted(ROOT.glob("results/models/*-residual/*/seed*"))
    assert folders
    for folder in folders:
        assert json.loads((folder / "model.json").read_text())["residual"]["base"] == "dpf-unfiltered"
    env = _env("TowerCrane", 0)
    try:
        policy = load_weights(ROOT / "results/models/ppo-residual/tower/seed0", env)
        obs, _ = env.reset(seed=0)
        assert np.all(np.isfinite(policy.predict(obs)[0]))
    finally:
        env.close()


def test_tuned_dpf_narrows_its_filter_to_the_observation_window_on_long_cables():
    """delay_fraction x a 45 m cable's period plus the 1.5 s filter outgrows the 5 s window: the
    filter narrows until the law fits (it used to refuse the ood suite's long cables)."""
    env = gym.make("crane_rl/ShipCrane-v1")
    policy = make_policy("dpf-tuned", env)
    base = env.unwrapped
    short, long = policy._law(20.0), policy._law(45.0)
    assert short.gains.filter_half_width_s == pytest.approx(1.5)
    assert 0 < long.gains.filter_half_width_s < 1.5
    assert long.history_samples <= base.history_len
    obs, _ = env.reset(seed=0, options={"scenario": dict(RESONANCE_SCENARIO.to_dict(), cable_length=45.0)})
    action, _ = policy.predict(obs)
    assert np.all(np.isfinite(action))
    env.close()

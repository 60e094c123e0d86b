"""The model-based references: sway model, LQG in the linear regime, MPC's limits, wave predictor, preview hook.

Fast: short PyBullet runs of the tower crane (20 Hz) and one of the ship crane.
"""

from __future__ import annotations

import dataclasses
import math

import gymnasium as gym
import numpy as np
import pytest

from crane_rl.baselines import make_policy
from crane_rl.baselines.policies import RESIDUAL_BASE_NAMES
from crane_rl.baselines.training_envs import make_env
from crane_rl.control.lqg import LQGController
from crane_rl.control.model_settings import load_model_based_settings, settings_from_mapping
from crane_rl.control.mpc import MPCController
from crane_rl.control.suspension import ShipSuspension, TowerSuspension, suspension_for, sway_offset
from crane_rl.control.sway_model import SwayWeights, axis_model, estimator_transition, kalman_gain, lqr_gain
from crane_rl.control.wave_predictor import WavePredictor, fit_wave_predictor
from crane_rl.evaluation.leaderboard.report import _headroom_line
from crane_rl.evaluation.leaderboard.table import rank_note
from crane_rl.physics.crane_config import ShipCraneConfig
from crane_rl.reports.controller_cost import POLICIES, measure

TOWER = "crane_rl/TowerCrane-v1"
SHIP = "crane_rl/ShipCrane-v1"


def _run(env, policy, scenario: dict, seed: int = 0, steps: int | None = None):
    obs, _ = env.reset(seed=seed, options={"scenario": scenario})
    infos, start = [], True
    while True:
        action, _ = policy.predict(obs, episode_start=np.array([start]))
        start = False
        obs, _, terminated, truncated, info = env.step(action)
        infos.append(info)
        if terminated or truncated or (steps is not None and len(infos) >= steps):
            return infos


# ---------------------------------------------------------------------------- the linear model
def test_axis_model_matches_the_continuous_pendulum_integrated_finely():
    """The exact discretisation against a fine Euler-free integration (RK4) of the same ramp."""
    omega, c, h = 2.0, 0.05, 0.3
    model = axis_model(omega, c, h)
    x0, z = np.array([0.1, -0.2, 0.3, 0.4]), -0.7
    accel = (z - x0[3]) / h

    def f(y):
        return np.array([y[1], -(omega**2) * y[0] - c * y[1] - accel])

    y, n = x0[:2].copy(), 3000
    for _ in range(n):
        k1 = f(y)
        k2 = f(y + 0.5 * h / n * k1)
        k3 = f(y + 0.5 * h / n * k2)
        k4 = f(y + h / n * k3)
        y = y + h / n / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    predicted = model.a @ x0 + model.b * z
    assert predicted[:2] == pytest.approx(y, abs=1e-10)
    assert predicted[2] == pytest.approx(x0[2] + h * (x0[3] + z) / 2)
    assert predicted[3] == z


def test_lqr_closes_a_stable_loop_and_the_kalman_filter_converges():
    model = axis_model(math.sqrt(9.81), 0.01, 0.05)
    q = np.diag([1.0, 0.0, 1.0, 0.1])
    k, p = lqr_gain(model, q, 0.1, np.zeros(4))
    assert np.max(np.abs(np.linalg.eigvals(model.a - np.outer(model.b, k)))) < 1.0
    assert np.all(np.linalg.eigvalsh(p) > 0)
    gain = kalman_gain(model, 0.002, 0.02, 0.002)
    a = estimator_transition(model)
    error = a - np.outer(gain, np.array([1.0, 0.0, 0.0]) @ a)
    assert np.max(np.abs(np.linalg.eigvals(error))) < 1.0


def test_model_errors_name_the_problem():
    with pytest.raises(ValueError, match="omega_n"):
        axis_model(0.0, 0.01, 0.05)
    with pytest.raises(ValueError, match="accel"):
        SwayWeights(accel=0.0, velocity=0.0)
    with pytest.raises(ValueError, match="non-negative"):
        SwayWeights(tracking=float("nan"))
    with pytest.raises(TypeError, match="no suspension kinematics"):
        suspension_for(object())


def test_suspension_jacobians_match_finite_differences_and_offsets_follow_eq_2_1():
    ship = ShipSuspension(ShipCraneConfig())
    q, pose = np.array([0.7, 0.3]), np.array([0.1, -0.2, 0.3, 0.02, -0.01, 0.05])
    numeric = np.column_stack(
        [(ship.position(q + d, pose) - ship.position(q - d, pose)) / 2e-7 for d in np.eye(2) * 1e-7]
    )
    assert ship.jacobian(q, pose) == pytest.approx(numeric, rel=1e-6)
    tower = TowerSuspension()
    qt = np.array([0.4, 0.7])
    numeric = np.column_stack(
        [(tower.position(qt + d, None) - tower.position(qt - d, None)) / 2e-7 for d in np.eye(2) * 1e-7]
    )
    assert tower.jacobian(qt, None) == pytest.approx(numeric, rel=1e-6)
    # along the heading in-plane, across it out-of-plane
    assert sway_offset(np.array([0.1, 0.0]), 2.0, math.pi / 2) == pytest.approx([0.0, 2.0 * math.sin(0.1)])
    assert sway_offset(np.array([0.0, 0.1]), 2.0, 0.0) == pytest.approx([0.0, 2.0 * math.sin(0.1)])


# ---------------------------------------------------------------------------- LQG in the linear regime
def _linear_closed_loop(controller: LQGController, d0: float, steps: int) -> np.ndarray:
    """The design model's closed loop (plant + Kalman filter + LQR, noise-free) from rest at offset d0."""
    model, k, _, gain = controller.design(1.0)
    transition = estimator_transition(model)
    drive = np.concatenate([model.pendulum_input, [0.0]])
    x = np.array([d0, 0.0, 0.0, 0.0])
    estimate = np.array([d0, 0.0, 0.0])
    previous_velocity = 0.0
    offsets = []
    for i in range(steps):
        if i > 0:
            accel = (x[3] - previous_velocity) / controller.dt
            predicted = transition @ estimate - accel * drive
            estimate = predicted + gain * (x[0] - predicted[0])
        previous_velocity = x[3]
        z = -k @ np.array([estimate[0], estimate[1], x[2], x[3]])
        x = model.a @ x + model.b * z
        offsets.append(x[0])
    return np.array(offsets)


def test_lqg_closed_loop_follows_its_design_model_in_the_linear_regime():
    """Small swing, no noise, no saturation: PyBullet's sway under LQG is the design model's closed loop,
    so it decays at the rate the design predicts."""
    env = gym.make(TOWER)
    policy = make_policy("lqr", env)
    scenario = dict(scenario_id="linear", duration_s=8.0, task="hold", jib0_deg=0.0, trolley0=0.6, sway_in0_deg=1.0)
    infos = _run(env, policy, scenario)
    assert not any(info["drive_saturated"].any() for info in infos)
    length = 1.0
    simulated = length * np.sin(np.radians([info["sway_in_deg"] for info in infos]))
    controller = policy._controllers[0]
    predicted = _linear_closed_loop(controller, length * math.sin(math.radians(1.0)), len(infos))
    d0 = length * math.sin(math.radians(1.0))
    assert np.max(np.abs(simulated - predicted)) < 0.05 * d0
    # and it decays: the last second holds under 2% of the initial swing
    assert np.max(np.abs(simulated[-20:])) < 0.02 * d0


# ---------------------------------------------------------------------------- MPC's limits
def test_mpc_respects_the_drive_limits_where_lqg_saturates():
    env = gym.make(TOWER)
    scenario = dict(scenario_id="big", duration_s=6.0, task="hold", jib0_deg=0.0, trolley0=0.6, sway_out0_deg=10.0)
    weights = SwayWeights(tracking=1.0, accel=0.3)  # aggressive: the LQR asks more than the drives give
    lqr = _run(env, make_policy("lqr", env, weights=weights), scenario)
    mpc = _run(env, make_policy("mpc", env, weights=weights), scenario)

    def saturated(infos):
        return np.mean([info["saturated_rate"].any() or info["saturated_accel"].any() for info in infos])

    assert saturated(lqr) > 0.05
    assert saturated(mpc) == 0.0
    assert max(abs(i["sway_out_deg"]) for i in mpc[-20:]) < 1.0


def test_preview_mpc_reads_the_true_future_and_refuses_batches():
    env = gym.make(SHIP)
    base = env.unwrapped
    base.reset(seed=0, options={"scenario": dict(scenario_id="s", duration_s=20.0, hs=3.0, tp=9.0)})
    rates, gusts = base.privileged_preview(np.array([0.0, base.control_dt]))
    obs, *_ = base.step(np.zeros(2))
    assert obs[base.obs_index["ship_rate"]] == pytest.approx(rates[1], abs=1e-6)
    assert np.all(gusts == 0)
    with pytest.raises(ValueError, match="finite"):
        base.privileged_preview(np.array([-1.0]))
    tower = gym.make(TOWER).unwrapped
    scenario = dict(
        scenario_id="g",
        duration_s=5.0,
        gust_force=2.0,
        gust_heading_deg=90.0,
        gust_start_s=1.0,
        gust_duration_s=1.0,
        payload_mass=2.0,
    )
    tower.reset(seed=0, options={"scenario": scenario})
    _, gusts = tower.privileged_preview(np.array([0.5, 1.5, 2.5]))
    assert gusts[:, 1] == pytest.approx([0.0, 1.0, 0.0])
    policy = make_policy("preview-mpc", gym.make(TOWER))
    with pytest.raises(ValueError, match="one env, not a batch"):
        policy.predict(np.zeros((2, tower.observation_space.shape[0])))
    batched = gym.make_vec(TOWER, num_envs=2, vectorization_mode="vector_entry_point")
    with pytest.raises(ValueError, match="privileged_preview"):
        make_policy("preview-mpc", batched)


def test_model_based_policies_refuse_what_they_were_not_built_for():
    tower, ship = gym.make(TOWER), gym.make(SHIP)
    policy = make_policy("lqr", tower)
    ship_obs, _ = ship.reset(seed=0)
    with pytest.raises(ValueError, match="observation"):
        policy.predict(ship_obs)
    with pytest.raises(ValueError, match="action_mode='rate'"):
        make_policy("mpc", gym.make(TOWER, action_mode="target_offset"))
    assert "preview-mpc" not in RESIDUAL_BASE_NAMES and "lqr" in RESIDUAL_BASE_NAMES
    with pytest.raises(ValueError, match="unknown key"):
        settings_from_mapping({"weigths": {}}, "test")
    with pytest.raises(ValueError, match="wave predictor"):
        MPCController(
            ShipCraneConfig(),
            0.05,
            settings=dataclasses.replace(load_model_based_settings("ship").mpc, horizon_s=60.0),
            predictor=load_model_based_settings("ship").wave_predictor(),
        )


def test_model_based_policies_run_on_the_ship_and_keep_state_per_row():
    env = gym.make(SHIP)
    for name in ("lqr", "mpc"):
        infos = _run(
            env, make_policy(name, env), dict(scenario_id="s", duration_s=5.0, hs=3.0, tp=9.0, sway_in0_deg=2.0)
        )
        assert len(infos) == 100 and all(np.isfinite(i["action"]).all() for i in infos)
    batched = gym.make_vec(SHIP, num_envs=2, vectorization_mode="vector_entry_point")
    policy = make_policy("lqr", batched)
    obs, _ = batched.reset(seed=0)
    actions, _ = policy.predict(obs, episode_start=np.array([True, True]))
    assert actions.shape == (2, 2) and len(policy._controllers) == 2


# ---------------------------------------------------------------------------- wave predictor
def test_wave_predictor_predicts_a_sum_of_sinusoids_and_round_trips(tmp_path):
    dt = 0.05
    t = np.arange(0, 200, dt)
    rng = np.random.default_rng(0)

    ramp = np.clip(t / 10.0, 0.0, 1.0)  # ramped in from rest, as the scenes' motions are

    def record():
        channels = np.zeros((len(t), 6))
        for c in (2, 3, 4):
            for w in (0.6, 0.8, 1.1):
                channels[:, c] += ramp * rng.normal() * np.sin(w * t + rng.uniform(0, 2 * np.pi))
        return channels

    predictor = fit_wave_predictor([record() for _ in range(5)], dt, lags=24, horizon_s=4.0)
    held_out = record()
    k = 600
    predicted = predictor.predict_at(held_out[: k + 1], np.array([2.0, 4.0]))
    truth = held_out[[k + 40, k + 80]]
    assert predicted[:, 2:5] == pytest.approx(truth[:, 2:5], abs=0.05 * np.abs(held_out[:, 2:5]).max())
    path = tmp_path / "w.json"
    predictor.save(path)
    again = WavePredictor.load(path)
    assert again.predict(held_out[: k + 1]) == pytest.approx(predictor.predict(held_out[: k + 1]), abs=1e-9)
    path.write_text(path.read_text()[:100])
    with pytest.raises(ValueError, match="cannot read the wave predictor"):
        WavePredictor.load(path)
    with pytest.raises(ValueError, match="predicts 0 to"):
        predictor.predict_at(held_out[:10], np.array([5.0]))


def test_the_packaged_predictor_is_fitted_on_training_draws_only():
    predictor = load_model_based_settings("ship").wave_predictor()
    assert "training distribution" in predictor.provenance["fitted_on"]
    assert predictor.horizons_s[-1] >= load_model_based_settings("ship").mpc.horizon_s


def test_lqr_is_a_residual_base_on_both_training_backends():
    """A residual on LQG: zero residual reproduces LQG itself, per env and on the batched backend
    (whose base sees each sub-env's episode starts, so the filter restarts with the episode)."""
    from crane_rl.baselines.batched_vec_env import make_batched_vec_env  # SB3 at its top (rl extra)

    residual = {"base": "lqr", "scale": 0.5}
    wrapped = make_env(TOWER, {}, residual)
    plain = gym.make(TOWER)
    reference = make_policy("lqr", plain)
    obs, _ = wrapped.reset(seed=3)
    ref_obs, _ = plain.reset(seed=3)
    start = True
    for _ in range(30):
        expected, _ = reference.predict(ref_obs, episode_start=np.array([start]))
        start = False
        obs, *_, info = wrapped.step(np.zeros(2, dtype=np.float32))
        ref_obs, *_ = plain.step(expected)
        assert info["applied_action"] == pytest.approx(expected, abs=1e-6)
    venv = make_batched_vec_env(TOWER, {"episode_s": 1.0}, residual, 2)
    venv.reset()
    for _ in range(25):  # past the 1 s episodes' end: the autoreset restarts the bases' filters
        venv.step(np.zeros((2, 2), dtype=np.float32))
    assert venv.base_policy._batch.n == 2 and not venv.base_policy._controllers  # one batched LQG, no per-row ones


def test_controller_cost_times_every_reference():
    timings = measure("tower", steps=10)
    assert set(timings) == set(POLICIES) and all(t > 0 for t in timings.values())


def test_the_leaderboard_marks_the_privileged_reference_and_reads_off_the_headroom():
    assert "privileged" in rank_note({"privileged": True, "ranked": False})
    assert rank_note({"privileged": False, "ranked": False}) == " (not ranked)"
    rows = [{"entry": e, "iqm_score": v} for e, v in (("zero", 0.0), ("dpf", 1.0), ("lqr", 1.3), ("preview-mpc", 1.5))]
    line = _headroom_line(rows)[0]
    assert line.index("zero 0.00") < line.index("DPF 1.00") < line.index("LQG 1.30") < line.index("privileged")
    assert _headroom_line(rows[:2]) == []

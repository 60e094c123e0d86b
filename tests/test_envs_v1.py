"""Benchmark v1's environment contract (env cards' Version History): ids, terminal penalty, noise
streams, realism knobs, info keys, saturation kinds, action modes."""

import dataclasses

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import crane_rl
from crane_rl.envs.base import ACTION_MODES
from crane_rl.envs.cranes import CRANES, crane_spec_for_env_id
from crane_rl.envs.registration import BENCHMARK_VERSIONS
from crane_rl.envs.ship_crane import RESONANCE_SCENARIO
from crane_rl.envs.tower_crane import INITIAL_SWING_SCENARIO
from crane_rl.physics.drives import DriveLimits, RateLimitedDrives
from crane_rl.tasks.scenarios import (
    MRU_SCALE,
    ROBUST_RANGES,
    ShipScenario,
    TowerScenario,
    sample_ship_scenario,
    sample_tower_scenario,
)
from crane_rl.tasks.suites import load_suite

TOWER, SHIP, RESONANCE = "crane_rl/TowerCrane-v1", "crane_rl/ShipCrane-v1", "crane_rl/ShipCraneResonance-v1"
V1_IDS = (SHIP, RESONANCE, TOWER)
SHORT = {SHIP: {"episode_s": 5.0}, TOWER: {"episode_s": 3.0}}
#: the thesis's initial swing without the out-of-plane part, no noise
SWING = dict(INITIAL_SWING_SCENARIO.to_dict(), sway_out0_deg=0.0)


def _run(env_id, scenario, actions, seed=0, **kwargs):
    """Observations, rewards and infos of one pinned episode under ``actions`` (a function of obs)."""
    env = gym.make(env_id, **kwargs)
    obs, info = env.reset(seed=seed, options={"scenario": scenario})
    out = {"obs": [obs], "reward": [], "info": [info]}
    while True:
        obs, reward, terminated, truncated, info = env.step(actions(obs, env.unwrapped))
        out["obs"].append(obs)
        out["reward"].append(reward)
        out["info"].append(info)
        if terminated or truncated:
            break
    env.close()
    return {k: v if k == "info" else np.array(v) for k, v in out.items()}


def _zero(obs, base):
    return np.zeros(2)


# -- ids and checkers -----------------------------------------------------------------------------
@pytest.mark.parametrize("env_id", crane_rl.ENV_IDS)
def test_every_id_names_its_benchmark_version(env_id):
    env = gym.make(env_id)
    version = int(env_id.rsplit("-v", 1)[1])
    assert env.unwrapped.benchmark_version == version
    spec = crane_spec_for_env_id(env_id)
    assert env_id in spec.env_ids_by_version[version] and env_id in spec.env_ids
    env.close()


def test_specs_expose_the_ids_of_each_version():
    assert BENCHMARK_VERSIONS == (0, 1)
    assert CRANES["ship"].env_ids_by_version[1] == (SHIP, RESONANCE)
    assert CRANES["tower"].env_id_for(1) == TOWER and CRANES["tower"].env_id == "crane_rl/TowerCrane-v0"
    assert set(crane_rl.ENV_IDS) == {i for spec in CRANES.values() for i in spec.env_ids}
    with pytest.raises(ValueError, match="versions are"):
        CRANES["ship"].env_id_for(2)
    with pytest.raises(ValueError, match=r"benchmark_version must be one of \[0, 1\]"):
        gym.make(TOWER, benchmark_version=2)


@pytest.mark.parametrize("action_mode", ACTION_MODES)
@pytest.mark.parametrize("env_id", [SHIP, TOWER])
def test_checkers_are_clean_on_v1(env_id, action_mode):
    from stable_baselines3.common.env_checker import check_env as sb3_check

    env = gym.make(env_id, action_mode=action_mode, **SHORT[env_id])
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check(env.unwrapped, warn=True)
    env.close()


def test_resonance_v1_passes_the_gymnasium_checker():
    env = gym.make(RESONANCE)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


def test_unknown_action_mode_lists_the_valid_ones():
    with pytest.raises(ValueError, match=r"action_mode must be one of \['rate', 'target_offset', 'target_offset_ff'\]"):
        gym.make(TOWER, action_mode="torque")


# -- 1. no reward for dying early --------------------------------------------------------------------
def _pump(obs, base):
    """Trolley against the in-plane swing rate: pumps the swing up to the sway limit."""
    return np.array([0.0, -np.sign(obs[base.obs_index["sway_rate"]][0])])


def test_sway_limit_termination_pays_less_than_a_full_uncontrolled_episode():
    scenario = dict(SWING, sway_in0_deg=15.0)
    returns = {}
    for version in BENCHMARK_VERSIONS:
        env_id = f"crane_rl/TowerCrane-v{version}"
        zero = _run(env_id, scenario, _zero, sway_limit_deg=20.0)
        pump = _run(env_id, scenario, _pump, sway_limit_deg=20.0)
        last = pump["info"][-1]
        assert not zero["info"][-1]["sway_limit"] and last["sway_limit"]
        returns[version] = zero["reward"].sum(), pump["reward"].sum(), last
    zero_v0, pump_v0, last_v0 = returns[0]
    zero_v1, pump_v1, last_v1 = returns[1]
    assert pump_v0 > zero_v0 and last_v0["termination_penalty"] == 0.0  # v0's loophole
    assert pump_v1 < zero_v1
    expected = -(20.0 - last_v1["t"]) * 2.0 * (20.0 / 5.0) ** 2  # duration 20 s, sway_ref 5 deg
    assert last_v1["termination_penalty"] == pytest.approx(expected)
    assert pump_v1 == pytest.approx(pump_v0 + expected)


def test_log_sway_cost_and_its_termination_penalty():
    """``sway_shape="log"``: each step charges log(1 + (mu_in^2 + mu_out^2) / ref^2), and dying early
    charges the rest of the episode at the log cost of the limit in both planes."""
    reward = {"sway_shape": "log", "sway_ref_deg": 1.0}
    run = _run(TOWER, dict(SWING, sway_in0_deg=15.0), _pump, sway_limit_deg=20.0, reward=reward)
    for info in run["info"][1:-1]:
        x = (info["sway_in_deg"] ** 2 + info["sway_out_deg"] ** 2) / 1.0**2
        assert info["sway_cost"] == pytest.approx(np.log1p(x), rel=1e-9)
    last = run["info"][-1]
    assert last["sway_limit"]
    assert last["termination_penalty"] == pytest.approx(-(20.0 - last["t"]) * np.log1p(2 * 20.0**2))


def test_a_reward_mapping_overrides_only_what_it_names():
    """The tower's default tracking scale (5 cm) survives a mapping that names other weights."""
    weights = gym.make(TOWER, reward={"w_smooth": 1.0}).unwrapped.reward_weights
    assert (weights.tracking_ref, weights.w_smooth) == (0.05, 1.0)
    assert gym.make(TOWER, reward=None).unwrapped.reward_weights.tracking_ref == 0.05
    with pytest.raises(ValueError, match=r"unknown reward key\(s\) \['sway_shap'\]"):
        gym.make(TOWER, reward={"sway_shap": "log"})
    with pytest.raises(ValueError, match="sway_shape must be one of"):
        gym.make(TOWER, reward={"sway_shape": "cubic"})
    with pytest.raises(ValueError, match="sway_ref_deg"):
        gym.make(TOWER, reward={"sway_ref_deg": 0.0})
    with pytest.raises(ValueError, match="reward sway_ref_deg must be a number, got '1'"):
        gym.make(TOWER, reward={"sway_ref_deg": "1"})
    with pytest.raises(ValueError, match="reward w_smooth must be in"):
        gym.make(TOWER, reward={"w_smooth": float("nan")})
    with pytest.raises(ValueError, match="reward w_track must be in"):
        gym.make(TOWER, reward={"w_track": -0.1})


def test_v1_equals_v0_without_noise_or_termination():
    """Without measurement noise and without a termination the versions are the same env."""
    scenario = dict(SWING, trolley0=0.5, task="rotate")
    a = _run("crane_rl/TowerCrane-v0", scenario, _trolley_push)
    b = _run(TOWER, scenario, _trolley_push)
    assert not b["info"][-1]["sway_limit"] and b["info"][-1]["t"] == pytest.approx(20.0)
    assert np.array_equal(a["obs"], b["obs"]) and np.array_equal(a["reward"], b["reward"])


# -- 2. separate random streams ----------------------------------------------------------------------
def _sway_obs(env, seed, scenario=None, steps=20):
    options = None if scenario is None else {"scenario": scenario}
    obs, _ = env.reset(seed=seed, options=options)
    rows = [obs]
    for _ in range(steps):
        rows.append(env.step(np.zeros(2))[0])
    return np.array(rows), env.unwrapped.scenario


@pytest.mark.parametrize("env_id", [TOWER, SHIP])
def test_noise_is_a_function_of_the_seed_alone(env_id):
    """A pinned scenario replays the sampled one's noise, whatever the env ran before; seeds differ."""
    sampled_env = gym.make(env_id, **SHORT[env_id])
    sampled, scenario = _sway_obs(sampled_env, seed=5)
    assert scenario.sensor_noise_deg > 0
    pinned_env = gym.make(env_id, **SHORT[env_id])
    _sway_obs(pinned_env, seed=1)  # other episodes first
    _sway_obs(pinned_env, seed=2)
    pinned, _ = _sway_obs(pinned_env, seed=5, scenario=scenario.to_dict())
    assert np.array_equal(sampled, pinned)
    other, _ = _sway_obs(pinned_env, seed=6, scenario=scenario.to_dict())
    sway = pinned_env.unwrapped.obs_index["sway"]
    assert not np.array_equal(other[:, sway], pinned[:, sway])
    # v0 draws the noise after the scenario from the same stream: pinning changes it
    v0_env = gym.make(env_id.replace("-v1", "-v0"), **SHORT[env_id])
    v0_sampled, v0_scenario = _sway_obs(v0_env, seed=5)
    v0_pinned, _ = _sway_obs(v0_env, seed=5, scenario=v0_scenario.to_dict())
    assert not np.array_equal(v0_sampled, v0_pinned)
    for env in (sampled_env, pinned_env, v0_env):
        env.close()


# -- 3. realism knobs -------------------------------------------------------------------------------
def _trolley_push(obs, base):
    return np.array([0.0, 0.5])


@pytest.mark.parametrize("version", BENCHMARK_VERSIONS)
def test_latency_delays_the_drive_response_by_whole_steps(version):
    env_id = f"crane_rl/TowerCrane-v{version}"
    base = _run(env_id, SWING, _trolley_push)
    late = _run(env_id, dict(SWING, latency_steps=3), _trolley_push)
    position = np.array([i["drive_position"] for i in base["info"]])
    delayed = np.array([i["drive_position"] for i in late["info"]])
    assert np.array_equal(delayed[3:], position[:-3]) and np.array_equal(delayed[:4], position[:1].repeat(4, 0))
    # the command is recorded as sent, before the latency
    assert np.array_equal([i["rate_command"] for i in late["info"][1:]], [i["rate_command"] for i in base["info"][1:]])


def _drives(lag_s=None):
    limits = DriveLimits(np.array([1.0, 1.0]), np.array([100.0, 100.0]), np.full(2, -1e3), np.full(2, 1e3))
    drives = RateLimitedDrives(limits, 0.05)
    if lag_s is not None:
        drives.set_lag(lag_s)
    drives.reset(np.zeros(2))
    return drives


def test_drive_lag_zero_is_the_ideal_drive_and_a_lag_is_first_order():
    rng = np.random.default_rng(0)
    commands = rng.uniform(-1.5, 1.5, (50, 2))
    fractions = np.array([11 / 12, 1.0])
    ideal, zero = _drives(), _drives(0.0)
    for command in commands:
        assert np.array_equal(ideal.advance(command, fractions)[0], zero.advance(command, fractions)[0])
        assert np.array_equal(ideal.saturation, zero.saturation)
    lagged = _drives(0.2)
    rates = [lagged.advance(np.array([0.5, -0.5]), fractions)[1][-1] for _ in range(20)]
    t = 0.05 * np.arange(1, 21)
    assert np.allclose(np.array(rates)[:, 0], 0.5 * (1 - np.exp(-t / 0.2)), rtol=1e-12)
    assert np.allclose(np.array(rates)[:, 1], -np.array(rates)[:, 0])


def test_drive_lag_slows_the_env_drives():
    """The trolley's rate approaches the command 0.25 m/s as 1 - exp(-t / T) (under its 2 m/s^2)."""
    scenario = dict(SWING, trolley0=0.5)
    base = _run(TOWER, scenario, _trolley_push)
    lagged = _run(TOWER, dict(scenario, drive_lag_s=0.2), _trolley_push)
    rate = np.array([i["drive_rate"][1] for i in base["info"][:21]])
    slow = np.array([i["drive_rate"][1] for i in lagged["info"][:21]])
    t = 0.05 * np.arange(21)
    assert rate[3:] == pytest.approx(0.25) and slow == pytest.approx(0.25 * (1 - np.exp(-t / 0.2)), rel=1e-9)


def _decay_rate(sway_deg: np.ndarray, dt: float) -> float:
    """Exponential decay rate (1/s) from the first and last second's peak |sway|."""
    n = int(round(1.0 / dt))
    return float(np.log(np.abs(sway_deg[:n]).max() / np.abs(sway_deg[-n:]).max()) / (len(sway_deg) * dt - n * dt))


def test_damping_scale_scales_the_free_decay():
    scenario = dict(SWING, sway_in0_deg=3.0)
    rates = {}
    for scale in (1.0, 10.0):
        run = _run(TOWER, dict(scenario, damping_scale=scale), _zero)
        rates[scale] = _decay_rate(np.array([i["sway_in_deg"] for i in run["info"]]), 0.05)
    c = CRANES["tower"].config.damping
    assert rates[1.0] == pytest.approx(c, rel=0.25)
    assert rates[10.0] == pytest.approx(10 * c, rel=0.1)


def test_cable_length_error_scales_the_observed_length():
    env = gym.make(TOWER)
    for error in (0.0, 0.05, -0.03):
        obs, _ = env.reset(seed=0, options={"scenario": dict(SWING, cable_length_error=error)})
        observed = obs[env.unwrapped.obs_index["cable_length"]][0]
        assert observed == np.float32(env.unwrapped.scene.cable_length * (1 + error))
    env.close()


def _mru_obs(scenario, seed=0, steps=40):
    env = gym.make(RESONANCE)
    rows = [env.reset(seed=seed, options={"scenario": scenario})[0]]
    rows += [env.step(np.zeros(2))[0] for _ in range(steps)]
    index = env.unwrapped.obs_index
    env.close()
    return np.array(rows, dtype=float), index


def test_mru_noise_and_bias_appear_in_the_ship_motion_only_when_set():
    exact_scenario = RESONANCE_SCENARIO.to_dict()
    exact, index = _mru_obs(exact_scenario)
    ship = np.r_[index["ship_pose"], index["ship_rate"], index["ship_accel"]]
    assert np.array_equal(exact, _mru_obs(dict(exact_scenario, mru_noise=0.0, mru_bias=0.0))[0])
    noisy, _ = _mru_obs(dict(exact_scenario, mru_noise=1.0))
    error = noisy - exact
    others = np.setdiff1d(np.arange(exact.shape[1]), ship)
    # the motion-only noise moves nothing else while the drives follow the operator (zero action)
    assert np.array_equal(error[:, others], np.zeros_like(error[:, others]))
    scale = MRU_SCALE.reshape(-1)
    assert np.all(np.abs(error[:, ship].std(axis=0) / scale - 1) < 0.5)
    biased, _ = _mru_obs(dict(exact_scenario, mru_bias=1.0))
    offset = (biased - exact)[:, ship]
    assert np.allclose(offset, offset[0], atol=1e-6 * np.abs(exact[:, ship]).max() + 1e-7) and np.any(offset[0])


def test_scenarios_round_trip_old_suite_files_and_check_the_knobs():
    for name in ("ship_quick", "tower_quick"):
        suite = load_suite(name)
        cls = ShipScenario if suite.crane == "ship" else TowerScenario
        for item in suite.scenarios:
            scenario = cls.from_dict(item)
            assert cls.from_dict(scenario.to_dict()) == scenario
            assert (scenario.latency_steps, scenario.drive_lag_s, scenario.damping_scale) == (0, 0.0, 1.0)
    with pytest.raises(ValueError, match="latency_steps must be an integer"):
        TowerScenario(latency_steps=1.5)
    with pytest.raises(ValueError, match="damping_scale"):
        ShipScenario(damping_scale=-1.0)
    with pytest.raises(ValueError, match="mru_noise"):
        ShipScenario(mru_noise=-0.1)
    with pytest.raises(ValueError, match="valid keys"):
        TowerScenario.from_dict({"mru_noise": 1.0})  # the tower crane has no MRU


def test_robust_samplers_add_the_knobs_in_their_ranges():
    for crane, sample in (("ship", sample_ship_scenario), ("tower", sample_tower_scenario)):
        for seed in range(20):
            plain = sample(np.random.default_rng(seed))
            robust = sample(np.random.default_rng(seed), robust=True)
            knobs = {f.name for f in dataclasses.fields(robust)} & set(ROBUST_RANGES)
            assert dataclasses.replace(robust, **{k: getattr(plain, k) for k in knobs}) == plain
            for name in knobs:
                low, high = ROBUST_RANGES[name][crane] if name == "drive_lag_s" else ROBUST_RANGES[name]
                assert low <= getattr(robust, name) <= high
        assert {"mru_noise", "mru_bias"} <= knobs if crane == "ship" else "mru_noise" not in knobs


# -- 4. info for the v1 metrics ----------------------------------------------------------------------
@pytest.mark.parametrize("action_mode", ACTION_MODES)
@pytest.mark.parametrize("env_id", crane_rl.ENV_IDS)
def test_reset_info_has_the_step_info_keys(env_id, action_mode):
    env = gym.make(env_id, action_mode=action_mode)
    _, reset_info = env.reset(seed=0)
    _, _, _, _, step_info = env.step(np.zeros(2))
    assert sorted(reset_info) == sorted(step_info)
    assert reset_info["termination_penalty"] == 0.0 and not reset_info["diverged"]
    assert np.isnan(reset_info["rate_command"]).all() and np.isfinite(step_info["rate_command"]).all()
    env.close()


def test_saturation_is_reported_by_kind():
    limits = DriveLimits(np.array([1.0, 1.0]), np.array([2.0, 2.0]), np.array([-1.0, -1.0]), np.array([1.0, 0.1]))
    drives = RateLimitedDrives(limits, 0.1)
    drives.reset(np.zeros(2), rate=np.array([0.0, 0.95]))
    drives.advance(np.array([1.5, 0.95]), np.array([1.0]))  # drive 0: above the rate limit and the accel limit
    assert drives.saturation.tolist() == [[True, False], [True, False], [False, False]]
    drives.advance(np.array([0.3, 0.95]), np.array([1.0]))  # drive 1 runs into its end stop at 0.1
    assert drives.saturation.tolist() == [[False, False], [False, False], [False, True]]
    assert np.array_equal(drives.saturated, drives.saturation.any(axis=0))
    run = _run(TOWER, dict(SWING, trolley0=1.0), lambda obs, base: np.ones(2))
    infos = run["info"][1:]
    kinds = {k: np.array([i[f"saturated_{k}"] for i in infos]) for k in ("rate", "accel", "travel")}
    assert kinds["accel"][0].all() and kinds["travel"][:, 1].any() and not kinds["rate"].any()
    assert np.array_equal(
        np.array([i["drive_saturated"] for i in infos]), kinds["rate"] | kinds["accel"] | kinds["travel"]
    )


# -- 5. action modes ---------------------------------------------------------------------------------
def _tracking_rms(run):
    return float(np.sqrt(np.mean([i["tracking_error"] ** 2 for i in run["info"][1:]])))


@pytest.mark.parametrize(
    "env_id, scenario",
    [
        (TOWER, dict(SWING, task="rotate_trolley", trolley0=1.0, trolley_target=0.6, rotation_deg=90.0)),
        (RESONANCE, dict(RESONANCE_SCENARIO.to_dict(), duration_s=30.0)),
    ],
)
def test_zero_target_offset_tracks_the_operator_target(env_id, scenario):
    """The zero offset holds the operator's inertial target at least as well as the operator-only crane
    (on the ship better: it compensates the ship's motion, which the operator-only crane does not)."""
    rate = _tracking_rms(_run(env_id, scenario, _zero))
    offset = _tracking_rms(_run(env_id, scenario, _zero, action_mode="target_offset"))
    reference = CRANES[crane_spec_for_env_id(env_id).name].max_offset_m
    assert offset <= rate + 0.05 * reference


@pytest.mark.parametrize("action, radial, tangential", [((0.5, 0.0), 0.05, 0.0), ((0.0, -0.4), 0.0, -0.04)])
def test_constant_target_offset_moves_the_trolley_by_the_offset(action, radial, tangential):
    run = _run(TOWER, dict(SWING, trolley0=0.8), lambda obs, base: np.array(action), action_mode="target_offset")
    last = run["info"][-1]
    (jib, r), (jib_op, r_op) = last["drive_position"], last["operator_position"]
    # the offset from the operator's target, resolved along the trolley's own (current) heading
    assert r - r_op * np.cos(jib - jib_op) == pytest.approx(radial, abs=1e-4)
    assert r_op * np.sin(jib - jib_op) == pytest.approx(tangential, abs=1e-4)
    assert last["tracking_error"] == pytest.approx(np.hypot(radial, tangential), abs=1e-3)


def test_smooth_cost_charges_the_change_of_the_action():
    env = gym.make(TOWER, reward={"w_smooth": 0.5})
    env.reset(seed=0)
    costs = [env.step(np.array(a))[-1]["smooth_cost"] for a in ([0.2, 0.0], [0.2, 0.0], [-0.2, 0.1])]
    np.testing.assert_allclose(costs, [0.5 * 0.04, 0.0, 0.5 * (0.16 + 0.01)])
    env.reset(seed=1)  # a new episode starts from a zero action
    assert env.step(np.array([0.0, 0.3]))[-1]["smooth_cost"] == pytest.approx(0.5 * 0.09)
    assert gym.make(TOWER).reset(seed=0)[1]["smooth_cost"] == 0.0  # off by default, and in every info

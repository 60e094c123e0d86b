"""Environment contract (README "Environment cards"): API checks, determinism, bad input, crane specs, reference policies."""

import dataclasses
import inspect
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import crane_rl
from crane_rl.baselines import DPFPolicy, make_policy
from crane_rl.control.controller import DPFController
from crane_rl.control.gains import load_dpf_settings
from crane_rl.control.law import ShipCraneDPF
from crane_rl.envs.cranes import CRANES, CraneSpec, crane_spec, crane_spec_for_env_id
from crane_rl.envs.ship_crane import RESONANCE_SCENARIO, ShipCraneEnv
from crane_rl.envs.tower_crane import INITIAL_SWING_SCENARIO, TOWER_REWARD, TowerCraneEnv
from crane_rl.physics.scenes.ship_crane import ShipCraneScene
from crane_rl.tasks.suites import SUITE_SPECS, SUITE_SPECS_V1, available_suites, load_suite

SHORT = {"crane_rl/ShipCrane-v0": {"episode_s": 5.0}, "crane_rl/TowerCrane-v0": {"episode_s": 3.0}}


@pytest.mark.parametrize("env_id", crane_rl.ENV_IDS)
def test_gymnasium_checker(env_id):
    env = gym.make(env_id, **SHORT.get(env_id, {}))
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


@pytest.mark.parametrize("env_id", ["crane_rl/TowerCrane-v0", "crane_rl/ShipCrane-v0"])
def test_sb3_checker(env_id):
    from stable_baselines3.common.env_checker import check_env as sb3_check

    env = gym.make(env_id, **SHORT[env_id])
    sb3_check(env.unwrapped, warn=True)
    env.close()


@pytest.mark.parametrize("env_id", ["crane_rl/TowerCrane-v0", "crane_rl/ShipCrane-v0"])
def test_rgb_array_render_headless(env_id):
    """The frame shows the visual-only crane bodies and the payload, and follows the drives."""
    env = gym.make(env_id, render_mode="rgb_array", episode_s=2.0)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8 and frame.std() > 0
    for _ in range(20):
        env.step(np.ones(2, dtype=np.float32))
    assert np.abs(env.render().astype(int) - frame).sum() > 0
    env.close()


def _rollout(env_id, seed, steps=40, **kwargs):
    env = gym.make(env_id, **kwargs)
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(0)
    out = [obs]
    for _ in range(steps):
        obs, *_ = env.step(rng.uniform(-1, 1, 2))
        out.append(obs)
    env.close()
    return np.array(out)


def test_same_seed_same_trajectory_different_seed_differs():
    a = _rollout("crane_rl/TowerCrane-v0", 7)
    b = _rollout("crane_rl/TowerCrane-v0", 7)
    c = _rollout("crane_rl/TowerCrane-v0", 8)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_determinism_across_processes(tmp_path):
    code = (
        "import numpy as np, gymnasium as gym, crane_rl, sys;"
        "env = gym.make('crane_rl/ShipCrane-v0'); obs, _ = env.reset(seed=11);"
        "[env.step(np.array([0.3, -0.2])) for _ in range(20)];"
        "obs = env.step(np.array([0.3, -0.2]))[0]; sys.stdout.write(obs.tobytes().hex())"
    )
    # cwd outside the repository: `python -c` puts cwd on sys.path, which would shadow the install.
    runs = [
        subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=tmp_path).stdout
        for _ in range(2)
    ]
    assert runs[0] == runs[1] and len(runs[0]) > 0


@pytest.mark.parametrize(
    "action, match",
    [
        (np.zeros(3), "shape"),
        (np.array([np.nan, 0.0]), "NaN"),
        (np.zeros((1, 2)), "shape"),
    ],
)
def test_bad_action_raises_value_error(action, match):
    env = gym.make("crane_rl/TowerCrane-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=match):
        env.step(action)
    env.close()


def test_unknown_option_and_kwarg_list_valid_ones():
    env = gym.make("crane_rl/TowerCrane-v0")
    with pytest.raises(ValueError, match="valid options"):
        env.reset(seed=0, options={"scenaro": {}})
    with pytest.raises(ValueError, match="valid keys"):
        env.reset(seed=0, options={"scenario": {"trolly0": 0.5}})
    env.close()
    with pytest.raises(ValueError, match="valid options"):
        gym.make("crane_rl/TowerCrane-v0", episode_seconds=3.0)


def test_pinned_scenario_is_replayed_and_info_has_contract_keys():
    env = gym.make("crane_rl/TowerCrane-v0")
    _, info = env.reset(seed=0, options={"scenario": INITIAL_SWING_SCENARIO.to_dict()})
    assert info["sway_in_deg"] == pytest.approx(10.0, abs=1e-4)
    _, _, _, _, info = env.step(np.zeros(2))
    for key in ("sway_in_deg", "sway_out_deg", "t", "sway_cost", "tracking_cost", "effort_cost", "diverged"):
        assert key in info
    assert info["t"] == pytest.approx(env.unwrapped.control_dt)
    env.close()


def test_zero_policy_is_the_operator_only_crane():
    """A zero action leaves the drives exactly on the operator's command."""
    env = gym.make("crane_rl/TowerCrane-v0")
    obs, _ = env.reset(seed=0, options={"scenario": {"task": "rotate", "rotation_deg": 90.0, "trolley0": 1.0}})
    pol = make_policy("zero", env)
    for _ in range(100):
        obs, _, _, _, info = env.step(pol.predict(obs)[0])
    assert np.allclose(info["drive_position"], info["operator_position"], atol=1e-6)
    env.close()


def test_dpf_policy_damps_tower_initial_swing():
    """Thesis Fig. 5.11 through the env interface: DPF decays a 10 deg swing, zero does not."""
    peaks = {}
    for name in ("zero", "dpf"):
        env = gym.make("crane_rl/TowerCrane-v0")
        pol = make_policy(name, env)
        obs, _ = env.reset(seed=0, options={"scenario": INITIAL_SWING_SCENARIO.to_dict()})
        late = []
        while True:
            obs, _, term, trunc, info = env.step(pol.predict(obs)[0])
            if info["t"] > 5.0:
                late.append(max(abs(info["sway_in_deg"]), abs(info["sway_out_deg"])))
            if term or trunc:
                break
        peaks[name] = max(late)
        env.close()
    assert peaks["dpf"] < 0.5 < 5.0 < peaks["zero"]


def test_policies_accept_batches():
    env = gym.make("crane_rl/TowerCrane-v0")
    obs, _ = env.reset(seed=0)
    for name in ("zero", "dpf"):
        actions, _ = make_policy(name, env).predict(np.stack([obs, obs]))
        assert actions.shape == (2, 2) and np.all(np.abs(actions) <= 1)
    with pytest.raises(ValueError, match="unknown policy"):
        make_policy("pid", env)
    env.close()


def test_physics_blow_up_terminates_with_flag(monkeypatch):
    env = gym.make("crane_rl/TowerCrane-v0")
    env.reset(seed=0)
    scene = env.unwrapped.scene
    original = scene._measure

    def broken():
        state, relative_velocity = original()
        state.diverged = True
        return state, relative_velocity

    monkeypatch.setattr(scene, "_measure", broken)
    _, reward, terminated, truncated, info = env.step(np.zeros(2))
    assert terminated and not truncated and info["diverged"] and np.isfinite(reward)
    env.close()


def test_dpf_through_env_matches_the_controller_on_the_scene():
    """ShipCraneResonance-v0 with the DPF policy = the DPF law driving the bare scene (first 60 s)."""
    env = gym.make("crane_rl/ShipCraneResonance-v0")
    policy = make_policy("dpf", env)
    obs, _ = env.reset(seed=0)
    env_sway = []
    for _ in range(1200):
        obs, _, _, _, info = env.step(policy.predict(obs)[0])
        env_sway.append((info["sway_in_deg"], info["sway_out_deg"]))
    base = env.unwrapped
    gains, tracking = load_dpf_settings("ship_crane")
    controller = DPFController(ShipCraneDPF(gains, base.config, tracking, strict_reach=False))
    scene = ShipCraneScene(base.config)
    state = scene.reset(RESONANCE_SCENARIO.motion(), np.radians(45.0), 0.0)
    controller.reset(state)
    operator = RESONANCE_SCENARIO.operator()
    scene_sway = []
    for _ in range(1200):
        command = controller(state, operator(state.t), state.platform_rate, state.platform_accel, push=False)
        state = scene.step(command)
        controller.observe(state)
        scene_sway.append(np.degrees([state.sway_in, state.sway_out]))
    env.close()
    scene.close()
    env_sway, scene_sway = np.array(env_sway), np.array(scene_sway)
    assert np.abs(env_sway).max() < 0.5  # DPF holds the worst case (uncontrolled: > 15 deg by 60 s)
    # float32 observations are the only difference
    assert np.abs(env_sway - scene_sway).max() < 0.01


@pytest.mark.parametrize("env_id", crane_rl.ENV_IDS)
def test_env_exposes_its_crane_spec(env_id):
    """``env.unwrapped.crane`` is the registered crane's spec, built with the env's own config."""
    env = gym.make(env_id)
    base = env.unwrapped
    crane = base.crane
    assert isinstance(crane, CraneSpec) and env_id in crane.env_ids
    assert (
        crane
        == crane_spec_for_env_id(env_id).with_config(base.config)
        == crane_spec(crane.name).with_config(base.config)
    )
    assert crane.config is base.config and isinstance(base.scene, crane.scene_cls)
    limits = base.scene.drives.limits
    for field in ("rate_max", "accel_max", "position_min", "position_max"):
        assert np.array_equal(getattr(crane.drive_limits, field), getattr(limits, field))
    assert crane.on_ship == ("ship_pose" in base.obs_index)
    env.close()


def test_crane_specs_name_existing_suites_gains_and_ids():
    suites = set(available_suites())
    for name, spec in CRANES.items():
        assert spec.name == name and set(spec.env_ids) <= set(crane_rl.ENV_IDS)
        for version, specs in ((0, SUITE_SPECS), (1, SUITE_SPECS_V1)):
            for split in ("train", "val", "test", "ood", "quick", "robust"):
                suite = getattr(spec.suites_for(version), split)
                if suite is None:  # v0 has no robust suite
                    continue
                assert suite in suites
                if split != "train":
                    assert specs[suite][:2] == (name, split)
                assert load_suite(suite).env_id == spec.env_id_for(version)
        load_dpf_settings(spec.dpf_gains)
    tower_train = load_suite(CRANES["tower"].suites_for(1).train)
    assert tuple(tower_train.sampler["params"]["trolley_range"]) == CRANES["tower"].trolley_range
    with pytest.raises(ValueError, match="cranes are"):
        crane_spec("gantry")
    with pytest.raises(ValueError, match="ids are"):
        crane_spec_for_env_id("crane_rl/Gantry-v0")


@pytest.mark.parametrize("env_id", ["crane_rl/TowerCrane-v0", "crane_rl/ShipCrane-v0"])
def test_dpf_policy_reads_the_crane_from_the_spec(env_id):
    """DPF's law, gains and drive limits come from ``env.unwrapped.crane``, with the env's config."""
    env = gym.make(env_id, scene={"damping": 0.005})
    crane = env.unwrapped.crane
    policy = DPFPolicy(env)
    assert isinstance(policy.law, crane.dpf_law) and policy.law.config is crane.config
    assert policy.law.config.damping == 0.005
    # v0: the gain set without its measurement filter (the v1-only part, tests/test_dpf_filter.py)
    assert policy.gains == dataclasses.replace(load_dpf_settings(crane.dpf_gains)[0], filter_half_width_s=0.0)
    assert np.array_equal(policy.rate_max, crane.drive_limits.rate_max)
    obs, _ = env.reset(seed=3)
    for _ in range(5):
        obs, *_ = env.step(policy.predict(obs)[0])
    env.close()


def test_env_signature_shows_its_defaults():
    """Every option is an explicit keyword with its default in the signature; unknown ones are refused."""
    ship = inspect.signature(ShipCraneEnv).parameters
    tower = inspect.signature(TowerCraneEnv).parameters
    assert ship["episode_s"].default == 120.0 and ship["history_s"].default == 5.0
    assert tower["episode_s"].default == 20.0 and tower["reward"].default is TOWER_REWARD
    with pytest.raises(ValueError, match=r"episode_seconds.*valid options are \[.*'episode_s'"):
        TowerCraneEnv(episode_seconds=3.0)


def test_control_modules_import_without_pybullet(tmp_path):
    """The control law and controllers need no PyBullet: they read geometry from the crane configs."""
    code = (
        "import sys; sys.modules['pybullet'] = None; sys.modules['pybullet_utils'] = None\n"
        "import crane_rl.control.law, crane_rl.control.controller, crane_rl.control.gains\n"
        "import crane_rl.control.delay_line, crane_rl.physics.crane_config\n"
        "from crane_rl.control.law import ShipCraneDPF, TowerCraneDPF\n"
        "from crane_rl.control.gains import load_dpf_gains\n"
        "ShipCraneDPF(load_dpf_gains('ship_crane')); TowerCraneDPF(load_dpf_gains('tower_crane'))\n"
        "assert sys.modules['pybullet'] is None\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True, cwd=tmp_path)

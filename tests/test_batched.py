"""The batched NumPy backend (crane_rl.envs.batched) against SyncVectorEnv of the PyBullet envs.

Same seeds or pinned scenarios, same action sequences: the sway (info) per step and every
observation field agree (measured: about 1e-12 deg; the bound is the issue's 0.001 deg, 0.1 deg for
the chaotic chapter-4 worst case).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import PPO  # noqa: TID253 - the SB3 adapter's test
from stable_baselines3.common.vec_env import VecNormalize  # noqa: TID253

import crane_rl  # noqa: F401  (registers the ids)
from crane_rl.baselines import TrainConfig, make_policy
from crane_rl.baselines.batched_vec_env import BatchedVecEnv, make_batched_vec_env  # noqa: TID253 - its test
from crane_rl.baselines.policies import DPFPolicy
from crane_rl.control.batched_law import batched_track
from crane_rl.envs.base import offset_tracker

#: a slewing ship scenario with every measurement error on (MRU noise and bias, sensor noise, cable length)
SHIP_MEASUREMENT_ERRORS = {
    "task": "slew",
    "task_amplitude_deg": 60.0,
    "mru_noise": 1.0,
    "mru_bias": 1.0,
    "sensor_noise_deg": 0.1,
    "cable_length_error": 0.02,
}


def _pair(env_id: str, n: int, **kwargs):
    batched = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)
    sync = gym.make_vec(env_id, num_envs=n, vectorization_mode="sync", **kwargs)
    return batched, sync


def _compare(env_id: str, n: int, steps: int, actions, tolerance_deg: float, options=None, **kwargs) -> float:
    batched, sync = _pair(env_id, n, **kwargs)
    ob, ib = batched.reset(seed=11, options=options)
    os_, is_ = sync.reset(seed=11, options=options)
    assert list(ib["scenario_id"]) == list(is_["scenario_id"])
    np.testing.assert_array_equal(ob, os_)
    worst = 0.0
    for k in range(steps):
        a = actions(k, os_, sync)
        ob, rb, tb, trb, ib = batched.step(a)
        os_, rs, ts, trs, is_ = sync.step(a)
        for key in ("sway_in_deg", "sway_out_deg"):
            worst = max(worst, float(np.nanmax(np.abs(ib[key] - is_[key]))))
        np.testing.assert_array_equal(tb, ts)
        np.testing.assert_array_equal(trb, trs)
        np.testing.assert_allclose(rb, rs, rtol=1e-6, atol=1e-9)
        index = batched.obs_index
        for name, part in index.items():
            atol = np.radians(tolerance_deg) * (20.0 if "rate" in name else 1.0) + 1e-6
            np.testing.assert_allclose(ob[:, part], os_[:, part], atol=atol, rtol=1e-5, err_msg=f"{name} at step {k}")
    assert worst < tolerance_deg
    batched.close()
    sync.close()
    return worst


def _random(seed: int):
    rng = np.random.default_rng(seed)
    return lambda k, obs, env: rng.uniform(-1.0, 1.0, (obs.shape[0], 2))


def _zero(k, obs, env):
    return np.zeros((obs.shape[0], 2))


def test_tower_full_episodes_with_a_gust_match_pybullet():
    """Full 20 s tower episodes (rotation + trolley with a gust), zero and random actions, through autoreset."""
    gusty = {
        "task": "rotate_trolley",
        "gust_force": 3.0,
        "gust_start_s": 4.0,
        "gust_duration_s": 2.0,
        "sway_in0_deg": 5.0,
        "sensor_noise_deg": 0.1,
        "latency_steps": 1,
        "drive_lag_s": 0.03,
    }
    _compare("crane_rl/TowerCrane-v1", 2, 420, _zero, 1e-3, options={"scenario": gusty})
    _compare("crane_rl/TowerCrane-v1", 3, 420, _random(0), 1e-3)


def test_ship_30_s_of_irregular_sea_match_pybullet():
    """30 s of sampled irregular seas (slewing / luffing tasks among them), random actions and DPF."""
    _compare("crane_rl/ShipCrane-v1", 3, 600, _random(1), 1e-3)
    policy = None

    def dpf(k, obs, env):
        nonlocal policy
        policy = policy or DPFPolicy(env.envs[0])
        return policy.predict(obs)[0]

    robust = {**SHIP_MEASUREMENT_ERRORS, "damping_scale": 1.5, "duration_s": 30.0}
    _compare("crane_rl/ShipCrane-v1", 2, 600, dpf, 1e-3, options={"scenario": robust})


@pytest.mark.parametrize("env_id, steps", [("crane_rl/TowerCrane-v1", 420), ("crane_rl/ShipCrane-v1", 600)])
def test_target_offset_mode_matches_pybullet(env_id, steps):
    """The target_offset action mode (the suspension point tracked to operator target + offset by
    DPF's tracking half): a held zero offset (through autoreset on the tower) and random offsets
    (measured: about 1e-13 deg on the tower, 3e-8 on the ship, whose inverse kinematics iterate)."""
    _compare(env_id, 2, steps, _zero, 1e-3, action_mode="target_offset")
    _compare(env_id, 3, steps, _random(1), 1e-3, action_mode="target_offset")


@pytest.mark.parametrize("env_id, steps", [("crane_rl/TowerCrane-v1", 420), ("crane_rl/ShipCrane-v1", 300)])
def test_target_offset_ff_mode_matches_pybullet(env_id, steps):
    """The action's rate fed forward per sub-env, from each episode's first step (through the
    tower's autoreset): random offsets, whose step-to-step changes the drive limits clip."""
    _compare(env_id, 3, steps, _random(5), 1e-3, action_mode="target_offset_ff")


def test_target_offset_mode_under_measurement_errors_matches_pybullet():
    """The ship's target_offset tracker on measured values: MRU noise and bias and a cable-length
    error flow into its inverse kinematics in both backends alike (10 s of random offsets)."""
    robust = {**SHIP_MEASUREMENT_ERRORS, "duration_s": 10.0}
    _compare(
        "crane_rl/ShipCrane-v1", 2, 200, _random(4), 1e-3, options={"scenario": robust}, action_mode="target_offset"
    )


def test_smooth_cost_matches_pybullet():
    """The reward's smoothness term (off by default) charges each sub-env's own action change, from
    zero after every reset (through the tower's 1 s autoresets)."""
    _compare("crane_rl/TowerCrane-v1", 3, 45, _random(2), 1e-3, reward={"w_smooth": 2.0}, episode_s=1.0)


def test_log_sway_cost_and_a_reward_mapping_match_pybullet():
    """The log sway cost, and a mapping that keeps the tower's own tracking scale, in both backends."""
    reward = {"sway_shape": "log", "sway_ref_deg": 1.0, "w_smooth": 0.5}
    _compare("crane_rl/TowerCrane-v1", 3, 45, _random(3), 1e-3, reward=reward, episode_s=1.0)


@pytest.mark.slow
def test_resonance_60_s_matches_pybullet():
    """60 s of the chaotic chapter-4 worst case."""
    _compare("crane_rl/ShipCraneResonance-v1", 1, 1200, _zero, 0.1)


def test_one_scenario_per_sub_env_and_bad_input():
    env = gym.make_vec("crane_rl/TowerCrane-v1", num_envs=2, vectorization_mode="vector_entry_point")
    _, info = env.reset(seed=0, options={"scenario": [{"scenario_id": "a"}, {"scenario_id": "b"}]})
    assert list(info["scenario_id"]) == ["a", "b"]
    with pytest.raises(ValueError, match="valid"):
        env.reset(options={"scenario": {"bogus": 1}})
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(options={"bogus": 1})
    env.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(2))
    with pytest.raises(ValueError, match="sub-env 1"):
        env.step(np.array([[0.0, 0.0], [np.nan, 0.0]]))
    with pytest.raises(ValueError, match="action_mode must be one of"):
        gym.make_vec("crane_rl/TowerCrane-v1", num_envs=2, vectorization_mode="vector_entry_point", action_mode="bogus")
    with pytest.raises(NotImplementedError, match="render"):
        gym.make_vec(
            "crane_rl/TowerCrane-v1", num_envs=2, vectorization_mode="vector_entry_point", render_mode="rgb_array"
        )


def test_a_blow_up_terminates_that_sub_env_only():
    env = gym.make_vec("crane_rl/TowerCrane-v1", num_envs=3, vectorization_mode="vector_entry_point")
    env.reset(seed=0)
    env.unwrapped.pendulum.qd[1] = np.nan
    _, _, terminated, truncated, info = env.step(np.zeros((3, 2)))
    assert terminated.tolist() == [False, True, False] and info["diverged"].tolist() == [False, True, False]
    assert np.isfinite(info["sway_in_deg"][[0, 2]]).all()


def test_sb3_adapter_trains_ppo_under_vecnormalize():
    batched = gym.make_vec("crane_rl/TowerCrane-v1", num_envs=8, vectorization_mode="vector_entry_point", episode_s=2.0)
    venv = VecNormalize(BatchedVecEnv(batched))
    venv.seed(0)
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.learn(256)
    obs = venv.reset()
    _, _, dones, infos = venv.step(np.zeros((8, 2)))
    for _ in range(40):
        _, _, dones, infos = venv.step(np.zeros((8, 2)))
        if dones.any():
            break
    i = int(np.flatnonzero(dones)[0])
    assert infos[i]["TimeLimit.truncated"] and infos[i]["terminal_observation"].shape == obs.shape[1:]


@pytest.mark.parametrize(
    ("env_id", "tolerance"),
    [("crane_rl/TowerCrane-v1", 1e-12), ("crane_rl/ShipCrane-v1", 1e-8), ("crane_rl/TowerCrane-v0", 1e-12)],
)
def test_dpf_and_zero_act_on_the_whole_batch_as_row_by_row(env_id, tolerance):
    """One call of the batched law equals the scalar law per row. The ship law's own rounding floor is
    ~5e-9 of a full action: its central-difference Jacobians and ship-rate term (eps = 1e-6) divide
    the boom tip's rounding (~5e-15 m) by 2e-6, and numpy's batched products round differently."""
    env = gym.make_vec(env_id, num_envs=8, vectorization_mode="sync")
    obs, _ = env.reset(seed=3)
    names = ("zero", "dpf", "dpf-unfiltered") + (("dpf-tuned",) if env_id.endswith("v0") else ())
    policies = [make_policy(name, env.envs[0]) for name in names]
    for _ in range(60):
        for policy in policies:
            rows = np.asarray(obs, dtype=np.float64)
            np.testing.assert_allclose(
                policy._act_batch(rows), np.stack([policy._act(o) for o in rows]), atol=tolerance, rtol=0
            )
        obs, *_ = env.step(policies[1].predict(obs)[0])


def test_batched_residual_env_applies_base_plus_scaled_residual():
    """The residual adapter steps clip(dpf(raw obs) + 0.5 a), as the per-env residual wrapper does."""
    residual = make_batched_vec_env("crane_rl/TowerCrane-v1", {"episode_s": 1.0}, {"base": "dpf", "scale": 0.5}, 3)
    plain = make_batched_vec_env("crane_rl/TowerCrane-v1", {"episode_s": 1.0}, None, 3)
    dpf = make_policy("dpf", plain.env)
    residual.seed(2), plain.seed(2)
    obs_r, obs_p = residual.reset(), plain.reset()
    rng = np.random.default_rng(0)
    for _ in range(30):  # past the 20-step episodes: the base acts on the reset observation
        a = rng.uniform(-1, 1, size=(3, 2))
        applied = np.clip(dpf.predict(obs_p)[0].astype(np.float64) + 0.5 * a, -1.0, 1.0)
        obs_r, rew_r, done_r, _ = residual.step(a)
        obs_p, rew_p, done_p, _ = plain.step(applied)
        np.testing.assert_array_equal(obs_r, obs_p)
        np.testing.assert_array_equal(rew_r, rew_p)
        assert done_r.tolist() == done_p.tolist()


def test_batched_training_env_refuses_what_it_does_not_support():
    with pytest.raises(NotImplementedError, match="no batched backend"):
        make_batched_vec_env("crane_rl/TowerCrane-v0", {}, None, 2)
    venv = make_batched_vec_env("crane_rl/ShipCrane-v1", {"episode_s": 1.0}, None, 2)
    venv.seed(4)
    first = venv.reset()
    venv.seed(4)
    np.testing.assert_array_equal(venv.reset(), first)
    for _ in range(20):
        _, _, dones, infos = venv.step(np.zeros((2, 2)))
    assert dones.all() and all(info["episode"]["l"] == 20 for info in infos)


def test_staggered_resets_cut_each_first_episode_once_and_leave_the_rest_alone():
    """With ``stagger_resets`` every sub-env's first episode ends at its own drawn step, as a truncation
    (bootstrapped, no ``episode`` record); from then on episodes run their full length and are logged;
    the same seed draws the same cuts; and the steps agree with an unstaggered env until a row is cut."""
    n, steps = 16, 20  # episode_s 1.0 at 20 Hz
    staggered = make_batched_vec_env("crane_rl/TowerCrane-v1", {"episode_s": 1.0}, None, n, stagger_resets=True)
    plain = make_batched_vec_env("crane_rl/TowerCrane-v1", {"episode_s": 1.0}, None, n)
    staggered.seed(5), plain.seed(5)
    np.testing.assert_array_equal(staggered.reset(), plain.reset())
    first_end = np.zeros(n, dtype=int)
    for k in range(1, 3 * steps + 1):
        obs, rewards, dones, infos = staggered.step(np.zeros((n, 2)))
        obs_p, rewards_p, _, _ = plain.step(np.zeros((n, 2)))
        uncut = first_end == 0
        np.testing.assert_array_equal(rewards[uncut & ~dones], rewards_p[uncut & ~dones])
        for i in np.flatnonzero(dones):
            assert infos[i]["TimeLimit.truncated"] and infos[i]["terminal_observation"].shape == obs.shape[1:]
            if first_end[i] == 0:
                first_end[i] = k
                assert ("episode" in infos[i]) == (k == steps)  # a cut first episode is not logged
            else:
                assert (k - first_end[i]) % steps == 0 and infos[i]["episode"]["l"] == steps
    assert (first_end >= 1).all() and (first_end <= steps).all()
    assert len(set(first_end.tolist())) > 4  # the rows no longer end together
    again = make_batched_vec_env("crane_rl/TowerCrane-v1", {"episode_s": 1.0}, None, n, stagger_resets=True)
    again.seed(5), again.reset()
    ends = np.zeros(n, dtype=int)
    for k in range(1, steps + 1):
        dones = again.step(np.zeros((n, 2)))[2]
        ends[dones & (ends == 0)] = k
    np.testing.assert_array_equal(ends, first_end)


def test_stagger_resets_is_refused_off_the_batched_backend():
    with pytest.raises(ValueError, match="stagger_resets"):
        TrainConfig(algo="ppo", env_id="crane_rl/TowerCrane-v1", seed=0, stagger_resets=True)
    with pytest.raises(ValueError, match="stagger_resets must be true or false"):
        TrainConfig(algo="ppo", env_id="crane_rl/TowerCrane-v1", seed=0, vec_env="batched", stagger_resets=1)
    assert TrainConfig(algo="ppo", env_id="crane_rl/TowerCrane-v1", seed=0, vec_env="batched", stagger_resets=True)


def test_batched_track_refuses_a_bad_offset_by_row():
    env = gym.make_vec("crane_rl/TowerCrane-v1", num_envs=3, vectorization_mode="vector_entry_point")
    env.reset(seed=0)
    f = env.unwrapped._fields
    fields = {k: f[k] for k in ("operator_position", "operator_rate", "drive_position", "drive_rate")}
    fields["cable_length"] = f["cable_length"][:, 0]
    law, offset = env.unwrapped.tracker, np.zeros((3, 2))
    assert law is None  # the rate mode has no tracker; build the target_offset mode's
    law = offset_tracker(env.unwrapped.crane, env.unwrapped.config)
    with pytest.raises(ValueError, match="row 2 contains NaN"):
        batched_track(law, fields, offset, np.array([[0.0, 0.0], [0.0, 0.0], [np.nan, 0.0]]))
    with pytest.raises(ValueError, match=r"shape \(N, 2\)"):
        batched_track(law, fields, np.zeros((3, 3)), np.zeros((3, 3)))

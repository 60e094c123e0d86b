"""Action repeat (``crane-rl train --action-repeat K``): training's held actions and evaluation's held
decisions are the same policy, runs count env steps, and a saved model holds its decisions wherever it is
loaded (batched validation, weights-only folder, PyBullet evaluation)."""

from __future__ import annotations

import json
from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest
import yaml

import crane_rl  # noqa: F401  (registers the envs)
from crane_rl.baselines import TrainConfig, load_trained, train
from crane_rl.baselines.action_repeat import HeldAction, hold_decisions
from crane_rl.baselines.batched_vec_env import make_batched_vec_env  # noqa: TID253 - its test
from crane_rl.baselines.residual import compose_residual
from crane_rl.baselines.runfiles import checkpoints
from crane_rl.baselines.safe_model import WeightsFormatError, export_weights, load_weights
from crane_rl.baselines.score_log import read_scores, read_selection
from crane_rl.baselines.suite_score import SuiteScorer
from crane_rl.baselines.training_envs import make_env, make_vec_env
from crane_rl.evaluation.evaluate import run_episode
from crane_rl.scoring import metrics_v1

TOWER = "crane_rl/TowerCrane-v1"
SHORT = {"action_mode": "target_offset", "episode_s": 3.0}


class _Linear:
    """A deterministic policy of the observation (SB3's ``predict``, batched or not)."""

    def __init__(self, obs_dim: int, act_dim: int):
        self.weights = np.random.default_rng(0).normal(scale=0.5, size=(act_dim, obs_dim))

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        return np.tanh(np.asarray(obs) @ self.weights.T), None


class _Counter:
    """Its n-th call returns n (one action per row)."""

    calls = 0

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        self.calls += 1
        return np.full((np.asarray(obs).shape[0], 1), float(self.calls)), None


def test_a_held_decision_is_renewed_every_k_steps_and_at_each_episode_start():
    held = HeldAction(_Counter(), repeat=3)
    obs, state, seen = np.zeros((2, 4)), None, []
    starts = [[True, True], [False, False], [False, False], [False, False], [False, True], [False, False]]
    for start in starts:
        action, state = held.predict(obs, state=state, episode_start=np.array(start))
        seen.append(action[:, 0].tolist())
    # row 0: decisions at steps 0 and 3; row 1: at 0, 3 and its new episode at step 4
    assert seen == [[1, 1], [1, 1], [1, 1], [4, 4], [4, 5], [4, 5]]
    one = _Counter()
    assert hold_decisions(one, 1) is one
    for bad in (0, -2, 2.0, True, "4"):
        with pytest.raises(ValueError, match="action_repeat must be an integer >= 1"):
            HeldAction(_Counter(), repeat=bad)


def _trained_episode(env, policy):
    """Observations at the decisions and the summed rewards of one training-side episode."""
    obs, _ = env.reset(seed=3)
    observed, rewards, done = [obs], [], False
    while not done:
        obs, reward, terminated, truncated, _ = env.step(policy.predict(obs)[0])
        observed.append(obs)
        rewards.append(reward)
        done = terminated or truncated
    return np.array(observed), np.array(rewards)


def _evaluated_episode(env, policy, repeat):
    """The same, from an evaluation-side episode of ``policy`` (stateful, SB3's ``predict``), at every
    K-th step (and the last), with its rewards summed per decision."""
    obs, _ = env.reset(seed=3)
    observed, rewards, state, start, done = [obs], [], None, True, False
    while not done:
        action, state = policy.predict(obs, state=state, episode_start=np.array([start]))
        start = False
        obs, reward, terminated, truncated, _ = env.step(action)
        observed.append(obs)
        rewards.append(reward)
        done = terminated or truncated
    at_decisions = observed[::repeat] + ([observed[-1]] if (len(observed) - 1) % repeat else [])
    summed = [sum(rewards[i : i + repeat]) for i in range(0, len(rewards), repeat)]
    return np.array(at_decisions), np.array(summed)


@pytest.mark.parametrize(
    ("repeat", "residual"),
    [(1, None), (4, None), (4, {"base": "dpf", "scale": 0.5}), (3, {"base": "dpf", "scale": 0.5, "filter_s": 0.2})],
)
def test_training_with_action_repeat_and_evaluating_held_decisions_run_the_same_episode(repeat, residual):
    """The training env (``make_env``: the residual's base acts at every env step, the learned part is
    held) and the evaluation policy (``HeldAction`` inside ``compose_residual``) see the same episode."""
    kwargs = {"episode_s": 3.0} if residual else SHORT
    trained = make_env(TOWER, kwargs, residual, action_repeat=repeat)
    evaluated = gym.make(TOWER, **kwargs)
    learned = _Linear(evaluated.observation_space.shape[0], evaluated.action_space.shape[0])
    held = HeldAction(learned, repeat)
    policy = compose_residual(residual, held, evaluated) if residual else held
    decisions, returns = _trained_episode(trained, learned)
    observed, summed = _evaluated_episode(evaluated, policy, repeat)
    assert len(decisions) == len(observed) > 5
    np.testing.assert_allclose(decisions, observed, rtol=0, atol=1e-6)
    np.testing.assert_allclose(returns, summed, rtol=1e-9, atol=1e-9)


def test_action_repeat_refuses_what_it_is_not_wired_for():
    base = {"algo": "sac", "env_id": TOWER, "seed": 0}
    assert TrainConfig(**base, action_repeat=8).action_repeat == 8
    for bad in (0, 2.5, True):
        with pytest.raises(ValueError, match="TrainConfig.action_repeat must be an integer >= 1"):
            TrainConfig(**base, action_repeat=bad)
    with pytest.raises(ValueError, match="correlated exploration noise"):
        TrainConfig(algo="ppo", env_id=TOWER, seed=0, action_repeat=2, noise_correlation_s=0.5)
    with pytest.raises(ValueError, match="'v1-score'"):
        TrainConfig(**base, action_repeat=2, selection="return")
    with pytest.raises(ValueError, match="validations hold"):
        make_env(TOWER, SHORT, scenarios=[{"seed": 0}], action_repeat=2)


@pytest.mark.parametrize("residual", [None, {"base": "dpf", "scale": 0.5, "filter_s": 0.2}])
def test_the_batched_training_env_holds_actions_as_the_pybullet_one(residual):
    """Two sub-envs, 1 s episodes (20 env steps) at K = 3 (the last decision of each is 2 steps long), for
    two episodes: the batched adapter's decisions see the observations, summed rewards, ends and episode
    records of ``make_env``'s ``ActionRepeat`` on PyBullet (to the backends' agreement)."""
    kwargs = {"episode_s": 1.0}
    batched = make_batched_vec_env(TOWER, kwargs, residual, 2, action_repeat=3)
    pybullet = make_vec_env(TOWER, kwargs, residual, 2, "dummy", 3)
    batched.seed(7), pybullet.seed(7)
    obs_b, obs_p = batched.reset(), pybullet.reset()
    policy = _Linear(obs_p.shape[1], 2)
    ends = 0
    for _ in range(14):
        np.testing.assert_allclose(obs_b, obs_p, rtol=1e-5, atol=1e-5)
        action = policy.predict(obs_p)[0]
        obs_b, rew_b, done_b, info_b = batched.step(action)
        obs_p, rew_p, done_p, info_p = pybullet.step(action)
        np.testing.assert_allclose(rew_b, rew_p, rtol=1e-6, atol=1e-9)
        assert done_b.tolist() == done_p.tolist()
        for i in np.flatnonzero(done_b):
            ends += 1
            assert info_b[i]["episode"]["l"] == info_p[i]["episode"]["l"] == 20  # env steps, not decisions
            np.testing.assert_allclose(info_b[i]["episode"]["r"], info_p[i]["episode"]["r"], rtol=1e-6)
            np.testing.assert_allclose(
                info_b[i]["terminal_observation"], info_p[i]["terminal_observation"], rtol=1e-5, atol=1e-5
            )
    assert ends == 4


def test_a_sub_env_that_ends_mid_hold_stops_there_and_starts_its_next_episode_with_a_decision():
    """Staggered first episodes end at drawn env steps, most of them inside a hold: at K = 4 each decision's
    reward is the sum of the env steps the K = 1 env (the same draws) gives that sub-env up to its cut,
    and the sub-env's next decision begins at the start of a fresh episode."""
    n, kwargs = 12, {"episode_s": 1.0}
    held = make_batched_vec_env(TOWER, kwargs, None, n, stagger_resets=True, action_repeat=4)
    single = make_batched_vec_env(TOWER, kwargs, None, n, stagger_resets=True)
    held.seed(5), single.seed(5)
    held.reset(), single.reset()
    cut_at = held._cut_at.copy()
    np.testing.assert_array_equal(cut_at, single._cut_at)  # the same draws
    per_step = np.stack([single.step(np.zeros((n, 2)))[1] for _ in range(20)])  # (step, sub-env)
    mid_hold = 0
    for decision in range(5):
        _, rewards, dones, infos = held.step(np.zeros((n, 2)))
        for i in range(n):
            first, last = 4 * decision, min(4 * decision + 4, cut_at[i])
            if first < cut_at[i]:
                np.testing.assert_allclose(rewards[i], per_step[first:last, i].sum(), rtol=1e-6)
            assert dones[i] == (first < cut_at[i] <= first + 4)
        for i in np.flatnonzero(dones):
            assert infos[i]["TimeLimit.truncated"] and held.env.t[i] == 0.0  # a fresh episode, not yet stepped
            mid_hold += int(cut_at[i] % 4 != 0)
    assert mid_hold >= 3


PPO_PARAMS = {"n_steps": 32, "batch_size": 32, "n_epochs": 1, "policy_kwargs": "dict(net_arch=[16, 16])"}


def test_a_held_run_counts_env_steps_resumes_exports_and_evaluates_as_it_validated(tmp_path):
    """PPO at K = 4: the curve, the selection, provenance and the export count env steps (SB3's own
    checkpoint names count decisions); a resume with another K is refused; the exported folder records K,
    and its policy scores what the run's validation selected it at, on the batched backend and, per
    episode, on PyBullet."""
    run_dir = tmp_path / "held"
    config = TrainConfig(
        algo="ppo",
        env_id=TOWER,
        seed=0,
        action_repeat=4,
        timesteps=512,
        n_envs=1,
        vec_env="dummy",
        eval_freq=256,
        checkpoint_freq=256,
        eval_episodes=2,
        run_dir=run_dir,
        params=PPO_PARAMS,
        env_kwargs=SHORT,
        verbose=0,
    )
    train(config)
    assert [r.env_steps for r in read_scores(run_dir / "scores.csv")] == [0, 256, 512]
    assert sorted(steps for steps, _ in checkpoints(run_dir)) == [64, 128]  # decisions
    record = yaml.safe_load((run_dir / "config.yaml").read_text())
    assert record["action_repeat"] == 4 and record["resolved"]["n_timesteps"] == 512
    prov = json.loads((run_dir / "provenance.json").read_text())
    assert prov["training"][-1]["to_timesteps"] == 512
    with pytest.raises(ValueError, match="action_repeat 1 differs"):
        train(replace(config, resume=True, action_repeat=1, timesteps=768))
    train(replace(config, resume=True, timesteps=768))
    assert [r.env_steps for r in read_scores(run_dir / "scores.csv")] == [0, 256, 512, 768]

    selection = read_selection(run_dir / "best")
    assert selection["action_repeat"] == 4 and selection["num_timesteps"] in (256, 512, 768)
    weights = export_weights(run_dir / "best", tmp_path / "weights")
    manifest = json.loads((weights / "model.json").read_text())
    assert manifest["action_repeat"] == 4
    assert manifest["source"]["num_timesteps"] == selection["num_timesteps"]
    assert isinstance(load_trained(run_dir, gym.make(TOWER, **SHORT)), HeldAction)

    scorer = SuiteScorer("tower_v1_val", n_episodes=2, env_kwargs=SHORT)
    batched = scorer.make_env()
    result = scorer.score(load_weights(weights), batched)
    assert result.iqm_score == pytest.approx(selection["iqm_score"], abs=1e-12)
    env = gym.make(TOWER, **SHORT)
    policy = load_weights(weights, env)
    assert isinstance(policy, HeldAction)
    suite = scorer.suite
    for want, scenario, seed in zip(result.episodes, suite.scenarios[:2], suite.seeds[:2]):
        got = run_episode(env, policy, scenario, seed, metrics=metrics_v1)
        for key in ("rms_sway_deg", "tracking_rms_m", "sign_changes_per_s", metrics_v1.SCORE_METRIC):
            np.testing.assert_allclose(got[key], want[key], rtol=1e-6, atol=1e-9, err_msg=key)

    for bad in (0, 2.0, "4", True):
        (weights / "model.json").write_text(json.dumps({**manifest, "action_repeat": bad}))
        with pytest.raises(WeightsFormatError, match="action_repeat must be an integer >= 1"):
            load_weights(weights, env)
    del manifest["action_repeat"]  # a folder written without the key: one decision per step
    (weights / "model.json").write_text(json.dumps(manifest))
    assert not isinstance(load_weights(weights, env), HeldAction)

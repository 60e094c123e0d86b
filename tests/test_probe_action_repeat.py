"""tools/probe_action_repeat.py: training's action repeat and evaluation's held action are the same policy."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import yaml

import crane_rl  # noqa: F401  (registers the envs)
import crane_rl.baselines.training_envs as training_envs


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


def test_a_held_action_is_renewed_every_k_steps_and_at_each_episode_start(load_tool):
    held = load_tool("probe_action_repeat").HeldAction(_Counter(), repeat=3)
    obs, state, seen = np.zeros((2, 4)), None, []
    starts = [[True, True], [False, False], [False, False], [False, False], [False, True], [False, False]]
    for start in starts:
        action, state = held.predict(obs, state=state, episode_start=np.array(start))
        seen.append(action[:, 0].tolist())
    # row 0: decisions at steps 0 and 3; row 1: at 0, 3 and its new episode at step 4
    assert seen == [[1, 1], [1, 1], [1, 1], [4, 4], [4, 5], [4, 5]]
    with pytest.raises(ValueError, match="action repeat must be >= 1"):
        load_tool("probe_action_repeat").HeldAction(_Counter(), repeat=0)


@pytest.mark.parametrize("repeat", [1, 4])
def test_training_with_action_repeat_and_evaluating_with_held_actions_run_the_same_episode(load_tool, repeat):
    tool = load_tool("probe_action_repeat")
    kwargs = {"action_mode": "target_offset", "episode_s": 3.0}
    trained = tool.ActionRepeat(gym.make("crane_rl/TowerCrane-v1", **kwargs), repeat)
    evaluated = gym.make("crane_rl/TowerCrane-v1", **kwargs)
    policy = _Linear(evaluated.observation_space.shape[0], evaluated.action_space.shape[0])
    held = tool.HeldAction(policy, repeat)

    obs, _ = trained.reset(seed=3)
    decisions, returns = [obs], []
    done = False
    while not done:
        obs, reward, terminated, truncated, _ = trained.step(policy.predict(obs)[0])
        decisions.append(obs)
        returns.append(reward)
        done = terminated or truncated

    obs, _ = evaluated.reset(seed=3)
    observed, rewards, state, start, done = [obs], [], None, True, False
    while not done:
        action, state = held.predict(obs[None], state=state, episode_start=np.array([start]))
        start = False
        obs, reward, terminated, truncated, _ = evaluated.step(action[0])
        observed.append(obs)
        rewards.append(reward)
        done = terminated or truncated
    at_decisions = observed[::repeat] + ([observed[-1]] if (len(observed) - 1) % repeat else [])
    assert len(decisions) == len(at_decisions) > 5
    np.testing.assert_array_equal(np.array(decisions), np.array(at_decisions))
    summed = [sum(rewards[i : i + repeat]) for i in range(0, len(rewards), repeat)]
    np.testing.assert_allclose(returns, summed, rtol=1e-12, atol=1e-12)


def test_the_swap_is_undone_on_the_way_out(load_tool):
    """Training in the same process after the probe (a test session) gets the plain envs back."""
    import crane_rl.baselines.callbacks as callbacks

    tool = load_tool("probe_action_repeat")
    before = training_envs.make_env, callbacks._CurrentPolicy
    with pytest.raises(RuntimeError, match="killed"), tool.held_actions(4):
        assert training_envs.make_env is not before[0] and callbacks._CurrentPolicy is not before[1]
        raise RuntimeError("killed mid-training")
    assert (training_envs.make_env, callbacks._CurrentPolicy) == before


@pytest.mark.slow
def test_the_probe_counts_env_steps_and_scores_its_selection_on_pybullet(load_tool, tmp_path, capsys):
    """A tiny run end to end: its decisions x K are the env steps it reports, and its selected model is
    scored on the PyBullet val suite with the same held decisions (to the printed 4 decimals: the batched backend is pinned to PyBullet)."""
    tool = load_tool("probe_action_repeat")
    tool.main(["4", str(tmp_path / "run"), "2000", "--eval-every", "1000"])
    decisions = tool.read_scores(tmp_path / "run" / "scores.csv")
    env_steps = tool.read_scores(tmp_path / "run" / "scores_env_steps.csv")
    assert [r.env_steps * 4 for r in decisions] == [r.env_steps for r in env_steps]
    assert env_steps[-1].env_steps >= 2000
    selected = yaml.safe_load((tmp_path / "run" / "best" / "selection.json").read_text())["iqm_score"]
    printed = capsys.readouterr().out
    assert f"selected model on PyBullet tower_v1_val: IQM {selected:.4f}" in printed

"""The offset action modes against DPF's own offset: ``target_offset`` lags a moving offset, and
``target_offset_ff`` (the action's rate fed forward) tracks it as DPF does, so DPF's offset through it
is DPF (crane_rl.envs.base; tools/probe_offset_modes.py prints the scores on any val suite)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import crane_rl  # noqa: F401
from crane_rl.baselines.policies import DPFPolicy
from crane_rl.baselines.suite_score import SuiteScorer


@pytest.mark.parametrize("suite", ["tower_v1_quick", "ship_v1_quick"])
def test_dpfs_offset_is_dpf_only_with_its_rate_fed_forward(suite):
    scores = {}
    for mode in ("target_offset", "target_offset_ff"):
        scorer = SuiteScorer(suite, env_kwargs={"action_mode": mode})
        env = scorer.make_env()
        dpf = DPFPolicy(gym.make(scorer.suite.env_id, action_mode=mode), offset_in_plain_mode=True)
        scores[mode] = scorer.score(dpf, env).iqm_score
        env.close()
    assert scores["target_offset_ff"] == pytest.approx(1.0, abs=0.02)  # DPF scores 1 by definition
    assert scores["target_offset"] < 0.8  # measured: 0.61 on tower_v1_quick, 0.35 on ship_v1_val


def test_the_feedforward_is_the_actions_change_from_the_episodes_first_step():
    """Same seed, same actions in both modes: the rate commands agree on an episode's first step
    (nothing to difference yet) and while the action is held, and differ once it changes."""
    envs = {
        mode: gym.make("crane_rl/TowerCrane-v1", action_mode=mode) for mode in ("target_offset", "target_offset_ff")
    }
    for _ in range(2):  # the second episode starts again without a previous action
        for env in envs.values():
            env.reset(seed=3)
        for k, action in enumerate([[0.5, -0.3], [0.5, -0.3], [-0.2, 0.4]]):
            plain, fed = (env.step(np.array(action))[4]["rate_command"] for env in envs.values())
            if k < 2:
                np.testing.assert_allclose(fed, plain, rtol=0, atol=1e-12)
            else:
                assert np.abs(fed - plain).max() > 1e-3
    for env in envs.values():
        env.close()


def test_dpf_refuses_the_mode_that_cannot_hold_it():
    env = gym.make("crane_rl/TowerCrane-v1", action_mode="target_offset")
    with pytest.raises(ValueError, match="target_offset_ff"):
        DPFPolicy(env)
    env.close()


@pytest.mark.parametrize("env_id", ["crane_rl/TowerCrane-v1", "crane_rl/ShipCrane-v1"])
def test_the_ff_mode_observes_the_action_it_differences(env_id):
    """Its drive command depends on the last action, so the observation carries it (zero before an
    episode's first step, also after a reset that follows actions); the other modes' layouts are unchanged."""
    plain = gym.make(env_id, action_mode="target_offset")
    env = gym.make(env_id, action_mode="target_offset_ff")
    index = env.unwrapped.obs_index
    assert "previous_offset" not in plain.unwrapped.obs_index
    assert plain.observation_space.shape[0] + 2 == env.observation_space.shape[0]
    assert index["previous_offset"].stop == index["sway_in_history"].start  # the history stays last
    for _ in range(2):
        obs, _ = env.reset(seed=1)
        np.testing.assert_array_equal(obs[index["previous_offset"]], 0.0)
        for action in ([0.25, -0.5], [0.5, 0.125]):
            obs, *_ = env.step(np.array(action, dtype=np.float32))
            np.testing.assert_array_equal(obs[index["previous_offset"]], action)
    env.close()
    plain.close()

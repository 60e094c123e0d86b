"""The residual's low-pass: one filter, the same in training (per env and batched) and in evaluation."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

import crane_rl  # noqa: E402,F401  (registers the ids)
from crane_rl.baselines import TrainConfig, load_trained  # noqa: E402
from crane_rl.baselines.batched_vec_env import make_batched_vec_env  # noqa: E402,TID253 - its test
from crane_rl.baselines.policies import make_reference  # noqa: E402
from crane_rl.baselines.residual import (  # noqa: E402
    ResidualActionWrapper,
    compose_residual,
    filter_gain,
    low_pass,
)
from crane_rl.baselines.safe_model import WeightsFormatError, load_weights  # noqa: E402
from crane_rl.cli import main as cli_main  # noqa: E402
from crane_rl.evaluation.evaluate import evaluate  # noqa: E402

TOWER_V1 = "crane_rl/TowerCrane-v1"
SPEC = {"base": "lqr", "scale": 0.5, "filter_s": 0.2}


def test_low_pass_is_a_first_order_filter_that_restarts_with_the_episode():
    gain = filter_gain(0.2, 0.05)
    assert gain == pytest.approx(1 - np.exp(-0.25))
    y, step = None, np.ones((2, 2))
    for k in range(5):  # the step response of y_k = y_{k-1} + g (1 - y_{k-1}) from y_{-1} = 0
        y = low_pass(y, step, gain, None)
        np.testing.assert_allclose(y, 1 - (1 - gain) ** (k + 1))
    restarted = low_pass(y, np.zeros((2, 2)), gain, np.array([True, False]))
    np.testing.assert_allclose(restarted[0], 0.0)  # a new episode starts from rest
    np.testing.assert_allclose(restarted[1], y[1] * (1 - gain))
    raw = np.array([0.3, -0.7])
    np.testing.assert_array_equal(low_pass(np.array([5.0, 5.0]), raw, 1.0, None), raw)  # no filter: bit for bit


@pytest.mark.parametrize("bad", [-0.1, float("nan"), "0.2", True])
def test_a_bad_time_constant_is_refused_by_name(bad):
    with pytest.raises(ValueError, match="filter"):
        filter_gain(bad, 0.05)
    with pytest.raises(ValueError, match="residual_filter_s"):
        TrainConfig(algo="ppo", env_id=TOWER_V1, seed=0, residual=True, residual_filter_s=bad)


class _Replay:
    """A 'learned' residual that replays a fixed action sequence (SB3's predict)."""

    def __init__(self, actions):
        self.actions, self.k = actions, 0

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        a = self.actions[self.k]
        self.k += 1
        return a.reshape(np.shape(obs)[:-1] + (2,)), state


def test_training_wrapper_batched_env_and_evaluation_apply_the_same_filtered_action():
    """A chattering residual (+-, every step) on LQG, filtered with 0.2 s: the per-env wrapper, the
    batched training env and the evaluation policy step the crane alike; the filter changes it."""
    steps = 25
    chatter = np.array([[0.6, -0.4] if k % 2 == 0 else [-0.6, 0.4] for k in range(steps)])

    wrapped = ResidualActionWrapper(gym.make(TOWER_V1), make_reference("lqr", gym.make(TOWER_V1)), 0.5, filter_s=0.2)
    obs_w, _ = wrapped.reset(seed=5)
    applied, observed = [], []
    for a in chatter:
        obs_w, *_, info = wrapped.step(a)
        applied.append(info["applied_action"])
        observed.append(obs_w)

    env = gym.make(TOWER_V1)
    policy = compose_residual(SPEC, _Replay(chatter), env)
    obs, _ = env.reset(seed=5)
    state, start = None, True
    for k in range(steps):
        action, state = policy.predict(obs, state=state, episode_start=np.array([start]))
        start = False
        np.testing.assert_allclose(action, applied[k], atol=1e-6)
        obs, *_ = env.step(action)
        np.testing.assert_allclose(obs, observed[k], atol=1e-5)

    batched = make_batched_vec_env(TOWER_V1, {}, SPEC, 1)
    batched.seed(5)
    batched.reset()
    for k in range(steps):
        obs_b, *_ = batched.step(chatter[k][None])
        np.testing.assert_allclose(obs_b[0], observed[k], atol=1e-5)

    unfiltered = compose_residual({"base": "lqr", "scale": 0.5}, _Replay(chatter), env)
    obs, _ = env.reset(seed=5)
    first, _ = unfiltered.predict(obs, episode_start=np.array([True]))
    assert np.max(np.abs(first - applied[0])) > 0.1  # the filter passes only a fraction of the first step


def test_a_filtered_residual_run_records_the_filter_and_reloads_with_it(tmp_path):
    run_dir, weights = tmp_path / "run", tmp_path / "weights"
    argv = ["train", "--algo", "ppo", "--env", TOWER_V1, "--seed", "0", "--timesteps", "64"]
    argv += ["--residual", "--residual-base", "dpf", "--residual-filter-s", "0.2", "--n-envs", "2"]
    argv += ["--vec-env", "batched", "--run-dir", str(run_dir), "--env-kwargs", json.dumps({"episode_s": 1.0})]
    argv += ["--eval-episodes", "2", "--eval-freq", "64", "--export-weights", str(weights), "--verbose", "0"]
    argv += ["--params", "n_steps=32", "batch_size=32", "n_epochs=1", "policy_kwargs=dict(net_arch=[8])"]
    assert cli_main(argv) == 0
    env = gym.make(TOWER_V1)
    expected = filter_gain(0.2, env.unwrapped.control_dt)
    manifest = json.loads((weights / "model.json").read_text())
    assert manifest["residual"] == SPEC | {"base": "dpf"}
    assert load_weights(weights, env).gain == pytest.approx(expected)
    assert load_trained(run_dir, env).gain == pytest.approx(expected)
    # the evaluation records the model's residual, for the leaderboard's comparison with its base
    result = evaluate(str(weights), "tower_v1_quick", out_dir=tmp_path / "eval", progress=False)
    assert result.summary["residual"] == manifest["residual"]

    # a tampered time constant in model.json is refused by name, not silently applied
    for bad in (-0.2, "0.2", None):
        (weights / "model.json").write_text(
            json.dumps({**manifest, "residual": {**manifest["residual"], "filter_s": bad}})
        )
        with pytest.raises(WeightsFormatError, match="filter_s"):
            load_weights(weights, env)

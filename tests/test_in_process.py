"""crane_rl.evaluate_policy: an in-memory policy scored in-process exactly as the CLI and leaderboard score it."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pandas as pd
import pytest

import crane_rl
from crane_rl.baselines import make_policy
from crane_rl.baselines.safe_model import export_model
from crane_rl.cli import main
from crane_rl.evaluation.evaluate import EvaluationError
from crane_rl.scoring import metrics_v1

SUITE = "tower_v1_quick"
TOWER = "crane_rl/TowerCrane-v1"


def test_references_score_zero_and_one():
    env = gym.make(TOWER)
    dpf = crane_rl.evaluate_policy(make_policy("dpf", env), suite=SUITE, n_boot=100)
    zero = crane_rl.evaluate_policy(lambda obs: np.zeros(2), suite=SUITE, n_boot=100)  # a plain callable
    assert dpf.iqm_score == pytest.approx(1.0, abs=1e-12) and zero.iqm_score == 0.0
    assert (zero.episodes["score"] == 0.0).all()
    assert set(metrics_v1.METRIC_NAMES) <= set(dpf.episodes.columns)
    assert list(dpf.episodes["scenario_id"]) == list(dpf.references.query("entry == 'dpf'")["scenario_id"])
    np.testing.assert_array_equal(dpf.episodes["score"], dpf.references.query("entry == 'dpf'")["score"])
    with pytest.raises(EvaluationError, match="no predict"):
        crane_rl.evaluate_policy(object(), suite=SUITE)
    with pytest.raises(EvaluationError, match="training sampler"):
        crane_rl.evaluate_policy(lambda obs: np.zeros(2), suite="tower_v1_train")


def test_a_policy_in_another_action_mode_is_scored_against_the_references_in_theirs():
    """A target_offset policy's references run in DPF's own mode: DPF refuses target_offset, and the
    references' episodes must not depend on the evaluated policy's interface."""
    rate = crane_rl.evaluate_policy(lambda obs: np.zeros(2), suite=SUITE, n_boot=100)
    offset = crane_rl.evaluate_policy(
        lambda obs: np.zeros(2), suite=SUITE, n_boot=100, env_kwargs={"action_mode": "target_offset"}
    )
    pd.testing.assert_frame_equal(offset.references, rate.references)  # (before: DPF refused the mode)


def test_in_memory_ppo_matches_cli_on_exported_weights(tmp_path):
    """A tiny PPO behind its VecNormalize: the same per-episode metrics as `crane-rl evaluate` on its export."""
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    venv = VecNormalize(DummyVecEnv([lambda: gym.make(TOWER, episode_s=2.0)]))
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=64, n_epochs=1, seed=0, policy_kwargs={"net_arch": [16]})
    model.learn(128)
    weights = export_model(model, venv, {"algo": "ppo", "env_id": TOWER, "residual": None}, tmp_path / "weights")

    scored = crane_rl.evaluate_policy(model, suite=SUITE, n_boot=100)  # its own VecNormalize
    assert main(["evaluate", str(weights), "--suite", SUITE, "--out", str(tmp_path / "eval"), "--workers", "1",
                 "--label", "ppo", "--no-progress"]) == 0  # fmt: skip
    cli = json.loads((tmp_path / "eval" / SUITE / "ppo.json").read_text())["episodes"]
    assert [e["scenario_id"] for e in cli] == list(scored.episodes["scenario_id"])
    for row, want in zip(scored.episodes.to_dict("records"), cli):
        for key in metrics_v1.METRIC_NAMES:
            assert row[key] == want[key] or (np.isnan(row[key]) and np.isnan(want[key])), key
    assert np.isfinite(scored.iqm_score) and scored.ci[0] <= scored.iqm_score <= scored.ci[1]

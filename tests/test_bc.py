"""``crane-rl bc``: behaviour cloning into the PPO entries' architecture, saved weights-only."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from crane_rl.baselines.bc import BCConfig, load_transitions
from crane_rl.baselines.safe_model import load_weights
from crane_rl.cli import main

pytest.importorskip("minari", reason='the data extra: pip install ".[data]"')
pytest.importorskip("stable_baselines3")

ROOT = Path(__file__).resolve().parents[1]
PUBLISHED_PPO = ROOT / "results" / "models" / "ppo" / "tower" / "seed0"


@pytest.fixture(scope="module")
def cloned(tmp_path_factory):
    root = tmp_path_factory.mktemp("bc")
    dataset, model = root / "dataset", root / "bc" / "tower" / "seed0"
    args = ["--suite", "tower_v1_quick", "--episodes", "2", "--out", str(dataset), "--no-progress"]
    assert main(["dataset", "dpf", *args]) == 0
    assert main(["bc", str(dataset), "--out", str(model), "--epochs", "1", "--val-fraction", "0.5"]) == 0
    return dataset, model


def test_clone_is_a_weights_only_ppo_network_with_the_datasets_statistics(cloned):
    dataset, model = cloned
    env = gym.make("crane_rl/TowerCrane-v1")
    policy = load_weights(model, env)  # no unpickling
    manifest = json.loads((model / "model.json").read_text())
    assert manifest["algo"] == "ppo" and manifest["residual"] is None
    assert manifest["source"]["trainer"] == "crane-rl bc" and manifest["source"]["n_val"] == 400
    if PUBLISHED_PPO.is_dir():  # the same layers as the published PPO entry
        ppo = load_weights(PUBLISHED_PPO, env)
        shapes = {k: tuple(v.shape) for k, v in ppo.policy.state_dict().items()}
        assert {k: tuple(v.shape) for k, v in policy.policy.state_dict().items()} == shapes
    _, observations, _, _ = load_transitions(dataset)
    np.testing.assert_allclose(
        policy.normalization["mean"], np.concatenate(observations[:1]).astype(np.float64).mean(axis=0)
    )
    obs, _ = env.reset(seed=0)
    action, _ = policy.predict(obs)
    assert action.shape == (2,) and np.all(np.abs(action) <= 1)
    env.close()


def test_clone_evaluates_like_any_entry(cloned, tmp_path):
    _, model = cloned
    out = tmp_path / "eval"
    argv = ["evaluate", str(model), "--suite", "tower_v1_quick", "--episodes", "1", "--out", str(out), "--workers", "1"]
    assert main([*argv, "--label", "bc", "--seed-label", "0", "--no-progress"]) == 0
    assert (out / "tower_v1_quick" / "partial" / "bc-seed0.json").is_file()


def test_bad_input_is_refused_before_training(cloned, tmp_path, capsys):
    dataset, model = cloned
    assert main(["bc", str(tmp_path), "--out", str(tmp_path / "m")]) == 2
    assert "expected a folder written by `crane-rl dataset`" in capsys.readouterr().err
    assert main(["bc", str(dataset), "--out", str(model)]) == 2  # an existing model
    assert "is not empty" in capsys.readouterr().err
    with pytest.raises(ValueError, match="val_fraction"):
        BCConfig(val_fraction=1.0)

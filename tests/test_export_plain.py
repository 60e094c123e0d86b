"""export-weights on a plain SB3 model.zip (trained outside crane-rl train) with its VecNormalize."""

from __future__ import annotations

import gymnasium as gym
import pytest

from crane_rl.cli import main
from crane_rl.evaluation.evaluate import evaluate

pytest.importorskip("stable_baselines3")

TOWER = "crane_rl/TowerCrane-v1"
SUITE = "tower_v1_quick"


def test_plain_sb3_export_evaluates_like_the_pickled_model(tmp_path, capsys):
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    venv = VecNormalize(DummyVecEnv([lambda: gym.make(TOWER, episode_s=2.0)]))
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=64, n_epochs=1, seed=1, policy_kwargs={"net_arch": [16]})
    model.learn(128)
    plain = tmp_path / "plain"
    plain.mkdir()
    model.save(plain / "model.zip")
    venv.save(plain / "vecnormalize.pkl")  # beside the zip: what --allow-pickle loading picks up

    out = tmp_path / "weights"
    export = ["export-weights", str(plain / "model.zip"), str(out), "--vecnormalize", str(plain / "vecnormalize.pkl")]
    assert main(export) == 2 and "needs --env" in capsys.readouterr().err
    assert main([*export, "--env", "crane_rl/ShipCrane-v1"]) == 2  # wrong env: observation shapes differ
    assert "expects observations of shape" in capsys.readouterr().err and not out.exists()
    assert main([*export, "--env", TOWER]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["model.json", "normalization.json", "policy.pt"]
    (plain / "config.yaml").write_text("algo: ppo\naction_repeat: 4\n")  # a crane-rl train run's zip
    assert main([*export[:2], str(tmp_path / "again"), *export[3:], "--env", TOWER]) == 2
    assert "belongs to a crane-rl train run" in capsys.readouterr().err and not (tmp_path / "again").exists()
    (plain / "config.yaml").unlink()

    weights = evaluate(str(out), SUITE, out_dir=None, progress=False)
    pickled = evaluate(str(plain / "model.zip"), SUITE, out_dir=None, progress=False, allow_pickle=True)
    assert weights.summary["episodes"] == pickled.summary["episodes"]

"""tools/probe_checkpoint_average.py: the averaged policy is the checkpoints' parameter mean, with the
newest checkpoint's observation normalisation, and the window is taken in training order."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from crane_rl.baselines.loading import load_run_files  # noqa: E402
from crane_rl.cli import main  # noqa: E402


def test_the_average_is_the_parameter_mean_with_the_newest_normalisation(tmp_path, load_tool):
    run_dir = tmp_path / "ppo"
    argv = ["train", "--algo", "ppo", "--env", "crane_rl/TowerCrane-v0", "--seed", "0", "--timesteps", "384",
            "--run-dir", str(run_dir), "--env-kwargs", '{"episode_s": 2.0}', "--eval-episodes", "0",
            "--checkpoint-freq", "128", "--verbose", "0", "--params", "n_steps=64", "batch_size=64",
            "n_epochs=2", "policy_kwargs=dict(net_arch=[16, 16])"]  # fmt: skip
    assert main(argv) == 0
    tool = load_tool("probe_checkpoint_average")
    window = tool._window(run_dir, 100, 400, 1)
    assert [p.name for p in window] == [f"model_{n}_steps.zip" for n in (128, 256, 384)]
    assert tool._window(run_dir, 100, 400, 2) == window[::2]
    with pytest.raises(SystemExit, match="no checkpoint"):
        tool._window(run_dir, 1000, 2000, 1)
    assert tool._action_repeat(run_dir) == 1
    assert tool._window(run_dir, 200, 800, 1, repeat=2) == window  # a held run's names count decisions

    import torch

    average = tool.average_policy(window)
    states = [load_run_files(p)[0].policy.state_dict() for p in window]
    for key, value in average.model.policy.state_dict().items():
        torch.testing.assert_close(value, torch.stack([s[key] for s in states]).mean(0))
    newest = load_run_files(window[-1])[1]
    np.testing.assert_array_equal(average.vec_normalize.obs_rms.mean, newest.obs_rms.mean)

    alone = tool.average_policy(window[-1:])  # the mean of one checkpoint is that checkpoint
    model, vec_normalize, config, _ = load_run_files(window[-1])
    obs = np.random.default_rng(0).normal(size=(4, *model.observation_space.shape)).astype(np.float32)
    expected, _ = tool.TrainedPolicy(model, vec_normalize, config).predict(obs)
    np.testing.assert_array_equal(alone.predict(obs)[0], expected)

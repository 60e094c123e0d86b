"""tools/snapshot_runs.py: an unfinished sweep seed's snapshot holds what its resume needs, and only that.

A tiny sweep is trained with checkpoints, its seeds made unfinished (done.json and train.json removed, as
a killed job leaves them), snapshotted, the run folder deleted (a new session's checkout has no runs/),
restored from the snapshot, and the sweep re-run: each seed resumes from its checkpoint (SAC with its
replay buffer) instead of starting over.
"""

from __future__ import annotations

import shutil
from importlib.resources import files

import pytest
import yaml

pytest.importorskip("stable_baselines3")

from crane_rl.evaluation.sweep import job_specs, job_state, load_sweep_config, run_sweep  # noqa: E402


def _config(tmp_path):
    data = yaml.safe_load((files("crane_rl.configs") / "sweeps" / "tiny.yaml").read_text())
    data.update(out=str(tmp_path / "runs" / "entry"), seeds=[0])
    data["train_args"]["checkpoint_freq"] = 64
    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_a_snapshot_restores_a_resumable_seed_and_leaves_out_the_rest(tmp_path, load_tool, capsys):
    tool = load_tool("snapshot_runs")
    cfg = _config(tmp_path)
    out = tmp_path / "runs" / "entry"
    assert run_sweep(cfg).exit_code == 0
    dest = tmp_path / "in_progress"
    assert tool.main([str(out), "--dest", str(dest)]) == 0
    assert capsys.readouterr().out.count("finished: skipped") == 2 and not dest.exists()

    runs = [out / "ppo" / "TowerCrane-v0" / "seed0", out / "sac" / "TowerCrane-v0" / "seed0"]
    for run in runs:  # a job killed after its last checkpoint
        (run / "done.json").unlink()
        (run / "train.json").unlink()
    assert all((run / "checkpoints" / "model_64_steps.zip").is_file() for run in runs)  # older: left out
    assert tool.main([str(out), "--dest", str(dest)]) == 0
    assert capsys.readouterr().out.count("saved model_128_steps.zip") == 2
    for label in ("ppo", "sac"):
        saved = dest / "entry" / label / "TowerCrane-v0" / "seed0"
        assert {p.name for p in saved.iterdir()} >= {"config.yaml", "job.json", "provenance.json", "checkpoints"}
        assert not (saved / "tb").exists() and not (saved / "model.zip").exists()
        expected = {"model_128_steps.zip", "vecnormalize_128_steps.pkl"}  # tiny normalises both algos
        if label == "sac":
            expected.add("replay_buffer_128_steps.pkl")
        assert {p.name for p in (saved / "checkpoints").iterdir()} == expected

    assert tool.main([str(out), "--dest", str(dest)]) == 0  # a second snapshot replaces the first whole
    assert not list(dest.rglob(".*.partial")) and not list(dest.rglob(".*.old"))

    shutil.rmtree(out)
    shutil.copytree(dest / "entry", out)
    specs = job_specs(load_sweep_config(cfg))
    assert [job_state(s) for s in specs] == ["resume", "resume"]
    result = run_sweep(cfg)
    assert result.exit_code == 0
    assert [r["train"]["resumed"] for r in result.records] == [True, True]
    assert [r["train"]["num_timesteps"] for r in result.records] == [128, 128]


def test_a_missing_out_folder_is_refused(tmp_path, load_tool, capsys):
    assert load_tool("snapshot_runs").main([str(tmp_path / "nope")]) == 2
    assert "is not a folder" in capsys.readouterr().err

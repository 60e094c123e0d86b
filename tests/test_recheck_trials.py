"""tools/recheck_trials.py: which trials it re-trains, and the packaged entry beside them."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

pytest.importorskip("stable_baselines3")


def _study(tmp_path: Path) -> Path:
    rows = [(0, "COMPLETE", 1.05, 0.9), (1, "PRUNED", 1.2, 0.3), (2, "COMPLETE", 1.08, 0.7), (3, "FAIL", "", 0.6)]
    tmp_path.mkdir(parents=True, exist_ok=True)
    lines = ["number,state,value"] + [f"{n},{state},{value}" for n, state, value, _ in rows]
    (tmp_path / "trials.csv").write_text("\n".join(lines) + "\n")
    for n, _, _, scale in rows:
        trial = tmp_path / "trials" / str(n)
        trial.mkdir(parents=True)
        cli = {"algo": "ppo", "env_id": "crane_rl/TowerCrane-v1", "seed": 0, "residual": True,
               "residual_scale": scale, "hyperparams": str(trial / "hyperparams.yaml"), "timesteps": 300000}  # fmt: skip
        (trial / "config.yaml").write_text(yaml.safe_dump({"cli": cli}))
    return tmp_path


def test_the_best_complete_trials_and_the_packaged_entry_are_rechecked(tmp_path, load_tool):
    tool = load_tool("recheck_trials")
    found = tool.candidates(_study(tmp_path), top=2)
    assert list(found) == ["trial2", "trial0", "packaged"]  # pruned and failed trials are not winners
    assert found["trial2"]["residual_scale"] == 0.7 and found["trial2"]["hyperparams"].endswith("2/hyperparams.yaml")
    packaged = found["packaged"]
    assert packaged["hyperparams"] is None and packaged["params"] == {} and packaged["residual_scale"] == 0.5
    assert packaged["timesteps"] == 300000  # the trials' budget, not the packaged entry's


def test_the_reference_can_be_the_studys_own_base(tmp_path, load_tool):
    tool = load_tool("recheck_trials")
    base = tmp_path / "ppo_tower_scratch.yaml"
    base.write_text("crane_rl/TowerCrane-v1: {n_steps: 256}\n")
    found = tool.candidates(_study(tmp_path / "study"), top=1, reference_hyperparams=base)
    assert list(found) == ["trial2", "ppo_tower_scratch"]
    assert found["ppo_tower_scratch"]["hyperparams"] == str(base) and found["ppo_tower_scratch"]["params"] == {}
    with pytest.raises(SystemExit, match="no such file"):
        tool.candidates(tmp_path / "study", top=1, reference_hyperparams=tmp_path / "missing.yaml")


def test_a_reference_named_like_a_candidate_is_refused(tmp_path, load_tool):
    study = _study(tmp_path / "study")
    for stem in ("trial2", "packaged"):
        base = tmp_path / f"{stem}.yaml"
        base.write_text("crane_rl/TowerCrane-v1: {n_steps: 256}\n")
        with pytest.raises(SystemExit, match="its stem names a candidate"):
            load_tool("recheck_trials").candidates(study, top=1, reference_hyperparams=base)


@pytest.mark.parametrize("text", ["cli: [unclosed", "just a string", "other: {}"])
def test_a_corrupt_trial_config_is_refused_naming_its_path(tmp_path, load_tool, text):
    study = _study(tmp_path / "study")
    (study / "trials" / "2" / "config.yaml").write_text(text)
    with pytest.raises(SystemExit, match=r"trials/2/config\.yaml: not a crane-rl tune trial's config"):
        load_tool("recheck_trials").candidates(study, top=1)


def test_a_study_without_a_complete_trial_is_refused(tmp_path, load_tool):
    (tmp_path / "trials.csv").write_text("number,state,value\n0,PRUNED,1.0\n")
    with pytest.raises(SystemExit, match="no complete trial"):
        load_tool("recheck_trials").candidates(tmp_path, top=3)


def test_only_a_finished_run_of_the_same_settings_is_kept(tmp_path, load_tool, monkeypatch):
    """A killed run (no model.zip), one of other settings, or a corrupt config.yaml is retrained."""
    tool = load_tool("recheck_trials")
    study = _study(tmp_path / "study")
    trained = []

    def fake_train(config):
        trained.append(config)
        run_dir = config.resolved_run_dir
        run_dir.mkdir(parents=True)
        (run_dir / "config.yaml").write_text(yaml.safe_dump({"cli": config.to_dict()}))
        (run_dir / "scores.csv").write_text(
            "env_steps,wall_s,iqm_score,mean_score,mean_return,episodes\n0,1.0,2.0,2.0,-1.0,64\n"
            f"100000,2.0,1.5,1.4,-1.0,64\n200000,3.0,1.2,1.1,-1.0,64\n{config.timesteps},4.0,1.0,1.0,-1.0,64\n"
        )
        (run_dir / "model.zip").write_bytes(b"")

    monkeypatch.setattr(tool, "train", fake_train)
    out = tmp_path / "recheck"
    table = tool.recheck(study, top=1, seeds=[1], out=out)
    assert len(trained) == 2 and list(table.best_val_score) == [1.5, 1.5]  # the start's 2.0 is not counted
    assert list(table.tail_val_score) == pytest.approx([1.1, 1.1])  # from half the 300000-step budget on
    summary = tool.summary_table(table).splitlines()
    assert summary[2].startswith("| trial2 | 1.5000 |") and "| 1.1000 |" in summary[2]
    assert summary[3].startswith("| packaged |") and len(summary) == 4
    tool.recheck(study, top=1, seeds=[1], out=out)
    assert len(trained) == 2  # both finished: kept
    for name in ("trial2", "packaged"):  # recorded before TrainConfig had action_repeat: its default, 1
        path = out / name / "seed1" / "config.yaml"
        record = yaml.safe_load(path.read_text())
        del record["cli"]["action_repeat"]
        path.write_text(yaml.safe_dump(record))
    tool.recheck(study, top=1, seeds=[1], out=out)
    assert len(trained) == 2  # still finished: kept

    (out / "trial2" / "seed1" / "model.zip").unlink()  # killed before its end
    packaged = yaml.safe_load((out / "packaged" / "seed1" / "config.yaml").read_text())
    packaged["cli"]["timesteps"] = 1  # another budget left in the folder
    (out / "packaged" / "seed1" / "config.yaml").write_text(yaml.safe_dump(packaged))
    tool.recheck(study, top=1, seeds=[1], out=out)
    assert [c.run_dir.parent.name for c in trained[2:]] == ["trial2", "packaged"]

    (out / "trial2" / "seed1" / "config.yaml").write_text("cli: [")  # half-written
    assert not tool.finished(out / "trial2" / "seed1", trained[-2])


def test_a_run_without_a_validation_after_the_start_is_named(tmp_path, load_tool):
    (tmp_path / "scores.csv").write_text(
        "env_steps,wall_s,iqm_score,mean_score,mean_return,episodes\n0,1.0,2.0,2.0,-1.0,64\n"
    )
    with pytest.raises(ValueError, match="no validation after the start"):
        load_tool("recheck_trials").best_score(tmp_path)

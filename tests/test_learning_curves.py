"""crane-rl curves reads the run folders crane-rl train writes, and refuses when there are none."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from crane_rl.cli import main
from crane_rl.reports.learning_curves import REFERENCE_STYLES, _entry, _entry_style, find_runs

pytest.importorskip("stable_baselines3")

TOWER = "crane_rl/TowerCrane-v1"


def _train(extra: list[str]) -> None:
    train = ["train", "--algo", "ppo", "--env", TOWER, "--seed", "0", "--timesteps", "128", "--n-envs", "1",
             "--vec-env", "dummy", "--eval-episodes", "2", "--eval-freq", "64", "--checkpoint-freq", "128",
             "--verbose", "0", "--no-progress", *extra,
             "--params", "n_steps=64", "batch_size=64", "n_epochs=1", "policy_kwargs=dict(net_arch=[16])"]  # fmt: skip
    assert main(train) == 0


def test_score_curves_of_a_tiny_train_run(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)  # crane-rl train's default run folder: runs/ppo/TowerCrane-v1/seed0
    _train([])  # v1 id: selection by the v1 score, scores.csv
    assert list(find_runs(tmp_path / "runs")) == [TOWER]
    assert main(["curves", "--runs", "runs", "--out", "curves"]) == 0
    assert (tmp_path / "curves" / "TowerCrane-v1.png").stat().st_size > 10_000
    table = pd.read_csv(tmp_path / "curves" / "final_val_score.csv")
    assert set(table["entry"]) == {"ppo", *REFERENCE_STYLES}
    run = table[table["entry"] == "ppo"].iloc[0]
    assert run["seed"] == "seed0" and run["env_steps"] == 128 and run["episodes"] == 2 and run["wall_s"] > 0
    ref = table.set_index("entry")["final_val_score"]
    assert ref["zero"] == 0.0 and ref["dpf"] == pytest.approx(1.0) and ref["dpf-tuned"] > 1.0


def test_return_curves_of_a_return_selected_run(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    _train(["--selection", "return"])
    assert main(["curves", "--runs", "runs", "--out", "curves"]) == 0
    table = pd.read_csv(tmp_path / "curves" / "final_val_return.csv")
    assert set(table["entry"]) == {"ppo", *REFERENCE_STYLES}
    dpf, zero = (table.loc[table["entry"] == e, "final_val_return"].item() for e in ("dpf", "zero"))
    assert dpf > zero  # DPF damps the sway the shaped reward charges


def test_curves_refuse_without_runs(tmp_path, capsys):
    (tmp_path / "runs" / "ppo" / "TowerCrane-v1" / "seed0").mkdir(parents=True)  # no evaluations.npz
    assert main(["curves", "--runs", str(tmp_path / "runs"), "--out", str(tmp_path / "curves")]) == 2
    assert "no training runs" in capsys.readouterr().err
    assert not (tmp_path / "curves").exists()


def test_a_sweep_jobs_curve_is_named_by_its_sweep(tmp_path):
    """Two sweeps share the algo folder ``ppo-residual``; their curves must not share a name."""
    run = tmp_path / "ppo-residual" / "TowerCrane-v1" / "seed0"
    run.mkdir(parents=True)
    assert _entry(run) == "ppo-residual"  # not a sweep job
    (run / "job.json").write_text(json.dumps({"sweep": "campaign_tower_scratch_ppo_smooth"}))
    assert _entry(run) == "campaign_tower_scratch_ppo_smooth (ppo-residual)"
    (run / "job.json").write_text('{"sweep": ')  # half-written: the folder's name, not a crash
    assert _entry(run) == "ppo-residual"
    (run / "job.json").write_text("[1, 2]")
    assert _entry(run) == "ppo-residual"


def _record(folder, env_id: str | None, rows: list[str]) -> None:
    """A committed campaign record: ``scores.csv`` and ``config.yaml`` (no provenance, no job.json)."""
    folder.mkdir(parents=True)
    header = "env_steps,wall_s,iqm_score,mean_score,mean_return,episodes"
    (folder / "scores.csv").write_text("\n".join([header, *rows]) + "\n")
    (folder / "config.yaml").write_text(f"env_id: {env_id}\n" if env_id else "env_id: [\n")  # else half-written


def test_curves_of_committed_campaign_records_beside_a_run_folder(tmp_path, capsys):
    """A fresh checkout has no runs/: the records under results/campaign/<entry>/seed<N>/ are drawn
    by their config's env and named by their entry folder, from several roots at once."""
    records = tmp_path / "results" / "campaign"
    _record(records / "tower_entry" / "seed0", TOWER, ["0,1.0,0.1,0.2,-50.0,2", "100,9.0,0.4,0.5,-20.0,2"])
    _record(records / "tower_entry" / "seed3", TOWER, ["0,1.0,0.2,0.2,-40.0,2"])
    _record(records / "broken_entry" / "seed0", None, ["0,1.0,0.3,0.3,-30.0,2"])
    run = tmp_path / "runs" / "ppo" / "TowerCrane-v1" / "seed1"
    _record(run, None, ["0,2.0,0.5,0.5,-10.0,2"])  # a run folder: its env from the folder name
    assert find_runs(records, tmp_path / "runs") == {
        TOWER: [records / "tower_entry" / "seed0", records / "tower_entry" / "seed3", run]
    }
    assert "broken_entry/seed0" in capsys.readouterr().err
    assert [_entry(d) for d in find_runs(records, tmp_path / "runs")[TOWER]] == ["tower_entry", "tower_entry", "ppo"]
    out = tmp_path / "curves"
    assert main(["curves", "--runs", str(records), str(tmp_path / "runs"), "--out", str(out)]) == 0
    table = pd.read_csv(out / "final_val_score.csv").set_index(["entry", "seed"])
    assert table.loc[("tower_entry", "seed0"), "best_val_score"] == 0.4
    assert table.loc[("tower_entry", "seed0"), "env_steps"] == 100
    assert table.loc[("ppo", "seed1"), "final_val_score"] == 0.5
    assert (out / "TowerCrane-v1.png").stat().st_size > 10_000


def test_a_campaign_plots_entries_in_distinct_styles():
    """Twelve ship entries once shared matplotlib's ten colours: the eleventh looked like the first."""
    styles = [tuple(sorted(_entry_style(i).items())) for i in range(30)]
    assert len(set(styles)) == 30

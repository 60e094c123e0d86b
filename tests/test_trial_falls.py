"""tools/trial_falls.py: a trial's fall from its best validation, read from a study's trials.csv."""

from __future__ import annotations

import pandas as pd
import pytest


def _trials_csv(tmp_path):
    path = tmp_path / "trials.csv"
    path.write_text(
        "number,state,value,params_n_steps,intermediate_values_1000,intermediate_values_500,intermediate_values_2000\n"
        "0,COMPLETE,0.9,128,0.9,0.4,0.2\n"  # peaks at 1000 (the columns are out of step order) and falls
        "1,COMPLETE,0.8,1024,0.6,0.3,0.8\n"  # still rising: no fall
        "2,PRUNED,0.1,128,,0.1,\n"  # pruned early: too few validations
        "3,COMPLETE,0.5,512,0.5,,\n"  # too few validations
        "4,PRUNED,0.5,512,0.9,0.5,0.6\n"  # pruned at its last validation: a curve that falls
        "5,FAIL,,512,0.9,0.5,0.1\n"  # failed trials are not read
    )
    return path


def test_each_trial_falls_from_its_best_by_its_last_validation(tmp_path, load_tool, capsys):
    tool = load_tool("trial_falls")
    table = tool.falls(pd.read_csv(_trials_csv(tmp_path)), ["n_steps"], min_evals=3)
    assert table.trial.tolist() == [0, 1, 4] and table.state.tolist() == ["COMPLETE", "COMPLETE", "PRUNED"]
    assert table.best_at.tolist() == [1000, 2000, 1000]
    assert table.fall.tolist() == pytest.approx([0.7, 0.0, 0.3])
    assert tool.main([str(_trials_csv(tmp_path)), "--by", "n_steps"]) == 0
    assert "fall by n_steps" in capsys.readouterr().out


def test_unknown_parameter_and_missing_file_are_named(tmp_path, load_tool, capsys):
    tool = load_tool("trial_falls")
    assert tool.main([str(_trials_csv(tmp_path)), "--params", "n_stepz"]) == 2
    assert "no parameter 'n_stepz'" in capsys.readouterr().err
    assert tool.main([str(tmp_path / "none.csv")]) == 2
    assert "is not a file" in capsys.readouterr().err
    (tmp_path / "garbage.csv").write_text("not,a\nstudy\n")
    assert tool.main([str(tmp_path / "garbage.csv")]) == 2
    assert "garbage.csv" in capsys.readouterr().err

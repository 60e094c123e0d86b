"""The main job: quick-suite leaderboard of the references and committed agents."""

import json

import pytest

from crane_rl.evaluation.quickstart import committed_models, run_quickstart


def test_committed_models_are_weights_only_folders(tmp_path):
    (tmp_path / "ppo" / "tower" / "seed0").mkdir(parents=True)
    (tmp_path / "ppo" / "tower" / "seed0" / "model.json").write_text(json.dumps({}))
    (tmp_path / "sac" / "tower" / "seed1").mkdir(parents=True)  # no model.json: not a submission
    (tmp_path / "ppo" / "ship" / "seed0").mkdir(parents=True)
    assert committed_models(tmp_path, "tower") == [tmp_path / "ppo" / "tower" / "seed0"]
    assert committed_models(tmp_path / "missing", "tower") == []


@pytest.mark.slow
def test_quickstart_references_only(tmp_path):
    text = run_quickstart(tmp_path / "quick", models_root=tmp_path / "none", workers=1, progress=False)
    assert "tower_v1_quick" in text and "ship_v1_quick" in text
    assert "| dpf |" in text and "| zero |" in text

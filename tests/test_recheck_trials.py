"""tools/recheck_trials.py: which trials it re-trains, and the packaged entry beside them."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest
import yaml

pytest.importorskip("stable_baselines3")

TOOL = Path(__file__).resolve().parents[1] / "tools" / "recheck_trials.py"


def _tool():
    spec = importlib.util.spec_from_file_location("recheck_trials", TOOL)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _study(tmp_path: Path) -> Path:
    rows = [(0, "COMPLETE", 1.05, 0.9), (1, "PRUNED", 1.2, 0.3), (2, "COMPLETE", 1.08, 0.7), (3, "FAIL", "", 0.6)]
    lines = ["number,state,value"] + [f"{n},{state},{value}" for n, state, value, _ in rows]
    (tmp_path / "trials.csv").write_text("\n".join(lines) + "\n")
    for n, _, _, scale in rows:
        trial = tmp_path / "trials" / str(n)
        trial.mkdir(parents=True)
        cli = {"algo": "ppo", "env_id": "crane_rl/TowerCrane-v1", "seed": 0, "residual": True,
               "residual_scale": scale, "hyperparams": str(trial / "hyperparams.yaml"), "timesteps": 300000}  # fmt: skip
        (trial / "config.yaml").write_text(yaml.safe_dump({"cli": cli}))
    return tmp_path


def test_the_best_complete_trials_and_the_packaged_entry_are_rechecked(tmp_path):
    tool = _tool()
    found = tool.candidates(_study(tmp_path), top=2)
    assert list(found) == ["trial2", "trial0", "packaged"]  # pruned and failed trials are not winners
    assert found["trial2"]["residual_scale"] == 0.7 and found["trial2"]["hyperparams"].endswith("2/hyperparams.yaml")
    packaged = found["packaged"]
    assert packaged["hyperparams"] is None and packaged["params"] == {} and packaged["residual_scale"] == 0.5
    assert packaged["timesteps"] == 300000  # the trials' budget, not the packaged entry's


def test_a_study_without_a_complete_trial_is_refused(tmp_path):
    (tmp_path / "trials.csv").write_text("number,state,value\n0,PRUNED,1.0\n")
    with pytest.raises(SystemExit, match="no complete trial"):
        _tool().candidates(tmp_path, top=3)

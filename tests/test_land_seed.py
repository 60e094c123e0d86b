"""tools/land_seed.sh: a finished campaign seed lands where its kind of entry belongs, a bad one lands nowhere.

The script's evaluation step (``crane-rl evaluate`` on test, ood and robust) is not run here: the
cases use ``--candidate`` and ``--no-eval``, which skip it, and the refusals exit before it.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "tools" / "land_seed.sh"


def _run_folder(root: Path, env_name: str = "ShipCrane-v1", done: bool = True) -> Path:
    """A sweep job's folder as the sweep leaves it (<out>/<algo>/<Env>/seed<N>), with stand-in files."""
    run = root / "runs" / "campaign" / "my_entry" / "ppo" / env_name / "seed3"
    (run / "weights").mkdir(parents=True)
    (run / "best").mkdir()
    for name in ("model.json", "normalization.json", "policy.pt"):
        (run / "weights" / name).write_text(name)
    (run / "scores.csv").write_text("timesteps,score\n")
    (run / "config.yaml").write_text("algo: ppo\n")
    (run / "best" / "selection.json").write_text("{}")
    if done:
        (run / "done.json").write_text("{}")
    return run


def _land(cwd: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(["bash", str(SCRIPT), *args], cwd=cwd, capture_output=True, text=True, check=False)


def test_a_candidate_keeps_its_weights_with_its_record_not_among_the_models(tmp_path):
    run = _run_folder(tmp_path)
    rows = run.parents[2] / "eval" / "ship_v1_val"  # the sweep's val rows: this seed's, and another seed's
    rows.mkdir(parents=True)
    for name in ("ppo-seed3.json", "ppo-seed3.csv", "ppo-seed4.json", "ppo-seed4.csv"):
        (rows / name).write_text(name)
    result = _land(tmp_path, str(run), "my-label", "--candidate")
    assert result.returncode == 0, result.stderr
    record = tmp_path / "results" / "campaign" / "my_entry" / "seed3"
    assert sorted(p.name for p in (record / "weights").iterdir()) == ["model.json", "normalization.json", "policy.pt"]
    assert sorted(p.name for p in record.iterdir()) == [
        "config.yaml", "ppo-seed3.csv", "ppo-seed3.json", "scores.csv", "selection.json", "weights"
    ]  # fmt: skip
    assert not (tmp_path / "results" / "models").exists()
    assert not (tmp_path / "results" / "v1").exists()


def test_an_entry_lands_its_weights_among_the_models_by_crane(tmp_path):
    run = _run_folder(tmp_path, env_name="TowerCrane-v1")
    result = _land(tmp_path, str(run), "my-label", "--no-eval")
    assert result.returncode == 0, result.stderr
    models = tmp_path / "results" / "models" / "my-label" / "tower" / "seed3"
    assert (models / "model.json").read_text() == "model.json"
    assert (tmp_path / "results" / "campaign" / "my_entry" / "seed3" / "selection.json").is_file()


@pytest.mark.parametrize(
    ("case", "expected"),
    [
        ("unfinished", "not finished"),
        ("no_weights", "no weights/model.json"),
        ("unknown_crane", "cannot tell the crane"),
        ("unknown_option", "unknown option --eval-only"),
        ("val_row_without_csv", "has no CSV beside it"),
    ],
)
def test_a_seed_that_cannot_land_is_refused_before_anything_is_copied(tmp_path, case, expected):
    run = _run_folder(
        tmp_path, env_name="Pendulum-v1" if case == "unknown_crane" else "ShipCrane-v1", done=case != "unfinished"
    )
    if case == "no_weights":
        (run / "weights" / "model.json").unlink()
    if case == "val_row_without_csv":  # a half-copied sweep eval folder
        (run.parents[2] / "eval" / "ship_v1_val").mkdir(parents=True)
        (run.parents[2] / "eval" / "ship_v1_val" / "ppo-seed3.json").write_text("{}")
    option = "--eval-only" if case == "unknown_option" else "--candidate"
    result = _land(tmp_path, str(run), "my-label", option)
    assert result.returncode == 2
    assert expected in result.stderr
    assert not (tmp_path / "results").exists()

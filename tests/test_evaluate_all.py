"""tools/evaluate_all.sh's loop: which rows it evaluates, which ``--resume`` skips, and that a failure stops it.

The script runs in a copy of ``tools/`` with stand-ins: ``crane-rl`` on PATH records each call instead of
evaluating, the row check (tools/row_at_commit.py, tested on its own in test_row_at_commit.py) answers from a
list of rows, and the table tool records that it ran. What is tested is the shell loop itself.
"""

from __future__ import annotations

import os
import shutil
import stat
import subprocess
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "tools" / "evaluate_all.sh"
REFERENCES = ("zero", "dpf", "dpf-tuned", "dpf-unfiltered")
MODEL_BASED = ("lqr", "mpc", "preview-mpc")

FAKE_CRANE_RL = """#!/usr/bin/env bash
echo "$*" >> "$CALLS"
if [[ -n "${FAIL_ON:-}" && "$*" == *"$FAIL_ON"* ]]; then exit 3; fi
"""
FAKE_ROW_CHECK = """import os, sys
current = open(os.environ["CURRENT"]).read().splitlines()
sys.exit(0 if f"{sys.argv[1]} {sys.argv[2]}" in current else 1)
"""
FAKE_TABLE = """import os
open(os.environ["CALLS"], "a").write("table\\n")
"""


def _workspace(root: Path) -> dict[str, str]:
    """A checkout-like folder: the script's tools with stand-ins, two models (one with a val row), a fake PATH."""
    tools = root / "tools"
    tools.mkdir()
    shutil.copy(SCRIPT, tools / "evaluate_all.sh")
    (tools / "row_at_commit.py").write_text(FAKE_ROW_CHECK)
    (tools / "leaderboard_table.py").write_text(FAKE_TABLE)
    bin_dir = root / "bin"
    bin_dir.mkdir()
    (bin_dir / "crane-rl").write_text(FAKE_CRANE_RL)
    (bin_dir / "crane-rl").chmod(stat.S_IRWXU)
    for model in ("results/models/ppo-a/tower/seed1", "results/models/ppo-a/tower/seed2"):
        (root / model).mkdir(parents=True)
    (root / "results/v1/eval/tower_v1_val").mkdir(parents=True)
    (root / "results/v1/eval/tower_v1_val/ppo-a-seed2.json").write_text("{}")
    (root / "current.txt").write_text("")
    return {
        **os.environ,
        "PATH": f"{bin_dir}{os.pathsep}{os.environ['PATH']}",
        "CALLS": str(root / "calls.txt"),
        "CURRENT": str(root / "current.txt"),
    }


def _run(root: Path, env: dict[str, str], *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        ["bash", "tools/evaluate_all.sh", *args], cwd=root, env=env, capture_output=True, text=True, check=False
    )


def _evaluated(root: Path) -> list[tuple[str, str]]:
    """(policy, suite) of each recorded ``crane-rl evaluate`` call, in order."""
    calls = (root / "calls.txt").read_text().splitlines()
    return [(c.split()[1], c.split()[3]) for c in calls if c.startswith("evaluate ")]


def _expected_rows() -> list[tuple[str, str]]:
    rows = []
    for crane in ("tower", "ship"):
        rows += [(p, f"{crane}_v1_{s}") for p in REFERENCES for s in ("val", "test", "ood", "robust")]
        rows += [(p, f"{crane}_v1_{s}") for p in MODEL_BASED for s in ("test", "ood", "robust")]
    seed1, seed2 = "results/models/ppo-a/tower/seed1", "results/models/ppo-a/tower/seed2"
    models = [(seed1, f"tower_v1_{s}") for s in ("test", "ood", "robust")]
    models += [(seed2, f"tower_v1_{s}") for s in ("val", "test", "ood", "robust")]
    tower_end = len(REFERENCES) * 4 + len(MODEL_BASED) * 3
    return rows[:tower_end] + models + rows[tower_end:]


@pytest.fixture
def workspace(tmp_path):
    if shutil.which("bash") is None:
        pytest.skip("needs bash")
    return tmp_path, _workspace(tmp_path)


def test_every_row_is_evaluated_and_a_models_val_row_only_where_the_leaderboard_has_it(workspace):
    root, env = workspace
    result = _run(root, env, "3")
    assert result.returncode == 0, result.stderr
    assert _evaluated(root) == _expected_rows()
    calls = (root / "calls.txt").read_text().splitlines()
    assert all(
        "--workers 3 --out results/v1/eval --no-progress --force" in c for c in calls if c.startswith("evaluate")
    )
    assert calls[-2:] == ["leaderboard --results results/v1/eval --out results/v1", "table"]


def test_resume_skips_exactly_the_rows_the_row_check_calls_current(workspace):
    root, env = workspace
    current = [
        ("dpf", "tower_v1_ood"),
        ("results/models/ppo-a/tower/seed2", "tower_v1_val"),
        ("zero", "ship_v1_robust"),
    ]
    (root / "current.txt").write_text("".join(f"{p} {s}\n" for p, s in current))
    result = _run(root, env, "1", "--resume")
    assert result.returncode == 0, result.stderr
    assert _evaluated(root) == [row for row in _expected_rows() if row not in current]
    (root / "calls.txt").unlink()
    assert _run(root, env, "1").returncode == 0  # without --resume the row check is not asked
    assert _evaluated(root) == _expected_rows()


def test_a_failed_row_stops_the_run_before_the_leaderboard(workspace):
    root, env = workspace
    result = _run(root, {**env, "FAIL_ON": "mpc --suite tower_v1_ood"}, "1")
    assert result.returncode == 3
    calls = (root / "calls.txt").read_text().splitlines()
    assert calls[-1] == "evaluate mpc --suite tower_v1_ood --workers 1 --out results/v1/eval --no-progress --force"
    assert "table" not in calls and not any(c.startswith("leaderboard") for c in calls)


def test_an_unknown_option_is_refused_before_anything_runs(workspace):
    root, env = workspace
    result = _run(root, env, "2", "--resum")
    assert result.returncode == 2 and "unknown option --resum" in result.stderr
    assert not (root / "calls.txt").exists()

"""tools/row_at_commit.py: only a complete, whole-suite row of this very commit, with its CSV, counts as done."""

from __future__ import annotations

import json

import pytest

COMMIT = "a" * 40


def _row(out, name="ppo-offset-seed1", suite="tower_v1_test", **changes):
    summary = {"complete": True, "n_episodes": 128, "n_scenarios_suite": 128,
               "provenance": {"git_commit": COMMIT, "git_dirty": False}}  # fmt: skip
    summary.update(changes)
    (out / suite).mkdir(parents=True, exist_ok=True)
    (out / suite / f"{name}.json").write_text(json.dumps(summary))
    (out / suite / f"{name}.csv").write_text("run\n")
    return out / suite / f"{name}.json"


@pytest.fixture
def tool(load_tool, monkeypatch):
    module = load_tool("row_at_commit")
    monkeypatch.setattr(module, "git_state", lambda: (COMMIT, False))
    return module


def test_a_row_of_this_commit_is_current_and_named_as_evaluate_names_it(tool, tmp_path):
    _row(tmp_path)
    assert tool.row_is_current("results/models/ppo-offset/tower/seed1", "tower_v1_test", tmp_path)[0]
    assert tool.main(["results/models/ppo-offset/tower/seed1", "tower_v1_test", "--out", str(tmp_path)]) == 0
    _row(tmp_path, name="dpf")
    assert tool.row_is_current("dpf", "tower_v1_test", tmp_path)[0]


@pytest.mark.parametrize(
    ("case", "why"),
    [
        ("other_commit", "from bbbbbbbb, not aaaaaaaa"),
        ("dirty_row", "from aaaaaaaa"),
        ("partial", "partial"),
        ("short", "partial"),
        ("no_csv", "its CSV is missing"),
        ("garbage", "JSONDecodeError"),
        ("missing", "FileNotFoundError"),
    ],
)
def test_anything_else_is_re_run(tool, tmp_path, case, why):
    changes = {
        "other_commit": {"provenance": {"git_commit": "b" * 40, "git_dirty": False}},
        "dirty_row": {"provenance": {"git_commit": COMMIT, "git_dirty": True}},
        "partial": {"complete": False},
        "short": {"n_episodes": 12},
    }.get(case, {})
    row = _row(tmp_path, **changes)
    if case == "no_csv":
        row.with_suffix(".csv").unlink()
    if case == "garbage":
        row.write_text('{"complete": tr')
    if case == "missing":
        row.unlink()
    current, reason = tool.row_is_current("results/models/ppo-offset/tower/seed1", "tower_v1_test", tmp_path)
    assert not current and why in reason
    assert tool.main(["results/models/ppo-offset/tower/seed1", "tower_v1_test", "--out", str(tmp_path)]) == 1


def test_a_checkout_with_uncommitted_code_counts_nothing_as_done(tool, tmp_path, monkeypatch):
    _row(tmp_path)
    monkeypatch.setattr(tool, "git_state", lambda: (COMMIT, True))
    assert tool.row_is_current("results/models/ppo-offset/tower/seed1", "tower_v1_test", tmp_path) == (
        False,
        "this checkout's commit is unknown or has uncommitted code",
    )


def test_a_tally_counts_each_suites_rows_made_at_a_commit(tool, tmp_path, capsys):
    _row(tmp_path)
    _row(tmp_path, name="dpf", provenance={"git_commit": "b" * 40, "git_dirty": False})
    _row(tmp_path, name="zero", suite="tower_v1_val")
    (tmp_path / "tower_v1_val" / "broken.json").write_text("{")
    assert tool.tally("aaaa", tmp_path) == {"tower_v1_test": (1, 2), "tower_v1_val": (1, 2)}
    assert tool.main(["--tally", "aaaa", "--out", str(tmp_path)]) == 1  # not all of them yet
    assert "all: 2 of 4 rows at aaaa" in capsys.readouterr().out
    (tmp_path / "tower_v1_val" / "broken.json").unlink()
    (tmp_path / "tower_v1_test" / "dpf.json").unlink()
    assert tool.main(["--tally", "aaaa", "--out", str(tmp_path)]) == 0

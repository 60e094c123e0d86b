"""The comparison the learned entries are judged by: the paired IQM difference against tuned DPF."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from crane_rl.evaluation.evaluate import evaluate
from crane_rl.evaluation.leaderboard import build_leaderboard
from crane_rl.evaluation.leaderboard.report import _residual_line
from crane_rl.evaluation.leaderboard.runs import Run
from crane_rl.evaluation.leaderboard.table import residual_base, suite_table
from crane_rl.scoring import stats
from crane_rl.tasks.suites import load_suite

SUITE = "tower_v1_quick"


@pytest.fixture(scope="module")
def board(tmp_path_factory):
    """zero, dpf, tuned DPF, and three model-based references as the "seeds" of one learned entry (so it is
    ranked; the leaderboard refuses seeds with identical episodes as copies)."""
    root = tmp_path_factory.mktemp("board")
    for policy in ("zero", "dpf", "dpf-tuned"):
        evaluate(policy, SUITE, out_dir=root / "eval", progress=False)
    for seed, policy in enumerate(("lqr", "mpc", "preview-mpc")):
        evaluate(policy, SUITE, out_dir=root / "eval", label="mine", seed_label=seed, progress=False)
    for seed in range(3):  # "mine" plays a residual on tuned DPF (crane-rl evaluate records a model's residual)
        path = root / "eval" / SUITE / f"mine-seed{seed}.json"
        summary = json.loads(path.read_text())
        assert summary["residual"] is None
        path.write_text(json.dumps({**summary, "residual": {"base": "dpf-tuned", "scale": 0.5}}))
    result = build_leaderboard(root / "eval", root / "board", n_boot=200, plots=False)
    return result, (root / "board" / "leaderboard.md").read_text(), root / "eval"


def test_paired_difference_against_tuned_dpf(board):
    result, markdown, _ = board
    rows = {r["entry"]: r for r in result["rows"]}
    scores = result["scores"][SUITE]
    mine = rows["mine"]
    assert mine["ranked"] and mine["n_seeds"] == 3
    assert mine["iqm_diff_vs_dpf_tuned"] == pytest.approx(stats.iqm(scores["mine"]) - stats.iqm(scores["dpf-tuned"]))
    assert mine["diff_tuned_ci_low"] <= mine["iqm_diff_vs_dpf_tuned"] <= mine["diff_tuned_ci_high"]
    assert rows["dpf-tuned"]["iqm_diff_vs_dpf_tuned"] == 0.0  # against itself: no difference, no interval
    assert rows["dpf-tuned"]["diff_tuned_ci_low"] == rows["dpf-tuned"]["diff_tuned_ci_high"] == 0.0
    # the claim line names the entries whose interval is above 0, and how many were compared
    claimed = "mine (3 seeds, short of the 5 a claim needs)" if mine["diff_tuned_ci_low"] > 0 else "none"
    assert f"(paired 95% interval of the IQM difference above 0): {claimed}; 1 ranked entry compared." in markdown
    assert "IQM - tuned DPF [paired 95% CI]" in markdown


def _synthetic_run(entry: str, sway_level: float, seed: int | None, rng: np.random.Generator) -> Run:
    """A run of ``entry`` on all of tower_v1_val with random RMS sway around ``sway_level`` (deg)."""
    spec = load_suite("tower_v1_val")
    episodes = {
        i: {"rms_sway_deg": sway_level * rng.uniform(0.5, 1.5), "tracking_rms_m": 0.01, "diverged": False,
            "sway_limit": False}
        for i in spec.scenario_ids
    }  # fmt: skip
    return Run(Path(f"{entry}-{seed}.json"), entry, entry, seed, spec.name, {}, episodes)


def test_an_entrys_intervals_do_not_move_when_another_entry_leaves():
    """Each entry's bootstrap is seeded by its name, not by its rank: without the entry ranked above
    it, tuned DPF keeps its intervals to the last digit (64 scenarios: a bootstrap with another
    stream would move them)."""
    rng = np.random.default_rng(7)
    references = [_synthetic_run(e, level, None, rng) for e, level in (("zero", 8.0), ("dpf", 3.0), ("dpf-tuned", 2.5))]
    better = [_synthetic_run("better", 1.0, seed, rng) for seed in range(3)]
    full, alone = (suite_table("tower_v1_val", runs, n_boot=200, seed=0) for runs in (references + better, references))
    assert [r["entry"] for r in full.rows].index("better") < [r["entry"] for r in full.rows].index("dpf-tuned")
    before, after = ({r["entry"]: r for r in t.rows}["dpf-tuned"] for t in (full, alone))
    columns = [c for c in before if c.endswith(("ci_low", "ci_high")) and not c.startswith("diff_base")]
    assert len(columns) >= 6  # score, P(>DPF), P(>tuned DPF), paired difference, ...; tuned DPF has no base
    assert before["ci_low"] < before["ci_high"]  # a real interval, not a degenerate one
    assert {c: after[c] for c in columns} == {c: before[c] for c in columns}


def test_a_residual_entry_is_compared_with_its_own_base(board):
    """The difference from the recorded base is the paired one; a reference has no base."""
    result, markdown, _ = board
    rows = {r["entry"]: r for r in result["rows"]}
    mine = rows["mine"]
    assert mine["residual_base"] == "dpf-tuned"
    assert mine["iqm_diff_vs_base"] == mine["iqm_diff_vs_dpf_tuned"]  # the base here is tuned DPF
    assert mine["diff_base_ci_low"] <= mine["iqm_diff_vs_base"] <= mine["diff_base_ci_high"]
    assert rows["dpf"]["residual_base"] == "" and rows["dpf"]["iqm_diff_vs_base"] != rows["dpf"]["iqm_diff_vs_base"]
    d = mine["iqm_diff_vs_base"]
    line = "Residual entries against their own base (IQM difference [paired 95% CI]): mine on dpf-tuned "
    assert f"{line}{d:+.3f} [{mine['diff_base_ci_low']:+.3f}, {mine['diff_base_ci_high']:+.3f}]." in markdown


def test_the_paired_difference_tool_reads_the_same_score_matrices(board, tmp_path):
    """tools/paired_difference.py: any entry against any other, on the leaderboard's checked results."""
    result, _, results_dir = board
    tool = Path(__file__).resolve().parents[1] / "tools" / "paired_difference.py"
    argv = [sys.executable, str(tool), "mine", "dpf", "--results", str(results_dir)]
    out = subprocess.run(argv, capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    scores = result["scores"][SUITE]
    mine, d = stats.iqm(scores["mine"]), stats.iqm(scores["mine"]) - stats.iqm(scores["dpf"])
    assert out.stdout.strip().splitlines()[-1].startswith(f"| {SUITE} | {mine:.4f} | 1.0000 | {d:+.4f} [")


@pytest.mark.parametrize(
    "records",
    [
        [{"base": "dpf-tuned"}, "dpf-tuned", {"base": "dpf-tuned"}],  # a record that is not an object
        [{"base": "dpf-tuned"}, {"base": "lqr"}, {"base": "dpf-tuned"}],  # seeds that disagree on their base
        [{"base": "dpf-tuned"}, {"scale": 0.5}, {"base": "dpf-tuned"}],  # a record without its base
    ],
)
def test_a_tampered_residual_record_gives_no_base(records):
    """The base comes from files anyone can edit: one unreadable or disagreeing seed voids it, so no
    entry is compared with a base it was not trained on."""
    runs = [Run(Path("x"), f"mine-seed{k}", "mine", k, SUITE, {"residual": rec}) for k, rec in enumerate(records)]
    assert residual_base(runs) == ""
    assert residual_base(runs[:1] + runs[2:]) == "dpf-tuned"


def test_a_residual_on_the_zero_policy_has_no_line_against_its_base():
    """A residual on zero is the whole policy: its difference from zero is its score, not a line."""
    row = {"iqm_diff_vs_base": 0.5, "diff_base_ci_low": 0.4, "diff_base_ci_high": 0.6}
    assert _residual_line([{**row, "entry": "filtered", "residual_base": "zero"}]) == []
    (line, _) = _residual_line([{**row, "entry": "mine", "residual_base": "lqr"}])
    assert "mine on lqr +0.500" in line


def test_the_val_pool_tool_pools_a_candidates_rows_beside_the_references(board, tmp_path):
    """tools/val_pool.py: a sweep's rows (kept outside the results folder) scored beside the committed
    zero, DPF and tuned DPF as the leaderboard scores them; the same rows passed twice are refused."""
    result, _, results_dir = board
    rows = tmp_path / "sweep_eval"
    rows.mkdir()
    for seed in range(3):
        for ext in ("json", "csv"):
            shutil.copy2(results_dir / SUITE / f"mine-seed{seed}.{ext}", rows)
    tool = Path(__file__).resolve().parents[1] / "tools" / "val_pool.py"
    options = ["--results", str(results_dir), "--n-boot", "200"]
    out = subprocess.run(
        [sys.executable, str(tool), SUITE, str(rows), *options],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,
    )
    assert out.returncode == 0, out.stderr
    mine = next(r for r in result["rows"] if r["entry"] == "mine")
    line = next(x for x in out.stdout.splitlines() if x.startswith("| mine |"))
    assert line.startswith(f"| mine | 0 1 2 | {mine['iqm_score']:.3f} [")
    assert {x.split(" | ")[0] for x in out.stdout.splitlines()[2:]} == {"| zero", "| dpf", "| dpf-tuned", "| mine"}
    argv = [sys.executable, str(tool), SUITE, str(rows), str(rows), *options]
    twice = subprocess.run(argv, capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert twice.returncode != 0 and "two rows named mine-seed0" in twice.stderr


@pytest.mark.parametrize(
    ("damage", "expected"),
    [
        ("csv_missing", "is missing"),  # a half-copied sweep eval folder
        ("csv_outside", "is not a file name beside it"),  # a summary pointing its CSV elsewhere
        ("csv_tampered", "refusing"),  # an edited score: the leaderboard's own checks refuse it
    ],
)
def test_the_val_pool_tool_refuses_a_row_it_cannot_trust(board, tmp_path, damage, expected):
    _, _, results_dir = board
    rows = tmp_path / "sweep_eval"
    rows.mkdir()
    summary, csv = rows / "mine-seed0.json", rows / "mine-seed0.csv"
    shutil.copy2(results_dir / SUITE / summary.name, summary)
    shutil.copy2(results_dir / SUITE / csv.name, csv)
    if damage == "csv_missing":
        csv.unlink()
    elif damage == "csv_outside":
        summary.write_text(json.dumps({**json.loads(summary.read_text()), "csv": "../mine-seed0.csv"}))
    else:
        lines = csv.read_text().splitlines(keepends=True)
        csv.write_text("".join(lines[:-1]))  # one episode fewer than the summary lists
    tool = Path(__file__).resolve().parents[1] / "tools" / "val_pool.py"
    argv = [sys.executable, str(tool), SUITE, str(rows), "--results", str(results_dir), "--n-boot", "50"]
    out = subprocess.run(argv, capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert out.returncode != 0 and expected in out.stderr, out.stderr
    assert "Traceback" not in out.stderr

"""Suites, ``crane-rl evaluate`` and ``crane-rl leaderboard`` (on the small tower_quick suite)."""

import hashlib
import json
import shutil
import textwrap
from pathlib import Path

import numpy as np
import pytest
from numpy._core._multiarray_umath import __cpu_dispatch__

from crane_rl.cli import main as cli_main
from crane_rl.evaluation.evaluate import EvaluationError, evaluate
from crane_rl.evaluation.leaderboard import LeaderboardError, build_leaderboard, entry_and_seed
from crane_rl.scoring import metrics as M
from crane_rl.tasks.suites import SUITE_SPECS, available_suites, load_suite, suite_hash, suite_path

QUICK = "tower_quick"
ROOT = Path(__file__).resolve().parents[1]
RESULTS_EVAL = ROOT / "results" / "v0" / "eval"


# ----------------------------------------------------------------------------- suites


def test_suites_load_sizes_and_disjoint_seeds():
    names = available_suites()
    for required in (
        "ship_train",
        "ship_val",
        "ship_test",
        "ship_ood",
        "ship_quick",
        "tower_train",
        "tower_val",
        "tower_test",
        "tower_ood",
        "tower_quick",
    ):
        assert required in names
    sizes = {"ship_val": 8, "ship_test": 16, "ship_ood": 8, "tower_val": 16, "tower_test": 32, "tower_ood": 16}
    seeds, sea_seeds, ids = [], [], []
    for name in SUITE_SPECS:
        s = load_suite(name)
        assert s.kind == "frozen" and len(s) == SUITE_SPECS[name][2]
        if name in sizes:
            assert len(s) == sizes[name]
        if name.endswith("_quick"):
            assert 2 <= len(s) <= 4
        seeds += s.seeds
        ids += s.scenario_ids
        sea_seeds += [sc["sea_seed"] for sc in s.scenarios if s.crane == "ship"]
        assert s.hash == suite_hash(name) == hashlib.sha256(suite_path(name).read_bytes()).hexdigest()
    assert len(set(seeds)) == len(seeds) and min(seeds) >= 1_000_000
    assert len(set(ids)) == len(ids) and len(set(sea_seeds)) == len(sea_seeds)
    assert load_suite("ship_train").kind == "sampler"
    ood = load_suite("ship_ood").scenarios
    assert all(sc["sea_state"] in (6, 7) and 35 <= sc["cable_length"] <= 45 for sc in ood)
    assert all(1.2 <= sc["cable_length"] <= 1.45 and sc["gust_force"] >= 3 for sc in load_suite("tower_ood").scenarios)


def test_unknown_suite_refused(tmp_path):
    with pytest.raises(ValueError, match="unknown suite 'nope'.*available suites: .*tower_test"):
        load_suite("nope")
    with pytest.raises(ValueError, match="unknown suite"):
        evaluate("zero", "nope", out_dir=tmp_path, progress=False)
    with pytest.raises(EvaluationError, match="training distribution"):
        evaluate("zero", "tower_train", out_dir=tmp_path, progress=False)
    assert not any(tmp_path.iterdir())


# ----------------------------------------------------------------------------- evaluate


@pytest.fixture(scope="module")
def quick_results(tmp_path_factory):
    """zero and dpf on the whole tower_quick suite (3 episodes each, about 2 s)."""
    out = tmp_path_factory.mktemp("eval")
    res = {p: evaluate(p, QUICK, out_dir=out, workers=1, progress=False) for p in ("zero", "dpf")}
    return out, res


def test_outputs_and_provenance(quick_results):
    out, res = quick_results
    r = res["dpf"]
    assert r.csv_path == out / QUICK / "dpf.csv" and r.json_path == out / QUICK / "dpf.json"
    summary = json.loads(r.json_path.read_text())
    assert summary["metrics_hash"] == M.METRICS_HASH and summary["suite_hash"] == suite_hash(QUICK)
    assert summary["complete"] and summary["n_episodes"] == len(load_suite(QUICK))
    assert summary["scenario_ids"] == load_suite(QUICK).scenario_ids
    assert summary["episode_seeds"] == list(load_suite(QUICK).seeds)
    prov = summary["provenance"]
    for key in ("crane_rl_version", "git_commit", "python", "libraries"):
        assert key in prov
    assert {"numpy", "gymnasium", "pybullet"} <= set(prov["libraries"])
    # the CPU's SIMD targets (why rows differ in the last bit across machines): names numpy dispatches to
    assert prov["numpy_simd"] is not None and set(prov["numpy_simd"]) <= set(__cpu_dispatch__)
    assert summary["csv_sha256"] == hashlib.sha256(r.csv_path.read_bytes()).hexdigest()
    header = r.csv_path.read_text().splitlines()[0].split(",")
    assert header[:7] == ["run", "label", "seed_label", "policy", "suite", "scenario_id", "episode_seed"]
    assert set(M.METRIC_NAMES) <= set(header)
    assert not list((out / QUICK).glob("*.tmp")) and not list((out / QUICK).glob(".*"))
    # DPF damps the tower crane's sway on these scenarios
    z = [e["rms_sway_deg"] for e in res["zero"].summary["episodes"]]
    d = [e["rms_sway_deg"] for e in summary["episodes"]]
    assert all(di < zi for di, zi in zip(d, z))


def test_rerun_reproduces_identical_numbers(quick_results, tmp_path):
    """A re-run on a subset (2 episodes, other worker count) gives bit-identical metrics."""
    _, res = quick_results
    for policy, workers in (("zero", 1), ("dpf", 2)):
        again = evaluate(policy, QUICK, episodes=2, workers=workers, out_dir=tmp_path, progress=False)
        assert again.json_path == tmp_path / QUICK / "partial" / f"{policy}.json"
        assert again.summary["complete"] is False
        assert again.summary["episodes"] == res[policy].summary["episodes"][:2]
        first = res[policy].csv_path.read_text().splitlines()[:3]
        assert again.csv_path.read_text().splitlines() == first


@pytest.mark.parametrize(
    "policy, suite, row",
    [
        ("dpf", "tower_test", "dpf"),
        ("results/models/sac-residual/ship/seed0", "ship_test", "sac-residual-seed0"),
        ("dpf", "tower_v1_test", "dpf"),
        ("dpf-tuned", "tower_v1_robust", "dpf-tuned"),
        ("results/models/ppo-residual/tower/seed0", "tower_v1_test", "ppo-residual-seed0"),
        # a model from scratch low-passed after training (crane-rl export-weights --output-filter-s)
        ("results/models/ppo-offset-postfilter/tower/seed0", "tower_v1_test", "ppo-offset-postfilter-seed0"),
    ],
)
def test_committed_rows_reproduce_exactly(policy, suite, row, tmp_path, monkeypatch):
    """Published rows (v1: results/v1/eval; archived v0: results/v0/eval) are what today's code
    computes: re-evaluating their first two episodes gives the committed CSV lines, every text and
    integer field exactly and every number to 1e-6 relative. A change of the physics, the envs or a
    policy that moves a published number fails here (tools/check_v0_rows.sh checks every v0 row).

    Bit for bit only on the same CPU: numpy picks its SIMD kernels (sin, cos, exp) by the CPU's
    instruction set, and those differ in the last bit between, say, AVX2 and AVX-512 machines (so do
    torch's matrix kernels). The rows were written on one such machine; on another (an AVX2-only AMD
    EPYC) the references' rows agree to ~1e-15 relative after a 20 s tower episode, these learned
    agents' to ~1e-8 (the episode amplifies the network's last-bit differences; the chattering
    residual SAC agents of the archive to a few 1e-6, which ``leaderboard --verify`` allows)."""
    folder = ROOT / "results" / ("v1" if "_v1_" in suite else "v0") / "eval"
    committed = (folder / suite / f"{row}.csv").read_text().splitlines()
    monkeypatch.chdir(ROOT)  # the rows name their models relative to the repository root
    again = evaluate(policy, suite, episodes=2, workers=1, out_dir=tmp_path, progress=False)
    lines = again.csv_path.read_text().splitlines()
    assert lines[0] == committed[0] and len(lines) == 3
    for got, want in zip(lines[1:], committed[1:3]):
        for a, b in zip(got.split(","), want.split(","), strict=True):
            try:
                assert float(a) == pytest.approx(float(b), rel=1e-6, abs=1e-9, nan_ok=True), (a, b)
            except ValueError:
                assert a == b


def test_corrupt_and_missing_model_refused(tmp_path):
    bad = tmp_path / "model.zip"
    bad.write_bytes(b"this is not a zip file")
    out = tmp_path / "out"
    with pytest.raises(EvaluationError, match="cannot build policy"):
        evaluate(str(bad), QUICK, out_dir=out, progress=False)
    with pytest.raises(EvaluationError, match="model file not found"):
        evaluate(str(tmp_path / "missing.zip"), QUICK, out_dir=out, progress=False)
    assert not out.exists()
    # the CLI turns it into exit code 2 with a message
    assert cli_main(["evaluate", str(bad), "--suite", QUICK, "--out", str(out), "--no-progress"]) == 2
    assert not out.exists()


@pytest.fixture
def policy_module(tmp_path, monkeypatch):
    (tmp_path / "crane_test_policies.py").write_text(
        textwrap.dedent("""
        import numpy as np

        class WrongShape:
            def predict(self, obs, state=None, episode_start=None, deterministic=True):
                return np.zeros(3, dtype=np.float32), state

        class FailsLater:
            calls = 0
            def predict(self, obs, state=None, episode_start=None, deterministic=True):
                FailsLater.calls += 1
                if FailsLater.calls > 500:
                    raise RuntimeError("boom")
                return np.zeros(2, dtype=np.float32), state

        def wrong_shape(env):
            return WrongShape()

        def fails_later(env):
            return FailsLater()
    """)
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    return "crane_test_policies"


def test_wrong_action_shape_and_failed_episode_write_nothing(policy_module, tmp_path):
    out = tmp_path / "out"
    with pytest.raises(EvaluationError, match=r"action of shape \(3,\); the env expects \(2,\)"):
        evaluate(f"{policy_module}:wrong_shape", QUICK, out_dir=out, progress=False)
    with pytest.raises(EvaluationError, match="episode tower_quick-001 .* failed: RuntimeError: boom"):
        evaluate(f"{policy_module}:fails_later", QUICK, out_dir=out, progress=False)
    assert not out.exists()


# ----------------------------------------------------------------------------- leaderboard


def test_leaderboard_zero_is_0_dpf_is_1(quick_results, tmp_path):
    out, _ = quick_results
    result = build_leaderboard(out, tmp_path / "lb", n_boot=200, plots=False)
    rows = {r["entry"]: r for r in result["rows"]}
    assert rows["zero"]["iqm_score"] == pytest.approx(0.0, abs=1e-12)
    assert rows["dpf"]["iqm_score"] == pytest.approx(1.0, abs=1e-12)
    assert rows["dpf"]["poi_vs_dpf"] == 0.5 and rows["zero"]["poi_vs_dpf"] == 0.0
    assert (tmp_path / "lb" / "leaderboard.md").exists() and (tmp_path / "lb" / "leaderboard.csv").exists()
    assert np.all(result["scores"][QUICK]["zero"] == 0.0)


def test_leaderboard_groups_seeds(quick_results, tmp_path):
    out, res = quick_results
    folder = tmp_path / "eval" / QUICK
    shutil.copytree(out / QUICK, folder, ignore=shutil.ignore_patterns("partial"))
    lines = (folder / "dpf.csv").read_text().splitlines()
    header = lines[0].split(",")
    for seed, factor in ((0, 0.9), (1, 0.8)):  # a fake learned entry: DPF's episodes, less sway, consistently
        data = json.loads((folder / "dpf.json").read_text())
        rows = [dict(zip(header, line.split(","))) for line in lines[1:]]
        for row, ep in zip(rows, data["episodes"]):
            ep["rms_sway_deg"] *= factor
            row.update(
                rms_sway_deg=repr(ep["rms_sway_deg"]), run=f"fake-seed{seed}", label="fake", seed_label=str(seed)
            )
        text = "\n".join([lines[0]] + [",".join(r[h] for h in header) for r in rows]) + "\n"
        data.update(run=f"fake-seed{seed}", label="fake", seed_label=seed, csv=f"fake-seed{seed}.csv")
        data["csv_sha256"] = hashlib.sha256(text.encode()).hexdigest()
        (folder / f"fake-seed{seed}.csv").write_text(text)
        (folder / f"fake-seed{seed}.json").write_text(json.dumps(data))
    rows = {r["entry"]: r for r in build_leaderboard(tmp_path / "eval", None, n_boot=100)["rows"]}
    assert rows["fake"]["n_seeds"] == 2 and rows["fake"]["seeds"] == "0 1"
    assert rows["fake"]["mean_score"] > rows["dpf"]["mean_score"]
    assert entry_and_seed("ppo-seed12") == ("ppo", 12) and entry_and_seed("dpf") == ("dpf", None)


def test_leaderboard_refuses_mixed_hashes(quick_results, tmp_path):
    out, _ = quick_results
    folder = tmp_path / "eval" / QUICK
    shutil.copytree(out / QUICK, folder, ignore=shutil.ignore_patterns("partial"))
    data = json.loads((folder / "zero.json").read_text())
    data["metrics_hash"] = "0" * 64
    (folder / "zero.json").write_text(json.dumps(data))
    with pytest.raises(LeaderboardError, match=r"(?s)zero\.json: metrics_hash 000000000000.*mixed metrics_hash"):
        build_leaderboard(tmp_path / "eval", tmp_path / "lb", n_boot=10, plots=False)
    data["metrics_hash"] = M.METRICS_HASH
    data["suite_hash"] = "f" * 64
    (folder / "zero.json").write_text(json.dumps(data))
    with pytest.raises(LeaderboardError, match=r"zero\.json: suite_hash ffffffffffff"):
        build_leaderboard(tmp_path / "eval", tmp_path / "lb", n_boot=10, plots=False)
    assert not (tmp_path / "lb").exists()
    assert cli_main(["leaderboard", "--results", str(tmp_path / "eval"), "--out", str(tmp_path / "lb")]) == 2

"""Fault reproductions (the reliability issue's numbered items), each now refused or survived.

1. killed drivers leave no workers behind, and a run folder / result has one writer;
2. the leaderboard verifies what it reads (tampered, garbage, impossible and copied results);
3. references cannot be replaced, results not silently overwritten;
4. memory is bounded (episode length, history window);
5. a run that failed at its start can be started again; resume survives a corrupt checkpoint;
6. ``reset`` after a blow-up gives the episode a fresh env gives.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import textwrap
import time
from dataclasses import replace
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import crane_rl  # noqa: F401
from crane_rl.baselines import TrainConfig, train
from crane_rl.baselines.runfiles import checkpoints
from crane_rl.evaluation.evaluate import EvaluationError, evaluate
from crane_rl.evaluation.leaderboard import LeaderboardError, build_leaderboard, collect
from crane_rl.evaluation.leaderboard.verify import reproduces
from crane_rl.evaluation.sweep import run_sweep
from crane_rl.evaluation.sweep.config import SweepError
from crane_rl.util.checks import LimitError
from crane_rl.util.locks import LOCK_NAME, LockHeldError, WriterLock

QUICK = "tower_quick"
ROOT = Path(__file__).resolve().parents[1]


# ----------------------------------------------------------------------------- helpers


def _alive(pid: int) -> bool:
    """True while ``pid`` runs (a zombie counts as gone)."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split()[2] != "Z"
    except FileNotFoundError:
        return False


def _wait_gone(pid: int, timeout: float = 10.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if not _alive(pid):
            return True
        time.sleep(0.1)
    return False


def _children(pid: int) -> list[int]:
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.append(int(stat.parent.name))
    return out


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_text()
    except OSError:
        return ""


def _hold_lock(path: Path) -> subprocess.Popen:
    """Another process holding the writer lock at ``path`` (until it is killed)."""
    code = textwrap.dedent(f"""
        import sys, time
        from crane_rl.util.locks import WriterLock
        WriterLock({str(path)!r}, "test").acquire()
        print("locked", flush=True)
        time.sleep(120)
    """)
    # outside the checkout: "-c" puts the working folder first on sys.path, which would shadow the installed package
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True, cwd=tempfile.gettempdir())
    assert proc.stdout.readline().strip() == "locked"
    return proc


@pytest.fixture(scope="module")
def published(tmp_path_factory):
    """A small published-like results folder: zero and dpf on the whole tower_quick suite."""
    out = tmp_path_factory.mktemp("published")
    for policy in ("zero", "dpf"):
        evaluate(policy, QUICK, out_dir=out, workers=1, progress=False)
    return out


def _copy(published: Path, tmp_path: Path) -> Path:
    dst = tmp_path / "eval"
    shutil.copytree(published, dst)
    return dst


def _rewrite(folder: Path, run: str, edit, new_run: str | None = None) -> None:
    """Edit a run's per-episode metrics consistently in CSV and JSON, with a matching csv_sha256."""
    summary = json.loads((folder / f"{run}.json").read_text())
    lines = (folder / f"{run}.csv").read_text().splitlines()
    header = lines[0].split(",")
    rows = [dict(zip(header, line.split(","))) for line in lines[1:]]
    for row, ep in zip(rows, summary["episodes"]):
        edit(row, ep)
    name = new_run or run
    if new_run:
        for row in rows:
            row["run"] = row["label"] = new_run
        summary.update(run=new_run, label=new_run, csv=f"{new_run}.csv")
    text = "\n".join([lines[0]] + [",".join(r[h] for h in header) for r in rows]) + "\n"
    summary["csv_sha256"] = hashlib.sha256(text.encode()).hexdigest()
    (folder / f"{name}.csv").write_text(text)
    (folder / f"{name}.json").write_text(json.dumps(summary))


def _scale(key: str, factor: float):
    def edit(row: dict, ep: dict) -> None:
        ep[key] = ep[key] * factor
        row[key] = repr(ep[key])

    return edit


# ----------------------------------------------------------------------------- 1. workers and locks


def test_pool_worker_dies_with_killed_parent(tmp_path):
    """kill -9 of a process whose pool workers run die_with_parent: the workers go too (PPID 1 no more)."""
    code = textwrap.dedent("""
        import multiprocessing as mp, os, time
        from concurrent.futures import ProcessPoolExecutor
        from crane_rl.util.lifetime import die_with_parent
        if __name__ == "__main__":
            pool = ProcessPoolExecutor(1, mp_context=mp.get_context("spawn"), initializer=die_with_parent,
                                       initargs=(os.getpid(),))
            print(pool.submit(os.getpid).result(), flush=True)
            pool.submit(time.sleep, 60)
            time.sleep(60)
    """)
    script = tmp_path / "driver.py"
    script.write_text(code)
    driver = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    worker = int(driver.stdout.readline())
    assert _alive(worker)
    driver.send_signal(signal.SIGKILL)
    driver.wait()
    assert _wait_gone(worker, 5.0), f"worker {worker} outlived its killed parent"


def test_killed_evaluate_leaves_no_workers(tmp_path):
    """``kill -9`` of ``crane-rl evaluate ... --workers 2``: its workers die with it."""
    cmd = [sys.executable, "-m", "crane_rl.cli", "evaluate", "dpf", "--suite", "tower_test", "--workers", "2"]
    driver = subprocess.Popen(
        [*cmd, "--out", str(tmp_path), "--no-progress"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        cwd=tmp_path,
    )
    deadline = time.monotonic() + 180  # the machine may be busy: the workers import torch before they start
    workers: list[int] = []
    while time.monotonic() < deadline and len(workers) < 2:
        workers = [p for p in _children(driver.pid) if "resource_tracker" not in _cmdline(p)]
        time.sleep(0.2)
    assert len(workers) >= 2, "the evaluation did not start its workers"
    driver.send_signal(signal.SIGKILL)
    driver.wait()
    # a worker still importing when its parent dies sets its parent-death signal in the pool
    # initializer, sees the parent gone and exits then: on a loaded machine that can take a while
    assert all(_wait_gone(p, 60.0) for p in workers)
    assert not list((tmp_path / "tower_test").glob("*.json")) if (tmp_path / "tower_test").exists() else True


def test_lock_names_holder_and_is_released_on_kill(tmp_path):
    path = tmp_path / "run" / LOCK_NAME
    holder = _hold_lock(path)
    try:
        with pytest.raises(LockHeldError, match=rf"run folder x is being written by pid {holder.pid} on "):
            WriterLock(path, "run folder x").acquire()
    finally:
        holder.send_signal(signal.SIGKILL)
        holder.wait()
    with WriterLock(path, "run folder x"), WriterLock(path, "run folder x"):  # re-entrant, free after kill -9
        assert json.loads(path.read_text())["pid"] == os.getpid()
    assert not path.exists()


def test_second_trainer_on_a_run_folder_is_refused(tmp_path):
    pytest.importorskip("stable_baselines3")
    run_dir = tmp_path / "run"
    holder = _hold_lock(run_dir / LOCK_NAME)
    try:
        config = TrainConfig(algo="ppo", env_id="crane_rl/TowerCrane-v0", seed=0, timesteps=64, run_dir=run_dir)
        with pytest.raises(LockHeldError, match=f"pid {holder.pid}"):
            train(config)
    finally:
        holder.kill()
        holder.wait()
    assert sorted(p.name for p in run_dir.iterdir()) == [LOCK_NAME]  # nothing of the holder's was touched


def test_concurrent_evaluation_of_one_result_is_refused(tmp_path):
    folder = tmp_path / QUICK
    holder = _hold_lock(folder / ".dpf.lock")
    try:
        with pytest.raises(EvaluationError, match=f"dpf.json is being written by pid {holder.pid}"):
            evaluate("dpf", QUICK, out_dir=tmp_path, progress=False)
    finally:
        holder.kill()
        holder.wait()
    assert not (folder / "dpf.json").exists()


# ----------------------------------------------------------------------------- 2. the leaderboard verifies


def test_leaderboard_accepts_and_verifies_the_published_like_folder(published, tmp_path):
    result = build_leaderboard(published, None, n_boot=50, verify=True, sample=2, seed=1)
    assert result["verified"] == 4 and {r["entry"] for r in result["rows"]} == {"zero", "dpf"}


def test_json_edit_alone_is_refused(published, tmp_path):
    folder = _copy(published, tmp_path) / QUICK
    data = json.loads((folder / "dpf.json").read_text())
    for ep in data["episodes"]:
        ep["rms_sway_deg"] /= 10
    (folder / "dpf.json").write_text(json.dumps(data))
    with pytest.raises(LeaderboardError, match=r"dpf\.csv: tower_quick-000: rms_sway_deg .* in the summary JSON"):
        collect(folder.parent)


def test_garbage_csv_is_refused(published, tmp_path):
    folder = _copy(published, tmp_path) / QUICK
    (folder / "zero.csv").write_text("garbage\n1,2,3\n")
    with pytest.raises(LeaderboardError, match=r"zero\.csv: sha256 differs from the csv_sha256"):
        collect(folder.parent)
    (folder / "zero.csv").unlink()
    with pytest.raises(LeaderboardError, match="per-episode CSV zero.csv is unreadable"):
        collect(folder.parent)


def test_negative_rms_is_refused_even_when_consistent(published, tmp_path):
    folder = _copy(published, tmp_path) / QUICK
    _rewrite(folder, "dpf", _scale("rms_sway_deg", -1.0))
    with pytest.raises(LeaderboardError, match="rms_sway_deg -.* is negative"):
        collect(folder.parent)


def test_copied_run_is_not_a_second_seed(published, tmp_path):
    folder = _copy(published, tmp_path) / QUICK
    _rewrite(folder, "dpf", lambda row, ep: None, new_run="fake-seed0")
    _rewrite(folder, "dpf", lambda row, ep: None, new_run="fake-seed1")
    with pytest.raises(LeaderboardError, match="identical to .*(dpf|fake-seed0)\\.json's"):
        collect(folder.parent)
    shutil.copy(folder / "zero.json", folder / "zero2.json")  # a file copied under another name
    with pytest.raises(LeaderboardError, match="zero2.json: holds the run 'zero' under another file name"):
        collect(folder.parent)


def test_consistent_tampering_passes_checks_but_fails_verify(published, tmp_path):
    folder = _copy(published, tmp_path) / QUICK
    _rewrite(folder, "dpf", _scale("rms_sway_deg", 0.99))
    collect(folder.parent)  # every file agrees with the others...
    with pytest.raises(LeaderboardError, match=r"dpf\.json: tower_quick-00\d does not reproduce: rms_sway_deg"):
        build_leaderboard(folder.parent, None, n_boot=10, verify=True, sample=1)


def test_verify_tolerates_the_last_bits_a_cpu_changes_but_not_an_edit():
    assert reproduces(2.5850525480838114, 2.585052548083812)  # two CPUs' SIMD kernels, one episode
    assert reproduces(None, float("nan"))
    assert not reproduces(2.585, 2.585 * (1 + 1e-3))
    assert not reproduces(1.0, float("nan"))


@pytest.mark.slow
def test_verify_archived_v0_results(monkeypatch):
    """Every archived v0 run reproduces one sampled episode (model paths are relative to the root)."""
    monkeypatch.chdir(ROOT)
    result = build_leaderboard(ROOT / "results" / "v0" / "eval", None, n_boot=10, verify=True, sample=1)
    assert result["verified"] == 66


# ----------------------------------------------------------------------------- 3. references and overwrites


def test_reference_label_cannot_be_taken_and_results_need_force(published, tmp_path):
    out = _copy(published, tmp_path)
    before = (out / QUICK / "dpf.json").read_bytes()
    with pytest.raises(EvaluationError, match="label 'dpf' is reserved for the reference policy 'dpf'"):
        evaluate("dpf-tuned", QUICK, label="dpf", out_dir=out, progress=False)
    with pytest.raises(EvaluationError, match="dpf.json exists; pass --force"):
        evaluate("dpf", QUICK, out_dir=out, progress=False)
    assert (out / QUICK / "dpf.json").read_bytes() == before
    again = evaluate("dpf", QUICK, out_dir=out, progress=False, force=True)
    assert again.summary["episodes"] == json.loads(before)["episodes"]
    folder = out / QUICK  # a reference entry must be its own policy, whatever the file says
    _rewrite(folder, "zero", lambda row, ep: row.update(policy="dpf-tuned"))
    data = json.loads((folder / "zero.json").read_text())
    data["policy"] = "dpf-tuned"
    (folder / "zero.json").write_text(json.dumps(data))
    with pytest.raises(LeaderboardError, match="reference entry 'zero' must be an evaluation of the policy 'zero'"):
        collect(out)


# ----------------------------------------------------------------------------- 4. bounded memory


def test_memory_is_bounded():
    env = gym.make("crane_rl/ShipCrane-v1")
    with pytest.raises(LimitError, match="duration_s must be at most 3600"):
        env.reset(options={"scenario": {"duration_s": 1e6}})
    env.close()
    with pytest.raises(LimitError, match="history_s must be at most 60"):
        gym.make("crane_rl/ShipCrane-v1", history_s=1e7)
    with pytest.raises(LimitError, match="episode_s must be at most 3600"):
        gym.make("crane_rl/TowerCrane-v1", episode_s=1e6)


# ----------------------------------------------------------------------------- 5. no dead ends


TRAIN_CI = {"n_steps": 64, "batch_size": 64, "n_epochs": 2, "policy_kwargs": "dict(net_arch=[16, 16])"}


def _config(run_dir: Path, **changes):
    base = TrainConfig(
        algo="ppo",
        env_id="crane_rl/TowerCrane-v0",
        seed=0,
        timesteps=128,
        n_envs=1,
        vec_env="dummy",
        run_dir=run_dir,
        params=TRAIN_CI,
        env_kwargs={"episode_s": 2.0},
        eval_episodes=0,
        checkpoint_freq=64,
        verbose=0,
    )
    return replace(base, **changes)


def test_failed_first_start_can_be_started_again(tmp_path):
    pytest.importorskip("stable_baselines3")
    run_dir = tmp_path / "run"
    with pytest.raises(ValueError, match="episode_s must be in"):
        train(_config(run_dir, env_kwargs={"episode_s": -1}))
    assert not run_dir.exists()
    # a folder left by an older failure (config.yaml, no checkpoint) is started again without --resume
    run_dir.mkdir()
    (run_dir / "config.yaml").write_text("algo: ppo\n")
    assert train(_config(run_dir)) == run_dir
    assert (run_dir / "model.zip").is_file()


def test_resume_skips_a_corrupt_checkpoint_and_refuses_other_n_envs(tmp_path, capsys):
    pytest.importorskip("stable_baselines3")
    run_dir = tmp_path / "run"
    train(_config(run_dir))
    found = checkpoints(run_dir)
    assert [t for t, _ in found][:2] == [128, 64]
    found[0][1].write_bytes(b"truncated")  # the latest checkpoint, corrupt
    with pytest.raises(ValueError, match="--n-envs 2 differs from the run's n_envs 1"):
        train(_config(run_dir, resume=True, n_envs=2))
    train(_config(run_dir, resume=True, timesteps=192))
    assert "skipping checkpoint" in capsys.readouterr().err
    prov = json.loads((run_dir / "provenance.json").read_text())
    assert prov["training"][-1]["from_timesteps"] == 64


def test_sweep_preflight_refuses_bad_env_kwargs_before_any_job(tmp_path):
    config = {
        "name": "bad",
        "algos": ["ppo"],
        "envs": ["crane_rl/TowerCrane-v0"],
        "seeds": [0],
        "timesteps": 64,
        "out": str(tmp_path / "sweep"),
        "train_args": {"env_kwargs": {"episode_s": -1}},
    }
    with pytest.raises(SweepError, match=r"episode_s must be in"):
        run_sweep(config)
    assert not (tmp_path / "sweep").exists()


# ----------------------------------------------------------------------------- 6. a poisoned env


def _episode(env, scenario: dict) -> np.ndarray:
    obs, _ = env.reset(seed=3, options={"scenario": scenario})
    out = [obs]
    while True:
        obs, _, terminated, truncated, _ = env.step(np.array([0.3, -0.2]))
        out.append(obs)
        if terminated or truncated:
            return np.array(out)


@pytest.mark.parametrize("env_id", ["crane_rl/TowerCrane-v0", "crane_rl/TowerCrane-v1"])
def test_reset_after_a_blow_up_is_a_fresh_env(env_id):
    scenario = {"scenario_id": "t", "duration_s": 5.0, "task": "rotate", "sway_in0_deg": 5.0}
    env = gym.make(env_id).unwrapped
    env.reset(seed=0, options={"scenario": scenario})
    clean = env._external_force
    env._external_force = lambda: np.array([np.nan, 0.0, 0.0])  # a non-finite gust
    *_, terminated, _, info = env.step(np.zeros(2))
    assert terminated and info["diverged"]
    env._external_force = clean
    fresh = gym.make(env_id).unwrapped
    np.testing.assert_array_equal(_episode(env, scenario), _episode(fresh, scenario))

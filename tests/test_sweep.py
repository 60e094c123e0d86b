"""crane-rl sweep: a tiny grid locally (complete, skip on re-run, failure isolation, resume), config and
backend errors before any job starts, the Ray path with a stand-in ray module, and (slow) on a local Ray."""

from __future__ import annotations

import json
import socket
import sys
import threading
from dataclasses import replace
from importlib.resources import files
from pathlib import Path

import pytest
import yaml

pytest.importorskip("stable_baselines3")

from crane_rl.baselines import train  # noqa: E402
from crane_rl.baselines.hyperparams import load_hyperparams
from crane_rl.cli import main as cli_main  # noqa: E402
from crane_rl.evaluation.sweep import (  # noqa: E402
    SweepError,
    backends,
    driver,
    job_specs,
    load_sweep_config,
    run_sweep,
    train_config,
)

TINY = yaml.safe_load((files("crane_rl.configs") / "sweeps" / "tiny.yaml").read_text())  # the installed copy
IDS = ["ppo/TowerCrane-v0/seed0", "ppo/TowerCrane-v0/seed1", "sac/TowerCrane-v0/seed0", "sac/TowerCrane-v0/seed1"]


def _config(tmp_path, name="sweep.yaml", **overrides) -> Path:
    data = {**TINY, "out": str(tmp_path / "out"), **overrides}
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _cli(argv) -> int:
    return cli_main(["sweep", *map(str, argv)])


def _status(out: Path) -> dict:
    return {j["id"]: j["status"] for j in json.loads((out / "summary.json").read_text())["jobs"]}


def test_local_sweep_completes_then_skips_finished_jobs(tmp_path, capsys, monkeypatch):
    cfg = _config(tmp_path)
    out = tmp_path / "out"
    assert _cli([cfg, "--workers", "1"]) == 0
    printed = capsys.readouterr().out
    assert "4 done" in printed and "tower_quick rms_sway_deg median" in printed
    assert _status(out) == dict.fromkeys(IDS, "done")
    stamps = {}
    for job_id in IDS:
        algo, env_name, seed = job_id.split("/")
        run_dir = out / algo / env_name / seed
        done = json.loads((run_dir / "done.json").read_text())
        assert done["status"] == "done" and done["train"]["num_timesteps"] == 128
        assert set(done["timings"]) == {"train_s", "eval_s", "total_s"} and done["timings"]["eval_s"]["tower_quick"] > 0
        result = done["results"]["tower_quick"]
        assert Path(result["json"]) == out / "eval" / "tower_quick" / "partial" / f"{algo}-{seed}.json"
        assert json.loads(Path(result["json"]).read_text())["n_episodes"] == 1
        assert (run_dir / "weights" / "model.json").is_file() and (run_dir / "model.zip").is_file()
        assert not (run_dir / "failed.json").exists()
        stamps[job_id] = (run_dir / "done.json").stat().st_mtime_ns

    # second invocation: nothing runs (no pool, no job), every job is reported as skipped
    def boom(*a, **k):
        raise AssertionError("a finished job was run again")

    monkeypatch.setattr(driver.backends, "run_local", boom)
    monkeypatch.setattr(backends, "run_job", boom)
    result = run_sweep(cfg)
    assert result.exit_code == 0 and [r["status"] for r in result.records] == ["skipped"] * 4
    assert "4 skipped" in capsys.readouterr().out
    for job_id in IDS:
        algo, env_name, seed = job_id.split("/")
        assert (out / algo / env_name / seed / "done.json").stat().st_mtime_ns == stamps[job_id]

    # changed training settings for finished jobs: refused before anything runs
    with pytest.raises(SweepError, match="other training settings"):
        run_sweep(_config(tmp_path, "changed.yaml", timesteps=256))


def test_failed_job_is_reported_does_not_stop_others_and_is_retried(tmp_path, capsys):
    cfg = _config(tmp_path, algos=["ppo"])
    out = tmp_path / "out"
    bad = out / "ppo" / "TowerCrane-v0" / "seed1"
    (bad / "checkpoints").mkdir(parents=True)
    (bad / "config.yaml").write_text("algo: sac\n")  # a foreign run in the job's folder: its resume fails
    (bad / "checkpoints" / "model_64_steps.zip").write_bytes(b"not a model")
    assert _cli([cfg]) == 1
    printed = capsys.readouterr().out
    assert "1 done, 1 failed" in printed and "ValueError: --resume: algo 'ppo' differs" in printed
    assert _status(out) == {IDS[0]: "done", IDS[1]: "failed"}
    failed = json.loads((bad / "failed.json").read_text())
    assert failed["status"] == "failed" and failed["stage"] == "train" and "differs" in failed["error"]
    assert "Traceback" in failed["traceback"] and not (bad / "done.json").exists()
    good = out / "ppo" / "TowerCrane-v0" / "seed0" / "done.json"
    stamp = good.stat().st_mtime_ns

    # fix the cause and re-run: the finished job is skipped, the failed one now completes
    (bad / "config.yaml").unlink()
    (bad / "checkpoints" / "model_64_steps.zip").unlink()
    assert _cli([cfg]) == 0
    assert _status(out) == {IDS[0]: "skipped", IDS[1]: "done"}
    assert good.stat().st_mtime_ns == stamp and not (bad / "failed.json").exists()


def test_seeds_run_a_part_of_the_sweep_that_the_whole_config_then_skips(tmp_path, capsys):
    cfg = _config(tmp_path, algos=["ppo"])
    assert _cli([cfg, "--seeds", "1"]) == 0
    assert "(--seeds [1] of [0, 1])" in capsys.readouterr().out
    assert _status(tmp_path / "out") == {IDS[1]: "done"}
    whole = run_sweep(cfg, dry_run=True)
    assert {r["id"]: r["status"] for r in whole.records} == {IDS[0]: "to run (new)", IDS[1]: "skipped"}
    assert _cli([cfg, "--seeds", "1", "7"]) == 2
    assert "--seeds [7] not in the config's seeds [0, 1]" in capsys.readouterr().err


def test_ray_backend_with_stand_in_ray_resumes_partial_run_and_reports_lost_task(tmp_path, fake_ray):
    cfg_path = _config(tmp_path, algos=["ppo"])
    cfg = load_sweep_config(cfg_path)
    spec = job_specs(cfg)[0]
    # an interrupted run: half the budget, checkpointed, not exported
    train(replace(train_config(spec), timesteps=64, export_weights=None))
    fake = fake_ray("id", crash={IDS[1]})
    result = run_sweep(cfg, backend="ray", address="auto")
    assert fake.options == {"num_cpus": 1, "max_retries": 0} and fake.submitted == IDS[:2]
    assert result.exit_code == 1 and [r["status"] for r in result.records] == ["done", "failed"]
    done = result.records[0]
    assert done["train"]["resumed"] and done["train"]["num_timesteps"] == 128
    prov = json.loads((Path(spec["run_dir"]) / "provenance.json").read_text())
    assert [s["from_timesteps"] for s in prov["training"]] == [0, 64]
    assert "WorkerCrashedError" in result.records[1]["error"]
    lost = Path(job_specs(cfg)[1]["run_dir"])
    assert not lost.exists()  # the task never ran: nothing was written in its folder


@pytest.mark.parametrize(
    "change, message",
    [
        ({"algoz": ["ppo"]}, "unknown key(s) ['algoz']; valid keys are ['name', 'out', 'algos'"),
        ({"algos": ["ppo", "dqn"]}, "unknown algos ['dqn']; valid algos are ['ppo', 'sac']"),
        (
            {"envs": ["crane_rl/Crane-v9"]},
            "unknown envs ['crane_rl/Crane-v9']; valid envs are ['crane_rl/ShipCrane-v0'",
        ),
        ({"seeds": [0, 0]}, "duplicate seeds"),
        ({"seeds": [-1]}, "unknown seeds [-1]"),
        ({"residual": ["yes"]}, "unknown residual ['yes']"),
        ({"timesteps": 0}, "'timesteps' must be an integer >= 1"),
        ({"train_args": {"n_envz": 2}}, "train_args: unknown key 'n_envz'; valid keys are ["),
        ({"train_args": {"seed": 3}}, "'seed' is set by the sweep itself"),
        (
            {"train_args": {"n_envs": "two"}},
            "bad train_args (TrainConfig.n_envs must be an integer >= 1 or None, got 'two')",
        ),
        (
            {"train_args": {"residual_base": "my.zip"}},
            "TrainConfig.residual_base must be a built-in causal reference policy",
        ),
        ({"train_args": {"env_kwargs": {"episode_z": 2.0}}}, "cannot make crane_rl/TowerCrane-v0 with env_kwargs"),
        ({"algo_args": {"ppo": {"params": {"n_stepz": 64}}}}, "unknown hyperparameter key(s) ['n_stepz'] for ppo"),
        ({"algo_args": {"dqn": {}}}, "algo_args: unknown algo(s) ['dqn']"),
        ({"eval": {"suites": ["tower_nope"]}}, "unknown suites ['tower_nope']; valid suites are ["),
        ({"eval": {"suites": ["ship_quick"]}}, "suite 'ship_quick' is for crane_rl/ShipCrane-v0, which is not in envs"),
        ({"eval": {"suites": ["tower_quick"], "episodes": 99}}, "eval.episodes 99 is more than suite 'tower_quick'"),
        ({"eval": {"suite": ["tower_quick"]}}, "eval: unknown key(s) ['suite']; valid keys are ['suites', 'episodes']"),
    ],
)
def test_bad_config_is_refused_before_any_job(tmp_path, change, message):
    cfg = _config(tmp_path, **change)
    with pytest.raises(SweepError) as err:
        run_sweep(cfg)
    assert message in str(err.value)
    assert not (tmp_path / "out").exists()


def test_cli_errors_exit_2_and_start_nothing(tmp_path, capsys):
    assert _cli([_config(tmp_path, envs=["TowerCrane-v0"])]) == 2
    err = capsys.readouterr().err
    assert "unknown envs ['TowerCrane-v0']" in err and "no job was started" in err
    assert _cli([tmp_path / "missing.yaml"]) == 2
    assert "sweep config not found" in capsys.readouterr().err
    assert _cli([_config(tmp_path), "--address", "auto"]) == 2
    assert "--address is for --backend ray only" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_packaged_configs_are_valid_and_dry_run_lists_jobs(tmp_path, monkeypatch, capsys):
    example = load_sweep_config("example")
    assert len(job_specs(example)) == 2 * 2 * 3 * 2
    assert {s["id"]: s["suites"] for s in job_specs(example)}["sac-residual/ShipCrane-v0/seed2"] == [
        "ship_test",
        "ship_ood",
    ]
    monkeypatch.chdir(tmp_path)
    result = run_sweep("tiny", dry_run=True)
    assert result.exit_code == 0 and [r["status"] for r in result.records] == ["to run (new)"] * 4
    assert "4 jobs" in capsys.readouterr().out and not (tmp_path / "runs").exists()
    assert result.out == tmp_path / "runs" / "sweeps" / "tiny"


@pytest.mark.parametrize(
    ("name", "budget"),
    [
        ("campaign_ship_scratch_ppo", "1e7"),
        ("campaign_ship_scratch_ppo_gl099", "1e7"),
        ("campaign_ship_scratch_ppo_gl099", "1.5e7"),
        ("campaign_ship_scratch_ppo_gl099_ent", "1e7"),
        ("campaign_ship_scratch_ppo_gl099_ent", "1.5e7"),
    ],
)
def test_a_continued_campaign_config_keeps_its_entrys_recipe(name, budget):
    """A seed continued past its budget runs under its own config (a new fingerprint), a copy of its
    entry's: everything but the budget, the seeds, the name and the folder must stay the entry's."""
    entry, continued = load_sweep_config(name), load_sweep_config(f"{name}_{budget}")
    assert continued.timesteps == float(budget) and continued.out != entry.out
    assert continued.timesteps > entry.timesteps and set(continued.seeds) <= set(entry.seeds)
    for field in ("algos", "envs", "residual", "train_args", "algo_args", "suites", "episodes"):
        assert getattr(continued, field) == getattr(entry, field), field


def test_a_candidate_campaign_config_changes_one_knob_of_its_entry():
    """Entry 12 is entry 11 with GAE lambda 0.99 and nothing else changed but its name, its folder and
    two more seeds (it claims DPF's level, which needs 5)."""
    entry, candidate = (
        load_sweep_config("campaign_ship_scratch_ppo"),
        load_sweep_config("campaign_ship_scratch_ppo_gl099"),
    )
    assert candidate.train_args["params"] == {**entry.train_args["params"], "gae_lambda": 0.99}
    assert {k: v for k, v in candidate.train_args.items() if k != "params"} == {
        k: v for k, v in entry.train_args.items() if k != "params"
    }
    for field in ("algos", "envs", "residual", "timesteps", "algo_args", "suites", "episodes"):
        assert getattr(candidate, field) == getattr(entry, field), field
    assert candidate.seeds == [*entry.seeds, 3, 4]
    assert candidate.out != entry.out


@pytest.mark.parametrize(
    ("entry", "held", "repeat", "changed"),
    [
        ("campaign_tower_scratch_ppo_tuned", "campaign_tower_scratch_ppo_held4", 4, set()),
        ("campaign_ship_scratch_ppo_gl099_ent", "campaign_ship_scratch_ppo_held4", 4, {"timesteps"}),
    ],
)
def test_a_held_campaign_config_is_its_entrys_recipe_with_the_hold(entry, held, repeat, changed):
    """Candidates 19 and 20 are entries 18 and 14 with each decision held for K env steps: nothing else
    changes but their names, folders and seeds (the seed that chose K is left out), and for candidate 20 the
    budget its probe chose."""
    a, b = load_sweep_config(entry), load_sweep_config(held)
    assert b.train_args == {**a.train_args, "action_repeat": repeat}
    for field in {"algos", "envs", "residual", "timesteps", "algo_args", "suites", "episodes"} - changed:
        assert getattr(b, field) == getattr(a, field), field
    assert len(b.seeds) == 5 and 1 not in b.seeds and b.out != a.out


@pytest.mark.parametrize(
    ("name", "knob"),
    [
        # rl-zoo3's linear decay from the packaged 3e-4 (configs/hyperparams/ppo.yaml), which entry 12 runs at
        ("campaign_ship_scratch_ppo_gl099_lin", {"learning_rate": "lin_3e-4"}),
        # an entropy bonus instead of the packaged 0
        ("campaign_ship_scratch_ppo_gl099_ent", {"ent_coef": 0.01}),
    ],
)
def test_a_candidate_of_entry_12_changes_one_knob(name, knob):
    """Candidate entries 13 and 14 are entry 12 with one hyperparameter changed, nothing else but their
    names and folders."""
    entry, candidate = load_sweep_config("campaign_ship_scratch_ppo_gl099"), load_sweep_config(name)
    assert not set(knob) & set(entry.train_args["params"])
    assert candidate.train_args["params"] == {**entry.train_args["params"], **knob}
    assert {k: v for k, v in candidate.train_args.items() if k != "params"} == {
        k: v for k, v in entry.train_args.items() if k != "params"
    }
    for field in ("algos", "envs", "residual", "timesteps", "seeds", "algo_args", "suites", "episodes"):
        assert getattr(candidate, field) == getattr(entry, field), field
    assert candidate.out != entry.out


def test_ray_missing_is_a_clear_error(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)
    with pytest.raises(SweepError, match=r"pip install 'crane-rl\[ray\]'"):
        run_sweep(_config(tmp_path), backend="ray")
    assert not (tmp_path / "out").exists()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_unreachable_ray_address_is_refused_before_any_job(tmp_path):
    pytest.importorskip("ray")
    address = f"127.0.0.1:{_free_port()}"
    with pytest.raises(SweepError, match=f"cannot connect to Ray at '{address}'.*unreachable"):
        run_sweep(_config(tmp_path), backend="ray", address=address, connect_timeout=2)
    assert not (tmp_path / "out").exists()


def test_address_that_is_not_ray_times_out_with_clear_error(tmp_path):
    pytest.importorskip("ray")
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(8)
    held = []
    stop = threading.Event()

    def accept():  # accepts connections and never answers
        server.settimeout(0.2)
        while not stop.is_set():
            try:
                held.append(server.accept()[0])
            except OSError:
                pass

    thread = threading.Thread(target=accept, daemon=True)
    thread.start()
    address = f"127.0.0.1:{server.getsockname()[1]}"
    try:
        with pytest.raises(SweepError, match=f"cannot connect to Ray at '{address}'"):
            run_sweep(_config(tmp_path), backend="ray", address=address, connect_timeout=3)
    finally:
        stop.set()
        thread.join()
        for conn in held:
            conn.close()
        server.close()
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_ray_local_sweep_completes_then_skips(tmp_path):
    ray = pytest.importorskip("ray")
    cfg = _config(tmp_path)
    ray.init(address="local", num_cpus=2, include_dashboard=False, logging_level="ERROR")  # a new instance
    try:
        result = run_sweep(cfg, backend="ray")
        assert result.exit_code == 0 and [r["status"] for r in result.records] == ["done"] * 4
        assert {r["host"] for r in result.records} and all(r["pid"] for r in result.records)
        for r in result.records:
            assert Path(r["results"]["tower_quick"]["json"]).is_file()
        again = run_sweep(cfg, backend="ray")
        assert again.exit_code == 0 and [r["status"] for r in again.records] == ["skipped"] * 4
    finally:
        ray.shutdown()


@pytest.mark.parametrize(
    "base_file, env_id, sweep_name",
    [
        ("ppo_ship_scratch.yaml", "crane_rl/ShipCrane-v1", "campaign_ship_scratch_ppo_gl099_ent"),
        ("ppo_tower_scratch.yaml", "crane_rl/TowerCrane-v1", "campaign_tower_scratch_ppo"),
    ],
)
def test_a_study_base_is_its_campaign_recipe(base_file, env_id, sweep_name):
    """configs/hyperparams/ppo_{ship,tower}_scratch.yaml, the PPO studies' bases, are entry 14's and
    entry 5's sweep recipes (the packaged entry with the sweep's params), budget and env count aside."""
    sweep = load_sweep_config(sweep_name)
    base = load_hyperparams("ppo", env_id, files("crane_rl.configs") / "hyperparams" / base_file)
    recipe = load_hyperparams("ppo", env_id, overrides=sweep.train_args["params"])
    assert _without_budget(base) == _without_budget(recipe)
    assert (base["n_timesteps"], base["n_envs"]) == (sweep.timesteps, sweep.train_args["n_envs"])


def test_a_candidate_from_a_study_trains_its_trials_hyperparameters():
    """Candidate 18's sweep (the packaged entry with the sweep's params) is trial 13 of the tower PPO study,
    as the trial's own file records it, budget and env count aside: a typo in a copied float would
    otherwise train another recipe under the trial's name."""
    study = Path(__file__).resolve().parents[1] / "results" / "campaign" / "tune" / "ppo-TowerCrane-v1"
    sweep = load_sweep_config("campaign_tower_scratch_ppo_tuned")
    trial = load_hyperparams("ppo", "crane_rl/TowerCrane-v1", study / "trial13_hyperparams.yaml")
    recipe = load_hyperparams("ppo", "crane_rl/TowerCrane-v1", overrides=sweep.train_args["params"])
    assert _without_budget(trial) == _without_budget(recipe)
    assert trial["n_envs"] == sweep.train_args["n_envs"]


def _without_budget(hyperparams: dict) -> dict:
    """An rl-zoo3 entry without what a study or a sweep sets on its own: the budget and the env count."""
    return {k: v for k, v in hyperparams.items() if k not in ("n_timesteps", "n_envs")}

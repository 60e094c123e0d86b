"""Sweep jobs: one (algo, env, residual, seed) each; its spec, its state on disk, and running it.

A job trains (or resumes) through :func:`crane_rl.baselines.training.run_training` with the
TrainConfig its spec holds (``spec["train"]``, plain data), exports the weights-only model and
evaluates it on the job's suites. Its folder records each stage (``job.json``, ``train.json``,
``done.json`` or ``failed.json``), so a second sweep skips, resumes or re-evaluates it. The job's
process holds the folder's writer lock (:mod:`crane_rl.util.locks`; the trainer re-enters it), so
a re-run of a sweep whose driver was killed refuses a job that an old worker still runs.
"""

from __future__ import annotations

import contextlib
import dataclasses
import datetime as _dt
import hashlib
import json
import os
import socket
import time
import traceback
from pathlib import Path
from typing import Any

from crane_rl.baselines.runfiles import clear_run_folder, latest_checkpoint
from crane_rl.baselines.train_config import TrainConfig
from crane_rl.baselines.training import run_training
from crane_rl.evaluation.evaluate import evaluate
from crane_rl.evaluation.sweep.config import SweepConfig, merged_train_args, train_config_for
from crane_rl.scoring import metrics as M
from crane_rl.tasks.suites import load_suite
from crane_rl.util.atomic import write_file
from crane_rl.util.locks import LOCK_NAME, WriterLock

__all__ = [
    "identity",
    "job_specs",
    "job_state",
    "lost_record",
    "now",
    "read_json",
    "run_job",
    "train_config",
    "write_json",
]

DONE, FAILED, JOB, TRAINED, LOG = "done.json", "failed.json", "job.json", "train.json", "sweep.log"
_KEEP_ON_RESTART = (JOB, LOG, LOCK_NAME)


def _fingerprint(data: dict) -> str:
    return hashlib.sha256(json.dumps(data, sort_keys=True, default=str).encode()).hexdigest()[:16]


def job_specs(cfg: SweepConfig) -> list[dict]:
    """One plain-data spec per (algo, env, residual, seed), in the config's order (picklable for workers)."""
    suite_env = {s: load_suite(s).env_id for s in cfg.suites}
    specs = []
    for algo in cfg.algos:
        args = merged_train_args(cfg, algo)
        for env_id in cfg.envs:
            env_name = env_id.split("/")[-1].replace(":", "-")
            suites = [s for s in cfg.suites if suite_env[s] == env_id]
            for residual in cfg.residual:
                label = f"{algo}{'-residual' if residual else ''}"
                for seed in cfg.seeds:
                    job_id = f"{label}/{env_name}/seed{seed}"
                    run_dir = cfg.out / label / env_name / f"seed{seed}"
                    train_fp = _fingerprint(
                        {
                            "algo": algo,
                            "env": env_id,
                            "residual": residual,
                            "seed": seed,
                            "timesteps": cfg.timesteps,
                            "train_args": args,
                        }
                    )
                    eval_fp = _fingerprint({"suites": suites, "episodes": cfg.episodes})
                    train = train_config_for(cfg, algo, env_id, residual, seed, run_dir, run_dir / "weights")
                    specs.append(
                        {
                            "id": job_id,
                            "sweep": cfg.name,
                            "algo": algo,
                            "env": env_id,
                            "residual": residual,
                            "seed": seed,
                            "label": label,
                            "run_dir": str(run_dir),
                            "weights_dir": str(run_dir / "weights"),
                            "train": train.to_dict(),
                            "suites": suites,
                            "episodes": cfg.episodes,
                            "eval_out": str(cfg.out / "eval"),
                            "train_fingerprint": train_fp,
                            "eval_fingerprint": eval_fp,
                        }
                    )
    return specs


def read_json(path: Path) -> dict | None:
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def write_json(path: Path, data: dict) -> None:
    write_file(Path(path), json.dumps(data, indent=2, default=str) + "\n")


def job_state(spec: dict) -> str:
    """``done`` (skip), ``eval`` (trained, evaluation missing or changed), ``resume`` (partial run),
    ``new``, or ``conflict`` (the folder holds a job with other training settings)."""
    run_dir = Path(spec["run_dir"])
    for marker in (JOB, TRAINED, DONE):
        data = read_json(run_dir / marker)
        if data is not None and data.get("train_fingerprint") not in (None, spec["train_fingerprint"]):
            return "conflict"
    done = read_json(run_dir / DONE)
    if done is not None and done.get("eval_fingerprint") == spec["eval_fingerprint"]:
        return "done"
    if read_json(run_dir / TRAINED) is not None and (Path(spec["weights_dir"]) / "model.json").is_file():
        return "eval"
    if (run_dir / "config.yaml").is_file():
        return "resume"
    return "new"


def now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def identity(spec: dict) -> dict:
    return {
        k: spec[k]
        for k in ("id", "sweep", "algo", "env", "residual", "seed", "run_dir", "train_fingerprint", "eval_fingerprint")
    }


def train_config(spec: dict) -> TrainConfig:
    """The job's TrainConfig (from the plain data of its spec)."""
    return TrainConfig.from_dict(spec["train"])


def _train_stage(spec: dict) -> dict:
    run_dir = Path(spec["run_dir"])
    marker = read_json(run_dir / TRAINED)
    if (
        marker is not None
        and marker.get("train_fingerprint") == spec["train_fingerprint"]
        and (Path(spec["weights_dir"]) / "model.json").is_file()
    ):
        return {**marker, "skipped": True}
    config = train_config(spec)
    resumed = False
    if (run_dir / "config.yaml").exists():
        if latest_checkpoint(run_dir) is not None:
            config = dataclasses.replace(config, resume=True)
            resumed = True
        else:
            clear_run_folder(run_dir, keep=_KEEP_ON_RESTART)  # never checkpointed: start it again
    t0 = time.perf_counter()
    result = run_training(config)
    info = {
        "train_fingerprint": spec["train_fingerprint"],
        "num_timesteps": int(result.num_timesteps),
        "env_steps_per_s": round(float(result.steps_per_s), 1),
        "wall_s": round(time.perf_counter() - t0, 2),
        "resumed": resumed,
        "model": str(run_dir / "model.zip"),
        "weights": spec["weights_dir"],
        "finished_utc": now(),
    }
    write_json(run_dir / TRAINED, info)
    return {**info, "skipped": False}


def _eval_stage(spec: dict) -> tuple[dict, dict]:
    results, timings = {}, {}
    for suite in spec["suites"]:
        t0 = time.perf_counter()
        r = evaluate(
            spec["weights_dir"],
            suite,
            episodes=spec["episodes"],
            workers=1,
            out_dir=spec["eval_out"],
            label=spec["label"],
            seed_label=int(spec["seed"]),
            progress=False,
            force=True,  # the job owns its rows: a changed evaluation setting replaces them
            command=f"crane-rl sweep {spec['sweep']} ({spec['id']})",
        )
        timings[suite] = round(time.perf_counter() - t0, 2)
        agg = r.summary["aggregate"].get(M.SCORE_METRIC, {})
        results[suite] = {
            "json": str(r.json_path),
            "csv": str(r.csv_path),
            "complete": r.summary["complete"],
            "n_episodes": r.summary["n_episodes"],
            M.SCORE_METRIC: agg,
        }
    return results, timings


def run_job(spec: dict) -> dict:
    """Run one job (train or resume, export weights, evaluate) and return its record.

    Never raises for a failed job (except KeyboardInterrupt, recorded then re-raised): the
    exception text goes into the record and ``failed.json``.
    """
    run_dir = Path(spec["run_dir"])
    t0 = time.perf_counter()
    record: dict[str, Any] = {
        **identity(spec),
        "started_utc": now(),
        "host": socket.gethostname(),
        "pid": os.getpid(),
        "log": str(run_dir / LOG),
    }
    stage = "setup"
    lock = WriterLock(run_dir / LOCK_NAME, f"sweep job folder {run_dir}")
    try:
        lock.acquire()
    except Exception as exc:  # noqa: BLE001 - another worker holds the job: recorded, its files untouched
        return {
            **record,
            "status": "failed",
            "stage": stage,
            "finished_utc": now(),
            "error": f"{type(exc).__name__}: {exc}",
            "timings": {"total_s": round(time.perf_counter() - t0, 2)},
        }
    try:
        run_dir.mkdir(parents=True, exist_ok=True)
        for stale in (DONE, FAILED):  # a done.json here has other eval settings; this attempt replaces both
            (run_dir / stale).unlink(missing_ok=True)
        write_json(run_dir / JOB, {**identity(spec), "spec": spec, "started_utc": record["started_utc"]})
        with (
            open(run_dir / LOG, "a", buffering=1) as log,
            contextlib.redirect_stdout(log),
            contextlib.redirect_stderr(log),
        ):
            print(f"=== {now()} crane-rl sweep job {spec['id']} (pid {os.getpid()})")
            stage = "train"
            trained = _train_stage(spec)
            stage = "eval"
            results, eval_s = _eval_stage(spec)
        total = round(time.perf_counter() - t0, 2)
        record.update(
            status="done",
            finished_utc=now(),
            timings={"train_s": 0.0 if trained["skipped"] else trained["wall_s"], "eval_s": eval_s, "total_s": total},
            train={
                k: trained[k]
                for k in ("num_timesteps", "env_steps_per_s", "wall_s", "resumed", "skipped", "model", "weights")
            },
            results=results,
        )
        write_json(run_dir / DONE, record)
        return record
    except BaseException as exc:  # noqa: BLE001 - every failure is recorded
        interrupted = isinstance(exc, KeyboardInterrupt)
        record.update(
            status="interrupted" if interrupted else "failed",
            stage=stage,
            finished_utc=now(),
            error=f"{type(exc).__name__}: {str(exc) or 'the job was interrupted'}",
            traceback=traceback.format_exc(),
            timings={"total_s": round(time.perf_counter() - t0, 2)},
        )
        with contextlib.suppress(OSError):
            write_json(run_dir / FAILED, record)
        if interrupted or not isinstance(exc, (Exception, SystemExit)):
            raise
        return record
    finally:
        lock.release()


def lost_record(spec: dict, status: str, error: str) -> dict:
    """A job whose worker did not return (crashed, cancelled, interrupted): recorded by the driver."""
    record = {
        **identity(spec),
        "status": status,
        "error": error,
        "finished_utc": now(),
        "log": str(Path(spec["run_dir"]) / LOG),
    }
    failed = Path(spec["run_dir"]) / FAILED
    if failed.parent.is_dir() and not failed.exists():  # the worker's own record, if any, is more precise
        with contextlib.suppress(OSError):
            write_json(failed, record)
    return record

"""``run_sweep``: validate, skip what is done, run the rest on a backend, print and write the summary.

Pre-flight: before any job starts, each distinct (env id, env kwargs) of the jobs to run is built
and reset once here, so bad env kwargs (``{"episode_s": -1}``) fail the sweep with the jobs named
instead of failing every job after its run folder was made.
"""

from __future__ import annotations

import contextlib
import json
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym

from crane_rl.evaluation.sweep import backends
from crane_rl.evaluation.sweep.config import SweepConfig, SweepError, load_sweep_config
from crane_rl.evaluation.sweep.jobs import (
    DONE,
    FAILED,
    JOB,
    identity,
    job_specs,
    job_state,
    lost_record,
    now,
    read_json,
    write_json,
)
from crane_rl.scoring import metrics as M

__all__ = ["SweepResult", "preflight_envs", "run_sweep", "summary_table"]


def _interrupted_record(spec: dict, since: str) -> dict:
    """An unfinished job of an interrupted sweep: the job's own record if it wrote one in this sweep,
    else interrupted (it had started) or not run."""
    run_dir = Path(spec["run_dir"])
    own = read_json(run_dir / FAILED)
    if own is not None and str(own.get("started_utc", "")) >= since and own.get("status") in ("failed", "interrupted"):
        return own
    job = read_json(run_dir / JOB)
    if job is not None and str(job.get("started_utc", "")) >= since:
        return lost_record(spec, "interrupted", "KeyboardInterrupt: the sweep was interrupted")
    return {**identity(spec), "status": "not run", "error": "not started: the sweep was interrupted"}


@dataclass
class SweepResult:
    name: str
    out: Path
    records: list[dict]
    interrupted: bool = False
    backend: str = "local"
    wall_s: float = 0.0
    dry_run: bool = False

    def count(self, status: str) -> int:
        return sum(r["status"] == status for r in self.records)

    @property
    def ok(self) -> bool:
        if self.dry_run:
            return True
        return not self.interrupted and all(r["status"] in ("done", "skipped") for r in self.records)

    @property
    def exit_code(self) -> int:
        return 130 if self.interrupted else (0 if self.ok else 1)


def preflight_envs(specs: list[dict]) -> None:
    """Build and reset every distinct env of ``specs`` (module docstring); SweepError naming the jobs."""
    groups: dict[str, list[dict]] = {}
    for spec in specs:
        key = json.dumps([spec["env"], spec["train"].get("env_kwargs") or {}], sort_keys=True, default=str)
        groups.setdefault(key, []).append(spec)
    for key, members in groups.items():
        env_id, kwargs = json.loads(key)
        env = None
        try:
            env = gym.make(env_id, **kwargs)
            env.reset(seed=0)
        except Exception as exc:  # noqa: BLE001 - any failure here is the config's
            raise SweepError(
                f"pre-flight: {env_id} with env_kwargs {kwargs} fails to build or reset "
                f"({type(exc).__name__}: {exc}); jobs {[m['id'] for m in members][:5]}; no job was started"
            ) from None
        finally:
            if env is not None:
                env.close()


def _fmt_s(v) -> str:
    return "-" if v is None else f"{v:.1f}"


def summary_table(records: list[dict]) -> str:
    rows = [("job", "status", "train_s", "eval_s", "total_s", "result")]
    for r in records:
        t = r.get("timings") or {}
        eval_s = sum((t.get("eval_s") or {}).values()) if isinstance(t.get("eval_s"), dict) else None
        if r["status"] in ("done", "skipped"):
            parts = [
                f"{s} {M.SCORE_METRIC} median {v.get(M.SCORE_METRIC, {}).get('median', float('nan')):.3f}"
                for s, v in (r.get("results") or {}).items()
            ]
            result = "; ".join(parts) or "trained (no eval suite)"
        elif r["status"] in ("failed", "interrupted"):
            failed = Path(r["run_dir"]) / FAILED
            result = f"{r.get('error', '')}"[:160] + (f" [{failed}]" if failed.is_file() else "")
        else:
            result = r.get("error", "")
        rows.append((r["id"], r["status"], _fmt_s(t.get("train_s")), _fmt_s(eval_s), _fmt_s(t.get("total_s")), result))
    widths = [max(len(row[i]) for row in rows) for i in range(5)]
    return "\n".join("  ".join(c.ljust(w) for c, w in zip(row[:5], widths)) + "  " + row[5] for row in rows)


def run_sweep(
    config: str | os.PathLike | dict | SweepConfig,
    *,
    backend: str = "local",
    workers: int | None = None,
    address: str | None = None,
    cpus_per_job: int = 1,
    connect_timeout: float = 15.0,
    dry_run: bool = False,
    seeds: list[int] | None = None,
    stream=None,
) -> SweepResult:
    """Validate ``config``, connect the backend, run the jobs not yet done, print and return the summary.

    ``seeds`` runs only the jobs of those seeds (each must be one of the config's): a sweep split
    across machines or sessions, whose jobs keep the folders and fingerprints of the whole config, so
    the whole config later skips them as done. Everything that can be checked (config, conflicting
    earlier runs, Ray address) is checked before any job starts and raises :class:`SweepError`.
    Failed jobs do not stop the others.
    """
    stream = stream or sys.stdout
    t_start, since = time.perf_counter(), now()

    def say(text: str) -> None:
        print(text, file=stream, flush=True)

    if backend not in backends.BACKENDS:
        raise SweepError(f"unknown backend {backend!r}; valid backends are {list(backends.BACKENDS)}")
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise SweepError(f"--workers must be >= 1, got {workers!r}")
    if not isinstance(cpus_per_job, int) or cpus_per_job < 1:
        raise SweepError(f"--cpus-per-job must be >= 1, got {cpus_per_job!r}")
    if address is not None and backend != "ray":
        raise SweepError("--address is for --backend ray only")
    cfg = config if isinstance(config, SweepConfig) else load_sweep_config(config)
    specs = job_specs(cfg)
    if seeds is not None:
        unknown = sorted(set(seeds) - set(cfg.seeds))
        if unknown:
            raise SweepError(f"--seeds {unknown} not in the config's seeds {cfg.seeds}")
        specs = [s for s in specs if s["seed"] in seeds]
    states = {s["id"]: job_state(s) for s in specs}
    conflicts = [s for s in specs if states[s["id"]] == "conflict"]
    if conflicts:
        raise SweepError(
            f"{len(conflicts)} job folder(s) in {cfg.out} hold runs with other training settings "
            f"(algo, env, seed, timesteps or train_args changed): "
            f"{[s['run_dir'] for s in conflicts][:5]}; choose a new 'out' or delete those folders"
        )
    todo = [s for s in specs if states[s["id"]] != "done"]
    preflight_envs(todo)
    n = {k: sum(v == k for v in states.values()) for k in ("done", "new", "resume", "eval")}
    grid = (
        f"{len(cfg.algos)} algo(s) x {len(cfg.envs)} env(s) x {len(cfg.residual)} residual setting(s) x "
        f"{len(cfg.seeds) if seeds is None else len(set(seeds))} seed(s)"
        + ("" if seeds is None else f" (--seeds {sorted(set(seeds))} of {cfg.seeds})")
    )
    say(f"crane-rl sweep {cfg.name}: {len(specs)} jobs ({grid}) -> {cfg.out}")
    say(
        f"  already done: {n['done']}; to run: {len(todo)} (new {n['new']}, resume training {n['resume']}, "
        f"evaluation only {n['eval']})"
    )
    no_suite = sorted({s["env"] for s in specs if not s["suites"]})
    if no_suite:
        say(f"  no eval suite for {no_suite}: those jobs train only")

    ray, started_ray = None, False
    if todo and not dry_run and backend == "ray":
        address = address or "auto"
        ray, started_ray = backends.connect_ray(
            address, num_cpus=workers, timeout=connect_timeout, cpus_per_job=cpus_per_job
        )
        say(
            f"  backend: ray at {address!r} ({ray.cluster_resources().get('CPU', 0):g} CPUs), "
            f"{cpus_per_job} CPU(s) per job"
        )
    elif todo and not dry_run:
        workers = workers or 1
        say(f"  backend: local, {min(workers, len(todo))} worker process(es)")

    records: dict[str, dict] = {}
    for s in specs:
        if states[s["id"]] == "done":
            records[s["id"]] = {**(read_json(Path(s["run_dir"]) / DONE) or identity(s)), "status": "skipped"}
    if dry_run:
        for s in todo:
            records[s["id"]] = {**identity(s), "status": f"to run ({states[s['id']]})"}
        say(summary_table([records[s["id"]] for s in specs]))
        return SweepResult(cfg.name, cfg.out, [records[s["id"]] for s in specs], backend=backend, dry_run=True)

    completed = 0
    interrupted = False
    if todo:
        cfg.out.mkdir(parents=True, exist_ok=True)
        write_json(
            cfg.out / "sweep.json",
            {
                "name": cfg.name,
                "source": cfg.source,
                "config": cfg.raw,
                "out": str(cfg.out),
                "jobs": [s["id"] for s in specs],
                "written_utc": now(),
            },
        )

        def report(record: dict) -> None:
            nonlocal completed
            completed += 1
            records[record["id"]] = record
            t = record.get("timings") or {}
            detail = (
                f"in {_fmt_s(t.get('total_s'))} s" if record["status"] == "done" else f"{record.get('error', '')}"[:200]
            )
            say(f"  [{completed}/{len(todo)}] {record['id']}: {record['status']} {detail}")

        try:
            if backend == "ray":
                ok = backends.run_ray(ray, todo, cpus_per_job, workers, report)
            else:
                ok = backends.run_local(todo, workers, report)
            interrupted = not ok
        finally:
            if started_ray:
                with contextlib.suppress(Exception):
                    ray.shutdown()

    if interrupted:
        for s in todo:
            if s["id"] not in records:
                records[s["id"]] = _interrupted_record(s, since)
    ordered = [records.get(s["id"]) or {**identity(s), "status": "not run", "error": "no result"} for s in specs]
    result = SweepResult(
        cfg.name,
        cfg.out,
        ordered,
        interrupted=interrupted,
        backend=backend,
        wall_s=round(time.perf_counter() - t_start, 2),
    )
    table = summary_table(ordered)
    counts = {k: result.count(k) for k in ("done", "skipped", "failed", "interrupted", "not run") if result.count(k)}
    say("")
    say(table)
    say(f"sweep {cfg.name}: " + ", ".join(f"{v} {k}" for k, v in counts.items()) + f" in {result.wall_s:.1f} s")
    if cfg.out.is_dir():
        write_json(
            cfg.out / "summary.json",
            {
                "name": cfg.name,
                "backend": backend,
                "wall_s": result.wall_s,
                "interrupted": interrupted,
                "counts": counts,
                "jobs": ordered,
                "written_utc": now(),
            },
        )
    if not result.ok:
        say("re-run the same command to retry the failed or interrupted jobs (finished ones are skipped)")
    return result

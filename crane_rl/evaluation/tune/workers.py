"""Workers: processes that run trials against the shared study until it holds the target of finished ones.

One worker runs in this process, several in a local ``spawn`` pool (they die with it) or as Ray tasks
of one CPU on the cluster ``crane-rl sweep`` connects to; each returns, or raises after 3 failed
trials in a row, and the driver collects the errors.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from crane_rl.evaluation.sweep.backends import connect_ray
from crane_rl.evaluation.tune.objective import LOG, make_objective
from crane_rl.evaluation.tune.outputs import export_study, value_name
from crane_rl.evaluation.tune.study import (
    import_optuna,
    make_pruner,
    make_sampler,
    objective_of,
    open_study,
    trial_counts,
)
from crane_rl.util.lifetime import die_with_parent

__all__ = ["MAX_CONSECUTIVE_FAILURES", "run_pool", "run_ray", "run_worker"]

#: a worker stops after this many failed trials in a row (a systematic error would fail them all)
MAX_CONSECUTIVE_FAILURES = 3


def run_worker(spec: dict) -> dict:
    """One worker: trials against the shared study until it holds ``spec["trials"]`` finished ones.

    Before each trial, stale running trials are failed (and re-queued); while the running trials
    of other workers would reach the target, it waits for them instead of starting one more."""
    optuna = import_optuna()
    settings, worker = spec["settings"], int(spec.get("worker", 0))
    study = open_study(spec["storage"], spec["study_name"], settings, heartbeat=spec["heartbeat"], create=False)
    study.sampler = make_sampler(settings, worker, len(study.trials))
    study.pruner = make_pruner(settings, spec["pruner_startup"], spec["pruner_warmup_evals"])
    objective = make_objective(settings, Path(spec["out"]), spec.get("verbose", 1))
    ran: list[int] = []
    failures = 0
    waiting = False

    def done(study, trial) -> None:
        nonlocal failures
        ran.append(trial.number)
        failures = failures + 1 if trial.state == optuna.trial.TrialState.FAIL else 0
        c = trial_counts(study)
        if trial.state == optuna.trial.TrialState.COMPLETE:
            at = f"at {trial.user_attrs.get('objective_num_timesteps')} steps"
            if objective_of(settings) == "tail":
                at = f"best {trial.user_attrs.get('best_iqm_score', float('nan')):.4f} {at}"
            what = f"{value_name(settings)} {trial.value:.4f} ({at})"
        elif trial.state == optuna.trial.TrialState.PRUNED:
            what = f"at {trial.user_attrs.get('pruned_at_steps')} env steps"
        else:
            what = trial.user_attrs.get("error") or trial.system_attrs.get("fail_reason", "")
        duration = trial.duration.total_seconds() if trial.duration else float("nan")
        print(
            f"crane-rl tune {spec['study_name']}: trial {trial.number} {trial.state.name.lower()} {what} in "
            f"{duration:.0f} s [{c['finished']}/{spec['trials']} finished]",
            flush=True,
        )
        with contextlib.suppress(Exception):  # the outputs are rewritten at the end in any case
            export_study(study, Path(spec["out"]), spec.get("command"))

    while True:
        optuna.storages.fail_stale_trials(study)
        c = trial_counts(study)
        if c["finished"] >= spec["trials"]:
            break
        if c["finished"] + c.get("RUNNING", 0) >= spec["trials"]:
            if not waiting:
                print(f"crane-rl tune: worker {worker} waits for {c.get('RUNNING', 0)} running trial(s)", flush=True)
            waiting = True
            time.sleep(min(spec["heartbeat"], 5))
            continue
        waiting = False
        study.optimize(objective, n_trials=1, catch=(Exception,), callbacks=[done])
        if failures >= MAX_CONSECUTIVE_FAILURES:
            last = study.trials[ran[-1]] if ran else None
            raise RuntimeError(
                f"worker {worker} stopped after {failures} failed trials in a row; the last, trial "
                f"{ran[-1]}: {last.user_attrs.get('error') if last else ''} (see its {LOG})"
            )
    return {"worker": worker, "trials": ran}


def run_pool(spec: dict, workers: int) -> list[str]:
    """``workers`` spawn processes (they die with this one); the errors of those that stopped early."""
    errors = []
    pool = ProcessPoolExecutor(
        max_workers=workers, mp_context=mp.get_context("spawn"), initializer=die_with_parent, initargs=(os.getpid(),)
    )
    try:
        futures = [pool.submit(run_worker, {**spec, "worker": i}) for i in range(workers)]
        for fut in as_completed(futures):
            try:
                fut.result()
            except Exception as exc:  # noqa: BLE001 - a worker's error is reported, the others go on
                errors.append(f"{type(exc).__name__}: {exc}")
    except KeyboardInterrupt:
        for proc in list(getattr(pool, "_processes", {}).values()):
            with contextlib.suppress(Exception):
                proc.terminate()
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)
    return errors


def run_ray(spec: dict, workers: int, address: str | None, connect_timeout: float) -> list[str]:
    """``workers`` Ray tasks (one CPU each) on the cluster ``crane-rl sweep`` would use."""
    address = address or "auto"
    ray, started = connect_ray(address, num_cpus=workers, timeout=connect_timeout, cpus_per_job=1)
    errors = []
    try:
        task = ray.remote(num_cpus=1, max_retries=0)(run_worker)
        for ref in [task.remote({**spec, "worker": i}) for i in range(workers)]:
            try:
                ray.get(ref)
            except Exception as exc:  # noqa: BLE001 - RayTaskError, WorkerCrashedError, ...
                errors.append(f"{type(exc).__name__}: {exc}")
    finally:
        if started:
            with contextlib.suppress(Exception):
                ray.shutdown()
    return errors

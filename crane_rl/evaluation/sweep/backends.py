"""Where sweep jobs run: a local ``spawn`` process pool, or one Ray task per job.

Each backend calls ``report(record)`` as jobs finish and returns False when interrupted (the
driver then records the unfinished jobs). Ray is optional (``pip install 'crane-rl[ray]'``) and
imported only when its backend is chosen.
"""

from __future__ import annotations

import contextlib
import json
import multiprocessing as mp
import os
import queue
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed, wait
from pathlib import Path
from typing import Any

from crane_rl.evaluation.sweep.config import SweepError
from crane_rl.evaluation.sweep.jobs import lost_record, run_job
from crane_rl.util.lifetime import die_with_parent

__all__ = ["BACKENDS", "connect_ray", "run_local", "run_ray"]

BACKENDS = ("local", "ray")


def run_local(specs: list[dict], workers: int, report: Callable[[dict], None]) -> bool:
    """Run ``specs`` in a spawn process pool; ``report`` each finished job's record. False if interrupted
    (the unfinished jobs are then recorded by the caller). The workers die with this process
    (:func:`~crane_rl.util.lifetime.die_with_parent`): a killed driver leaves no trainer behind."""
    pool = ProcessPoolExecutor(
        max_workers=min(workers, len(specs)),
        mp_context=mp.get_context("spawn"),
        initializer=die_with_parent,
        initargs=(os.getpid(),),
    )
    futures = {pool.submit(run_job, s): s for s in specs}
    try:
        for fut in as_completed(futures):
            spec = futures[fut]
            try:
                record = fut.result()
            except Exception as exc:  # noqa: BLE001 - the worker died (BrokenProcessPool) or could not pickle
                record = lost_record(
                    spec,
                    "failed",
                    f"{type(exc).__name__}: {exc} (the worker process did not return; see the job's sweep.log)",
                )
            report(record)
    except KeyboardInterrupt:
        for fut in futures:
            fut.cancel()  # the queued ones
        running = [f for f in futures if not f.done()]
        procs = list(getattr(pool, "_processes", {}).values())
        with contextlib.suppress(KeyboardInterrupt):  # a second Ctrl-C only skips the grace period
            # running jobs record themselves (failed.json, status interrupted) on their own KeyboardInterrupt:
            # a terminal's Ctrl-C reaches them too; otherwise forward it, then give them a few seconds
            wait(running, timeout=2)
            for proc in procs:
                if proc.is_alive() and running:
                    with contextlib.suppress(Exception):
                        os.kill(proc.pid, signal.SIGINT)
            wait(running, timeout=8)
        pool.shutdown(wait=False, cancel_futures=True)
        for proc in procs:
            with contextlib.suppress(Exception):
                proc.terminate()
        return False
    pool.shutdown(wait=True)
    return True


def _import_ray():
    try:
        import ray
    except ImportError as exc:
        raise SweepError(
            "--backend ray needs Ray, an optional extra: pip install 'crane-rl[ray]' "
            f"(or pip install 'ray[default]>=2.9'); import failed: {exc}"
        ) from None
    return ray


def _host_port(address: str) -> tuple[str, int] | None:
    """(host, port) to probe for a Ray address, or None when it names no TCP endpoint."""
    text, default = address, 6379
    if text.startswith("ray://"):
        text, default = text[len("ray://") :], 10001
    text = text.split("/")[0]
    if not text:
        return None
    if text.startswith("["):  # [v6]:port
        host, _, rest = text[1:].partition("]")
        port = rest.lstrip(":")
    else:
        host, sep, port = text.rpartition(":")
        if not sep:
            host, port = text, ""
    try:
        return host, int(port) if port else default
    except ValueError:
        raise SweepError(f"Ray address {address!r} is not HOST:PORT, ray://HOST:PORT, 'auto' or 'local'") from None


_PROBE_SCRIPT = r"""
import json, sys
import ray
print("imported", flush=True)
try:
    ray.init(address=sys.argv[1], logging_level="ERROR", log_to_driver=False)
    out = {"ok": True, "cpus": ray.cluster_resources().get("CPU", 0)}
except Exception as exc:
    out = {"ok": False, "error": f"{type(exc).__name__}: {exc}"}
print(json.dumps(out), flush=True)
"""


def _tcp_probe(address: str, timeout: float) -> None:
    hp = _host_port(address)
    if hp is None:
        return
    try:
        with socket.create_connection(hp, timeout=timeout):
            pass
    except OSError as exc:
        raise SweepError(
            f"cannot connect to Ray at {address!r}: {hp[0]}:{hp[1]} is unreachable within "
            f"{timeout:g} s ({exc}); is the cluster running (ray start --head) and the address "
            "right?"
        ) from None


def _connect_probe(address: str, timeout: float) -> dict:
    """``ray.init(address)`` in a throw-away process, killed after ``timeout`` s (ray.init itself may wait
    a minute or more for an address that accepts connections but is no Ray cluster)."""
    proc = subprocess.Popen(
        [sys.executable, "-c", _PROBE_SCRIPT, address],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        stdin=subprocess.DEVNULL,
        text=True,
    )
    lines: queue.Queue = queue.Queue()
    reader = threading.Thread(target=lambda: [lines.put(line) for line in proc.stdout] + [lines.put(None)], daemon=True)
    reader.start()
    try:
        deadline = None
        while True:
            left = 120.0 if deadline is None else deadline - time.monotonic()  # ray's import is not timed
            try:
                line = lines.get(timeout=max(left, 0.01))
            except queue.Empty:
                raise SweepError(
                    f"cannot connect to Ray at {address!r}: no answer within {timeout:g} s "
                    "(--connect-timeout); is it a running Ray cluster's GCS (HOST:6379) or Ray "
                    "Client (ray://HOST:10001) address?"
                ) from None
            if line is None:
                raise SweepError(
                    f"cannot connect to Ray at {address!r}: the connection check exited with code {proc.wait()}"
                )
            if line.strip() == "imported":
                deadline = time.monotonic() + timeout
                continue
            try:
                answer = json.loads(line)
            except ValueError:
                continue
            if not answer.get("ok"):
                raise SweepError(f"cannot connect to Ray at {address!r}: {answer.get('error')}")
            return answer
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait()


def connect_ray(address: str = "auto", *, num_cpus: int | None = None, timeout: float = 15.0, cpus_per_job: int = 1):
    """Connect to (or for ``local`` start) Ray; returns (ray module, whether this call initialised it).

    Before ``ray.init`` here, a wrong address fails fast with a clear error: a TCP connection to
    the address (the GCS or Ray Client port), then a ``ray.init`` in a separate process that is
    killed unless it connects within ``timeout`` seconds. A Ray already initialised in this
    process is used as it is.
    """
    ray = _import_ray()
    if ray.is_initialized():
        return ray, False
    kwargs: dict[str, Any] = {"logging_level": "WARNING"}
    if address == "local":
        kwargs.update(num_cpus=num_cpus, include_dashboard=False)
    else:
        target, via = address, ""
        if address == "auto":  # what ray.init resolves 'auto' to: RAY_ADDRESS, else the latest `ray start`
            target, via = os.environ.get("RAY_ADDRESS"), " (from RAY_ADDRESS)"
            tmp = os.environ.get("RAY_TMPDIR") or os.environ.get("TMPDIR") or "/tmp"  # as ray's own lookup
            latest = Path(tmp) / "ray" / "ray_current_cluster"
            if not target and latest.is_file():
                target = latest.read_text().strip() or None
                via = f" (the latest `ray start` cluster, recorded in {latest}; it may have stopped)"
        try:
            if target:
                _tcp_probe(target, timeout)
            _connect_probe(address, timeout)
        except SweepError as exc:
            raise SweepError(
                f"{exc}{' [auto: ' + target + via + ']' if address == 'auto' and target else ''}"
            ) from None
    try:
        ray.init(address=address, **kwargs)
    except Exception as exc:  # noqa: BLE001 - ConnectionError, AuthenticationError, ...
        raise SweepError(f"cannot connect to Ray at {address!r}: {type(exc).__name__}: {exc}") from None
    cpus = ray.cluster_resources().get("CPU", 0)
    if cpus < cpus_per_job:
        ray.shutdown()
        raise SweepError(f"the Ray cluster at {address!r} has {cpus:g} CPUs; a job needs {cpus_per_job}")
    return ray, True


def run_ray(
    ray, specs: list[dict], cpus_per_job: int, max_in_flight: int | None, report: Callable[[dict], None]
) -> bool:
    task = ray.remote(num_cpus=cpus_per_job, max_retries=0)(run_job)
    pending = list(specs)
    in_flight: dict[Any, dict] = {}
    cap = max_in_flight or len(specs)
    try:
        while pending or in_flight:
            while pending and len(in_flight) < cap:
                spec = pending.pop(0)
                in_flight[task.remote(spec)] = spec
            done, _ = ray.wait(list(in_flight), num_returns=1, timeout=1.0)  # returns to Python: Ctrl-C works
            for ref in done:
                spec = in_flight.pop(ref)
                try:
                    record = ray.get(ref)
                except Exception as exc:  # noqa: BLE001 - RayTaskError, WorkerCrashedError, ...
                    record = lost_record(spec, "failed", f"{type(exc).__name__}: {exc}")
                report(record)
    except KeyboardInterrupt:
        with contextlib.suppress(KeyboardInterrupt):  # a second Ctrl-C only skips the grace period
            for ref in in_flight:  # a KeyboardInterrupt in the task: it records itself (failed.json)
                with contextlib.suppress(Exception):
                    ray.cancel(ref)
            ray.wait(list(in_flight), num_returns=len(in_flight), timeout=10)
        for ref in in_flight:
            with contextlib.suppress(Exception):
                ray.cancel(ref, force=True)
        return False
    return True

"""``crane-rl evaluate POLICY --suite NAME``: run a policy on every scenario of a frozen suite.

Usage::

    crane-rl evaluate POLICY --suite NAME [--episodes N] [--workers W] [--out DIR]
                             [--label NAME] [--seed-label N] [--no-progress] [--allow-pickle]

``POLICY`` is anything :func:`crane_rl.baselines.make_policy` builds: ``zero``, ``dpf``,
``dpf-tuned``, a weights-only model folder (``model.json``; ``crane-rl export-weights``), a saved
SB3 model (a ``model.zip`` or its run folder) or ``module:factory``. A saved SB3 model is a pickle
(unpickling can run arbitrary code) and is refused unless ``--allow-pickle`` is given: pass it
only for your own runs, and submit weights-only folders.
Every scenario of the suite is run once, pinned: ``env.reset(seed=<scenario seed>,
options={"scenario": <scenario>})``, with ``predict(obs, state, episode_start,
deterministic=True)``. Episodes run in parallel over processes (``ProcessPoolExecutor`` with the
``spawn`` context; every worker builds its own env and policy from the policy *name*); the
results do not depend on the number of workers.

Outputs (default ``--out results/eval``)::

    <out>/<suite>/<run>.csv     one row per episode, paired by scenario_id: run, label, seed_label,
                                policy, suite, scenario_id, episode_seed, every metric of
                                crane_rl.scoring.metrics.METRIC_NAMES
    <out>/<suite>/<run>.json    summary: the same episodes, aggregates and provenance (package
                                version, git commit, METRICS_HASH, suite hash, seeds, library
                                versions, command line)

``<run>`` is ``<label>`` or ``<label>-seed<N>`` with ``--seed-label N`` (the training seed of a
learned entry; the leaderboard groups ``ppo-seed0``, ``ppo-seed1``, ... into the entry ``ppo``).
The label defaults to the policy name (``zero``, ``dpf``) or the model's file / run-folder name;
pass ``--label`` for saved models. A run on the first ``--episodes N`` scenarios only is not a
leaderboard result: it goes to ``<out>/<suite>/partial/`` (which the leaderboard does not read)
and is marked ``"complete": false``.

From Python, ``evaluate(policy, suite, workers=W)`` does the same; with ``W > 1`` the calling
script needs the usual ``if __name__ == "__main__":`` guard of the ``spawn`` start method.

One writer per result: an evaluation holds a lock on its result (``<out>/<suite>/.<run>.lock``,
:mod:`crane_rl.util.locks`) from the pre-flight to the last write, and a second evaluation of the
same run is refused with a message naming the holder. An existing complete result is not
replaced unless ``--force`` is given (partial runs are scratch and are replaced). The reference
labels (``zero``, ``dpf``, ``dpf-tuned``, ``dpf-unfiltered``) belong to their policies: ``--label dpf``
on any other policy is refused, since every score is normalised by the references. Worker
processes die with the evaluating process (:func:`crane_rl.util.lifetime.die_with_parent`).

Both files are written atomically (temporary file + ``os.replace``) and only after every
episode has succeeded: a failed or interrupted evaluation leaves no partial files. Bad input
(unknown suite, missing or corrupt model file, a policy whose action has the wrong shape) is
refused with a clear message before any episode runs, and nothing is written.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import hashlib
import io
import multiprocessing as mp
import os
import re
import sys
import time
from collections.abc import Iterator
from concurrent.futures import FIRST_EXCEPTION, ProcessPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

import gymnasium as gym
import numpy as np

import crane_rl
import crane_rl.baselines
import crane_rl.envs
from crane_rl.baselines import POLICY_NAMES, make_policy
from crane_rl.baselines.factory import policy_env_kwargs
from crane_rl.scoring import metrics as M
from crane_rl.scoring.stats import iqm
from crane_rl.scoring.versions import metric_module
from crane_rl.tasks.suites import Suite, load_suite
from crane_rl.util.atomic import write_files
from crane_rl.util.checks import int_at_least
from crane_rl.util.commands import add_command
from crane_rl.util.json_safe import json_text, to_json_safe
from crane_rl.util.lifetime import die_with_parent
from crane_rl.util.locks import LockHeldError, WriterLock
from crane_rl.util.provenance import provenance

__all__ = [
    "EvaluationError",
    "EvalResult",
    "Episode",
    "evaluate",
    "play_episode",
    "run_episode",
    "add_evaluate_parser",
    "run_name",
    "default_label",
    "policy_sha256",
    "provenance",
    "SUMMARY_FORMAT",
]

SUMMARY_FORMAT = "crane-rl-eval/1"
DEFAULT_OUT = "results/eval"
#: metrics aggregated (mean, median, IQM) in the summary JSON
SUMMARY_METRICS = (
    "rms_sway_deg",
    "peak_sway_deg",
    "residual_sway_deg",
    "workability",
    "tracking_rms_m",
    "tracking_max_m",
    "effort_action",
    "effort_rate",
    "saturation",
    "episode_return",
)
#: code that cannot change an episode's numbers (path prefixes inside crane_rl/), left out of the
#: provenance ``source_hash``; the mapped subpackages are hashed from their own folders
_NOT_EPISODE_CODE = (
    "cli.py",
    "reports/",
    "scoring/stats.py",
    "evaluation/leaderboard/",
    "evaluation/sweep/",
    "evaluation/quickstart.py",
    "evaluation/tune_dpf.py",
    "evaluation/tune_model_based.py",
    "evaluation/tune/",
    "evaluation/in_process.py",
    "evaluation/dataset.py",
)
_SUBPACKAGES = ("envs/", "baselines/", "configs/")
_LABEL_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.+-]*$")


class EvaluationError(ValueError):
    """Bad input or a failed evaluation; nothing has been written."""


@dataclass
class EvalResult:
    rows: list[dict]
    summary: dict
    csv_path: Path | None
    json_path: Path | None


# ----------------------------------------------------------------------------- policy / env


def _looks_like_path(name: str) -> bool:
    return os.sep in name or "/" in name or name.endswith((".zip", ".pkl", ".pt")) or Path(name).exists()


def build_env_and_policy(env_id: str, policy_name: str, allow_pickle: bool = False):
    """Env and policy (in the main process for the pre-flight check, and in every worker); the env
    in the policy's recorded action mode (a weights-only model's ``model.json``)."""
    env = gym.make(env_id, **policy_env_kwargs(policy_name))
    try:
        policy = make_policy(policy_name, env, allow_pickle=allow_pickle)
    except Exception:
        env.close()
        raise
    return env, policy


def check_policy_name(policy: str) -> None:
    """Refuse a policy path that does not exist (before any env is built); names are checked by make_policy."""
    if policy in POLICY_NAMES:
        return
    if ":" in policy and not Path(policy).exists() and not re.match(r"^[A-Za-z]:[\\/]", policy):
        return  # module:factory
    if _looks_like_path(policy) and not Path(policy).exists():
        raise EvaluationError(f"model file not found: {policy}")


def _as_action(action, shape: tuple[int, ...], policy_name: str) -> np.ndarray:
    a = np.asarray(action, dtype=np.float64)
    if a.shape != shape and a.shape == (1,) + shape:
        a = a[0]  # a batch of one
    if a.shape != shape:
        raise EvaluationError(f"policy {policy_name!r} returned an action of shape {a.shape}; the env expects {shape}")
    if not np.all(np.isfinite(a)):
        raise EvaluationError(f"policy {policy_name!r} returned a non-finite action {a.tolist()}")
    return a


@dataclass
class Episode:
    """One pinned episode as it was played: what the policy saw and did, and what the env said.

    ``observations`` holds the reset observation and one per step (``T + 1`` rows), the others one
    entry per step; ``infos`` are the step infos with the step's ``reward`` added (what the metric
    modules read), ``reset_info`` the reset's."""

    observations: list[np.ndarray]
    actions: list[np.ndarray]
    rewards: list[float]
    terminations: list[bool]
    truncations: list[bool]
    reset_info: dict
    infos: list[dict]


def play_episode(env, policy, scenario: dict, seed: int, policy_name: str = "policy") -> Episode:
    """One pinned episode: ``env.reset(seed=seed, options={"scenario": scenario})``, then the policy's
    deterministic actions until the env terminates or truncates (the one episode loop of the benchmark:
    evaluation and datasets play the same episodes)."""
    obs, reset_info = env.reset(seed=int(seed), options={"scenario": dict(scenario)})
    shape = tuple(env.action_space.shape)
    state = None
    start = True
    episode = Episode([obs], [], [], [], [], dict(reset_info), [])
    while True:
        action, state = policy.predict(obs, state=state, episode_start=np.array([start]), deterministic=True)
        start = False
        action = _as_action(action, shape, policy_name)
        obs, reward, terminated, truncated, info = env.step(action)
        info = dict(info)
        info["reward"] = reward
        episode.observations.append(obs)
        episode.actions.append(action)
        episode.rewards.append(float(reward))
        episode.terminations.append(bool(terminated))
        episode.truncations.append(bool(truncated))
        episode.infos.append(info)
        if terminated or truncated:
            return episode


def run_episode(
    env, policy, scenario: dict, seed: int, policy_name: str = "policy", metrics: ModuleType = M
) -> dict[str, Any]:
    """One pinned episode; returns its metrics (``metrics.episode_metrics``: the env's benchmark version's)."""
    base = env.unwrapped
    records = play_episode(env, policy, scenario, seed, policy_name).infos
    return metrics.episode_metrics(
        records,
        dt=base.control_dt,
        duration_s=float(scenario["duration_s"]),
        rate_limits=np.asarray(base.crane.drive_limits.rate_max, dtype=float),
    )


# Worker state (one env and policy per process, built once by the initializer).
_WORKER: dict[str, Any] = {}


def _worker_init(env_id: str, policy_name: str, allow_pickle: bool = False, parent: int | None = None) -> None:
    die_with_parent(parent)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    env, policy = build_env_and_policy(env_id, policy_name, allow_pickle)
    if "torch" in sys.modules:
        sys.modules["torch"].set_num_threads(1)
    _WORKER.update(env=env, policy=policy, name=policy_name, metrics=metric_module(env_id))


def _worker_episode(index: int, scenario: dict, seed: int) -> tuple[int, dict]:
    return index, run_episode(_WORKER["env"], _WORKER["policy"], scenario, seed, _WORKER["name"], _WORKER["metrics"])


# ----------------------------------------------------------------------------- provenance


def source_hash() -> str:
    """sha256 of the code an episode runs: the library, the environments and the policies.

    They are separate folders in a checkout (an editable install maps envs/ and baselines/ into the
    package), so each package is hashed from its own location; code that cannot change an episode's
    numbers (reports, the leaderboard, statistics, the CLI) is left out. Recorded, not enforced: any
    code edit changes it (the leaderboard enforces only the metric and suite hashes).
    """
    src = hashlib.sha256()
    for package in (crane_rl, crane_rl.envs, crane_rl.baselines):
        root = Path(package.__file__).resolve().parent
        for f in sorted(root.rglob("*.py")):
            relative = f.relative_to(root).as_posix()
            if package is crane_rl and relative.startswith(_NOT_EPISODE_CODE + _SUBPACKAGES):
                continue  # (a regular install nests the subpackages; they are hashed on their own)
            src.update(f"{package.__name__}/{relative}".encode())
            src.update(f.read_bytes())
    return src.hexdigest()


#: the files of a model folder its ``policy_sha256`` covers: the weights (``.pt``) and their metadata
POLICY_FILE_SUFFIXES = (".zip", ".pkl", ".yaml", ".json", ".pt")
#: what it covered before the weights were added (results written then carry this hash)
LEGACY_POLICY_FILE_SUFFIXES = (".zip", ".pkl", ".yaml", ".json")


def policy_sha256(path: Path, suffixes: tuple[str, ...] = POLICY_FILE_SUFFIXES) -> str | None:
    """sha256 of a model file, or of a model folder's files with ``suffixes`` (names and bytes):
    two seeds with one hash are one model (the leaderboard refuses them). None if nothing is there."""
    path = Path(path)
    if path.is_file():
        return hashlib.sha256(path.read_bytes()).hexdigest()
    if path.is_dir():
        h = hashlib.sha256()
        for p in sorted(path.rglob("*")):
            if p.is_file() and p.suffix in suffixes:
                h.update(str(p.relative_to(path)).encode())
                h.update(p.read_bytes())
        return h.hexdigest()
    return None


# ----------------------------------------------------------------------------- naming / writing


def default_label(policy: str) -> str:
    """``zero`` / ``dpf`` / ..., the factory name of ``module:factory``, or the model's name: a
    ``model.zip`` / ``best_model.zip`` is named after its folder, and a ``crane-rl train`` run folder
    ``runs/<algo>/<env>/seed<N>`` becomes ``<algo>-seed<N>`` (entry ``<algo>``, seed N)."""
    if ":" in policy and not Path(policy).exists():
        label = policy.rpartition(":")[2]
    elif _looks_like_path(policy):
        p = Path(policy)
        folder = p.parent if p.suffix else p
        label = p.stem if p.suffix else p.name
        if label in ("model", "best_model"):
            label = folder.name
        if label == "best":
            folder = folder.parent
            label = folder.name
        if re.fullmatch(r"seed\d+", label) and len(folder.parts) >= 3:
            label = f"{folder.parts[-3]}-{label}"  # crane-rl train's runs/<algo>/<env>/seed<N>: "<algo>-seed<N>"
    else:
        label = policy
    label = re.sub(r"[^A-Za-z0-9_.+-]+", "_", label).strip("_.") or "policy"
    return label


def run_name(label: str, seed_label: int | None) -> str:
    return label if seed_label is None else f"{label}-seed{seed_label}"


def _fmt(v: Any) -> Any:
    if isinstance(v, (bool, np.bool_)):
        return int(bool(v))
    if isinstance(v, (float, np.floating)):
        return repr(float(v))
    return v


def _csv_text(rows: list[dict], columns: list[str]) -> str:
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: _fmt(row[k]) for k in columns})
    return buf.getvalue()


# ----------------------------------------------------------------------------- evaluate


def _aggregate(rows: list[dict]) -> dict[str, dict[str, float]]:
    out = {}
    for key in SUMMARY_METRICS:
        x = np.array([r[key] for r in rows], dtype=float)
        x = x[np.isfinite(x)]
        out[key] = (
            {"mean": float(x.mean()), "median": float(np.median(x)), "iqm": float(iqm(x))}
            if x.size
            else {"mean": None, "median": None, "iqm": None}
        )
    out["diverged"] = {"count": int(sum(bool(r["diverged"]) for r in rows))}
    out["sway_limit"] = {"count": int(sum(bool(r["sway_limit"]) for r in rows))}
    return out


def evaluate(
    policy: str,
    suite: str | Suite,
    *,
    episodes: int | None = None,
    workers: int = 1,
    out_dir: str | Path | None = DEFAULT_OUT,
    label: str | None = None,
    seed_label: int | None = None,
    progress: bool = True,
    command: str | None = None,
    allow_pickle: bool = False,
    force: bool = False,
) -> EvalResult:
    """Evaluate ``policy`` (a name for :func:`make_policy`) on ``suite``; write the CSV and JSON into
    ``out_dir/<suite>/`` (``out_dir=None``: write nothing) and return rows, summary and paths.
    ``allow_pickle``: let :func:`make_policy` unpickle a saved SB3 model (trusted files only);
    ``force``: replace an existing complete result (the module docstring's locking rules)."""
    t_start = time.time()
    s = suite if isinstance(suite, Suite) else load_suite(suite)  # ValueError listing suites if unknown
    if s.kind != "frozen":
        raise EvaluationError(
            f"suite {s.name!r} is the training distribution (a sampler), not a frozen list of "
            "scenarios; evaluate on a *_val, *_test, *_ood or *_quick suite"
        )
    n_suite = len(s)
    n = n_suite if episodes is None else int(episodes)
    if not 1 <= n <= n_suite:
        raise EvaluationError(f"--episodes must be in [1, {n_suite}] for suite {s.name!r}, got {episodes}")
    if int(workers) < 1:
        raise EvaluationError(f"--workers must be >= 1, got {workers}")
    if seed_label is not None and (not isinstance(seed_label, (int, np.integer)) or seed_label < 0):
        raise EvaluationError(f"--seed-label must be a non-negative integer, got {seed_label!r}")
    label = label or default_label(policy)
    if not _LABEL_RE.match(label):
        raise EvaluationError(
            f"label {label!r} may only contain letters, digits and _ . + - (and not start with a symbol)"
        )
    if seed_label is not None and re.search(r"-seed\d+$", label):
        raise EvaluationError(f"label {label!r} already ends in -seed<N>; pass the seed with --seed-label only")
    if label in POLICY_NAMES and (policy != label or seed_label is not None):
        raise EvaluationError(
            f"label {label!r} is reserved for the reference policy {label!r} (every score is normalised by "
            f"the references); evaluate {policy!r} under another --label"
        )
    name = run_name(label, seed_label)
    check_policy_name(policy)
    folder = None if out_dir is None else Path(out_dir) / s.name / ("" if n == n_suite else "partial")
    with _result_lock(folder, name, force=force or n != n_suite):
        return _evaluate_locked(
            policy, s, n, workers, folder, label, seed_label, name, progress, command, allow_pickle, t_start
        )


@contextlib.contextmanager
def _result_lock(folder: Path | None, name: str, force: bool) -> Iterator[None]:
    """Hold the result's writer lock; refuse an existing result unless ``force``; on the way out
    remove the folders the lock created if they stayed empty (a refused run leaves nothing)."""
    if folder is None:
        yield
        return
    created = [p for p in (folder, *folder.parents) if not p.exists()]
    try:
        with WriterLock(folder / f".{name}.lock", f"the result {folder / name}.json"):
            existing = [p for p in (folder / f"{name}.json", folder / f"{name}.csv") if p.exists()]
            if existing and not force:
                raise EvaluationError(
                    f"{existing[0]} exists; pass --force (evaluate(..., force=True)) to replace it, or "
                    "choose another --out / --label"
                )
            yield
    except LockHeldError as exc:
        raise EvaluationError(str(exc)) from None
    finally:
        for p in created:  # deepest first
            with contextlib.suppress(OSError):
                p.rmdir()


def _evaluate_locked(
    policy: str,
    s: Suite,
    n: int,
    workers: int,
    folder: Path | None,
    label: str,
    seed_label: int | None,
    name: str,
    progress: bool,
    command: str | None,
    allow_pickle: bool,
    t_start: float,
) -> EvalResult:
    """The body of :func:`evaluate`, under the result's lock: pre-flight, episodes, files."""
    n_suite = len(s)
    metrics = metric_module(s.env_id)

    # Pre-flight: build env and policy here and take one action, so that a missing or corrupt model
    # or a wrong action shape fails before any work and before anything is written.
    try:
        env, pol = build_env_and_policy(s.env_id, policy, allow_pickle)
    except Exception as exc:  # noqa: BLE001 - any load failure is the user's input
        raise EvaluationError(f"cannot build policy {policy!r} for {s.env_id}: {type(exc).__name__}: {exc}") from exc
    jobs = [(i, dict(s.scenarios[i]), int(s.seeds[i])) for i in range(n)]
    results: dict[int, dict] = {}
    from tqdm.auto import tqdm

    bar = None
    try:
        obs, _ = env.reset(seed=s.seeds[0], options={"scenario": dict(s.scenarios[0])})
        try:
            action, _ = pol.predict(obs, state=None, episode_start=np.array([True]), deterministic=True)
        except Exception as exc:  # noqa: BLE001
            raise EvaluationError(
                f"policy {policy!r} failed on an observation of {s.env_id} (shape "
                f"{np.shape(obs)}): {type(exc).__name__}: {exc}"
            ) from exc
        _as_action(action, tuple(env.action_space.shape), policy)

        bar = tqdm(total=n, desc=f"{name} on {s.name}", unit="ep", disable=not progress, leave=True)
        if int(workers) == 1 or n == 1:
            for i, scenario, seed in jobs:  # in this process, with the pre-flight env and policy
                try:
                    results[i] = run_episode(env, pol, scenario, seed, policy, metrics)
                except Exception as exc:  # noqa: BLE001
                    raise EvaluationError(
                        f"episode {scenario['scenario_id']} (seed {seed}) failed: {type(exc).__name__}: {exc}"
                    ) from exc
                bar.update(1)
        else:
            env.close()
            ctx = mp.get_context("spawn")
            with ProcessPoolExecutor(
                max_workers=min(int(workers), n),
                mp_context=ctx,
                initializer=_worker_init,
                initargs=(s.env_id, policy, bool(allow_pickle), os.getpid()),
            ) as pool:
                futures = {pool.submit(_worker_episode, *job): job for job in jobs}
                pending = set(futures)
                try:
                    while pending:
                        done, pending = wait(pending, return_when=FIRST_EXCEPTION)
                        for fut in done:
                            job = futures[fut]
                            try:
                                i, row = fut.result()
                            except Exception as exc:  # noqa: BLE001
                                raise EvaluationError(
                                    f"episode {job[1]['scenario_id']} (seed {job[2]}) failed: "
                                    f"{type(exc).__name__}: {exc}"
                                ) from exc
                            results[i] = row
                            bar.update(1)
                except BaseException:
                    for fut in pending:
                        fut.cancel()
                    pool.shutdown(wait=True, cancel_futures=True)
                    raise
    finally:
        if bar is not None:
            bar.close()
        env.close()

    rows = []
    for i, scenario, seed in jobs:
        row = {
            "run": name,
            "label": label,
            "seed_label": "" if seed_label is None else int(seed_label),
            "policy": policy,
            "suite": s.name,
            "scenario_id": scenario["scenario_id"],
            "episode_seed": seed,
        }
        row.update(results[i])
        rows.append(row)
    columns = list(rows[0].keys())
    csv_text = _csv_text(rows, columns)
    complete = n == n_suite
    policy_path = Path(policy)
    summary = {
        "format": SUMMARY_FORMAT,
        "run": name,
        "label": label,
        "seed_label": seed_label,
        "policy": policy,
        "policy_sha256": policy_sha256(policy_path) if policy_path.exists() else None,
        "residual": getattr(pol, "spec", None),
        "suite": s.name,
        "suite_hash": s.hash,
        "env_id": s.env_id,
        "split": s.split,
        "complete": complete,
        "n_episodes": n,
        "n_scenarios_suite": n_suite,
        "metrics_hash": metrics.METRICS_HASH,
        "score_metric": metrics.SCORE_METRIC,
        "workability_bound_deg": M.WORKABILITY_BOUND_DEG,
        "residual_fraction": M.RESIDUAL_FRACTION,
        "scenario_ids": [j[1]["scenario_id"] for j in jobs],
        "episode_seeds": [j[2] for j in jobs],
        "provenance": provenance(
            metrics_hash=metrics.METRICS_HASH,
            source_hash=source_hash(),
            command=command,
            workers=int(workers),
            wall_s=round(time.time() - t_start, 2),
        ),
        "aggregate": _aggregate(rows),
        "csv": f"{name}.csv",
        "csv_sha256": hashlib.sha256(csv_text.encode()).hexdigest(),
        "columns": columns,
        "episodes": [{k: r[k] for k in ["scenario_id", "episode_seed", *metrics.METRIC_NAMES]} for r in rows],
    }
    summary = to_json_safe(summary)
    csv_path = json_path = None
    if folder is not None:
        csv_path, json_path = folder / f"{name}.csv", folder / f"{name}.json"
        # CSV first, the JSON (what the leaderboard reads) last.
        write_files([(csv_path, csv_text), (json_path, json_text(summary, indent=1))])
    return EvalResult(rows=rows, summary=summary, csv_path=csv_path, json_path=json_path)


# ----------------------------------------------------------------------------- CLI


def _run_cli(args: argparse.Namespace) -> int:
    options = {k: getattr(args, k) for k in ("episodes", "workers", "label", "seed_label", "allow_pickle", "force")}
    command = " ".join([Path(sys.argv[0]).name, *sys.argv[1:]]) if sys.argv else None
    result = evaluate(
        args.policy, args.suite, out_dir=args.out, progress=not args.no_progress, command=command, **options
    )
    agg = result.summary["aggregate"]
    print(
        f"{result.summary['run']} on {result.summary['suite']} ({result.summary['n_episodes']} episodes): "
        f"RMS sway median {agg['rms_sway_deg']['median']:.3f} deg, peak sway median "
        f"{agg['peak_sway_deg']['median']:.2f} deg, workability mean {agg['workability']['mean']:.3f}, "
        f"saturation mean {agg['saturation']['mean']:.3f}"
    )
    print(f"wrote {result.csv_path} and {result.json_path}")
    if not result.summary["complete"]:
        print("(partial run: not used by the leaderboard)")
    return 0


def add_evaluate_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``crane-rl evaluate`` (``set_defaults(func=...)``; the func returns an exit code)."""
    p = add_command(
        subparsers, "evaluate", help="run a policy on every scenario of a frozen suite (CSV + JSON)", doc=__doc__
    )
    p.add_argument(
        "policy",
        help="zero, dpf, dpf-tuned, a weights-only model folder (crane-rl export-weights), "
        "a saved model (model.zip or run folder; needs --allow-pickle) or module:factory",
    )
    p.add_argument("--suite", required=True, help="suite name, e.g. tower_test, ship_test, tower_ood, ship_quick")
    p.add_argument(
        "--episodes", type=int_at_least(1), help="only the first N scenarios (a partial run: <out>/<suite>/partial/)"
    )
    p.add_argument(
        "--workers",
        type=int_at_least(1),
        default=max(1, min(8, os.cpu_count() or 1)),
        help="parallel worker processes (default: min(8, CPUs))",
    )
    p.add_argument("--out", default=DEFAULT_OUT, help="output root (files go to <out>/<suite>/)")
    p.add_argument("--label", default=None, help="entry name (default: the policy name or model name)")
    p.add_argument(
        "--seed-label", type=int_at_least(0), help="training seed of a learned entry: the run is <label>-seed<N>"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument(
        "--allow-pickle",
        action="store_true",
        help="allow loading a pickled SB3 model (model.zip / vecnormalize.pkl); unpickling can run "
        "arbitrary code, so only for your own runs. Weights-only folders never need it",
    )
    p.add_argument("--force", action="store_true", help="replace an existing complete result of this run")
    p.set_defaults(func=_run_cli, error_note="nothing was written")
    return p

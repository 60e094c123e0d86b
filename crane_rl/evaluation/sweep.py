"""``crane-rl sweep CONFIG``: train and evaluate an algorithm x env x residual x seed grid.

Usage::

    crane-rl sweep CONFIG [--backend {local,ray}] [--workers N] [--address ADDR] [--cpus-per-job N]
                          [--connect-timeout S] [--dry-run]

``CONFIG`` is a YAML file, or the name of a packaged one (``configs/sweeps/<name>.yaml``, e.g.
``tiny``, ``example``)::

    name: my-sweep                  # [A-Za-z0-9_.-]; default: the file name
    out: runs/sweeps/my-sweep       # default runs/sweeps/<name> (relative to the current folder)
    algos: [ppo, sac]
    envs: [crane_rl/TowerCrane-v0]
    seeds: [0, 1]
    residual: [false]               # optional; [false, true] trains plain and residual-on-DPF runs
    timesteps: 128                  # optional; default: the hyperparameter file's n_timesteps
    train_args:                     # optional: any other `crane-rl train` flag, without the dashes
      env_kwargs: {episode_s: 2.0}  #   (--env-kwargs as a mapping), eval_episodes, n_envs, vec_env,
      eval_episodes: 0              #   hyperparams, params (a mapping), residual_base, ...
    algo_args:                      # optional: per-algorithm train_args, merged over train_args
      ppo: {params: {n_steps: 64, batch_size: 64}}
    eval:                           # optional (no eval: training only)
      suites: [tower_quick]         # each job is evaluated on the suites of its env
      episodes: null                # null: every scenario; N: the first N (a partial result)

Every key and value is checked before any job starts (unknown keys, algorithms, env ids, suites,
train flags and hyperparameters, env kwargs), and so is the Ray address.

Each job (one algo, env, residual, seed) works in ``<out>/<algo>[-residual]/<env-name>/seed<N>/``::

    job.json        the job's spec and fingerprints (written when it starts)
    sweep.log       the job's printed output
    (crane-rl train's run folder: config.yaml, model.zip, checkpoints/, ...)
    weights/        the weights-only export, the policy that is evaluated
    train.json      training finished (timesteps, wall time)
    done.json       the job finished: timings and result paths (written atomically, last)
    failed.json     the last attempt failed or was interrupted: the exception text and traceback

and writes its evaluations to ``<out>/eval/<suite>/<algo>[-residual]-seed<N>.{csv,json}`` (the
leaderboard's layout: ``crane-rl leaderboard`` can read ``<out>/eval``). A second invocation skips
the jobs with ``done.json``, resumes interrupted training from its latest checkpoint, skips the
training of jobs whose training finished (``train.json``) and re-runs what is missing. A finished
job whose evaluation settings changed is re-evaluated (not retrained); a job whose training
settings changed is refused (choose a new ``out`` or delete its folder).

Backends: ``local`` (default) runs the jobs in a ``ProcessPoolExecutor`` (``spawn``) of
``--workers`` processes (default 1). ``ray`` runs one Ray task per job (``num_cpus=--cpus-per-job``,
default 1) on the cluster at ``--address`` (default ``auto``: ``RAY_ADDRESS`` or the cluster started
by ``ray start``; ``local``: start a Ray instance in this process, with ``--workers`` CPUs if given;
``HOST:PORT`` or ``ray://HOST:PORT``); on a multi-node cluster every node needs crane-rl installed and
``out`` on a shared file system. Ray is the optional extra ``pip install 'crane-rl[ray]'``.

At the end a summary table is printed (and written to ``<out>/summary.json``); the exit code is 0
when every job is done, 1 when any failed, 130 when interrupted, 2 for bad input (nothing started).
"""

from __future__ import annotations

import argparse
import contextlib
import datetime as _dt
import hashlib
import json
import multiprocessing as mp
import os
import re
import shutil
import signal
import socket
import sys
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from crane_rl.util.atomic import write_file
from crane_rl.util.checks import int_at_least

__all__ = [
    "SweepConfig",
    "SweepError",
    "SweepResult",
    "add_sweep_parser",
    "job_specs",
    "load_sweep_config",
    "run_job",
    "run_sweep",
    "VALID_KEYS",
    "EVAL_KEYS",
]

VALID_KEYS = ("name", "out", "algos", "envs", "seeds", "residual", "timesteps", "train_args", "algo_args", "eval")
EVAL_KEYS = ("suites", "episodes")
#: crane-rl train flags the sweep sets itself (not allowed in train_args / algo_args)
MANAGED_TRAIN_FLAGS = ("algo", "env", "seed", "residual", "timesteps", "run_dir", "resume", "export_weights")
#: flags the sweep passes unless train_args sets them
TRAIN_DEFAULTS = {"verbose": 0, "progress": False}
BACKENDS = ("local", "ray")
_NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
DONE, FAILED, JOB, TRAINED, LOG = "done.json", "failed.json", "job.json", "train.json", "sweep.log"
_KEEP_ON_RESTART = (JOB, LOG)


class SweepError(ValueError):
    """Bad sweep input (config, backend or Ray address): raised before any job starts."""


# ----------------------------------------------------------------------------------------------
# Config
# ----------------------------------------------------------------------------------------------
@dataclass
class SweepConfig:
    name: str
    out: Path
    algos: list[str]
    envs: list[str]
    seeds: list[int]
    residual: list[bool]
    timesteps: int | None
    train_args: dict
    algo_args: dict
    suites: list[str]
    episodes: int | None
    source: str = ""
    raw: dict = field(default_factory=dict)


def _packaged_sweeps():
    from importlib.resources import files

    return files("crane_rl.configs") / "sweeps"


def packaged_sweeps() -> list[str]:
    """Names of the sweep configs shipped in crane_rl.configs/sweeps/."""
    try:
        return sorted(p.name[:-5] for p in _packaged_sweeps().iterdir() if p.name.endswith(".yaml"))
    except (FileNotFoundError, NotADirectoryError):
        return []


def _read_config(config: str | os.PathLike) -> tuple[dict, str]:
    path = Path(config)
    if path.is_file():
        text, source = path.read_text(), str(path)
    else:
        name = str(config)
        name = name[:-5] if name.endswith(".yaml") else name
        packaged = _packaged_sweeps() / f"{name}.yaml" if _NAME_RE.match(name) else None
        if packaged is None or not packaged.is_file():
            raise FileNotFoundError(
                f"sweep config not found: {config} (a YAML file, or a packaged sweep: {packaged_sweeps()})"
            )
        text, source = packaged.read_text(), f"crane_rl.configs/sweeps/{name}.yaml"
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise SweepError(f"{source}: not valid YAML: {exc}") from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise SweepError(f"{source}: a sweep config is a mapping with keys {list(VALID_KEYS)}")
    if "name" not in data and path.is_file():
        data = {"name": path.stem, **data}
    return data, source


def _unique_list(value, key: str, where: str, check: Callable[[Any], bool], valid_text: str) -> list:
    if not isinstance(value, list) or not value:
        raise SweepError(f"{where}: {key!r} must be a non-empty list, e.g. {valid_text}; got {value!r}")
    bad = [v for v in value if not check(v)]
    if bad:
        raise SweepError(f"{where}: unknown {key} {bad}; valid {key} are {valid_text}")
    dups = sorted({str(v) for v in value if value.count(v) > 1})
    if dups:
        raise SweepError(f"{where}: duplicate {key} {dups}")
    return list(value)


def _raising_train_parser():
    from crane_rl.baselines.train import build_parser

    parser = build_parser()

    def error(message):
        raise SweepError(message)

    parser.error = error  # argparse reports every problem through error(); never exit here
    return parser


def _train_actions() -> dict[str, argparse.Action]:
    parser = _raising_train_parser()
    return {a.dest: a for a in parser._actions if a.option_strings and a.dest != "help"}


def valid_train_arg_keys() -> list[str]:
    return sorted(d for d in _train_actions() if d not in MANAGED_TRAIN_FLAGS)


def _check_train_args(value, where: str) -> dict:
    """Normalise a train_args mapping (keys as argparse dests); values are type-checked later by argparse."""
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise SweepError(f"{where} must be a mapping of crane-rl train flags (without dashes) to values")
    valid = valid_train_arg_keys()
    out = {}
    for key, v in value.items():
        dest = str(key).lstrip("-").replace("-", "_")
        if dest in MANAGED_TRAIN_FLAGS:
            raise SweepError(
                f"{where}: {key!r} is set by the sweep itself (use the top-level keys algos, envs, "
                f"seeds, residual, timesteps); valid keys are {valid}"
            )
        if dest not in valid:
            raise SweepError(f"{where}: unknown key {key!r}; valid keys are {valid}")
        if dest == "params":
            if isinstance(v, list) and all(isinstance(x, str) for x in v):
                from crane_rl.baselines.train import _parse_params

                try:
                    v = _parse_params(v)
                except ValueError as exc:
                    raise SweepError(f"{where}.params: {exc}") from None
            if not isinstance(v, dict):
                raise SweepError(f"{where}.params must be a mapping of hyperparameter -> value, got {v!r}")
        if dest == "env_kwargs":
            if isinstance(v, str):
                from crane_rl.baselines.train import _parse_env_kwargs

                try:
                    v = _parse_env_kwargs(v)
                except ValueError as exc:
                    raise SweepError(f"{where}.env_kwargs: {exc}") from None
            if not isinstance(v, dict):
                raise SweepError(f"{where}.env_kwargs must be a mapping of env keyword arguments, got {v!r}")
        if dest == "hyperparams" and isinstance(v, str):
            v = str(Path(v).expanduser().resolve())  # relative to the current folder; workers may start elsewhere
        out[dest] = v
    return out


def _merge_args(common: dict, specific: dict) -> dict:
    merged = {**TRAIN_DEFAULTS, **common}
    for key, v in specific.items():
        if key in ("params", "env_kwargs") and isinstance(merged.get(key), dict):
            merged[key] = {**merged[key], **v}
        else:
            merged[key] = v
    return merged


def _param_text(value) -> str:
    return value if isinstance(value, str) else json.dumps(value)  # JSON is YAML: train's yaml.safe_load reads it


def train_flags(args: dict) -> list[str]:
    """crane-rl train argv for a normalised train_args mapping (``None`` values are left out)."""
    actions = _train_actions()
    argv: list[str] = []
    for dest, value in args.items():
        if value is None:
            continue
        action = actions[dest]
        flag = next((o for o in action.option_strings if o.startswith("--")), action.option_strings[0])
        if dest == "params":
            if value:
                argv += ["--params", *(f"{k}={_param_text(v)}" for k, v in value.items())]
        elif dest == "env_kwargs":
            argv += [flag, json.dumps(value)]
        elif isinstance(action, argparse.BooleanOptionalAction):
            if not isinstance(value, bool):
                raise SweepError(f"train_args: {dest} must be true or false, got {value!r}")
            argv.append(f"--{'' if value else 'no-'}{flag[2:]}")
        elif action.nargs == 0:
            if not isinstance(value, bool):
                raise SweepError(f"train_args: {dest} must be true or false, got {value!r}")
            if value:
                argv.append(flag)
        else:
            if isinstance(value, (dict, list, bool)):
                raise SweepError(f"train_args: {dest} must be a single value, got {value!r}")
            argv += [flag, str(value)]
    return argv


def _check_int(value, key: str, where: str, minimum: int, allow_none: bool = True) -> int | None:
    if value is None and allow_none:
        return None
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            pass
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    if not isinstance(value, int) or isinstance(value, bool) or value < minimum:
        raise SweepError(
            f"{where}: {key!r} must be an integer >= {minimum}{' or null' if allow_none else ''}, got {value!r}"
        )
    return value


def load_sweep_config(config: str | os.PathLike | dict, *, check_runtime: bool = True) -> SweepConfig:
    """Read and validate a sweep config (a path, a packaged name, or an already-loaded mapping).

    ``check_runtime``: also check the hyperparameters (SB3's constructor arguments), env kwargs
    (by building each env once) and the complete ``crane-rl train`` command line of every job.
    Raises :class:`SweepError` (a ValueError) naming the key and the valid values.
    """
    import crane_rl
    from crane_rl.baselines.train import ALGOS

    if isinstance(config, dict):
        data, source = dict(config), "sweep config"
    else:
        data, source = _read_config(config)
    unknown = [k for k in data if k not in VALID_KEYS]
    if unknown:
        raise SweepError(f"{source}: unknown key(s) {unknown}; valid keys are {list(VALID_KEYS)}")
    for key in ("algos", "envs", "seeds"):
        if key not in data:
            raise SweepError(f"{source}: missing key {key!r} (required: algos, envs, seeds)")
    name = data.get("name")
    if not isinstance(name, str) or not _NAME_RE.match(name):
        raise SweepError(f"{source}: 'name' must be a name of letters, digits and _ . - , got {name!r}")
    out = data.get("out")
    if out is None:
        out = Path("runs") / "sweeps" / name
    elif not isinstance(out, str) or not out.strip():
        raise SweepError(f"{source}: 'out' must be a folder path, got {out!r}")
    out = Path(out).expanduser().resolve()

    algos = _unique_list(data["algos"], "algos", source, lambda a: a in ALGOS, str(list(ALGOS)))
    envs = _unique_list(data["envs"], "envs", source, lambda e: e in crane_rl.ENV_IDS, str(list(crane_rl.ENV_IDS)))
    seeds = _unique_list(
        data["seeds"],
        "seeds",
        source,
        lambda s: isinstance(s, int) and not isinstance(s, bool) and s >= 0,
        "non-negative integers, e.g. [0, 1, 2]",
    )
    residual = _unique_list(
        data.get("residual", [False]),
        "residual",
        source,
        lambda r: isinstance(r, bool),
        "[false], [true] or [false, true]",
    )
    timesteps = _check_int(data.get("timesteps"), "timesteps", source, 1)

    train_args = _check_train_args(data.get("train_args"), f"{source}: train_args")
    algo_args_raw = data.get("algo_args") or {}
    if not isinstance(algo_args_raw, dict):
        raise SweepError(
            f"{source}: 'algo_args' must be a mapping of algo -> train_args, e.g. {{ppo: {{params: {{n_steps: 64}}}}}}"
        )
    bad = [a for a in algo_args_raw if a not in ALGOS]
    if bad:
        raise SweepError(f"{source}: algo_args: unknown algo(s) {bad}; valid algos are {list(ALGOS)}")
    algo_args = {a: _check_train_args(v, f"{source}: algo_args.{a}") for a, v in algo_args_raw.items()}

    ev = data.get("eval") or {}
    if not isinstance(ev, dict):
        raise SweepError(f"{source}: 'eval' must be a mapping with keys {list(EVAL_KEYS)}")
    unknown = [k for k in ev if k not in EVAL_KEYS]
    if unknown:
        raise SweepError(f"{source}: eval: unknown key(s) {unknown}; valid keys are {list(EVAL_KEYS)}")
    suites = ev.get("suites") or []
    episodes = _check_int(ev.get("episodes"), "eval.episodes", source, 1)
    if suites:
        from crane_rl.tasks.suites import available_suites, load_suite

        frozen = [s for s in available_suites() if not s.endswith("_train")]
        suites = _unique_list(suites, "suites", f"{source}: eval", lambda s: s in frozen, str(frozen))
        for s in suites:
            suite = load_suite(s)
            if suite.env_id not in envs:
                raise SweepError(f"{source}: eval suite {s!r} is for {suite.env_id}, which is not in envs {envs}")
            if episodes is not None and episodes > len(suite):
                raise SweepError(f"{source}: eval.episodes {episodes} is more than suite {s!r} has ({len(suite)})")

    cfg = SweepConfig(
        name=name,
        out=out,
        algos=algos,
        envs=envs,
        seeds=seeds,
        residual=residual,
        timesteps=timesteps,
        train_args=train_args,
        algo_args=algo_args,
        suites=suites,
        episodes=episodes,
        source=source,
        raw=data,
    )
    if check_runtime:
        _check_runtime(cfg)
    return cfg


def _check_runtime(cfg: SweepConfig) -> None:
    """Hyperparameters, env kwargs, residual base and every job's train command line, before any job."""
    import gymnasium as gym

    from crane_rl.baselines.safe_model import RESIDUAL_BASES
    from crane_rl.baselines.train import _parse_params, load_hyperparams

    checked_envs = set()
    for algo in cfg.algos:
        args = _merge_args(cfg.train_args, cfg.algo_args.get(algo, {}))
        where = f"{cfg.source}: {algo}"
        argv = train_flags(args)
        parser = _raising_train_parser()
        for env_id in cfg.envs:
            for residual in cfg.residual:
                full = ["--algo", algo, "--env", env_id, "--seed", "0", *(["--residual"] if residual else []), *argv]
                try:
                    parsed = parser.parse_args(full)
                except SweepError as exc:
                    raise SweepError(f"{where}: bad train_args ({exc}); crane-rl train {' '.join(full)}") from None
            try:  # the overrides exactly as crane-rl train will read them from --params
                load_hyperparams(algo, env_id, parsed.hyperparams, _parse_params(parsed.params))
            except (ValueError, FileNotFoundError) as exc:
                raise SweepError(f"{where}: {exc}") from None
            if True in cfg.residual and parsed.residual_base not in RESIDUAL_BASES:
                raise SweepError(
                    f"{where}: residual_base {parsed.residual_base!r} cannot be exported as weights-only; "
                    f"use one of {list(RESIDUAL_BASES)}"
                )
            kwargs = args.get("env_kwargs") or {}
            key = (env_id, json.dumps(kwargs, sort_keys=True))
            if key not in checked_envs:
                checked_envs.add(key)
                try:
                    gym.make(env_id, **kwargs).close()
                except Exception as exc:  # noqa: BLE001 - any construction failure is the config's
                    raise SweepError(
                        f"{where}: cannot make {env_id} with env_kwargs {kwargs}: {type(exc).__name__}: {exc}"
                    ) from None


# ----------------------------------------------------------------------------------------------
# Jobs
# ----------------------------------------------------------------------------------------------
def _fingerprint(data: dict) -> str:
    return hashlib.sha256(json.dumps(data, sort_keys=True, default=str).encode()).hexdigest()[:16]


def job_specs(cfg: SweepConfig) -> list[dict]:
    """One plain-data spec per (algo, env, residual, seed), in the config's order (picklable for workers)."""
    from crane_rl.tasks.suites import load_suite

    suite_env = {s: load_suite(s).env_id for s in cfg.suites}
    specs = []
    for algo in cfg.algos:
        args = _merge_args(cfg.train_args, cfg.algo_args.get(algo, {}))
        extra = train_flags(args)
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
                    argv = [
                        "--algo",
                        algo,
                        "--env",
                        env_id,
                        "--seed",
                        str(seed),
                        *(["--residual"] if residual else []),
                        *(["--timesteps", str(cfg.timesteps)] if cfg.timesteps is not None else []),
                        *extra,
                        "--run-dir",
                        str(run_dir),
                        "--export-weights",
                        str(run_dir / "weights"),
                    ]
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
                            "train_argv": argv,
                            "suites": suites,
                            "episodes": cfg.episodes,
                            "eval_out": str(cfg.out / "eval"),
                            "train_fingerprint": train_fp,
                            "eval_fingerprint": eval_fp,
                        }
                    )
    return specs


def _read_json(path: Path) -> dict | None:
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def _write_json(path: Path, data: dict) -> None:
    write_file(Path(path), json.dumps(data, indent=2, default=str) + "\n")


def job_state(spec: dict) -> str:
    """``done`` (skip), ``eval`` (trained, evaluation missing or changed), ``resume`` (partial run),
    ``new``, or ``conflict`` (the folder holds a job with other training settings)."""
    run_dir = Path(spec["run_dir"])
    for marker in (JOB, TRAINED, DONE):
        data = _read_json(run_dir / marker)
        if data is not None and data.get("train_fingerprint") not in (None, spec["train_fingerprint"]):
            return "conflict"
    done = _read_json(run_dir / DONE)
    if done is not None and done.get("eval_fingerprint") == spec["eval_fingerprint"]:
        return "done"
    if _read_json(run_dir / TRAINED) is not None and (Path(spec["weights_dir"]) / "model.json").is_file():
        return "eval"
    if (run_dir / "config.yaml").is_file():
        return "resume"
    return "new"


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def _identity(spec: dict) -> dict:
    return {
        k: spec[k]
        for k in ("id", "sweep", "algo", "env", "residual", "seed", "run_dir", "train_fingerprint", "eval_fingerprint")
    }


def _restart_folder(run_dir: Path) -> None:
    """A run that began but never checkpointed cannot resume: clear it (keeping the sweep's own files)."""
    for p in run_dir.iterdir():
        if p.name in _KEEP_ON_RESTART:
            continue
        if p.is_dir() and not p.is_symlink():
            shutil.rmtree(p)
        else:
            p.unlink()


def _train_stage(spec: dict) -> dict:
    from crane_rl.baselines.train import latest_checkpoint, train

    run_dir = Path(spec["run_dir"])
    marker = _read_json(run_dir / TRAINED)
    if (
        marker is not None
        and marker.get("train_fingerprint") == spec["train_fingerprint"]
        and (Path(spec["weights_dir"]) / "model.json").is_file()
    ):
        return {**marker, "skipped": True}
    argv = list(spec["train_argv"])
    resumed = False
    if (run_dir / "config.yaml").exists():
        if latest_checkpoint(run_dir) is not None:
            argv.append("--resume")
            resumed = True
        else:
            _restart_folder(run_dir)
    t0 = time.perf_counter()
    result = train(argv)
    info = {
        "train_fingerprint": spec["train_fingerprint"],
        "num_timesteps": int(result.num_timesteps),
        "env_steps_per_s": round(float(result.steps_per_s), 1),
        "wall_s": round(time.perf_counter() - t0, 2),
        "resumed": resumed,
        "model": str(run_dir / "model.zip"),
        "weights": spec["weights_dir"],
        "finished_utc": _now(),
    }
    _write_json(run_dir / TRAINED, info)
    return {**info, "skipped": False}


def _eval_stage(spec: dict) -> tuple[dict, dict]:
    from crane_rl.evaluation.evaluate import evaluate
    from crane_rl.scoring import metrics as M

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
        **_identity(spec),
        "started_utc": _now(),
        "host": socket.gethostname(),
        "pid": os.getpid(),
        "log": str(run_dir / LOG),
    }
    stage = "setup"
    try:
        run_dir.mkdir(parents=True, exist_ok=True)
        for stale in (DONE, FAILED):  # a done.json here has other eval settings; this attempt replaces both
            (run_dir / stale).unlink(missing_ok=True)
        _write_json(run_dir / JOB, {**_identity(spec), "spec": spec, "started_utc": record["started_utc"]})
        with (
            open(run_dir / LOG, "a", buffering=1) as log,
            contextlib.redirect_stdout(log),
            contextlib.redirect_stderr(log),
        ):
            print(f"=== {_now()} crane-rl sweep job {spec['id']} (pid {os.getpid()})")
            stage = "train"
            trained = _train_stage(spec)
            stage = "eval"
            results, eval_s = _eval_stage(spec)
        total = round(time.perf_counter() - t0, 2)
        record.update(
            status="done",
            finished_utc=_now(),
            timings={"train_s": 0.0 if trained["skipped"] else trained["wall_s"], "eval_s": eval_s, "total_s": total},
            train={
                k: trained[k]
                for k in ("num_timesteps", "env_steps_per_s", "wall_s", "resumed", "skipped", "model", "weights")
            },
            results=results,
        )
        _write_json(run_dir / DONE, record)
        return record
    except BaseException as exc:  # noqa: BLE001 - every failure is recorded
        interrupted = isinstance(exc, KeyboardInterrupt)
        record.update(
            status="interrupted" if interrupted else "failed",
            stage=stage,
            finished_utc=_now(),
            error=f"{type(exc).__name__}: {str(exc) or 'the job was interrupted'}",
            traceback=traceback.format_exc(),
            timings={"total_s": round(time.perf_counter() - t0, 2)},
        )
        with contextlib.suppress(OSError):
            _write_json(run_dir / FAILED, record)
        if interrupted or not isinstance(exc, (Exception, SystemExit)):
            raise
        return record


def _lost_record(spec: dict, status: str, error: str) -> dict:
    """A job whose worker did not return (crashed, cancelled, interrupted): recorded by the driver."""
    record = {
        **_identity(spec),
        "status": status,
        "error": error,
        "finished_utc": _now(),
        "log": str(Path(spec["run_dir"]) / LOG),
    }
    failed = Path(spec["run_dir"]) / FAILED
    if failed.parent.is_dir() and not failed.exists():  # the worker's own record, if any, is more precise
        with contextlib.suppress(OSError):
            _write_json(failed, record)
    return record


# ----------------------------------------------------------------------------------------------
# Backends
# ----------------------------------------------------------------------------------------------
def _run_local(specs: list[dict], workers: int, report: Callable[[dict], None]) -> bool:
    """Run ``specs`` in a spawn process pool; ``report`` each finished job's record. False if interrupted
    (the unfinished jobs are then recorded by the caller, :func:`_interrupted_record`)."""
    from concurrent.futures import ProcessPoolExecutor, as_completed, wait

    pool = ProcessPoolExecutor(max_workers=min(workers, len(specs)), mp_context=mp.get_context("spawn"))
    futures = {pool.submit(run_job, s): s for s in specs}
    try:
        for fut in as_completed(futures):
            spec = futures[fut]
            try:
                record = fut.result()
            except Exception as exc:  # noqa: BLE001 - the worker died (BrokenProcessPool) or could not pickle
                record = _lost_record(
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
    import queue
    import subprocess
    import threading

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


def _run_ray(
    ray, specs: list[dict], cpus_per_job: int, max_in_flight: int | None, report: Callable[[dict], None]
) -> bool:
    task = ray.remote(num_cpus=cpus_per_job, max_retries=0)(run_job)
    queue = list(specs)
    in_flight: dict[Any, dict] = {}
    cap = max_in_flight or len(specs)
    try:
        while queue or in_flight:
            while queue and len(in_flight) < cap:
                spec = queue.pop(0)
                in_flight[task.remote(spec)] = spec
            done, _ = ray.wait(list(in_flight), num_returns=1, timeout=1.0)  # returns to Python: Ctrl-C works
            for ref in done:
                spec = in_flight.pop(ref)
                try:
                    record = ray.get(ref)
                except Exception as exc:  # noqa: BLE001 - RayTaskError, WorkerCrashedError, ...
                    record = _lost_record(spec, "failed", f"{type(exc).__name__}: {exc}")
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


def _interrupted_record(spec: dict, since: str) -> dict:
    """An unfinished job of an interrupted sweep: the job's own record if it wrote one in this sweep,
    else interrupted (it had started) or not run."""
    run_dir = Path(spec["run_dir"])
    own = _read_json(run_dir / FAILED)
    if own is not None and str(own.get("started_utc", "")) >= since and own.get("status") in ("failed", "interrupted"):
        return own
    job = _read_json(run_dir / JOB)
    if job is not None and str(job.get("started_utc", "")) >= since:
        return _lost_record(spec, "interrupted", "KeyboardInterrupt: the sweep was interrupted")
    return {**_identity(spec), "status": "not run", "error": "not started: the sweep was interrupted"}


# ----------------------------------------------------------------------------------------------
# Driver
# ----------------------------------------------------------------------------------------------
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


def _fmt_s(v) -> str:
    return "-" if v is None else f"{v:.1f}"


def summary_table(records: list[dict]) -> str:
    from crane_rl.scoring import metrics as M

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
    stream=None,
) -> SweepResult:
    """Validate ``config``, connect the backend, run the jobs not yet done, print and return the summary.

    Everything that can be checked (config, conflicting earlier runs, Ray address) is checked
    before any job starts and raises :class:`SweepError`. Failed jobs do not stop the others.
    """
    stream = stream or sys.stdout
    t_start, since = time.perf_counter(), _now()

    def say(text: str) -> None:
        print(text, file=stream, flush=True)

    if backend not in BACKENDS:
        raise SweepError(f"unknown backend {backend!r}; valid backends are {list(BACKENDS)}")
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise SweepError(f"--workers must be >= 1, got {workers!r}")
    if not isinstance(cpus_per_job, int) or cpus_per_job < 1:
        raise SweepError(f"--cpus-per-job must be >= 1, got {cpus_per_job!r}")
    if address is not None and backend != "ray":
        raise SweepError("--address is for --backend ray only")
    cfg = config if isinstance(config, SweepConfig) else load_sweep_config(config)
    specs = job_specs(cfg)
    states = {s["id"]: job_state(s) for s in specs}
    conflicts = [s for s in specs if states[s["id"]] == "conflict"]
    if conflicts:
        raise SweepError(
            f"{len(conflicts)} job folder(s) in {cfg.out} hold runs with other training settings "
            f"(algo, env, seed, timesteps or train_args changed): "
            f"{[s['run_dir'] for s in conflicts][:5]}; choose a new 'out' or delete those folders"
        )
    todo = [s for s in specs if states[s["id"]] != "done"]
    n = {k: sum(v == k for v in states.values()) for k in ("done", "new", "resume", "eval")}
    grid = (
        f"{len(cfg.algos)} algo(s) x {len(cfg.envs)} env(s) x {len(cfg.residual)} residual setting(s) x "
        f"{len(cfg.seeds)} seed(s)"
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
        ray, started_ray = connect_ray(address, num_cpus=workers, timeout=connect_timeout, cpus_per_job=cpus_per_job)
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
            records[s["id"]] = {**(_read_json(Path(s["run_dir"]) / DONE) or _identity(s)), "status": "skipped"}
    if dry_run:
        for s in todo:
            records[s["id"]] = {**_identity(s), "status": f"to run ({states[s['id']]})"}
        say(summary_table([records[s["id"]] for s in specs]))
        return SweepResult(cfg.name, cfg.out, [records[s["id"]] for s in specs], backend=backend, dry_run=True)

    completed = 0
    interrupted = False
    if todo:
        cfg.out.mkdir(parents=True, exist_ok=True)
        _write_json(
            cfg.out / "sweep.json",
            {
                "name": cfg.name,
                "source": cfg.source,
                "config": cfg.raw,
                "out": str(cfg.out),
                "jobs": [s["id"] for s in specs],
                "written_utc": _now(),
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
                ok = _run_ray(ray, todo, cpus_per_job, workers, report)
            else:
                ok = _run_local(todo, workers, report)
            interrupted = not ok
        finally:
            if started_ray:
                with contextlib.suppress(Exception):
                    ray.shutdown()

    if interrupted:
        for s in todo:
            if s["id"] not in records:
                records[s["id"]] = _interrupted_record(s, since)
    ordered = [records.get(s["id"]) or {**_identity(s), "status": "not run", "error": "no result"} for s in specs]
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
        _write_json(
            cfg.out / "summary.json",
            {
                "name": cfg.name,
                "backend": backend,
                "wall_s": result.wall_s,
                "interrupted": interrupted,
                "counts": counts,
                "jobs": ordered,
                "written_utc": _now(),
            },
        )
    if not result.ok:
        say("re-run the same command to retry the failed or interrupted jobs (finished ones are skipped)")
    return result


# ----------------------------------------------------------------------------------------------
# CLI
# ----------------------------------------------------------------------------------------------
def _run_cli(args: argparse.Namespace) -> int:
    try:
        result = run_sweep(
            args.config,
            backend=args.backend,
            workers=args.workers,
            address=args.address,
            cpus_per_job=args.cpus_per_job,
            connect_timeout=args.connect_timeout,
            dry_run=args.dry_run,
        )
    except (ValueError, FileNotFoundError) as exc:
        print(f"crane-rl sweep: error: {exc}", file=sys.stderr)
        print("no job was started", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # before any job started (while validating or connecting)
        print("crane-rl sweep: interrupted", file=sys.stderr)
        return 130
    return result.exit_code


def add_sweep_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``crane-rl sweep`` (``set_defaults(func=...)``; the func returns an exit code)."""
    p = subparsers.add_parser(
        "sweep",
        help="train + evaluate an algo x env x seed grid (local processes or Ray)",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("config", help=f"sweep YAML file, or a packaged sweep name ({', '.join(packaged_sweeps())})")
    p.add_argument(
        "--backend",
        choices=BACKENDS,
        default="local",
        help="local: a process pool (default); ray: one Ray task per job on --address",
    )
    p.add_argument(
        "--workers",
        type=int_at_least(1),
        default=None,
        help="local: parallel worker processes (default 1); ray: most jobs in flight (default: all; "
        "with --address local also the CPUs of the started instance)",
    )
    p.add_argument(
        "--address",
        default=None,
        help="--backend ray: 'auto' (default: RAY_ADDRESS or the `ray start` cluster), 'local' (start "
        "Ray here), HOST:PORT or ray://HOST:PORT",
    )
    p.add_argument("--cpus-per-job", type=int_at_least(1), default=1, help="Ray CPUs reserved per job (default 1)")
    p.add_argument(
        "--connect-timeout", type=float, default=15.0, help="seconds to wait for the Ray address to answer (default 15)"
    )
    p.add_argument("--dry-run", action="store_true", help="validate and list the jobs and their state; run nothing")
    p.set_defaults(func=_run_cli)
    return p

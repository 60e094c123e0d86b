"""Sweep configs: reading the YAML and checking every key and value before any job starts.

The ``train_args`` / ``algo_args`` keys are :class:`~crane_rl.baselines.TrainConfig` field names
(minus the ones the sweep sets itself, ``MANAGED_TRAIN_FIELDS``); each job's TrainConfig is
built by :func:`train_config_for`.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib.resources import files
from pathlib import Path
from typing import Any

import gymnasium as gym

import crane_rl
from crane_rl.baselines.hyperparams import ALGOS, load_hyperparams, parse_params
from crane_rl.baselines.train_cli import parse_env_kwargs
from crane_rl.baselines.train_config import TrainConfig, train_config_fields
from crane_rl.tasks.suites import available_suites, load_suite
from crane_rl.util.checks import parse_yaml

__all__ = [
    "EVAL_KEYS",
    "MANAGED_TRAIN_FIELDS",
    "VALID_KEYS",
    "SweepConfig",
    "SweepError",
    "load_sweep_config",
    "packaged_sweeps",
    "train_config_for",
    "valid_train_arg_keys",
]

VALID_KEYS = ("name", "out", "algos", "envs", "seeds", "residual", "timesteps", "train_args", "algo_args", "eval")
EVAL_KEYS = ("suites", "episodes")
#: TrainConfig fields the sweep sets itself (not allowed in train_args / algo_args)
MANAGED_TRAIN_FIELDS = ("algo", "env_id", "seed", "residual", "timesteps", "run_dir", "resume", "export_weights")
#: TrainConfig fields the sweep sets unless train_args does
TRAIN_DEFAULTS = {"verbose": 0, "progress": False}
NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")


class SweepError(ValueError):
    """Bad sweep input (config, backend or Ray address): raised before any job starts."""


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
        packaged = _packaged_sweeps() / f"{name}.yaml" if NAME_RE.match(name) else None
        if packaged is None or not packaged.is_file():
            raise FileNotFoundError(
                f"sweep config not found: {config} (a YAML file, or a packaged sweep: {packaged_sweeps()})"
            )
        text, source = packaged.read_text(), f"crane_rl.configs/sweeps/{name}.yaml"
    try:
        data = parse_yaml(text, source)
    except ValueError as exc:
        raise SweepError(str(exc)) from None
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


def valid_train_arg_keys() -> list[str]:
    """The keys train_args / algo_args may hold: TrainConfig's fields the sweep does not set."""
    return [f for f in train_config_fields() if f not in MANAGED_TRAIN_FIELDS]


def _check_train_args(value, where: str) -> dict:
    """Normalise a train_args mapping (keys as TrainConfig fields); TrainConfig checks the values later."""
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise SweepError(
            f"{where} must be a mapping of TrainConfig fields (crane-rl train flags without dashes) to values"
        )
    valid = valid_train_arg_keys()
    out = {}
    for key, v in value.items():
        name = str(key).lstrip("-").replace("-", "_")
        if name in MANAGED_TRAIN_FIELDS:
            raise SweepError(
                f"{where}: {key!r} is set by the sweep itself (use the top-level keys algos, envs, "
                f"seeds, residual, timesteps); valid keys are {valid}"
            )
        if name not in valid:
            raise SweepError(f"{where}: unknown key {key!r}; valid keys are {valid}")
        if name in _MAPPING_ARGS:
            v = _as_mapping(f"{where}.{name}", v, *_MAPPING_ARGS[name])
        if name == "hyperparams" and isinstance(v, str):
            v = str(Path(v).expanduser().resolve())  # relative to the current folder; workers may start elsewhere
        out[name] = v
    return out


def _merge_args(common: dict, specific: dict) -> dict:
    merged = {**TRAIN_DEFAULTS, **common}
    for key, v in specific.items():
        if key in ("params", "env_kwargs") and isinstance(merged.get(key), dict):
            merged[key] = {**merged[key], **v}
        else:
            merged[key] = v
    return merged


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


#: train args that are mappings, written in a sweep file either as one or in their CLI text form:
#: name -> (is the CLI form, parse it, what the mapping holds)
_MAPPING_ARGS = {
    "params": (
        lambda v: isinstance(v, list) and all(isinstance(x, str) for x in v),
        parse_params,
        "hyperparameter -> value",
    ),
    "env_kwargs": (lambda v: isinstance(v, str), parse_env_kwargs, "env keyword arguments"),
}


def _as_mapping(where: str, value: Any, is_text: Callable[[Any], bool], parse: Callable[[Any], dict], holds: str):
    if is_text(value):
        try:
            value = parse(value)
        except ValueError as exc:
            raise SweepError(f"{where}: {exc}") from None
    if not isinstance(value, dict):
        raise SweepError(f"{where} must be a mapping of {holds}, got {value!r}")
    return value


def load_sweep_config(config: str | os.PathLike | dict, *, check_runtime: bool = True) -> SweepConfig:
    """Read and validate a sweep config (a path, a packaged name, or an already-loaded mapping).

    ``check_runtime``: also check the hyperparameters (SB3's constructor arguments), env kwargs
    (by building each env once) and the TrainConfig of every job.
    Raises :class:`SweepError` (a ValueError) naming the key and the valid values.
    """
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
    if not isinstance(name, str) or not NAME_RE.match(name):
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


def merged_train_args(cfg: SweepConfig, algo: str) -> dict:
    """The train_args of ``algo``'s jobs: defaults, then train_args, then algo_args[algo]."""
    return _merge_args(cfg.train_args, cfg.algo_args.get(algo, {}))


def train_config_for(
    cfg: SweepConfig,
    algo: str,
    env_id: str,
    residual: bool,
    seed: int,
    run_dir: Path | None = None,
    export_weights: Path | None = None,
) -> TrainConfig:
    """The TrainConfig of one job; a bad value is a :class:`SweepError` naming the field."""
    try:
        return TrainConfig(
            algo=algo,
            env_id=env_id,
            seed=seed,
            residual=residual,
            timesteps=cfg.timesteps,
            run_dir=run_dir,
            export_weights=export_weights,
            **merged_train_args(cfg, algo),
        )
    except ValueError as exc:
        raise SweepError(f"{cfg.source}: {algo}: bad train_args ({exc})") from None


def _check_runtime(cfg: SweepConfig) -> None:
    """Every job's TrainConfig, its hyperparameters and env kwargs, before any job."""
    checked_envs = set()
    for algo in cfg.algos:
        where = f"{cfg.source}: {algo}"
        for env_id in cfg.envs:
            for residual in cfg.residual:
                train = train_config_for(cfg, algo, env_id, residual, seed=0)
            try:
                load_hyperparams(algo, env_id, train.hyperparams, train.params)
            except (ValueError, FileNotFoundError) as exc:
                raise SweepError(f"{where}: {exc}") from None
            key = (env_id, json.dumps(train.env_kwargs, sort_keys=True))
            if key not in checked_envs:
                checked_envs.add(key)
                try:
                    gym.make(env_id, **train.env_kwargs).close()
                except Exception as exc:  # noqa: BLE001 - any construction failure is the config's
                    raise SweepError(
                        f"{where}: cannot make {env_id} with env_kwargs {train.env_kwargs}: {type(exc).__name__}: {exc}"
                    ) from None

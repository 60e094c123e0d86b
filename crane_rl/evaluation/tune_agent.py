"""``crane-rl tune``: Optuna hyperparameter studies of the learned agents, on the val suite and training draws only.

Usage::

    crane-rl tune --algo {ppo,sac} --env ID [--residual [--residual-base NAME] [--residual-scale S]]
                  [--trials N] [--timesteps T] [--n-envs N] [--vec-env {batched,dummy,subproc}]
                  [--eval-freq N] [--eval-episodes N] [--env-kwargs JSON] [--hyperparams FILE]
                  [--spaces FILE] [--seed N] [--out DIR] [--storage URL] [--study-name NAME]
                  [--workers N] [--backend {local,ray}] [--address ADDR] [--connect-timeout S]
                  [--pruner-startup N] [--pruner-warmup-evals N] [--heartbeat S] [--export-only]

Each trial is one short ``crane_rl.baselines.train`` run (``TrainConfig``: the flags above, v1-score
selection, the trial's hyperparameters in ``<out>/trials/<number>/hyperparams.yaml``) in
``<out>/trials/<number>/`` (its output in ``train.log``; ``checkpoints/`` is deleted when the trial
ends, ``best/`` and ``scores.csv`` stay). The objective, maximised, is the run's best IQM v1 score on
the env's val suite (0 = zero policy, 1 = DPF), over the validations ``ScoreEval`` runs every
``--eval-freq`` env steps *after the start*: the validation at step 0 scores the untrained policy,
which for a residual is its base, and counting it would put the base's score under every trial (a
residual that only loses would tie one that holds). It is read from ``scores.csv`` and checked
against ``best/selection.json`` and against the scores the trial was told during training. The policies train on
the training sampler's draws; test, ood and robust suites are never touched.

Pruning: every validation after the start is reported to the trial (``trial.report(score, env_steps)``); Optuna's
MedianPruner (no pruning before ``--pruner-startup`` trials finished, nor before
``--pruner-warmup-evals`` x ``--eval-freq`` env steps of a trial) stops a trial whose best score so
far is below the median of the earlier trials' scores at the same step (``optuna.TrialPruned``, raised from ``train``'s ``on_score`` hook).
The sampler is TPE, seeded by ``--seed`` (also every trial's training seed).

Search spaces: ``configs/tune_spaces.yaml`` (packaged as ``crane_rl.configs``; ``--spaces FILE`` for
another), one section per algorithm; its header explains the format. Keys not sampled keep the
packaged entry's values (``configs/hyperparams/<algo>.yaml``, or ``--hyperparams FILE``).

Storage: an Optuna RDB storage, any SQLAlchemy URL (``--storage postgresql://USER:PASSWORD@HOST/DB``
lets several machines share one study); default ``sqlite:///<out>/study.db`` (embedded). Re-running
the same command resumes the study (``load_if_exists``) and runs trials until it holds ``--trials``
finished (complete + pruned) ones; a study created with other settings (algo, env, budget, spaces,
base hyperparameters, ...) is refused. Every process beats a heartbeat (``--heartbeat`` s) for its
running trial: a trial whose process was killed is failed once its heartbeat is 2 x ``--heartbeat``
old and re-queued once with the same parameters (Optuna's RetryHeartbeatStaleTrialCallback), so
it is never counted. Default ``--out``: ``runs/tune/<study-name>``, the study name
``<algo>[-residual[-<base>]]-<env-name>``.

Parallelism: ``--workers N`` processes, each running trials against the shared storage (local
``spawn`` processes; or, with ``--backend ray``, N Ray tasks of one CPU on the cluster at
``--address`` as ``crane-rl sweep`` connects to it: every node needs crane-rl, ``<out>`` on a
shared file system, and a storage all of them reach; prefer a PostgreSQL URL to SQLite there).
Each worker's sampler is seeded from ``--seed``, its index and the study's trial count, and lies
about running trials (TPE's constant liar), so workers do not repeat each other.

Outputs (rewritten atomically after every trial; ``--export-only`` only rewrites them from the
storage): ``<out>/trials.csv`` (the study's trials), ``<out>/best.yaml`` (the best trial's
hyperparameters as an rl-zoo3 entry keyed by env id, in the format of
``configs/hyperparams/<algo>.yaml``: paste it there; ``n_timesteps`` is the packaged entry's, the
residual scale and the trial budget are in its header) and ``<out>/README.md`` (the command, the
trial counts, the best value and parameters). Exit code 0 when the study holds ``--trials``
finished trials, 1 when a worker stopped early (3 failed trials in a row), 2 for bad input.
"""

from __future__ import annotations

import argparse
import ast
import contextlib
import json
import math
import multiprocessing as mp
import os
import re
import shlex
import shutil
import sys
import time
import warnings
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from importlib.resources import files
from pathlib import Path
from typing import Any

import gymnasium as gym
import pandas as pd
import yaml

from crane_rl.baselines.hyperparams import (
    ALGOS,
    ZOO_KEYS_UNSUPPORTED,
    load_hyperparams,
    valid_hyperparam_keys,
    validate_hyperparams,
)
from crane_rl.baselines.policies import RESIDUAL_BASE_NAMES
from crane_rl.baselines.runfiles import write_yaml
from crane_rl.baselines.score_log import SCORE_LOG, ScoreRow, read_scores, read_selection
from crane_rl.baselines.train_cli import parse_env_kwargs
from crane_rl.baselines.train_config import VEC_ENVS, TrainConfig, default_selection
from crane_rl.baselines.training import train
from crane_rl.baselines.training_envs import val_suite
from crane_rl.evaluation.sweep.backends import BACKENDS, connect_ray
from crane_rl.util.atomic import write_files
from crane_rl.util.checks import int_at_least, parse_yaml
from crane_rl.util.commands import add_command
from crane_rl.util.lifetime import die_with_parent

__all__ = [
    "TuneResult",
    "add_tune_agent_parser",
    "default_study_name",
    "export_study",
    "fit_batch_size",
    "load_spaces",
    "make_objective",
    "merge_policy_kwargs",
    "open_study",
    "recorded_best_score",
    "run_tune",
    "run_worker",
    "study_settings",
    "trial_hyperparams",
]

#: where a study's settings live in its storage (the study's user attributes)
SETTINGS_ATTR = "crane_rl_tune"
TRIALS = "trials"
LOG = "train.log"
#: space keys that are not SB3 arguments: (where they go, what they are)
SPECIAL_KEYS = {
    "net_arch": "policy_kwargs' net_arch (choices: label -> layers)",
    "log_std_init": "policy_kwargs' log_std_init",
    "residual_scale": "TrainConfig.residual_scale (residual studies)",
}
POLICY_KWARGS_KEYS = ("net_arch", "log_std_init")
#: hyperparameters a space may not sample, and why
NOT_SAMPLED = {
    "n_timesteps": "the trials' budget is --timesteps",
    "n_envs": "set by --n-envs",
    "policy": "the policy class is the entry's",
    "policy_kwargs": "sample net_arch and log_std_init instead",
    "normalize": "observation normalisation is the entry's",
    "normalize_kwargs": "observation normalisation is the entry's",
}
DISTRIBUTION_FIELDS = {"float": {"low", "high", "log", "step"}, "int": {"low", "high", "log", "step"}}
#: a worker stops after this many failed trials in a row (a systematic error would fail them all)
MAX_CONSECUTIVE_FAILURES = 3
_NAME = re.compile(r"^[A-Za-z0-9_.-]+$")


def _optuna():
    try:
        import optuna
    except ImportError as exc:
        raise ValueError(f"crane-rl tune needs Optuna (the rl extra: pip install 'crane-rl[rl]'): {exc}") from None
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    return optuna


# --- search spaces ------------------------------------------------------------------------------


def _spaces_source(path):
    return files("crane_rl.configs") / "tune_spaces.yaml" if path is None else Path(path)


def load_spaces(path: str | os.PathLike | None = None) -> dict[str, dict[str, dict]]:
    """The search spaces (algo -> key -> distribution) of ``path`` (default: the packaged
    ``configs/tune_spaces.yaml``), every key and field checked; errors name the file, the
    algorithm and the key."""
    source = _spaces_source(path)
    try:
        text = source.read_text()
    except FileNotFoundError:
        raise FileNotFoundError(f"search-space file not found: {source}") from None
    data = parse_yaml(text, str(source))
    if not isinstance(data, dict) or not data:
        raise ValueError(f"{source}: expected a mapping of algorithm -> search space")
    unknown = sorted(str(k) for k in data if k not in ALGOS)
    if unknown:
        raise ValueError(f"{source}: unknown algorithm(s) {unknown}; valid algorithms are {list(ALGOS)}")
    spaces = {}
    for algo, section in data.items():
        if not isinstance(section, dict) or not section:
            raise ValueError(f"{source} [{algo}]: expected a mapping of key -> distribution")
        spaces[algo] = {
            str(key): _check_entry(algo, key, entry, f"{source} [{algo}]") for key, entry in section.items()
        }
    return spaces


def _number(value, where: str) -> float:
    if isinstance(value, str):  # YAML reads 1e-5 (no dot) as text
        with contextlib.suppress(ValueError):
            value = float(value)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{where} must be a finite number, got {value!r}")
    return float(value)


def _integer(value, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ValueError(f"{where} must be an integer, got {value!r}")
    return value


def _check_entry(algo: str, key, entry, where: str) -> dict:
    """One key's distribution, normalised: {type, low, high, log, step} or {type, choices}."""
    valid = sorted(
        set(SPECIAL_KEYS) | (set(valid_hyperparam_keys(algo)) - set(NOT_SAMPLED) - set(ZOO_KEYS_UNSUPPORTED))
    )
    if key in NOT_SAMPLED:
        raise ValueError(f"{where}: key {key!r} cannot be sampled ({NOT_SAMPLED[key]})")
    if key not in valid:
        raise ValueError(f"{where}: unknown key {key!r} for {algo}; valid keys are {valid}")
    here = f"{where} {key}"
    if not isinstance(entry, dict) or "type" not in entry:
        raise ValueError(f"{here}: expected a mapping with a type (float, int or categorical), got {entry!r}")
    kind = entry["type"]
    allowed = DISTRIBUTION_FIELDS.get(kind, {"choices"} if kind == "categorical" else None)
    if allowed is None:
        raise ValueError(f"{here}: unknown type {kind!r}; valid types are ['float', 'int', 'categorical']")
    extra = sorted(str(k) for k in entry if k != "type" and k not in allowed)
    if extra:
        raise ValueError(f"{here}: unknown field(s) {extra} for type {kind}; valid fields are {sorted(allowed)}")
    if kind == "categorical":
        choices = entry.get("choices")
        if isinstance(choices, dict) and choices and all(isinstance(k, str) for k in choices):
            values = list(choices.values())
        elif isinstance(choices, list) and choices and all(isinstance(c, (str, int, float, bool)) for c in choices):
            if len(set(map(repr, choices))) != len(choices):
                raise ValueError(f"{here}: choices repeat a value: {choices}")
            values = list(choices)
        else:
            raise ValueError(
                f"{here}: choices must be a non-empty list of numbers or strings, or a mapping of "
                f"label -> value, got {choices!r}"
            )
        out = {"type": kind, "choices": choices}
    else:
        missing = sorted({"low", "high"} - set(entry))
        if missing:
            raise ValueError(f"{here}: missing field(s) {missing}")
        convert = _number if kind == "float" else _integer
        low, high = convert(entry["low"], f"{here} low"), convert(entry["high"], f"{here} high")
        log = entry.get("log", False)
        if not isinstance(log, bool):
            raise ValueError(f"{here} log must be true or false, got {log!r}")
        if low > high:
            raise ValueError(f"{here}: low {low!r} is above high {high!r}")
        if log and low <= 0:
            raise ValueError(f"{here}: a log scale needs low > 0, got {low!r}")
        step = entry.get("step")
        if step is not None:
            step = convert(step, f"{here} step")
            if step <= 0 or log:
                raise ValueError(f"{here}: step must be > 0 and not combined with log, got {step!r}")
        out = {"type": kind, "low": low, "high": high, "log": log, "step": step}
        values = [low, high]
    for value in values:
        _check_value(algo, key, value, here)
    return out


def _check_value(algo: str, key: str, value, where: str) -> None:
    """A value the distribution can give is one the key accepts."""
    if key == "net_arch":
        layers = value.values() if isinstance(value, dict) else [value]
        if not all(isinstance(v, list) and v and all(_is_width(w) for w in v) for v in layers):
            raise ValueError(
                f"{where}: a net_arch must be a list of layer widths (or a mapping of them), got {value!r}"
            )
    elif key == "log_std_init":
        _number(value, f"{where} value")
    elif key == "residual_scale":
        if _number(value, f"{where} value") <= 0:
            raise ValueError(f"{where}: residual_scale must be > 0, got {value!r}")
    else:
        validate_hyperparams(algo, {key: value}, where=where)


def _is_width(w) -> bool:
    return isinstance(w, int) and not isinstance(w, bool) and w >= 1


# --- a study's settings -------------------------------------------------------------------------


def study_settings(
    algo: str,
    env_id: str,
    *,
    residual: bool = False,
    residual_base: str = "dpf",
    residual_scale: float | None = None,
    timesteps: int | None = None,
    n_envs: int | None = None,
    vec_env: str = "batched",
    eval_freq: int | None = None,
    eval_episodes: int | None = None,
    env_kwargs: dict | None = None,
    hyperparams: str | os.PathLike | None = None,
    spaces: str | os.PathLike | None = None,
    seed: int = 0,
) -> dict:
    """Everything that decides a trial's value, checked (as plain data: stored in the study, sent to
    workers). ``residual_scale`` None: sampled when the space has it, else TrainConfig's 0.5."""
    env_kwargs = dict(env_kwargs or {})
    probe = dict(
        algo=algo,
        env_id=env_id,
        seed=seed,
        residual=residual,
        residual_base=residual_base,
        residual_scale=0.5 if residual_scale is None else residual_scale,
        timesteps=timesteps,
        n_envs=n_envs,
        vec_env=vec_env,
        eval_episodes=eval_episodes,
        eval_freq=eval_freq,
        env_kwargs=env_kwargs,
        verbose=0,
    )
    TrainConfig(**probe)  # field errors name the field
    if default_selection(env_id) != "v1-score":
        raise ValueError(
            f"crane-rl tune scores trials by the v1 score on the val suite: {env_id} is not a benchmark-v1 "
            "id with a val suite (use a *-v1 id)"
        )
    if eval_episodes == 0:
        raise ValueError("--eval-episodes must be >= 1: every trial is scored on the val suite")
    base = load_hyperparams(algo, env_id, hyperparams)
    all_spaces = load_spaces(spaces)
    if algo not in all_spaces:
        raise ValueError(f"{_spaces_source(spaces)}: no search space for {algo} (sections: {sorted(all_spaces)})")
    space = dict(all_spaces[algo])
    scale = residual_scale
    if residual and scale is None and "residual_scale" not in space:
        scale = 0.5
    if not residual or scale is not None:
        space.pop("residual_scale", None)  # not sampled: not part of the study
    timesteps = timesteps or int(float(base.get("n_timesteps", 1_000_000)))
    env = None
    try:
        env = gym.make(env_id, **env_kwargs)
        env.reset(seed=0)
    except Exception as exc:  # noqa: BLE001 - any failure here is the flags'
        raise ValueError(
            f"{env_id} with env kwargs {env_kwargs} fails to build or reset: {type(exc).__name__}: {exc}"
        ) from None
    finally:
        if env is not None:
            env.close()
    suite = val_suite(env_id)
    settings = {
        "algo": algo,
        "env_id": env_id,
        "residual": residual,
        "residual_base": residual_base if residual else None,
        "residual_scale": float(scale) if residual and scale is not None else None,
        "timesteps": int(timesteps),
        "n_envs": int(n_envs or base.get("n_envs", 1)),
        "vec_env": vec_env,
        "eval_freq": int(eval_freq or max(timesteps // 10, 1)),
        "eval_episodes": eval_episodes,
        "val_suite": suite.name,
        "val_episodes": len(suite) if eval_episodes is None else min(eval_episodes, len(suite)),
        "env_kwargs": env_kwargs,
        "seed": seed,
        "base_hyperparams": base,
        "space": space,
    }
    return json.loads(json.dumps(settings))  # plain JSON data, as the storage gives it back


def default_study_name(settings: dict) -> str:
    """``<algo>[-residual[-<base>]]-<env-name>``, e.g. ``ppo-residual-TowerCrane-v1``."""
    label = settings["algo"]
    if settings["residual"]:
        label += "-residual" + ("" if settings["residual_base"] == "dpf" else f"-{settings['residual_base']}")
    return f"{label}-{settings['env_id'].split('/')[-1].replace(':', '-')}"


# --- storage and study --------------------------------------------------------------------------


def _display_url(url: str) -> str:
    """``url`` with its password hidden (as given when it does not parse)."""
    import sqlalchemy

    try:
        return sqlalchemy.engine.make_url(url).render_as_string(hide_password=True)
    except Exception:  # noqa: BLE001 - ArgumentError, ValueError: _absolute_url says what is wrong
        return url


def _absolute_url(url: str) -> str:
    """A SQLAlchemy URL, checked; a relative SQLite path made absolute (workers may run elsewhere)."""
    import sqlalchemy

    try:
        parsed = sqlalchemy.engine.make_url(url)
    except Exception as exc:  # noqa: BLE001 - ArgumentError, ValueError
        raise ValueError(
            f"--storage {url!r} is not an SQLAlchemy URL ({exc}); e.g. sqlite:///runs/tune/study.db or "
            "postgresql://USER:PASSWORD@HOST/DB"
        ) from None
    if parsed.get_backend_name() == "sqlite" and parsed.database and parsed.database != ":memory:":
        db = Path(parsed.database).absolute()
        if not db.parent.is_dir():
            raise ValueError(f"--storage {url!r}: the folder {db.parent} of the SQLite database does not exist")
        parsed = parsed.set(database=str(db))
    return parsed.render_as_string(hide_password=False)


def _storage(url: str, heartbeat: int | None = None):
    """Optuna's RDB storage at ``url`` (with ``heartbeat``: stale running trials failed and re-queued)."""
    optuna = _optuna()
    kwargs: dict[str, Any] = {}
    if url.startswith("sqlite"):
        kwargs["engine_kwargs"] = {"connect_args": {"timeout": 60}}  # several workers share the file
    if heartbeat is not None:
        retry = getattr(optuna.storages, "RetryHeartbeatStaleTrialCallback", None)
        if retry is not None:  # optuna >= 4.9
            kwargs.update(heartbeat_interval=heartbeat, heartbeat_stale_trial_callback=retry(max_retry=1))
        else:
            kwargs.update(
                heartbeat_interval=heartbeat, failed_trial_callback=optuna.storages.RetryFailedTrialCallback(1)
            )
    try:
        return optuna.storages.RDBStorage(url, **kwargs)
    except Exception as exc:  # noqa: BLE001 - driver missing, server unreachable, not a database, ...
        cause = f" ({type(exc.__cause__).__name__}: {_first_line(exc.__cause__)})" if exc.__cause__ else ""
        raise ValueError(
            f"--storage {_display_url(url)}: cannot open the study database: {type(exc).__name__}: "
            f"{_first_line(exc)}{cause}"
        ) from None


def _first_line(exc: BaseException) -> str:
    return (str(exc).strip().splitlines() or [""])[0]


def _sampler(settings: dict, worker: int, n_trials: int):
    optuna = _optuna()
    seed = (int(settings["seed"]) + 100_000 * worker + n_trials) % 2**32  # a fresh study, one worker: --seed
    return optuna.samplers.TPESampler(seed=seed, constant_liar=True)


def _pruner(settings: dict, startup: int, warmup_evals: int):
    optuna = _optuna()
    return optuna.pruners.MedianPruner(n_startup_trials=startup, n_warmup_steps=warmup_evals * settings["eval_freq"])


def open_study(
    url: str, name: str, settings: dict, *, heartbeat: int | None = None, sampler=None, pruner=None, create=True
):
    """The study ``name`` at ``url``, created (``create``) with ``settings`` or loaded; a study made
    with other settings is refused, naming what differs."""
    optuna = _optuna()
    storage = _storage(url, heartbeat)
    shown = _display_url(url)
    try:
        if create:
            study = optuna.create_study(
                storage=storage,
                study_name=name,
                direction="maximize",
                sampler=sampler,
                pruner=pruner,
                load_if_exists=True,
            )
        else:
            study = optuna.load_study(storage=storage, study_name=name, sampler=sampler, pruner=pruner)
    except KeyError:
        names = optuna.study.get_all_study_names(storage)
        raise ValueError(f"no study {name!r} in {shown} (studies there: {names})") from None
    if study.direction != optuna.study.StudyDirection.MAXIMIZE:
        raise ValueError(f"study {name!r} in {shown} minimises; crane-rl tune's studies maximise the v1 score")
    stored = study.user_attrs.get(SETTINGS_ATTR)
    if stored is None:
        if study.trials:
            raise ValueError(f"study {name!r} in {shown} was not made by crane-rl tune; choose another --study-name")
        study.set_user_attr(SETTINGS_ATTR, settings)
    elif stored != settings:
        changed = sorted(k for k in set(stored) | set(settings) if stored.get(k) != settings.get(k))
        detail = "; ".join(
            f"{k}: {stored.get(k)!r} -> {settings.get(k)!r}"
            if k not in ("space", "base_hyperparams")
            else f"{k} differs"
            for k in changed
        )
        raise ValueError(
            f"study {name!r} in {shown} was created with other settings ({detail}); resume it with its "
            "settings or choose another --study-name (or --out)"
        )
    return study


# --- a trial ------------------------------------------------------------------------------------


def _suggest(trial, key: str, entry: dict):
    if entry["type"] == "categorical":
        choices = entry["choices"]
        if isinstance(choices, dict):
            return choices[trial.suggest_categorical(key, list(choices))]
        return trial.suggest_categorical(key, choices)
    if entry["type"] == "float":
        return trial.suggest_float(key, entry["low"], entry["high"], log=entry["log"], step=entry["step"])
    return trial.suggest_int(key, entry["low"], entry["high"], log=entry["log"], step=entry["step"] or 1)


def merge_policy_kwargs(base, updates: dict):
    """``policy_kwargs`` with ``updates`` set: a mapping stays one, rl-zoo3's ``dict(...)`` text stays
    text (its other arguments, ``activation_fn=nn.Tanh`` say, kept verbatim)."""
    if not updates:
        return base
    if base is None:
        return "dict(" + ", ".join(f"{k}={v!r}" for k, v in updates.items()) + ")"
    if isinstance(base, dict):
        return {**base, **updates}
    try:
        node = ast.parse(str(base).strip(), mode="eval").body
    except SyntaxError as exc:
        raise ValueError(f"cannot parse policy_kwargs {base!r}: {exc}") from None
    values = {k: ast.parse(repr(v), mode="eval").body for k, v in updates.items()}
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "dict" and not node.args:
        keywords = {kw.arg: kw.value for kw in node.keywords} | values
        node.keywords = [ast.keyword(arg=k, value=v) for k, v in keywords.items()]
    elif isinstance(node, ast.Dict) and all(isinstance(k, ast.Constant) for k in node.keys):
        items = {k.value: v for k, v in zip(node.keys, node.values)} | values
        node.keys, node.values = [ast.Constant(k) for k in items], list(items.values())
    else:
        raise ValueError(f"policy_kwargs {base!r} is neither dict(...) nor a {{...}} literal")
    return ast.unparse(node)


def fit_batch_size(hp: dict) -> int:
    """PPO: the largest divisor of the rollout (``n_steps * n_envs``) not above ``batch_size`` (>= 2
    where one exists), so every mini-batch is whole (SB3 warns of a truncated one otherwise)."""
    rollout = int(hp.get("n_steps", 2048)) * int(hp.get("n_envs", 1))
    wanted = min(int(hp.get("batch_size", 64)), rollout)
    return next((d for d in range(wanted, 1, -1) if rollout % d == 0), rollout)


def trial_hyperparams(trial, settings: dict) -> tuple[dict, float | None]:
    """(the trial's whole hyperparameter entry, its residual scale or None): the base entry with the
    sampled values, the trial budget and n_envs; validated."""
    hp = dict(settings["base_hyperparams"])
    hp.update(n_timesteps=settings["timesteps"], n_envs=settings["n_envs"])
    scale = settings["residual_scale"] if settings["residual"] else None
    policy = {}
    for key, entry in settings["space"].items():
        value = _suggest(trial, key, entry)
        if key == "residual_scale":
            scale = float(value)
        elif key in POLICY_KWARGS_KEYS:
            policy[key] = value
        else:
            hp[key] = value
    hp["policy_kwargs"] = merge_policy_kwargs(hp.get("policy_kwargs"), policy)
    if hp["policy_kwargs"] is None:
        del hp["policy_kwargs"]
    if settings["algo"] == "ppo":
        hp["batch_size"] = fit_batch_size(hp)
    validate_hyperparams(settings["algo"], hp, where=f"trial {trial.number}")
    return hp, scale


def _check(condition: bool, where: Path, what: str) -> None:
    if not condition:
        raise ValueError(f"{where}: {what}")


def recorded_best_score(
    run_dir: Path, suite: str, episodes: int, timesteps: int, reported: list[ScoreRow] | None = None
) -> tuple[float, int]:
    """(best IQM v1 score after the start, its env step) of a finished trial's run (the objective:
    module docstring), read from ``scores.csv`` and checked against ``best/selection.json`` (and the
    rows the trial was told, ``reported``): the suite, the episode count, finite scores, steps rising
    to the budget, the selection the log's best."""
    run_dir = Path(run_dir)
    path = run_dir / "best" / "selection.json"
    try:
        selection = read_selection(run_dir / "best")
    except ValueError as exc:
        raise ValueError(f"{path}: not JSON ({exc})") from None
    _check(isinstance(selection, dict), path, "missing, or not a JSON object")
    _check(selection.get("selected_by") == "v1-score", path, f"selected_by is {selection.get('selected_by')!r}")
    _check(selection.get("suite") == suite, path, f"suite is {selection.get('suite')!r}, not {suite!r}")
    _check(selection.get("episodes") == episodes, path, f"episodes is {selection.get('episodes')!r}, not {episodes}")
    score, step = selection.get("iqm_score"), selection.get("num_timesteps")
    _check(isinstance(score, float) and math.isfinite(score), path, f"iqm_score {score!r} is not a finite number")
    _check(isinstance(step, int) and not isinstance(step, bool), path, f"num_timesteps {step!r} is not an integer")
    log = run_dir / SCORE_LOG
    rows = read_scores(log)
    _check(bool(rows), log, "missing or empty")
    steps = [r.env_steps for r in rows]
    _check(steps == sorted(set(steps)) and steps[0] >= 0, log, f"env_steps {steps} do not rise")
    _check(
        steps[-1] >= timesteps, log, f"the last validation is at {steps[-1]} env steps, before the budget {timesteps}"
    )
    _check(all(r.episodes == episodes for r in rows), log, f"not every validation scored {episodes} episodes")
    _check(all(math.isfinite(r.iqm_score) for r in rows), log, "a score is not finite")
    best = max(r.iqm_score for r in rows)
    _check(best == score, path, f"iqm_score {score!r} is not {log.name}'s best {best!r}")
    _check(any(r.env_steps == step and r.iqm_score == score for r in rows), path, f"no validation at {step} scored it")
    if reported is not None:
        told = [(r.env_steps, r.iqm_score) for r in reported]
        _check(told == [(r.env_steps, r.iqm_score) for r in rows], log, f"differs from the scores reported {told}")
    trained = [r for r in rows if r.env_steps > 0]
    _check(bool(trained), log, "no validation after the start")
    top = max(trained, key=lambda r: r.iqm_score)
    return top.iqm_score, top.env_steps


def make_objective(settings: dict, out: Path, verbose: int = 1):
    """The study's objective: one training run per trial (module docstring), its recorded best score."""
    optuna = _optuna()
    out = Path(out)

    def run(trial) -> float:
        hp, scale = trial_hyperparams(trial, settings)
        run_dir = out / TRIALS / str(trial.number)
        if (run_dir / "config.yaml").exists():
            raise ValueError(f"{run_dir} already holds a run (another study's trial?); use another --out")
        run_dir.mkdir(parents=True, exist_ok=True)
        hp_file = run_dir / "hyperparams.yaml"
        write_yaml(hp_file, {settings["env_id"]: hp})
        trial.set_user_attr("hyperparams", hp)
        trial.set_user_attr("run_dir", f"{TRIALS}/{trial.number}")
        if scale is not None:
            trial.set_user_attr("residual_scale", scale)
        config = TrainConfig(
            algo=settings["algo"],
            env_id=settings["env_id"],
            seed=settings["seed"],
            residual=settings["residual"],
            residual_base=settings["residual_base"] or "dpf",
            residual_scale=0.5 if scale is None else scale,
            timesteps=settings["timesteps"],
            n_envs=settings["n_envs"],
            vec_env=settings["vec_env"],
            run_dir=run_dir,
            hyperparams=hp_file,
            env_kwargs=settings["env_kwargs"],
            eval_episodes=settings["eval_episodes"],
            selection="v1-score",
            eval_freq=settings["eval_freq"],
            checkpoint_freq=settings["timesteps"],
            verbose=verbose,
        )
        reported: list[ScoreRow] = []

        def on_score(row: ScoreRow) -> None:
            reported.append(row)
            if row.env_steps == 0:
                return  # the untrained policy (a residual's base): not the trial's result
            trial.report(row.iqm_score, row.env_steps)
            if trial.should_prune():
                trial.set_user_attr("pruned_at_steps", row.env_steps)
                raise optuna.TrialPruned(f"IQM v1 score {row.iqm_score:.4f} at {row.env_steps} env steps")

        try:
            with (
                open(run_dir / LOG, "a", buffering=1) as log,
                contextlib.redirect_stdout(log),
                contextlib.redirect_stderr(log),
            ):
                train(config, on_score=on_score)
        finally:
            shutil.rmtree(run_dir / "checkpoints", ignore_errors=True)  # heavy (SAC's buffer); trials never resume
        score, step = recorded_best_score(
            run_dir, settings["val_suite"], settings["val_episodes"], settings["timesteps"], reported
        )
        trial.set_user_attr("objective_num_timesteps", step)
        return score

    def objective(trial) -> float:
        try:
            return run(trial)
        except optuna.TrialPruned:
            raise
        except Exception as exc:  # a failed trial: its error is kept with it (and in trials.csv)
            trial.set_user_attr("error", f"{type(exc).__name__}: {exc}"[:2000])
            raise

    return objective


# --- workers ------------------------------------------------------------------------------------


def _counts(study) -> dict[str, int]:
    counts: dict[str, int] = {}
    for t in study.get_trials(deepcopy=False):
        counts[t.state.name] = counts.get(t.state.name, 0) + 1
    counts["finished"] = counts.get("COMPLETE", 0) + counts.get("PRUNED", 0)
    return counts


def run_worker(spec: dict) -> dict:
    """One worker: trials against the shared study until it holds ``spec["trials"]`` finished ones.

    Before each trial, stale running trials are failed (and re-queued); while the running trials
    of other workers would reach the target, it waits for them instead of starting one more."""
    optuna = _optuna()
    settings, worker = spec["settings"], int(spec.get("worker", 0))
    study = open_study(spec["storage"], spec["study_name"], settings, heartbeat=spec["heartbeat"], create=False)
    study.sampler = _sampler(settings, worker, len(study.trials))
    study.pruner = _pruner(settings, spec["pruner_startup"], spec["pruner_warmup_evals"])
    objective = make_objective(settings, Path(spec["out"]), spec.get("verbose", 1))
    ran: list[int] = []
    failures = 0
    waiting = False

    def done(study, trial) -> None:
        nonlocal failures
        ran.append(trial.number)
        failures = failures + 1 if trial.state == optuna.trial.TrialState.FAIL else 0
        c = _counts(study)
        if trial.state == optuna.trial.TrialState.COMPLETE:
            what = f"IQM v1 score {trial.value:.4f} (at {trial.user_attrs.get('objective_num_timesteps')} steps)"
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
        c = _counts(study)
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


def _run_pool(spec: dict, workers: int) -> list[str]:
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


def _run_ray(spec: dict, workers: int, address: str | None, connect_timeout: float) -> list[str]:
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


# --- outputs ------------------------------------------------------------------------------------


def _cell(value):
    return json.dumps(value, sort_keys=True) if isinstance(value, (dict, list)) else value


def export_study(study, out: Path, command: str | None = None) -> list[Path]:
    """Write ``trials.csv``, ``best.yaml`` (when a trial completed) and ``README.md`` into ``out``."""
    optuna = _optuna()
    out = Path(out)
    settings = study.user_attrs.get(SETTINGS_ATTR) or {}
    trials = study.get_trials(deepcopy=False)
    attrs = ("number", "state", "value", "datetime_start", "datetime_complete", "duration", "params", "user_attrs")
    if trials:
        table = study.trials_dataframe(attrs=(*attrs, "intermediate_values"), multi_index=False)
        table = table.apply(lambda col: col.map(_cell))
    else:
        table = pd.DataFrame(columns=list(attrs))
    files_out: list[tuple[Path, str]] = [(out / "trials.csv", table.to_csv(index=False))]
    complete = [t for t in trials if t.state == optuna.trial.TrialState.COMPLETE]
    best = max(complete, key=lambda t: t.value) if complete else None
    if best is not None:
        files_out.append((out / "best.yaml", _best_yaml(study.study_name, settings, best)))
    files_out.append((out / "README.md", _readme(study, settings, trials, best, command)))
    write_files(files_out)
    return [path for path, _ in files_out]


def _best_yaml(name: str, settings: dict, best) -> str:
    entry = dict(best.user_attrs["hyperparams"])
    base = settings.get("base_hyperparams", {})
    if "n_timesteps" in base:
        entry["n_timesteps"] = base["n_timesteps"]
    residual = ""
    if settings.get("residual"):
        scale = best.user_attrs.get("residual_scale", settings.get("residual_scale"))
        residual = (
            f"# residual on {settings['residual_base']}: crane-rl train --residual --residual-base "
            f"{settings['residual_base']} --residual-scale {scale}\n"
        )
    header = (
        f"# crane-rl tune, study {name}: the best of its trials, trial {best.number}, IQM v1 score "
        f"{best.value:.6g} on {settings.get('val_suite')} ({settings.get('val_episodes')} episodes),\n"
        f"# as an rl-zoo3 entry for configs/hyperparams/{settings.get('algo')}.yaml. Trials trained "
        f"{settings.get('timesteps')} env steps (n_envs {settings.get('n_envs')}, vec_env {settings.get('vec_env')}, "
        f"seed {settings.get('seed')});\n# n_timesteps is the packaged entry's.\n" + residual
    )
    return header + yaml.dump({settings.get("env_id", "env"): entry}, Dumper=_ZooDumper, sort_keys=False)


class _ZooDumper(yaml.SafeDumper):
    """YAML as the packaged files write it: text holding a single quote in double quotes."""


_ZooDumper.add_representer(
    str,
    lambda dumper, text: dumper.represent_scalar("tag:yaml.org,2002:str", text, style='"' if "'" in text else None),
)


def _param_text(key: str, value, hp: dict) -> str:
    """A sampled value, and what the trial trained with where that differs (PPO's fitted batch size)."""
    trained = hp.get(key, value)
    return f"{value} (trained with {trained}: fitted to the rollout)" if trained != value else f"{value}"


def _readme(study, settings: dict, trials, best, command: str | None) -> str:
    counts = {}
    for t in trials:
        counts[t.state.name] = counts.get(t.state.name, 0) + 1
    shown = {"COMPLETE": "complete", "PRUNED": "pruned", "FAIL": "failed", "RUNNING": "running", "WAITING": "waiting"}
    count_text = ", ".join(
        f"{counts.get(k, 0)} {word}"
        for k, word in shown.items()
        if counts.get(k) or k in ("COMPLETE", "PRUNED", "FAIL")
    )
    lines = [
        f"# crane-rl tune study `{study.study_name}`",
        "",
        "Written by `crane-rl tune` after every trial (`--export-only` rewrites it from the storage):",
        "",
        f"    {command}" if command else "    (run from Python: crane_rl.evaluation.tune_agent.run_tune)",
        "",
        f"- objective (maximised): the best IQM v1 score on `{settings.get('val_suite')}` "
        f"({settings.get('val_episodes')} episodes; 0 = zero policy, 1 = DPF) over a trial's validations, every "
        f"{settings.get('eval_freq')} of its {settings.get('timesteps')} env steps",
        f"- training: {settings.get('algo')} on `{settings.get('env_id')}`"
        + (f", residual on {settings.get('residual_base')}" if settings.get("residual") else "")
        + f", n_envs {settings.get('n_envs')} ({settings.get('vec_env')}), seed {settings.get('seed')}",
        f"- trials: {count_text} ({len(trials)} in all); `trials.csv` lists them",
    ]
    if best is not None:
        lines += [
            "",
            f"## Best: trial {best.number}, IQM v1 score {best.value:.6g}",
            "",
            f"Scored at {best.user_attrs.get('objective_num_timesteps')} env steps (the best validation after the start); run folder "
            f"`{best.user_attrs.get('run_dir')}/`; the rl-zoo3 entry is `best.yaml`.",
            "",
            "| parameter | value |",
            "|---|---|",
            *[f"| {k} | {_param_text(k, v, best.user_attrs.get('hyperparams', {}))} |" for k, v in best.params.items()],
        ]
    else:
        lines += ["", "No trial has completed yet."]
    return "\n".join(lines) + "\n"


# --- the driver ---------------------------------------------------------------------------------


@dataclass
class TuneResult:
    study_name: str
    storage: str
    """the storage URL, password hidden"""
    out: Path
    target: int
    counts: dict[str, int]
    best_value: float | None = None
    best_trial: int | None = None
    errors: list[str] = field(default_factory=list)

    @property
    def exit_code(self) -> int:
        return 0 if self.counts.get("finished", 0) >= self.target and not self.errors else 1


def run_tune(
    settings: dict,
    *,
    trials: int = 30,
    out: str | os.PathLike | None = None,
    storage: str | None = None,
    study_name: str | None = None,
    workers: int = 1,
    backend: str = "local",
    address: str | None = None,
    connect_timeout: float = 15.0,
    heartbeat: int = 60,
    pruner_startup: int = 5,
    pruner_warmup_evals: int = 1,
    export_only: bool = False,
    command: str | None = None,
    verbose: int = 1,
) -> TuneResult:
    """Create or resume the study of ``settings`` (:func:`study_settings`) and run trials until it
    holds ``trials`` finished ones (module docstring); write the outputs."""
    for name, value, low in (
        ("trials", trials, 1),
        ("workers", workers, 1),
        ("heartbeat", heartbeat, 1),
        ("pruner_startup", pruner_startup, 0),
        ("pruner_warmup_evals", pruner_warmup_evals, 0),
    ):
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            raise ValueError(f"--{name.replace('_', '-')} must be an integer >= {low}, got {value!r}")
    if backend not in BACKENDS:
        raise ValueError(f"unknown backend {backend!r}; valid backends are {list(BACKENDS)}")
    if address is not None and backend != "ray":
        raise ValueError("--address is for --backend ray only")
    name = study_name or default_study_name(settings)
    if not _NAME.match(name):
        raise ValueError(f"--study-name must be made of [A-Za-z0-9_.-], got {name!r}")
    out = Path(out) if out is not None else Path("runs") / "tune" / name
    if storage is None:
        out.mkdir(parents=True, exist_ok=True)
    url = _absolute_url(storage or f"sqlite:///{out.absolute() / 'study.db'}")
    shown = _display_url(url)
    if export_only:
        study = open_study(url, name, settings, create=False)
    else:
        study = open_study(url, name, settings)
        numbers = {t.number for t in study.trials}
        strays = sorted(
            p.name for p in (out / TRIALS).glob("*") if p.is_dir() and not (p.name.isdigit() and int(p.name) in numbers)
        )
        if strays:
            raise ValueError(
                f"{out / TRIALS} holds folders that are not trials of study {name!r} in {shown}: {strays[:5]}; "
                "choose another --out (or delete them)"
            )
    errors: list[str] = []
    if not export_only:
        out.mkdir(parents=True, exist_ok=True)
        before = _counts(study)
        print(
            f"crane-rl tune {name}: {before['finished']}/{trials} finished trials in {shown}; "
            f"{workers} {backend} worker(s) -> {out}",
            flush=True,
        )
        spec = {
            "settings": settings,
            "storage": url,
            "study_name": name,
            "out": str(out.absolute()),
            "trials": trials,
            "heartbeat": heartbeat,
            "pruner_startup": pruner_startup,
            "pruner_warmup_evals": pruner_warmup_evals,
            "command": command,
            "verbose": verbose,
        }
        if before["finished"] < trials:
            if backend == "ray":
                errors = _run_ray(spec, workers, address, connect_timeout)
            elif workers == 1:
                try:
                    run_worker(spec)
                except RuntimeError as exc:
                    errors = [str(exc)]
            else:
                errors = _run_pool(spec, workers)
    study = open_study(url, name, settings, create=False)  # a fresh read of what every worker wrote
    out.mkdir(parents=True, exist_ok=True)
    export_study(study, out, command)
    complete = [t for t in study.get_trials(deepcopy=False) if t.value is not None and t.state.name == "COMPLETE"]
    best = max(complete, key=lambda t: t.value) if complete else None
    result = TuneResult(
        name,
        shown,
        out,
        trials,
        _counts(study),
        best.value if best else None,
        best.number if best else None,
        errors,
    )
    words = {"COMPLETE": "complete", "PRUNED": "pruned", "FAIL": "failed", "RUNNING": "running", "WAITING": "waiting"}
    counts = ", ".join(f"{v} {words.get(k, k.lower())}" for k, v in result.counts.items() if k != "finished")
    print(
        f"crane-rl tune {name}: {result.counts['finished']}/{trials} finished ({counts or 'no trials'})"
        + (f"; best trial {best.number}: IQM v1 score {best.value:.4f}" if best else "")
        + f"; wrote {out}/trials.csv, README.md"
        + (", best.yaml" if best else ""),
        flush=True,
    )
    for error in errors:
        print(f"crane-rl tune: {error}", file=sys.stderr)
    return result


# --- the command --------------------------------------------------------------------------------


def _command_line(args: argparse.Namespace) -> str:
    """The ``crane-rl tune`` command of ``args`` (for the study's README)."""
    parts = ["crane-rl", "tune", "--algo", args.algo, "--env", args.env_id]
    flags = [
        ("residual", "--residual"),
        ("residual_base", "--residual-base"),
        ("residual_scale", "--residual-scale"),
        ("trials", "--trials"),
        ("timesteps", "--timesteps"),
        ("n_envs", "--n-envs"),
        ("vec_env", "--vec-env"),
        ("eval_freq", "--eval-freq"),
        ("eval_episodes", "--eval-episodes"),
        ("env_kwargs", "--env-kwargs"),
        ("hyperparams", "--hyperparams"),
        ("spaces", "--spaces"),
        ("seed", "--seed"),
        ("out", "--out"),
        ("storage", "--storage"),
        ("study_name", "--study-name"),
        ("workers", "--workers"),
        ("backend", "--backend"),
        ("address", "--address"),
        ("pruner_startup", "--pruner-startup"),
        ("pruner_warmup_evals", "--pruner-warmup-evals"),
        ("heartbeat", "--heartbeat"),
    ]
    defaults = {"residual_base": "dpf", "vec_env": "batched", "seed": 0, "workers": 1, "backend": "local"}
    for key, flag in flags:
        value = getattr(args, key)
        if value is None or value is False or (key in defaults and value == defaults[key] and key != "seed"):
            continue
        if key == "residual_base" and not args.residual:
            continue
        if key == "storage":
            value = _display_url(value)
        parts += [flag] if value is True else [flag, str(value)]
    return shlex.join(parts)


def _run_cli(args: argparse.Namespace) -> int:
    settings = study_settings(
        args.algo,
        args.env_id,
        residual=args.residual,
        residual_base=args.residual_base,
        residual_scale=args.residual_scale,
        timesteps=args.timesteps,
        n_envs=args.n_envs,
        vec_env=args.vec_env,
        eval_freq=args.eval_freq,
        eval_episodes=args.eval_episodes,
        env_kwargs=parse_env_kwargs(args.env_kwargs),
        hyperparams=args.hyperparams,
        spaces=args.spaces,
        seed=args.seed,
    )
    try:
        result = run_tune(
            settings,
            trials=args.trials,
            out=args.out,
            storage=args.storage,
            study_name=args.study_name,
            workers=args.workers,
            backend=args.backend,
            address=args.address,
            connect_timeout=args.connect_timeout,
            heartbeat=args.heartbeat,
            pruner_startup=args.pruner_startup,
            pruner_warmup_evals=args.pruner_warmup_evals,
            export_only=args.export_only,
            command=_command_line(args),
            verbose=args.verbose,
        )
    except KeyboardInterrupt:
        print("crane-rl tune: interrupted (re-run the same command to resume the study)", file=sys.stderr)
        return 130
    return result.exit_code


def add_tune_agent_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``crane-rl tune`` (``set_defaults(func=...)``; the func returns an exit code)."""
    p = add_command(
        subparsers, "tune", help="Optuna hyperparameter study of PPO/SAC on the val suite", doc=__doc__, full_doc=True
    )
    p.add_argument("--algo", required=True, choices=ALGOS)
    p.add_argument("--env", dest="env_id", metavar="ID", required=True, help="a v1 env id, e.g. crane_rl/TowerCrane-v1")
    p.add_argument("--residual", action="store_true", help="tune residual policies on top of --residual-base")
    p.add_argument("--residual-base", default="dpf", choices=RESIDUAL_BASE_NAMES, help="base policy (default: dpf)")
    p.add_argument(
        "--residual-scale",
        type=float,
        help="fixed residual scale (default: sampled when the space has residual_scale, else 0.5)",
    )
    p.add_argument("--trials", type=int_at_least(1), default=30, help="finished trials to reach (default 30)")
    p.add_argument("--timesteps", type=int_at_least(1), help="env steps per trial (default: the entry's n_timesteps)")
    p.add_argument("--n-envs", type=int_at_least(1), help="parallel envs per trial (default: the entry's n_envs)")
    p.add_argument("--vec-env", choices=VEC_ENVS, default="batched", help="vector env of the trials (default batched)")
    p.add_argument("--eval-freq", type=int_at_least(1), help="validate every N env steps (default: timesteps / 10)")
    p.add_argument(
        "--eval-episodes", type=int_at_least(1), help="score the first N val scenarios (default: the whole val suite)"
    )
    p.add_argument("--env-kwargs", help="JSON object of env keyword arguments")
    p.add_argument("--hyperparams", help="rl-zoo3 YAML of the base entries (default: the packaged one)")
    p.add_argument("--spaces", help="search-space YAML (default: the packaged configs/tune_spaces.yaml)")
    p.add_argument("--seed", type=int, default=0, help="the sampler's seed and every trial's training seed")
    p.add_argument("--out", help="study folder (default: runs/tune/<study-name>)")
    p.add_argument("--storage", help="SQLAlchemy URL of the study database (default: sqlite:///<out>/study.db)")
    p.add_argument("--study-name", help="default: <algo>[-residual[-<base>]]-<env-name>")
    p.add_argument("--workers", type=int_at_least(1), default=1, help="parallel trials (processes or Ray tasks)")
    p.add_argument("--backend", choices=BACKENDS, default="local", help="local processes (default) or Ray tasks")
    p.add_argument("--address", help="--backend ray: 'auto' (default), 'local', HOST:PORT or ray://HOST:PORT")
    p.add_argument("--connect-timeout", type=float, default=15.0, help="seconds for the Ray address to answer")
    p.add_argument("--pruner-startup", type=int_at_least(0), default=5, help="trials before pruning starts (5)")
    p.add_argument(
        "--pruner-warmup-evals", type=int_at_least(0), default=1, help="validations before a trial can be pruned (1)"
    )
    p.add_argument(
        "--heartbeat", type=int_at_least(1), default=60, help="seconds between a running trial's heartbeats (60)"
    )
    p.add_argument("--export-only", action="store_true", help="only rewrite trials.csv, best.yaml, README.md")
    p.add_argument("--verbose", type=int, default=1, help="the trials' training verbosity (in their train.log)")
    p.set_defaults(func=_run_cli)
    return p

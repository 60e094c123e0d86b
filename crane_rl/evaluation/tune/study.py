"""The study: its settings (everything that decides a trial's value), its name, its storage, sampler and pruner.

The settings are plain JSON data, stored in the study's user attributes and sent to the workers; a
study created with other settings is refused naming what differs. Optuna and SQLAlchemy are optional
(the ``rl`` extra) and imported where they are used.
"""

from __future__ import annotations

import json
import os
import warnings
from pathlib import Path
from typing import Any

import gymnasium as gym

from crane_rl.baselines.hyperparams import load_hyperparams
from crane_rl.baselines.train_config import TrainConfig, default_selection
from crane_rl.baselines.training_envs import val_suite
from crane_rl.evaluation.tune.spaces import load_spaces, spaces_source

__all__ = [
    "OBJECTIVES",
    "SETTINGS_ATTR",
    "absolute_url",
    "default_study_name",
    "display_url",
    "import_optuna",
    "make_pruner",
    "make_sampler",
    "objective_of",
    "open_study",
    "study_settings",
    "trial_counts",
]

#: where a study's settings live in its storage (the study's user attributes)
SETTINGS_ATTR = "crane_rl_tune"
#: what a trial's value is (``objective.make_objective``): its best validation after the start, or the mean
#: of its validations from half its budget on (a recipe that peaks and collapses ranks below one that holds)
OBJECTIVES = ("best", "tail")


def objective_of(settings: dict) -> str:
    """A study's objective; ``best`` for the studies stored before the setting existed."""
    return settings.get("objective", "best")


def import_optuna():
    """Optuna, quietened (a ValueError naming the ``rl`` extra when it is not installed)."""
    try:
        import optuna
    except ImportError as exc:
        raise ValueError(f"crane-rl tune needs Optuna (the rl extra: pip install 'crane-rl[rl]'): {exc}") from None
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    return optuna


def study_settings(
    algo: str,
    env_id: str,
    *,
    residual: bool = False,
    residual_base: str = "dpf",
    residual_scale: float | None = None,
    action_repeat: int | None = None,
    timesteps: int | None = None,
    n_envs: int | None = None,
    vec_env: str = "batched",
    eval_freq: int | None = None,
    eval_episodes: int | None = None,
    env_kwargs: dict | None = None,
    hyperparams: str | os.PathLike | None = None,
    spaces: str | os.PathLike | None = None,
    seed: int = 0,
    objective: str = "best",
) -> dict:
    """Everything that decides a trial's value, checked (as plain data: stored in the study, sent to
    workers). ``residual_scale`` None: sampled when the space has it, else TrainConfig's; so is
    ``action_repeat`` (a given one is fixed for every trial, and the space's is not sampled).
    ``objective``: one of ``OBJECTIVES``."""
    if objective not in OBJECTIVES:
        raise ValueError(f"objective {objective!r} is not one of {OBJECTIVES}")
    env_kwargs = dict(env_kwargs or {})
    probe = dict(
        algo=algo,
        env_id=env_id,
        seed=seed,
        residual=residual,
        residual_base=residual_base,
        residual_scale=TrainConfig.residual_scale if residual_scale is None else residual_scale,
        action_repeat=TrainConfig.action_repeat if action_repeat is None else action_repeat,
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
        raise ValueError(f"{spaces_source(spaces)}: no search space for {algo} (sections: {sorted(all_spaces)})")
    space = dict(all_spaces[algo])
    if algo == "sac" and "log_std_init" in space and not (base.get("use_sde") or "use_sde" in space):
        raise ValueError(
            f"{spaces_source(spaces)} [sac]: log_std_init is sampled, but SB3's SAC reads it only with use_sde "
            "(otherwise its actor computes the log std from the state), so every value trains the same "
            "policy; remove the key or set use_sde: true in the entry"
        )
    scale = residual_scale
    if residual and scale is None and "residual_scale" not in space:
        scale = TrainConfig.residual_scale  # what --residual trains with
    if not residual or scale is not None:
        space.pop("residual_scale", None)  # not sampled: not part of the study
    if action_repeat is not None:
        space.pop("action_repeat", None)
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
        "action_repeat": None if "action_repeat" in space else (action_repeat or TrainConfig.action_repeat),
        "timesteps": int(timesteps),
        "n_envs": int(n_envs or base.get("n_envs", 1)),
        "vec_env": vec_env,
        "eval_freq": int(eval_freq or max(timesteps // 10, 1)),
        "eval_episodes": eval_episodes,
        "val_suite": suite.name,
        "val_episodes": len(suite) if eval_episodes is None else min(eval_episodes, len(suite)),
        "env_kwargs": env_kwargs,
        "seed": seed,
        "objective": objective,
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


def display_url(url: str) -> str:
    """``url`` with its password hidden (as given when it does not parse)."""
    import sqlalchemy

    try:
        return sqlalchemy.engine.make_url(url).render_as_string(hide_password=True)
    except Exception:  # noqa: BLE001 - ArgumentError, ValueError: absolute_url says what is wrong
        return url


def absolute_url(url: str) -> str:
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
    optuna = import_optuna()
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
            f"--storage {display_url(url)}: cannot open the study database: {type(exc).__name__}: "
            f"{_first_line(exc)}{cause}"
        ) from None


def _first_line(exc: BaseException) -> str:
    return (str(exc).strip().splitlines() or [""])[0]


def make_sampler(settings: dict, worker: int, n_trials: int):
    """A worker's TPE sampler (constant liar), seeded from ``--seed``, its index and the trial count."""
    optuna = import_optuna()
    # n_trials counts an enqueued base trial too
    seed = (int(settings["seed"]) + 100_000 * worker + n_trials) % 2**32
    return optuna.samplers.TPESampler(seed=seed, constant_liar=True)


def make_pruner(settings: dict, startup: int, warmup_evals: int):
    """The median pruner: none before ``startup`` finished trials nor ``warmup_evals`` validations."""
    optuna = import_optuna()
    return optuna.pruners.MedianPruner(n_startup_trials=startup, n_warmup_steps=warmup_evals * settings["eval_freq"])


def open_study(
    url: str, name: str, settings: dict, *, heartbeat: int | None = None, sampler=None, pruner=None, create=True
):
    """The study ``name`` at ``url``, created (``create``) with ``settings`` or loaded; a study made
    with other settings is refused, naming what differs."""
    optuna = import_optuna()
    storage = _storage(url, heartbeat)
    shown = display_url(url)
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
    if stored is not None:  # the settings added since the first studies, as those studies ran
        stored = {**stored, "objective": objective_of(stored), "action_repeat": stored.get("action_repeat", 1)}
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


def trial_counts(study) -> dict[str, int]:
    """The study's trials per state, and ``finished`` (complete + pruned)."""
    counts: dict[str, int] = {}
    for t in study.get_trials(deepcopy=False):
        counts[t.state.name] = counts.get(t.state.name, 0) + 1
    counts["finished"] = counts.get("COMPLETE", 0) + counts.get("PRUNED", 0)
    return counts

"""The ``crane-rl tune`` parser; its help is the package docstring (the full description of the command)."""

from __future__ import annotations

import argparse
import shlex
import sys

from crane_rl.baselines.hyperparams import ALGOS
from crane_rl.baselines.policies import RESIDUAL_BASE_NAMES
from crane_rl.baselines.train_cli import parse_env_kwargs
from crane_rl.baselines.train_config import VEC_ENVS, TrainConfig
from crane_rl.evaluation.sweep.backends import BACKENDS
from crane_rl.evaluation.tune.driver import run_tune
from crane_rl.evaluation.tune.study import OBJECTIVES, display_url, study_settings
from crane_rl.util.checks import int_at_least
from crane_rl.util.commands import add_command

__all__ = ["add_tune_agent_parser"]


def _package_doc() -> str:
    """The package docstring, ``crane-rl tune --help`` (read at call time: the package imports this module)."""
    return sys.modules[__package__].__doc__


def _command_line(args: argparse.Namespace) -> str:
    """The ``crane-rl tune`` command of ``args`` (for the study's README)."""
    parts = ["crane-rl", "tune", "--algo", args.algo, "--env", args.env_id]
    flags = [
        ("residual", "--residual"),
        ("residual_base", "--residual-base"),
        ("residual_scale", "--residual-scale"),
        ("action_repeat", "--action-repeat"),
        ("base_action_repeat", "--base-action-repeat"),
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
        ("objective", "--objective"),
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
    defaults = {
        "residual_base": "dpf",
        "vec_env": "batched",
        "seed": 0,
        "objective": "best",
        "workers": 1,
        "backend": "local",
    }
    for key, flag in flags:
        value = getattr(args, key)
        if value is None or value is False or (key in defaults and value == defaults[key] and key != "seed"):
            continue
        if key == "residual_base" and not args.residual:
            continue
        if key == "storage":
            value = display_url(value)
        parts += [flag] if value is True else [flag, str(value)]
    return shlex.join(parts)


def _run_cli(args: argparse.Namespace) -> int:
    settings = study_settings(
        args.algo,
        args.env_id,
        residual=args.residual,
        residual_base=args.residual_base,
        residual_scale=args.residual_scale,
        action_repeat=args.action_repeat,
        timesteps=args.timesteps,
        n_envs=args.n_envs,
        vec_env=args.vec_env,
        eval_freq=args.eval_freq,
        eval_episodes=args.eval_episodes,
        env_kwargs=parse_env_kwargs(args.env_kwargs),
        hyperparams=args.hyperparams,
        spaces=args.spaces,
        seed=args.seed,
        objective=args.objective,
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
            base_action_repeat=args.base_action_repeat,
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
        subparsers,
        "tune",
        help="Optuna hyperparameter study of PPO/SAC on the val suite",
        doc=_package_doc(),
        full_doc=True,
    )
    p.add_argument("--algo", required=True, choices=ALGOS)
    p.add_argument("--env", dest="env_id", metavar="ID", required=True, help="a v1 env id, e.g. crane_rl/TowerCrane-v1")
    p.add_argument("--residual", action="store_true", help="tune residual policies on top of --residual-base")
    p.add_argument("--residual-base", default="dpf", choices=RESIDUAL_BASE_NAMES, help="base policy (default: dpf)")
    p.add_argument(
        "--residual-scale",
        type=float,
        help=f"fixed residual scale (default: sampled when the space has residual_scale, else {TrainConfig.residual_scale})",
    )
    p.add_argument(
        "--action-repeat",
        type=int_at_least(1),
        metavar="K",
        help="fixed env steps per decision (default: sampled when the space has action_repeat, else 1)",
    )
    p.add_argument(
        "--base-action-repeat",
        type=int_at_least(1),
        metavar="K",
        help="where the hold is sampled: the base entry's, enqueued as a fresh study's first trial (default 1)",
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
    p.add_argument(
        "--objective",
        choices=OBJECTIVES,
        default="best",
        help="a trial's value: its best validation (default), or 'tail', the mean of its validations from half "
        "its budget on",
    )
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

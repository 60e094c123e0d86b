"""``crane-rl train``: PPO / SAC (optionally residual on top of DPF) with Stable-Baselines3.

Usage::

    crane-rl train --algo {ppo,sac} --env ID --seed N [--residual [--residual-base dpf] [--residual-scale 0.5]
                   [--residual-filter-s 0]]
                   [--timesteps T] [--action-repeat K] [--n-envs N]
                   [--vec-env {subproc,dummy,batched} [--stagger-resets]]
                   [--noise-correlation-s TAU]
                   [--run-dir DIR] [--resume]
                   [--hyperparams FILE] [--params KEY=VALUE ...] [--env-kwargs JSON] [--eval-episodes N]
                   [--selection {v1-score,return}]
                   [--eval-freq N] [--checkpoint-freq N] [--progress/--no-progress] [--verbose N]
                   [--export-weights DIR]

The flags are the fields of :class:`crane_rl.baselines.TrainConfig` (``--env`` is ``env_id``);
``crane_rl.baselines.train(config)`` runs the same thing from Python.

Hyperparameters come from ``configs/hyperparams/{algo}.yaml`` (shipped as ``crane_rl.configs``),
in rl-zoo3's format keyed by env id, so the same files work with rl-zoo3's ``train.py``
(``--gym-packages crane_rl``). Residual runs use the same entry; ``--residual`` wraps the env.

Run folder (default ``runs/{algo}[-residual]/{env-name}/seed{N}``)::

    config.yaml         resolved hyperparameters, the TrainConfig, env kwargs, eval scenarios
    provenance.json     package version, git commit, library versions, seed, timestamps
    model.zip           final model;  vecnormalize.pkl  its observation-normalisation statistics
    best/               best model on the validation scenarios (best_model.zip, vecnormalize.pkl; v1-score
                        selection: selection.json names its step and score)
    scores.csv          v1-score selection (default on the v1 ids): env steps, wall s, IQM v1 score,
                        mean return of every validation on the val suite (batched backend)
    checkpoints/        model_{T}_steps.zip, vecnormalize_{T}_steps.pkl, replay_buffer_{T}_steps.pkl
                        (SAC; the two latest buffers are kept); ``--resume`` continues from the latest
    evaluations.npz     return selection (v0): EvalCallback's log;  tb/  TensorBoard logs

``crane_rl.baselines.load_trained`` reloads a run (or a model file) as a policy that takes RAW
observations. It UNPICKLES (model.zip holds cloudpickle data, vecnormalize.pkl is a pickle, and
unpickling can run arbitrary code): use it for your own, trusted runs only. To share or submit a
model, convert the run to a weights-only folder (``--export-weights DIR`` here, or ``crane-rl
export-weights RUN_DIR OUT_DIR``; :mod:`crane_rl.baselines.safe_model`), which loads without unpickling.
"""

from __future__ import annotations

import argparse
import json

from crane_rl.baselines.hyperparams import ALGOS, parse_params
from crane_rl.baselines.policies import RESIDUAL_BASE_NAMES
from crane_rl.baselines.train_config import SELECTIONS, VEC_ENVS, TrainConfig
from crane_rl.baselines.training import train
from crane_rl.util.commands import add_command

__all__ = ["add_train_parser", "build_parser", "config_from_args", "parse_env_kwargs"]


def parse_env_kwargs(text: str | None) -> dict:
    """``--env-kwargs`` JSON text -> mapping (empty for no text)."""
    if not text:
        return {}
    try:
        value = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f"--env-kwargs must be a JSON object: {exc}") from None
    if not isinstance(value, dict):
        raise ValueError(f"--env-kwargs must be a JSON object, got {text!r}")
    return value


def _configure(p: argparse.ArgumentParser) -> argparse.ArgumentParser:
    p.add_argument("--algo", required=True, choices=ALGOS)
    p.add_argument("--env", dest="env_id", metavar="ID", required=True, help="env id, e.g. crane_rl/ShipCrane-v0")
    p.add_argument("--seed", type=int, required=True)
    p.add_argument(
        "--residual", action="store_true", help="learn a residual on top of a base policy: clip(a_base + scale * a)"
    )
    p.add_argument(
        "--residual-base", default="dpf", choices=RESIDUAL_BASE_NAMES, help="built-in base policy (default: dpf)"
    )
    p.add_argument("--residual-scale", type=float, default=0.5, help="residual scale (default: 0.5)")
    p.add_argument(
        "--residual-filter-s",
        type=float,
        default=0.0,
        help="time constant (s) of a first-order low-pass on the residual's output (default: 0, none)",
    )
    p.add_argument("--timesteps", type=int, help="total env steps (default: the YAML's n_timesteps)")
    p.add_argument(
        "--action-repeat",
        type=int,
        default=1,
        metavar="K",
        help="hold each decision for K env steps, in training and in the validations (default: 1); budgets and "
        "frequencies stay in env steps (baselines.action_repeat)",
    )
    p.add_argument("--n-envs", type=int, help="parallel envs (default: the YAML's n_envs)")
    p.add_argument(
        "--vec-env",
        choices=VEC_ENVS,
        default="subproc",
        help="n_envs > 1: one subprocess per env (default), all in this process, or the batched NumPy backend "
        "(v1 ids, rate action mode)",
    )
    p.add_argument(
        "--stagger-resets",
        action="store_true",
        help="batched: cut every sub-env's first episode at a random step, so the episodes do not run in lock-step",
    )
    p.add_argument(
        "--noise-correlation-s",
        type=float,
        default=0.0,
        help="PPO: correlation time (s) of the exploration noise, an AR(1) process instead of white noise "
        "(default: 0, white; baselines.correlated_noise)",
    )
    p.add_argument("--run-dir", help="run folder (default: runs/{algo}[-residual]/{env-name}/seed{N})")
    p.add_argument("--resume", action="store_true", help="continue from the latest checkpoint in the run folder")
    p.add_argument("--hyperparams", help="rl-zoo3-style YAML (default: the packaged configs/hyperparams/{algo}.yaml)")
    p.add_argument("--params", nargs="+", metavar="KEY=VALUE", help="override hyperparameters (values in YAML)")
    p.add_argument("--env-kwargs", help="JSON object of env keyword arguments, e.g. '{\"episode_s\": 2.0}'")
    p.add_argument(
        "--eval-episodes",
        type=int,
        help="validation episodes per evaluation (0: none; default: the whole val suite for v1-score, 10 for return)",
    )
    p.add_argument(
        "--selection",
        choices=SELECTIONS,
        help="model selection: the IQM v1 score on the val suite (default on v1 ids) or the validation return",
    )
    p.add_argument("--eval-freq", type=int, help="evaluate every N env steps (default: n_timesteps / 10)")
    p.add_argument("--checkpoint-freq", type=int, help="checkpoint every N env steps (default: n_timesteps / 10)")
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=False, help="progress bar")
    p.add_argument(
        "--export-weights",
        metavar="DIR",
        help="also write the selected model (v1-score: best/, else the final one) as a weights-only folder "
        "(safe to share; see crane-rl export-weights)",
    )
    p.add_argument("--verbose", type=int, default=1)
    p.set_defaults(func=_run)
    return p


def config_from_args(args: argparse.Namespace | list[str]) -> TrainConfig:
    """The TrainConfig of parsed ``crane-rl train`` flags (or of an argv list)."""
    if not isinstance(args, argparse.Namespace):
        args = build_parser().parse_args(list(args))
    values = {k: v for k, v in vars(args).items() if k not in ("func", "command")}
    values["params"] = parse_params(args.params)
    values["env_kwargs"] = parse_env_kwargs(args.env_kwargs)
    return TrainConfig(**values)


def _run(args: argparse.Namespace) -> int:
    train(config_from_args(args))
    return 0


def add_train_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``train`` on a ``parser.add_subparsers()`` object (``set_defaults(func=...)`` -> int)."""
    p = add_command(subparsers, "train", help="train PPO/SAC with Stable-Baselines3", doc=__doc__, full_doc=True)
    return _configure(p)


def build_parser() -> argparse.ArgumentParser:
    return _configure(
        argparse.ArgumentParser(
            prog="crane-rl train", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
        )
    )

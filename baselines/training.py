"""One training run (PPO / SAC, optionally residual on a reference policy) with Stable-Baselines3.

Run folder (default ``runs/{algo}[-residual]/{env-name}/seed{N}``)::

    config.yaml         resolved hyperparameters, the TrainConfig (``cli``), env kwargs, eval scenarios
    provenance.json     package version, git commit, library versions, seed, timestamps
    model.zip           final model;  vecnormalize.pkl  its observation-normalisation statistics
    best/               best model on the validation scenarios (best_model.zip, vecnormalize.pkl; v1-score
                        selection: selection.json names its step and score)
    scores.csv          v1-score selection: env steps, wall s, IQM v1 score, mean return per validation
    checkpoints/        model_{T}_steps.zip, vecnormalize_{T}_steps.pkl, replay_buffer_{T}_steps.pkl
                        (SAC; the two latest buffers are kept); ``resume`` continues from the latest.
                        T is SB3's counter: decisions, which are env steps unless action_repeat > 1
    evaluations.npz     return selection: EvalCallback's log;  tb/  TensorBoard logs

Model selection (``TrainConfig.selection``): on the v1 ids the IQM benchmark-v1 score of the
deterministic policy on the val suite, every ``eval_freq`` steps on the batched backend
(:class:`~crane_rl.baselines.callbacks.ScoreEval`: the leaderboard's score, not the shaped return);
on v0 the mean validation return (SB3's EvalCallback on pinned PyBullet episodes).

Action repeat (``TrainConfig.action_repeat`` K > 1, :mod:`crane_rl.baselines.action_repeat`): the
training envs hold each decision for K env steps and the validations hold it the same way. Everything
this module writes or takes counts env steps (``timesteps``, the frequencies, ``scores.csv``,
``selection.json``, provenance, ``TrainResult``); SB3 learns ``ceil(n_timesteps / K)`` decisions, and only
its own files (the zips, the checkpoint names) count decisions. A held run's env steps are nominal,
decisions x K: a decision cut short by its episode's end counts K.

A resumed run keeps the run's stored hyperparameters and n_envs (a different ``n_envs`` is
refused); its algo, env, seed, residual settings, action repeat and env kwargs must match the stored ones. A
corrupt latest checkpoint (or one with a missing companion) is skipped with a warning and the
previous one used. A run that began but never checkpointed (it failed at its first reset, say)
is started again from scratch by a plain re-run, without ``resume``.

One trainer per run folder: the training process holds ``<run_dir>/.crane-rl.lock``
(:mod:`crane_rl.util.locks`) for the whole run, so a second trainer (a re-run of a sweep whose
killed driver left a worker behind, a second terminal) is refused with a message naming the holder.
"""

from __future__ import annotations

import datetime as _dt
import json
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

import yaml

from crane_rl.baselines.hyperparams import algo_class, load_hyperparams, resolve_hyperparams, validate_hyperparams
from crane_rl.baselines.residual import zero_init_residual
from crane_rl.baselines.runfiles import (
    checkpoints,
    clear_run_folder,
    latest_checkpoint,
    provenance,
    save_atomic,
    save_checkpoint,
    write_json,
    write_yaml,
)
from crane_rl.baselines.safe_model import export_model, export_weights
from crane_rl.baselines.score_log import ScoreRow
from crane_rl.baselines.suite_score import SuiteScorer
from crane_rl.baselines.train_config import TrainConfig
from crane_rl.baselines.training_envs import eval_scenarios, make_env, make_vec_env, val_suite
from crane_rl.util.locks import LOCK_NAME, WriterLock

__all__ = ["TrainResult", "run_training", "train"]


@dataclass
class TrainResult:
    model: Any
    vec_normalize: Any  # the training VecNormalize (closed envs; its statistics stay usable) or None
    run_dir: Path
    num_timesteps: int
    """env steps trained (decisions x action repeat)"""
    steps_per_s: float
    """env steps per second of this segment"""


def train(config: TrainConfig, *, on_score: Callable[[ScoreRow], None] | None = None) -> Path:
    """Run (or resume) one training run; returns its run folder.

    ``on_score`` (v1-score selection only): called with each validation's :class:`ScoreRow` as it is
    logged; an exception it raises stops the training there (``crane-rl tune``'s pruning)."""
    return run_training(config, on_score=on_score).run_dir


def _stored_hyperparams(config: TrainConfig, run_dir: Path) -> tuple[dict, list[tuple[int, Path]]]:
    """A resume: the run's hyperparameters and its checkpoints (newest first), after checking the
    run is this config's."""
    config_path = run_dir / "config.yaml"
    found = checkpoints(run_dir)
    if not found or not config_path.exists():
        raise FileNotFoundError(
            f"--resume: no checkpoint in {run_dir / 'checkpoints'} (or no config.yaml); start the run without --resume"
        )
    stored = yaml.safe_load(config_path.read_text())
    for key, mine, absent in (
        ("algo", config.algo, None),
        ("env_id", config.env_id, None),
        ("seed", config.seed, None),
        ("residual", config.residual_spec, None),
        ("env_kwargs", config.env_kwargs, None),
        ("noise_correlation_s", config.noise_correlation_s, 0.0),  # absent: a run from before the option
        ("action_repeat", config.action_repeat, 1),
    ):
        if stored.get(key, absent) != mine:
            raise ValueError(f"--resume: {key} {mine!r} differs from the run's {stored.get(key)!r} in {config_path}")
    stored_envs = (stored.get("resolved") or {}).get("n_envs")
    if config.n_envs is not None and config.n_envs != stored_envs:
        raise ValueError(
            f"--resume: --n-envs {config.n_envs} differs from the run's n_envs {stored_envs} ({config_path}); "
            f"a resumed run keeps its n_envs: drop --n-envs or pass --n-envs {stored_envs}"
        )
    hp = dict(stored["hyperparams"])
    if config.hyperparams or config.params:
        given = load_hyperparams(config.algo, config.env_id, config.hyperparams, config.params)
        if any(given.get(k) != hp.get(k) for k in set(given) | set(hp) if k not in ("n_timesteps", "n_envs")):
            print(
                f"crane-rl train: --resume uses the run's stored hyperparameters ({config_path}); "
                "the different --hyperparams/--params are ignored",
                file=sys.stderr,
            )
    validate_hyperparams(config.algo, hp, where=str(config_path))
    return hp, found


def _load_checkpoint(cls, candidates: list[tuple[int, Path]], venv, normalize: bool, tb_dir: str, verbose: int):
    """The newest checkpoint that loads whole (model, VecNormalize, replay buffer): (model, venv, steps).

    A corrupt or incomplete one is skipped with a warning naming it, so one bad file written as a
    machine died does not end the run."""
    from stable_baselines3.common.vec_env import VecNormalize

    problems = []
    for steps, zip_path in candidates:
        try:
            env = venv
            if normalize:
                vn_path = zip_path.with_name(f"vecnormalize_{steps}_steps.pkl")
                if not vn_path.exists():
                    raise FileNotFoundError(f"{vn_path.name} is missing")
                env = VecNormalize.load(str(vn_path), venv)
                env.training = True
            model = cls.load(str(zip_path), env=env, device="cpu", tensorboard_log=tb_dir, verbose=verbose)
            if getattr(model, "replay_buffer", None) is not None:
                buffer = zip_path.with_name(f"replay_buffer_{steps}_steps.pkl")
                if not buffer.exists():
                    raise FileNotFoundError(f"{buffer.name} is missing")
                model.load_replay_buffer(str(buffer))
        except Exception as exc:  # noqa: BLE001 - any unreadable checkpoint: try the previous one
            problems.append(f"{zip_path.name}: {type(exc).__name__}: {exc}")
            print(f"crane-rl train: --resume: skipping checkpoint {zip_path} ({problems[-1]})", file=sys.stderr)
            continue
        return model, env, steps
    raise ValueError(
        f"--resume: no checkpoint in {candidates[0][1].parent} loads ({'; '.join(problems)}); "
        "delete the run folder to start the run again"
    )


def run_training(config: TrainConfig, *, on_score: Callable[[ScoreRow], None] | None = None) -> TrainResult:
    """:func:`train`, returning the in-memory model and its VecNormalize as well (tests, benchmarks).

    Holds the run folder's writer lock throughout (module docstring)."""
    if on_score is not None and (config.resolved_selection != "v1-score" or config.resolved_eval_episodes == 0):
        raise ValueError("on_score needs v1-score selection with validation episodes (TrainConfig.eval_episodes != 0)")
    run_dir = config.resolved_run_dir
    existed = run_dir.exists()
    try:
        with WriterLock(run_dir / LOCK_NAME, f"run folder {run_dir}"):
            return _run_training_locked(config, on_score)
    finally:
        if not existed and run_dir.is_dir() and not any(run_dir.iterdir()):
            run_dir.rmdir()  # refused before anything was written: leave no empty folder


def _run_training_locked(config: TrainConfig, on_score: Callable[[ScoreRow], None] | None) -> TrainResult:
    import torch
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from crane_rl.baselines.batched_vec_env import make_batched_vec_env
    from crane_rl.baselines.callbacks import AtomicCheckpoint, SaveVecNormalize, ScenarioEval, ScoreEval
    from crane_rl.baselines.correlated_noise import use_correlated_noise

    torch.set_num_threads(1)
    algo = config.algo
    cls = algo_class(algo)
    env_kwargs = config.env_kwargs
    residual = config.residual_spec
    run_dir = config.resolved_run_dir
    config_path = run_dir / "config.yaml"

    candidates: list[tuple[int, Path]] = []
    if config.resume:
        hp, candidates = _stored_hyperparams(config, run_dir)
    else:
        if config_path.exists() and latest_checkpoint(run_dir) is None and not (run_dir / "model.zip").exists():
            print(f"crane-rl train: {run_dir} never checkpointed; starting the run again", file=sys.stderr)
            clear_run_folder(run_dir, keep=(LOCK_NAME,))
        if config_path.exists():
            raise ValueError(
                f"{run_dir} already holds a run (config.yaml); pass --resume to continue it, "
                "or choose another --run-dir"
            )
        hp = load_hyperparams(algo, config.env_id, config.hyperparams, config.params)
    if config.timesteps is not None:
        hp["n_timesteps"] = config.timesteps
    if config.n_envs is not None and not config.resume:
        hp["n_envs"] = config.n_envs
    res = resolve_hyperparams(algo, hp)
    repeat = config.action_repeat
    every_eval = config.eval_freq or max(res.n_timesteps // 10, 1)
    every_ckpt = config.checkpoint_freq or max(res.n_timesteps // 10, 1)
    decisions = -(-res.n_timesteps // repeat)  # what SB3 counts (module docstring), reaching the budget
    selection = config.resolved_selection
    n_eval = config.resolved_eval_episodes
    scorer = None
    scenarios: list[dict] = []
    if selection == "v1-score" and n_eval != 0:
        scorer = SuiteScorer(val_suite(config.env_id), n_episodes=n_eval, env_kwargs=env_kwargs)
    elif selection == "return":
        scenarios = eval_scenarios(config.env_id, n_eval)

    if config.vec_env == "batched":
        venv = make_batched_vec_env(config.env_id, env_kwargs, residual, res.n_envs, config.stagger_resets, repeat)
    else:
        venv = make_vec_env(config.env_id, env_kwargs, residual, res.n_envs, config.vec_env, repeat)
    eval_env = None
    try:
        if res.normalize is not None and not config.resume:
            venv = VecNormalize(venv, **res.normalize)
        if scenarios and every_eval > 0:
            eval_env = DummyVecEnv([partial(make_env, config.env_id, env_kwargs, residual, scenarios)])
            if res.normalize is not None:
                obs_kwargs = {k: v for k, v in res.normalize.items() if k not in ("training", "norm_reward")}
                eval_env = VecNormalize(eval_env, training=False, norm_reward=False, **obs_kwargs)

        tb_dir = str(run_dir / "tb")
        run_dir.mkdir(parents=True, exist_ok=True)
        if config.resume:
            model, venv, _ = _load_checkpoint(cls, candidates, venv, res.normalize is not None, tb_dir, config.verbose)
            model.set_random_seed(config.seed + model.num_timesteps)  # fresh episodes, reproducibly
        else:
            model = cls(
                res.policy,
                venv,
                seed=config.seed,
                tensorboard_log=tb_dir,
                verbose=config.verbose,
                device="cpu",
                **res.model_kwargs,
            )
            if residual:
                zero_init_residual(model)
        if config.noise_correlation_s > 0:
            use_correlated_noise(model, config.noise_correlation_s, float(venv.get_attr("control_dt")[0]))
        start_steps = model.num_timesteps

        record = {
            "algo": algo,
            "env_id": config.env_id,
            "seed": config.seed,
            "residual": residual,
            "env_kwargs": env_kwargs,
            "noise_correlation_s": config.noise_correlation_s,
            "action_repeat": repeat,
            "hyperparams": hp,
            "resolved": {
                "n_timesteps": res.n_timesteps,
                "n_envs": res.n_envs,
                "policy": res.policy,
                "vec_normalize": res.normalize,
                "model_kwargs": res.model_kwargs,
            },
            "eval": {
                "every": every_eval,
                "selection": selection,
                **(
                    {"suite": scorer.suite.name, "scenario_ids": scorer.suite.scenario_ids}
                    if scorer is not None
                    else {"scenarios": scenarios}
                ),
            },
            "checkpoint_every": every_ckpt,
            "cli": config.to_dict(),
        }
        write_yaml(config_path, record)
        prov_path = run_dir / "provenance.json"
        prov = provenance(config.seed)
        if config.resume and prov_path.exists():
            old = json.loads(prov_path.read_text())
            prov = {**old, "resumes": old.get("resumes", []) + [{**prov, "from_timesteps": start_steps * repeat}]}
        write_json(prov_path, prov)

        callbacks = [AtomicCheckpoint(max(every_ckpt // repeat, 1), run_dir / "checkpoints")]
        if scorer is not None:
            callbacks.append(
                ScoreEval(
                    scorer,
                    every_eval,
                    run_dir,
                    residual,
                    config.resume,
                    config.verbose,
                    on_score=on_score,
                    training_base=config.vec_env == "batched",
                    action_repeat=repeat,
                )
            )
        if eval_env is not None:
            callbacks.append(
                ScenarioEval(
                    eval_env,
                    every_eval,
                    previous=(run_dir / "evaluations.npz") if config.resume else None,
                    n_eval_episodes=len(scenarios),
                    log_path=str(run_dir),
                    best_model_save_path=str(run_dir / "best"),
                    callback_on_new_best=SaveVecNormalize(run_dir / "best" / "vecnormalize.pkl"),
                    deterministic=True,
                    verbose=config.verbose,
                )
            )

        remaining = decisions - start_steps
        t0 = time.perf_counter()
        if remaining > 0:
            model.learn(
                total_timesteps=remaining,
                callback=callbacks,
                progress_bar=config.progress,
                reset_num_timesteps=not config.resume,
                tb_log_name=algo,
            )
        elif config.verbose:
            print(f"crane-rl train: {run_dir} is already at {start_steps * repeat} >= {res.n_timesteps} env steps")
        wall = time.perf_counter() - t0
        env_steps = model.num_timesteps * repeat
        steps_per_s = (env_steps - start_steps * repeat) / wall if wall > 0 else float("nan")

        save_atomic(model.save, run_dir / "model.zip")
        vn = model.get_vec_normalize_env()
        if vn is not None:
            save_atomic(vn.save, run_dir / "vecnormalize.pkl")
        latest = latest_checkpoint(run_dir)
        if latest is None or latest[0] != model.num_timesteps:
            save_checkpoint(model, run_dir / "checkpoints")
        prov = json.loads(prov_path.read_text())
        segment = {
            "from_timesteps": start_steps * repeat,
            "to_timesteps": env_steps,
            "wall_s": round(wall, 2),
            "env_steps_per_s": round(steps_per_s, 1),
            "finished": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        }
        prov["training"] = prov.get("training", []) + [segment]
        write_json(prov_path, prov)
        if config.export_weights and scorer is not None and (run_dir / "best" / "best_model.zip").is_file():
            export_weights(run_dir / "best", config.export_weights, overwrite=True)  # the selected model
        elif config.export_weights:
            export_model(
                model,
                vn,
                record,
                config.export_weights,
                overwrite=True,
                source={
                    "model_file": "model.zip",
                    "num_timesteps": env_steps,
                    "seed": config.seed,
                    "env_kwargs": env_kwargs,
                    "hyperparams": hp,
                    "selection": {"selected_by": "final", "num_timesteps": env_steps},
                    **{k: prov.get(k) for k in ("version", "git_commit", "git_dirty", "libraries", "timestamp")},
                },
            )
    finally:
        venv.close()
        if eval_env is not None:
            eval_env.close()
    if config.verbose:
        print(
            f"crane-rl train: {env_steps} env steps, {steps_per_s:.0f} env steps/s; wrote {run_dir}"
            + (f" and the weights-only {config.export_weights}" if config.export_weights else "")
        )
    return TrainResult(model, vn, run_dir, env_steps, steps_per_s)

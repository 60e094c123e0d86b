"""Reloading crane-rl train runs (your own, trusted ones) as policies on RAW observations.

:func:`load_trained` UNPICKLES: ``model.zip`` holds cloudpickle data, ``vecnormalize.pkl`` is a
pickle, and unpickling can run arbitrary code. To share or submit a model, convert the run to a
weights-only folder (``crane-rl train --export-weights DIR`` or ``crane-rl export-weights RUN_DIR
OUT_DIR``; :mod:`crane_rl.baselines.safe_model`), which loads without unpickling.
"""

from __future__ import annotations

import os
import pickle
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from crane_rl.baselines.action_repeat import check_action_repeat, hold_decisions
from crane_rl.baselines.hyperparams import ALGOS, algo_class
from crane_rl.baselines.residual import compose_residual
from crane_rl.baselines.runfiles import CHECKPOINT_RE

__all__ = ["TrainedPolicy", "load_run_files", "load_sb3_model", "load_trained", "run_config_path", "run_env_kwargs"]


class TrainedPolicy:
    """A trained SB3 model as a policy on RAW observations (VecNormalize applied in eval mode)."""

    def __init__(self, model, vec_normalize=None, config: dict | None = None, path: Path | None = None):
        self.model = model
        self.vec_normalize = vec_normalize
        self.config = config or {}
        self.path = path
        if vec_normalize is not None:
            vec_normalize.training = False
            vec_normalize.norm_reward = False

    def normalize(self, obs) -> np.ndarray:
        obs = np.asarray(obs, dtype=np.float32)
        return obs if self.vec_normalize is None else self.vec_normalize.normalize_obs(obs)

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        return self.model.predict(
            self.normalize(obs), state=state, episode_start=episode_start, deterministic=deterministic
        )


def _find_run_files(path: Path) -> tuple[Path, Path | None, Path | None]:
    """(model zip, vecnormalize pkl or None, config.yaml or None) for a run dir or a model file."""
    path = Path(path)
    if path.is_dir():
        model_path = path / "model.zip"
        if not model_path.exists() and (path / "best_model.zip").exists():
            model_path = path / "best_model.zip"
    else:
        model_path = path if path.suffix == ".zip" or path.exists() else path.with_suffix(".zip")
    if not model_path.exists():
        raise FileNotFoundError(f"no trained model at {path} (expected a run folder with model.zip, or a .zip)")
    m = CHECKPOINT_RE.match(model_path.name)
    vn = model_path.with_name(f"vecnormalize_{m.group(1)}_steps.pkl" if m else "vecnormalize.pkl")
    return model_path, (vn if vn.exists() else None), run_config_path(model_path)


def run_config_path(model_path: str | os.PathLike) -> Path | None:
    """The ``config.yaml`` of the crane-rl train run a model zip belongs to: beside it (``model.zip``) or
    one folder up (``best/``, ``checkpoints/``); None for a zip outside a run folder."""
    model_path = Path(model_path)
    return next(
        (d / "config.yaml" for d in (model_path.parent, model_path.parent.parent) if (d / "config.yaml").exists()), None
    )


def _action_mode(config: dict) -> str:
    """The action mode a run was trained in (its config's ``env_kwargs``; absent: ``rate``)."""
    return (config.get("env_kwargs") or {}).get("action_mode", "rate")


def _env_action_mode(env) -> str:
    """The action mode of a Gymnasium env, or of an SB3 VecEnv's sub-envs (``get_attr``)."""
    if env is None:
        return "rate"
    if hasattr(env, "get_attr"):
        return env.get_attr("action_mode")[0]
    return getattr(env.unwrapped, "action_mode", "rate")


def run_env_kwargs(path: str | os.PathLike) -> dict[str, Any]:
    """The ``gym.make`` keywords a trained run's env needs: its ``action_mode`` when that is not the
    default ``rate``. Reads the run's ``config.yaml`` only (YAML: nothing is unpickled)."""
    _, _, config_path = _find_run_files(Path(path))
    try:
        config = yaml.safe_load(config_path.read_text()) if config_path else {}
    except yaml.YAMLError as exc:
        raise ValueError(f"{config_path} is not readable YAML: {exc}") from None
    mode = _action_mode(config if isinstance(config, dict) else {})
    return {} if mode == "rate" else {"action_mode": mode}


def load_sb3_model(model_path: str | os.PathLike, algo: str | None = None, device: str = "cpu"):
    """(SB3 model, its algo) of a model zip: as ``algo``, or as whichever of ALGOS loads it. UNPICKLES."""
    algos = [algo] if algo in ALGOS else list(ALGOS)
    errors = []
    for name in algos:
        try:
            return algo_class(name).load(str(model_path), device=device), name
        except Exception as exc:  # noqa: BLE001 - try the next algorithm
            errors.append(f"{name}: {exc}")
    raise ValueError(f"cannot load {model_path} as any of {algos}: {errors}")


def load_run_files(path: str | os.PathLike, device: str = "cpu"):
    """(SB3 model, VecNormalize or None, config dict, model path) of a run or model zip. UNPICKLES: trusted only."""
    model_path, vn_path, config_path = _find_run_files(Path(path))
    config = yaml.safe_load(config_path.read_text()) if config_path else {}
    model, _ = load_sb3_model(model_path, config.get("algo"), device)
    wants_norm = (config.get("resolved") or {}).get("vec_normalize", True) is not None
    vec_normalize = None
    if vn_path is not None:
        with open(vn_path, "rb") as fh:
            vec_normalize = pickle.load(fh)
    elif config and wants_norm:
        raise FileNotFoundError(
            f"{model_path} was trained with VecNormalize but its statistics "
            f"({model_path.with_name('vecnormalize.pkl').name}) are missing"
        )
    return model, vec_normalize, config, model_path


def load_trained(path: str | os.PathLike, env=None, device: str = "cpu"):
    """Reload a trained model with its normalisation as a policy on RAW observations.

    TRUSTED FILES ONLY: this unpickles ``model.zip`` (SB3's cloudpickle data) and
    ``vecnormalize.pkl``, and unpickling can run arbitrary code. Use it for your own runs;
    ``make_policy`` / ``crane-rl evaluate`` call it only with ``allow_pickle=True`` /
    ``--allow-pickle``. Models from others come as weights-only folders
    (:func:`crane_rl.baselines.safe_model.load_weights`, made by ``crane-rl export-weights``).

    ``path``: a run folder (``model.zip``), its ``best/`` folder, a checkpoint or any model zip
    (``vecnormalize*.pkl`` next to it is used). For a residual run the result composes the base
    policy (a built-in reference, built for ``env``) and the residual: ``clip(a_base + scale * a_residual)``.
    A run trained with action repeat holds its (learned) decisions as it was trained (``HeldAction``).
    """
    model, vec_normalize, config, model_path = load_run_files(path, device)
    if env is not None and model.observation_space.shape != env.observation_space.shape:
        raise ValueError(
            f"{model_path} expects observations of shape {model.observation_space.shape}, "
            f"the env gives {env.observation_space.shape}"
        )
    env_mode = _env_action_mode(env)
    if env is not None and config and env_mode != _action_mode(config):  # a bare zip records no mode
        raise ValueError(
            f"{model_path} was trained with action_mode={_action_mode(config)!r}, the env has {env_mode!r}: "
            f"its actions would mean something else; make the env with action_mode={_action_mode(config)!r}"
        )
    repeat = check_action_repeat(config.get("action_repeat", 1), where=f"{model_path}: action_repeat")
    policy = hold_decisions(TrainedPolicy(model, vec_normalize, config, model_path), repeat)
    residual = config.get("residual")
    if residual:
        if env is None:
            raise ValueError(
                f"{model_path} is a residual policy on {residual['base']!r}; pass the env to build its base policy"
            )
        return compose_residual(residual, policy, env)
    return policy

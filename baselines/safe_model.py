"""Weights-only models: share and evaluate a trained policy without unpickling anything.

Why: a Stable-Baselines3 ``model.zip`` stores its constructor arguments, spaces and schedules as
cloudpickle blobs (in the zip's ``data`` file) and crane-rl train's ``vecnormalize.pkl`` is a plain
pickle. Unpickling a file can run arbitrary code, so loading a model someone else made is running
their code. :func:`crane_rl.baselines.loading.load_trained` does exactly that and is for your own,
trusted runs only; ``make_policy`` / ``crane-rl evaluate`` refuse such files unless you pass
``allow_pickle=True`` / ``--allow-pickle``.

The weights-only format is a folder of three files (``FORMAT``)::

    policy.pt            torch state_dict of the policy's tensors (PPO: the ActorCriticPolicy;
                         SAC: the actor only), read with ``torch.load(..., weights_only=True)``
                         (torch's restricted unpickler: tensors and plain containers only)
    normalization.json   observation normalisation: {"norm_obs", "mean", "var", "epsilon", "clip_obs"}
    model.json           format, algo (ppo|sac), env id, observation/action shapes and action
                         bounds, whitelisted policy_kwargs (net_arch, activation_fn by name from
                         ACTIVATIONS, log_std_init, ...), residual {"base": "dpf", "scale": s} or
                         null, the env's ``action_mode`` (the mode the policy's actions mean; a
                         model.json without it was written before the key and means ``rate``), the
                         crane_rl version, sha256 of policy.pt and normalization.json, and an
                         informational ``source`` block (seed, num_timesteps, selection: how this
                         checkpoint was chosen, e.g. best by v1 score at step T with score S; git commit, ...),
                         and for a policy trained with action repeat ``action_repeat`` K > 1 (each decision
                         held for K env steps; absent: 1): loading holds the decisions the same way

:func:`export_weights` converts a run folder (yours: it unpickles it) to this format and checks
that the result acts identically; :func:`load_weights` rebuilds the SB3 policy from model.json,
verifies the hashes, shapes and keys, and returns a policy with SB3's ``predict`` on RAW
observations that gives the same actions as ``load_trained`` (residual runs are composed with
their built-in base policy through :class:`crane_rl.baselines.residual.ResidualPolicy`); an env
in another action mode than the model's is refused, and :func:`model_env_kwargs` gives the
``gym.make`` keywords an evaluation must build the env with. Every
problem is a :class:`WeightsFormatError` (a ``ValueError``) that names the file and the problem.

CLI: ``crane-rl export-weights RUN_DIR OUT_DIR [--force]`` (:func:`add_export_parser`); a plain SB3
``model.zip`` trained outside ``crane-rl train``: ``crane-rl export-weights model.zip OUT_DIR --env ID
[--vecnormalize vecnormalize.pkl]`` (:func:`export_sb3_zip`); a weights-only folder's policy with its
output low-passed after training: ``crane-rl export-weights FOLDER OUT_DIR --output-filter-s TAU``
(:func:`filter_weights`).
"""

from __future__ import annotations

import argparse
import hashlib
import io
import json
import math
import os
import pickle
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

import crane_rl
from crane_rl.baselines.action_repeat import check_action_repeat, hold_decisions
from crane_rl.baselines.loading import load_run_files, load_sb3_model, run_config_path
from crane_rl.baselines.policies import RESIDUAL_BASE_NAMES
from crane_rl.baselines.residual import check_filter_s, compose_residual
from crane_rl.baselines.score_log import read_selection
from crane_rl.envs.base import ACTION_MODES
from crane_rl.util.atomic import write_file

__all__ = [
    "ACTIVATIONS",
    "FORMAT",
    "WeightsFormatError",
    "WeightsPolicy",
    "add_export_parser",
    "check_export_target",
    "export_model",
    "export_sb3_zip",
    "export_weights",
    "filter_weights",
    "is_weights_folder",
    "load_weights",
    "model_env_kwargs",
    "pickle_refusal",
]

FORMAT = "crane-rl-weights/1"
POLICY_FILE, NORM_FILE, MODEL_FILE = "policy.pt", "normalization.json", "model.json"
ALGOS = ("ppo", "sac")
#: activation functions by name (the only callables model.json can name)
ACTIVATIONS = ("tanh", "relu")
#: base policies a residual model may name: built-in, no code is imported from the submission
RESIDUAL_BASES = RESIDUAL_BASE_NAMES
MAX_POLICY_BYTES = 256 * 2**20
MAX_JSON_BYTES = 16 * 2**20

_MODEL_KEYS_REQUIRED = (
    "format",
    "algo",
    "env_id",
    "crane_rl_version",
    "observation_shape",
    "action_shape",
    "action_low",
    "action_high",
    "policy_kwargs",
    "residual",
    "sha256",
)
#: ``source`` is informational only, never interpreted; ``action_mode`` is (absent: "rate"), and so is
#: ``action_repeat`` (absent: 1, written only above 1, so older folders and their hashes stay as they were)
_MODEL_KEYS_OPTIONAL = ("source", "action_mode", "action_repeat")
DEFAULT_ACTION_MODE = "rate"
_BOOL, _FLOAT, _INT = "bool", "float", "int"
#: policy_kwargs model.json may carry, per algo, with their JSON types
_POLICY_KWARGS = {
    "ppo": {
        "net_arch": "net_arch",
        "activation_fn": "activation",
        "log_std_init": _FLOAT,
        "ortho_init": _BOOL,
        "use_sde": _BOOL,
        "full_std": _BOOL,
        "use_expln": _BOOL,
        "squash_output": _BOOL,
        "share_features_extractor": _BOOL,
        "normalize_images": _BOOL,
    },
    "sac": {
        "net_arch": "net_arch",
        "activation_fn": "activation",
        "log_std_init": _FLOAT,
        "use_sde": _BOOL,
        "use_expln": _BOOL,
        "clip_mean": _FLOAT,
        "n_critics": _INT,
        "share_features_extractor": _BOOL,
        "normalize_images": _BOOL,
    },
}
_NET_ARCH_KEYS = {"ppo": ("pi", "vf"), "sac": ("pi", "qf")}
_NORM_KEYS = ("norm_obs", "mean", "var", "epsilon", "clip_obs")


class WeightsFormatError(ValueError):
    """A weights-only model folder is missing, corrupt, tampered with or does not fit the env."""


def pickle_refusal(path: str | os.PathLike) -> str:
    """The message for a model that can only be loaded by unpickling it."""
    return (
        f"refusing to load {str(path)!r}: it is a pickled Stable-Baselines3 model (model.zip keeps "
        "cloudpickle data, vecnormalize.pkl is a pickle), and unpickling a file can run arbitrary code on "
        "this machine. Load pickles only from runs you trust (your own): make_policy(..., allow_pickle=True) "
        "or `crane-rl evaluate ... --allow-pickle`. To share or submit a model, convert your run with "
        "`crane-rl export-weights RUN_DIR OUT_DIR` and evaluate the weights-only folder instead."
    )


def is_weights_folder(path: str | os.PathLike) -> bool:
    """True for a weights-only folder (one with ``model.json``) or a file inside one."""
    path = Path(path)
    if path.is_dir():
        return (path / MODEL_FILE).is_file()
    return path.name in (MODEL_FILE, POLICY_FILE, NORM_FILE) and (path.parent / MODEL_FILE).is_file()


def _folder_of(path: str | os.PathLike) -> Path:
    path = Path(path)
    return path if path.is_dir() or not path.exists() else path.parent


def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


# ----------------------------------------------------------------------------------------------
# Validation helpers
# ----------------------------------------------------------------------------------------------
def _fail(where: Path | str, problem: str) -> WeightsFormatError:
    return WeightsFormatError(f"{where}: {problem}")


def _read_bytes(path: Path, limit: int) -> bytes:
    if not path.is_file():
        raise _fail(
            path,
            "missing (a weights-only model folder holds policy.pt, normalization.json and model.json; "
            "make one with `crane-rl export-weights RUN_DIR OUT_DIR`)",
        )
    size = path.stat().st_size
    if size > limit:
        raise _fail(path, f"{size} bytes, more than the {limit} allowed")
    return path.read_bytes()


def _reject_constant(name: str):
    raise ValueError(f"non-finite number {name} is not allowed")


def _read_json(path: Path) -> tuple[dict, bytes]:
    data = _read_bytes(path, MAX_JSON_BYTES)
    try:
        value = json.loads(data.decode("utf-8"), parse_constant=_reject_constant)
    except (UnicodeDecodeError, ValueError) as exc:
        raise _fail(path, f"corrupt JSON: {exc}") from None
    if not isinstance(value, dict):
        raise _fail(path, f"expected a JSON object, got {type(value).__name__}")
    return value, data


def _check_keys(where, value: dict, required, optional=()) -> None:
    unknown = sorted(set(value) - set(required) - set(optional))
    if unknown:
        raise _fail(where, f"unknown key(s) {unknown}; allowed keys are {sorted(set(required) | set(optional))}")
    missing = [k for k in required if k not in value]
    if missing:
        raise _fail(where, f"missing key(s) {missing}")


def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _float_list(where, name: str, value, length: int | None = None) -> np.ndarray:
    if not isinstance(value, list) or not all(_is_number(x) for x in value):
        raise _fail(where, f"{name} must be a list of finite numbers")
    if length is not None and len(value) != length:
        raise _fail(where, f"{name} has {len(value)} entries, expected {length}")
    return np.asarray(value, dtype=np.float64)


def _shape(where, name: str, value) -> tuple[int, ...]:
    if (
        not isinstance(value, list)
        or not value
        or not all(isinstance(x, int) and not isinstance(x, bool) and 0 < x <= 10**6 for x in value)
    ):
        raise _fail(where, f"{name} must be a non-empty list of positive integers, got {value!r}")
    return tuple(value)


def _layers(where, name: str, value) -> list[int]:
    if (
        not isinstance(value, list)
        or len(value) > 32
        or not all(isinstance(x, int) and not isinstance(x, bool) and 0 < x <= 65536 for x in value)
    ):
        raise _fail(where, f"{name} must be a list of at most 32 positive layer sizes, got {value!r}")
    return list(value)


def _check_policy_kwargs(where, algo: str, kwargs) -> dict:
    if not isinstance(kwargs, dict):
        raise _fail(where, "policy_kwargs must be an object")
    allowed = _POLICY_KWARGS[algo]
    unknown = sorted(set(kwargs) - set(allowed))
    if unknown:
        raise _fail(
            where,
            f"unknown policy_kwargs key(s) {unknown} for {algo}; the weights-only format allows {sorted(allowed)}",
        )
    out = {}
    for key, value in kwargs.items():
        kind = allowed[key]
        if kind == _BOOL and not isinstance(value, bool):
            raise _fail(where, f"policy_kwargs.{key} must be true or false, got {value!r}")
        if kind == _FLOAT and not _is_number(value):
            raise _fail(where, f"policy_kwargs.{key} must be a finite number, got {value!r}")
        if kind == _INT and not (isinstance(value, int) and not isinstance(value, bool) and 1 <= value <= 16):
            raise _fail(where, f"policy_kwargs.{key} must be an integer in [1, 16], got {value!r}")
        if kind == "activation" and value not in ACTIVATIONS:
            raise _fail(where, f"policy_kwargs.activation_fn must be one of {list(ACTIVATIONS)}, got {value!r}")
        if kind == "net_arch":
            if isinstance(value, dict):
                bad = sorted(set(value) - set(_NET_ARCH_KEYS[algo]))
                if bad:
                    raise _fail(
                        where, f"policy_kwargs.net_arch has unknown key(s) {bad}; allowed {list(_NET_ARCH_KEYS[algo])}"
                    )
                value = {k: _layers(where, f"policy_kwargs.net_arch.{k}", v) for k, v in value.items()}
            else:
                value = _layers(where, "policy_kwargs.net_arch", value)
        out[key] = float(value) if kind == _FLOAT else value
    if out.get("squash_output") and not out.get("use_sde"):
        raise _fail(where, "policy_kwargs.squash_output needs use_sde")
    return out


def _check_manifest(path: Path, manifest: dict) -> dict:
    _check_keys(path, manifest, _MODEL_KEYS_REQUIRED, _MODEL_KEYS_OPTIONAL)
    if manifest["format"] != FORMAT:
        raise _fail(path, f"format {manifest['format']!r} is not {FORMAT!r} (written by a different crane-rl?)")
    algo = manifest["algo"]
    if algo not in ALGOS:
        raise _fail(path, f"algo {algo!r} is not one of {list(ALGOS)}")
    for key in ("env_id", "crane_rl_version"):
        if not isinstance(manifest[key], str):
            raise _fail(path, f"{key} must be a string")
    obs_shape = _shape(path, "observation_shape", manifest["observation_shape"])
    act_shape = _shape(path, "action_shape", manifest["action_shape"])
    if len(act_shape) != 1:
        raise _fail(path, f"action_shape must be one-dimensional, got {list(act_shape)}")
    low = _float_list(path, "action_low", manifest["action_low"], act_shape[0])
    high = _float_list(path, "action_high", manifest["action_high"], act_shape[0])
    if not np.all(low < high):
        raise _fail(path, "action_low must be below action_high")
    kwargs = _check_policy_kwargs(path, algo, manifest["policy_kwargs"])
    residual = manifest["residual"]
    if residual is not None:
        if not isinstance(residual, dict):
            raise _fail(path, 'residual must be null or {"base": ..., "scale": ...}')
        _check_keys(f"{path} [residual]", residual, ("base", "scale"), optional=("filter_s",))
        if residual["base"] not in RESIDUAL_BASES:
            raise _fail(
                path,
                f"residual base {residual['base']!r} is not a built-in policy {list(RESIDUAL_BASES)} "
                "(a weights-only model never imports code)",
            )
        if not _is_number(residual["scale"]) or residual["scale"] <= 0:
            raise _fail(path, f"residual scale must be a positive number, got {residual['scale']!r}")
        try:
            check_filter_s(residual.get("filter_s", 0.0))
        except ValueError:
            raise _fail(path, f"residual filter_s must be a number >= 0 (s), got {residual['filter_s']!r}") from None
    action_mode = manifest.get("action_mode", DEFAULT_ACTION_MODE)
    if action_mode not in ACTION_MODES:
        raise _fail(path, f"action_mode {action_mode!r} is not one of {list(ACTION_MODES)}")
    try:
        action_repeat = check_action_repeat(manifest.get("action_repeat", 1))
    except ValueError as exc:
        raise _fail(path, str(exc)) from None
    if not isinstance(manifest.get("source", {}), dict):
        raise _fail(path, "source must be an object (informational: seed, timesteps, git commit, ...)")
    hashes = manifest["sha256"]
    if not isinstance(hashes, dict):
        raise _fail(path, "sha256 must be an object {file: hex digest}")
    _check_keys(f"{path} [sha256]", hashes, (POLICY_FILE, NORM_FILE))
    for name, digest in hashes.items():
        if not (isinstance(digest, str) and len(digest) == 64 and all(c in "0123456789abcdef" for c in digest)):
            raise _fail(path, f"sha256 of {name} must be 64 lowercase hex digits")
    return {
        "algo": algo,
        "obs_shape": obs_shape,
        "act_shape": act_shape,
        "low": low,
        "high": high,
        "policy_kwargs": kwargs,
        "residual": residual,
        "action_mode": action_mode,
        "action_repeat": action_repeat,
        "sha256": hashes,
    }


def _check_normalization(path: Path, norm: dict, obs_dim: int) -> dict | None:
    if not isinstance(norm.get("norm_obs"), bool):
        raise _fail(path, "norm_obs must be true or false")
    if not norm["norm_obs"]:
        _check_keys(path, norm, ("norm_obs",), _NORM_KEYS)
        return None
    _check_keys(path, norm, _NORM_KEYS)
    mean = _float_list(path, "mean", norm["mean"], obs_dim)
    var = _float_list(path, "var", norm["var"], obs_dim)
    if np.any(var < 0):
        raise _fail(path, "var must be >= 0")
    for key in ("epsilon", "clip_obs"):
        if not _is_number(norm[key]) or norm[key] <= 0:
            raise _fail(path, f"{key} must be a positive number, got {norm[key]!r}")
    return {"mean": mean, "var": var, "epsilon": float(norm["epsilon"]), "clip_obs": float(norm["clip_obs"])}


# ----------------------------------------------------------------------------------------------
# Building the SB3 policy (no unpickling)
# ----------------------------------------------------------------------------------------------
def _activation(name: str):
    from torch import nn

    return {"tanh": nn.Tanh, "relu": nn.ReLU}[name]


def _spaces(obs_shape, low, high):
    obs_space = spaces.Box(-np.inf, np.inf, shape=tuple(obs_shape), dtype=np.float32)
    act_space = spaces.Box(np.asarray(low, dtype=np.float32), np.asarray(high, dtype=np.float32), dtype=np.float32)
    return obs_space, act_space


def _build_module(algo: str, obs_shape, low, high, policy_kwargs: dict):
    """A fresh SB3 policy module (random weights) of the layout ``policy_kwargs`` describes."""
    import torch

    obs_space, act_space = _spaces(obs_shape, low, high)
    kwargs = dict(policy_kwargs)
    if "activation_fn" in kwargs:
        kwargs["activation_fn"] = _activation(kwargs["activation_fn"])
    with torch.random.fork_rng(devices=[]):  # the random init must not move the caller's torch RNG
        if algo == "ppo":
            from stable_baselines3.common.policies import ActorCriticPolicy

            module = ActorCriticPolicy(obs_space, act_space, lambda _: 0.0, **kwargs)
        else:
            from stable_baselines3.common.torch_layers import FlattenExtractor, get_actor_critic_arch
            from stable_baselines3.sac.policies import Actor

            actor_arch, _ = get_actor_critic_arch(kwargs.pop("net_arch", [256, 256]))
            kwargs.pop("n_critics", None)  # critic-only settings: the actor is all predict needs
            kwargs.pop("share_features_extractor", None)
            extractor = FlattenExtractor(obs_space)
            module = Actor(
                obs_space,
                act_space,
                net_arch=actor_arch,
                features_extractor=extractor,
                features_dim=extractor.features_dim,
                **kwargs,
            )
    module.set_training_mode(False)
    return module


def _load_state_dict(path: Path, data: bytes, module) -> None:
    import torch

    try:
        state = torch.load(io.BytesIO(data), map_location="cpu", weights_only=True)
    except Exception as exc:  # noqa: BLE001 - any failure means a corrupt or non-weights file
        raise _fail(path, f"corrupt or not a weights-only torch state_dict ({type(exc).__name__}: {exc})") from None
    if not isinstance(state, dict) or not all(
        isinstance(k, str) and isinstance(v, torch.Tensor) for k, v in state.items()
    ):
        raise _fail(path, "expected a state_dict {name: tensor}")
    expected = module.state_dict()
    missing, unexpected = sorted(set(expected) - set(state)), sorted(set(state) - set(expected))
    if missing or unexpected:
        raise _fail(
            path, f"tensors do not match the policy model.json describes: missing {missing}, unexpected {unexpected}"
        )
    for key, ref in expected.items():
        got = state[key]
        if tuple(got.shape) != tuple(ref.shape) or got.dtype != ref.dtype:
            raise _fail(
                path,
                f"tensor {key!r} has shape {tuple(got.shape)} {got.dtype}, the policy model.json "
                f"describes needs {tuple(ref.shape)} {ref.dtype}",
            )
        if got.is_floating_point() and not bool(torch.isfinite(got).all()):
            raise _fail(path, f"tensor {key!r} holds non-finite values")
    module.load_state_dict(state, strict=True)


class WeightsPolicy:
    """A weights-only SB3 policy with its observation normalisation: ``predict`` on RAW observations.

    Same computation as ``load_trained``'s :class:`~crane_rl.baselines.loading.TrainedPolicy`
    (VecNormalize's clip((obs - mean) / sqrt(var + eps)) as float32, then the SB3 policy's predict).
    """

    def __init__(
        self, policy, normalization: dict | None = None, manifest: dict | None = None, path: Path | None = None
    ):
        self.policy = policy
        self.normalization = normalization
        self.manifest = manifest or {}
        self.config = self.manifest  # like TrainedPolicy.config: algo, residual, ...
        self.path = path

    def normalize(self, obs) -> np.ndarray:
        obs = np.asarray(obs, dtype=np.float32)
        n = self.normalization
        if n is None:
            return obs
        return np.clip((obs - n["mean"]) / np.sqrt(n["var"] + n["epsilon"]), -n["clip_obs"], n["clip_obs"]).astype(
            np.float32
        )

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        return self.policy.predict(
            self.normalize(obs), state=state, episode_start=episode_start, deterministic=deterministic
        )


def _check_env(folder: Path, spec: dict, env) -> None:
    env_mode = getattr(env.unwrapped, "action_mode", DEFAULT_ACTION_MODE)
    if env_mode != spec["action_mode"]:
        raise _fail(
            folder,
            f"the model was trained with action_mode={spec['action_mode']!r}, the env has {env_mode!r}: "
            f"build it with gym.make(id, **model_env_kwargs(folder)) (crane-rl evaluate does)",
        )
    obs_space, act_space = env.observation_space, env.action_space
    if tuple(obs_space.shape or ()) != spec["obs_shape"]:
        raise _fail(
            folder,
            f"the model expects observations of shape {list(spec['obs_shape'])}, the env gives "
            f"{list(obs_space.shape or ())}",
        )
    if not isinstance(act_space, gym.spaces.Box) or tuple(act_space.shape) != spec["act_shape"]:
        raise _fail(
            folder, f"the model outputs actions of shape {list(spec['act_shape'])}, the env expects {act_space}"
        )
    if not (
        np.array_equal(np.asarray(act_space.low, dtype=np.float32), spec["low"].astype(np.float32))
        and np.array_equal(np.asarray(act_space.high, dtype=np.float32), spec["high"].astype(np.float32))
    ):
        raise _fail(
            folder,
            f"the model's action bounds {spec['low'].tolist()} .. {spec['high'].tolist()} differ "
            f"from the env's {act_space.low.tolist()} .. {act_space.high.tolist()}",
        )


def _load_learned(folder: Path, env=None) -> WeightsPolicy:
    """Validate a weights-only folder and load its learned policy (no residual composition)."""
    folder = _folder_of(folder)
    if not folder.is_dir():
        raise _fail(folder, "no such folder")
    manifest, _ = _read_json(folder / MODEL_FILE)
    spec = _check_manifest(folder / MODEL_FILE, manifest)
    norm_bytes = _read_bytes(folder / NORM_FILE, MAX_JSON_BYTES)
    policy_bytes = _read_bytes(folder / POLICY_FILE, MAX_POLICY_BYTES)
    for name, data in ((NORM_FILE, norm_bytes), (POLICY_FILE, policy_bytes)):
        if _sha256(data) != spec["sha256"][name]:
            raise _fail(
                folder / name,
                f"sha256 {_sha256(data)} does not match model.json's {spec['sha256'][name]} (file changed or corrupt)",
            )
    norm, _ = _read_json(folder / NORM_FILE)
    normalization = _check_normalization(folder / NORM_FILE, norm, int(np.prod(spec["obs_shape"])))
    if normalization is not None and len(spec["obs_shape"]) != 1:
        raise _fail(folder / NORM_FILE, "per-feature statistics need a one-dimensional observation")
    if env is not None:
        _check_env(folder, spec, env)
    try:
        module = _build_module(spec["algo"], spec["obs_shape"], spec["low"], spec["high"], spec["policy_kwargs"])
    except (TypeError, ValueError, AssertionError) as exc:
        raise _fail(
            folder / MODEL_FILE,
            f"cannot build the {spec['algo']} policy from policy_kwargs {spec['policy_kwargs']}: {exc}",
        ) from None
    _load_state_dict(folder / POLICY_FILE, policy_bytes, module)
    return WeightsPolicy(module, normalization, manifest, folder)


def model_env_kwargs(folder: str | os.PathLike) -> dict[str, Any]:
    """The ``gym.make`` keywords a weights-only model's env needs: its ``action_mode`` when that is
    not the default ``rate`` (so a rate model's evaluation env stays the benchmark's, unchanged)."""
    path = _folder_of(Path(folder)) / MODEL_FILE
    manifest, _ = _read_json(path)
    mode = _check_manifest(path, manifest)["action_mode"]
    return {} if mode == DEFAULT_ACTION_MODE else {"action_mode": mode}


def load_weights(folder: str | os.PathLike, env=None, device: str = "cpu"):
    """Load a weights-only model folder as a policy on RAW observations (nothing is unpickled).

    ``env`` (recommended; required for residual models, whose base policy is built for it) is
    checked against the model's observation/action shapes and action bounds. Returns a
    :class:`WeightsPolicy`, or a :class:`~crane_rl.baselines.residual.ResidualPolicy` composing
    the built-in base policy and the residual; a model trained with action repeat holds its learned
    decisions as trained (:class:`~crane_rl.baselines.action_repeat.HeldAction`, inside the residual
    composition, as the training env held them). Raises :class:`WeightsFormatError` (ValueError)
    for missing, corrupt or tampered files, unknown keys, or a model that does not fit ``env``.
    """
    if device != "cpu":
        raise WeightsFormatError(f"weights-only models run on the CPU, got device={device!r}")
    learned = _load_learned(Path(folder), env)
    policy = hold_decisions(learned, learned.manifest.get("action_repeat", 1))  # checked by _load_learned
    residual = learned.manifest["residual"]
    if residual:
        if env is None:
            raise _fail(
                learned.path, f"a residual policy on {residual['base']!r}: pass the env to build its base policy"
            )
        return compose_residual(residual, policy, env)
    return policy


# ----------------------------------------------------------------------------------------------
# Export (from your own, trusted run)
# ----------------------------------------------------------------------------------------------
def _policy_kwargs_of(algo: str, policy) -> dict:
    """The whitelisted constructor settings of an SB3 policy; refuses anything else."""
    import stable_baselines3 as sb3
    from stable_baselines3.common.torch_layers import FlattenExtractor
    from torch import nn

    expected = {"ppo": sb3.common.policies.ActorCriticPolicy, "sac": sb3.sac.policies.SACPolicy}[algo]
    if type(policy) is not expected:
        raise WeightsFormatError(
            f"the weights-only format supports {algo} with {expected.__name__} (MlpPolicy), not {type(policy).__name__}"
        )
    params = policy._get_constructor_parameters()
    if params.get("features_extractor_class") is not FlattenExtractor or params.get("features_extractor_kwargs"):
        raise WeightsFormatError(
            "the weights-only format supports the default FlattenExtractor only, not "
            f"{params.get('features_extractor_class')} {params.get('features_extractor_kwargs')}"
        )
    names = {nn.Tanh: "tanh", nn.ReLU: "relu"}
    act = params["activation_fn"]
    if act not in names:
        raise WeightsFormatError(f"activation_fn {act} is not one of the weights-only format's {list(ACTIVATIONS)}")
    net_arch = params["net_arch"]
    out: dict[str, Any] = {
        "net_arch": {k: list(v) for k, v in net_arch.items()} if isinstance(net_arch, dict) else list(net_arch),
        "activation_fn": names[act],
        "log_std_init": float(params["log_std_init"]),
        "use_sde": bool(params["use_sde"]),
        "share_features_extractor": bool(policy.share_features_extractor),
        "normalize_images": bool(params["normalize_images"]),
    }
    if algo == "ppo":
        out["ortho_init"] = bool(params["ortho_init"])
        if out["use_sde"]:
            out.update(
                full_std=bool(params["full_std"]),
                use_expln=bool(params["use_expln"]),
                squash_output=bool(params["squash_output"]),
            )
    else:
        out.update(
            use_expln=bool(params["use_expln"]),
            clip_mean=float(params["clip_mean"]),
            n_critics=int(params["n_critics"]),
        )
    return out


def _normalization_of(vec_normalize, obs_dim: int) -> dict:
    if vec_normalize is None or not vec_normalize.norm_obs:
        return {"norm_obs": False}
    rms = vec_normalize.obs_rms
    if isinstance(rms, dict):
        raise WeightsFormatError("dict observation normalisation is not supported by the weights-only format")
    mean, var = np.asarray(rms.mean, dtype=np.float64), np.asarray(rms.var, dtype=np.float64)
    if mean.shape != (obs_dim,) or var.shape != (obs_dim,):
        raise WeightsFormatError(
            f"normalisation statistics of shape {mean.shape} do not fit observations of dimension {obs_dim}"
        )
    return {
        "norm_obs": True,
        "mean": [float(x) for x in mean],
        "var": [float(x) for x in var],
        "epsilon": float(vec_normalize.epsilon),
        "clip_obs": float(vec_normalize.clip_obs),
    }


def _json_bytes(value) -> bytes:
    return (json.dumps(value, indent=1, allow_nan=False) + "\n").encode("utf-8")


def _plain(value):
    """JSON-safe copy (for the informational ``source`` block); anything else becomes its repr."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return repr(value)
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return repr(value)


class _InMemory:
    """The in-memory model as load_trained's TrainedPolicy computes it (without touching the VecNormalize)."""

    def __init__(self, model, vec_normalize):
        self.model, self.vec_normalize = model, vec_normalize

    def predict(self, obs, deterministic: bool = True):
        obs = np.asarray(obs, dtype=np.float32)
        if self.vec_normalize is not None:
            obs = self.vec_normalize.normalize_obs(obs)
        return self.model.predict(obs, deterministic=deterministic)


def _self_check(original, exported: WeightsPolicy, obs_shape, normalization: dict, n: int = 32) -> None:
    """The exported policy must act exactly like the in-memory one on the same raw observations."""
    rng = np.random.default_rng(0)
    z = rng.standard_normal((n, *obs_shape))
    if normalization["norm_obs"]:
        z = np.asarray(normalization["mean"]) + np.sqrt(np.asarray(normalization["var"])) * z
    obs = z.astype(np.float32)
    for batch in (obs, obs[0]):
        want, _ = original.predict(batch, deterministic=True)
        got, _ = exported.predict(batch, deterministic=True)
        if np.shape(want) != np.shape(got) or not np.allclose(want, got, rtol=0.0, atol=1e-6):
            raise WeightsFormatError(
                "export self-check failed: the weights-only policy acts differently from the "
                f"original (max |diff| {np.max(np.abs(np.asarray(want) - np.asarray(got)))})"
            )


def check_export_target(out: Path, overwrite: bool) -> None:
    """Refuse an output folder that is a file, or not empty without ``overwrite`` (before any work)."""
    if out.exists() and not out.is_dir():
        raise WeightsFormatError(f"{out} exists and is not a folder")
    if out.is_dir() and any(out.iterdir()) and not overwrite:
        raise WeightsFormatError(f"{out} is not empty; choose a new folder or pass overwrite=True (--force)")


def export_model(
    model,
    vec_normalize,
    config: dict,
    out_dir: str | os.PathLike,
    *,
    source: dict | None = None,
    overwrite: bool = False,
) -> Path:
    """Write an in-memory SB3 model (PPO or SAC MlpPolicy) and its VecNormalize as a weights-only folder.

    ``config``: the run's config.yaml contents (``algo``, ``env_id``, ``residual``, ``action_repeat``). Checks that
    the reloaded folder predicts the same deterministic actions as ``model``, then returns ``out_dir``.
    """
    import torch

    out = Path(out_dir)
    algo = config.get("algo")
    if algo not in ALGOS:
        raise WeightsFormatError(f"the run's algo {algo!r} is not one of {list(ALGOS)}")
    repeat = check_action_repeat(config.get("action_repeat", 1))
    residual = config.get("residual")
    if residual:
        if residual.get("base") not in RESIDUAL_BASES:
            raise WeightsFormatError(
                f"residual base {residual.get('base')!r} is not a built-in policy "
                f"{list(RESIDUAL_BASES)}; the weights-only format cannot reference other models"
            )
        residual = {
            "base": str(residual["base"]),
            "scale": float(residual["scale"]),
            **({"filter_s": float(residual["filter_s"])} if residual.get("filter_s") else {}),
        }
    check_export_target(out, overwrite)

    obs_space, act_space = model.observation_space, model.action_space
    obs_shape = [int(x) for x in obs_space.shape]
    policy_kwargs = _policy_kwargs_of(algo, model.policy)
    module = model.policy if algo == "ppo" else model.policy.actor
    state = {k: v.detach().cpu().clone().contiguous() for k, v in module.state_dict().items()}
    buf = io.BytesIO()
    torch.save(state, buf)
    policy_bytes = buf.getvalue()
    normalization = _normalization_of(vec_normalize, int(np.prod(obs_shape)))
    norm_bytes = _json_bytes(normalization)
    manifest = {
        "format": FORMAT,
        "algo": algo,
        "env_id": str(config.get("env_id", "")),
        "crane_rl_version": crane_rl.__version__,
        "observation_shape": obs_shape,
        "action_shape": [int(x) for x in act_space.shape],
        "action_low": [float(x) for x in act_space.low],
        "action_high": [float(x) for x in act_space.high],
        "policy_kwargs": policy_kwargs,
        "residual": residual,
        "action_mode": str((config.get("env_kwargs") or {}).get("action_mode", DEFAULT_ACTION_MODE)),
        **({"action_repeat": repeat} if repeat > 1 else {}),
        "sha256": {POLICY_FILE: _sha256(policy_bytes), NORM_FILE: _sha256(norm_bytes)},
        "source": _plain(source or {}),
    }
    _write_folder(
        out,
        policy_bytes,
        norm_bytes,
        manifest,
        # the learned part; a residual's base policy is the same code on both sides
        check=lambda: _self_check(_InMemory(model, vec_normalize), _load_learned(out), obs_shape, normalization),
    )
    return out


def _write_folder(out: Path, policy_bytes: bytes, norm_bytes: bytes, manifest: dict, check) -> None:
    """Write a weights-only folder, model.json last (the folder is complete once it exists), then run
    ``check``; if it raises, model.json is removed, so no loadable but wrong folder is left behind."""
    manifest_bytes = _json_bytes(manifest)
    _check_manifest(Path(MODEL_FILE), json.loads(manifest_bytes))  # what we write must load
    out.mkdir(parents=True, exist_ok=True)
    write_file(out / POLICY_FILE, policy_bytes)
    write_file(out / NORM_FILE, norm_bytes)
    write_file(out / MODEL_FILE, manifest_bytes)
    try:
        check()
    except WeightsFormatError:
        (out / MODEL_FILE).unlink(missing_ok=True)
        raise


def export_weights(run_dir: str | os.PathLike, out_dir: str | os.PathLike, *, overwrite: bool = False) -> Path:
    """Convert a crane-rl train run to a weights-only folder (see the module docstring).

    ``run_dir``: a run folder (``model.zip``), its ``best/`` folder, a checkpoint zip or any model
    zip, as for ``load_trained``. This UNPICKLES the run: export only runs you trust (your own).
    """
    model, vec_normalize, config, model_path = load_run_files(Path(run_dir))
    steps = int(getattr(model, "num_timesteps", 0)) * check_action_repeat(config.get("action_repeat", 1))  # env steps
    source = {
        "model_file": model_path.name,
        "num_timesteps": steps,
        "seed": config.get("seed"),
        "env_kwargs": config.get("env_kwargs"),
        "hyperparams": config.get("hyperparams"),
        "selection": _selection_of(model_path, steps),
    }
    for d in (model_path.parent, model_path.parent.parent):
        prov = d / "provenance.json"
        if prov.is_file():
            try:
                p = json.loads(prov.read_text())
            except ValueError:
                break
            source.update({k: p.get(k) for k in ("version", "git_commit", "git_dirty", "libraries", "timestamp")})
            break
    if not config:
        raise WeightsFormatError(
            f"{model_path}: no config.yaml next to it (or one level up); the export needs the "
            "run's algo, env id and residual settings"
        )
    return export_model(model, vec_normalize, config, out_dir, source=source, overwrite=overwrite)


def filter_weights(
    folder: str | os.PathLike, out_dir: str | os.PathLike, filter_s: float, *, overwrite: bool = False
) -> Path:
    """A copy of a weights-only folder whose output is low-passed with time constant ``filter_s`` (s).

    Why: a network trained without a filter maps each noisy measurement to its action sample by
    sample, so its correction chatters (benchmark v1's sign changes per second); the residual's
    first-order low-pass (:func:`crane_rl.baselines.residual.filter_gain`) applied after training
    smooths it without retraining. A model from scratch becomes a residual of scale 1 on the zero
    policy, which is the model itself at ``filter_s`` 0; a residual model keeps its base and scale
    and gets the new time constant. ``policy.pt`` and ``normalization.json`` are copied byte for
    byte (reading nothing that is not checked first: the source must load); model.json gets the
    new residual record, and its ``source`` block records the folder it was derived from (path,
    model.json sha256 and former residual record). Nothing is unpickled.
    """
    src = _folder_of(Path(folder))
    learned = _load_learned(src)  # validates every file and hash of the source
    filter_s = check_filter_s(filter_s)
    out = Path(out_dir)
    if out.resolve() == src.resolve():
        raise WeightsFormatError(f"{out} is the source folder; write the filtered copy to a new folder")
    check_export_target(out, overwrite)
    manifest = dict(learned.manifest)
    before = manifest["residual"]
    residual = dict(before) if before else {"base": "zero", "scale": 1.0}
    residual["filter_s"] = filter_s
    manifest["residual"] = residual
    manifest["source"] = {
        **manifest.get("source", {}),
        "derived_from": {
            "folder": str(src),
            "model_json_sha256": _sha256((src / MODEL_FILE).read_bytes()),
            "residual": before,
            "change": f"output low-passed after training, time constant {filter_s} s",
        },
    }
    # the copies must match their recorded hashes (the source did not change since it was checked)
    _write_folder(
        out, (src / POLICY_FILE).read_bytes(), (src / NORM_FILE).read_bytes(), manifest, lambda: _load_learned(out)
    )
    return out


def _selection_of(model_path: Path, steps: int) -> dict:
    """How the exported checkpoint was chosen: ``best/selection.json`` (best by v1 score at step T with
    score S), else the run's final model or a checkpoint at its step."""
    selection = read_selection(model_path.parent)
    if selection is not None and model_path.name == "best_model.zip":
        return selection
    if model_path.name == "best_model.zip":
        return {"selected_by": "return", "num_timesteps": steps}
    return {"selected_by": "final" if model_path.name == "model.zip" else "checkpoint", "num_timesteps": steps}


def export_sb3_zip(
    model_zip: str | os.PathLike,
    out_dir: str | os.PathLike,
    *,
    env_id: str,
    vecnormalize: str | os.PathLike | None = None,
    overwrite: bool = False,
) -> Path:
    """Convert a plain SB3 ``model.zip`` (PPO or SAC, trained outside ``crane-rl train``) to a weights-only folder.

    A plain model has no config.yaml, so what the run folder would say is given here: the env id it
    was trained on (checked against the model's spaces) and its VecNormalize statistics file, if it
    was trained behind one. Not a residual policy. This UNPICKLES both files: your own models only.
    A zip of a crane-rl train run is refused: its run folder records what the zip alone does not (its
    residual, action mode and action repeat), so exporting the run is the only faithful copy.
    """
    run_config = run_config_path(model_zip)
    if run_config is not None:
        raise WeightsFormatError(
            f"{model_zip} belongs to a crane-rl train run ({run_config}): export the run folder instead "
            f"(crane-rl export-weights {Path(model_zip).parent} OUT_DIR), which keeps its residual, action mode "
            "and action repeat; --env and --vecnormalize are for models trained outside crane-rl train"
        )
    try:
        env = gym.make(env_id)
    except gym.error.Error as exc:
        raise WeightsFormatError(f"--env {env_id!r} is not a registered env id ({exc})") from exc
    model, algo = load_sb3_model(model_zip)
    if model.observation_space.shape != env.observation_space.shape:
        raise WeightsFormatError(
            f"{model_zip} expects observations of shape {model.observation_space.shape}; {env_id} gives "
            f"{env.observation_space.shape}"
        )
    env.close()
    vec_normalize = None
    if vecnormalize is not None:
        with open(vecnormalize, "rb") as fh:  # what VecNormalize.save wrote (and load_run_files reads)
            vec_normalize = pickle.load(fh)
    source = {"model_file": Path(model_zip).name, "num_timesteps": int(getattr(model, "num_timesteps", 0))}
    config = {"algo": algo, "env_id": env_id, "residual": None}
    return export_model(model, vec_normalize, config, out_dir, source=source, overwrite=overwrite)


# ----------------------------------------------------------------------------------------------
# CLI
# ----------------------------------------------------------------------------------------------
def _run_export(args: argparse.Namespace) -> int:
    if args.output_filter_s is not None:
        if not is_weights_folder(args.run_dir):
            raise ValueError(
                f"--output-filter-s derives a filtered copy of a weights-only folder; {args.run_dir} is not one "
                "(export the run first)"
            )
        out = filter_weights(args.run_dir, args.out_dir, args.output_filter_s, overwrite=args.force)
        print(f"wrote {out}/: {args.run_dir}'s policy with its output low-passed ({args.output_filter_s} s)")
        return 0
    if is_weights_folder(args.run_dir):
        raise ValueError(f"{args.run_dir} is already a weights-only folder (copy it, or pass --output-filter-s)")
    if args.vecnormalize is not None or args.env is not None:
        if args.env is None:
            raise ValueError("a plain SB3 model.zip needs --env ID (the env it was trained on)")
        out = export_sb3_zip(
            args.run_dir, args.out_dir, env_id=args.env, vecnormalize=args.vecnormalize, overwrite=args.force
        )
    else:
        out = export_weights(args.run_dir, args.out_dir, overwrite=args.force)
    manifest = json.loads((out / MODEL_FILE).read_text())
    print(
        f"wrote {out}/ ({POLICY_FILE}, {NORM_FILE}, {MODEL_FILE}): {manifest['algo']} on {manifest['env_id']}"
        f"{' (residual on ' + manifest['residual']['base'] + ')' if manifest['residual'] else ''}; "
        "deterministic actions checked identical to the run's"
    )
    print(f"evaluate it with: crane-rl evaluate {out} --suite <crane>_test  (and <crane>_ood)")
    return 0


def add_export_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``crane-rl export-weights RUN_DIR OUT_DIR`` (``set_defaults(func=...)`` -> exit code)."""
    p = subparsers.add_parser(
        "export-weights",
        help="convert a trained run to a weights-only folder (safe to share and evaluate)",
        description="Convert a crane-rl train run (model.zip + vecnormalize.pkl, which are pickles: export only your "
        "own runs) into a weights-only folder (policy.pt read with torch.load(weights_only=True), "
        "normalization.json, model.json) that crane-rl evaluate loads without unpickling anything.",
    )
    p.add_argument("run_dir", help="run folder (model.zip), its best/ folder, or a model zip (plain SB3: with --env)")
    p.add_argument("out_dir", help="output folder, e.g. results/models/<entry>/<crane>/seed<N>")
    p.add_argument("--force", action="store_true", help="write into a non-empty OUT_DIR")
    p.add_argument(
        "--env",
        help="a plain SB3 model.zip (no config.yaml): the env id it was trained on, e.g. crane_rl/TowerCrane-v1",
    )
    p.add_argument("--vecnormalize", help="a plain SB3 model.zip: its VecNormalize statistics (VecNormalize.save)")
    p.add_argument(
        "--output-filter-s",
        type=float,
        metavar="TAU",
        help="RUN_DIR is a weights-only folder: write a copy whose output is low-passed with time constant TAU s",
    )
    p.set_defaults(func=_run_export)
    return p

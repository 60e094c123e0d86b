"""Hyperparameters in rl-zoo3's YAML format: loading, validation against SB3, interpretation.

The files (``configs/hyperparams/{algo}.yaml``, shipped as ``crane_rl.configs``) are keyed by env
id, so the same files work with rl-zoo3's ``train.py`` (``--gym-packages crane_rl``). rl-zoo3's
string forms (``"dict(net_arch=[64, 64], activation_fn=nn.Tanh)"``, ``lin_3e-4``) are read by a
restricted evaluator, never by ``eval``.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import os
from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path
from typing import Any

import yaml

from crane_rl.util.checks import parse_yaml

__all__ = [
    "ALGOS",
    "LinearSchedule",
    "Resolved",
    "algo_class",
    "load_hyperparams",
    "parse_params",
    "parse_policy_kwargs",
    "resolve_hyperparams",
    "validate_hyperparams",
]

ALGOS = ("ppo", "sac")

#: rl-zoo3 keys that are not SB3 constructor arguments. ``SUPPORTED`` ones are interpreted here;
#: the others are recognised (valid for rl-zoo3) but refused by crane-rl train, because the
#: evaluator feeds the policy raw env observations (no extra wrappers, no frame stacking).
ZOO_KEYS_SUPPORTED = ("n_timesteps", "policy", "n_envs", "normalize", "normalize_kwargs", "policy_kwargs")
ZOO_KEYS_UNSUPPORTED = ("env_wrapper", "frame_stack", "callback", "vec_env_wrapper")
#: SB3 constructor arguments that crane-rl train sets itself
MANAGED_KWARGS = ("self", "policy", "env", "tensorboard_log", "verbose", "seed", "device", "_init_setup_model")


def algo_class(algo: str):
    """The SB3 class of ``algo`` (imports SB3: the rl extra)."""
    import stable_baselines3 as sb3

    if algo not in ALGOS:
        raise ValueError(f"unknown algo {algo!r}; valid algos are {list(ALGOS)}")
    return {"ppo": sb3.PPO, "sac": sb3.SAC}[algo]


def packaged_hyperparams_path(algo: str):
    return files("crane_rl.configs") / "hyperparams" / f"{algo}.yaml"


def valid_hyperparam_keys(algo: str) -> list[str]:
    cls = algo_class(algo)
    sb3_keys = [k for k in inspect.signature(cls.__init__).parameters if k not in MANAGED_KWARGS]
    return sorted(set(sb3_keys) | set(ZOO_KEYS_SUPPORTED) | set(ZOO_KEYS_UNSUPPORTED) | {"policy"})


def load_hyperparams(
    algo: str, env_id: str, path: str | os.PathLike | None = None, overrides: dict | None = None
) -> dict:
    """The (validated, not yet interpreted) hyperparameter entry of ``env_id`` for ``algo``."""
    algo_class(algo)
    source = packaged_hyperparams_path(algo) if path is None else Path(path)
    try:
        text = source.read_text()
    except FileNotFoundError:
        raise FileNotFoundError(f"hyperparameter file not found: {source}") from None
    table = parse_yaml(text, str(source)) or {}
    if not isinstance(table, dict):
        raise ValueError(f"{source}: expected a mapping of env id -> hyperparameters")
    if env_id not in table:
        raise ValueError(
            f"unknown env id {env_id!r} for {algo} in {source}; env ids with hyperparameters: {sorted(table)}"
        )
    hp = dict(table[env_id] or {})
    hp.update(overrides or {})
    validate_hyperparams(algo, hp, where=f"{source} [{env_id}]")
    return hp


def validate_hyperparams(algo: str, hp: dict, where: str = "hyperparameters") -> None:
    valid = valid_hyperparam_keys(algo)
    unknown = sorted(set(hp) - set(valid))
    if unknown:
        raise ValueError(f"{where}: unknown hyperparameter key(s) {unknown} for {algo}; valid keys are {valid}")
    refused = sorted(k for k in ZOO_KEYS_UNSUPPORTED if hp.get(k) not in (None, False, 0, [], {}))
    if refused:
        raise ValueError(
            f"{where}: rl-zoo3 key(s) {refused} are not supported by crane-rl train (the evaluator "
            "feeds policies raw env observations); remove them"
        )
    for key, value in hp.items():
        check = _VALUE_CHECKS.get(key)
        if check is not None and not check[0](value):
            raise ValueError(f"{where}: hyperparameter {key} must be {check[1]}, got {value!r}")


def _is_int(v: Any, low: int) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and v >= low


def _is_number(v: Any, low: float, high: float, low_open: bool = False) -> bool:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or v != v:
        return False
    return (v > low if low_open else v >= low) and v <= high


def _number_text(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        return float("nan")


def _is_rate(v: Any, zero: bool = False) -> bool:
    """A positive number (or 0 with ``zero``: a frozen policy), or rl-zoo3's schedule ``lin_<number>``."""
    if isinstance(v, str) and v.startswith("lin_"):
        v = _number_text(v[4:])
    return _is_number(v, 0.0, 1e3, low_open=not zero)


def _is_train_freq(v: Any) -> bool:
    if isinstance(v, (list, tuple)):
        return len(v) == 2 and _is_int(v[0], 1) and v[1] in ("step", "episode")
    return _is_int(v, 1)


def _is_ent_coef(v: Any) -> bool:
    """A number >= 0, or SAC's ``auto`` / ``auto_<initial value>``."""
    if isinstance(v, str):
        return v == "auto" or (v.startswith("auto_") and _is_number(_number_text(v[5:]), 0.0, 1e3, low_open=True))
    return _is_number(v, 0.0, 1e3)


#: type and range of the hyperparameters SB3 would otherwise refuse deep inside (or accept silently):
#: key -> (predicate, what it must be), checked before SB3 sees them
_VALUE_CHECKS = {
    "n_timesteps": (lambda v: _is_number(v, 1, 1e12), "a number of env steps >= 1"),
    "n_envs": (lambda v: _is_int(v, 1) and v <= 1024, "an integer in [1, 1024]"),
    "learning_rate": (lambda v: _is_rate(v, zero=True), "a number >= 0 or lin_<number >= 0>"),
    "clip_range": (_is_rate, "a positive number or lin_<positive number>"),
    "n_steps": (lambda v: _is_int(v, 1), "an integer >= 1"),
    "batch_size": (lambda v: _is_int(v, 1), "an integer >= 1"),
    "n_epochs": (lambda v: _is_int(v, 1), "an integer >= 1"),
    "gamma": (lambda v: _is_number(v, 0.0, 1.0, low_open=True), "a number in (0, 1]"),
    "gae_lambda": (lambda v: _is_number(v, 0.0, 1.0), "a number in [0, 1]"),
    "tau": (lambda v: _is_number(v, 0.0, 1.0, low_open=True), "a number in (0, 1]"),
    "vf_coef": (lambda v: _is_number(v, 0.0, 1e3), "a number in [0, 1000]"),
    "ent_coef": (_is_ent_coef, "a number >= 0, 'auto' or 'auto_<positive number>'"),
    "max_grad_norm": (lambda v: _is_number(v, 0.0, 1e6, low_open=True), "a positive number"),
    "buffer_size": (lambda v: _is_int(v, 1) and v <= 10**8, "an integer in [1, 1e8]"),
    "learning_starts": (lambda v: _is_int(v, 0), "an integer >= 0"),
    "gradient_steps": (lambda v: _is_int(v, 1) or v == -1, "an integer >= 1, or -1"),
    "train_freq": (_is_train_freq, "an integer >= 1 or [N, 'step' | 'episode']"),
    "normalize": (lambda v: isinstance(v, (bool, str, dict)), "true, false, a mapping or rl-zoo3's dict(...) text"),
    "policy": (lambda v: isinstance(v, str), "a policy name such as MlpPolicy"),
    "policy_kwargs": (lambda v: isinstance(v, (dict, str)), "a mapping or rl-zoo3's dict(...) text"),
}


def parse_params(items: list[str] | None) -> dict:
    """``["KEY=VALUE", ...]`` (values in YAML, as rl-zoo3's ``--hyperparams``) -> overrides mapping."""
    out = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise ValueError(f"--params expects KEY=VALUE, got {item!r}")
        out[key.strip()] = yaml.safe_load(value)
    return out


_SAFE_MODULES = {
    "nn": "torch.nn",
    "th.nn": "torch.nn",
    "torch.nn": "torch.nn",
    "th.optim": "torch.optim",
    "torch.optim": "torch.optim",
}


def _safe_eval(text: str) -> Any:
    """Evaluate rl-zoo3's string forms (``"dict(net_arch=[64, 64], activation_fn=nn.Tanh)"``) safely."""

    def ev(node):
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant):
            return node.value
        if isinstance(node, (ast.List, ast.Tuple)):
            items = [ev(e) for e in node.elts]
            return items if isinstance(node, ast.List) else tuple(items)
        if isinstance(node, ast.Dict):
            return {ev(k): ev(v) for k, v in zip(node.keys, node.values)}
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
            return -ev(node.operand)
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "dict" and not node.args:
            return {kw.arg: ev(kw.value) for kw in node.keywords}
        if isinstance(node, ast.Attribute):
            owner = ast.unparse(node.value)
            if owner in _SAFE_MODULES:
                return getattr(importlib.import_module(_SAFE_MODULES[owner]), node.attr)
        raise ValueError(
            f"cannot evaluate {ast.unparse(node)!r} in {text!r}: only literals, dict(...) and "
            "torch.nn / torch.optim names are allowed"
        )

    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise ValueError(f"cannot parse {text!r}: {exc}") from None
    return ev(tree)


class LinearSchedule:
    """rl-zoo3's ``lin_<value>``: value * progress_remaining (picklable)."""

    def __init__(self, initial: float):
        self.initial = float(initial)

    def __call__(self, progress_remaining: float) -> float:
        return progress_remaining * self.initial

    def __repr__(self) -> str:
        return f"lin_{self.initial}"


def parse_policy_kwargs(value) -> dict:
    """An entry's ``policy_kwargs`` as a mapping: rl-zoo3's ``"dict(...)"`` text evaluated safely, None as {}."""
    if value is None:
        return {}
    parsed = _safe_eval(value) if isinstance(value, str) else value
    if not isinstance(parsed, dict):
        raise ValueError(f"policy_kwargs must be a mapping or dict(...), got {value!r}")
    return parsed


def _schedule(value):
    if isinstance(value, str):
        if value.startswith("lin_"):
            return LinearSchedule(float(value[4:]))
        return float(value)
    return value


@dataclass
class Resolved:
    n_timesteps: int
    n_envs: int
    policy: str
    normalize: dict | None  # VecNormalize kwargs, or None for no normalisation
    model_kwargs: dict


def resolve_hyperparams(algo: str, hp: dict) -> Resolved:
    """Interpret rl-zoo3's special keys; the rest are SB3 constructor kwargs."""
    hp = dict(hp)
    for key in ZOO_KEYS_UNSUPPORTED:
        hp.pop(key, None)
    n_timesteps = int(float(hp.pop("n_timesteps", 1_000_000)))
    n_envs = int(hp.pop("n_envs", 1))
    policy = hp.pop("policy", "MlpPolicy")
    normalize = hp.pop("normalize", False)
    normalize_kwargs = hp.pop("normalize_kwargs", None) or {}
    if isinstance(normalize, str):
        normalize_kwargs = {**_safe_eval(normalize), **normalize_kwargs}
        normalize = True
    elif isinstance(normalize, dict):
        normalize_kwargs = {**normalize, **normalize_kwargs}
        normalize = True
    vec_kwargs = None
    if normalize:
        vec_kwargs = dict(normalize_kwargs)
        if "gamma" in hp:
            vec_kwargs.setdefault("gamma", hp["gamma"])
    if isinstance(hp.get("policy_kwargs"), str):
        hp["policy_kwargs"] = parse_policy_kwargs(hp["policy_kwargs"])
    for key in ("learning_rate", "clip_range", "clip_range_vf"):
        if key in hp:
            hp[key] = _schedule(hp[key])
    if isinstance(hp.get("train_freq"), list):
        hp["train_freq"] = tuple(hp["train_freq"])
    if n_timesteps < 1 or n_envs < 1:
        raise ValueError(f"n_timesteps and n_envs must be >= 1, got {n_timesteps} and {n_envs}")
    return Resolved(n_timesteps, n_envs, policy, vec_kwargs, hp)

"""Search spaces: ``configs/tune_spaces.yaml`` read and checked, and a trial's hyperparameters drawn from it.

Every key, distribution and value a space can give is checked when the file is read (errors name the
file, the algorithm and the key), so a bad space fails before any trial; a trial's entry is the base
entry with the sampled values (``net_arch`` and ``log_std_init`` merged into ``policy_kwargs``, PPO's
``batch_size`` fitted to the rollout), validated again. ``base_params`` gives the base entry as a trial's
parameters, so a fresh study can start from the recipe it is tuning (the study's first trial).
"""

from __future__ import annotations

import ast
import contextlib
import inspect
import math
import os
from importlib.resources import files
from pathlib import Path

from crane_rl.baselines.action_repeat import check_action_repeat
from crane_rl.baselines.hyperparams import (
    ALGOS,
    ZOO_KEYS_UNSUPPORTED,
    algo_class,
    parse_policy_kwargs,
    valid_hyperparam_keys,
    validate_hyperparams,
)
from crane_rl.baselines.train_config import TrainConfig
from crane_rl.util.checks import parse_yaml

__all__ = ["base_params", "fit_batch_size", "load_spaces", "merge_policy_kwargs", "spaces_source", "trial_hyperparams"]

#: space keys that are not SB3 arguments: (where they go, what they are)
SPECIAL_KEYS = {
    "net_arch": "policy_kwargs' net_arch (choices: label -> layers)",
    "log_std_init": "policy_kwargs' log_std_init",
    "residual_scale": "TrainConfig.residual_scale (residual studies)",
    "action_repeat": "TrainConfig.action_repeat (env steps per decision)",
}
#: space keys that are TrainConfig fields, not hyperparameters: a trial passes them to its run
TRAIN_CONFIG_KEYS = ("residual_scale", "action_repeat")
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


def spaces_source(path):
    """The search-space file: ``path``, or the packaged ``configs/tune_spaces.yaml`` when None."""
    return files("crane_rl.configs") / "tune_spaces.yaml" if path is None else Path(path)


def load_spaces(path: str | os.PathLike | None = None) -> dict[str, dict[str, dict]]:
    """The search spaces (algo -> key -> distribution) of ``path`` (default: the packaged
    ``configs/tune_spaces.yaml``), every key and field checked; errors name the file, the
    algorithm and the key."""
    source = spaces_source(path)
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
    elif key == "action_repeat":
        check_action_repeat(value, where=f"{where}: action_repeat")  # a float range gives 2.0: refused
    else:
        validate_hyperparams(algo, {key: value}, where=where)


def _is_width(w) -> bool:
    return isinstance(w, int) and not isinstance(w, bool) and w >= 1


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


def trial_hyperparams(trial, settings: dict) -> tuple[dict, dict]:
    """(the trial's whole hyperparameter entry, its ``TRAIN_CONFIG_KEYS`` fields): the base entry with
    the sampled values, the trial budget and n_envs, validated; the residual scale (residual studies) and
    the action repeat, sampled or the study's."""
    hp = dict(settings["base_hyperparams"])
    hp.update(n_timesteps=settings["timesteps"], n_envs=settings["n_envs"])
    fields = {"action_repeat": settings.get("action_repeat") or TrainConfig.action_repeat}
    if settings["residual"]:
        fields["residual_scale"] = settings["residual_scale"]
    policy = {}
    for key, entry in settings["space"].items():
        value = _suggest(trial, key, entry)
        if key in TRAIN_CONFIG_KEYS:
            fields[key] = float(value) if key == "residual_scale" else int(value)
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
    return hp, fields


def base_params(settings: dict, action_repeat: int | None = None) -> tuple[dict | None, str]:
    """The base entry as the space's parameters (a labelled choice by its label), or (None, why not): a
    key whose value the space cannot give (a key the entry does not set counts as SB3's default; a
    ``policy_kwargs`` key it does not set cannot be enqueued), or, for PPO, a ``batch_size`` the trial
    would refit to the study's rollout. ``action_repeat``: the base entry's hold where the space samples
    it (default TrainConfig's, one decision per env step).

    Enqueued as a fresh study's first trial, it measures the recipe being tuned under the study's own
    objective (budget, n_envs, seed, validation), so the trials table says whether tuning beat it."""
    base = settings["base_hyperparams"]
    train_fields = {"action_repeat": action_repeat} if action_repeat is not None else {}
    try:
        policy = parse_policy_kwargs(base.get("policy_kwargs"))
    except ValueError as exc:
        return None, f"its policy_kwargs cannot be read ({exc})"
    defaults = _constructor_defaults(settings["algo"])
    params = {}
    for key, entry in settings["space"].items():
        if key in TRAIN_CONFIG_KEYS:
            value = train_fields.get(key, getattr(TrainConfig, key))  # default: what crane-rl train trains with
        elif key in POLICY_KWARGS_KEYS:
            value = policy.get(key)
        else:
            value = base.get(key, defaults.get(key))
        if value is None:
            return None, f"the base entry does not set {key}"
        param = _as_param(entry, value)
        if param is None:
            return None, f"the base entry's {key} {value!r} is not in the space"
        params[key] = param
    if settings["algo"] == "ppo" and "batch_size" in base:
        fitted = fit_batch_size({**base, "n_envs": settings["n_envs"]})
        if fitted != base["batch_size"]:
            return (
                None,
                f"its batch_size {base['batch_size']} would be refitted to {fitted} for {settings['n_envs']} envs",
            )
    return params, ""


def _constructor_defaults(algo: str) -> dict:
    """The SB3 constructor's defaults, what an entry that does not set a key trains with."""
    signature = inspect.signature(algo_class(algo).__init__)
    return {k: p.default for k, p in signature.parameters.items() if p.default is not inspect.Parameter.empty}


def _as_param(entry: dict, value):
    """``value`` as the parameter ``entry`` would record, or None where the distribution cannot give it."""
    if entry["type"] == "categorical":
        choices = entry["choices"]
        labelled = choices.items() if isinstance(choices, dict) else ((c, c) for c in choices)
        same = (label for label, c in labelled if type(c) is type(value) and c == value)  # True is not 1
        return next(same, None)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        return None  # a schedule ("lin_3e-4") or text: not a point of the range
    if entry["type"] == "int" and value != int(value):
        return None
    inside = entry["low"] <= value <= entry["high"]
    if entry["step"] is not None:
        k = (value - entry["low"]) / entry["step"]
        inside = inside and abs(k - round(k)) < 1e-8  # Optuna's own rule for a stepped distribution
    return (int(value) if entry["type"] == "int" else float(value)) if inside else None

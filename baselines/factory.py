"""``make_policy``: any policy the benchmark can evaluate, by name or path.

It sits above the reference policies (:mod:`crane_rl.baselines.policies`) and the two model
loaders (weights-only :mod:`~crane_rl.baselines.safe_model`, pickled :mod:`~crane_rl.baselines.loading`),
so none of those needs to import it back.
"""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import Any

from crane_rl.baselines.loading import load_trained, run_env_kwargs
from crane_rl.baselines.policies import POLICY_NAMES, make_reference
from crane_rl.baselines.safe_model import is_weights_folder, load_weights, model_env_kwargs, pickle_refusal

__all__ = ["make_policy", "policy_env_kwargs"]


def policy_env_kwargs(name: str) -> dict[str, Any]:
    """The ``gym.make`` keywords the policy ``name`` must be evaluated with: a weights-only model's or a
    trained run's recorded action mode (:func:`~crane_rl.baselines.safe_model.model_env_kwargs`,
    :func:`~crane_rl.baselines.loading.run_env_kwargs`; neither unpickles), else none (the benchmark's env)."""
    path = Path(name)
    if name in POLICY_NAMES or not path.exists():
        return {}
    if is_weights_folder(path):
        return model_env_kwargs(path)
    try:
        return run_env_kwargs(path)
    except (FileNotFoundError, ValueError):  # not a run, or an unreadable one: make_policy says which
        return {}


def make_policy(name: str, env, *, allow_pickle: bool = False, **kwargs: Any):
    """Build a policy by name: ``"zero"``, ``"dpf"`` (the thesis's gains for this env),
    ``"dpf-tuned"`` (gains tuned on the train and val suites, ``configs/dpf_tuned.yaml``),
    ``"dpf-unfiltered"`` (the thesis's gains without the v1 measurement filter), ``"lqr"``,
    ``"mpc"`` or the privileged ``"preview-mpc"`` (``crane_rl.baselines.model_based``), a path
    to a weights-only model folder (``model.json``, made by ``crane-rl export-weights``; loaded
    without unpickling), a path to a saved SB3 model (``model.zip`` or its run folder; only with
    ``allow_pickle=True``, since unpickling can run arbitrary code: your own runs only), or
    ``"module:factory"`` (an importable callable ``factory(env, **kwargs)``; this runs that code).
    """
    if name in POLICY_NAMES:
        return make_reference(name, env, **kwargs)
    if ":" in name and not Path(name).exists():
        module_name, _, attr = name.partition(":")
        try:
            factory = getattr(importlib.import_module(module_name), attr)
        except (ImportError, AttributeError) as exc:
            raise ValueError(f"cannot import policy factory {name!r}: {exc}") from exc
        return factory(env, **kwargs)
    path = Path(name)
    if path.exists():
        if is_weights_folder(path):
            return load_weights(path, env, **kwargs)
        if not allow_pickle:  # model.zip / vecnormalize.pkl: unpickling runs code from the file
            raise ValueError(pickle_refusal(path))
        return load_trained(path, env, **kwargs)
    raise ValueError(
        f"unknown policy {name!r}: use one of {list(POLICY_NAMES)}, a path to a saved model, or 'module:factory'"
    )

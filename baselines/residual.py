"""Residual policies on top of a base controller (README, "Policies").

The applied action is ``clip(a_base + scale * r, -1, 1)``: ``a_base`` comes from a base policy
(normally DPF) evaluated on the RAW observation, and ``r`` is what the learner outputs, or, with a
filter (``filter_s`` > 0 in the residual spec), that output low-passed (:func:`low_pass`).
:class:`ResidualActionWrapper` puts the base policy inside the environment, so any SB3 algorithm
learns the residual unchanged; it sits *below* ``VecNormalize``, so the base policy always sees
un-normalised observations. :func:`compose_residual` builds the same composition for evaluation.

:func:`zero_init_residual` zero-initialises the actor's output layer of a fresh SB3 model, so its
deterministic action is exactly 0 and training starts from the base policy:

* PPO / A2C: ``policy.action_net`` (weights and bias) -> the Gaussian mean is 0. The policy's
  Gaussian noise (``log_std``) still explores around 0 during training.
* SAC: ``actor.mu`` -> the pre-squash mean is 0, so the tanh-squashed mean is 0; the state-
  dependent ``log_std`` layer keeps exploring.
* TD3 / DDPG: the last linear layer of ``actor.mu`` (and the target actor is synchronised).
"""

from __future__ import annotations

from typing import Any, Protocol

import gymnasium as gym
import numpy as np

from crane_rl.baselines.policies import make_reference, make_training_base

__all__ = [
    "BasePolicy",
    "ResidualActionWrapper",
    "ResidualPolicy",
    "check_filter_s",
    "compose_residual",
    "filter_gain",
    "low_pass",
    "zero_init_residual",
]


class BasePolicy(Protocol):
    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True) -> tuple[np.ndarray, Any]: ...


def check_filter_s(filter_s: Any) -> float:
    """The residual filter's time constant as a float; ValueError unless it is a finite number >= 0 (s).

    The one check behind every place a time constant enters: the training config, a weights file's
    residual record and :func:`filter_gain`.
    """
    if (
        isinstance(filter_s, bool)
        or not isinstance(filter_s, (int, float))
        or not np.isfinite(filter_s)
        or filter_s < 0
    ):
        raise ValueError(f"residual filter time constant must be a number >= 0 (s), got {filter_s!r}")
    return float(filter_s)


def filter_gain(filter_s: float, dt: float) -> float:
    """The weight of a new sample in the residual's first-order low-pass: ``1 - exp(-dt / filter_s)``.

    ``filter_s`` is the filter's time constant (s); 0 means no filter (gain 1). Why a filter: the
    residual network maps each noisy measurement to its output sample by sample, so its output's
    sign flips with the sensor noise and the correction chatters (benchmark v1's sign changes per
    second); the base controllers filter their measurement (DPF's moving average, the LQG's Kalman
    filter), and this is the residual's counterpart. Its cost is a lag of about ``filter_s``, small
    against the pendulum periods (tower about 2 s, ship 8-12 s) for the time constants used here.
    """
    filter_s = check_filter_s(filter_s)
    if not np.isfinite(dt) or dt <= 0:
        raise ValueError(f"control period must be a positive number (s), got {dt!r}")
    return 1.0 if filter_s == 0 else float(-np.expm1(-dt / filter_s))


def low_pass(previous: np.ndarray | None, residual: np.ndarray, gain: float, episode_start) -> np.ndarray:
    """One step of the residual's low-pass, ``y = y_prev + gain * (r - y_prev)``, rows = envs.

    Rows whose episode starts (``episode_start``, one flag per row, or None: none) start from
    ``y_prev = 0``: the filter holds no state across episodes. ``gain`` 1 returns ``residual``
    itself (no filter, bit for bit)."""
    residual = np.asarray(residual, dtype=np.float64)
    if gain == 1.0:
        return residual
    rows = residual.reshape(-1, residual.shape[-1])
    prev = np.zeros_like(rows) if previous is None else np.asarray(previous, dtype=np.float64).reshape(rows.shape)
    if episode_start is not None:
        prev = np.where(np.asarray(episode_start, dtype=bool).reshape(-1, 1), 0.0, prev)
    return (prev + gain * (rows - prev)).reshape(residual.shape)


def _control_dt(env) -> float:
    return float(getattr(env, "unwrapped", env).control_dt)


def _check_box(space: gym.Space) -> None:
    if not isinstance(space, gym.spaces.Box):
        raise ValueError(f"residual control needs a Box action space, got {space}")


class ResidualActionWrapper(gym.Wrapper):
    """Superimpose the learner's action on a base policy's: ``clip(a_base + scale * r, low, high)``.

    ``base_policy`` is any object with SB3's ``predict``; it gets the raw observation the wrapped
    env returned last (its recurrent state, if any, is carried across steps and reset with the
    episode). ``r`` is the learner's action, low-passed when ``filter_s`` > 0 (:func:`filter_gain`;
    the filter's state is not in the observation: the learner sees its own lag only through the
    crane's response). ``info`` carries ``base_action``, ``residual_action`` (the learner's) and
    ``applied_action``.
    """

    def __init__(self, env: gym.Env, base_policy: BasePolicy, scale: float = 0.5, filter_s: float = 0.0):
        super().__init__(env)
        _check_box(env.action_space)
        if not np.isfinite(scale) or scale <= 0:
            raise ValueError(f"residual scale must be a positive number, got {scale!r}")
        if not callable(getattr(base_policy, "predict", None)):
            raise ValueError(f"base policy {base_policy!r} has no predict(obs, state, episode_start, deterministic)")
        self.base_policy = base_policy
        self.scale = float(scale)
        self.gain = filter_gain(filter_s, _control_dt(env))
        self._obs = None
        self._base_state = None
        self._filtered = None
        self._episode_start = True

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._obs = obs
        self._base_state = None
        self._filtered = None
        self._episode_start = True
        return obs, info

    def base_action(self, obs) -> np.ndarray:
        action, self._base_state = self.base_policy.predict(
            obs, state=self._base_state, episode_start=np.array([self._episode_start]), deterministic=True
        )
        return np.asarray(action, dtype=np.float64).reshape(self.action_space.shape)

    def step(self, action):
        if self._obs is None:
            raise RuntimeError("ResidualActionWrapper.step() called before reset()")
        residual = np.asarray(action, dtype=np.float64)
        if residual.shape != self.action_space.shape:
            raise ValueError(f"action must have shape {self.action_space.shape}, got shape {residual.shape}")
        base = self.base_action(self._obs)
        self._filtered = low_pass(self._filtered, residual, self.gain, None)
        applied = np.clip(base + self.scale * self._filtered, self.action_space.low, self.action_space.high)
        applied = applied.astype(self.action_space.dtype)
        self._episode_start = False
        obs, reward, terminated, truncated, info = self.env.step(applied)
        self._obs = obs
        info = dict(info)
        info.update(base_action=base, residual_action=residual.copy(), applied_action=applied.astype(np.float64))
        return obs, reward, terminated, truncated, info


class ResidualPolicy:
    """SB3-``predict`` policy composing a base policy and a trained residual (for evaluation).

    ``residual`` answers ``predict`` on the same raw observations (e.g. a ``load_trained``
    wrapper that normalises internally). Single observations (D,) and batches (N, D) both work.
    ``gain`` < 1 low-passes the residual's output as in training (:func:`low_pass`); its state is
    carried in the returned ``state``, so callers pass ``state`` and ``episode_start`` back, as they
    do for a stateful base (the LQG's filter). ``spec``: the model's residual record, if known (the
    evaluation writes it into its summary, so the leaderboard can compare the entry with its base).
    """

    def __init__(
        self,
        base_policy: BasePolicy,
        residual: BasePolicy,
        scale: float,
        low,
        high,
        gain: float = 1.0,
        spec: dict | None = None,
    ):
        self.spec = None if spec is None else dict(spec)
        self.base_policy = base_policy
        self.residual = residual
        self.scale = float(scale)
        self.gain = float(gain)
        self.low = np.asarray(low, dtype=np.float64)
        self.high = np.asarray(high, dtype=np.float64)

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        base_state, res_state, filtered = state if state is not None else (None, None, None)
        base, base_state = self.base_policy.predict(
            obs, state=base_state, episode_start=episode_start, deterministic=True
        )
        res, res_state = self.residual.predict(
            obs, state=res_state, episode_start=episode_start, deterministic=deterministic
        )
        base = np.asarray(base, dtype=np.float64)
        res = np.asarray(res, dtype=np.float64).reshape(base.shape)
        filtered = low_pass(filtered, res, self.gain, episode_start) if self.gain != 1.0 else None
        action = np.clip(base + self.scale * (res if filtered is None else filtered), self.low, self.high)
        stateless = base_state is None and res_state is None and filtered is None
        return action.astype(np.float32), None if stateless else (base_state, res_state, filtered)


def compose_residual(spec: dict, learned: BasePolicy, env, training_base: bool = False) -> ResidualPolicy:
    """The evaluation policy of a residual model: its built-in base, built for ``env``, plus ``learned``.

    ``spec`` is the model's residual record, ``{"base": name, "scale": s}`` and, for a filtered
    residual, ``"filter_s"``; ``env`` a single env or a batched env (the action
    bounds and the control period are read off it). ``training_base``: the base as batched training
    runs it (``make_training_base``; the validations during training), not the evaluations' reference."""
    space = getattr(env, "single_action_space", env.action_space)
    gain = filter_gain(spec.get("filter_s", 0.0), _control_dt(env))
    base = (make_training_base if training_base else make_reference)(spec["base"], env)
    return ResidualPolicy(base, learned, spec["scale"], space.low, space.high, gain, spec)


def _zero_linear(layer) -> None:
    import torch as th

    with th.no_grad():
        layer.weight.zero_()
        if layer.bias is not None:
            layer.bias.zero_()


def zero_init_residual(model) -> None:
    """Zero the actor's output layer of an SB3 model so its deterministic action is exactly 0.

    Call it on a fresh model (before ``learn``); the optimiser keeps the zeroed tensors (they are
    modified in place). Raises ValueError for a policy layout it does not know.
    """
    from torch import nn

    policy = model.policy
    if hasattr(policy, "action_net") and isinstance(policy.action_net, nn.Linear):  # PPO, A2C
        _zero_linear(policy.action_net)
        return
    actor = getattr(policy, "actor", None)
    mu = getattr(actor, "mu", None)
    if isinstance(mu, nn.Linear):  # SAC
        _zero_linear(mu)
        return
    if isinstance(mu, nn.Sequential):  # TD3 / DDPG: mu = [..., Linear, Tanh]
        linears = [m for m in mu if isinstance(m, nn.Linear)]
        if linears:
            _zero_linear(linears[-1])
            target = getattr(policy, "actor_target", None)
            if target is not None:
                target.load_state_dict(actor.state_dict())
            return
    raise ValueError(
        f"zero_init_residual does not know the output layer of {type(policy).__name__}; "
        "supported: PPO/A2C (action_net), SAC (actor.mu), TD3/DDPG (actor.mu[-2])"
    )

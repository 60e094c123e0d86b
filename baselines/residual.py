"""Residual policies on top of a base controller (README, "Policies").

The applied action is ``clip(a_base + scale * a_residual, -1, 1)``: ``a_base`` comes from a base
policy (normally DPF) evaluated on the RAW observation, ``a_residual`` is what the learner
outputs. :class:`ResidualActionWrapper` puts the base policy inside the environment, so any SB3
algorithm learns the residual unchanged; it sits *below* ``VecNormalize``, so the base policy
always sees un-normalised observations.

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

__all__ = ["BasePolicy", "ResidualActionWrapper", "ResidualPolicy", "zero_init_residual"]


class BasePolicy(Protocol):
    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True) -> tuple[np.ndarray, Any]: ...


def _check_box(space: gym.Space) -> None:
    if not isinstance(space, gym.spaces.Box):
        raise ValueError(f"residual control needs a Box action space, got {space}")


class ResidualActionWrapper(gym.Wrapper):
    """Superimpose the learner's action on a base policy's: ``clip(a_base + scale * a, low, high)``.

    ``base_policy`` is any object with SB3's ``predict``; it gets the raw observation the wrapped
    env returned last (its recurrent state, if any, is carried across steps and reset with the
    episode). ``info`` carries ``base_action``, ``residual_action`` and ``applied_action``.
    """

    def __init__(self, env: gym.Env, base_policy: BasePolicy, scale: float = 0.5):
        super().__init__(env)
        _check_box(env.action_space)
        if not np.isfinite(scale) or scale <= 0:
            raise ValueError(f"residual scale must be a positive number, got {scale!r}")
        if not callable(getattr(base_policy, "predict", None)):
            raise ValueError(f"base policy {base_policy!r} has no predict(obs, state, episode_start, deterministic)")
        self.base_policy = base_policy
        self.scale = float(scale)
        self._obs = None
        self._base_state = None
        self._episode_start = True

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._obs = obs
        self._base_state = None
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
        applied = np.clip(base + self.scale * residual, self.action_space.low, self.action_space.high)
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
    """

    def __init__(self, base_policy: BasePolicy, residual: BasePolicy, scale: float, low, high):
        self.base_policy = base_policy
        self.residual = residual
        self.scale = float(scale)
        self.low = np.asarray(low, dtype=np.float64)
        self.high = np.asarray(high, dtype=np.float64)

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        base_state, res_state = state if state is not None else (None, None)
        base, base_state = self.base_policy.predict(
            obs, state=base_state, episode_start=episode_start, deterministic=True
        )
        res, res_state = self.residual.predict(
            obs, state=res_state, episode_start=episode_start, deterministic=deterministic
        )
        base = np.asarray(base, dtype=np.float64)
        action = np.clip(base + self.scale * np.asarray(res, dtype=np.float64).reshape(base.shape), self.low, self.high)
        new_state = None if base_state is None and res_state is None else (base_state, res_state)
        return action.astype(np.float32), new_state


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

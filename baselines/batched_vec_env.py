"""SB3's ``VecEnv`` over the batched NumPy backend (``crane_rl.envs.batched``), for training unchanged.

SB3 resets a finished sub-env within the same step and hands its last observation over as
``info["terminal_observation"]`` (with ``info["TimeLimit.truncated"]`` for a truncation, which
bootstrapping reads); Gymnasium's batched env resets on the next step. The adapter resets the done
sub-envs at once (``BatchedCraneEnv.reset_sub_envs``), so ``VecNormalize`` and the SB3 algorithms
see the usual contract; a finished episode's ``info["episode"]`` carries its return, length and
time as SB3's ``Monitor`` reports them (the training loop logs those). ``seed(s)`` seeds sub-env i from ``s + i`` at the next reset.
``stagger_resets``: every sub-env's first episode after a reset is cut (a truncation, which SB3
bootstraps) after a uniformly drawn number of its steps. Why: sub-envs that start together with
episodes of one length stay in lock-step, so every rollout shorter than an episode holds the same
phase of the episode in all of them (on the ship, 2400-step episodes are 9.4 rollouts of 256 steps),
and each update's gradient follows that phase. legged_gym randomises its first episode lengths for
the same reason. (On one 7.5e5-step ship check it changed neither the val score nor the dips of the
critic's explained variance: results/campaign/PLAN.md, session of 2026-12-17 (sixth).) A cut episode has no
``info["episode"]``: it is not one of the training distribution's episodes, so it stays out of the
logged returns.
A residual run (``residual={"base": name, "scale": s[, "filter_s": tau]}``) applies
``clip(a_base + s * r, -1, 1)`` (``r`` the action, low-passed with time constant tau) with the
built-in base policy acting on the whole batch of RAW observations in one call, as
``crane_rl.baselines.residual.ResidualActionWrapper`` does per env (below any VecNormalize).
``action_repeat`` K > 1 (:mod:`crane_rl.baselines.action_repeat`): one ``step`` holds each sub-env's
action for K env steps (a residual's base still acts at every one), sums its rewards, and ends early for a
sub-env whose episode ends, as ``ActionRepeat`` does per env. The sub-envs step in lock-step, so one that
finished mid-hold cannot wait: it is stepped through the hold's remaining env steps in an episode the
backend starts for it and then reset again, so that its next episode begins with the next decision (its
scenario sequence skips the discarded one; training draws scenarios at random, so nothing is biased).
Sub-envs whose episodes end together (equal lengths, no stagger) never need that.
Only SB3 users import this module (nothing in the package does), so it imports SB3 at the top.
"""

from __future__ import annotations

import time
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv  # noqa: TID253 - see the docstring

from crane_rl.baselines.action_repeat import check_action_repeat
from crane_rl.baselines.policies import make_training_base
from crane_rl.baselines.residual import filter_gain, low_pass
from crane_rl.envs.batched.vector_env import BatchedCraneEnv

#: ``_cut_at`` of a sub-env whose episode is not cut
NEVER = np.iinfo(np.int64).max


class BatchedVecEnv(VecEnv):
    """``VecEnv`` view of a :class:`BatchedCraneEnv`."""

    def __init__(
        self,
        env: BatchedCraneEnv,
        base_policy=None,
        scale: float = 0.5,
        filter_s: float = 0.0,
        stagger_resets: bool = False,
        action_repeat: int = 1,
    ):
        self.env = env
        self.action_repeat = check_action_repeat(action_repeat)
        super().__init__(env.num_envs, env.single_observation_space, env.single_action_space)
        if base_policy is not None and not (np.isfinite(scale) and scale > 0):
            raise ValueError(f"residual scale must be a positive number, got {scale!r}")
        self.base_policy, self.scale = base_policy, float(scale)
        self.gain = filter_gain(filter_s, env.control_dt)
        self._filtered: np.ndarray | None = None
        self._obs: np.ndarray | None = None
        self._episode_start = np.ones(env.num_envs, dtype=bool)  # for stateful bases (the LQG's filter)
        self._actions: np.ndarray | None = None
        self._seed: int | None = None
        self._returns = np.zeros(env.num_envs)
        self._lengths = np.zeros(env.num_envs, dtype=int)
        self.stagger_resets = bool(stagger_resets)
        self._cut_at = np.full(env.num_envs, NEVER)  # the step count at which a first episode is cut
        self._start = time.time()

    def reset(self) -> np.ndarray:
        obs, _ = self.env.reset(seed=self._seed)
        if self.stagger_resets:
            steps = np.ceil(self.env.duration / self.env.control_dt - 1e-9).astype(int)
            self._cut_at = np.random.default_rng(self._seed).integers(1, np.maximum(steps, 1) + 1)
        self._seed = None
        self._returns[:], self._lengths[:] = 0.0, 0
        self._obs = obs
        self._episode_start[:] = True
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions, dtype=np.float64).reshape(self.num_envs, 2)

    def _applied(self, actions: np.ndarray) -> np.ndarray:
        """What one env step applies: the action, or a residual's ``clip(base + scale * filtered)``."""
        if self.base_policy is None:
            return actions
        base, _ = self.base_policy.predict(self._obs, episode_start=self._episode_start, deterministic=True)
        self._filtered = low_pass(self._filtered, actions, self.gain, self._episode_start)
        self._episode_start[:] = False
        return np.clip(np.asarray(base, dtype=np.float64) + self.scale * self._filtered, -1.0, 1.0)

    def step_wait(self):
        n = self.num_envs
        rewards = np.zeros(n)
        dones, terminated, truncated, cut = (np.zeros(n, dtype=bool) for _ in range(4))
        final = np.empty_like(self._obs)
        for _ in range(self.action_repeat):
            obs, step_rewards, step_terminated, step_truncated, _ = self.env.step(self._applied(self._actions))
            live = ~dones  # sub-envs still in the episode the decision began in
            rewards[live] += step_rewards[live]
            self._returns[live] += step_rewards[live]
            self._lengths[live] += 1
            ends = live & (step_terminated | step_truncated | (self._lengths >= self._cut_at))
            final[ends] = obs[ends]
            terminated[ends] = step_terminated[ends]
            cut[ends] = ~(step_terminated | step_truncated)[ends]
            truncated[ends] = ~step_terminated[ends]
            dones |= ends
            self._obs = obs
            if dones.all():
                break
        infos: list[dict[str, Any]] = [{} for _ in range(n)]
        if dones.any():
            obs, _ = self.env.reset_sub_envs(dones)
            elapsed = round(time.time() - self._start, 6)
            for i in np.flatnonzero(dones):
                infos[i] = {
                    "terminal_observation": final[i],
                    "TimeLimit.truncated": bool(truncated[i] and not terminated[i]),
                }
                if not cut[i]:
                    infos[i]["episode"] = {"r": float(self._returns[i]), "l": int(self._lengths[i]), "t": elapsed}
            self._returns[dones], self._lengths[dones] = 0.0, 0
            self._cut_at[dones] = NEVER
            self._episode_start[dones] = True
        self._obs = obs
        return obs, rewards.astype(np.float32), dones, infos

    def seed(self, seed: int | None = None):
        self._seed = seed
        return [None if seed is None else seed + i for i in range(self.num_envs)]

    def close(self) -> None:
        self.env.close()

    def get_attr(self, attr_name: str, indices=None) -> list:
        return [getattr(self.env, attr_name)] * len(self._indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        setattr(self.env, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list:
        raise NotImplementedError(f"the batched backend has no per-sub-env method calls ({method_name!r})")

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [False] * len(self._indices(indices))

    def _indices(self, indices) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        return [indices] if isinstance(indices, int) else list(indices)


def make_batched_vec_env(
    env_id: str,
    env_kwargs: dict,
    residual: dict | None,
    n_envs: int,
    stagger_resets: bool = False,
    action_repeat: int = 1,
) -> VecEnv:
    """``crane-rl train --vec-env batched``: ``n_envs`` sub-envs of the batched backend as one SB3 ``VecEnv``
    (``stagger_resets``, ``action_repeat``: :class:`BatchedVecEnv`)."""
    spec = gym.spec(env_id)
    if spec.vector_entry_point is None:
        raise NotImplementedError(f"{env_id} has no batched backend (the v1 ids have); use subproc or dummy")
    batched = gym.make_vec(env_id, num_envs=n_envs, vectorization_mode="vector_entry_point", **env_kwargs)
    if residual is None:
        return BatchedVecEnv(batched, stagger_resets=stagger_resets, action_repeat=action_repeat)
    base = make_training_base(residual["base"], batched)
    return BatchedVecEnv(batched, base, residual["scale"], residual.get("filter_s", 0.0), stagger_resets, action_repeat)

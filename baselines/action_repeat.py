"""Action repeat: one agent decision held for K env steps, in training and in evaluation alike.

Why (issue 15's learnability checks): at the envs' 20 Hz one transition differs little from the next,
and gamma 0.99 looks about 5 s ahead against a 2 s (tower) to 8-12 s (ship) pendulum. With each decision
held for K steps the agent sees K times fewer, more distinct transitions, its discount reaches K times
further, and an off-policy learner at a fixed replay ratio does K times fewer gradient steps per env
step. Measured on the tower (results/campaign/sac_probe/action_repeat/): SAC from scratch reached about
0.69 on val at K = 1 and about 1.0 at K = 8.

The benchmark itself is not changed: the env still steps at its control rate and is scored per step.
:class:`ActionRepeat` is the training side (one ``step`` of the wrapped env runs K env steps, rewards
summed); :class:`HeldAction` is the evaluation side (a policy that renews its decision at each episode
start and every K steps after it, holding it in between), so every evaluator, batched or PyBullet,
scores the policy as it was trained. A test pins the two to the same episode.

Env steps stay the unit of a run's budget and curves; only Stable-Baselines3 counts decisions
(``model.num_timesteps``, the checkpoint file names): ``crane_rl.baselines.training`` converts.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

__all__ = ["ActionRepeat", "HeldAction", "check_action_repeat", "hold_decisions"]


def check_action_repeat(repeat: Any, where: str = "action_repeat") -> int:
    """``repeat`` as an int >= 1, or a ValueError naming ``where``."""
    if isinstance(repeat, bool) or not isinstance(repeat, (int, np.integer)) or repeat < 1:
        raise ValueError(f"{where} must be an integer >= 1 (env steps per decision), got {repeat!r}")
    return int(repeat)


class ActionRepeat(gym.Wrapper):
    """One ``step`` applies the action for ``repeat`` env steps (fewer if the episode ends first) and
    returns the last observation and info and the summed reward."""

    def __init__(self, env: gym.Env, repeat: int):
        super().__init__(env)
        self.repeat = check_action_repeat(repeat)

    def step(self, action):
        total = 0.0
        for _ in range(self.repeat):
            obs, reward, terminated, truncated, info = self.env.step(action)
            total += float(reward)
            if terminated or truncated:
                break
        return obs, total, terminated, truncated, info


class HeldAction:
    """A policy (SB3's ``predict``, on one observation or a batch) whose decision is held for ``repeat``
    steps: a new one at each episode start and every ``repeat`` steps after it, as :class:`ActionRepeat`
    trains it. The wrapped policy must be stateless (SB3's feed-forward policies). The hold's state (per
    row: steps since the decision, the held action) travels through ``predict``'s ``state`` as a
    recurrent policy's does, so the evaluators' episode loops (``episode_start``) reset it.

    ``inner`` is the wrapped policy (its ``manifest``, ``config`` and ``path`` stay readable there)."""

    def __init__(self, policy, repeat: int):
        self.inner, self.repeat = policy, check_action_repeat(repeat)

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        obs = np.asarray(obs)
        rows = obs.shape[0] if obs.ndim > 1 else 1
        since, held = (np.zeros(rows, dtype=int), None) if state is None else state
        if episode_start is not None:
            since = np.where(np.broadcast_to(np.asarray(episode_start, dtype=bool).reshape(-1), (rows,)), 0, since)
        fresh, _ = self.inner.predict(obs, deterministic=deterministic)
        fresh = np.asarray(fresh, dtype=np.float64).reshape(rows, -1)
        action = fresh if held is None else np.where((since % self.repeat == 0)[:, None], fresh, held)
        return (action if obs.ndim > 1 else action[0]), (since + 1, action)


def hold_decisions(policy, repeat: int):
    """``policy`` with its decisions held for ``repeat`` steps (:class:`HeldAction`); itself at 1."""
    return policy if check_action_repeat(repeat) == 1 else HeldAction(policy, repeat)

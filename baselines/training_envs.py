"""The environments of a training run: training envs (optionally residual) and validation episodes.

Training envs get gymnasium's RecordEpisodeStatistics (the same ``info["episode"]`` SB3 logs), so
subprocess workers never import torch; the in-process eval env gets SB3's Monitor and walks
through the validation scenarios (:func:`eval_scenarios`) in order, the same ones at every
evaluation.
"""

from __future__ import annotations

from functools import partial

import gymnasium as gym

import crane_rl
from crane_rl.baselines.action_repeat import ActionRepeat
from crane_rl.baselines.policies import make_reference
from crane_rl.baselines.residual import ResidualActionWrapper
from crane_rl.tasks.suites import Suite, available_suites, load_suite

__all__ = [
    "EVAL_SEED_BASE",
    "ScenarioSequence",
    "check_env_id",
    "eval_scenarios",
    "make_env",
    "make_vec_env",
    "val_suite",
]

#: First seed of the validation episodes (the env's own sampler, reset(seed=EVAL_SEED_BASE + i)).
EVAL_SEED_BASE = 10_000


def val_suite(env_id: str) -> Suite | None:
    """The env's frozen ``val`` suite (configs/suites/*_val.yaml), or None: the one place model
    selection's scenarios come from (it never sees the test or ood suites)."""
    for name in available_suites():
        if name.endswith("_val"):
            suite = load_suite(name)
            if suite.env_id == env_id:
                return suite
    return None


def eval_scenarios(env_id: str, n_episodes: int) -> list[dict]:
    """Reset arguments of the validation episodes, in order: ``[{"seed": ..., "options": ...}, ...]``.

    The env's :func:`val_suite`; envs without one (the deterministic ShipCraneResonance-v0) use
    seeds ``EVAL_SEED_BASE + i`` of their own reset.
    """
    if n_episodes < 0:
        raise ValueError(f"--eval-episodes must be >= 0, got {n_episodes}")
    suite = val_suite(env_id)
    if suite is not None:
        return [
            {"seed": seed, "options": {"scenario": scenario}} for scenario, seed in zip(suite.scenarios, suite.seeds)
        ][:n_episodes]
    return [{"seed": EVAL_SEED_BASE + i} for i in range(n_episodes)]


class ScenarioSequence(gym.Wrapper):
    """Resets walk through a fixed list of reset arguments; ``rewind()`` restarts the list."""

    def __init__(self, env, scenarios: list[dict]):
        super().__init__(env)
        if not scenarios:
            raise ValueError("ScenarioSequence needs at least one scenario")
        self.scenarios = [dict(s) for s in scenarios]
        self._next = 0

    def rewind(self) -> None:
        self._next = 0

    def reset(self, *, seed=None, options=None):
        spec = self.scenarios[self._next % len(self.scenarios)]
        self._next += 1
        return self.env.reset(seed=spec.get("seed"), options=spec.get("options"))


def check_env_id(env_id: str) -> None:
    if env_id not in gym.registry:
        raise ValueError(f"unknown env id {env_id!r}; crane_rl env ids are {list(crane_rl.ENV_IDS)}")


def make_env(
    env_id: str,
    env_kwargs: dict | None = None,
    residual: dict | None = None,
    scenarios: list[dict] | None = None,
    action_repeat: int = 1,
):
    """One env with episode statistics; ``residual`` = {"base": name, "scale": s[, "filter_s": tau]}; ``scenarios`` = eval resets.

    The residual's base is a built-in reference policy (``make_reference``: numpy only, so
    subprocess workers stay free of torch), evaluated on the raw observation below any normalisation.
    ``action_repeat`` > 1 (training envs only): each action is held for that many env steps around the
    residual, so the base still acts at every env step while the learned correction is held
    (``ActionRepeat``; the episode statistics stay in env steps).
    """
    if action_repeat > 1 and scenarios is not None:
        raise ValueError("action_repeat is for training envs; validations hold the policy's decisions instead")
    env = gym.make(env_id, **(env_kwargs or {}))
    if residual:
        base = make_reference(residual["base"], env)
        env = ResidualActionWrapper(env, base, scale=residual["scale"], filter_s=residual.get("filter_s", 0.0))
    if scenarios is not None:
        from stable_baselines3.common.monitor import Monitor

        env = ScenarioSequence(Monitor(env), scenarios)
    else:
        env = gym.wrappers.RecordEpisodeStatistics(env)
        if action_repeat > 1:
            env = ActionRepeat(env, action_repeat)
    return env


def make_vec_env(
    env_id: str, env_kwargs: dict, residual: dict | None, n_envs: int, vec_env: str = "subproc", action_repeat: int = 1
):
    """SubprocVecEnv for n_envs > 1 (``vec_env="dummy"``: all envs in this process), else DummyVecEnv;
    each env holds its actions for ``action_repeat`` env steps (:func:`make_env`)."""
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    fns = [partial(make_env, env_id, env_kwargs, residual, None, action_repeat) for _ in range(n_envs)]
    return SubprocVecEnv(fns) if n_envs > 1 and vec_env == "subproc" else DummyVecEnv(fns)

"""Probe (issue 15): SAC from scratch with action repeat (one decision held for K env steps).

The issue lists action repeat among the learnability checks: at the env's 20 Hz a one-step TD target
differs little from its successor, and gamma 0.99 looks about 5 s ahead against a 2 s (tower) to 8-12 s
(ship) pendulum. With K held steps per decision the agent sees K times fewer, more distinct
transitions, its discount reaches K times further, and an off-policy learner at a fixed replay ratio does
K times fewer gradient steps per env step (SAC's cost is its gradient steps: results/campaign/PLAN.md).

Without adding an option to the package, this runs ``crane-rl train`` (SAC, one PyBullet env) with
two swaps: each training env is wrapped in :class:`ActionRepeat`, and the validations score the policy
through :class:`HeldAction`, which holds each decision for K steps of the batched val suite as the
trained agent acted (so the score is the benchmark's, at 20 Hz, of the policy as trained). The budget
and the validation interval are given in env steps; ``crane-rl train`` counts agent decisions, so its
``scores.csv`` counts decisions too, and this tool writes ``scores_env_steps.csv`` beside it (env steps =
decisions x K) and prints that curve. Then the selected model (``RUN_DIR/best``) is scored on the
PyBullet val suite with its decisions held the same way (``crane_rl.evaluate_policy``; ``--score-only``:
only that, for a finished run). Weights-only export is not wired for held actions: the probe's run
folder is for its curve, not for the leaderboard.

    python tools/probe_action_repeat.py K RUN_DIR ENV_STEPS [--env crane_rl/TowerCrane-v1]
        [--eval-every ENV_STEPS] [--hyperparams FILE] [--env-kwargs JSON] [--seed N] [--score-only]
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path

import gymnasium as gym
import numpy as np

import crane_rl.baselines.training_envs as training_envs
from crane_rl import evaluate_policy
from crane_rl.baselines import TrainConfig, load_trained, train
from crane_rl.baselines.score_log import SCORE_LOG, read_scores, write_scores


class ActionRepeat(gym.Wrapper):
    """One ``step`` applies the action for ``repeat`` env steps (fewer if the episode ends first) and
    returns the last observation and info and the summed reward."""

    def __init__(self, env: gym.Env, repeat: int):
        super().__init__(env)
        if repeat < 1:
            raise ValueError(f"action repeat must be >= 1, got {repeat}")
        self.repeat = int(repeat)

    def step(self, action):
        total = 0.0
        for _ in range(self.repeat):
            obs, reward, terminated, truncated, info = self.env.step(action)
            total += float(reward)
            if terminated or truncated:
                break
        return obs, total, terminated, truncated, info


class HeldAction:
    """A stateless policy (SB3's ``predict`` on a batch of raw observations) whose decision is held for
    ``repeat`` steps: a new one at each episode start and every ``repeat`` steps after it, as
    :class:`ActionRepeat` trains it. Its ``state`` (per row: steps since the decision, the held action)
    travels through ``predict``'s ``state`` as a recurrent policy's does, so the evaluators' episode
    loops (``episode_start``) reset it."""

    def __init__(self, policy, repeat: int):
        if repeat < 1:
            raise ValueError(f"action repeat must be >= 1, got {repeat}")
        self.policy, self.repeat = policy, int(repeat)

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        obs = np.asarray(obs)
        rows = obs.shape[0] if obs.ndim > 1 else 1
        since, held = (np.zeros(rows, dtype=int), None) if state is None else state
        if episode_start is not None:
            since = np.where(np.asarray(episode_start, dtype=bool), 0, since)
        fresh, _ = self.policy.predict(obs, deterministic=deterministic)
        fresh = np.asarray(fresh, dtype=np.float64).reshape(rows, -1)
        action = fresh if held is None else np.where((since % self.repeat == 0)[:, None], fresh, held)
        return (action if obs.ndim > 1 else action[0]), (since + 1, action)


@contextmanager
def held_actions(repeat: int) -> Iterator[None]:
    """Within: ``crane-rl train``'s training envs repeat each action and its validations hold each decision
    (module docstring); the factory and the validations' policy are restored on the way out, so nothing
    else trained in this process (a test session) inherits the swap."""
    import crane_rl.baselines.callbacks as callbacks

    make_env, current_policy = training_envs.make_env, callbacks._CurrentPolicy

    def make_repeated_env(env_id, env_kwargs=None, residual=None, scenarios=None):
        env = make_env(env_id, env_kwargs, residual, scenarios)
        return env if scenarios is not None else ActionRepeat(env, repeat)

    def held_current_policy(model):
        return HeldAction(current_policy(model), repeat)

    training_envs.make_env, callbacks._CurrentPolicy = make_repeated_env, held_current_policy
    try:
        yield
    finally:
        training_envs.make_env, callbacks._CurrentPolicy = make_env, current_policy


def env_step_scores(run_dir: Path, repeat: int) -> Path:
    """``scores_env_steps.csv``: the run's ``scores.csv`` with its decisions counted as env steps."""
    rows = [replace(r, env_steps=r.env_steps * repeat) for r in read_scores(run_dir / SCORE_LOG)]
    out = run_dir / "scores_env_steps.csv"
    write_scores(out, rows)
    return out


def pybullet_val(run_dir: Path, repeat: int, env_id: str, env_kwargs: dict) -> dict:
    """The selected model's leaderboard row on the env's PyBullet val suite, its decisions held."""
    held = HeldAction(load_trained(run_dir / "best"), repeat)
    return evaluate_policy(held, training_envs.val_suite(env_id), env_kwargs=env_kwargs).summary


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("repeat", type=int)
    p.add_argument("run_dir", type=Path)
    p.add_argument("env_steps", type=int)
    p.add_argument("--env", default="crane_rl/TowerCrane-v1")
    p.add_argument("--eval-every", type=int, default=25_000, help="env steps between validations")
    p.add_argument("--hyperparams", type=Path, default=None)
    p.add_argument("--env-kwargs", type=json.loads, default={"action_mode": "target_offset"})
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--score-only", action="store_true", help="no training: score RUN_DIR/best on PyBullet val")
    args = p.parse_args(argv)
    if args.repeat < 1:
        p.error(f"K must be >= 1, got {args.repeat}")
    if not args.score_only:
        _train(args)
    row = pybullet_val(args.run_dir, args.repeat, args.env, args.env_kwargs)
    print(
        f"selected model on PyBullet {row['suite']}: IQM {row['iqm_score']:.4f} [{row['ci_low']:.4f}, "
        f"{row['ci_high']:.4f}], {row['n_failed']} of {row['n_episodes']} failed, "
        f"{row['median_sign_changes_per_s']:.2f} sign changes per s"
    )


def _train(args: argparse.Namespace) -> None:
    decisions = args.env_steps // args.repeat
    config = TrainConfig(
        algo="sac",
        env_id=args.env,
        seed=args.seed,
        n_envs=1,
        vec_env="dummy",
        timesteps=decisions,
        eval_freq=max(1, args.eval_every // args.repeat),
        checkpoint_freq=max(1, args.eval_every // args.repeat),
        run_dir=args.run_dir,
        hyperparams=args.hyperparams,
        env_kwargs=args.env_kwargs,
        verbose=0,
    )
    with held_actions(args.repeat):
        train(config)
    out = env_step_scores(args.run_dir, args.repeat)
    for row in read_scores(out):
        print(f"{row.env_steps:>8} env steps  IQM v1 val score {row.iqm_score:.4f}  ({row.wall_s:.0f} s)")


if __name__ == "__main__":
    main()

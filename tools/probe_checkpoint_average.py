"""Probe: the average of a run's checkpoints' weights, scored on a val suite beside the checkpoints.

    python tools/probe_checkpoint_average.py ship_v1_val RUN_DIR FIRST_STEP LAST_STEP [EVERY]

PPO's val score swings by 0.1-0.3 between validations late in training (results/campaign/PLAN.md):
the policy's iterates wander rather than settle. Averaging the iterates
(Polyak-Ruppert tail averaging; in deep learning "stochastic weight averaging", Izmailov et al. 2018)
is the classic remedy for such noise. This averages the policy network's parameters of every
checkpoint from FIRST_STEP to LAST_STEP (every EVERY-th one, default all) and normalises the
observations with the last checkpoint's VecNormalize statistics (the running mean and variance move
little late in training; the probe prints how much). It prints the IQM v1 score of each checkpoint
and of the average on the suite (batched backend, the training's model selection). A probe, not a
leaderboard entry: it reads pickled checkpoints, so use it on your own runs only. FIRST_STEP and
LAST_STEP count env steps; a run trained with action repeat is scored with its decisions held.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import yaml

import crane_rl  # noqa: F401  (registers the ids)
from crane_rl.baselines.action_repeat import check_action_repeat, hold_decisions
from crane_rl.baselines.loading import TrainedPolicy, load_run_files, run_env_kwargs
from crane_rl.baselines.runfiles import checkpoints
from crane_rl.baselines.suite_score import SuiteScorer


def _action_repeat(run_dir: Path) -> int:
    """The run's env steps per decision (its config.yaml; absent: 1): its checkpoints count decisions."""
    config = yaml.safe_load((run_dir / "config.yaml").read_text()) or {}
    return check_action_repeat(config.get("action_repeat", 1), where=f"{run_dir}/config.yaml action_repeat")


def _window(run_dir: Path, first: int, last: int, every: int, repeat: int = 1) -> list[Path]:
    found = ((steps * repeat, path) for steps, path in checkpoints(run_dir))
    chosen = sorted((steps, path) for steps, path in found if first <= steps <= last)[::every]
    if not chosen:
        raise SystemExit(f"no checkpoint of {run_dir} between {first} and {last} env steps")
    return [path for _, path in chosen]


def average_policy(paths: list[Path]) -> TrainedPolicy:
    """The checkpoints' mean parameters (every float tensor of the policy) with the last one's
    normalisation (none when the run trained without VecNormalize)."""
    import torch  # a heavy import, only where the weights are averaged

    loaded = [load_run_files(path) for path in paths]
    model, vec_normalize, config, path = loaded[-1]
    states = [m.policy.state_dict() for m, *_ in loaded]
    mean = {
        key: torch.stack([s[key] for s in states]).mean(0) if value.is_floating_point() else value
        for key, value in states[-1].items()
    }
    model.policy.load_state_dict(mean)
    if vec_normalize is not None:
        first_rms = loaded[0][1].obs_rms
        drift = np.abs(vec_normalize.obs_rms.mean - first_rms.mean) / np.sqrt(first_rms.var + 1e-8)
        print(f"obs mean drift over the window, in first-checkpoint std units: max {drift.max():.3f}")
    return TrainedPolicy(model, vec_normalize, config, path)


def main(suite: str, run_dir: str, first: int, last: int, every: int = 1) -> None:
    run = Path(run_dir)
    scorer = SuiteScorer(suite, env_kwargs=run_env_kwargs(run))
    env = scorer.make_env()
    repeat = _action_repeat(run)
    paths = _window(run, first, last, every, repeat)
    print(f"| policy | IQM v1 score on {suite} |\n|---|---|")
    for path in paths:
        model, vec_normalize, config, _ = load_run_files(path)
        policy = hold_decisions(TrainedPolicy(model, vec_normalize, config), repeat)
        print(f"| {path.name} | {scorer.score(policy, env).iqm_score:.4f} |")
    average = hold_decisions(average_policy(paths), repeat)
    print(f"| mean of {len(paths)} | {scorer.score(average, env).iqm_score:.4f} |")
    env.close()


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), *(int(a) for a in sys.argv[5:]))

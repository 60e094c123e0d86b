"""Learnability checks before the campaign's big runs (issue 15): short, measured, one factor at a time.

Why: a multi-hour run is wasted if the horizon (gamma), the exploration scale (log_std_init), the
observation normalisation or the action mode keeps the learner from improving at all. Each variant
here is one short ``crane-rl train`` run on TowerCrane-v1 (batched backend where it applies),
selected and logged by the v1 score on tower_v1_val (``scores.csv``), so the figures are in the
benchmark's own score: 1.0 is DPF, the residual runs start from it.

Usage (from the repository root; resumable: finished variants are skipped, unfinished ones resume
from their last checkpoint)::

    nice -n 15 python tools/learnability.py [--timesteps 100000] [--seed 0] [--only NAME ...]

Writes runs/learnability/<variant>/TowerCrane-v1/seed<N>/ (git-ignored; the layout ``crane-rl curves
--runs runs/learnability`` reads) and results/campaign/learnability.md.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

from crane_rl.baselines import TrainConfig, train
from crane_rl.baselines.score_log import SCORE_LOG, read_scores, read_selection
from crane_rl.util.atomic import write_file

ENV = "crane_rl/TowerCrane-v1"
RUNS = Path("runs/learnability")
OUT = Path("results/campaign/learnability.md")
#: the shared settings: 8 batched envs x 256 steps per rollout (2048), so 1e5 steps are ~49 updates
COMMON = {"n_steps": 256, "batch_size": 256}
#: residual PPO on (filtered, v1) DPF: the exploration scale first (the packaged entry's log_std_init 0,
#: then -1 and -2.5), then one factor at a time from log_std_init -2.5
LOGSTD = "dict(net_arch=[64, 64], log_std_init={})"
RESIDUAL = {
    "residual-default": {},
    "residual-logstd-1": {"policy_kwargs": LOGSTD.format(-1.0)},
    "residual-logstd-2.5": {"policy_kwargs": LOGSTD.format(-2.5)},
    "residual-logstd-2.5-gamma0.995": {"policy_kwargs": LOGSTD.format(-2.5), "gamma": 0.995},
    "residual-logstd-2.5-gamma0.998": {"policy_kwargs": LOGSTD.format(-2.5), "gamma": 0.998},
    "residual-logstd-2.5-lr3e-5": {"policy_kwargs": LOGSTD.format(-2.5), "learning_rate": 3e-5},
    "residual-logstd-2.5-no-obs-norm": {
        "policy_kwargs": LOGSTD.format(-2.5),
        "normalize": "{'norm_obs': False, 'norm_reward': True}",
    },
}
#: PPO from scratch, the two action modes (target_offset on PyBullet envs, as the committed table was run)
FROM_SCRATCH = {
    "scratch-rate": {"action_mode": "rate"},
    "scratch-target-offset": {"action_mode": "target_offset"},
}


def configs(timesteps: int, seed: int) -> dict[str, TrainConfig]:
    """Every variant's TrainConfig."""
    common = dict(
        algo="ppo", env_id=ENV, seed=seed, timesteps=timesteps, n_envs=8, eval_freq=timesteps // 10, verbose=0
    )
    out = {
        name: TrainConfig(
            **common,
            residual=True,
            residual_base="dpf",
            vec_env="batched",
            params={**COMMON, **params},
            run_dir=RUNS / name / "TowerCrane-v1" / f"seed{seed}",
        )
        for name, params in RESIDUAL.items()
    }
    for name, env_kwargs in FROM_SCRATCH.items():
        batched = env_kwargs["action_mode"] == "rate"
        out[name] = TrainConfig(
            **common,
            vec_env="batched" if batched else "dummy",
            params={**COMMON, "policy_kwargs": LOGSTD.format(-1.0)},
            env_kwargs={} if batched else env_kwargs,
            run_dir=RUNS / name / "TowerCrane-v1" / f"seed{seed}",
        )
    return out


def run(config: TrainConfig) -> None:
    """Train (or resume, or skip when finished) one variant."""
    run_dir = config.resolved_run_dir
    if (run_dir / "model.zip").exists():
        return
    resume = any((run_dir / "checkpoints").glob("model_*_steps.zip"))
    print(f"learnability: {run_dir} ({'resume' if resume else 'start'})", flush=True)
    train(dataclasses.replace(config, resume=resume))


def report(variants: dict[str, TrainConfig], command: str) -> str:
    """The markdown table of every variant that has a score log."""
    lines = [
        "# Learnability checks (issue 15), TowerCrane-v1",
        "",
        f"Produced by `{command}` (tools/learnability.py; one seed each, so differences of a few",
        "hundredths are within seed noise). Score: IQM benchmark-v1 score on all 64 scenarios of",
        "tower_v1_val (0 = operator only, 1 = DPF), the deterministic policy, on the batched backend",
        "(target_offset trains on PyBullet envs). Residual runs: PPO on v1 (filtered) DPF,",
        "scale 0.5, 8 envs x 256 steps per rollout, batch 256, 10 epochs; everything else as",
        "configs/hyperparams/ppo.yaml (log_std_init 0). From scratch: the same with log_std_init -1.",
        "`wall s` includes the validations and",
        "depends on the machine's load. Curves: `crane-rl curves --runs runs/learnability --out",
        "results/campaign/learnability_curves`.",
        "",
        "| variant | change | env steps | score at 0 | best score (at step) | last score | wall s |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, config in variants.items():
        rows = read_scores(config.resolved_run_dir / SCORE_LOG)
        if not rows:
            continue
        selection = read_selection(config.resolved_run_dir / "best") or {}
        change = {**RESIDUAL, **FROM_SCRATCH}[name] or "-"
        lines.append(
            f"| {name} | `{change}` | {rows[-1].env_steps} | {rows[0].iqm_score:.4f} | "
            f"{selection.get('iqm_score', float('nan')):.4f} ({selection.get('num_timesteps', '-')}) | "
            f"{rows[-1].iqm_score:.4f} | {rows[-1].wall_s:.0f} |"
        )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--timesteps", type=int, default=100_000)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--only", nargs="+", help="run only these variants (the report lists every finished one)")
    args = p.parse_args(argv)
    variants = configs(args.timesteps, args.seed)
    unknown = sorted(set(args.only or ()) - set(variants))
    if unknown:
        p.error(f"unknown variant(s) {unknown}; variants are {list(variants)}")
    command = "python tools/learnability.py" + (f" --timesteps {args.timesteps}" if args.timesteps != 100_000 else "")
    for name, config in variants.items():
        if args.only and name not in args.only:
            continue
        run(config)
        write_file(OUT, report(variants, command))  # after every variant: a kill keeps the finished rows
    print(f"learnability: wrote {OUT}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

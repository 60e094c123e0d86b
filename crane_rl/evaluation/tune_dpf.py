"""Tune DPF on the train and val suites only: ``crane-rl tune-dpf --crane {ship,tower}``.

A grid over the gain k (both planes) and the delay as a fraction of the measured cable's period
(``delay_fraction``, so one setting fits every cable length; the thesis fixes the delay in
seconds for one cable). The objective is the leaderboard's score metric (RMS sway, lower is
better) averaged over the val suite plus scenarios drawn from the training sampler; the test and
ood suites are never touched. The winner goes to ``configs/dpf_tuned.yaml`` (what
``make_policy("dpf-tuned", env)`` loads) and the whole grid to ``results/dpf_tuning/<crane>.csv``.
"""

from __future__ import annotations

import argparse
import itertools
import os
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym
import numpy as np
import pandas as pd
import yaml

from crane_rl.baselines.policies import DPFPolicy
from crane_rl.control.gains import DPFGains, load_dpf_entry
from crane_rl.envs.cranes import crane_spec
from crane_rl.evaluation.evaluate import run_episode
from crane_rl.scoring.metrics import SCORE_METRIC
from crane_rl.tasks.suites import load_suite


@dataclass(frozen=True)
class TuningGrid:
    """How one crane is tuned: training-sampler draws added to its val suite, and the grid."""

    train_n: int
    k: tuple[float, ...]
    fraction: tuple[float, ...]


#: The crane facts (env id, gain sets, suites, sampler) come from ``crane_rl.envs.cranes``.
GRIDS = {
    "ship": TuningGrid(train_n=4, k=(0.1, 0.2, 0.3), fraction=(0.22, 0.28)),
    "tower": TuningGrid(train_n=16, k=(0.2, 0.3, 0.4, 0.5, 0.6), fraction=(0.22, 0.25, 0.28, 0.31, 0.34)),
}
#: Seed of the training-distribution draws used for tuning (disjoint from the suites' seeds).
TRAIN_SEED = 7_000_000
#: Written in the source tree: run ``crane-rl tune-dpf`` from the repository root (the installed
#: package reads its copy through importlib.resources, see ``make_policy("dpf-tuned")``).
TUNED_FILE = Path("configs") / "dpf_tuned.yaml"


def tuning_scenarios(crane: str) -> list[tuple[dict, int]]:
    """(scenario, seed) pairs: the val suite plus draws from the training sampler."""
    spec = crane_spec(crane)
    val = load_suite(spec.suites.val)
    pairs = list(zip(val.scenarios, val.seeds))
    rng = np.random.default_rng(TRAIN_SEED)
    for i in range(GRIDS[crane].train_n):
        scenario = spec.sample_scenario(rng, scenario_id=f"{crane}_tune-{i:03d}")
        pairs.append((scenario.to_dict(), TRAIN_SEED + i))
    return pairs


def tune(crane: str, k_grid=None, fraction_grid=None) -> pd.DataFrame:
    """Evaluate every grid point on the tuning scenarios; one row per (k, fraction)."""
    spec, grid = crane_spec(crane), GRIDS[crane]
    env = gym.make(spec.env_id)
    base_gains, tracking, _ = load_dpf_entry(spec.dpf_gains)
    pairs = tuning_scenarios(crane)
    rows = []
    for k, fraction in itertools.product(k_grid or grid.k, fraction_grid or grid.fraction):
        gains = DPFGains(k_in=k, k_out=k, tau_in=base_gains.tau_in, tau_out=base_gains.tau_out)
        policy = DPFPolicy(env, gains=gains, tracking=tracking, delay_fraction=fraction)
        values = [run_episode(env, policy, scenario, seed)[SCORE_METRIC] for scenario, seed in pairs]
        rows.append(
            {
                "k": k,
                "delay_fraction": fraction,
                SCORE_METRIC: float(np.mean(values)),
                "worst": float(np.max(values)),
                "episodes": len(values),
            }
        )
        print(f"{crane}: k={k:.2f} delay={fraction:.2f} T -> mean {SCORE_METRIC} {rows[-1][SCORE_METRIC]:.4f}")
    env.close()
    return pd.DataFrame(rows)


def write_tuned(crane: str, table: pd.DataFrame, out_dir: Path = Path("results/dpf_tuning")) -> dict:
    """Store the grid and write the best point into configs/dpf_tuned.yaml (atomically)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    table.to_csv(out_dir / f"{crane}.csv", index=False)
    best = table.sort_values(SCORE_METRIC).iloc[0]
    spec = crane_spec(crane)
    nominal, tracking, _ = load_dpf_entry(spec.dpf_gains)
    data = yaml.safe_load(TUNED_FILE.read_text()) if TUNED_FILE.exists() else {}
    # the measurement filter is chosen by measurement under noise (results/dpf_filter), not tuned here
    half_width = data.get(spec.tuned_gains, {}).get("filter_half_width_s", nominal.filter_half_width_s)
    data[spec.tuned_gains] = {
        "description": f"DPF tuned on {spec.suites.val} + {GRIDS[crane].train_n} train-sampler scenarios "
        f"(crane-rl tune-dpf --crane {crane}); mean {SCORE_METRIC} {best[SCORE_METRIC]:.4f}",
        "k_in": float(best["k"]),
        "k_out": float(best["k"]),
        "tau_in": float(nominal.tau_in),
        "tau_out": float(nominal.tau_out),
        "filter_half_width_s": float(half_width),
        "delay_fraction": float(best["delay_fraction"]),
        "tracking": {
            "kp": list(tracking.kp),
            "feedforward": tracking.feedforward,
            "brake_fraction": tracking.brake_fraction,
            "lead_s": tracking.lead_s,
        },
    }
    tmp = TUNED_FILE.with_suffix(".yaml.tmp")
    tmp.write_text(
        "# DPF gains tuned on the train and val suites only (never test/ood). Written by\n"
        "# `crane-rl tune-dpf`; delays are delay_fraction x the measured cable's period\n"
        "# (tau_in/tau_out are unused then and kept at the thesis's values).\n" + yaml.safe_dump(data, sort_keys=False)
    )
    os.replace(tmp, TUNED_FILE)
    return data[spec.tuned_gains]


def add_tune_parser(subparsers) -> None:
    p = subparsers.add_parser("tune-dpf", help="tune DPF gain and delay on the train and val suites")
    p.add_argument("--crane", choices=sorted(GRIDS), required=True)
    p.set_defaults(func=_run_cli)


def _run_cli(args: argparse.Namespace) -> int:
    table = tune(args.crane)
    best = write_tuned(args.crane, table)
    print(f"best: k = {best['k_in']}, delay = {best['delay_fraction']} T -> {TUNED_FILE}")
    return 0

"""Tune DPF on the train and val suites only: ``crane-rl tune-dpf --crane {ship,tower}``.

A grid over the gain k (both planes) and the delay as a fraction of the measured cable's period
(``delay_fraction``, so one setting fits every cable length; the thesis fixes the delay in
seconds for one cable), with the thesis gain set's measurement filter. The objective is benchmark
v1's score (:mod:`crane_rl.scoring.metrics_v1`): on the tuning scenarios (the v1 val suite plus
draws from the training sampler) the zero policy and DPF with the thesis's gains are the 0 and 1,
an episode that abandons the operator's target scores at most 0, and a grid point's objective is
the IQM of its per-episode scores (the mean of v0's tuning was dominated by one sway-limit
episode). So a tuned controller cannot win by neglecting the target. The test, ood and robust
suites are never touched. The winner goes to ``configs/dpf_tuned.yaml`` under the crane's v1 gain
set (what ``make_policy("dpf-tuned", env)`` loads on the v1 envs; the v0 entries stay as v0 tuned
them) and the whole grid to ``results/v1/dpf_tuning/<crane>.csv``.
"""

from __future__ import annotations

import argparse
import itertools
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym
import numpy as np
import pandas as pd
import yaml

from crane_rl.baselines.policies import DPFPolicy, ZeroPolicy
from crane_rl.control.gains import DPFGains, load_dpf_entry
from crane_rl.envs.cranes import crane_spec
from crane_rl.evaluation.evaluate import run_episode
from crane_rl.scoring import metrics as metrics_v0
from crane_rl.scoring import metrics_v1, stats
from crane_rl.tasks.suites import load_suite
from crane_rl.util.atomic import write_file
from crane_rl.util.commands import add_command

#: the benchmark version tuned here (its env, suites, score and gain-set name)
VERSION = 1


@dataclass(frozen=True)
class TuningGrid:
    """How one crane is tuned: training-sampler draws added to its val suite, and the grid."""

    train_n: int
    k: tuple[float, ...]
    fraction: tuple[float, ...]


#: The crane facts (env id, gain sets, suites, sampler) come from ``crane_rl.envs.cranes``.
GRIDS = {
    "ship": TuningGrid(train_n=8, k=(0.1, 0.2, 0.3), fraction=(0.22, 0.25, 0.28)),
    "tower": TuningGrid(train_n=32, k=(0.2, 0.3, 0.4, 0.5, 0.6), fraction=(0.22, 0.25, 0.28, 0.31, 0.34)),
}
#: Seed of the training-distribution draws used for tuning (disjoint from the suites' seeds).
TRAIN_SEED = 7_000_000
#: Written in the source tree: run ``crane-rl tune-dpf`` from the repository root (the installed
#: package reads its copy through importlib.resources, see ``make_policy("dpf-tuned")``).
TUNED_FILE = Path("configs") / "dpf_tuned.yaml"


def tuning_scenarios(crane: str) -> list[tuple[dict, int]]:
    """(scenario, seed) pairs: the v1 val suite plus draws from the training sampler."""
    spec = crane_spec(crane)
    val = load_suite(spec.suites_for(VERSION).val)
    pairs = list(zip(val.scenarios, val.seeds))
    rng = np.random.default_rng(TRAIN_SEED)
    for i in range(GRIDS[crane].train_n):
        scenario = spec.sample_scenario(rng, scenario_id=f"{crane}_tune-{i:03d}")
        pairs.append((scenario.to_dict(), TRAIN_SEED + i))
    return pairs


def _episodes(env, policy, pairs) -> tuple[np.ndarray, np.ndarray]:
    """(score metric S, tracking RMS) of ``policy`` on every tuning scenario."""
    rows = [run_episode(env, policy, scenario, seed, metrics=metrics_v1) for scenario, seed in pairs]
    return (
        np.array([r[metrics_v1.SCORE_METRIC] for r in rows]),
        np.array([r["tracking_rms_m"] for r in rows]),
    )


def tune(crane: str, k_grid=None, fraction_grid=None) -> pd.DataFrame:
    """Score every grid point on the tuning scenarios; one row per (k, fraction)."""
    spec, grid = crane_spec(crane), GRIDS[crane]
    env = gym.make(spec.env_id_for(VERSION))
    base_gains, tracking, _ = load_dpf_entry(spec.dpf_gains)
    pairs = tuning_scenarios(crane)
    s_zero, track_zero = _episodes(env, ZeroPolicy(), pairs)
    s_dpf, _ = _episodes(env, DPFPolicy(env), pairs)
    gap = metrics_v0.reference_gap(s_zero, s_dpf)
    rows = []
    for k, fraction in itertools.product(k_grid or grid.k, fraction_grid or grid.fraction):
        gains = DPFGains(
            k_in=k,
            k_out=k,
            tau_in=base_gains.tau_in,
            tau_out=base_gains.tau_out,
            filter_half_width_s=base_gains.filter_half_width_s,
        )
        s, track = _episodes(env, DPFPolicy(env, gains=gains, tracking=tracking, delay_fraction=fraction), pairs)
        failed = metrics_v1.tracking_failed(track, track_zero, crane)
        scores = metrics_v1.scores(s, s_zero, gap, failed)
        rows.append(
            {
                "k": k,
                "delay_fraction": fraction,
                "iqm_score": float(stats.iqm(scores)),
                "mean_score": float(np.mean(scores)),
                "failed": int(failed.sum()),
                "mean_rms_sway_deg": float(np.mean(s)),
                "episodes": len(pairs),
            }
        )
        print(f"{crane}: k={k:.2f} delay={fraction:.2f} T -> IQM v1 score {rows[-1]['iqm_score']:.4f}")
    env.close()
    return pd.DataFrame(rows)


def write_tuned(crane: str, table: pd.DataFrame, out_dir: Path = Path("results/v1/dpf_tuning")) -> dict:
    """Store the grid and write the best point into configs/dpf_tuned.yaml (atomically)."""
    write_file(out_dir / f"{crane}.csv", table.to_csv(index=False))
    best = table.sort_values(["iqm_score", "mean_score"], ascending=False).iloc[0]
    spec = crane_spec(crane)
    nominal, tracking, _ = load_dpf_entry(spec.dpf_gains)
    data = yaml.safe_load(TUNED_FILE.read_text()) if TUNED_FILE.exists() else {}
    name = spec.tuned_gains_for(VERSION)
    data[name] = {
        "description": f"DPF tuned for benchmark v{VERSION} on {spec.suites_for(VERSION).val} + {GRIDS[crane].train_n} "
        f"train-sampler scenarios (crane-rl tune-dpf --crane {crane}); IQM v1 score {best['iqm_score']:.4f}",
        "k_in": float(best["k"]),
        "k_out": float(best["k"]),
        "tau_in": float(nominal.tau_in),
        "tau_out": float(nominal.tau_out),
        "filter_half_width_s": float(nominal.filter_half_width_s),
        "delay_fraction": float(best["delay_fraction"]),
        "tracking": {
            "kp": list(tracking.kp),
            "feedforward": tracking.feedforward,
            "brake_fraction": tracking.brake_fraction,
            "lead_s": tracking.lead_s,
        },
    }
    write_file(
        TUNED_FILE,
        "# DPF gains tuned on the train and val suites only (never test/ood/robust). Written by\n"
        "# `crane-rl tune-dpf`; delays are delay_fraction x the measured cable's period\n"
        "# (tau_in/tau_out are unused then and kept at the thesis's values). <crane>_crane: tuned for\n"
        "# benchmark v0 (unfiltered, mean RMS sway); <crane>_crane_v1: for v1 (filtered, IQM v1 score).\n"
        + yaml.safe_dump(data, sort_keys=False),
    )
    return data[name]


def add_tune_parser(subparsers) -> None:
    p = add_command(subparsers, "tune-dpf", help="tune DPF gain and delay on the train and val suites", doc=__doc__)
    p.add_argument("--crane", choices=sorted(GRIDS), required=True)
    p.set_defaults(func=_run_cli)


def _run_cli(args: argparse.Namespace) -> int:
    table = tune(args.crane)
    best = write_tuned(args.crane, table)
    print(f"best: k = {best['k_in']}, delay = {best['delay_fraction']} T -> {TUNED_FILE}")
    return 0

"""Tune the model-based references on the val suite and training draws only: ``crane-rl tune-model-based``.

As ``crane-rl tune-dpf`` tunes DPF: the objective is benchmark v1's score (IQM of the per-episode
scores; zero and DPF with the thesis's gains are the 0 and 1 on the same scenarios, an episode that
abandons the operator's target scores at most 0), on the v1 val suite plus draws from the
training sampler (``crane_rl.evaluation.tune_dpf.tuning_scenarios``). Test, ood and robust are
never touched. The grid is over the LQR's stage-cost weights (``tracking``, ``accel``; the sway
weight is the unit); the winner is the best IQM among the points that fail at most 1% of the
episodes (:data:`MAX_FAILED_FRACTION`: the IQM alone would accept a fifth of them failed), scored with the LQG controller on the batched backend
(``crane_rl.baselines.suite_score``, pinned to PyBullet); the MPC shares the winning weights (its
terminal cost is the LQR's cost-to-go, so the two optimise the same cost), and its horizon is
scored on the same scenarios for each of the crane's candidate horizons. The winners go to
``configs/model_based.yaml``, every grid point to ``results/v1/model_based/tuning_<crane>.csv``.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import time
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from crane_rl.baselines.model_based import make_model_based
from crane_rl.baselines.suite_score import SuiteScorer
from crane_rl.control.model_settings import SETTINGS_FILE, MPCSettings, load_model_based_settings
from crane_rl.control.sway_model import SwayWeights
from crane_rl.envs.cranes import crane_spec
from crane_rl.evaluation.tune_dpf import VERSION, tuning_scenarios
from crane_rl.scoring import metrics_v1
from crane_rl.tasks.suites import load_suite
from crane_rl.util.atomic import write_file
from crane_rl.util.commands import add_command

__all__ = ["GRIDS", "tune"]

#: per crane: the weight grid (tracking x accel) and the MPC horizons (horizon_s, knots) tried. The
#: ship's grid is small for time (a ship point costs ~7 min on the shared 2-core machine): a first scan
#: of tracking 1-10 x accel 3-30 on 32 val scenarios put every point within 1.35-1.40 IQM; its one
#: horizon, 6 s, is about half the shortest training pendulum period (7.8 s, 15 m cable)
GRIDS = {
    "ship": {"tracking": (3.0, 10.0), "accel": (3.0, 10.0), "horizons": ((6.0, 20),)},
    "tower": {"tracking": (0.3, 1.0, 3.0, 10.0), "accel": (1.0, 3.0, 10.0, 30.0), "horizons": ((1.0, 10), (2.0, 20))},
}
#: the IQM trims a quarter of the episodes at each end, so a point that fails the operator's job on up
#: to a fifth of them can still top it: a reference must not (tower val: tracking 0.3 failed 20 of 96)
MAX_FAILED_FRACTION = 0.01
SOURCE_FILE = Path("configs") / SETTINGS_FILE
RESULTS = Path("results") / "v1" / "model_based"


def _scorer(crane: str) -> SuiteScorer:
    """The scorer over the tuning scenarios (the v1 val suite plus training-sampler draws)."""
    val = load_suite(crane_spec(crane).suites_for(VERSION).val)
    pairs = tuning_scenarios(crane)
    suite = dataclasses.replace(val, scenarios=tuple(s for s, _ in pairs), seeds=tuple(int(seed) for _, seed in pairs))
    return SuiteScorer(suite)


def _row(scorer: SuiteScorer, result, **fields) -> dict:
    episodes = result.episodes
    tracking = np.array([e["tracking_rms_m"] for e in episodes])
    return {
        **fields,
        "iqm_score": result.iqm_score,
        "mean_score": float(np.mean(result.scores)),
        "failed": int(metrics_v1.tracking_failed(tracking, scorer.track_zero, scorer.suite.crane).sum()),
        "mean_rms_sway_deg": float(np.mean([e["rms_sway_deg"] for e in episodes])),
        "mean_tracking_rms_m": float(np.mean([e["tracking_rms_m"] for e in episodes])),
        "saturation": float(np.mean([e["saturation"] for e in episodes])),
        "sign_changes_per_s": float(np.mean([e["sign_changes_per_s"] for e in episodes])),
        "episodes": len(episodes),
    }


def _best(table: pd.DataFrame) -> pd.Series:
    """The best grid point: the highest IQM score among those that fail the operator's job on at most
    :data:`MAX_FAILED_FRACTION` of the episodes (all of them if none does)."""
    allowed = table[table["failed"] <= np.ceil(MAX_FAILED_FRACTION * table["episodes"])]
    return (allowed if len(allowed) else table).sort_values(["iqm_score", "mean_score"], ascending=False).iloc[0]


def tune(crane: str) -> tuple[pd.DataFrame, dict]:
    """Score the weight grid (LQG) and then the horizons (MPC with the best weights)."""
    grid = GRIDS[crane]
    scorer = _scorer(crane)
    env = scorer.make_env()
    rows = []
    try:
        for tracking, accel in itertools.product(grid["tracking"], grid["accel"]):
            weights = SwayWeights(tracking=tracking, accel=accel)
            started = time.perf_counter()
            result = scorer.score(make_model_based("lqr", env, weights=weights), env)
            rows.append(
                _row(scorer, result, policy="lqr", tracking=tracking, accel=accel, horizon_s=np.nan, knots=np.nan)
            )
            print(
                f"{crane} lqr tracking={tracking:g} accel={accel:g}: IQM {rows[-1]['iqm_score']:.4f} "
                f"({time.perf_counter() - started:.0f} s)",
                flush=True,
            )
        lqr = _best(pd.DataFrame(rows))
        weights = SwayWeights(tracking=float(lqr["tracking"]), accel=float(lqr["accel"]))
        for horizon_s, knots in grid["horizons"]:
            mpc = MPCSettings(horizon_s=horizon_s, knots=knots)
            started = time.perf_counter()
            result = scorer.score(make_model_based("mpc", env, weights=weights, mpc=mpc), env)
            rows.append(
                _row(
                    scorer,
                    result,
                    policy="mpc",
                    tracking=weights.tracking,
                    accel=weights.accel,
                    horizon_s=horizon_s,
                    knots=knots,
                )
            )
            print(
                f"{crane} mpc horizon={horizon_s:g} s / {knots}: IQM {rows[-1]['iqm_score']:.4f} "
                f"({time.perf_counter() - started:.0f} s)",
                flush=True,
            )
    finally:
        env.close()
    table = pd.DataFrame(rows)
    best_mpc = _best(table[table.policy == "mpc"])
    return table, {"weights": weights, "mpc": MPCSettings(float(best_mpc["horizon_s"]), int(best_mpc["knots"]))}


def write_tuned(crane: str, table: pd.DataFrame, best: dict, out_dir: Path = RESULTS) -> None:
    """The grid to ``results/``, the winners into ``configs/model_based.yaml`` (both atomically)."""
    write_file(out_dir / f"tuning_{crane}.csv", table.to_csv(index=False, float_format="%.5g"))
    data = yaml.safe_load(SOURCE_FILE.read_text())
    block = data[crane]
    block["weights"] = {k: float(v) for k, v in dataclasses.asdict(best["weights"]).items()}
    block["mpc"] = dataclasses.asdict(best["mpc"])
    header = "".join(line + "\n" for line in SOURCE_FILE.read_text().splitlines() if line.startswith("#"))
    write_file(SOURCE_FILE, header + yaml.safe_dump(data, sort_keys=False, default_flow_style=None))


def add_tune_model_based_parser(subparsers) -> None:
    p = add_command(
        subparsers, "tune-model-based", help="tune LQG/MPC weights and horizon on the val suite", doc=__doc__
    )
    p.add_argument("--crane", choices=sorted(GRIDS), required=True)
    p.set_defaults(func=_run_cli)


def _run_cli(args: argparse.Namespace) -> int:
    table, best = tune(args.crane)
    write_tuned(args.crane, table, best)
    print(f"best: {best['weights']}, {best['mpc']} -> {SOURCE_FILE}")
    load_model_based_settings(args.crane)  # the written file reads back
    return 0

"""Re-run one recorded leaderboard episode and print how far each metric is from its recorded value.

    python tools/rerun_episode.py RUN_JSON SCENARIO_ID

``crane-rl leaderboard --verify`` refuses a run whose re-run episodes differ from its CSV by more than
``REPRODUCE_RTOL`` and names the first such episode; this prints every metric of that episode, re-run
and recorded, with their relative difference. It uses only what every crane-rl since the first v1 rows
has (``make_policy``, ``run_episode``, ``load_suite``, ``metric_module``), so the same file can re-run
the episode with the code of the row's own commit: check that commit out in a worktree and run this
file with an interpreter that imports crane_rl from there (results/v1/verify_cause_2026-12-24.md does
it). The same code on two machines telling apart from two code versions on one is what separates a
machine's floating-point from a change to the episode code.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path

import gymnasium as gym

import crane_rl
from crane_rl.baselines import make_policy
from crane_rl.evaluation.evaluate import run_episode
from crane_rl.scoring.versions import metric_module
from crane_rl.tasks.suites import load_suite

try:
    from crane_rl.baselines.factory import policy_env_kwargs
except ImportError:  # a crane-rl from before the action modes: every model acts in the default one

    def policy_env_kwargs(name: str) -> dict:
        return {}


def rerun(summary_path: Path, scenario_id: str) -> list[tuple[str, float, float, float]]:
    """(metric, re-run, recorded, relative difference) of every metric of the episode."""
    summary = json.loads(summary_path.read_text())
    rows = list(csv.DictReader(summary_path.with_suffix(".csv").open()))
    recorded = next((r for r in rows if r.get("scenario_id") == scenario_id), None)
    if recorded is None:
        raise SystemExit(f"{summary_path.with_suffix('.csv')} has no episode {scenario_id!r}")
    spec = load_suite(summary["suite"])
    i = list(spec.scenario_ids).index(scenario_id)
    env = gym.make(spec.env_id, **policy_env_kwargs(summary["policy"]))  # a model's recorded action mode
    try:
        metrics = metric_module(spec.env_id)
        policy = make_policy(summary["policy"], env)
        again = run_episode(env, policy, spec.scenarios[i], spec.seeds[i], summary["policy"], metrics)
    finally:
        env.close()
    out = []
    for name in metrics.METRIC_NAMES:
        x, y = float(again[name]), float(recorded[name])
        rel = 0.0 if x == y or (math.isnan(x) and math.isnan(y)) else abs(x - y) / max(abs(y), 1e-300)
        out.append((name, x, y, rel))
    return out


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run_json", type=Path, help="a leaderboard row's summary (its CSV beside it)")
    p.add_argument("scenario_id")
    args = p.parse_args(argv)
    print(f"crane_rl from {Path(crane_rl.__file__).parent}")
    print("| metric | re-run | recorded | relative difference |\n|---|---|---|---|")
    for name, x, y, rel in rerun(args.run_json, args.scenario_id):
        print(f"| {name} | {x!r} | {y!r} | {rel:.2e} |")


if __name__ == "__main__":
    main()

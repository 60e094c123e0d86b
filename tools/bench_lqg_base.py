"""Benchmark: the LQG base row by row against the batched LQG (crane_rl.control.batched_lqg).

    python tools/bench_lqg_base.py [--out results/perf_batched/lqg_base.md] [--repeats 5] [--note TEXT]

For each crane and batch size, times ``predict`` on a batch of observations of the batched backend
(the residual base's call in batched training) for the per-row controllers and the batched one,
alternating the two in every repeat so both see the same machine load, and writes the medians and
their ratio. The observations are a real episode's (the env steps under the row-by-row actions).
"""

from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path
from statistics import median

import gymnasium as gym
import numpy as np

import crane_rl.envs  # noqa: F401  (registers the ids)
from crane_rl.baselines.model_based import make_model_based
from crane_rl.util.atomic import write_file
from crane_rl.util.checks import int_at_least

STEPS = 50


def _time(env_id: str, n: int, repeats: int) -> tuple[float, float]:
    """Median ms per ``predict`` of the per-row and the batched LQG on ``n`` rows."""
    env = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point")
    obs, _ = env.reset(seed=0)
    per_row, batched = make_model_based("lqr", env), make_model_based("lqr", env, batched=True)
    starts = np.ones(n, dtype=bool)
    for policy in (per_row, batched):  # warm-up: the designs of these cables are cached by both
        policy.predict(obs, episode_start=starts)
    times: dict[str, list[float]] = {"row": [], "batched": []}
    for _ in range(repeats):
        for name, policy in (("row", per_row), ("batched", batched)):
            t0 = time.perf_counter()
            for _ in range(STEPS):
                action, _ = policy.predict(obs)
            times[name].append((time.perf_counter() - t0) / STEPS * 1e3)
        obs, *_ = env.step(action)
    env.close()
    return median(times["row"]), median(times["batched"])


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("results/perf_batched/lqg_base.md"))
    parser.add_argument("--repeats", type=int_at_least(1), default=5)
    parser.add_argument("--note", default="", help="what else the machine ran (written under the table)")
    args = parser.parse_args(argv)
    lines = [
        "# The LQG base: row by row against batched",
        "",
        "Regenerate with `python tools/bench_lqg_base.py` (this file). Machine: "
        f"{platform.platform()}, {platform.machine()}, Python {platform.python_version()}; one process; "
        f"ms per `predict` on a batch, medians of {args.repeats} alternating repeats of {STEPS} calls.",
        "",
        "| env | rows | row by row (ms) | batched (ms) | speed-up |",
        "|---|---|---|---|---|",
    ]
    for env_id in ("crane_rl/ShipCrane-v1", "crane_rl/TowerCrane-v1"):
        for n in (16, 64):
            row, batched = _time(env_id, n, args.repeats)
            lines.append(f"| {env_id} | {n} | {row:.2f} | {batched:.2f} | {row / batched:.1f}x |")
    if args.note:
        lines += ["", args.note]
    text = "\n".join(lines) + "\n"
    write_file(args.out, text)
    print(text)


if __name__ == "__main__":
    main()

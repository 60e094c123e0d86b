"""``crane-rl controller-cost``: what one control step of each reference policy costs, per crane.

The model-based references do more per step than DPF (a Kalman filter and an LQR; or a QP), and a
training budget that uses one as a residual base, or a suite evaluation, pays it every step. This
measures it in one run, so the figures compare: the observations of one episode of each crane's
first v1 val scenario are recorded under the zero policy, then every reference's ``predict`` is
timed on them in order (``episode_start`` on the first), :data:`REPEATS` times; the figure is the
median per-step time over the repeats of the per-repeat mean, and its ratio to DPF's. Written to
``results/v1/model_based/controller_cost.md`` (the machine is shared and noisy: medians, ratios
from one run).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

from crane_rl.baselines import make_policy
from crane_rl.envs.cranes import crane_spec
from crane_rl.tasks.suites import load_suite
from crane_rl.util.atomic import write_file
from crane_rl.util.commands import add_command
from crane_rl.util.provenance import provenance

__all__ = ["measure"]

POLICIES = ("dpf", "dpf-tuned", "lqr", "mpc", "preview-mpc")
REPEATS = 3
RESULTS = Path("results") / "v1" / "model_based" / "controller_cost.md"


def _observations(env, scenario: dict, seed: int, steps: int) -> list[np.ndarray]:
    obs, _ = env.reset(seed=seed, options={"scenario": scenario})
    out = [obs]
    for _ in range(steps - 1):
        obs, *_ = env.step(np.zeros(2))
        out.append(obs)
    return out


def measure(crane: str, steps: int = 400) -> dict[str, float]:
    """Median seconds per ``predict`` of each of :data:`POLICIES` on one recorded episode of ``crane``.

    The preview reference reads its env's future, so its env replays the same episode alongside."""
    spec = crane_spec(crane)
    val = load_suite(spec.suites_for(1).val)
    scenario, seed = dict(val.scenarios[0]), int(val.seeds[0])
    env = gym.make(spec.env_id_for(1))
    observations = _observations(env, scenario, seed, steps)
    timings = {}
    for name in POLICIES:
        per_repeat = []
        for _ in range(REPEATS):
            policy = make_policy(name, env)
            env.reset(seed=seed, options={"scenario": scenario})
            elapsed = 0.0
            for i, obs in enumerate(observations):
                started = time.perf_counter()
                policy.predict(obs, episode_start=np.array([i == 0]))
                elapsed += time.perf_counter() - started
                env.step(np.zeros(2))  # keeps the preview's clock with the recorded episode
            per_repeat.append(elapsed / len(observations))
        timings[name] = float(np.median(per_repeat))
    env.close()
    return timings


def _markdown(results: dict[str, dict[str, float]]) -> str:
    lines = [
        "# Per-step cost of the reference policies",
        "",
        "Written by `crane-rl controller-cost` (crane_rl/reports/controller_cost.py): one `predict` per control "
        f"step on the observations of one recorded episode (400 steps, 20 s) of each crane's first v1 val scenario, "
        f"median of {REPEATS} repeats, one run on one machine (figures compare within the table, not across machines).",
        "",
        "| crane | policy | ms per step | x DPF |",
        "|---|---|---|---|",
    ]
    for crane, timings in results.items():
        for name, seconds in timings.items():
            lines.append(f"| {crane} | {name} | {1e3 * seconds:.3f} | {seconds / timings['dpf']:.1f} |")
    record = provenance()
    lines += ["", f"Commit `{record.get('git_commit')}`, crane-rl {record.get('crane_rl_version')}."]
    return "\n".join(lines) + "\n"


def add_controller_cost_parser(subparsers) -> None:
    p = add_command(subparsers, "controller-cost", help="per-step cost of the reference policies", doc=__doc__)
    p.add_argument("--out", type=Path, default=RESULTS)
    p.set_defaults(func=_run_cli)


def _run_cli(args: argparse.Namespace) -> int:
    results = {crane: measure(crane) for crane in ("tower", "ship")}
    write_file(args.out, _markdown(results))
    print(_markdown(results))
    return 0

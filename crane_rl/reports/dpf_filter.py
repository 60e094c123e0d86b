"""DPF's measurement filter under sensor noise: saturation, sign changes and sway, filtered vs not.

The issue: with the suites' sensor noise (std 0.03-0.2 deg) the unfiltered law differentiates noisy
angles (central differences of the sway window feed the reference-rate feedforward), so its drive
corrections change sign many times a second and saturate a ship drive in most steps, with the RMS
sway almost unchanged. :func:`measure` runs ``dpf`` with and without the filter of
``configs/dpf_gains.yaml`` (``filter_half_width_s``), each with the suite's noise and with the
noise forced to 0, on the scenarios of the v1 test suites, and reports per episode:

* ``saturation``: fraction of control steps in which any drive saturated (``info["drive_saturated"]``);
* ``sign_changes_per_s``: sign changes of the correction per simulated second, averaged over the
  drives, with ``crane_rl.scoring.metrics_v1``'s definition (deadband 1% of the rate limit). In rate
  mode the correction is ``action * rate_limit``, so normalised by the limit it is the action;
* ``rms_sway_deg``: RMS of the true (not measured) total sway angle.

``python -m crane_rl.reports.dpf_filter`` writes ``results/dpf_filter/`` (CSV of the episodes and a
README with the summary table).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import gymnasium as gym
import numpy as np
import pandas as pd

from crane_rl.baselines.policies import DPFPolicy
from crane_rl.control.gains import load_dpf_entry
from crane_rl.scoring.metrics_v1 import SIGN_DEADBAND
from crane_rl.tasks.suites import load_suite

__all__ = ["episode", "measure", "summarise", "write_results"]

#: the runs of the report: (suite, number of its first scenarios; None: all) of benchmark v1's test suites
SUITES = (("ship_v1_test", 32), ("tower_v1_test", None))


def episode(env, policy, scenario: dict, seed: int) -> dict[str, float]:
    """One pinned episode; the three quantities of the module docstring."""
    obs, _ = env.reset(seed=int(seed), options={"scenario": dict(scenario)})
    actions, saturated, sway = [], [], []
    while True:
        action, _ = policy.predict(obs)
        obs, _, terminated, truncated, info = env.step(action)
        actions.append(info["action"])
        saturated.append(bool(np.any(info["drive_saturated"])))
        sway.append(math.radians(math.hypot(info["sway_in_deg"], info["sway_out_deg"])))
        if terminated or truncated:
            break
    a = np.asarray(actions)
    changes = []
    for d in range(a.shape[1]):
        signs = np.sign(a[:, d])[np.abs(a[:, d]) > SIGN_DEADBAND]
        changes.append(np.count_nonzero(signs[1:] != signs[:-1]))
    simulated_s = len(a) * env.unwrapped.control_dt
    return {
        "saturation": float(np.mean(saturated)),
        "sign_changes_per_s": float(np.mean(changes) / simulated_s),
        "rms_sway_deg": float(np.degrees(np.sqrt(np.mean(np.square(sway))))),
    }


def _policy(env, half_width_s: float | None) -> DPFPolicy:
    """``dpf`` for this env with the filter of the gain set (None) or the given half-width (s; 0 = off)."""
    gains, _, _ = load_dpf_entry(env.unwrapped.crane.dpf_gains)
    if half_width_s is not None:
        gains = dataclasses.replace(gains, filter_half_width_s=float(half_width_s))
    return DPFPolicy(env, gains=gains, filtered=True)


def _suite_rows(args: tuple[str, int | None, float | None]) -> list[dict]:
    suite_name, n, half_width_s = args
    suite = load_suite(suite_name)
    env = gym.make(suite.env_id)
    policy = _policy(env, half_width_s)
    label = f"filtered {policy.gains.filter_half_width_s:g} s" if policy.gains.filter_half_width_s else "unfiltered"
    rows = []
    try:
        for scenario, seed in list(zip(suite.scenarios, suite.seeds))[:n]:
            for noise in ("suite", "none"):
                sc = dict(scenario) if noise == "suite" else dict(scenario, sensor_noise_deg=0.0)
                rows.append(
                    {
                        "suite": suite_name,
                        "law": label,
                        "half_width_s": policy.gains.filter_half_width_s,
                        "noise": noise,
                        "scenario_id": scenario["scenario_id"],
                        "sensor_noise_deg": sc["sensor_noise_deg"],
                        **episode(env, policy, sc, seed),
                    }
                )
    finally:
        env.close()
    return rows


def measure(suites=SUITES, half_widths_s: tuple[float | None, ...] = (0.0, None), workers: int = 2) -> pd.DataFrame:
    """Episodes of ``dpf`` on the first scenarios of each suite, for each half-width (None = the
    gain set's filter, 0 = unfiltered), with the suite's noise and without."""
    jobs = [(name, n, hw) for name, n in suites for hw in half_widths_s]
    with ProcessPoolExecutor(max_workers=workers) as pool:
        parts = list(pool.map(_suite_rows, jobs))
    return pd.DataFrame([row for part in parts for row in part])


def summarise(table: pd.DataFrame) -> pd.DataFrame:
    """Means per (suite, law, noise); saturation in %."""
    g = table.groupby(["suite", "law", "noise"], sort=False)[["saturation", "sign_changes_per_s", "rms_sway_deg"]]
    out = g.mean().reset_index()
    out["saturation"] *= 100.0
    return out.rename(columns={"saturation": "saturation_pct"})


def write_results(table: pd.DataFrame, out_dir: Path | str = Path("results/dpf_filter")) -> Path:
    """``episodes.csv`` and ``README.md`` (summary table) in ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    table.to_csv(out / "episodes.csv", index=False)
    summary = summarise(table)
    lines = [
        "# DPF measurement filter under sensor noise",
        "",
        "Generated by `python -m crane_rl.reports.dpf_filter` (`crane_rl.reports.dpf_filter`): `dpf` (thesis gains)",
        "unfiltered and with the Savitzky-Golay filter, on the first scenarios of each suite with the suite's sensor",
        "noise and with `sensor_noise_deg` forced to 0. Means over the episodes (`episodes.csv`).",
        "",
        "| suite | law | noise | saturation (% steps) | sign changes / s | RMS sway (deg) |",
        "|---|---|---|---|---|---|",
    ]
    for r in summary.itertuples(index=False):
        lines.append(
            f"| {r.suite} | {r.law} | {r.noise} | {r.saturation_pct:.1f} | {r.sign_changes_per_s:.2f} | "
            f"{r.rms_sway_deg:.3f} |"
        )
    (out / "README.md").write_text("\n".join(lines) + "\n")
    return out


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="results/dpf_filter")
    p.add_argument("--half-widths", type=float, nargs="*", help="half-widths (s) to compare besides 0")
    p.add_argument("--workers", type=int, default=2)
    args = p.parse_args(argv)
    widths = (0.0, *args.half_widths) if args.half_widths else (0.0, None)
    table = measure(half_widths_s=widths, workers=args.workers)
    print(summarise(table).to_string(index=False))
    write_results(table, args.out)


if __name__ == "__main__":
    main()

"""``crane-rl fit-wave-predictor``: fit the causal MPC's ship-motion predictor and report its error.

Fitting reads ship motions drawn from the *training* distribution only (``sample_ship_scenario``
with the seed :data:`FIT_SEED`, disjoint from the suites' seeds) and writes the packaged
coefficients, ``configs/wave_predictor.json`` (``crane_rl.control.wave_predictor``). The error is
measured on the motions of held-out suites (``ship_v1_val``, never fitted on, and ``ship_v1_test``,
reported, never tuned on): per pose-rate channel that moves (heave, roll, pitch) and horizon, the
RMS prediction error relative to the channel's RMS, beside persistence (the current rate held),
the predictor any causal controller has for free. Samples of the first :data:`SKIP_S` seconds
(the motion's ramp-in) are left out. Outputs: ``results/v1/model_based/wave_predictor.csv`` and
``.md``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd

from crane_rl.control.wave_predictor import N_CHANNELS, WavePredictor, fit_wave_predictor, lagged_features
from crane_rl.physics.crane_config import ShipCraneConfig
from crane_rl.tasks.scenarios import ShipScenario, sample_ship_scenario
from crane_rl.tasks.suites import load_suite
from crane_rl.util.atomic import write_file
from crane_rl.util.commands import add_command
from crane_rl.util.provenance import provenance

__all__ = ["evaluate_predictor", "fit_packaged", "training_records"]

#: seed of the training-distribution draws the predictor is fitted on (the suites' seeds start at 1100000)
FIT_SEED = 7_100_000
FIT_RECORDS = 200
SKIP_S = 10.0
CHANNEL_NAMES = ("sway", "surge", "heave", "roll", "pitch", "yaw")
REPORT_HORIZONS_S = (0.5, 1.0, 2.0, 4.0, 6.0, 8.0)
PACKAGED = Path("configs") / "wave_predictor.json"
RESULTS = Path("results") / "v1" / "model_based"


def _rates(scenario: ShipScenario, dt: float) -> np.ndarray:
    """The scenario's true pose rates on the control grid from its start (T, 6)."""
    config = ShipCraneConfig()
    motion = scenario.motion(config.gravity)
    t = motion.t0 + dt * np.arange(int(np.floor(scenario.duration_s / dt)) + 1)
    return motion.velocity(t)


def training_records(n: int = FIT_RECORDS, dt: float = 1.0 / ShipCraneConfig().control_hz) -> list[np.ndarray]:
    """Pose-rate records of ``n`` draws from the training distribution (seed :data:`FIT_SEED`)."""
    rng = np.random.default_rng(FIT_SEED)
    return [_rates(sample_ship_scenario(rng, scenario_id=f"wave-fit-{i:03d}"), dt) for i in range(n)]


def fit_packaged(out: Path = PACKAGED) -> WavePredictor:
    """Fit on :func:`training_records` and write the packaged coefficients (atomically)."""
    dt = 1.0 / ShipCraneConfig().control_hz
    predictor = fit_wave_predictor(
        training_records(dt=dt),
        dt,
        provenance={
            "fitted_on": f"{FIT_RECORDS} draws of sample_ship_scenario, seed {FIT_SEED} (training distribution)",
            **provenance(),
        },
    )
    predictor.save(out)
    return predictor


def evaluate_predictor(predictor: WavePredictor, suite: str) -> pd.DataFrame:
    """Relative RMS error per moving channel and horizon on ``suite``'s motions (module docstring)."""
    s = load_suite(suite)
    dt = predictor.sample_dt
    skip = int(round(SKIP_S / dt))
    errors: dict[tuple[int, float], list[np.ndarray]] = {}
    for scenario in s.scenarios:
        rates = _rates(ShipScenario.from_dict(scenario), dt)
        for c in range(N_CHANNELS):
            features = lagged_features(rates[:, c], predictor.stride, predictor.lags)
            for h in REPORT_HORIZONS_S:
                j = int(np.argmin(np.abs(predictor.horizons_s - h)))
                k = int(predictor.horizon_steps[j])
                rows = np.arange(skip, len(rates) - k)
                truth = rates[rows + k, c]
                predicted = features[rows] @ predictor.weights[c, j]
                errors.setdefault((c, h), []).append(np.stack([truth, predicted, rates[rows, c]]))
    table = []
    for (c, h), chunks in sorted(errors.items()):
        truth, predicted, held = np.concatenate(chunks, axis=1)
        scale = float(np.sqrt(np.mean(truth**2)))
        if scale < 1e-9:
            continue  # a channel this hull never moves
        table.append(
            {
                "suite": suite,
                "channel": f"{CHANNEL_NAMES[c]}_rate",
                "horizon_s": h,
                "relative_rmse": float(np.sqrt(np.mean((predicted - truth) ** 2)) / scale),
                "persistence_relative_rmse": float(np.sqrt(np.mean((held - truth) ** 2)) / scale),
                "scenarios": len(s),
            }
        )
    return pd.DataFrame(table)


def _markdown(table: pd.DataFrame, predictor: WavePredictor) -> str:
    lines = [
        "# The causal MPC's wave predictor: error on held-out ship motions",
        "",
        "Written by `crane-rl fit-wave-predictor` (crane_rl/reports/wave_predictor.py). Fitted on "
        f"{predictor.provenance.get('records')} ship motions drawn from the training distribution; "
        f"{predictor.lags} lags {predictor.provenance.get('lag_step_s')} s apart, one linear predictor per channel "
        "and horizon. The error is the RMS prediction error over the channel's RMS (1.0: no better than "
        "predicting zero), after the first 10 s of each record; persistence holds the current rate.",
        "",
        "| suite | channel | " + " | ".join(f"{h:g} s" for h in REPORT_HORIZONS_S) + " |",
        "|---|---|" + "---|" * len(REPORT_HORIZONS_S),
    ]
    for (suite, channel), rows in table.groupby(["suite", "channel"], sort=False):
        cells = [
            f"{r.relative_rmse:.2f} ({r.persistence_relative_rmse:.2f})"
            for r in rows.sort_values("horizon_s").itertuples()
        ]
        lines.append(f"| {suite} | {channel} | " + " | ".join(cells) + " |")
    lines += ["", "Cells: predictor (persistence)."]
    return "\n".join(lines) + "\n"


def add_fit_parser(subparsers) -> None:
    p = add_command(
        subparsers, "fit-wave-predictor", help="fit the MPC's ship-motion predictor on training motions", doc=__doc__
    )
    p.add_argument("--out", type=Path, default=PACKAGED, help="coefficient file (default: the packaged one)")
    p.add_argument("--results", type=Path, default=RESULTS, help="folder of the error report")
    p.set_defaults(func=_run_cli)


def _run_cli(args: argparse.Namespace) -> int:
    predictor = fit_packaged(args.out)
    table = pd.concat([evaluate_predictor(predictor, suite) for suite in ("ship_v1_val", "ship_v1_test")])
    write_file(args.results / "wave_predictor.csv", table.to_csv(index=False, float_format="%.4f"))
    write_file(args.results / "wave_predictor.md", _markdown(table, predictor))
    print(_markdown(table, predictor))
    return 0

"""crane_rl.scoring.metrics_v1: known answers, and golden outputs that freeze the declared version."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from crane_rl.scoring import metrics as v0
from crane_rl.scoring import metrics_v1 as v1

GOLDEN = Path(__file__).parent / "data" / "metrics_v1_golden.json"
DT = 0.05


def _records(n: int, correction: np.ndarray, seed: int = 0, **overrides) -> list[dict]:
    rng = np.random.default_rng(seed)
    operator = np.stack([0.01 * np.sin(0.1 * np.arange(n)), np.full(n, 0.02)], axis=1)
    rows = []
    for t in range(n):
        rows.append(
            {
                "sway_in_deg": float(3 * np.sin(0.3 * t)),
                "sway_out_deg": float(rng.normal(0, 1)),
                "tracking_error": float(abs(rng.normal(0.1, 0.05))),
                "action": correction[t],
                "drive_rate": operator[t] + 0.5 * correction[t] * np.array([0.05, 0.05]),
                "operator_rate": operator[t],
                "rate_command": operator[t] + correction[t] * np.array([0.05, 0.05]),
                "drive_saturated": np.array([t % 7 == 0, t % 11 == 0]),
                "saturated_rate": np.array([t % 7 == 0, False]),
                "saturated_accel": np.array([False, t % 11 == 0]),
                "saturated_travel": np.array([t % 13 == 0, False]),
                "diverged": False,
                "reward": -0.01 * t,
                **overrides,
            }
        )
    return rows


def test_v0_metrics_are_kept_unchanged():
    rows = _records(40, np.zeros((40, 2)))
    kwargs = dict(dt=DT, duration_s=2.0, rate_limits=[0.05, 0.05])
    ours, frozen = v1.episode_metrics(rows, **kwargs), v0.episode_metrics(rows, **kwargs)
    assert {k: ours[k] for k in v0.METRIC_NAMES} == frozen
    assert tuple(ours) == v1.METRIC_NAMES


def test_smoothness_known_answers():
    n = 20  # 1 s at 20 Hz
    alternating = np.stack([np.where(np.arange(n) % 2 == 0, 0.5, -0.5), np.zeros(n)], axis=1)
    m = v1.episode_metrics(_records(n, alternating), dt=DT, duration_s=1.0, rate_limits=[0.05, 0.05])
    # drive 0 flips 19 times in 1 s, drive 1 never (inside the deadband): mean 9.5 per s
    assert m["sign_changes_per_s"] == pytest.approx(9.5)
    # drive 0 moves by 1.0 (normalised) 19 times: total variation 19 per s; drive 1: 0
    assert m["correction_tv_per_s"] == pytest.approx(9.5)
    still = v1.episode_metrics(_records(n, np.zeros((n, 2))), dt=DT, duration_s=1.0, rate_limits=[0.05, 0.05])
    assert still["sign_changes_per_s"] == 0.0 and still["correction_tv_per_s"] == 0.0


def test_deadband_hides_noise_around_zero():
    n = 40
    tiny = np.stack([np.where(np.arange(n) % 2 == 0, 0.5, -0.5) * 2 * v1.SIGN_DEADBAND * 0.4] * 2, axis=1)
    m = v1.episode_metrics(_records(n, tiny), dt=DT, duration_s=2.0, rate_limits=[0.05, 0.05])
    assert m["sign_changes_per_s"] == 0.0


def test_saturation_split():
    n = 77
    m = v1.episode_metrics(_records(n, np.zeros((n, 2))), dt=DT, duration_s=n * DT, rate_limits=[0.05, 0.05])
    t = np.arange(n)
    assert m["saturation_rate"] == pytest.approx(np.mean(t % 7 == 0))
    assert m["saturation_accel"] == pytest.approx(np.mean(t % 11 == 0))
    assert m["saturation_travel"] == pytest.approx(np.mean(t % 13 == 0))


def test_tracking_failure_and_clipped_score():
    zero = np.array([0.1, 0.1, 0.1, 3.0])
    entry = np.array([2.0, 2.2, np.nan, 4.0])  # ship margin 2.0 m above zero's
    failed = v1.tracking_failed(entry, zero, "ship")
    assert failed.tolist() == [False, True, True, False]
    s_zero, gap = np.full(4, 2.0), 0.5
    raw = v0.normalised_scores(np.full(4, 0.5), s_zero, gap)  # sways less than DPF: 1.5 each
    got = v1.scores(np.full(4, 0.5), s_zero, gap, failed)
    assert got.tolist() == [raw[0], 0.0, 0.0, raw[3]]
    # an episode that fails and sways more than the uncontrolled crane keeps its negative score
    worse = v1.scores(np.full(4, 3.0), s_zero, gap, np.ones(4, bool))
    assert np.all(worse < 0) and np.allclose(worse, v0.normalised_scores(np.full(4, 3.0), s_zero, gap))
    with pytest.raises(ValueError, match="unknown crane 'barge'; valid cranes are"):
        v1.tracking_failed(entry, zero, "barge")


def _golden_outputs() -> dict:
    rng = np.random.default_rng(20261215)
    out = {}
    for k in range(3):
        n = 60 + 17 * k
        rows = _records(n, rng.uniform(-1, 1, (n, 2)), seed=k)
        out[f"episode_{k}"] = v1.episode_metrics(rows, dt=DT, duration_s=n * DT * 1.25, rate_limits=[0.05, 0.07])
    s_zero = rng.uniform(1, 5, 16)
    s = s_zero * rng.uniform(0.2, 1.4, (2, 16))
    trk0 = rng.uniform(0, 1, 16)
    trk = trk0 + rng.uniform(0, 0.5, (2, 16))
    out["tower_scores"] = v1.scores(s, s_zero, 0.6, v1.tracking_failed(trk, trk0, "tower")).tolist()
    return json.loads(json.dumps(out))


def test_golden_outputs_pin_the_declared_version():
    """Any change to what this module computes must bump METRICS_VERSION (and re-record this file)."""
    golden = json.loads(GOLDEN.read_text())
    assert golden["metrics_version"] == v1.METRICS_VERSION, "version bumped: re-record the golden file"
    now = _golden_outputs()
    assert now.keys() == golden["outputs"].keys()
    for key, expected in golden["outputs"].items():
        if isinstance(expected, dict):
            assert now[key].keys() == expected.keys(), key
            for name, value in expected.items():
                assert now[key][name] == pytest.approx(value, rel=1e-12, abs=1e-15, nan_ok=True), (key, name)
        else:
            assert np.allclose(now[key], expected, rtol=1e-12, atol=0.0), key


if __name__ == "__main__":  # re-record (only together with a METRICS_VERSION bump)
    GOLDEN.write_text(
        json.dumps({"metrics_version": v1.METRICS_VERSION, "outputs": _golden_outputs()}, indent=1) + "\n"
    )

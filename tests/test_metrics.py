"""crane_rl.scoring.metrics on synthetic episode records with known answers."""

import hashlib

import numpy as np
import pytest

from crane_rl.scoring import metrics as M
from crane_rl.scoring.stats import iqm


def _records(sway_in, sway_out=None, dt=0.05, rate=None, saturated=None, action=None, diverged=None, track=None):
    n = len(sway_in)
    sway_out = np.zeros(n) if sway_out is None else sway_out
    rows = []
    for k in range(n):
        rows.append(
            {
                "t": (k + 1) * dt,
                "sway_in_deg": float(sway_in[k]),
                "sway_out_deg": float(sway_out[k]),
                "drive_rate": np.array([0.0, 0.0]) if rate is None else rate[k],
                "operator_rate": np.zeros(2),
                "drive_saturated": np.array([False, False]) if saturated is None else saturated[k],
                "action": np.zeros(2) if action is None else action[k],
                "tracking_error": 0.0 if track is None else float(track[k]),
                "diverged": False if diverged is None else bool(diverged[k]),
                "reward": -dt,
            }
        )
    return rows


def test_sine_sway_known_peak_rms_workability():
    dt, T, A = 0.01, 10.0, 4.0
    t = np.arange(1, int(round(T / dt)) + 1) * dt
    sway = A * np.sin(2 * np.pi * 0.5 * t)  # 5 full periods
    m = M.episode_metrics(_records(sway, dt=dt), dt=dt, duration_s=T, rate_limits=[1.0, 1.0])
    assert m["peak_sway_deg"] == pytest.approx(A, rel=1e-3)
    assert m["rms_sway_deg"] == pytest.approx(A / np.sqrt(2), rel=1e-6)
    assert m["rms_sway_out_deg"] == 0.0
    # |A sin| < 2 deg with A = 4 deg: |sin| < 1/2, one third of the time
    assert m["workability"] == pytest.approx(1.0 / 3.0, abs=0.005)
    # the last quarter (2.5 s) holds 1.25 periods of the sine
    tail = sway[-250:]
    assert m["residual_sway_deg"] == pytest.approx(np.sqrt(np.mean(tail**2)), rel=1e-12)
    assert m["completed"] == 1.0 and not m["diverged"] and not m["sway_limit"]
    assert m["episode_return"] == pytest.approx(-dt * len(t))
    assert m["episode_steps"] == len(t)


def test_both_planes_magnitude_and_decay():
    dt, T = 0.05, 20.0
    t = np.arange(1, 401) * dt
    sin_, sout = 3.0 * np.cos(t), 4.0 * np.cos(t)  # magnitude 5 |cos t|
    m = M.episode_metrics(_records(sin_, sout, dt=dt), dt=dt, duration_s=T, rate_limits=[1.0, 1.0])
    assert m["rms_sway_deg"] == pytest.approx(5.0 * np.sqrt(np.mean(np.cos(t) ** 2)))
    assert m["peak_sway_deg"] == pytest.approx(4.0 * np.abs(np.cos(t)).max())
    assert m["peak_sway_in_deg"] == pytest.approx(3.0 * np.abs(np.cos(t)).max())


def test_effort_rates_saturation_tracking():
    n, dt = 100, 0.1
    rate = [np.array([0.5, -2.0]) for _ in range(n)]
    sat = [np.array([k < 25, False]) for k in range(n)]
    action = [np.array([0.6, 0.8]) for _ in range(n)]
    track = np.linspace(0.0, 2.0, n)
    m = M.episode_metrics(
        _records(np.zeros(n), dt=dt, rate=rate, saturated=sat, action=action, track=track),
        dt=dt,
        duration_s=n * dt,
        rate_limits=[1.0, 4.0],
    )
    assert m["effort_action"] == pytest.approx(1.0)
    assert m["effort_rate"] == pytest.approx(0.5)
    assert m["peak_rate_0"] == pytest.approx(0.5) and m["peak_rate_1"] == pytest.approx(0.5)
    assert m["saturation"] == pytest.approx(0.25)
    assert m["tracking_max_m"] == pytest.approx(2.0)
    assert m["tracking_rms_m"] == pytest.approx(np.sqrt(np.mean(track**2)))
    assert m["workability"] == 1.0 and m["rms_sway_deg"] == 0.0


def test_early_termination_is_charged():
    dt, T = 0.05, 10.0
    n_done = 100  # half the episode, then the sway limit
    sway = np.full(n_done, 1.0)
    m = M.episode_metrics(_records(sway, dt=dt), dt=dt, duration_s=T, rate_limits=[1.0, 1.0])
    lim = M.TERMINATION_SWAY_DEG
    assert m["sway_limit"] and not m["diverged"]
    assert m["completed"] == pytest.approx(0.5)
    assert m["workability"] == pytest.approx(0.5)
    assert m["peak_sway_deg"] == lim
    assert m["rms_sway_deg"] == pytest.approx(np.sqrt(0.5 * 1.0 + 0.5 * 2 * lim**2))
    assert m["residual_sway_deg"] == pytest.approx(np.sqrt(2) * lim)
    # a blow-up: the diverged step is not used
    sway = np.r_[np.ones(50), 1e9]
    m = M.episode_metrics(
        _records(sway, dt=dt, diverged=[False] * 50 + [True]), dt=dt, duration_s=T, rate_limits=[1.0, 1.0]
    )
    assert m["diverged"] and m["completed"] == pytest.approx(0.25) and m["peak_sway_deg"] == lim


def test_normalised_score_zero_dpf():
    rng = np.random.default_rng(0)
    s_zero = rng.uniform(2, 10, size=20)
    s_dpf = s_zero * rng.uniform(0.2, 0.9, size=20)
    gap = M.reference_gap(s_zero, s_dpf)
    assert np.all(M.normalised_scores(s_zero, s_zero, gap) == 0.0)
    assert iqm(M.normalised_scores(s_dpf, s_zero, gap)) == pytest.approx(1.0, abs=1e-12)
    assert np.all(M.normalised_scores(0.0 * s_zero, s_zero, gap) > 1.0)  # no sway at all beats DPF
    with pytest.raises(ValueError, match="DPF does not reduce"):
        M.reference_gap(s_zero, 1.1 * s_zero)


def test_metrics_hash_is_the_source_hash():
    assert M.METRICS_HASH == hashlib.sha256(open(M.__file__, "rb").read()).hexdigest()
    assert M.SCORE_METRIC in M.METRIC_NAMES

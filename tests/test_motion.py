"""Tests of crane_rl.physics.sea.records: interpolation, ramp, CSV I/O, the seed's worst case."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from crane_rl.physics.sea.records import CHANNELS, CSV_COLUMNS, MotionRecord, smoothstep5, worst_case_motion


def _sine_record(w: float = 0.6, dt: float = 0.05, duration: float = 60.0) -> MotionRecord:
    t = np.arange(0.0, duration + 0.5 * dt, dt)
    ch = np.zeros((t.size, 6))
    for j in range(6):
        ch[:, j] = (j + 1) * 0.1 * np.sin(w * t + 0.3 * j)
    return MotionRecord(t, ch)


def test_channels_constant() -> None:
    assert CHANNELS == ("sway", "surge", "heave", "roll", "pitch", "yaw")


def test_interpolation_exact_at_grid_points() -> None:
    rng = np.random.default_rng(0)
    t = np.cumsum(rng.uniform(0.05, 0.2, 50))
    ch = rng.normal(size=(50, 6))
    rec = MotionRecord(t, ch)
    np.testing.assert_allclose(rec.position(t), ch, rtol=0, atol=1e-12)
    np.testing.assert_allclose(rec.position(t[7]), ch[7], rtol=0, atol=1e-12)


def test_matches_scipy_cubic_spline_and_shapes() -> None:
    rec = _sine_record()
    ref = CubicSpline(rec.t, rec.channels, axis=0)
    tq = np.linspace(rec.t0, rec.t_end, 777)
    pos, vel, acc = rec.evaluate(tq)
    np.testing.assert_allclose(pos, ref(tq), atol=1e-12)
    np.testing.assert_allclose(vel, ref(tq, 1), atol=1e-11)
    np.testing.assert_allclose(acc, ref(tq, 2), atol=1e-10)
    np.testing.assert_allclose(rec.velocity(tq), vel, atol=0)
    np.testing.assert_allclose(rec.acceleration(tq), acc, atol=0)
    assert rec.position(1.234).shape == (6,)
    assert rec.evaluate(np.zeros((2, 3)) + 1.0)[1].shape == (2, 3, 6)
    assert rec.duration == pytest.approx(60.0)
    assert rec.t0 == 0.0 and rec.t_end == pytest.approx(60.0)


def test_derivatives_match_analytic_sine() -> None:
    # Sine of period ~10.5 s sampled at 0.05 s (~210 points per period): a cubic spline's
    # errors scale like (w h)^4, (w h)^3, (w h)^2 -> we allow 1e-6 relative in position,
    # 1e-5 in velocity and 1e-3 in acceleration away from the not-a-knot ends.
    w = 0.6
    rec = _sine_record(w=w)
    tq = np.linspace(5.0, 55.0, 1001)
    amp = 0.1 * np.arange(1, 7)
    ph = 0.3 * np.arange(6)
    arg = w * tq[:, None] + ph
    pos, vel, acc = rec.evaluate(tq)
    np.testing.assert_allclose(pos, amp * np.sin(arg), atol=1e-6 * amp.max())
    np.testing.assert_allclose(vel, amp * w * np.cos(arg), atol=1e-5 * amp.max() * w)
    np.testing.assert_allclose(acc, -amp * w * w * np.sin(arg), atol=1e-3 * amp.max() * w * w)


def test_out_of_range_time_raises_and_tiny_epsilon_allowed() -> None:
    rec = _sine_record()
    with pytest.raises(ValueError, match=r"outside the record's range \[0, 60\]"):
        rec.position(60.5)
    with pytest.raises(ValueError, match="outside"):
        rec.velocity(-0.1)
    with pytest.raises(ValueError, match="outside"):
        rec.evaluate(np.array([1.0, 2.0, 61.0]))
    with pytest.raises(ValueError, match="finite"):
        rec.position(float("nan"))
    # A hair past the end (round-off of t = n * dt) is fine and clamps.
    np.testing.assert_allclose(rec.position(60.0 + 1e-12), rec.position(60.0))
    np.testing.assert_allclose(rec.position(-1e-12), rec.position(0.0))


@pytest.mark.parametrize(
    "t, ch, msg",
    [
        (np.arange(3.0), np.zeros((3, 6)), "at least 4"),
        (np.arange(5.0), np.zeros((5, 5)), r"shape \(N, 6\)"),
        (np.arange(10.0).reshape(5, 2), np.zeros((5, 6)), "1-D"),
        (np.array([0.0, 1.0, 1.0, 2.0]), np.zeros((4, 6)), "strictly increasing"),
        (np.array([0.0, 1.0, np.nan, 2.0]), np.zeros((4, 6)), "finite"),
        (np.arange(4.0), np.array([[0, 0, 0, np.inf, 0, 0]] * 4, dtype=float), "roll"),
    ],
)
def test_constructor_validation(t, ch, msg) -> None:
    with pytest.raises(ValueError, match=msg):
        MotionRecord(t, ch)


def test_record_is_immutable() -> None:
    rec = _sine_record()
    with pytest.raises(ValueError):
        rec.channels[0, 0] = 1.0


def test_ramp_starts_at_zero_position_and_velocity() -> None:
    rec = _sine_record(w=0.6)  # non-zero position and velocity at t = 0
    assert np.abs(rec.velocity(0.0)).max() > 0.05
    ramped = rec.with_ramp(10.0)
    pos, vel, acc = ramped.evaluate(0.0)
    np.testing.assert_allclose(pos, 0.0, atol=1e-12)
    np.testing.assert_allclose(vel, 0.0, atol=1e-6)
    np.testing.assert_allclose(acc, 0.0, atol=1e-3)
    # Untouched after the ramp, smooth (C2) inside it.
    tq = np.linspace(10.0, 60.0, 101)
    np.testing.assert_allclose(ramped.position(tq), rec.position(tq), atol=1e-9)
    x = np.linspace(0, 1, 1001)
    s = smoothstep5(x)
    assert s[0] == 0.0 and s[-1] == 1.0 and np.all(np.diff(s) >= 0)
    with pytest.raises(ValueError, match="ramp_s"):
        rec.with_ramp(-1.0)
    with pytest.raises(ValueError, match="longer than the record"):
        rec.with_ramp(100.0)
    np.testing.assert_array_equal(rec.with_ramp(0.0).channels, rec.channels)


def test_worst_case_motion() -> None:
    wn = 2 * math.pi * 0.096
    rec = worst_case_motion(wn, duration_s=300.0)
    period = 2 * math.pi / wn
    assert rec.t_end == pytest.approx(300.0)
    assert np.diff(rec.t).max() <= period / 200 + 1e-12
    tq = np.linspace(0, 300, 5001)
    p = rec.position(tq)
    np.testing.assert_allclose(p[:, 3], math.radians(2.0) * np.sin(wn * tq), atol=1e-9)
    np.testing.assert_allclose(p[:, 4], math.radians(1.0) * np.sin(wn * tq), atol=1e-9)
    np.testing.assert_allclose(p[:, 2], 0.305 * np.sin(2 * wn * tq), atol=1e-7)
    np.testing.assert_array_equal(p[:, [0, 1, 5]], 0.0)
    ramped = worst_case_motion(wn, duration_s=300.0, ramp_s=20.0)
    np.testing.assert_array_equal(ramped.position(0.0), 0.0)
    # The spline's not-a-knot end leaves a velocity error ~1e-6 of the peak velocity.
    vmax = np.abs(rec.velocity(tq)).max(axis=0)
    assert np.all(np.abs(ramped.velocity(0.0)) <= 1e-5 * vmax)
    with pytest.raises(ValueError, match="omega_n"):
        worst_case_motion(0.0)


# ----------------------------------------------------------------------------- CSV


def test_csv_round_trip(tmp_path) -> None:
    rec = _sine_record(duration=20.0)
    path = tmp_path / "motion.csv"
    rec.to_csv(path)
    header = path.read_text().splitlines()[0]
    assert header == "t,sway_m,surge_m,heave_m,roll_deg,pitch_deg,yaw_deg"
    back = MotionRecord.from_csv(path)
    np.testing.assert_allclose(back.t, rec.t, rtol=0, atol=1e-14)
    np.testing.assert_allclose(back.channels, rec.channels, rtol=1e-14, atol=1e-15)
    # No temp files left behind by the atomic write.
    assert [p.name for p in tmp_path.iterdir()] == ["motion.csv"]


def test_csv_partial_channels_rad_case_comments(tmp_path) -> None:
    path = tmp_path / "m.csv"
    path.write_text(
        "# measured on deck\n T , Roll_rad, heave_m\n0, 0.0, 0.0\n\n0.5, 0.01, 0.1\n1.0, 0.02, 0.2\n1.5, 0.03, 0.3\n"
    )
    rec = MotionRecord.from_csv(path)
    np.testing.assert_allclose(rec.channels[:, 3], [0, 0.01, 0.02, 0.03])
    np.testing.assert_allclose(rec.channels[:, 2], [0, 0.1, 0.2, 0.3])
    np.testing.assert_array_equal(rec.channels[:, [0, 1, 4, 5]], 0.0)

    path.write_text("t,pitch_deg\n0,0\n1,1\n2,2\n3,3\n")
    rec = MotionRecord.from_csv(path)
    np.testing.assert_allclose(rec.channels[:, 4], np.radians([0, 1, 2, 3]))


_ROWS4 = "0,0\n1,1\n2,2\n3,3\n"


@pytest.mark.parametrize(
    "content, pattern",
    [
        ("roll_deg,heave_m\n" + _ROWS4, r"missing required time column 't'"),
        ("t,roll\n" + _ROWS4, r"unknown column 'roll'; valid columns are: t, sway_m"),
        ("t,roll_deg,roll_rad\n0,0,0\n1,1,1\n2,2,2\n3,3,3\n", r"both 'roll_deg' and 'roll_rad'"),
        (
            "t,heave_m\n0,0\n1,abc\n2,2\n3,3\n",
            r"non-numeric value 'abc' in column 'heave_m' at line 3 \(data row 2\)",
        ),
        (
            "t,heave_m\n0,0\n1,1\n2,nan\n3,3\n",
            r"'nan' in column 'heave_m' at line 4 \(data row 3\) is not finite",
        ),
        ("t,heave_m\n0,0\n1,1\n2,\n3,3\n", r"non-numeric value '' in column 'heave_m' at line 4"),
        ("t,heave_m\n0,0\n2,1\n1,2\n3,3\n", r"'t' must be strictly increasing; t = 1.0 at line 4"),
        ("t,heave_m\n0,0\n1,1\n1,2\n3,3\n", r"strictly increasing"),
        ("t,heave_m\n0,0\n1,1\n2,2\n", r"at least 4 data rows, found 3"),
        ("t\n0\n1\n2\n3\n", r"no motion column"),
        ("t,heave_m\n0,0\n1,1,5\n2,2\n3,3\n", r"line 3 \(data row 2\) has 3 fields, the header has 2"),
        ("t,heave_m,heave_m\n0,0,0\n1,1,1\n2,2,2\n3,3,3\n", r"'heave_m' appears more than once"),
        ("", r"file is empty"),
        ("t,,heave_m\n0,0,0\n1,1,1\n2,2,2\n3,3,3\n", r"empty column name"),
    ],
)
def test_malformed_csv_errors_name_the_problem(tmp_path, content, pattern) -> None:
    path = tmp_path / "bad.csv"
    path.write_text(content)
    with pytest.raises(ValueError, match=pattern) as exc:
        MotionRecord.from_csv(path)
    assert "bad.csv" in str(exc.value)  # the message names the file


def test_unknown_column_lists_all_valid() -> None:
    # The message for an unknown column lists every accepted name.
    assert set(CSV_COLUMNS) == {
        "t",
        "sway_m",
        "surge_m",
        "heave_m",
        "roll_deg",
        "pitch_deg",
        "yaw_deg",
        "roll_rad",
        "pitch_rad",
        "yaw_rad",
    }


def test_csv_missing_file(tmp_path) -> None:
    with pytest.raises(FileNotFoundError, match=re.escape("nope.csv")):
        MotionRecord.from_csv(tmp_path / "nope.csv")

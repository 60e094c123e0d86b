"""Tests of crane_rl.physics.sea: spectrum, sea states, RAO limits, irregular synthesis."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate

from crane_rl.physics.sea import (
    SYNTHESIS_BAND,
    WMO_SEA_STATES,
    ShipHull,
    dnv_peak_enhancement,
    heave_rao,
    hull,
    irregular_ship_motion,
    jonswap_band_fraction,
    jonswap_spectrum,
    peak_period_range,
    pitch_rao,
    roll_rao,
    sample_sea,
    sea_state_hs_range,
    wave_elevation_components,
)
from crane_rl.physics.sea.records import MotionRecord

HEAD, FOLLOWING, BEAM = math.pi, 0.0, math.pi / 2
HULL = ShipHull()


def _m0(hs: float, tp: float, gamma: float) -> float:
    f = lambda w: float(jonswap_spectrum(w, hs, tp, gamma))  # noqa: E731
    wp = 2 * math.pi / tp
    pts = [0.5 * wp, 0.9 * wp, wp, 1.1 * wp, 2 * wp]
    a, _ = integrate.quad(f, 0.0, 5 * wp, points=pts, limit=400, epsabs=1e-14, epsrel=1e-12)
    b, _ = integrate.quad(f, 5 * wp, np.inf, limit=400, epsabs=1e-14, epsrel=1e-12)
    return a + b


# ----------------------------------------------------------------------------- spectrum


@pytest.mark.parametrize("gamma", [1.0, 2.0, 3.3, 5.0, 7.0])
@pytest.mark.parametrize("hs, tp", [(2.0, 7.0), (5.5, 11.0), (0.3, 2.5)])
def test_jonswap_m0_is_hs_squared_over_16(hs, tp, gamma) -> None:
    assert _m0(hs, tp, gamma) == pytest.approx(hs * hs / 16.0, rel=1e-8)


def test_jonswap_gamma_one_is_pierson_moskowitz() -> None:
    hs, tp = 3.0, 9.0
    wp = 2 * math.pi / tp
    w = np.linspace(0.05, 4.0, 500)
    pm = 5.0 / 16.0 * hs**2 * wp**4 * w**-5 * np.exp(-1.25 * (wp / w) ** 4)
    np.testing.assert_allclose(jonswap_spectrum(w, hs, tp, 1.0), pm, rtol=1e-12)


def test_jonswap_shape_peak_and_edges() -> None:
    hs, tp = 2.0, 8.0
    wp = 2 * math.pi / tp
    w = np.linspace(0.0, 5.0, 50001)
    s = jonswap_spectrum(w, hs, tp, 3.3)
    assert s[0] == 0.0 and np.all(np.isfinite(s)) and np.all(s >= 0)
    assert w[np.argmax(s)] == pytest.approx(wp, abs=2e-4)
    # Peak enhancement: S(wp) is gamma times the PM value, up to the normalisation.
    ratio = jonswap_spectrum(wp, hs, tp, 3.3) / jonswap_spectrum(wp, hs, tp, 1.0)
    assert ratio == pytest.approx(3.3 * (1 - 0.287 * math.log(3.3)), rel=0.01)
    assert jonswap_spectrum(3.0, hs, tp).shape == ()


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(hs=0.0, tp=8.0), "hs"),
        (dict(hs=-1.0, tp=8.0), "hs"),
        (dict(hs=2.0, tp=0.0), "tp"),
        (dict(hs=2.0, tp=float("nan")), "tp"),
        (dict(hs=2.0, tp=8.0, gamma=0.5), r"gamma .* \[1, 7\]"),
        (dict(hs=2.0, tp=8.0, gamma=8.0), r"gamma .* \[1, 7\]"),
    ],
)
def test_jonswap_validation(kwargs, field) -> None:
    with pytest.raises(ValueError, match=field):
        jonswap_spectrum(1.0, **kwargs)
    with pytest.raises(ValueError, match="omega"):
        jonswap_spectrum(-1.0, 2.0, 8.0)


@pytest.mark.parametrize("gamma", [1.0, 3.3, 7.0])
def test_synthesis_band_holds_995_percent(gamma) -> None:
    assert jonswap_band_fraction(gamma) > 0.995
    assert jonswap_band_fraction(gamma, SYNTHESIS_BAND) < 1.0


# ----------------------------------------------------------------------------- sea states


def test_wmo_table_and_unknown_code() -> None:
    assert set(range(10)) <= set(WMO_SEA_STATES)
    assert sea_state_hs_range(3) == (0.5, 1.25)
    assert sea_state_hs_range(4) == (1.25, 2.5)
    assert sea_state_hs_range(5) == (2.5, 4.0)
    assert sea_state_hs_range(6) == (4.0, 6.0)
    for lo_code in range(9):
        assert WMO_SEA_STATES[lo_code][1] == WMO_SEA_STATES[lo_code + 1][0]
    with pytest.raises(ValueError, match=r"unknown WMO sea state code 12; valid codes are 0, 1, 2, .*9"):
        sea_state_hs_range(12)
    with pytest.raises(ValueError, match="valid codes"):
        sample_sea(-1, np.random.default_rng(0))
    with pytest.raises(ValueError, match="valid codes"):
        sea_state_hs_range("4")  # type: ignore[arg-type]


def test_sample_sea_in_range_and_deterministic() -> None:
    rng = np.random.default_rng(42)
    for code in range(1, 10):
        lo, hi = sea_state_hs_range(code)
        for _ in range(50):
            hs, tp = sample_sea(code, rng)
            assert lo < hs <= hi
            tlo, thi = peak_period_range(hs)
            assert tlo <= tp <= thi
    a = [sample_sea(5, np.random.default_rng(7)) for _ in range(2)]
    assert a[0] == a[1]
    with pytest.raises(ValueError, match="calm"):
        sample_sea(0, rng)
    with pytest.raises(TypeError, match="Generator"):
        sample_sea(4, 123)  # type: ignore[arg-type]


def test_peak_period_range_and_dnv_gamma() -> None:
    lo, hi = peak_period_range(4.0)
    assert (lo, hi) == pytest.approx((7.2, 10.0))
    assert dnv_peak_enhancement(4.0, 7.0) == 5.0
    assert dnv_peak_enhancement(4.0, 10.5) == 1.0
    assert dnv_peak_enhancement(4.0, 8.6) == pytest.approx(math.exp(5.75 - 1.15 * 4.3))


# ----------------------------------------------------------------------------- hull


def test_default_hull_roll_period() -> None:
    t = HULL.roll_natural_period
    assert 9.0 <= t <= 10.0
    assert t == pytest.approx(9.53, abs=0.01)
    assert HULL.roll_natural_frequency == pytest.approx(2 * math.pi / t)


@pytest.mark.parametrize(
    "kwargs, msg",
    [
        (dict(length=-1.0), "length"),
        (dict(beam=0.0), "beam"),
        (dict(gm=float("nan")), "gm"),
        (dict(beam=200.0), "smaller than length"),
        (dict(draft=30.0), "draft < beam"),
        (dict(draft=1.0), "draft < beam"),
        (dict(roll_damping_ratio=1.5), "roll_damping_ratio"),
        (dict(kg=12.0), "metacentre"),
    ],
)
def test_hull_validation(kwargs, msg) -> None:
    with pytest.raises(ValueError, match=msg):
        ShipHull(**kwargs)


# ----------------------------------------------------------------------------- RAOs

W = np.linspace(0.0, 6.0, 3001)
HEADINGS = np.linspace(0.0, 2 * math.pi, 25)


def test_raos_finite_everywhere_and_decay_for_short_waves() -> None:
    for f in (heave_rao, pitch_rao, roll_rao):
        r = f(W[:, None], HEADINGS[None, :], HULL)
        assert r.shape == (W.size, HEADINGS.size) and np.iscomplexobj(r)
        assert np.all(np.isfinite(r))
        short = np.abs(f(np.array([3.0, 4.0, 6.0])[:, None], HEADINGS[None, :], HULL))
        assert short.max() < 1e-3, f.__name__


def test_long_wave_limits() -> None:
    w = 0.02  # 15 km wavelength
    k = w * w / hull.STANDARD_GRAVITY
    for b in HEADINGS:
        assert heave_rao(w, b) == pytest.approx(1.0, abs=1e-3)
        # Ship follows the surface: pitch = slope along y, roll = -slope along x.
        assert pitch_rao(w, b) == pytest.approx(-1j * k * math.cos(b), abs=1e-3 * k)
        # (roll keeps a damping phase of 2 zeta w / w_n = 0.003 rad at this frequency)
        assert roll_rao(w, b) == pytest.approx(-1j * k * math.sin(b), abs=5e-3 * k)
    assert heave_rao(0.0, HEAD) == 1.0
    assert pitch_rao(0.0, HEAD) == 0.0 and roll_rao(0.0, BEAM) == 0.0


def test_symmetric_heading_limits() -> None:
    for b in (HEAD, FOLLOWING, -math.pi, 2 * math.pi):
        np.testing.assert_array_equal(roll_rao(W, b), 0.0)
    for b in (BEAM, 3 * math.pi / 2, -math.pi / 2):
        np.testing.assert_array_equal(pitch_rao(W, b), 0.0)
    # Port/starboard mirror: roll flips sign, heave and pitch do not change.
    b = math.radians(60)
    np.testing.assert_allclose(roll_rao(W, -b), -roll_rao(W, b), atol=1e-15)
    np.testing.assert_allclose(heave_rao(W, -b), heave_rao(W, b), atol=1e-15)
    np.testing.assert_allclose(pitch_rao(W, -b), pitch_rao(W, b), atol=1e-15)
    # Head vs following at zero speed: same heave, opposite pitch.
    np.testing.assert_allclose(pitch_rao(W, HEAD), -pitch_rao(W, FOLLOWING), atol=1e-15)


def test_roll_peaks_near_natural_frequency() -> None:
    wn = HULL.roll_natural_frequency
    w = np.linspace(0.05, 3.0, 6000)
    r = np.abs(roll_rao(w, BEAM))
    w_peak = w[np.argmax(r)]
    assert abs(w_peak / wn - 1.0) < 0.05
    # Resonant amplification ~ 1 / (2 zeta) over the quasi-static slope response.
    k = wn * wn / hull.STANDARD_GRAVITY
    amp = r.max() / (k * hull.roll_effective_slope(wn, BEAM))
    assert amp == pytest.approx(1.0 / (2 * HULL.roll_damping_ratio), rel=0.05)


def test_effective_slope_reasonable() -> None:
    r = hull.roll_effective_slope(np.array([1e-3, HULL.roll_natural_frequency]), BEAM)
    assert r[0] == pytest.approx(1.0, abs=1e-5)
    # IMO weather criterion value 0.73 + 0.6 OG/d = 0.57 for this ship; ours is similar.
    assert 0.5 < r[1] < 0.8


# ----------------------------------------------------------------------------- synthesis


@pytest.mark.parametrize("seed, hs, tp, gamma", [(0, 2.0, 7.0, 3.3), (1, 5.0, 10.0, 1.0)])
def test_synthesised_elevation_reproduces_hs(seed, hs, tp, gamma) -> None:
    rng = np.random.default_rng(seed)
    waves = wave_elevation_components(hs, tp, gamma, rng=rng)
    assert waves.omega.shape == (200,)
    omega, amp, phase = waves  # unpacks as a tuple
    wp = 2 * math.pi / tp
    assert SYNTHESIS_BAND[0] * wp <= omega.min() and omega.max() <= SYNTHESIS_BAND[1] * wp
    assert np.all(np.diff(omega) > 0) and np.all((0 <= phase) & (phase < 2 * math.pi))
    assert waves.m0 == pytest.approx(hs * hs / 16 * jonswap_band_fraction(gamma), rel=1e-12)
    t = np.arange(0.0, 3 * 3600.0, 0.25)  # 3 hours at 0.25 s
    eta = waves.elevation(t)
    hs_measured = 4.0 * eta.std()
    assert hs_measured == pytest.approx(hs, rel=0.03)


def test_irregular_motion_shapes_and_channels() -> None:
    rec, waves = irregular_ship_motion(
        3.0, 9.0, BEAM, duration_s=120.0, rng=np.random.default_rng(3), return_waves=True
    )
    assert isinstance(rec, MotionRecord)
    assert rec.t0 == 0.0 and rec.t_end == pytest.approx(120.0) and len(rec) == 2401
    ch = rec.channels
    np.testing.assert_array_equal(ch[:, [0, 1, 5]], 0.0)  # sway, surge, yaw
    np.testing.assert_allclose(ch[:, 4], 0.0, atol=1e-15)  # beam seas: no pitch
    assert ch[:, 2].std() > 0.1 and ch[:, 3].std() > math.radians(0.5)
    # Starts at rest (ramp), then matches the RAO superposition exactly.
    pos, vel, _ = rec.evaluate(0.0)
    np.testing.assert_allclose(pos, 0.0, atol=1e-12)
    assert np.abs(vel).max() < 1e-5
    t = rec.t[rec.t > 25.0][::50]
    for j, f in ((2, heave_rao), (3, roll_rao)):
        c = waves.amplitude * np.exp(1j * waves.phase) * f(waves.omega, BEAM)
        ref = (np.exp(1j * np.outer(t, waves.omega)) @ c).real
        np.testing.assert_allclose(rec.position(t)[:, j], ref, atol=1e-10)
    # Without a ramp, heave in very long waves would equal the elevation; at least the
    # elevation and heave must be of the same order here.
    assert 0.3 < ch[rec.t > 20, 2].std() / waves.elevation(rec.t).std() < 1.5


def test_head_seas_no_roll_and_same_seed_identical() -> None:
    a = irregular_ship_motion(2.0, 8.0, HEAD, duration_s=60.0, rng=np.random.default_rng(11))
    b = irregular_ship_motion(2.0, 8.0, HEAD, duration_s=60.0, rng=np.random.default_rng(11))
    c = irregular_ship_motion(2.0, 8.0, HEAD, duration_s=60.0, rng=np.random.default_rng(12))
    np.testing.assert_array_equal(a.channels, b.channels)
    np.testing.assert_array_equal(a.t, b.t)
    assert not np.array_equal(a.channels, c.channels)
    np.testing.assert_array_equal(a.channels[:, 3], 0.0)
    assert np.abs(a.channels[:, 4]).max() > 0.0


def test_irregular_motion_validation() -> None:
    rng = np.random.default_rng(0)
    with pytest.raises(TypeError, match="Generator"):
        irregular_ship_motion(2.0, 8.0, HEAD, rng=np.random.RandomState(0))  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="hs"):
        irregular_ship_motion(0.0, 8.0, HEAD, rng=rng)
    with pytest.raises(ValueError, match="ramp_s"):
        irregular_ship_motion(2.0, 8.0, HEAD, duration_s=10.0, rng=rng, ramp_s=20.0)
    with pytest.raises(ValueError, match="heading"):
        irregular_ship_motion(2.0, 8.0, float("nan"), rng=rng)
    with pytest.raises(ValueError, match="n_components"):
        wave_elevation_components(2.0, 8.0, n_components=0, rng=rng)

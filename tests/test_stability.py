"""Tests for crane_rl.control.stability (seed thesis section 3.2, eqs. 3.10-3.18)."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy.optimize import brentq

from crane_rl.control import stability as st
from crane_rl.physics.constants import GRAVITY

G = GRAVITY
TWO_PI = 2 * math.pi
ZETA = 0.0033  # relative damping of the thesis's Fig. 3.1


def _sigma(k: float, delta: float, zeta: float = ZETA) -> float:
    """Re(rightmost root)/Omega at tau = delta T."""
    return st.rightmost_root(k, TWO_PI * delta, 1.0, zeta).real


@pytest.mark.parametrize("tau", [0.0, 0.7, 3.0])
def test_k0_rightmost_root_is_damped_pendulum(tau: float) -> None:
    om, c = 1.7, 0.05
    r = st.rightmost_root(0.0, tau, om, c)
    assert r == pytest.approx(complex(-c, math.sqrt(om**2 - c**2)), abs=1e-12)
    assert st.decay_rate(0.0, tau, om, c) == pytest.approx(c, abs=1e-12)


def test_first_order_quarter_period() -> None:
    om, c, k = 2.0, 0.01, 0.01
    added = st.decay_rate(k, 0.25 * TWO_PI / om, om, c) - c
    pred = k * om / 2
    assert abs(added - pred) / pred < 0.05


@pytest.mark.parametrize("delta", [0.1, 0.2, 0.4, 0.6, 0.75, 0.9])
def test_first_order_sine_law(delta: float) -> None:
    """Added decay ~ (k Omega/2) sin(Omega tau) for small k (error O(k^2))."""
    om, c, k = 0.8, 0.002, 0.005
    added = st.decay_rate(k, delta * TWO_PI / om, om, c) - c
    pred = k * om / 2 * math.sin(TWO_PI * delta)
    assert abs(added - pred) < 0.05 * k * om / 2


@pytest.mark.parametrize(
    "k,delta", [(0.4, 0.28), (0.5, 0.75), (-0.3, 0.25), (0.95, 0.1), (-0.9, 1.7), (0.7, 1.9), (0.2, 0.002)]
)
def test_roots_satisfy_characteristic_equation(k: float, delta: float) -> None:
    om, c = 0.6, 0.002
    tau = delta * TWO_PI / om
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # root count must match argument principle
        roots = st.characteristic_roots(k, tau, om, c, n_max=12)
    assert roots.size >= 2 + 2 * 12
    f = st.characteristic_function(roots, k, tau, om, c)
    scale = np.abs(roots**2 + 2 * c * roots) * (1 + np.abs(k * np.exp(-roots * tau))) + om**2
    assert np.max(np.abs(f) / scale) < 1e-11
    # conjugate symmetry, sorted by real part
    assert np.all(np.diff(roots.real) <= 1e-12)
    assert np.max(np.min(np.abs(roots[:, None] - np.conj(roots)[None, :]), axis=1)) < 1e-8
    # the rightmost root is the rightmost of a much larger set, neutral chain included
    many = st.characteristic_roots(k, tau, om, c, n_max=60, verify=False)
    r = st.rightmost_root(k, tau, om, c)
    assert r.real == pytest.approx(many[0].real, abs=1e-10)
    assert np.min(np.abs(many - r)) < 1e-8


def test_neutral_chain_asymptote() -> None:
    """High chain roots approach Re s = ln|k|/tau + Omega^2/(tau omega^2) (module docstring)."""
    k, tau = 0.5, 1.3
    roots = st.characteristic_roots(k, tau, 1.0, 0.0, n_max=40, verify=False)
    hi = roots[np.abs(roots.imag) > 100]
    pred = math.log(k) / tau + 1.0 / (tau * hi.imag**2)
    assert hi.size > 10
    assert np.max(np.abs(hi.real - pred)) < 1e-3


def test_chain_root_can_be_rightmost() -> None:
    r = st.rightmost_root(0.95, 0.1 * TWO_PI, 1.0, ZETA)
    assert r.imag == pytest.approx(math.pi / (0.1 * TWO_PI), rel=0.01)  # first chain root, not ~Omega


def _boundary_delay(k: float, lo: float, hi: float) -> float:
    grid = np.linspace(lo, hi, 16)
    vals = [_sigma(k, d) for d in grid]
    j = next(i for i in range(15) if vals[i] * vals[i + 1] < 0)
    return brentq(lambda d: _sigma(k, d), grid[j], grid[j + 1], xtol=1e-12)


def _time_domain_points() -> list[tuple[float, float]]:
    d_b = _boundary_delay(0.3, 0.3, 0.6)
    return [
        (0.4, 0.28),
        (0.1, 0.25),
        (0.5, 0.75),
        (-0.3, 0.25),
        (0.95, 0.1),
        (0.3, d_b - 0.02),
        (0.3, d_b + 0.02),
        (0.3, d_b - 0.005),
        (0.3, d_b + 0.005),
    ]


def test_chart_against_time_domain() -> None:
    """Envelope growth of the integrated DDE matches Re(rightmost root) within 1e-3 Omega."""
    for k, d in _time_domain_points():
        sig, sig_td = st.time_domain_check(k, d, ZETA, periods=40.0, steps_per_period=200)
        assert abs(sig_td - sig) < 1e-3, (k, d, sig, sig_td)
    # the boundary points really straddle sigma = 0
    pts = _time_domain_points()
    assert _sigma(*pts[5]) < 0 < _sigma(*pts[6])
    assert _sigma(*pts[7]) < 0 < _sigma(*pts[8])


def test_simulation_dimensional_and_rest_history() -> None:
    om, c, k = 3.0, 0.01, 0.4
    tau = 0.3 * TWO_PI / om
    t, mu, v = st.simulate_delay_equation(k, tau, om, c, 0.1, 40.0, 0.005, history="rest")
    assert t.shape == mu.shape == v.shape and mu[0] == 0.1
    growth = st.envelope_growth_rate(t, mu, t_start=15.0)
    assert growth == pytest.approx(st.rightmost_root(k, tau, om, c).real, abs=1e-3 * om)
    # tau = 0: ODE (1+k)(mu'' + 2c mu') + Omega^2 mu = 0
    t, mu, _ = st.simulate_delay_equation(0.3, 0.0, om, c, 1.0, 10.0, 0.002)
    wd = math.sqrt(om**2 / 1.3 - c**2)
    exact = np.exp(-c * t) * (np.cos(wd * t) + c / wd * np.sin(wd * t))
    assert np.max(np.abs(mu - exact)) < 1e-6


def test_design_points() -> None:
    # ship crane: L = 27.1 m (T = 10.44 s), k = 0.1, tau = 2.5 s, c = 0.002 1/s
    om = math.sqrt(G / 27.1)
    assert TWO_PI / om == pytest.approx(10.45, abs=0.02)
    ship = st.decay_rate(0.1, 2.5, om, 0.002)
    assert ship == pytest.approx(0.0340, abs=5e-4)
    assert ship > 0.002 + 0.8 * 0.1 * om / 2 * math.sin(om * 2.5)
    # tower crane scale model: L = 1 m (T = 2.0 s), k = 0.4, tau = 0.56 s
    om = math.sqrt(G / 1.0)
    tower = st.decay_rate(0.4, 0.56, om, 0.0033 * om)
    assert tower == pytest.approx(0.790, abs=5e-3)
    assert st.decay_rate(0.4, 0.56, om, 0.0) == pytest.approx(0.778, abs=5e-3)


def test_best_delay() -> None:
    om = math.sqrt(G / 1.0)
    period = TWO_PI / om
    tau, rate = st.best_delay(0.4, om, 0.0033 * om)
    # found 0.291 T (thesis: 0.28 T); the optimum is a kink where two root pairs cross
    assert 0.27 < tau / period < 0.31
    assert rate >= st.decay_rate(0.4, 0.28 * period, om, 0.0033 * om) - 1e-12
    assert rate == pytest.approx(st.decay_rate(0.4, tau, om, 0.0033 * om))
    # small gains: first-order theory puts the optimum at T/4 (k > 0) and 3T/4 (k < 0)
    assert st.best_delay(0.005, 1.0, 0.0)[0] / TWO_PI == pytest.approx(0.25, abs=0.01)
    assert st.best_delay(-0.005, 1.0, 0.0)[0] / TWO_PI == pytest.approx(0.75, abs=0.01)


def test_stability_boundary_satisfies_eqs_3_17_3_18() -> None:
    curves = st.stability_boundary(ZETA, np.linspace(0.0, 2.0, 101))
    assert len(curves) >= 4
    for d, k, ws in curves:
        th = TWO_PI * ws * d
        e317 = k * ws**2 * np.sin(th) + 2 * k * ZETA * ws * np.cos(th) + 2 * ZETA * ws
        e318 = ws**2 * (1 + k * np.cos(th)) - 2 * k * ZETA * ws * np.sin(th) - 1
        assert np.max(np.abs(e317)) < 1e-8 and np.max(np.abs(e318)) < 1e-8
        assert np.all(np.abs(k) <= 0.999)
    # the chart's boundary at k = 0.3 lies on one of the curves
    d_b = _boundary_delay(0.3, 0.3, 0.6)
    pts = st.stability_boundary(ZETA, np.array([d_b]))
    assert min(abs(k[0] - 0.3) for _, k, _ in pts) < 1e-6


def test_stability_chart_matches_pointwise() -> None:
    kg = np.array([-0.6, -0.1, 0.1, 0.4, 0.9])
    dg = np.array([0.0, 0.1, 0.28, 0.75, 1.3, 1.9])
    chart = st.stability_chart(kg, dg, ZETA)
    ref = np.array([[st.decay_rate(k, TWO_PI * d, 1.0, ZETA) for d in dg] for k in kg])
    assert chart.shape == (5, 6)
    assert np.allclose(chart, ref, atol=1e-12)
    assert chart[3, 2] > 0 and chart[3, 3] < 0  # tower design stable; k=0.4 at 0.75 T unstable


def test_check_gain_delay() -> None:
    om = 0.6
    period = TWO_PI / om
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert st.check_gain_delay(0.1, 2.5, om, 0.002, history_s=10.0) > 0
    for k in (1.0, -1.0, 1.5):
        with pytest.raises(ValueError, match="neutral"):
            st.check_gain_delay(k, 2.5, om)
    with pytest.raises(ValueError):
        st.check_gain_delay(0.1, -0.1, om)
    with pytest.raises(ValueError, match="history"):
        st.check_gain_delay(0.1, 2.5, om, history_s=2.0)
    with pytest.warns(st.UnstableGainWarning, match="growth rate") as rec:
        rate = st.check_gain_delay(0.5, 0.75 * period, om)
    assert rate < 0
    assert f"{-rate:.4g}" in str(rec[0].message) and "doubling time" in str(rec[0].message)
    assert issubclass(st.UnstableGainWarning, UserWarning)
    with pytest.raises(ValueError):
        st.rightmost_root(1.0, 1.0, 1.0)


@pytest.mark.slow
def test_write_stability_results(tmp_path) -> None:
    out = st.write_stability_results(tmp_path)
    for name in ("stability_chart.png", "damping_contours.png", "stability_chart.csv", "best_delay.csv", "README.md"):
        assert (tmp_path / name).stat().st_size > 0
    assert all(abs(a - b) < 1e-3 for *_, a, b in out["checks"])

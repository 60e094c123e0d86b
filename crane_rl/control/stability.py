"""Stability analysis of delayed-position feedback (DPF), seed thesis section 3.2.

The linearised controlled pendulum (eq. 3.10) is the *neutral* delay differential equation

    mu''(t) + 2c mu'(t) + Omega^2 mu(t) + k mu''(t - tau) + 2ck mu'(t - tau) = 0,

with Omega = sqrt(g/L), damping factor c (1/s; relative damping zeta_r = c/Omega), gain k and
delay tau.  Seeking mu = a exp(sigma t) cos(omega t + phi) (eq. 3.12) gives the characteristic
equation, whose real and imaginary parts are eqs. 3.13-3.14,

    f(s) = (s^2 + 2cs)(1 + k exp(-s tau)) + Omega^2 = 0,      s = sigma + i omega.

Putting sigma = 0 gives the stability boundary (eqs. 3.15-3.16); dividing by Omega^2 with
omega_s = omega/Omega, delta = tau/T (T = 2 pi/Omega) and zeta_r = c/Omega gives eqs. 3.17-3.18:

    k omega_s^2 sin(2 pi omega_s delta) + 2 k zeta_r omega_s cos(2 pi omega_s delta) + 2 zeta_r omega_s = 0
    omega_s^2 (1 + k cos(2 pi omega_s delta)) - 2 k zeta_r omega_s sin(2 pi omega_s delta) - 1 = 0

(the seed's OCR drops the minus signs of eq. 3.16/3.18; these are re-derived from f(i omega) = 0).

Neutral-equation limit |k| < 1.  Because mu'' appears delayed, f has, besides the two
"principal" roots that continue from s = -c +- i sqrt(Omega^2 - c^2) at k = 0, an infinite chain
of roots where 1 + k exp(-s tau) ~ 0, i.e. asymptotically

    s_n ~ (ln|k| + i(2 pi n + pi [k > 0])) / tau + Omega^2 / (tau omega_n^2)  (|n| -> infinity).

Their real parts tend to ln|k|/tau (the essential spectrum of the neutral equation); for |k| >= 1
that line is at or right of the imaginary axis, so infinitely many roots have Re s >= 0 and no
finite delay stabilises the loop (the difference operator mu'(t) + k mu'(t - tau) is not
stable).  For |k| < 1 the chain lies to the left, but its low-|n| members approach from the
right (the Omega^2/(tau omega^2) correction) and can cross into Re s > 0 for |k| close to 1 and
long delays, so they are included in every rightmost-root search below.

Root finding (`characteristic_roots`): vectorised damped Newton iteration (analytic f') from
(i) the k = 0 root, (ii) the roots of the quadratic obtained by freezing exp(-s tau) at
s = i Omega (first-order theory), (iii) a short continuation in k from 0, (iv) the asymptotic
chain points s_n above (with and without the correction), plus three real parts on each
half-strip pi/tau of |Im s| <= 4 Omega where the chain is strongly perturbed, and (v) a 6 x 8 grid
over -1.5 <= Re s/Omega <= 1, 0 < Im s/Omega <= 3 where the principal roots and the low chain
roots live.  Only Im >= 0 is searched; conjugates are added (f has real coefficients).
The number of roots in the rectangle |Im s| <= W, sigma_L <= Re s <= sigma_R (W midway between
chain roots) is checked with the argument principle (phase of f on the contour, intervals
bisected until every phase step is < 0.4 rad); sigma_L and sigma_R are rigorous bounds (no
root lies outside them, see `_real_part_bounds`).  If the count disagrees, a grid of extra
Newton starts is added.  Newton runs until the step is < 1e-13 (1 + |s|);
``tests/test_stability.py::test_roots_satisfy_characteristic_equation`` checks the residuals.
`rightmost_root` additionally certifies that no root with a larger real part lies above
|Im s| = W: any root with Re s >= sigma* satisfies |s (s + 2c)| <= Omega^2 / (1 - |k| e^{-sigma* tau}),
and W is enlarged until it exceeds that bound.  Charts (`stability_chart`, `best_delay`) run
the same starts (without (iii)) for a whole row of delays in one vectorised Newton call, with
the same certificate; ``tests/test_stability.py::test_stability_chart_matches_pointwise`` checks
them against the argument-principle-checked search.

Time-domain cross-check (`simulate_delay_equation`): RK4 on the neutral form; envelope growth
rates agree with Re(rightmost root) (the agreement is measured in results/stability/README.md and
``tests/test_stability.py::test_chart_against_time_domain``).

Everything works in units of Omega internally (s~ = s/Omega, tau~ = Omega tau, zeta = c/Omega).

Filtered, sampled loop (`filtered_characteristic`, `filtered_rightmost_root`).  The law reads the
delayed angle and its rate from a window sampled every dt, through linear interpolation and
central differences or through the centred Savitzky-Golay fit of
``crane_rl.control.delay_line.filtered_value_rate``; both reads are FIR filters,
V(s) = sum_j w_j exp(-s d_j) for the value and R(s) = sum_j r_j exp(-s d_j) for the rate, with
tap delays d_j = lead + (age of sample j) measured from the instant t + lead the reference is for
(the look-ahead cancels the drive's one-period lag, so d_j is the delay the loop sees).  The
drive follows the PD law x' = R mu + Kp (V mu - x) for the suspension point x (per k L), so
X = (R + Kp V)/(s + Kp) mu and eq. 3.10's k exp(-s tau) becomes k H(s), H = (R + Kp V)/(s + Kp):

    f(s) = (s + Kp)(s^2 + 2cs + Omega^2) + k s (s + 2c) sum_j (r_j + Kp w_j) exp(-s d_j) = 0

(for Kp = 0 divided by s, which removes the drift mode s = 0).  In the continuum limit R = s V,
V = exp(-s tau) this is (s + Kp) times eq. 3.10's f.  It is a multi-delay quasi-polynomial
P(s) + Q(s) E(s) with deg P = deg Q + 1: retarded, not neutral, so for Re s >= sigma_0 every root
obeys |P(s)| <= |Q(s)| sum_j |a_j| exp(-sigma_0 d_j), which bounds |s| by a radius rho.  The
rightmost root is found by Newton iteration (from eq. 3.10's rightmost root and a start grid)
and certified by the argument principle on the rectangle [sigma_0, rho] x [-rho, rho]
(sigma_0 a quarter of Omega left of the candidate): the count must equal the roots found there.
"""

from __future__ import annotations

import csv
import math
import time
import warnings
from pathlib import Path

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from crane_rl.control.delay_line import filtered_value_rate
from crane_rl.physics.constants import GRAVITY

__all__ = [
    "UnstableGainWarning",
    "characteristic_function",
    "characteristic_roots",
    "rightmost_root",
    "decay_rate",
    "best_delay",
    "stability_boundary",
    "stability_chart",
    "check_gain_delay",
    "filtered_taps",
    "filtered_characteristic",
    "filtered_rightmost_root",
    "filtered_decay_rate",
    "simulate_delay_equation",
    "envelope_growth_rate",
    "time_domain_check",
    "write_stability_results",
]

TWO_PI = 2.0 * math.pi


class UnstableGainWarning(UserWarning):
    """The gain-delay pair lies outside the stable region of eq. 3.10."""


# --------------------------------------------------------------------------------------------
# characteristic function (nondimensional: Omega = 1)
# --------------------------------------------------------------------------------------------
def _f(s: np.ndarray, k: float, tau: float, zeta: float) -> np.ndarray:
    return (s * s + 2 * zeta * s) * (1 + k * np.exp(-s * tau)) + 1.0


def _df(s: np.ndarray, k: float, tau: float, zeta: float) -> np.ndarray:
    e = k * np.exp(-s * tau)
    return (2 * s + 2 * zeta) * (1 + e) - tau * (s * s + 2 * zeta * s) * e


def _scale(s: np.ndarray, k: float, tau: float, zeta: float) -> np.ndarray:
    p = np.abs(s * s + 2 * zeta * s)
    return p * (1 + np.abs(k * np.exp(-s * tau))) + 1.0


def characteristic_function(
    s: complex | np.ndarray, k: float, tau: float, omega_n: float, c: float = 0.0
) -> complex | np.ndarray:
    """f(s) = s^2 + 2cs + Omega^2 + k (s^2 + 2cs) exp(-s tau) (eqs. 3.10, 3.13-3.14), dimensional."""
    s = np.asarray(s, dtype=complex)
    return (s * s + 2 * c * s) * (1 + k * np.exp(-s * tau)) + omega_n**2


def _newton(
    s0: np.ndarray, k: float, tau: float | np.ndarray, zeta: float, iters: int = 60, box: tuple | None = None
) -> np.ndarray:
    """Vectorised damped Newton.  ``tau`` and the ``box`` entries (re_min, re_max, im_max) may be
    arrays of the shape of s0 (one problem per element).  Iterates leaving the box, or not
    converged to |f| <= 1e-10 (relative to the size of f's terms), come back as NaN."""
    shape0 = np.shape(s0)
    s = np.asarray(s0, dtype=complex).ravel().copy()
    tau_a = np.broadcast_to(np.asarray(tau, dtype=float), shape0).ravel()
    bx = None if box is None else [np.broadcast_to(np.asarray(b, float), shape0).ravel() for b in box]
    active = np.nonzero(np.isfinite(s))[0]  # NaN = padding
    for _ in range(iters):
        x, t = s[active], tau_a[active]
        step = _f(x, k, t, zeta) / _df(x, k, t, zeta)
        step[~np.isfinite(step)] = 0.0
        cap = 1.0 + 0.1 * np.abs(x)
        a = np.abs(step)
        big = a > cap
        step[big] *= cap[big] / a[big]
        x = x - step
        s[active] = x
        keep = a > 1e-13 * (1 + np.abs(x))
        if bx is not None:
            out = (x.real < bx[0][active]) | (x.real > bx[1][active]) | (np.abs(x.imag) > bx[2][active])
            s[active[out]] = np.nan
            keep &= ~out
        active = active[keep]
        if active.size == 0:
            break
    ok = np.isfinite(s) & (np.abs(_f(s, k, tau_a, zeta)) <= 1e-10 * _scale(s, k, tau_a, zeta))
    s[~ok] = np.nan
    return s.reshape(shape0)


def _dedupe(roots: np.ndarray, tol: float = 1e-7) -> np.ndarray:
    """Drop near-duplicates (distance <= tol (1 + |s|)): coarse rounding, then a pairwise pass."""
    if roots.size < 2:
        return roots
    q = 1e-9 * (1 + np.abs(roots))
    _, idx = np.unique(np.round(roots.real / q) + 1j * np.round(roots.imag / q), return_index=True)
    roots = roots[idx]
    d = np.abs(roots[:, None] - roots[None, :]) <= tol * (1 + np.abs(roots))[:, None]
    return roots[~np.triu(d, 1).any(axis=0)]


def _real_part_bounds(k: float, tau: float, zeta: float) -> tuple[float, float]:
    """Rigorous (nondimensional) bounds sigma_L < Re s < sigma_R for every root of f (zeta < 0.75).

    Left: for Re s <= sigma_L with |k| e^{-sigma_L tau} >= 2 and sigma_L <= -2 we have
    |1 + k e^{-s tau}| >= 1 and |s (s + 2 zeta)| >= 2 (2 - 2 zeta) > 1, so f != 0.
    Right: for Re s >= 0, |1 + k e^{-s tau}| >= 1 - |k|, hence a root has
    |s|(|s| - 2 zeta) <= 1/(1 - |k|).
    """
    sig_l = min(-2.0, (math.log(abs(k)) - math.log(2.0)) / tau) - 0.37
    sig_r = zeta + math.sqrt(zeta**2 + 1.0 / (1.0 - abs(k))) + 0.53
    return sig_l, sig_r


def _edge_height(k: float, tau: float, n_chain: int, im_min: float) -> float:
    """Height W of the search rectangle, placed midway between neutral-chain roots."""
    off = 0.0 if k > 0 else math.pi  # chain asymptotes at odd (k>0) / even (k<0) multiples of pi/tau
    m = max(n_chain, math.ceil((im_min * tau - off) / TWO_PI))
    return (TWO_PI * m + off) / tau


def _count_roots(k: float, tau: float, zeta: float, sig_l: float, sig_r: float, w: float) -> int:
    """Argument principle on the rectangle [sig_l, sig_r] x [-w, w] (adaptive bisection of the
    contour until every phase step is < 0.4 rad)."""
    corners = [complex(sig_r, -w), complex(sig_r, w), complex(sig_l, w), complex(sig_l, -w)]
    total = 0.0
    for a, b in zip(corners, corners[1:] + corners[:1]):
        u = np.linspace(0.0, 1.0, 256 + int(8 * abs(b - a) * tau))  # ~8 samples per radian of e^{-s tau}
        ph = np.angle(_f(a + (b - a) * u, k, tau, zeta))
        for _ in range(80):  # bisect every interval whose phase step is not small
            d = (np.diff(ph) + np.pi) % TWO_PI - np.pi
            bad = np.nonzero(np.abs(d) > 0.4)[0]
            if bad.size == 0:
                break
            um = 0.5 * (u[bad] + u[bad + 1])
            u = np.insert(u, bad + 1, um)
            ph = np.insert(ph, bad + 1, np.angle(_f(a + (b - a) * um, k, tau, zeta)))
        total += d.sum()
    return int(round(total / TWO_PI))


def _quad_roots(a: complex, zeta: float) -> np.ndarray:
    """Roots of a (s^2 + 2 zeta s) + 1 = 0."""
    d = np.sqrt(complex(zeta * zeta - 1.0 / a))
    return np.array([-zeta + d, -zeta - d])


# Newton starts on a small grid where the principal roots and the strongly perturbed low
# neutral-chain roots live (nondimensional, upper half plane)
_LOW_GRID = (np.linspace(-1.5, 1.0, 6)[None, :] + 1j * np.linspace(0.1, 3.0, 8)[:, None]).ravel()


def _starts(k: float, tau: float, zeta: float, w: float, extra: np.ndarray | None) -> np.ndarray:
    """Newton starts (Im >= 0) for the roots with |Im s| <= w (nondimensional; see module doc)."""
    starts = [complex(-zeta, math.sqrt(max(1 - zeta**2, 0.0)))]
    # first-order guess: freeze exp(-s tau) at s = i
    starts += list(_quad_roots(1.0 + k * np.exp(-1j * tau), zeta))
    if extra is not None:
        starts += list(np.asarray(extra, dtype=complex).ravel())
    else:  # continuation in k from 0 along the principal root
        s = starts[0]
        for kk in np.linspace(0.0, k, 9)[1:]:
            r = _newton(np.array([s]), kk, tau, zeta, iters=30)
            if np.isfinite(r[0]):
                s = r[0]
                starts.append(s)
    # neutral chain
    off = math.pi if k > 0 else 0.0
    n_hi = int(math.ceil(w * tau / TWO_PI)) + 1
    n = np.arange(0, n_hi + 1)
    s0 = (math.log(abs(k)) + 1j * (TWO_PI * n + off)) / tau
    corr = np.where(np.abs(s0) > 1.0, -1.0 / (tau * s0**2 + 1e-300), 0.0)
    starts += list(s0 + corr) + list(s0)
    # low chain strips (|Im| <= 4 Omega), where the chain is strongly perturbed: more real parts
    y = np.arange(0.0, min(4.0, w) + 1e-9, math.pi / tau) + 0.05  # off the real axis
    x = np.array([0.5 * math.log(abs(k)) / tau, -0.25, 0.25])
    starts += list((x[None, :] + 1j * y[:, None]).ravel())
    starts += list(np.conj(starts))
    starts = np.concatenate([np.asarray(starts, dtype=complex), _LOW_GRID])
    return starts[starts.imag >= 0]  # real coefficients: search Im >= 0, mirror afterwards


def _roots_nd(
    k: float,
    tau: float,
    zeta: float,
    n_chain: int = 10,
    im_min: float = 4.0,
    verify: bool = True,
    extra: np.ndarray | None = None,
) -> tuple[np.ndarray, float]:
    """All roots (nondimensional) with |Im s| <= W; returns (roots sorted by -Re, W).

    ``extra``: additional Newton starts (e.g. roots at a neighbouring grid point); when given,
    the continuation in k is skipped.
    """
    if k == 0.0 or tau == 0.0:  # (1 + k)(s^2 + 2 zeta s) + 1 = 0
        r = _quad_roots(1.0 + k, zeta)
        return r[np.argsort(-r.real, kind="stable")], math.inf
    w = _edge_height(k, tau, n_chain, im_min)
    starts = _starts(k, tau, zeta, w, extra)
    sig_l, sig_r = _real_part_bounds(k, tau, zeta)
    box = (sig_l - 1.0, sig_r + 1.0, 1.5 * w + 2.0)
    roots = _newton(starts, k, tau, zeta, box=box)
    roots = roots[np.isfinite(roots)]
    roots = _dedupe(np.concatenate([roots, np.conj(roots)]))

    def inside(r: np.ndarray) -> np.ndarray:
        return r[(np.abs(r.imag) <= w) & (r.real > sig_l) & (r.real < sig_r)]

    roots = inside(roots)
    if verify:
        expected = _count_roots(k, tau, zeta, sig_l, sig_r, w)
        if roots.size != expected:
            # extra starts: a grid fine on the scale of the chain spacing 2 pi/tau and of Omega
            ny = 16 + int(16 * w * tau / math.pi)
            gx, gy = np.meshgrid(np.linspace(sig_l, sig_r, 24), np.linspace(-w, w, ny))
            hx, hy = np.meshgrid(np.linspace(max(sig_l, -4.0), sig_r, 24), np.linspace(-4.0, 4.0, 33))
            extra = _newton(np.concatenate([(gx + 1j * gy).ravel(), (hx + 1j * hy).ravel()]), k, tau, zeta)
            extra = extra[np.isfinite(extra)]
            roots = inside(_dedupe(np.concatenate([roots, extra])))
            if roots.size != expected:
                warnings.warn(
                    f"characteristic_roots: found {roots.size} roots, argument principle "
                    f"says {expected} (k={k}, tau~={tau:.4g})",
                    RuntimeWarning,
                    stacklevel=3,
                )
    return roots[np.argsort(-roots.real, kind="stable")], w


def characteristic_roots(
    k: float,
    tau: float,
    omega_n: float,
    c: float = 0.0,
    n_max: int = 10,
    im_max: float | None = None,
    verify: bool = True,
) -> np.ndarray:
    """Roots of the characteristic equation of eq. 3.10 (real/imag parts: eqs. 3.13-3.14).

    Returns every root s (1/s, complex, conjugate pairs both included) with
    |Im s| <= W, sorted by decreasing real part.  W is at least ``im_max`` (default 4 Omega) and
    covers at least ``n_max`` neutral-chain roots in the upper half plane; it is placed midway
    between chain roots.  With ``verify`` the number of roots is checked with the argument
    principle (see module docstring for the method and accuracy).  For k = 0 or tau = 0 the
    equation is the quadratic (1 + k)(s^2 + 2cs) + Omega^2 = 0 and its two roots are returned.
    """
    _check_k(k)
    if tau < 0:
        raise ValueError(f"tau must be >= 0, got {tau}")
    im_min = 4.0 if im_max is None else im_max / omega_n
    r, _ = _roots_nd(float(k), float(tau) * omega_n, float(c) / omega_n, n_max, im_min, verify)
    return r * omega_n


def _rightmost_nd(k: float, tau: float, zeta: float, verify: bool = True, extra: np.ndarray | None = None) -> complex:
    n_chain = 4
    while True:
        roots, w = _roots_nd(k, tau, zeta, n_chain=n_chain, im_min=3.0, verify=verify, extra=extra)
        top = roots[0]
        if not math.isfinite(w):
            return complex(top)
        q = abs(k) * math.exp(-top.real * tau)
        if q < 1.0:
            bound = zeta + math.sqrt(zeta**2 + 1.0 / (1.0 - q))
            if bound <= w:
                return complex(top)
        if n_chain > 2000:
            warnings.warn("rightmost_root: search height capped; result not certified", RuntimeWarning, stacklevel=2)
            return complex(top)
        n_chain *= 4


def _rightmost_batch(k: float, taus: np.ndarray, zeta: float) -> np.ndarray:
    """Rightmost roots (nondimensional) for one gain and many delays, one vectorised Newton run.

    Same starts as `_rightmost_nd` minus the continuation in k; points whose certificate
    (search height vs the bound of the module docstring) fails are redone by `_rightmost_nd`.
    """
    taus = np.asarray(taus, dtype=float)
    out = np.full(taus.shape, np.nan, dtype=complex)
    idx = [j for j, t in enumerate(taus) if t > 0 and k != 0]
    for j in set(range(taus.size)) - set(idx):
        out[j] = _rightmost_nd(k, float(taus[j]), zeta, verify=False)
    if not idx:
        return out
    ws = [_edge_height(k, float(taus[j]), 4, 3.0) for j in idx]
    st_list = [_starts(k, float(taus[j]), zeta, w, np.array([], complex)) for j, w in zip(idx, ws)]
    n = max(len(a) for a in st_list)
    S = np.full((len(idx), n), np.nan, dtype=complex)
    for r, a in enumerate(st_list):
        S[r, : len(a)] = a
    tau_m = taus[idx][:, None]
    w_m = np.asarray(ws)[:, None]
    bounds = np.array([_real_part_bounds(k, float(taus[j]), zeta) for j in idx])
    box = (bounds[:, :1] - 1.0, bounds[:, 1:] + 1.0, 1.5 * w_m + 2.0)
    R = _newton(S, k, tau_m, zeta, box=box)
    R = np.where(np.abs(R.imag) <= w_m, R, np.nan)
    re = np.where(np.isfinite(R.real), R.real, -np.inf)
    best = R[np.arange(len(idx)), np.argmax(re, axis=1)]
    for r, j in enumerate(idx):
        top = best[r]
        q = abs(k) * math.exp(-top.real * taus[j]) if np.isfinite(top) else math.inf
        if q < 1.0 and zeta + math.sqrt(zeta**2 + 1.0 / (1.0 - q)) <= ws[r]:
            out[j] = complex(top.real, abs(top.imag))
        else:
            out[j] = _rightmost_nd(k, float(taus[j]), zeta, verify=False)
    return out


def rightmost_root(k: float, tau: float, omega_n: float, c: float = 0.0, verify: bool = True) -> complex:
    """Root of eq. 3.10's characteristic equation with the largest real part (1/s).

    Usually the principal root continuing from i Omega at k = 0; the neutral chain is searched
    too, and the search height is enlarged until no root with a larger real part can exist
    above it (bound in the module docstring).  The returned root has Im >= 0.
    """
    _check_k(k)
    if tau < 0:
        raise ValueError(f"tau must be >= 0, got {tau}")
    r = _rightmost_nd(float(k), float(tau) * omega_n, float(c) / omega_n, verify) * omega_n
    return complex(r.real, abs(r.imag))


def decay_rate(k: float, tau: float, omega_n: float, c: float = 0.0) -> float:
    """Decay rate -Re(rightmost root) (1/s) of the swing under DPF (eqs. 3.12-3.14); < 0 is growth."""
    return -rightmost_root(k, tau, omega_n, c).real


def best_delay(
    k: float, omega_n: float, c: float = 0.0, tau_range: tuple[float, float] | None = None, n_grid: int = 121
) -> tuple[float, float]:
    """Delay (s) that maximises the decay rate for gain k, and that decay rate (1/s).

    Grid search over ``tau_range`` (default (0, T]) then bounded Brent refinement.  tau = 0
    itself is excluded (the grid starts at 1e-3 T): there the equation degenerates to an ODE
    whose decay rate c is not the limit of the delayed loop's (for k < 0 the small-delay loop
    is unstable).
    """
    _check_k(k)
    period = TWO_PI / omega_n
    lo, hi = tau_range if tau_range is not None else (0.0, period)
    lo = max(lo, 1e-3 * period)
    zeta = c / omega_n
    grid = np.linspace(lo, hi, n_grid)
    roots = _rightmost_batch(float(k), grid * omega_n, zeta)
    vals = -roots.real * omega_n
    i = int(np.argmax(vals))
    a, b = grid[max(i - 1, 0)], grid[min(i + 1, n_grid - 1)]
    start = roots[i : i + 1]

    def rate(t: float) -> float:  # fast path (no argument-principle count)
        return -_rightmost_nd(float(k), t * omega_n, zeta, verify=False, extra=start).real * omega_n

    res = minimize_scalar(lambda t: -rate(t), bounds=(a, b), method="bounded", options={"xatol": 1e-6 * period})
    t_best = float(res.x) if -res.fun >= vals[i] else float(grid[i])
    return t_best, decay_rate(k, t_best, omega_n, c)  # final value with the verified search


# --------------------------------------------------------------------------------------------
# stability boundary (eqs. 3.17-3.18) and chart (Figs. 3.1-3.2)
# --------------------------------------------------------------------------------------------
def _g(ws: np.ndarray, zeta: float) -> np.ndarray:
    """k exp(-i theta) at s = i omega (nondimensional): (1 - ws^2 + 2i zeta ws)/(ws^2 - 2i zeta ws)."""
    return (1 - ws**2 + 2j * zeta * ws) / (ws**2 - 2j * zeta * ws)


def stability_boundary(
    c_rel: float = 0.0033, delta_grid: np.ndarray | None = None, k_max: float = 0.999, omega_s_max: float | None = None
) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Curves in the (delta = tau/T, k) plane where a root crosses the imaginary axis (sigma = 0).

    For each delta in ``delta_grid`` (default 0..2, 801 points) eqs. 3.17-3.18 are solved for all
    (omega_s, k) with |k| <= k_max: eliminating k, they say that
    k = G(omega_s) exp(2 pi i omega_s delta) must be real, G = (1 - omega_s^2 + 2i zeta_r omega_s) /
    (omega_s^2 - 2i zeta_r omega_s); the real roots omega_s of its imaginary part are bracketed on a
    fine grid and refined by (vectorised) bisection.  Solutions are grouped into branches by the
    integer m = (2 pi omega_s delta + arg G)/pi (constant along a branch; k has sign (-1)^m) and
    each branch is returned as arrays (delta, k, omega_s) ordered along the curve (by omega_s).
    Which side is stable follows from `stability_chart`.
    """
    zeta = c_rel
    deltas = np.linspace(0.0, 2.0, 801) if delta_grid is None else np.asarray(delta_grid, float)
    deltas = deltas[deltas > 0]
    if omega_s_max is None:  # |G| = k_max reached near omega_s ~ 1/sqrt(1 - k_max)
        omega_s_max = 1.5 / math.sqrt(1.0 - k_max) + 2.0
    if deltas.size == 0:
        return []

    def h(x: np.ndarray, d: np.ndarray) -> np.ndarray:
        return np.imag(_g(x, zeta) * np.exp(1j * TWO_PI * x * d))

    ws = np.linspace(1e-3, omega_s_max, int(400 + 40 * omega_s_max * deltas.max()))
    hv = h(ws[None, :], deltas[:, None])
    di, wj = np.nonzero(np.sign(hv[:, :-1]) * np.sign(hv[:, 1:]) < 0)
    d = deltas[di]
    lo, hi, hlo = ws[wj], ws[wj + 1], hv[di, wj]
    for _ in range(55):  # vectorised bisection of every bracket
        mid = 0.5 * (lo + hi)
        hm = h(mid, d)
        left = np.sign(hm) == np.sign(hlo)
        lo, hlo = np.where(left, mid, lo), np.where(left, hm, hlo)
        hi = np.where(left, hi, mid)
    x = 0.5 * (lo + hi)
    gx = _g(x, zeta)
    kk = np.real(gx * np.exp(1j * TWO_PI * x * d))
    m = np.round((TWO_PI * x * d + np.angle(gx)) / math.pi).astype(int)
    ok = np.abs(kk) <= k_max
    out = []
    for mm in np.unique(m[ok]):
        sel = ok & (m == mm)
        order = np.argsort(x[sel], kind="stable")
        out.append((d[sel][order], kk[sel][order], x[sel][order]))
    return out


def stability_chart(
    k_grid: np.ndarray, delta_grid: np.ndarray, c_rel: float = 0.0033, verify: bool = False
) -> np.ndarray:
    """Decay-rate map -Re(rightmost root)/Omega over gains k_grid x delays delta_grid (= tau/T).

    Returns an array of shape (len(k_grid), len(delta_grid)); positive = stable (Fig. 3.1's
    unshaded region), the values are what Fig. 3.2's damping contours show (units of Omega).
    ``verify`` runs the argument-principle count at every point (slower).
    """
    taus = TWO_PI * np.asarray(delta_grid, dtype=float)
    out = np.empty((len(k_grid), len(delta_grid)))
    for i, k in enumerate(k_grid):
        _check_k(k)
        if verify:
            out[i] = [-_rightmost_nd(float(k), float(t), c_rel, True).real for t in taus]
        else:
            out[i] = -_rightmost_batch(float(k), taus, c_rel).real
    return out


# --------------------------------------------------------------------------------------------
# controller-side validation
# --------------------------------------------------------------------------------------------
def _check_k(k: float) -> None:
    if not math.isfinite(k) or abs(k) >= 1.0:
        raise ValueError(
            f"|k| = {abs(k)} >= 1: eq. 3.10 is a neutral delay equation and its difference operator "
            "mu'(t) + k mu'(t - tau) is unstable for |k| >= 1 (a chain of characteristic roots has "
            "Re s -> ln|k|/tau >= 0), so no delay stabilises it; use |k| < 1"
        )


def check_gain_delay(k: float, tau: float, omega_n: float, c: float = 0.0, history_s: float | None = None) -> float:
    """Validate a DPF gain/delay pair against eq. 3.10's stability; return the decay rate (1/s).

    Raises ValueError for |k| >= 1 (neutral-equation limit), tau < 0 or non-finite inputs,
    tau > history_s (the delay line cannot supply mu(t - tau)).  Issues UnstableGainWarning with
    the predicted growth rate and doubling/e-folding time when the decay rate is <= 0.
    """
    _check_k(k)
    if not (math.isfinite(tau) and math.isfinite(omega_n) and omega_n > 0 and math.isfinite(c)):
        raise ValueError(f"invalid tau={tau}, omega_n={omega_n}, c={c}")
    if tau < 0:
        raise ValueError(f"delay tau must be >= 0, got {tau}")
    if history_s is not None and tau > history_s:
        raise ValueError(f"delay tau={tau} s exceeds the available history of {history_s} s")
    rate = decay_rate(k, tau, omega_n, c)
    if rate <= 0:
        growth = -rate
        doubling = math.log(2.0) / growth if growth > 0 else math.inf
        warnings.warn(
            f"DPF gain k={k}, delay tau={tau} s (tau/T={tau * omega_n / TWO_PI:.3f}) is outside the "
            f"stable region of eq. 3.10: predicted growth rate {growth:.4g} 1/s "
            f"(doubling time {doubling:.4g} s)",
            UnstableGainWarning,
            stacklevel=2,
        )
    return rate


# --------------------------------------------------------------------------------------------
# filtered, sampled loop (module docstring)
# --------------------------------------------------------------------------------------------
def filtered_taps(tau: float, dt: float, lead: float, half_width: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(d_j, w_j, r_j): the delays (s) and value / rate taps of the law's read of mu(t - tau).

    The read is linear in the window, so its taps are its response to the unit samples (the
    identity matrix as the window); exactly the law's arithmetic, filtered or not.
    """
    read = max(tau - lead, 0.0)
    n = int(math.ceil(read / dt + 0.5 - 1e-9)) + int(half_width) + 2
    value, rate = filtered_value_rate(np.eye(n), dt, read, int(half_width))
    keep = (value != 0) | (rate != 0)
    delays = lead + (n - 1 - np.arange(n)) * dt
    return delays[keep], np.asarray(value)[keep], np.asarray(rate)[keep]


def _quasi_poly(k: float, omega_n: float, c: float, kp: float, taps) -> tuple[np.ndarray, np.ndarray, tuple]:
    """Coefficients of P and Q (highest first) and (d_j, a_j) of f = P + Q sum_j a_j exp(-s d_j)."""
    d, w, r = taps
    pendulum = np.array([1.0, 2 * c, omega_n**2])
    if kp > 0:
        p, q = np.polymul([1.0, kp], pendulum), k * np.array([1.0, 2 * c, 0.0])
    else:
        p, q = pendulum, k * np.array([1.0, 2 * c])
    return p, q, (np.asarray(d, float), np.asarray(r + kp * w, float))


def _qp_eval(s: np.ndarray, p, q, da) -> tuple[np.ndarray, np.ndarray]:
    d, a = da
    e = np.exp(-s[..., None] * d) * a
    big_e, de = e.sum(axis=-1), -(e * d).sum(axis=-1)
    f = np.polyval(p, s) + np.polyval(q, s) * big_e
    df = np.polyval(np.polyder(p), s) + np.polyval(np.polyder(q), s) * big_e + np.polyval(q, s) * de
    return f, df


def filtered_characteristic(
    s: complex | np.ndarray, k: float, omega_n: float, c: float, kp: float, taps
) -> complex | np.ndarray:
    """f(s) of the filtered, sampled loop (module docstring); ``taps`` from :func:`filtered_taps`."""
    p, q, da = _quasi_poly(k, omega_n, c, kp, taps)
    return _qp_eval(np.asarray(s, dtype=complex), p, q, da)[0]


def _qp_radius(p, q, da, sigma0: float) -> float:
    """rho: no root with Re s >= sigma0 has |s| >= rho (|P| >= |Q| sum |a_j| e^{-sigma0 d_j} beyond)."""
    d, a = da
    bound = float(np.sum(np.abs(a) * np.exp(-sigma0 * d)))
    poly = -np.abs(np.asarray(p, float))
    poly[0] = abs(p[0])
    poly[1:] -= bound * np.abs(np.asarray(q, float))
    roots = np.roots(poly)
    real = roots[np.abs(roots.imag) < 1e-9 * (1 + np.abs(roots))].real
    return float(max(real.max(initial=0.0), abs(sigma0))) * 1.05 + 1.0


def _qp_count(p, q, da, sig_l: float, rho: float) -> int:
    """Argument principle on [sig_l, rho] x [-rho, rho] (adaptive, every phase step < 0.4 rad)."""
    corners = [complex(rho, -rho), complex(rho, rho), complex(sig_l, rho), complex(sig_l, -rho)]
    d_max = float(np.max(da[0]))
    total = 0.0
    for a, b in zip(corners, corners[1:] + corners[:1]):
        u = np.linspace(0.0, 1.0, 256 + int(8 * abs(b - a) * d_max))
        ph = np.angle(_qp_eval(a + (b - a) * u, p, q, da)[0])
        for _ in range(80):
            step = (np.diff(ph) + np.pi) % TWO_PI - np.pi
            bad = np.nonzero(np.abs(step) > 0.4)[0]
            if bad.size == 0:
                break
            um = 0.5 * (u[bad] + u[bad + 1])
            u = np.insert(u, bad + 1, um)
            ph = np.insert(ph, bad + 1, np.angle(_qp_eval(a + (b - a) * um, p, q, da)[0]))
        total += step.sum()
    return int(round(total / TWO_PI))


def _qp_newton(s0: np.ndarray, p, q, da, scale: float, iters: int = 80) -> np.ndarray:
    s = np.asarray(s0, dtype=complex).copy()
    for _ in range(iters):
        f, df = _qp_eval(s, p, q, da)
        step = np.where(df != 0, f / np.where(df != 0, df, 1.0), 0.0)
        cap = scale * (1.0 + 0.1 * np.abs(s) / scale)
        a = np.abs(step)
        step = np.where(a > cap, step * cap / np.maximum(a, 1e-300), step)
        s = s - step
        if np.all(np.abs(step) <= 1e-13 * (scale + np.abs(s))):
            break
    f, _ = _qp_eval(s, p, q, da)
    size = np.abs(np.polyval(np.abs(p), np.abs(s))) + 1.0
    return np.where(np.isfinite(s) & (np.abs(f) <= 1e-9 * size), s, np.nan)


def filtered_rightmost_root(
    k: float, tau: float, omega_n: float, c: float, dt: float, lead: float, half_width: int, kp: float
) -> complex:
    """Rightmost root (1/s, Im >= 0) of the filtered, sampled loop, certified by the argument principle.

    ``half_width`` in samples of dt (0: the unfiltered sampled law); ``kp``: the PD tracking gain.
    """
    _check_k(k)
    taps = filtered_taps(tau, dt, lead, half_width)
    p, q, da = _quasi_poly(k, omega_n, c, kp, taps)
    guess = rightmost_root(k, tau, omega_n, c) if k != 0 and tau > 0 else complex(-c, omega_n)
    first = _qp_newton(np.array([guess, complex(guess.real, -guess.imag)]), p, q, da, omega_n)
    top = first[np.isfinite(first)]
    sigma0 = (top.real.max() if top.size else guess.real) - 0.25 * omega_n
    rho = _qp_radius(p, q, da, sigma0)
    expected = _qp_count(p, q, da, sigma0, rho)
    for density in (12, 48, 144):
        gx, gy = np.meshgrid(np.linspace(sigma0, rho, density), np.linspace(-rho, rho, 4 * density))
        starts = np.concatenate([first, (gx + 1j * gy).ravel()])
        roots = _qp_newton(starts, p, q, da, omega_n)
        roots = roots[np.isfinite(roots) & (roots.real > sigma0) & (np.abs(roots) < rho)]
        roots = _dedupe(roots) if roots.size else roots
        if roots.size == expected:
            break
    else:
        warnings.warn(
            f"filtered_rightmost_root: found {roots.size} roots right of {sigma0:.4g} 1/s, the argument "
            f"principle says {expected} (k={k}, tau={tau}, half_width={half_width})",
            RuntimeWarning,
            stacklevel=2,
        )
    if roots.size == 0:
        raise RuntimeError(f"filtered_rightmost_root: no root found right of {sigma0:.4g} 1/s")
    best = roots[np.argmax(roots.real)]
    return complex(best.real, abs(best.imag))


def filtered_decay_rate(
    k: float, tau: float, omega_n: float, c: float, dt: float, lead: float, half_width: int, kp: float
) -> float:
    """Decay rate -Re(rightmost root) (1/s) of the filtered, sampled loop; < 0 is growth."""
    return -filtered_rightmost_root(k, tau, omega_n, c, dt, lead, half_width, kp).real


# --------------------------------------------------------------------------------------------
# time-domain cross-check
# --------------------------------------------------------------------------------------------
def simulate_delay_equation(
    k: float, tau: float, omega_n: float, c: float, mu0: float, duration: float, dt: float, history: str = "free"
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Integrate eq. 3.10 in the time domain; returns (t, mu, mu').

    Neutral form: with w = mu' + k mu'(t - tau) (so w' = mu'' + k mu''(t - tau)),
        w'  = -2c mu' - Omega^2 mu - 2ck mu'(t - tau),      mu' = w - k mu'(t - tau).
    Classical RK4 with step h = tau/N <= dt (N >= 2, so tau is a whole number of steps and
    delayed values at the grid points are exact; half-step values use 4-point Lagrange
    interpolation of the stored mu' history).  History for t <= 0: ``"free"`` -> the undamped
    free swing mu = mu0 cos(Omega t) (so mu' is continuous at t = 0), ``"rest"`` -> mu' = 0.
    """
    w0 = omega_n
    nsteps = int(math.ceil(duration / dt))
    if tau == 0.0:
        h = duration / nsteps
        n_del = 0
    else:
        n_del = max(2, int(math.ceil(tau / dt)))
        h = tau / n_del
        nsteps = int(math.ceil(duration / h))
    off = n_del + 3
    v = np.zeros(off + nsteps + 1)
    t_hist = (np.arange(off) - off + 1) * h  # times of v[0 .. off-1] (last one is t = 0)
    if history == "free":
        v[:off] = -mu0 * w0 * np.sin(w0 * t_hist)
    elif history != "rest":
        raise ValueError("history must be 'free' or 'rest'")
    i0 = off - 1  # index of t = 0
    mu = np.empty(nsteps + 1)
    mu[0] = mu0
    if tau == 0.0:
        x, vv = mu0, 0.0
        for n in range(nsteps):

            def rhs(x_, v_):
                return v_, (-2 * c * (1 + k) * v_ - w0**2 * x_) / (1 + k)

            k1 = rhs(x, vv)
            k2 = rhs(x + h / 2 * k1[0], vv + h / 2 * k1[1])
            k3 = rhs(x + h / 2 * k2[0], vv + h / 2 * k2[1])
            k4 = rhs(x + h * k3[0], vv + h * k3[1])
            x += h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            vv += h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
            mu[n + 1] = x
            v[i0 + n + 1] = vv
        return np.arange(nsteps + 1) * h, mu, v[i0 : i0 + nsteps + 1]
    x = mu0
    wv = v[i0] + k * v[i0 - n_del]
    for n in range(nsteps):
        j = i0 + n - n_del  # index of t_n - tau
        vd0, vd1 = v[j], v[j + 1]
        vdm = (-v[j - 1] + 9 * v[j] + 9 * v[j + 1] - v[j + 2]) / 16.0

        # stages: state (x, w); v = w - k v_delayed
        def rhs(x_, w_, vd):
            vel = w_ - k * vd
            return vel, -2 * c * vel - w0**2 * x_ - 2 * c * k * vd

        a1 = rhs(x, wv, vd0)
        a2 = rhs(x + h / 2 * a1[0], wv + h / 2 * a1[1], vdm)
        a3 = rhs(x + h / 2 * a2[0], wv + h / 2 * a2[1], vdm)
        a4 = rhs(x + h * a3[0], wv + h * a3[1], vd1)
        x += h / 6 * (a1[0] + 2 * a2[0] + 2 * a3[0] + a4[0])
        wv += h / 6 * (a1[1] + 2 * a2[1] + 2 * a3[1] + a4[1])
        mu[n + 1] = x
        v[i0 + n + 1] = wv - k * vd1
    return np.arange(nsteps + 1) * h, mu, v[i0 : i0 + nsteps + 1]


def envelope_growth_rate(t: np.ndarray, mu: np.ndarray, t_start: float = 0.0) -> float:
    """Growth rate (1/s) of the swing envelope: least-squares slope of log|peaks| for t >= t_start.

    Peaks are the local maxima of |mu|, refined by a parabola through the three samples around each.
    """
    a = np.abs(mu)
    i = np.nonzero((a[1:-1] > a[:-2]) & (a[1:-1] >= a[2:]))[0] + 1
    i = i[t[i] >= t_start]
    if i.size < 3:
        raise ValueError("too few peaks to fit an envelope")
    y0, y1, y2 = np.log(a[i - 1]), np.log(a[i]), np.log(a[i + 1])
    den = y0 - 2 * y1 + y2
    p = np.where(den != 0, 0.5 * (y0 - y2) / np.where(den != 0, den, 1.0), 0.0)
    tp = t[i] + p * (t[1] - t[0])
    yp = y1 - 0.25 * (y0 - y2) * p
    return float(np.polyfit(tp, yp, 1)[0])


# --------------------------------------------------------------------------------------------
# results
# --------------------------------------------------------------------------------------------
def _cross_check_points(c_rel: float) -> list[tuple[str, float, float]]:
    """(label, k, delta) points for the time-domain check: stable, unstable, either side of a boundary."""
    k_b = 0.3

    def fun(d: float) -> float:
        return -_rightmost_nd(k_b, TWO_PI * d, c_rel).real

    grid = np.linspace(0.3, 0.6, 31)
    vals = np.array([fun(d) for d in grid])
    j = int(np.nonzero(vals[:-1] * vals[1:] < 0)[0][0])
    d_b = brentq(fun, grid[j], grid[j + 1], xtol=1e-10)
    return [
        ("stable (tower-crane-like)", 0.4, 0.28),
        ("stable, small gain", 0.1, 0.25),
        ("unstable", 0.5, 0.75),
        ("unstable, negative gain", -0.3, 0.25),
        ("neutral-chain root rightmost", 0.95, 0.1),
        ("near boundary, stable side", k_b, d_b - 0.02),
        ("near boundary, unstable side", k_b, d_b + 0.02),
    ]


def time_domain_check(
    k: float, delta: float, c_rel: float, periods: float = 40.0, steps_per_period: int = 400
) -> tuple[float, float]:
    """(sigma from the root, sigma from the time series), both in units of Omega (Omega = 1)."""
    tau = TWO_PI * delta
    sig = _rightmost_nd(k, tau, c_rel).real
    t, mu, _ = simulate_delay_equation(k, tau, 1.0, c_rel, 1.0, periods * TWO_PI, TWO_PI / steps_per_period)
    return sig, envelope_growth_rate(t, mu, t_start=0.5 * t[-1])


def write_stability_results(outdir: Path | str = Path("results/stability"), c_rel: float = 0.0033) -> dict:
    """Write Figs. 3.1/3.2-style charts, CSV tables and a README into ``outdir``; returns a summary."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t0, c0 = time.perf_counter(), time.process_time()
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    k_grid = np.round(np.linspace(-0.99, 0.99, 199), 6)
    d_grid = np.round(np.linspace(0.0, 2.0, 201), 6)
    chart = stability_chart(k_grid, d_grid, c_rel)
    with open(outdir / "stability_chart.csv", "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(["k", "tau_over_T", "decay_rate_over_omega", "stable"])
        for i, k in enumerate(k_grid):
            for j, d in enumerate(d_grid):
                wr.writerow([f"{k:.6g}", f"{d:.6g}", f"{chart[i, j]:.8g}", int(chart[i, j] > 0)])
    curves = stability_boundary(c_rel, np.linspace(0.0, 2.0, 2001), k_max=0.99)

    # Fig. 3.1 style
    fig, ax = plt.subplots(figsize=(7, 5))
    ax.contourf(d_grid, k_grid, (chart <= 0).astype(float), levels=[0.5, 1.5], colors=["0.7"])
    for d, kk, _ in curves:
        ax.plot(d, kk, "k.", ms=0.8)
    ax.set(
        xlabel=r"relative delay $\delta=\tau/T$",
        ylabel="gain $k$",
        xlim=(0, 2),
        ylim=(k_grid[0], k_grid[-1]),
        title=f"DPF stability chart (eq. 3.10), relative damping {c_rel}\n"
        r"shaded: unstable; dots: $\sigma=0$ curves (eqs. 3.17-3.18); $|k|\geq 1$ never stable",
    )
    ax.plot([0.28, 0.239], [0.4, 0.1], "r*", ms=9, label="seed designs (tower, ship)")
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(outdir / "stability_chart.png", dpi=130)
    plt.close(fig)

    # Fig. 3.2 style
    fig, ax = plt.subplots(figsize=(7, 5))
    vmax = float(np.max(chart))
    levels = np.linspace(0.0, vmax, 13)
    cs = ax.contourf(d_grid, k_grid, np.where(chart > 0, chart, np.nan), levels=levels, cmap="Greys", vmin=-0.15 * vmax)
    ax.contour(d_grid, k_grid, chart, levels=levels[1::2], colors="k", linewidths=0.5)
    ax.contour(d_grid, k_grid, chart, levels=[0.0], colors="r", linewidths=0.8, linestyles="--")
    fig.colorbar(cs, ax=ax, label=r"decay rate $-\mathrm{Re}\,s/\Omega$")
    ax.set(
        xlabel=r"relative delay $\delta=\tau/T$",
        ylabel="gain $k$",
        xlim=(0, 2),
        ylim=(k_grid[0], k_grid[-1]),
        title="DPF damping contours: decay rate per $\\Omega$ (darker = more damping)\n"
        "white: unstable; red dashed: decay rate 0",
    )
    fig.tight_layout()
    fig.savefig(outdir / "damping_contours.png", dpi=130)
    plt.close(fig)

    # best delays
    rows = []
    for k in [-0.8, -0.6, -0.4, -0.2, -0.1, -0.05, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8]:
        tb, rb = best_delay(k, 1.0, c_rel)
        rows.append((k, tb / TWO_PI, rb))
    with open(outdir / "best_delay.csv", "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(["k", "best_tau_over_T", "decay_rate_over_omega"])
        for k, d, r in rows:
            wr.writerow([k, f"{d:.6f}", f"{r:.6f}"])

    checks = []
    for label, k, d in _cross_check_points(c_rel):
        sig, sig_td = time_domain_check(k, d, c_rel)
        checks.append((label, k, d, sig, sig_td))

    g = GRAVITY
    design = []
    for name, length, k, tau, c in [
        ("ship crane", 27.1, 0.1, 2.5, 0.002),
        ("tower crane (scale model)", 1.0, 0.4, 0.56, c_rel * math.sqrt(g)),
    ]:
        om = math.sqrt(g / length)
        design.append((name, length, TWO_PI / om, k, tau, c, decay_rate(k, tau, om, c)))
    i_max, j_max = np.unravel_index(np.argmax(chart), chart.shape)
    near = [(d, -_rightmost_nd(0.4, TWO_PI * d, c_rel).real) for d in (0.25, 0.27, 0.28, 0.29, 0.30)]
    elapsed = time.perf_counter() - t0
    cpu = time.process_time() - c0

    lines = [
        "# DPF stability analysis (seed thesis section 3.2, eqs. 3.10-3.18)",
        "",
        "Generated by `crane_rl.control.stability.write_stability_results` (relative damping zeta_r = c/Omega = "
        f"{c_rel}; {elapsed:.1f} s wall, {cpu:.1f} s CPU).",
        "",
        "Equation: mu'' + 2c mu' + Omega^2 mu + k mu''(t-tau) + 2ck mu'(t-tau) = 0 (eq. 3.10), a neutral",
        "delay equation; characteristic function f(s) = (s^2+2cs)(1+k e^{-s tau}) + Omega^2.",
        "",
        "## Figures",
        "- `stability_chart.png` (Fig. 3.1 style): grey = unstable (rightmost root in Re s >= 0), white =",
        f"  stable, over delta = tau/T in [0, 2] and k in [{k_grid[0]}, {k_grid[-1]}] ({len(k_grid)} x "
        f"{len(d_grid)} grid). Black dots: the sigma = 0 curves",
        "  solved from eqs. 3.17-3.18 (all imaginary-axis crossings, incl. those of already unstable roots);",
        "  every edge of the shaded region lies on one of them. Stars: seed designs (tower k=0.4,",
        "  tau=0.28T; ship k=0.1, tau=2.5 s = 0.239T). |k| >= 1 is never stable (neutral chain).",
        "- `damping_contours.png` (Fig. 3.2 style): decay rate -Re(s_rightmost)/Omega (per Omega, i.e.",
        "  per radian of the natural swing; multiply by 2 pi for the decay per natural period T).",
        "  Red dashed: decay rate 0 (stability boundary).",
        "",
        "## Tables",
        "- `stability_chart.csv`: k, tau_over_T, decay_rate_over_omega, stable (1/0) on the chart grid.",
        "  The tau/T = 0 column is the delay-free ODE (decay = c); for k < 0 it is not the limit of",
        "  small delays, which are unstable.",
        "- `best_delay.csv`: for each k, the delay in (0, T] maximising the decay rate (grid + Brent).",
        "",
        "## Method",
        "Rightmost characteristic root by vectorised Newton iteration from principal-root guesses, the",
        "asymptotic neutral-chain points s_n ~ (ln|k| + i(2 pi n + pi[k>0]))/tau and a small start grid,",
        "with a rigorous bound guaranteeing that no root further right exists above the search height;",
        "root counts are checked by the argument principle (module docstring of `crane_rl.control.stability`).",
        "The chain has Re s -> ln|k|/tau, so |k| >= 1 can never be stable; near |k| = 1 and for longer",
        "delays its low members are the rightmost roots (e.g. k = 0.95, tau = 0.1 T: Im s = 5 Omega).",
        "",
        "## Findings",
        f"- Largest decay rate on the chart: {chart[i_max, j_max]:.4f} Omega at k = {k_grid[i_max]:g}, "
        f"tau/T = {d_grid[j_max]:g}.",
        "- k = 0.4 (tower crane): decay/Omega vs tau/T: "
        + ", ".join(f"{d:.2f}: {r:.4f}" for d, r in near)
        + ". The optimum is a kink where two root pairs exchange the lead (best delay in the table",
        "  below); the thesis's 0.28 T sits just below it.",
        "",
        "## Time-domain cross-check (RK4, method of steps, 400 steps/T, 40 T, free-swing history;",
        "envelope slope fitted to log peaks over the last 20 T), units of Omega",
        "",
        "| point | k | tau/T | Re s (root) | growth (time series) | difference |",
        "|---|---|---|---|---|---|",
    ]
    for label, k, d, s1, s2 in checks:
        lines.append(f"| {label} | {k:g} | {d:.4f} | {s1:+.5f} | {s2:+.5f} | {s2 - s1:+.1e} |")
    lines += [
        "",
        f"## Seed design points (g = {GRAVITY} m/s^2; tower-crane damping assumed zeta_r = {c_rel}, not given in the seed)",
        "",
        "| case | L (m) | T (s) | k | tau (s) | c (1/s) | decay rate (1/s) |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, length, per, k, tau, c, rate in design:
        lines.append(f"| {name} | {length} | {per:.3f} | {k} | {tau} | {c:.4g} | {rate:.5f} |")
    lines += [
        "",
        "## Best delays (units of T and Omega)",
        "",
        "| k | best tau/T | decay rate / Omega |",
        "|---|---|---|",
    ]
    lines += [f"| {k:g} | {d:.4f} | {r:.5f} |" for k, d, r in rows]
    (outdir / "README.md").write_text("\n".join(lines) + "\n")
    return {"checks": checks, "design": design, "best_delay": rows, "elapsed_s": elapsed}

"""Sea states and the JONSWAP wave spectrum (steps 1-2 of the ship-motion pipeline).

1. WMO sea-state code -> ``Hs`` range (:data:`WMO_SEA_STATES`), ``Tp`` range for that
   ``Hs`` (:func:`peak_period_range`, DNV-RP-C205), sampled by :func:`sample_sea`.
2. JONSWAP spectrum (:func:`jonswap_spectrum`; Pierson-Moskowitz at ``gamma = 1``).

Randomness: every random function takes an explicit ``np.random.Generator`` (all randomness
flows from the env's ``np_random``).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from scipy import integrate

from crane_rl.util.checks import require_generator, require_positive

ArrayLike = float | np.ndarray

# ----------------------------------------------------------------------------- sea states

#: WMO sea-state code (WMO code table 3700) -> (Hs_min, Hs_max) in metres. Code 9
#: ("phenomenal", Hs > 14 m) is capped at 20 m so that it can be sampled.
WMO_SEA_STATES: dict[int, tuple[float, float]] = {
    0: (0.0, 0.0),  # calm (glassy)
    1: (0.0, 0.1),  # calm (rippled)
    2: (0.1, 0.5),  # smooth (wavelets)
    3: (0.5, 1.25),  # slight
    4: (1.25, 2.5),  # moderate
    5: (2.5, 4.0),  # rough
    6: (4.0, 6.0),  # very rough
    7: (6.0, 9.0),  # high
    8: (9.0, 14.0),  # very high
    9: (14.0, 20.0),  # phenomenal (> 14 m; capped)
}


def _check_code(code: int) -> int:
    valid = ", ".join(str(c) for c in sorted(WMO_SEA_STATES))
    if isinstance(code, (bool, np.bool_)) or not isinstance(code, (int, np.integer)):
        raise ValueError(f"sea state code must be an integer WMO code; valid codes are {valid}; got {code!r}")
    if int(code) not in WMO_SEA_STATES:
        raise ValueError(f"unknown WMO sea state code {code!r}; valid codes are {valid}")
    return int(code)


def sea_state_hs_range(code: int) -> tuple[float, float]:
    """``(Hs_min, Hs_max)`` in metres for a WMO sea-state code (WMO code table 3700).

    Raises ``ValueError`` listing the valid codes for an unknown code.
    """
    return WMO_SEA_STATES[_check_code(code)]


#: Tp / sqrt(Hs) limits (s / sqrt(m)) of DNV-RP-C205 for which JONSWAP is reasonable.
TP_OVER_SQRT_HS = (3.6, 5.0)


def peak_period_range(hs: float) -> tuple[float, float]:
    """Plausible peak-period range ``(3.6 sqrt(Hs), 5.0 sqrt(Hs))`` in seconds (Hs in m).

    Source: DNV-RP-C205 "Environmental conditions and environmental loads" (2010),
    section 3.5.5.5: the JONSWAP spectrum is "expected to be a reasonable model for
    3.6 < Tp / sqrt(Hs) < 5". Below that range the sea is steeper than usually observed
    (breaking limit), above it swell-like (Pierson-Moskowitz). Example: Hs = 2 m gives
    Tp in [5.1, 7.1] s; Hs = 5 m gives [8.0, 11.2] s, which brackets the crane ship's
    9.5 s roll period and the 10.4 s pendulum period.
    """
    hs = require_positive("hs", hs, "m")
    r = math.sqrt(hs)
    return TP_OVER_SQRT_HS[0] * r, TP_OVER_SQRT_HS[1] * r


def dnv_peak_enhancement(hs: float, tp: float) -> float:
    """DNV-RP-C205 (2010, eq. 3.5.5.5) peak-enhancement factor for given ``Hs``, ``Tp``.

    ``gamma = 5`` for ``Tp/sqrt(Hs) <= 3.6``, ``exp(5.75 - 1.15 Tp/sqrt(Hs))`` in
    between, ``1`` (Pierson-Moskowitz) for ``Tp/sqrt(Hs) >= 5``. Offered as an option
    for scenario sampling; the default elsewhere is the mean JONSWAP value 3.3.
    """
    hs = require_positive("hs", hs, "m")
    tp = require_positive("tp", tp, "s")
    q = tp / math.sqrt(hs)
    if q <= TP_OVER_SQRT_HS[0]:
        return 5.0
    if q >= TP_OVER_SQRT_HS[1]:
        return 1.0
    return float(math.exp(5.75 - 1.15 * q))


def sample_sea(code: int, rng: np.random.Generator) -> tuple[float, float]:
    """Sample ``(hs, tp)`` for a WMO sea-state code.

    ``hs`` is uniform in ``(Hs_min, Hs_max]`` of the code (:data:`WMO_SEA_STATES`; the
    lower end is excluded so code 1 never yields a zero sea) and ``tp`` uniform in
    :func:`peak_period_range` of that ``hs``. Code 0 (calm, Hs = 0) has no waves to
    sample and raises ``ValueError``.
    """
    code = _check_code(code)
    require_generator(rng)
    lo, hi = WMO_SEA_STATES[code]
    if hi <= 0.0:
        raise ValueError(
            f"sea state {code} is calm (Hs = 0): there are no waves to sample; "
            f"use codes {', '.join(str(c) for c in sorted(WMO_SEA_STATES) if c > 0)}"
        )
    hs = lo + (hi - lo) * (1.0 - rng.random())
    tp_lo, tp_hi = peak_period_range(hs)
    tp = tp_lo + (tp_hi - tp_lo) * rng.random()
    return float(hs), float(tp)


# ----------------------------------------------------------------------------- spectrum

#: JONSWAP spectral width parameters below / above the peak frequency.
JONSWAP_SIGMA_A = 0.07
JONSWAP_SIGMA_B = 0.09


def _shape(x: np.ndarray, gamma: float) -> np.ndarray:
    """Un-normalised dimensionless JONSWAP shape ``5 x^-5 exp(-5/4 x^-4) gamma^r``, x = w/wp.

    Its integral over x in (0, inf) is exactly 1 for gamma = 1 (substitute y = 1.25 x^-4).
    """
    x = np.asarray(x, dtype=float)
    out = np.zeros_like(x)
    pos = x > 0.0
    xp = x[pos]
    with np.errstate(over="ignore", under="ignore"):
        inv4 = xp**-4
        base = 5.0 * inv4 / xp * np.exp(-1.25 * inv4)
        if gamma != 1.0:
            sigma = np.where(xp <= 1.0, JONSWAP_SIGMA_A, JONSWAP_SIGMA_B)
            r = np.exp(-((xp - 1.0) ** 2) / (2.0 * sigma**2))
            base = base * gamma**r
    out[pos] = base
    return out


def _shape_integral(gamma: float, lo: float, hi: float) -> float:
    f = lambda x: float(_shape(np.array([x]), gamma)[0])  # noqa: E731
    total = 0.0
    # Split at the peak and its flanks so quad sees the narrow gamma bump.
    edges = [lo] + [e for e in (0.5, 0.8, 1.0, 1.25, 2.0) if lo < e < hi] + [hi]
    for a, b in zip(edges[:-1], edges[1:]):
        val, _ = integrate.quad(f, a, b, epsabs=1e-13, epsrel=1e-11, limit=200)
        total += val
    return total


@lru_cache(maxsize=256)
def _jonswap_norm(gamma: float) -> float:
    """Numerical normalising constant: integral of the shape over (0, inf)."""
    if gamma == 1.0:
        return 1.0
    return _shape_integral(gamma, 0.0, 2.0) + _shape_integral(gamma, 2.0, math.inf)


@lru_cache(maxsize=256)
def _band_fraction(gamma: float, lo: float, hi: float) -> float:
    return _shape_integral(gamma, lo, hi) / _jonswap_norm(gamma)


def check_gamma(gamma: float) -> float:
    g = float(gamma)
    if not math.isfinite(g) or g < 1.0 or g > 7.0:
        raise ValueError(f"gamma (JONSWAP peak enhancement) must be in [1, 7], got {gamma!r}")
    return g


def jonswap_spectrum(omega: ArrayLike, hs: float, tp: float, gamma: float = 3.3) -> np.ndarray:
    """One-sided JONSWAP wave-elevation spectrum ``S(omega)`` in m^2 s / rad.

    ``S = (5/16) Hs^2 wp^4 w^-5 exp(-5/4 (wp/w)^4) gamma^r / N(gamma)`` with
    ``r = exp(-(w - wp)^2 / (2 sigma^2 wp^2))``, ``sigma = 0.07`` for ``w <= wp`` and
    ``0.09`` above, ``wp = 2 pi / Tp`` (DNV-RP-C205 section 3.5.5, Hasselmann et al. 1973).

    Normalisation: ``N(gamma)``, the integral of the dimensionless shape
    ``5 x^-5 exp(-5/4 x^-4) gamma^r(x)`` over ``x = w/wp`` in (0, inf), is computed
    *numerically* (adaptive quadrature, cached per gamma) so that ``m0 = integral S dw = Hs^2 / 16``
    to quadrature accuracy (~1e-10). The usual closed-form approximation
    ``1 / N = 1 - 0.287 ln(gamma)`` (Goda; DNV-RP-C205) agrees to 0.3 % for gamma <= 5
    and 1.8 % at gamma = 7.
    ``gamma = 1`` gives ``N = 1`` exactly: the Pierson-Moskowitz (Bretschneider)
    spectrum, whose ``m0`` is ``Hs^2/16`` analytically.

    ``omega`` must be finite and >= 0 (``S(0) = 0``); returns an array of its shape.
    """
    hs = require_positive("hs", hs, "m")
    tp = require_positive("tp", tp, "s")
    gamma = check_gamma(gamma)
    w = np.asarray(omega, dtype=float)
    if not np.all(np.isfinite(w)) or np.any(w < 0.0):
        raise ValueError("jonswap_spectrum: omega must be finite and >= 0 rad/s")
    wp = 2.0 * math.pi / tp
    s = _shape(w / wp, gamma) / _jonswap_norm(gamma)
    return (hs * hs / 16.0) / wp * s


#: Synthesis band in units of the peak frequency: [0.5 wp, 4.0 wp] holds > 99.5 % of
#: m0 for every gamma in [1, 7] (worst case Pierson-Moskowitz: about 99.5 %; the loss is
#: the w^-5 tail above 4 wp, 1.25 / 4^4 ~ 0.49 %). Below 0.5 wp the spectrum is ~e^-20.
SYNTHESIS_BAND = (0.5, 4.0)


def jonswap_band_fraction(gamma: float, band: tuple[float, float] = SYNTHESIS_BAND) -> float:
    """Fraction of the JONSWAP ``m0`` inside ``[band[0] wp, band[1] wp]`` (any Hs, Tp)."""
    gamma = check_gamma(gamma)
    lo, hi = float(band[0]), float(band[1])
    if not (0.0 <= lo < hi):
        raise ValueError(f"band must satisfy 0 <= lo < hi (in units of wp), got {band}")
    return _band_fraction(gamma, lo, hi)

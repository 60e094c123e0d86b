"""Sea states, wave spectra, closed-form ship RAOs and irregular ship motion.

This module turns a sea state (significant wave height ``Hs``, peak period ``Tp``, peak
enhancement ``gamma``, heading ``beta``) into a :class:`~crane_rl.physics.sea.records.MotionRecord`
of the crane ship (DESIGN section 4):

1. WMO sea-state code -> ``Hs`` range (:data:`WMO_SEA_STATES`), ``Tp`` range for that
   ``Hs`` (:func:`peak_period_range`, DNV-RP-C205), sampled by :func:`sample_sea`.
2. JONSWAP spectrum (:func:`jonswap_spectrum`; Pierson-Moskowitz at ``gamma = 1``).
3. Random-phase superposition of long-crested components with frequencies jittered
   inside equal-width bins (:func:`wave_elevation_components`).
4. Ship response through closed-form parametric RAOs of a box-like hull
   (:func:`heave_rao`, :func:`pitch_rao`, :func:`roll_rao`) -> heave, roll, pitch
   (:func:`irregular_ship_motion`).

Conventions (DESIGN section 2): SI units, radians. Ship frame x starboard, y forward,
z up, origin at the ship's CG, which the hull model places amidships on the centreline.
Roll is positive starboard-down (right-hand about +y), pitch positive bow-up
(right-hand about +x). The wave heading ``beta`` is the direction of wave *travel*
relative to the bow, measured counter-clockwise seen from above (z up, the convention
of Journee & Massie, "Offshore Hydromechanics", 2001): ``beta = pi`` head seas,
``beta = 0`` following seas, ``beta = pi/2`` beam seas travelling from starboard to port
(coming from starboard), ``beta = 3 pi/2`` beam seas coming from port. In the ship frame
the unit travel direction is ``d = (-sin beta, cos beta, 0)``.

Every RAO is a complex transfer function relative to the wave elevation at the CG:
with the elevation ``zeta(t) = Re(a exp(i w t))`` at the CG, the response is
``x(t) = Re(RAO(w) a exp(i w t))``. Deep water, ``k = w^2 / g``.

Randomness: every random function takes an explicit ``np.random.Generator`` (DESIGN
section 2: all randomness flows from the env's ``np_random``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Literal, NamedTuple, Union, overload

import numpy as np
from scipy import integrate

from crane_rl.physics.sea.records import MotionRecord

__all__ = [
    "GRAVITY",
    "WMO_SEA_STATES",
    "JONSWAP_SIGMA_A",
    "JONSWAP_SIGMA_B",
    "SYNTHESIS_BAND",
    "ShipHull",
    "WaveComponents",
    "sea_state_hs_range",
    "peak_period_range",
    "dnv_peak_enhancement",
    "sample_sea",
    "jonswap_spectrum",
    "jonswap_band_fraction",
    "heave_rao",
    "pitch_rao",
    "roll_rao",
    "roll_effective_slope",
    "wave_elevation_components",
    "irregular_ship_motion",
]

#: Standard gravity (m/s^2).
GRAVITY = 9.80665

ArrayLike = Union[float, np.ndarray]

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
    hs = _positive("hs", hs, "m")
    r = math.sqrt(hs)
    return TP_OVER_SQRT_HS[0] * r, TP_OVER_SQRT_HS[1] * r


def dnv_peak_enhancement(hs: float, tp: float) -> float:
    """DNV-RP-C205 (2010, eq. 3.5.5.5) peak-enhancement factor for given ``Hs``, ``Tp``.

    ``gamma = 5`` for ``Tp/sqrt(Hs) <= 3.6``, ``exp(5.75 - 1.15 Tp/sqrt(Hs))`` in
    between, ``1`` (Pierson-Moskowitz) for ``Tp/sqrt(Hs) >= 5``. Offered as an option
    for scenario sampling; the default elsewhere is the mean JONSWAP value 3.3.
    """
    hs = _positive("hs", hs, "m")
    tp = _positive("tp", tp, "s")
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
    _check_rng(rng)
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


def _check_gamma(gamma: float) -> float:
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
    hs = _positive("hs", hs, "m")
    tp = _positive("tp", tp, "s")
    gamma = _check_gamma(gamma)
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
    gamma = _check_gamma(gamma)
    lo, hi = float(band[0]), float(band[1])
    if not (0.0 <= lo < hi):
        raise ValueError(f"band must satisfy 0 <= lo < hi (in units of wp), got {band}")
    return _band_fraction(gamma, lo, hi)


# ----------------------------------------------------------------------------- hull


@dataclass(frozen=True)
class ShipHull:
    """Principal particulars of the crane ship, modelled as a homogeneously loaded box.

    Defaults are the T-ACS crane ship of the seed thesis (Table 4.1): length between
    perpendiculars 192.94 m, beam 23.16 m, KG 6.648 m, GM 2.871 m. The draft (9.1 m) is
    not in the seed and is assumed (DESIGN section 3).

    ``roll_damping_ratio`` (fraction of critical, linear equivalent) defaults to 0.05:
    total (wave radiation + eddy + friction + bilge keel) equivalent linear roll damping
    of merchant ships at zero speed is typically 0.03-0.10 of critical near resonance
    (e.g. Himeno 1981, "Prediction of ship roll damping - state of the art";
    Journee & Massie 2001, ch. 8). 0.05 is a mid value; a lower value gives larger,
    more resonant roll.

    Validation: every field positive and finite, ``beam < length``,
    ``draft < beam <= 10 draft`` (the closed-form heave/pitch model is singular for
    very wide, shallow boxes), ``roll_damping_ratio < 1`` and ``kg`` below the box's
    metacentre ``KM = d/2 + B^2/(12 d)`` (needed by the roll effective-wave-slope model).
    """

    length: float = 192.94
    beam: float = 23.16
    draft: float = 9.1
    gm: float = 2.871
    kg: float = 6.648
    roll_damping_ratio: float = 0.05

    def __post_init__(self) -> None:
        for name in ("length", "beam", "draft", "gm", "kg", "roll_damping_ratio"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)):
                raise ValueError(f"ShipHull.{name} must be a number, got {v!r}")
            if not math.isfinite(float(v)) or float(v) <= 0.0:
                raise ValueError(f"ShipHull.{name} must be finite and > 0, got {v!r}")
            object.__setattr__(self, name, float(v))
        if self.beam >= self.length:
            raise ValueError(f"ShipHull: beam ({self.beam} m) must be smaller than length ({self.length} m)")
        if not (self.draft < self.beam <= 10.0 * self.draft):
            raise ValueError(
                f"ShipHull: need draft < beam <= 10 * draft for the box-hull RAO model; "
                f"got beam {self.beam} m, draft {self.draft} m"
            )
        if self.roll_damping_ratio >= 1.0:
            raise ValueError(f"ShipHull.roll_damping_ratio must be in (0, 1), got {self.roll_damping_ratio}")
        km = self.box_km
        if self.kg >= km:
            raise ValueError(
                f"ShipHull.kg ({self.kg} m) must be below the box-hull metacentre "
                f"KM = draft/2 + beam^2/(12 draft) = {km:.3f} m"
            )

    @property
    def box_km(self) -> float:
        """Metacentre height above keel of the box, ``d/2 + B^2 / (12 d)`` (m)."""
        return 0.5 * self.draft + self.beam**2 / (12.0 * self.draft)

    @property
    def box_gm(self) -> float:
        """Metacentric height of the equivalent box, ``KM_box - KG`` (m); 2.81 m for defaults.

        Close to the given ``gm`` (2.871 m) for the default ship; it only normalises the
        roll effective wave slope (:func:`roll_effective_slope`), while the roll natural
        period uses ``gm``.
        """
        return self.box_km - self.kg

    @property
    def roll_natural_period(self) -> float:
        """Roll natural period (s) by the IMO formula ``T = 2 C B / sqrt(GM)``.

        ``C = 0.373 + 0.023 B/d - 0.043 L/100`` (L in m): IMO Intact Stability Code 2008,
        Part A, 2.3.4 (weather criterion; from Res. A.749(18)). For the default ship
        ``T = 9.53 s``, close to the 10.4 s period of the 27.1 m payload pendulum,
        which is why roll excites pendulation so strongly here (DESIGN section 4).
        """
        c = 0.373 + 0.023 * self.beam / self.draft - 0.043 * self.length / 100.0
        return 2.0 * c * self.beam / math.sqrt(self.gm)

    @property
    def roll_natural_frequency(self) -> float:
        """``2 pi / roll_natural_period`` (rad/s)."""
        return 2.0 * math.pi / self.roll_natural_period


_DEFAULT_HULL = ShipHull()

# ----------------------------------------------------------------------------- RAOs


def _sinc(x: np.ndarray) -> np.ndarray:
    """sin(x)/x with the limit 1 at 0."""
    return np.sinc(x / math.pi)


def _p3(x: np.ndarray) -> np.ndarray:
    """``3 (sin x - x cos x) / x^3`` (the first-moment shape of a uniform strip), 1 at 0."""
    x = np.asarray(x, dtype=float)
    out = np.empty_like(x)
    small = np.abs(x) < 0.05
    xs = x[small]
    x2 = xs * xs
    out[small] = 1.0 - x2 / 10.0 + x2 * x2 / 280.0 - x2 * x2 * x2 / 15120.0
    xl = x[~small]
    out[~small] = 3.0 * (np.sin(xl) - xl * np.cos(xl)) / xl**3
    return out


def _prep(omega: ArrayLike, beta: ArrayLike, hull: ShipHull):
    if not isinstance(hull, ShipHull):
        raise TypeError(f"hull must be a ShipHull, got {type(hull).__name__}")
    w = np.asarray(omega, dtype=float)
    b = np.asarray(beta, dtype=float)
    if not np.all(np.isfinite(w)) or np.any(w < 0.0):
        raise ValueError("RAO: omega must be finite and >= 0 rad/s")
    if not np.all(np.isfinite(b)):
        raise ValueError("RAO: beta (wave heading) must be finite (rad)")
    w, b = np.broadcast_arrays(w, b)
    k = w * w / GRAVITY
    sb = np.sin(b)
    cb = np.cos(b)
    # Exact zeros at the symmetric headings (sin(pi) is 1.2e-16 in floating point).
    sb = np.where(np.abs(sb) < 1e-12, 0.0, sb)
    cb = np.where(np.abs(cb) < 1e-12, 0.0, cb)
    return w, k, sb, cb


def _heave_pitch_dynamics(k: np.ndarray, hull: ShipHull) -> np.ndarray:
    """Smith factor x excitation x dynamic amplification of Jensen et al. (2004), complex.

    Strip theory with the relative-motion hypothesis for a homogeneously loaded box
    (mass = displaced mass, 2-D added mass ~ rho B d, radiation damping from the
    far-field wave amplitude ratio A = 2 sin(kB/2) exp(-k d)) gives per unit length
    ``(C - w^2 A33 + i w B33) zeta = (C - w^2 (m + A33) + i w B33) z``, i.e.::

        z / zeta = kappa (1 - k d + i A^2/(k B)) / (1 - 2 k d + i A^2/(k B))

    whose modulus is Jensen et al.'s ``kappa f eta`` at zero speed. ``kappa =
    exp(-k d)`` is the Smith correction (pressure decay to the keel); we use the full
    wave number k (as NetSSE's implementation of the formulae does), which makes the
    response decay in short beam waves too.
    """
    d, bw = hull.draft, hull.beam
    kd = k * d
    half = 0.5 * k * bw
    # A^2 / (k B) = k B sinc^2(k B / 2) exp(-2 k d): finite (-> 0) at k = 0.
    damp = k * bw * _sinc(half) ** 2 * np.exp(-2.0 * kd)
    kappa = np.exp(-kd)
    return kappa * (1.0 - kd + 1j * damp) / (1.0 - 2.0 * kd + 1j * damp)


def heave_rao(omega: ArrayLike, beta: ArrayLike, hull: ShipHull = _DEFAULT_HULL) -> np.ndarray:
    """Complex heave RAO (m per m of wave amplitude) of a box hull at zero speed.

    Closed form of Jensen, Mansour & Olsen (2004), "Estimation of ship motions using
    closed-form expressions", Ocean Engineering 31(1), 61-85, for a homogeneously loaded
    box barge (block coefficient 1) at zero forward speed::

        heave = kappa sinc(k_e L / 2) (1 - k d + i A^2/(kB)) / (1 - 2 k d + i A^2/(kB))

    with ``k_e = k |cos beta|`` (the wave number along the ship). The phase comes from the
    oscillator the closed form is the modulus of (see ``_heave_pitch_dynamics``).
    Limits: ``-> 1`` for long waves; decays like ``exp(-k d)`` for short waves; the
    heave resonance sits at ``2 k d ~ 1`` (w ~ sqrt(g / (2 d)) = 0.73 rad/s for the
    default ship), damped by radiation.
    """
    _, k, _, cb = _prep(omega, beta, hull)
    sigma = 0.5 * k * np.abs(cb) * hull.length
    return _sinc(sigma) * _heave_pitch_dynamics(k, hull)


def pitch_rao(omega: ArrayLike, beta: ArrayLike, hull: ShipHull = _DEFAULT_HULL) -> np.ndarray:
    """Complex pitch RAO (rad per m of wave amplitude; positive bow up), zero speed.

    Jensen, Mansour & Olsen (2004) for the homogeneously loaded box: pitch has the same
    natural frequency and dynamic factor as heave (radius of gyration L/sqrt(12)); the
    excitation is the first moment of the wave along the ship, ``G = kappa f
    24/((k_e L)^2 L) (sin s - s cos s)``, ``s = k_e L/2``, written here as
    ``k_e * 3 (sin s - s cos s) / s^3`` so the long-wave limit is explicit::

        pitch = -i k cos(beta) * 3 (sin s - s cos s) / s^3 * (heave dynamic factor)

    Limits: the long-wave response is the wave slope along the ship,
    ``d zeta/dy = -i k cos(beta) zeta`` (the ship follows the surface); zero in beam
    seas (``cos beta = 0``); decays for short waves.
    """
    _, k, _, cb = _prep(omega, beta, hull)
    ky = k * cb
    sigma = 0.5 * ky * hull.length
    return -1j * ky * _p3(sigma) * _heave_pitch_dynamics(k, hull)


def roll_effective_slope(omega: ArrayLike, beta: ArrayLike, hull: ShipHull = _DEFAULT_HULL) -> np.ndarray:
    """Real effective-wave-slope coefficient ``r`` of the box section (1 in long waves).

    ``r`` is the Froude-Krylov roll moment about G on a wall-sided box section
    (beam B, draft d, G at ``KG - d`` above the waterline) in a wave with transverse wave
    number ``k_x = k |sin beta|``, divided by the quasi-static moment
    ``rho g nabla GM_box k_x a``. Integrating the pressure ``rho g a exp(k z)
    exp(-i k_x x)`` over the bottom and sides gives::

        r = [exp(-k d) B^2/(12 d) p3(s) - sinc(s) (d g2(k d) + z_G g1(k d))] / GM_box

    with ``s = k_x B/2``, ``p3(s) = 3 (sin s - s cos s)/s^3``, ``g1(u) = (1 - e^-u)/u``,
    ``g2(u) = (1 - e^-u - u e^-u)/u^2``, ``z_G = KG - d``. It is the classical
    effective-wave-slope idea (e.g. the IMO weather criterion's ``r = 0.73 + 0.6 OG/d``,
    0.57 for this ship, IS Code 2.3.4) made frequency dependent: the wave pressure decays
    with depth and averages out over the beam for short waves. Diffraction is neglected.
    For the default ship ``r`` is about 0.63 at the roll resonance in beam seas.
    """
    _, k, sb, _ = _prep(omega, beta, hull)
    return _effective_slope(k, np.abs(sb), hull)


def _g1(u: np.ndarray) -> np.ndarray:
    out = np.empty_like(u)
    small = u < 1e-4
    us = u[small]
    out[small] = 1.0 - us / 2.0 + us * us / 6.0
    ul = u[~small]
    out[~small] = -np.expm1(-ul) / ul
    return out


def _g2(u: np.ndarray) -> np.ndarray:
    out = np.empty_like(u)
    small = u < 1e-3
    us = u[small]
    out[small] = 0.5 - us / 3.0 + us * us / 8.0 - us**3 / 30.0
    ul = u[~small]
    out[~small] = (-np.expm1(-ul) - ul * np.exp(-ul)) / (ul * ul)
    return out


def _effective_slope(k: np.ndarray, abs_sb: np.ndarray, hull: ShipHull) -> np.ndarray:
    d, bw = hull.draft, hull.beam
    u = k * d
    s = 0.5 * k * abs_sb * bw
    z_g = hull.kg - d
    bottom = np.exp(-u) * bw * bw / (12.0 * d) * _p3(s)
    sides = -_sinc(s) * (d * _g2(u) + z_g * _g1(u))
    return (bottom + sides) / hull.box_gm


def roll_rao(omega: ArrayLike, beta: ArrayLike, hull: ShipHull = _DEFAULT_HULL) -> np.ndarray:
    """Complex roll RAO (rad per m of wave amplitude; positive starboard down), zero speed.

    A single-degree-of-freedom linear roll oscillator (Jensen et al. 2004 also treat roll
    as one DOF) with the IMO natural period ``T_n = hull.roll_natural_period`` and
    damping ratio ``zeta = hull.roll_damping_ratio``, excited by the effective wave
    slope across the ship::

        roll = -i k sin(beta) r(w, beta) sinc(k cos(beta) L/2) / (1 - W^2 + 2 i zeta W)

    with ``W = w / w_n``. ``-i k sin(beta) zeta`` is the transverse wave slope
    ``-d zeta/dx`` (the surface tilt that puts the starboard side down), ``r`` the
    Froude-Krylov effective-slope coefficient of the box (:func:`roll_effective_slope`)
    and the sinc the averaging of oblique waves along the length.
    Limits: zero in head and following seas; the ship follows the surface in long waves;
    peak near ``w_n`` (amplified ~ ``1/(2 zeta)``); decays for short waves. Linear damping
    overstates resonant roll when it is large (> ~15 deg), where viscous damping grows.

    Caveat: for a prismatic box the along-length sinc cancels the roll moment almost
    completely when the wavelength projected on the ship axis is close to L (at the
    default ship's roll resonance that happens near 45 deg off the bow or stern); real
    hulls with fine ends cancel less, so oblique-sea roll is understated (Jensen et al.
    split the hull into two boxes for this reason).
    """
    w, k, sb, cb = _prep(omega, beta, hull)
    r = _effective_slope(k, np.abs(sb), hull)
    wn = hull.roll_natural_frequency
    x = w / wn
    along = _sinc(0.5 * k * cb * hull.length)
    return -1j * k * sb * r * along / (1.0 - x * x + 2j * hull.roll_damping_ratio * x)


# ----------------------------------------------------------------------------- synthesis


class WaveComponents(NamedTuple):
    """Long-crested wave components: ``zeta(t) = sum a_i cos(omega_i t + phase_i)`` at the CG.

    A named tuple, so it unpacks as ``omega, amplitude, phase = components``.
    """

    omega: np.ndarray  #: angular frequencies (rad/s), increasing
    amplitude: np.ndarray  #: amplitudes (m)
    phase: np.ndarray  #: phases (rad) in [0, 2 pi)

    def elevation(self, t: ArrayLike) -> np.ndarray:
        """Wave elevation at the ship's CG (m) at time(s) ``t``; same shape as ``t``."""
        tq = np.asarray(t, dtype=float)
        flat = tq.reshape(-1)
        out = np.empty(flat.shape[0])
        for i0 in range(0, flat.shape[0], _CHUNK):
            tt = flat[i0 : i0 + _CHUNK]
            out[i0 : i0 + _CHUNK] = np.cos(np.outer(tt, self.omega) + self.phase) @ self.amplitude
        return out.reshape(tq.shape)

    @property
    def m0(self) -> float:
        """Variance of the elevation, ``sum a_i^2 / 2`` (m^2)."""
        return float(0.5 * np.sum(self.amplitude**2))


_CHUNK = 4096


def wave_elevation_components(
    hs: float,
    tp: float,
    gamma: float = 3.3,
    n_components: int = 200,
    *,
    rng: np.random.Generator,
    band: tuple[float, float] = SYNTHESIS_BAND,
) -> WaveComponents:
    """Random-phase components of a long-crested JONSWAP sea.

    The band ``[band[0] wp, band[1] wp]`` (default :data:`SYNTHESIS_BAND`, > 99.5 % of
    m0) is cut into ``n_components`` equal-width bins; each component's frequency is
    drawn uniformly inside its bin (jitter: the record does not repeat with period
    ``2 pi / dw``), its phase uniformly in ``[0, 2 pi)``, and its amplitude is
    ``sqrt(2 S(w_i) dw)``. The amplitudes are then rescaled by one common factor so that
    ``sum a_i^2 / 2`` equals the spectrum's ``m0`` *over the band* exactly, which removes
    the sampling noise of the jittered frequencies from the sea's energy (the measured
    Hs of a record then scatters only by the finite-record statistics). Frequencies are
    drawn first, then phases, all from ``rng``.
    """
    hs = _positive("hs", hs, "m")
    tp = _positive("tp", tp, "s")
    gamma = _check_gamma(gamma)
    _check_rng(rng)
    if isinstance(n_components, bool) or not isinstance(n_components, (int, np.integer)) or n_components < 1:
        raise ValueError(f"n_components must be a positive integer, got {n_components!r}")
    frac = jonswap_band_fraction(gamma, band)
    wp = 2.0 * math.pi / tp
    lo, hi = band[0] * wp, band[1] * wp
    dw = (hi - lo) / n_components
    omega = lo + (np.arange(n_components) + rng.random(n_components)) * dw
    phase = 2.0 * math.pi * rng.random(n_components)
    amp = np.sqrt(2.0 * jonswap_spectrum(omega, hs, tp, gamma) * dw)
    m0_band = hs * hs / 16.0 * frac
    total = 0.5 * float(np.sum(amp**2))
    if total > 0.0:
        amp *= math.sqrt(m0_band / total)
    return WaveComponents(omega, amp, phase)


@overload
def irregular_ship_motion(
    hs: float,
    tp: float,
    heading: float,
    hull: ShipHull = ...,
    gamma: float = ...,
    duration_s: float = ...,
    dt: float = ...,
    n_components: int = ...,
    *,
    rng: np.random.Generator,
    ramp_s: float = ...,
    return_waves: Literal[False] = ...,
) -> MotionRecord: ...
@overload
def irregular_ship_motion(
    hs: float,
    tp: float,
    heading: float,
    hull: ShipHull = ...,
    gamma: float = ...,
    duration_s: float = ...,
    dt: float = ...,
    n_components: int = ...,
    *,
    rng: np.random.Generator,
    ramp_s: float = ...,
    return_waves: Literal[True],
) -> tuple[MotionRecord, WaveComponents]: ...


def irregular_ship_motion(
    hs: float,
    tp: float,
    heading: float,
    hull: ShipHull = _DEFAULT_HULL,
    gamma: float = 3.3,
    duration_s: float = 600.0,
    dt: float = 0.05,
    n_components: int = 200,
    *,
    rng: np.random.Generator,
    ramp_s: float = 20.0,
    return_waves: bool = False,
) -> MotionRecord | tuple[MotionRecord, WaveComponents]:
    """Ship motion in a long-crested irregular JONSWAP sea, as a :class:`MotionRecord`.

    The wave components of :func:`wave_elevation_components` (same ``rng`` -> same
    record) pass through :func:`heave_rao`, :func:`roll_rao` and :func:`pitch_rao`
    for the wave ``heading`` (rad, see module docstring), and the responses are summed
    on the grid ``t = i dt``, ``i = 0 .. round(duration_s / dt)`` (the record's own
    grid; the spline interpolates it). ``dt = 0.05 s`` resolves the shortest components (4 wp) with
    many samples per period.

    Sway, surge and yaw are zero: the closed-form model gives no horizontal motions,
    and the seed's scenarios drive the crane with roll, pitch and heave only (its
    motion platform has just these three). First-order sway of a ship in beam seas is of
    the order of the wave orbital motion, so this understates horizontal excitation.

    ``ramp_s`` (default 20 s, about two roll periods) multiplies the record by a C2
    ramp so the platform starts at rest (DESIGN section 10); 0 disables it. With
    ``return_waves=True`` the function returns ``(record, components)``; the wave
    elevation at the CG on the record's grid is ``components.elevation(record.t)``
    (not ramped).
    """
    heading = float(heading)
    if not math.isfinite(heading):
        raise ValueError(f"heading must be finite (rad), got {heading}")
    if not isinstance(hull, ShipHull):
        raise TypeError(f"hull must be a ShipHull, got {type(hull).__name__}")
    duration_s = _positive("duration_s", duration_s, "s")
    dt = _positive("dt", dt, "s")
    n = int(round(duration_s / dt)) + 1
    if n < 4:
        raise ValueError(f"duration_s / dt gives {n} samples; need at least 4")
    ramp_s = float(ramp_s)
    if not math.isfinite(ramp_s) or ramp_s < 0.0 or ramp_s > duration_s:
        raise ValueError(f"ramp_s must be in [0, duration_s = {duration_s}] s, got {ramp_s}")
    waves = wave_elevation_components(hs, tp, gamma, n_components, rng=rng)
    t = np.arange(n) * dt
    # Complex response amplitudes per component: columns heave, roll, pitch.
    rao = np.stack(
        [
            heave_rao(waves.omega, heading, hull),
            roll_rao(waves.omega, heading, hull),
            pitch_rao(waves.omega, heading, hull),
        ],
        axis=1,
    )
    coef = (waves.amplitude * np.exp(1j * waves.phase))[:, None] * rao  # (n_comp, 3)
    # Uniform grid: exp(i w (t0 + tau)) = exp(i w tau) exp(i w t0), so one block of
    # complex exponentials serves every chunk (the chunk's start phase goes into coef).
    m = min(n, 1024)
    block = np.exp(1j * np.outer(np.arange(m) * dt, waves.omega))  # (m, n_comp)
    resp = np.empty((n, 3))
    for i0 in range(0, n, m):
        rows = min(m, n - i0)
        shift = np.exp(1j * waves.omega * (i0 * dt))[:, None]
        resp[i0 : i0 + rows] = (block[:rows] @ (shift * coef)).real
    channels = np.zeros((n, 6))
    channels[:, 2] = resp[:, 0]  # heave
    channels[:, 3] = resp[:, 1]  # roll
    channels[:, 4] = resp[:, 2]  # pitch
    rec = MotionRecord(t, channels)
    if ramp_s > 0.0:
        rec = rec.with_ramp(ramp_s)
    if return_waves:
        return rec, waves
    return rec


# ----------------------------------------------------------------------------- helpers


def _positive(name: str, value: float, unit: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number > 0 {unit}, got {value!r}") from None
    if not math.isfinite(v) or v <= 0.0:
        raise ValueError(f"{name} must be finite and > 0 {unit}, got {value!r}")
    return v


def _check_rng(rng: object) -> None:
    if not isinstance(rng, np.random.Generator):
        raise TypeError(
            f"rng must be a numpy.random.Generator (e.g. env.np_random or "
            f"np.random.default_rng(seed)), got {type(rng).__name__}"
        )

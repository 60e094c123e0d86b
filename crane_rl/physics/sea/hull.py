"""A box-like hull and its closed-form response amplitude operators (step 3 of the ship-motion pipeline).

Ship response through closed-form parametric RAOs of a box-like hull (:func:`heave_rao`,
:func:`pitch_rao`, :func:`roll_rao`) of the ship's length, beam, draft and metacentric height.

Conventions: SI units, radians. Ship frame x starboard, y forward,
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

Deep-water dispersion uses standard gravity (:data:`STANDARD_GRAVITY`, 9.80665 m/s^2); the
pendulum and the crane kinematics use the thesis's 9.81 m/s^2. Every published ship scenario's
motion was synthesised with these values, so they stay as they are.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Standard gravity (m/s^2), for the deep-water dispersion relation k = w^2 / g.
STANDARD_GRAVITY = 9.80665

ArrayLike = float | np.ndarray

# ----------------------------------------------------------------------------- hull


@dataclass(frozen=True)
class ShipHull:
    """Principal particulars of the crane ship, modelled as a homogeneously loaded box.

    Defaults are the T-ACS crane ship of the seed thesis (Table 4.1): length between
    perpendiculars 192.94 m, beam 23.16 m, KG 6.648 m, GM 2.871 m. The draft (9.1 m) is
    not in the thesis and is assumed.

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
        which is why roll excites pendulation so strongly here.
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
    k = w * w / STANDARD_GRAVITY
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

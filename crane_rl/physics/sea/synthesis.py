"""Irregular ship motion: random-phase wave synthesis through the hull's RAOs (step 4 of the pipeline).

Random-phase superposition of long-crested components with frequencies jittered inside
equal-width bins (:func:`wave_elevation_components`), turned into heave, roll and pitch through
the RAOs of :mod:`crane_rl.physics.sea.hull` and written as a
:class:`~crane_rl.physics.sea.records.MotionRecord` (:func:`irregular_ship_motion`).

Randomness: every random function takes an explicit ``np.random.Generator`` (all randomness
flows from the env's ``np_random``).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from crane_rl.physics.sea.hull import _DEFAULT_HULL, ShipHull, heave_rao, pitch_rao, roll_rao
from crane_rl.physics.sea.records import MotionRecord
from crane_rl.physics.sea.spectrum import (
    SYNTHESIS_BAND,
    ArrayLike,
    check_gamma,
    jonswap_band_fraction,
    jonswap_spectrum,
)
from crane_rl.util.checks import require_generator, require_positive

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
    hs = require_positive("hs", hs, "m")
    tp = require_positive("tp", tp, "s")
    gamma = check_gamma(gamma)
    require_generator(rng)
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
    ramp so the platform starts at rest (an abrupt start kicks the payload); 0 disables it. With
    ``return_waves=True`` the function returns ``(record, components)``; the wave
    elevation at the CG on the record's grid is ``components.elevation(record.t)``
    (not ramped).
    """
    heading = float(heading)
    if not math.isfinite(heading):
        raise ValueError(f"heading must be finite (rad), got {heading}")
    if not isinstance(hull, ShipHull):
        raise TypeError(f"hull must be a ShipHull, got {type(hull).__name__}")
    duration_s = require_positive("duration_s", duration_s, "s")
    dt = require_positive("dt", dt, "s")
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

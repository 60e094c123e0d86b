"""Analytic reference: the spherical pendulum with a moving suspension point (seed section 2.1).

This is what the PyBullet scenes are checked against. It is integrated with scipy's
``solve_ivp`` (DOP853) at tight tolerance, independently of PyBullet, in two independent forms
that a test pins together:

* ``"angles"``: the thesis's eqs. (2.2)-(2.3) in its angle sequence (Fig. 2.1). Re-deriving them
  by Lagrange's equations (z up; the thesis's eq. 2.1 has z down) gives two signs that differ
  from the OCR'd thesis text: the Coriolis term of (2.2) is ``- 2 sin(mu_y) mu_x' mu_y'`` and the
  ``x_p`` term of (2.3) is ``- sin(mu_x) sin(mu_y) (x_p'' + 2c x_p')/L``. With the thesis's signs
  a free swing does not conserve energy; with ours it does (see tests/test_pendulum.py).
* ``"cartesian"``: Newton's law for the payload position with the cable as a holonomic
  constraint |r_Q - r_P| = L (tension as a Lagrange multiplier, Baumgarte-stabilised).

Damping is the thesis's combined friction/air term: a force ``-2 c m v`` on the payload's
*absolute* velocity, which is where the ``2c x_p'`` terms of eqs. (2.2)-(2.3) come from.

Angles are inertial and resolved along a fixed horizontal radial axis ``e_r`` (the boom/jib
plane) and the tangential axis ``e_t = e_z x e_r``, exactly as ``kinematics.sway_angles``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from crane_rl.physics.constants import GRAVITY
from crane_rl.physics.kinematics import boom_tip_inertial, payload_offset_from_angles, sway_angles
from crane_rl.physics.sea.records import MotionRecord

#: A suspension-point path: t -> (position, velocity, acceleration), each shape (3,), inertial, z up.
SuspensionPath = Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]]


@dataclass
class PendulumSolution:
    """Inertial pendulation angles (rad) and their rates on the requested time grid."""

    t: np.ndarray
    sway_in: np.ndarray
    sway_out: np.ndarray
    energy: np.ndarray  # specific mechanical energy of the payload (J/kg), inertial frame


def harmonic_path(amplitudes: tuple[float, float, float], omegas: tuple[float, float, float]) -> SuspensionPath:
    """Suspension point ``p_i = A_i sin(w_i t)``, eqs. (2.11)-(2.13) of section 2.2."""
    amp, om = np.asarray(amplitudes, dtype=float), np.asarray(omegas, dtype=float)

    def path(t: float):
        s, c = np.sin(om * t), np.cos(om * t)
        return amp * s, amp * om * c, -amp * om**2 * s

    return path


def spline_path(times: np.ndarray, points: np.ndarray) -> SuspensionPath:
    """Suspension point interpolated by a cubic spline through ``points`` (N, 3)."""
    spline = CubicSpline(np.asarray(times, dtype=float), np.asarray(points, dtype=float), axis=0)
    d1, d2 = spline.derivative(1), spline.derivative(2)
    return lambda t: (spline(t), d1(t), d2(t))


def boom_tip_path(
    motion: MotionRecord, luff: float, slew: float, boom_base: np.ndarray, boom_length: float, dt: float = 0.01
) -> SuspensionPath:
    """Boom-tip path of a crane with fixed luff and slew on a ship following ``motion``, eq. (3.19).

    The tip is computed on a fine grid and splined; with ``dt`` = 0.01 s the interpolation error
    of a 10 s swing is far below the integrator tolerance.
    """
    times = np.arange(motion.t0, motion.t_end + 0.5 * dt, dt)
    times = times[times <= motion.t_end]
    poses = motion.position(times)
    points = np.array([boom_tip_inertial(luff, slew, pose, boom_base, boom_length) for pose in poses])
    return spline_path(times, points)


def _angle_rhs(path: SuspensionPath, length: float, damping: float, gravity: float, e_r: np.ndarray, e_t: np.ndarray):
    two_c = 2.0 * damping

    def rhs(t, y):
        mu_x, mu_y, w_x, w_y = y
        _, v, a = path(t)
        big_a = a + two_c * v  # the thesis's [x_p'' + 2c x_p'] combination
        a_r, a_t, a_z = big_a @ e_r, big_a @ e_t, big_a[2]
        sx, cx, sy, cy = np.sin(mu_x), np.cos(mu_x), np.sin(mu_y), np.cos(mu_y)
        g_eff = (gravity + a_z) / length
        acc_x = -two_c * w_x + (2.0 * sy * w_x * w_y - g_eff * sx - a_r / length * cx) / cy
        acc_y = -two_c * w_y - sy * cy * w_x**2 - g_eff * cx * sy + a_r / length * sx * sy - a_t / length * cy
        return [w_x, w_y, acc_x, acc_y]

    return rhs


def _cartesian_rhs(path: SuspensionPath, length: float, damping: float, gravity: float):
    two_c = 2.0 * damping
    g_vec = np.array([0.0, 0.0, -gravity])
    stiffness = 1.0  # Baumgarte constants (1/s, 1/s^2): drift correction far slower than the swing is not needed
    length2 = length * length

    def rhs(t, y):
        d, d_rate = y[:3], y[3:]
        _, v, a = path(t)
        free = g_vec - a - two_c * (v + d_rate)
        gap = 0.5 * (d @ d - length2)
        gap_rate = d @ d_rate
        lam = (d @ free + d_rate @ d_rate + 2.0 * stiffness * gap_rate + stiffness**2 * gap) / (d @ d)
        return np.concatenate([d_rate, free - lam * d])

    return rhs


def simulate_pendulum(
    path: SuspensionPath,
    length: float,
    damping: float,
    t_eval: np.ndarray,
    sway0: tuple[float, float] = (0.0, 0.0),
    sway_rate0: tuple[float, float] = (0.0, 0.0),
    radial: tuple[float, float, float] = (1.0, 0.0, 0.0),
    gravity: float = GRAVITY,
    form: str = "angles",
    rtol: float = 1e-10,
    atol: float = 1e-12,
) -> PendulumSolution:
    """Integrate the moving-base spherical pendulum, eqs. (2.1)-(2.3), from rest relative to the path.

    ``sway_rate0`` are the initial angle rates (rad/s) *relative to* the suspension point.
    ``form`` selects the "angles" or "cartesian" formulation (see the module docstring).
    """
    if length <= 0:
        raise ValueError(f"cable length must be > 0, got {length}")
    if form not in ("angles", "cartesian"):
        raise ValueError(f"form must be 'angles' or 'cartesian', got {form!r}")
    t_eval = np.asarray(t_eval, dtype=float)
    e_r = np.asarray(radial, dtype=float)
    e_t = np.array([-e_r[1], e_r[0], 0.0])
    mu0 = np.asarray(sway0, dtype=float)
    w0 = np.asarray(sway_rate0, dtype=float)
    span = (float(t_eval[0]), float(t_eval[-1]))

    def solve(rhs, y0: np.ndarray):
        return solve_ivp(rhs, span, y0, method="DOP853", t_eval=t_eval, rtol=rtol, atol=atol)

    if form == "angles":
        sol = solve(_angle_rhs(path, length, damping, gravity, e_r, e_t), np.concatenate([mu0, w0]))
        mu_in, mu_out = sol.y[0], sol.y[1]
        offsets = np.array([payload_offset_from_angles(a, b, length, e_r) for a, b in zip(mu_in, mu_out)])
        offset_rates = _offset_rates(mu_in, mu_out, sol.y[2], sol.y[3], length, e_r, e_t)
    else:
        d0 = payload_offset_from_angles(mu0[0], mu0[1], length, e_r)
        eps = 1e-7
        d0_rate = (payload_offset_from_angles(mu0[0] + eps * w0[0], mu0[1] + eps * w0[1], length, e_r) - d0) / eps
        sol = solve(_cartesian_rhs(path, length, damping, gravity), np.concatenate([d0, d0_rate]))
        offsets, offset_rates = sol.y[:3].T, sol.y[3:].T
        angles = np.array([sway_angles(d, e_r) for d in offsets])
        mu_in, mu_out = angles[:, 0], angles[:, 1]
    if not sol.success:
        raise RuntimeError(f"pendulum integration failed: {sol.message}")
    base = [path(t) for t in sol.t]
    base_pos = np.array([b[0] for b in base])
    base_vel = np.array([b[1] for b in base])
    velocity = base_vel + offset_rates
    height = base_pos[:, 2] + offsets[:, 2]
    energy = 0.5 * np.sum(velocity**2, axis=1) + gravity * height
    return PendulumSolution(t=sol.t, sway_in=mu_in, sway_out=mu_out, energy=energy)


def _offset_rates(mu_in, mu_out, w_in, w_out, length, e_r, e_t):
    """Time derivative of eq. (2.1)'s offset for given angle rates (relative velocity of the payload)."""
    si, ci, so, co = np.sin(mu_in), np.cos(mu_in), np.sin(mu_out), np.cos(mu_out)
    dr = ci * co * w_in - si * so * w_out
    dt_ = co * w_out
    dz = si * co * w_in + ci * so * w_out
    return length * (dr[:, None] * e_r + dt_[:, None] * e_t + dz[:, None] * np.array([0.0, 0.0, 1.0]))

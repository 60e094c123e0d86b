"""Crane kinematics shared by the PyBullet scenes, the DPF controller and the metrics.

Frames: inertial z up; ship frame x starboard, y forward, z up, origin O at
the ship's centre of gravity. The ship's attitude follows the thesis's Euler sequence of
eq. (3.19): pitch about x, then roll about the new y' axis; yaw (about z, applied first) is an
extension for recorded motions. Hence ``R_ship = Rz(yaw) @ Rx(pitch) @ Ry(roll)``.

The boom-tip position in the ship frame is ``R + L_b [cos(luff) cos(slew), cos(luff) sin(slew),
sin(luff)]`` (eqs. 3.19-3.23, with slew measured from the starboard axis towards the bow, so
slew = 0 is "boom over the side perpendicular to the ship axis" as in chapter 4).

Pendulation angles (eq. 2.1, Fig. 2.1 and Fig. 3.4) are inertial: they are computed from the
payload position relative to the suspension point, resolved along the horizontal radial
direction at the slew heading (in-plane, eqs. 3.24-3.25) and the horizontal tangential direction
(out-of-plane).
The thesis's eq. (2.1) has z pointing down; with z up the payload offset is
``d = L [sin(mu_in) cos(mu_out) e_r + sin(mu_out) e_t - cos(mu_in) cos(mu_out) e_z]``.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import least_squares


def rot_x(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def ship_rotation(roll: float, pitch: float, yaw: float = 0.0) -> np.ndarray:
    """Ship attitude matrix (ship frame -> inertial), eq. (3.19): pitch about x, then roll about y'."""
    return rot_z(yaw) @ rot_x(pitch) @ rot_y(roll)


def boom_tip_in_ship(luff: float, slew: float, boom_base: np.ndarray, boom_length: float) -> np.ndarray:
    """Boom-tip position in the ship frame (the vector multiplied by the ship rotation in eq. 3.19)."""
    cl = math.cos(luff)
    return np.asarray(boom_base, dtype=float) + boom_length * np.array(
        [cl * math.cos(slew), cl * math.sin(slew), math.sin(luff)]
    )


def _axis_rotations(axis: int, angle: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotations about coordinate axis ``axis`` (as ``rot_x``/``rot_y``/``rot_z``) and their
    derivatives with respect to the angle, stacked: shape ``angle.shape + (3, 3)``."""
    c, s = np.cos(angle), np.sin(angle)
    rotation = np.zeros(np.shape(angle) + (3, 3))
    derivative = np.zeros_like(rotation)
    i, j = ((1, 2), (2, 0), (0, 1))[axis]
    rotation[..., axis, axis] = 1.0
    rotation[..., i, i], rotation[..., i, j], rotation[..., j, i], rotation[..., j, j] = c, -s, s, c
    derivative[..., i, i], derivative[..., i, j], derivative[..., j, i], derivative[..., j, j] = -s, -c, c, -s
    return rotation, derivative


def ship_rotation_and_rate(attitude: np.ndarray, attitude_rate: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ship attitude matrices of eq. (3.19) and their time derivatives, for stacked samples.

    ``attitude`` and ``attitude_rate`` have shape (n, 3): (roll, pitch, yaw) and their rates.
    Returns R and dR/dt, each (n, 3, 3), by the product rule on ``Rz(yaw) Rx(pitch) Ry(roll)``.
    """
    attitude, attitude_rate = np.atleast_2d(attitude), np.atleast_2d(attitude_rate)
    ry, dry = _axis_rotations(1, attitude[:, 0])
    rx, drx = _axis_rotations(0, attitude[:, 1])
    rz, drz = _axis_rotations(2, attitude[:, 2])
    rate = attitude_rate[:, :, None, None]
    rotation = rz @ rx @ ry
    rotation_rate = (drz @ rx @ ry) * rate[:, 2] + (rz @ drx @ ry) * rate[:, 1] + (rz @ rx @ dry) * rate[:, 0]
    return rotation, rotation_rate


def boom_tip_in_ship_rate(
    luff: float, slew: float, luff_rate: float, slew_rate: float, boom_length: float
) -> np.ndarray:
    """Time derivative of ``boom_tip_in_ship`` for given luff and slew rates (rad/s)."""
    cl, sl, cs, ss = math.cos(luff), math.sin(luff), math.cos(slew), math.sin(slew)
    return boom_length * np.array(
        [-sl * cs * luff_rate - cl * ss * slew_rate, -sl * ss * luff_rate + cl * cs * slew_rate, cl * luff_rate]
    )


def boom_tip_inertial(
    luff: float,
    slew: float,
    ship_pose: np.ndarray,
    boom_base: np.ndarray,
    boom_length: float,
) -> np.ndarray:
    """Inertial boom-tip position, eqs. (3.19)-(3.21).

    ``ship_pose`` is (sway, surge, heave, roll, pitch, yaw) of point O.
    """
    sway, surge, heave, roll, pitch, yaw = ship_pose
    rotation = ship_rotation(roll, pitch, yaw)
    return np.array([sway, surge, heave]) + rotation @ boom_tip_in_ship(luff, slew, boom_base, boom_length)


def boom_tip_xy_batch(
    q: np.ndarray, pose: np.ndarray, boom_base: np.ndarray, boom_length: float, rotation: np.ndarray | None = None
) -> np.ndarray:
    """Inertial boom-tip (x, y) (N, 2) for rows of (luff, slew) (N, 2) and ship pose (N, 6): eqs.
    (3.19)-(3.21) on a batch (``boom_tip_inertial`` row by row, to rounding). ``rotation``: the
    pose's attitude matrices (N, 3, 3) when the caller has them (several drive positions, one pose)."""
    if rotation is None:
        rotation = ship_rotation_and_rate(pose[:, 3:], np.zeros_like(pose[:, 3:]))[0]
    cl = np.cos(q[:, 0])
    local = boom_base + boom_length * np.stack([cl * np.cos(q[:, 1]), cl * np.sin(q[:, 1]), np.sin(q[:, 0])], 1)
    return pose[:, :2] + np.einsum("nij,nj->ni", rotation[:, :2], local)


#: central-difference step of the batched boom-tip derivatives (the scalar kinematics' too)
DIFFERENCE_STEP = 1e-6


def boom_tip_xy_jacobian_batch(
    q: np.ndarray, pose: np.ndarray, boom_base: np.ndarray, boom_length: float
) -> np.ndarray:
    """d (x, y) / d (luff, slew) (N, 2, 2) of :func:`boom_tip_xy_batch`, the ship pose held, by central
    differences (one attitude matrix per pose for the four tips)."""
    rotation = ship_rotation_and_rate(pose[:, 3:], np.zeros_like(pose[:, 3:]))[0]
    eps = DIFFERENCE_STEP
    columns = []
    for step in (np.array([eps, 0.0]), np.array([0.0, eps])):
        ahead = boom_tip_xy_batch(q + step, pose, boom_base, boom_length, rotation)
        behind = boom_tip_xy_batch(q - step, pose, boom_base, boom_length, rotation)
        columns.append((ahead - behind) / (2 * eps))
    return np.stack(columns, axis=2)


def boom_tip_xy_ship_velocity_batch(
    q: np.ndarray, pose: np.ndarray, pose_rate: np.ndarray, boom_base: np.ndarray, boom_length: float
) -> np.ndarray:
    """The boom tip's inertial (x, y) velocity (N, 2) from the ship's motion alone (drives held), by
    central differences along the pose rate."""
    eps = DIFFERENCE_STEP
    ahead = boom_tip_xy_batch(q, pose + eps * pose_rate, boom_base, boom_length)
    behind = boom_tip_xy_batch(q, pose - eps * pose_rate, boom_base, boom_length)
    return (ahead - behind) / (2 * eps)


def boom_tip_target_stationary_batch(
    q_op: np.ndarray, q_op_rate: np.ndarray, boom_base: np.ndarray, boom_length: float
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`boom_tip_target_stationary` and its rate (:func:`boom_tip_in_ship_rate`'s x, y) on rows of
    the operator's (luff, slew) (N, 2) and their rates: eqs. (3.22)-(3.23) on a batch."""
    cl, sl, cs, ss = np.cos(q_op[:, 0]), np.sin(q_op[:, 0]), np.cos(q_op[:, 1]), np.sin(q_op[:, 1])
    luff_rate, slew_rate = q_op_rate[:, 0], q_op_rate[:, 1]
    xy = boom_base[:2] + boom_length * np.stack([cl * cs, cl * ss], axis=1)
    rate = boom_length * np.stack(
        [-sl * cs * luff_rate - cl * ss * slew_rate, -sl * ss * luff_rate + cl * cs * slew_rate], 1
    )
    return xy, rate


def boom_tip_target_stationary(luff: float, slew: float, boom_base: np.ndarray, boom_length: float) -> np.ndarray:
    """Operator's inertial boom-tip target as for a stationary ship, eqs. (3.22)-(3.23).

    Returns (x_i, y_i): the horizontal boom-tip position the operator's luff and slew would give
    if the ship did not move.
    """
    return boom_tip_in_ship(luff, slew, boom_base, boom_length)[:2]


def solve_luff_slew(
    target_xy: np.ndarray,
    ship_pose: np.ndarray,
    boom_base: np.ndarray,
    boom_length: float,
    initial: tuple[float, float],
    tol: float = 1e-10,
    max_iter: int = 20,
) -> tuple[float, float]:
    """Inverse kinematics: luff and slew that put the boom tip at an inertial horizontal target.

    Solves eqs. (3.20)-(3.21) for (luff, slew) with the measured ship attitude and position by
    Newton's method with the analytic Jacobian, started from ``initial`` (the current angles, so
    the branch with the boom above its foot is kept). Raises ValueError if the target is out of
    the boom's reach (no convergence or a singular Jacobian at luff = +-90 deg).
    """
    sway, surge, heave, roll, pitch, yaw = ship_pose
    rotation2 = ship_rotation(roll, pitch, yaw)[:2, :]
    offset = np.array([sway, surge]) + rotation2 @ np.asarray(boom_base, dtype=float)
    luff, slew = float(initial[0]), float(initial[1])
    target = np.asarray(target_xy, dtype=float)
    for _ in range(max_iter):
        cl, sl, cs, ss = np.cos(luff), np.sin(luff), np.cos(slew), np.sin(slew)
        direction = np.array([cl * cs, cl * ss, sl])
        residual = offset + boom_length * rotation2 @ direction - target
        if np.max(np.abs(residual)) < tol * max(1.0, boom_length):
            return luff, slew
        d_luff = boom_length * rotation2 @ np.array([-sl * cs, -sl * ss, cl])
        d_slew = boom_length * rotation2 @ np.array([-cl * ss, cl * cs, 0.0])
        jacobian = np.column_stack([d_luff, d_slew])
        if abs(np.linalg.det(jacobian)) < 1e-9 * boom_length**2:
            break
        step = np.linalg.solve(jacobian, residual)
        luff -= float(np.clip(step[0], -0.5, 0.5))
        slew -= float(np.clip(step[1], -0.5, 0.5))
    raise ValueError(
        f"boom-tip target {target.tolist()} is unreachable for a boom of length {boom_length} m "
        f"from the current ship pose (inverse kinematics of eqs. 3.20-3.21 did not converge)"
    )


def closest_luff_slew(
    target_xy: np.ndarray,
    ship_pose: np.ndarray,
    boom_base: np.ndarray,
    boom_length: float,
    initial: tuple[float, float],
    luff_range: tuple[float, float],
) -> tuple[float, float]:
    """Luff (within ``luff_range``) and slew whose boom tip comes closest to an unreachable target.

    The fallback of :func:`solve_luff_slew` for controllers that must saturate rather than stop
    (heavy seas can carry a target out of the boom's reach): bounded least squares from the
    current angles.
    """
    target = np.asarray(target_xy, dtype=float)
    lo, hi = luff_range
    x0 = np.array([np.clip(initial[0], lo, hi), initial[1]])
    fit = least_squares(
        lambda q: boom_tip_inertial(q[0], q[1], ship_pose, boom_base, boom_length)[:2] - target,
        x0,
        bounds=([lo, -np.inf], [hi, np.inf]),
        xtol=1e-10,
    )
    return float(fit.x[0]), float(fit.x[1])


def polar_target(radius: float, angle: float) -> np.ndarray:
    """Tower-crane trolley position from trolley radius and jib angle, eqs. (3.26)-(3.27)."""
    return np.array([radius * np.cos(angle), radius * np.sin(angle)])


def solve_radius_angle(target_xy: np.ndarray, reference_angle: float) -> tuple[float, float]:
    """Inverse of eqs. (3.26)-(3.27): trolley radius and jib angle, angle unwrapped near a reference."""
    x, y = float(target_xy[0]), float(target_xy[1])
    radius = float(np.hypot(x, y))
    angle = float(np.arctan2(y, x))
    angle = reference_angle + (angle - reference_angle + np.pi) % (2.0 * np.pi) - np.pi
    return radius, angle


def heading_radial(heading: float) -> np.ndarray:
    """Horizontal unit vector e_r at an inertial heading (rad from x towards y): the in-plane axis.

    As in eqs. (3.24)-(3.25) the in-plane axis is the crane's slew heading (ship yaw plus slew, or
    the jib angle) in the horizontal plane. It deliberately ignores the small yaw of the tilted
    boom plane under ship roll and pitch, so the angles do not wobble with the ship.
    """
    return np.array([np.cos(heading), np.sin(heading), 0.0])


def sway_angles(payload_offset: np.ndarray, radial: np.ndarray) -> tuple[float, float]:
    """Inertial in-plane and out-of-plane pendulation angles (rad), inverse of eq. (2.1).

    ``payload_offset`` is payload position minus suspension point (inertial, z up); ``radial`` the
    horizontal unit vector along the boom/jib. The in-plane angle is the rotation about the
    tangential axis (positive: payload outward), the out-of-plane angle the subsequent rotation
    (positive: payload towards e_t = e_z x e_r).
    """
    # Scalar arithmetic: this runs every control step, where numpy's per-call cost dominates.
    dx, dy, dz = np.asarray(payload_offset, dtype=float).tolist()
    rx, ry = float(radial[0]), float(radial[1])
    length = math.sqrt(dx * dx + dy * dy + dz * dz)
    across = (dy * rx - dx * ry) / length if length > 0 else 0.0
    mu_out = math.asin(min(1.0, max(-1.0, across)))
    mu_in = math.atan2(dx * rx + dy * ry, -dz)
    return mu_in, mu_out


def payload_offset_from_angles(mu_in: float, mu_out: float, length: float, radial: np.ndarray) -> np.ndarray:
    """Payload position relative to the suspension point, eq. (2.1) with z up."""
    e_r = np.asarray(radial, dtype=float)
    e_t = np.array([-e_r[1], e_r[0], 0.0])
    return length * (
        np.sin(mu_in) * np.cos(mu_out) * e_r
        + np.sin(mu_out) * e_t
        - np.cos(mu_in) * np.cos(mu_out) * np.array([0.0, 0.0, 1.0])
    )

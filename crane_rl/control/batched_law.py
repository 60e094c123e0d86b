"""The DPF law (``crane_rl.control.law``) on a batch of measurements at once, for batched envs.

``batched_command(law, fields, history)`` gives the rate commands of N cranes from arrays with the
batch as their first axis: the delayed offset of eqs. 3.24-3.25 read from each window by the same
delay line (``filtered_value_rate`` takes extra axes after time), the inverse kinematics of eqs.
3.26-3.27 (tower, closed form) or 3.20-3.21 (ship: Newton's method on every row at once, as
``solve_luff_slew`` iterates; central-difference Jacobians as ``ShipCraneDPF.track``), and the same
PD (``DPFLaw._pd``). ``batched_track(law, fields, offset, offset_rate)`` is the tracking half alone
(``DPFLaw.track``: the suspension points to operator target + any offset; the batched envs'
``target_offset`` action mode). A ship row whose target the Newton iteration cannot reach (heavy seas, a
singular Jacobian) is handed to the scalar law, which owns the closest-reachable fallback.

The scalar law keeps its own ``math`` arithmetic: the archived v0 leaderboard rows were recorded
with it and reproduce bit for bit, which numpy's vectorised transcendental functions need not do.
The two agree to rounding (``tests/test_batched.py``: 1e-9).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from crane_rl.control.delay_line import filtered_value_rate
from crane_rl.control.law import DPFLaw, DPFMeasurement, ShipCraneDPF, TowerCraneDPF
from crane_rl.physics.kinematics import (
    boom_tip_target_stationary_batch,
    boom_tip_xy_jacobian_batch,
    boom_tip_xy_ship_velocity_batch,
    ship_rotation_and_rate,
)

__all__ = ["FIELDS", "SHIP_FIELDS", "batched_command", "batched_offset_components", "batched_track"]

#: the measurement fields of ``DPFMeasurement``, each (N, ...)
FIELDS = ("operator_position", "operator_rate", "drive_position", "drive_rate", "cable_length")
SHIP_FIELDS = ("platform_pose", "platform_rate", "platform_accel")


def batched_command(law: DPFLaw, fields: Mapping[str, np.ndarray], history: np.ndarray) -> np.ndarray:
    """Rate commands (N, 2) of ``law`` for N measurements (``fields``: ``DPFMeasurement``'s names,
    arrays with the batch first; ``cable_length`` (N,)) and sway windows ``history`` (N, samples, 2),
    newest sample last."""
    h = np.asarray(history, dtype=float)
    if h.ndim != 3 or h.shape[2] != 2 or h.shape[1] < law.history_samples:
        raise ValueError(f"history must have shape (N, >= {law.history_samples}, 2), got {h.shape}")
    bad = ~np.all(np.isfinite(h[:, -law.history_samples :]), axis=(1, 2))
    f = _checked_fields(law, fields, len(h), bad)
    if isinstance(law, TowerCraneDPF):
        offset, rate = _offset(law, h, f["cable_length"], f["drive_position"][:, 0], f["drive_rate"][:, 0])
        return _tower_track(law, f, offset, rate)
    heading = f["platform_pose"][:, 5] + f["drive_position"][:, 1]
    heading_rate = f["drive_rate"][:, 1] + f["platform_rate"][:, 5]
    offset, rate = _offset(law, h, f["cable_length"], heading, heading_rate)
    return _ship_track(law, f, offset, rate, lambda i, measurement: law.command(measurement, h[i]))


def batched_track(law: DPFLaw, fields: Mapping[str, np.ndarray], offset, offset_rate) -> np.ndarray:
    """Rate commands (N, 2) that move N suspension points to operator target + ``offset`` (N, 2;
    inertial xy, m, for t + lead) with ``offset_rate``: ``law.track`` on the batch (``fields`` as for
    :func:`batched_command`)."""
    offset, offset_rate = np.asarray(offset, dtype=float), np.asarray(offset_rate, dtype=float)
    n = len(offset)
    if offset.shape != (n, 2) or offset_rate.shape != (n, 2):
        raise ValueError(f"offset and offset_rate must have shape (N, 2), got {offset.shape}, {offset_rate.shape}")
    f = _checked_fields(law, fields, n, ~np.isfinite(offset).all(axis=1) | ~np.isfinite(offset_rate).all(axis=1))
    if isinstance(law, TowerCraneDPF):
        return _tower_track(law, f, offset, offset_rate)
    return _ship_track(
        law,
        f,
        offset,
        offset_rate,
        lambda i, measurement: law.track(measurement, offset[i], offset_rate[i]).rate_command,
    )


def _checked_fields(law: DPFLaw, fields: Mapping[str, np.ndarray], n: int, bad: np.ndarray) -> dict[str, np.ndarray]:
    """The measurement as float arrays; ValueError naming the first row with NaN/inf (``bad`` flags
    rows already found bad) or a cable length <= 0, TypeError for a law with no batched form."""
    if not isinstance(law, (TowerCraneDPF, ShipCraneDPF)):
        raise TypeError(f"no batched DPF for {type(law).__name__}")
    f = {name: np.asarray(value, dtype=float) for name, value in fields.items()}
    bad = bad.copy()
    for name in FIELDS + (SHIP_FIELDS if isinstance(law, ShipCraneDPF) else ()):
        bad |= ~np.isfinite(f[name].reshape(n, -1)).all(axis=1)
    if bad.any():
        raise ValueError(f"DPF measurement of row {int(np.flatnonzero(bad)[0])} contains NaN or inf")
    if not (f["cable_length"] > 0).all():
        raise ValueError(f"cable_length must be positive, got row {int(np.argmin(f['cable_length']))}")
    return f


def batched_offset_components(law: DPFLaw, history: np.ndarray, cable_length) -> np.ndarray:
    """DPF's delayed offset (eqs. 3.24-3.25) of N cranes in the slew frame, (radial, tangential) in
    m, (N, 2), for t + lead: the action of DPF in the ``target_offset_ff`` mode (times
    ``1 / max_offset_m``), which resolves it along the heading as :func:`_offset` does."""
    h = np.asarray(history, dtype=float)
    if h.ndim != 3 or h.shape[2] != 2 or h.shape[1] < law.history_samples:
        raise ValueError(f"history must have shape (N, >= {law.history_samples}, 2), got {h.shape}")
    radial, tangential, _, _ = _delayed_terms(law, h, np.asarray(cable_length, dtype=float))
    return np.stack([radial, tangential], axis=1)


def _delayed_terms(law: DPFLaw, h: np.ndarray, length) -> tuple[np.ndarray, ...]:
    """Gain x delayed payload offset along e_r and e_t (eqs. 3.24-3.25) and their rates, each (N,)."""
    g, dt, lead = law.gains, law.history_dt, law.lead
    t_in, t_out = max(g.tau_in - lead, 0.0), max(g.tau_out - lead, 0.0)
    window = np.swapaxes(h[:, -law.history_samples :], 0, 1)  # time first, as the delay line reads it
    (value, value_rate) = filtered_value_rate(window, dt, t_in, law.filter_samples)
    mi, mo, mi_r, mo_r = value[:, 0], value[:, 1], value_rate[:, 0], value_rate[:, 1]
    mo2, mo2_r = filtered_value_rate(window[:, :, 1], dt, t_out, law.filter_samples)
    a_in = np.sin(mi) * np.cos(mo)
    a_in_r = np.cos(mi) * np.cos(mo) * mi_r - np.sin(mi) * np.sin(mo) * mo_r
    a_out, a_out_r = np.sin(mo2), np.cos(mo2) * mo2_r
    return g.k_in * length * a_in, g.k_out * length * a_out, g.k_in * length * a_in_r, g.k_out * length * a_out_r


def _offset(law: DPFLaw, h: np.ndarray, length, heading, heading_rate) -> tuple[np.ndarray, np.ndarray]:
    """``DPFLaw._offset`` on the batch: gain x delayed payload offset (eqs. 3.24-3.25) and its rate."""
    radial, tangential, radial_rate, tangential_rate = _delayed_terms(law, h, length)
    heading = heading + law.lead * heading_rate
    e_r = np.stack([np.cos(heading), np.sin(heading)], axis=1)
    e_t = np.stack([-e_r[:, 1], e_r[:, 0]], axis=1)
    radial, tangential = radial[:, None], tangential[:, None]
    offset = radial * e_r + tangential * e_t
    rate = (
        radial_rate[:, None] * e_r
        + tangential_rate[:, None] * e_t
        + heading_rate[:, None] * (radial * e_t - tangential * e_r)
    )
    return offset, rate


def _tower_track(law: TowerCraneDPF, f: Mapping[str, np.ndarray], offset, offset_rate) -> np.ndarray:
    """``TowerCraneDPF.track`` on the batch (eqs. 3.26-3.27 and their inverse)."""
    cfg = law.config
    lead_op = f["operator_position"] + law.lead * f["operator_rate"]
    theta_i, r_i = lead_op[:, 0], lead_op[:, 1]
    theta_rate, r_rate = f["operator_rate"][:, 0], f["operator_rate"][:, 1]
    e_r_i = np.stack([np.cos(theta_i), np.sin(theta_i)], axis=1)
    x_i = r_i[:, None] * e_r_i
    x_i_rate = r_rate[:, None] * e_r_i + (r_i * theta_rate)[:, None] * np.stack([-e_r_i[:, 1], e_r_i[:, 0]], axis=1)
    target, target_rate = x_i + offset, x_i_rate + offset_rate
    radius = np.hypot(target[:, 0], target[:, 1])
    if (radius < 1e-6).any():
        raise ValueError(f"DPF trolley target of row {int(np.argmin(radius))} lies on the slew axis")
    reference = f["drive_position"][:, 0]
    angle = reference + (np.arctan2(target[:, 1], target[:, 0]) - reference + np.pi) % (2.0 * np.pi) - np.pi
    e_r = np.stack([np.cos(angle), np.sin(angle)], axis=1)
    e_t = np.stack([-e_r[:, 1], e_r[:, 0]], axis=1)
    ref_rate = np.stack([(e_t * target_rate).sum(axis=1) / radius, (e_r * target_rate).sum(axis=1)], axis=1)
    clipped = (radius < cfg.trolley_min) | (radius > cfg.trolley_max)
    ref_rate[:, 1] = np.where(clipped, 0.0, ref_rate[:, 1])
    ref = np.stack([angle, np.minimum(np.maximum(radius, cfg.trolley_min), cfg.trolley_max)], axis=1)
    return law._pd(ref, ref_rate, f["drive_position"], f["drive_rate"])


def _solve_luff_slew(law: ShipCraneDPF, target, pose, initial, tol=1e-10, max_iter=20):
    """``solve_luff_slew`` on every row at once; returns (luff, slew) rows and which rows converged."""
    rotation2 = ship_rotation_and_rate(pose[:, 3:], np.zeros_like(pose[:, 3:]))[0][:, :2]
    offset = pose[:, :2] + rotation2 @ law.boom_base
    lb = law.boom_length
    q = initial.copy()
    done = np.zeros(len(q), dtype=bool)
    failed = np.zeros(len(q), dtype=bool)
    for _ in range(max_iter):
        cl, sl, cs, ss = np.cos(q[:, 0]), np.sin(q[:, 0]), np.cos(q[:, 1]), np.sin(q[:, 1])
        direction = np.stack([cl * cs, cl * ss, sl], axis=1)
        residual = offset + lb * np.einsum("nij,nj->ni", rotation2, direction) - target
        done |= ~failed & (np.abs(residual).max(axis=1) < tol * max(1.0, lb))
        live = ~done & ~failed
        if not live.any():
            break
        d_luff = lb * np.einsum("nij,nj->ni", rotation2, np.stack([-sl * cs, -sl * ss, cl], axis=1))
        d_slew = lb * np.einsum("nij,nj->ni", rotation2, np.stack([-cl * ss, cl * cs, np.zeros_like(cl)], axis=1))
        jac = np.stack([d_luff, d_slew], axis=2)
        singular = np.abs(np.linalg.det(jac)) < 1e-9 * lb**2
        failed |= live & singular
        live &= ~singular
        safe = np.where(live[:, None, None], jac, np.eye(2))
        step = np.linalg.solve(safe, residual[:, :, None])[:, :, 0]
        q = np.where(live[:, None], q - np.clip(step, -0.5, 0.5), q)
    return q, done


def _ship_track(law: ShipCraneDPF, f: Mapping[str, np.ndarray], offset, offset_rate, scalar) -> np.ndarray:
    """``ShipCraneDPF.track`` on the batch; unreachable rows go to the scalar law (``scalar(i,
    measurement)``: row i's command from its ``DPFMeasurement``)."""
    lead = law.lead
    accel = f["platform_accel"]
    pose = f["platform_pose"] + lead * f["platform_rate"] + 0.5 * lead**2 * accel
    pose_rate = f["platform_rate"] + lead * accel
    op = f["operator_position"] + lead * f["operator_rate"]
    base, lb = law.boom_base, law.boom_length
    x_i, x_i_rate = boom_tip_target_stationary_batch(op, f["operator_rate"], base, lb)
    target = x_i + offset
    q_ref, reached = _solve_luff_slew(law, target, pose, f["drive_position"])
    jac = boom_tip_xy_jacobian_batch(q_ref, pose, base, lb)
    ship_rate = boom_tip_xy_ship_velocity_batch(q_ref, pose, pose_rate, base, lb)
    target_rate = x_i_rate + offset_rate - np.where(np.any(pose_rate != 0, axis=1)[:, None], ship_rate, 0.0)
    safe = np.where(reached[:, None, None], jac, np.eye(2))
    q_ref_rate = np.linalg.solve(safe, target_rate[:, :, None])[:, :, 0]
    command = law._pd(q_ref, q_ref_rate, f["drive_position"], f["drive_rate"])
    for i in np.flatnonzero(~reached):
        measurement = DPFMeasurement(
            **{name: f[name][i] for name in FIELDS[:4]},
            cable_length=float(f["cable_length"][i]),
            **{name: f[name][i] for name in SHIP_FIELDS},
        )
        command[i] = scalar(i, measurement)
    return command

"""The scenes' pendulum for a batch of envs, integrated as PyBullet integrates it (``crane_rl.physics.scenes.base``).

The scene's multibody is a fixed base (turned to the crane's heading ``psi`` at reset) with two
revolute cable joints, ``q1`` about -y and ``q2`` about the new x, and a prismatic hoist joint
``q3`` (the cable length, along the new -z) carrying the payload. In the base frame the payload
sits at ``q3 u`` with ``u = (sin q1 cos q2, sin q2, -cos q1 cos q2)`` (eq. 2.1 with z up). The two
cable links sit at the pivot (mass, no lever arm) with isotropic inertia ``I_c``, the payload has
isotropic inertia ``I_p = m 1e-4`` (the scene's 1 cm radius of gyration), so every link turns with
``|omega|^2 = q1'^2 + q2'^2`` about the pivot and the joint-space mass matrix is diagonal:

    M = diag(m q3^2 cos^2 q2 + 2 I_c + I_p,  m q3^2 + I_c + I_p,  m).

Lagrange's equations with the hoist held (``q3' = 0``: the envs never command the hoist; its motor
constraint resets ``q3'`` to the target after every substep, and M is diagonal, so it does not
touch the swing) give Featherstone's forward dynamics ``M q'' + C(q, q') = tau``::

    M11 q1'' = Q1 + 2 m q3^2 cos q2 sin q2 q1' q2'
    M22 q2'' = Q2 - m q3^2 cos q2 sin q2 q1'^2

with ``Q_i = F . d(q3 u)/dq_i`` for the total force on the payload, ``F = m g_eff + f``
(``g_eff = g - a_tip``, ``f`` the damping and gust force of the piece, ``piece_forcing``). Bullet
then steps semi-implicitly, ``q' += h q''`` and ``q += h q'``, at ``physics_hz``; the forcing is the
scene's own (``piece_forcing``: two pieces of constant ``g_eff`` per control period, damping at the
extrapolated mid-point velocity).

Not modelled (the envs never use them): hoist commands (the cable length is fixed per episode),
PyBullet's GUI and renderer, control rates at which the scene steps one substep per
``stepSimulation`` call (``_bullet_steps_exactly`` False): :class:`BatchedPendulum` refuses them.
"""

from __future__ import annotations

import numpy as np

from crane_rl.physics.crane_config import CraneConfig
from crane_rl.physics.kinematics import payload_offset_from_angles, rot_z, sway_angles
from crane_rl.physics.scenes.base import _bullet_steps_exactly, control_pieces, piece_forcing, piece_matrices
from crane_rl.util.checks import require_divides, require_range

#: The scene's payload radius of gyration squared (m^2): ``CraneScene._payload_inertia``.
PAYLOAD_GYRATION_SQ = 1e-4


class BatchedPendulum:
    """N pendulums, one per sub-env, in the suspension point's translating frame (module docstring).

    Arrays have the batch as their first axis. ``reset`` hangs chosen pendulums at inertial sway
    angles; ``advance`` integrates one control period for all of them from their suspension points'
    motion; ``offset`` / ``relative_velocity`` / ``payload_position`` are what the scene measures.
    """

    def __init__(self, config: CraneConfig, n: int):
        self.substeps = require_divides(config.physics_hz, config.control_hz)
        self.physics_dt = 1.0 / config.physics_hz
        self.control_dt = 1.0 / config.control_hz
        self.pieces = control_pieces(self.substeps, self.physics_dt)
        if not all(_bullet_steps_exactly(k, tau) for k, tau in self.pieces):
            raise NotImplementedError(
                f"the batched backend does not model PyBullet's one-call-per-substep stepping, which the "
                f"scene uses at physics_hz={config.physics_hz}, control_hz={config.control_hz}; pick rates "
                "whose substeps Bullet's accumulator takes exactly (e.g. 240/20 Hz)"
            )
        self._forcing = piece_matrices(self.pieces, self.physics_dt)
        self._gravity_vector = np.array([0.0, 0.0, float(config.gravity)])
        # CraneScene._build_pendulum: the cable links' mass and inertia follow the config's payload
        # and reference cable, whatever the scenario's payload.
        cable_mass = 2.5e-3 * float(config.payload_mass)
        self.cable_inertia = cable_mass * 1e-4 * float(config.cable_length) ** 2
        self.cable_length_min, self.cable_length_max = float(config.cable_length_min), float(config.cable_length_max)
        self.n = int(n)
        zeros3 = np.zeros((n, 3))
        self.q = np.zeros((n, 2))
        self.qd = np.zeros((n, 2))
        self.length = np.ones(n)
        self.mass = np.ones(n)
        self.damping = np.full(n, float(config.damping))
        self.base_cos, self.base_sin = np.ones(n), np.zeros(n)
        self.tip, self.tip_backward_velocity = zeros3.copy(), zeros3.copy()
        self.relative_velocity, self.previous_relative_velocity = zeros3.copy(), zeros3.copy()
        self.payload_position = zeros3.copy()

    def reset(
        self,
        i: int,
        tip: np.ndarray,
        tip_velocity: np.ndarray,
        length: float,
        sway_in: float,
        sway_out: float,
        mass: float,
        heading: float,
        damping: float,
    ) -> None:
        """Hang pendulum ``i`` at rest relative to its support (``CraneScene._reset_pendulum``)."""
        require_range("cable_length", length, self.cable_length_min, self.cable_length_max)
        require_range("sway_in (deg)", np.degrees(sway_in), -89.0, 89.0)
        require_range("sway_out (deg)", np.degrees(sway_out), -89.0, 89.0)
        require_range("payload_mass", mass, 0.0, None, low_inclusive=False)
        require_range("damping", damping, 0.0, None)
        radial = np.array([np.cos(heading), np.sin(heading), 0.0])
        local = rot_z(heading).T @ payload_offset_from_angles(sway_in, sway_out, length, radial)
        self.q[i] = sway_angles(local, np.array([1.0, 0.0, 0.0]))
        self.qd[i] = 0.0
        self.length[i], self.mass[i], self.damping[i] = length, mass, damping
        self.base_cos[i], self.base_sin[i] = np.cos(heading), np.sin(heading)
        self.tip[i] = tip
        self.tip_backward_velocity[i] = tip_velocity
        self.relative_velocity[i] = 0.0
        self.previous_relative_velocity[i] = 0.0
        self.payload_position[i] = tip + self.offset()[i]

    def _to_base(self, v: np.ndarray) -> np.ndarray:
        """Inertial vectors (..., 3) in each pendulum's base frame (turned by its reset heading)."""
        shape = (self.n,) + (1,) * (v.ndim - 2)
        c, s = self.base_cos.reshape(shape), self.base_sin.reshape(shape)
        return np.stack([c * v[..., 0] + s * v[..., 1], c * v[..., 1] - s * v[..., 0], v[..., 2]], axis=-1)

    def _to_inertial(self, v: np.ndarray) -> np.ndarray:
        c, s = self.base_cos, self.base_sin
        return np.stack([c * v[:, 0] - s * v[:, 1], s * v[:, 0] + c * v[:, 1], v[:, 2]], axis=-1)

    def _local_offset(self, q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
        """``q3 u(q1, q2)`` in the base frame (N, 3)."""
        length, c2 = self.length, np.cos(q2)
        return np.stack([length * np.sin(q1) * c2, length * np.sin(q2), -length * np.cos(q1) * c2], axis=-1)

    def offset(self) -> np.ndarray:
        """Payload minus suspension point, inertial (N, 3): ``R(psi) q3 u(q1, q2)``."""
        return self._to_inertial(self._local_offset(*self.q.T))

    def _relative(self) -> np.ndarray:
        """Payload velocity relative to the suspension point, inertial (N, 3): ``q3 du/dq q'``."""
        s1, s2 = np.sin(self.q).T
        c1, c2 = np.cos(self.q).T
        w1, w2 = self.qd.T
        length = self.length
        local = np.stack(
            [length * (c1 * c2 * w1 - s1 * s2 * w2), length * c2 * w2, length * (s1 * c2 * w1 + c1 * s2 * w2)], axis=-1
        )
        return self._to_inertial(local)

    def advance(self, tip_before_end: np.ndarray, tip_end: np.ndarray, external_force: np.ndarray) -> None:
        """Integrate one control period (``CraneScene.advance``) for every pendulum.

        ``tip_before_end``/``tip_end``: the suspension points one physics substep before the
        period's end and at its end (N, 3); ``external_force``: the gust on each payload (N, 3)."""
        h = self.physics_dt
        u_end = (tip_end - tip_before_end) / h
        relative = self.relative_velocity
        slope = (relative - self.previous_relative_velocity) / self.control_dt
        gravities, forces = piece_forcing(
            self._forcing,
            self.substeps * h,
            (self.tip, self.tip_backward_velocity, tip_end, u_end),
            (relative, slope),
            self.damping,
            self.mass,
            external_force,
            self._gravity_vector,
        )
        total = self._to_base(self.mass[:, None, None] * gravities + forces)  # (N, pieces, 3)
        length, m = self.length, self.mass
        ml2 = m * length * length
        rotary = m * PAYLOAD_GYRATION_SQ + self.cable_inertia
        m22 = ml2 + rotary
        m11_rest = rotary + self.cable_inertia
        q1, q2 = self.q.T
        w1, w2 = self.qd.T
        start_time = 0.0
        origin_q = (q1, q2)  # where Bullet last computed the payload link's frame (see below)
        for piece, (n_sub, tau) in enumerate(self.pieces):
            fx, fy, fz = (length * total[:, piece, j] for j in range(3))
            # PyBullet applies the force at the payload's extrapolated position, so it also exerts a
            # torque (lever x force) about the link origin it last cached: the current one after the
            # base was moved, but one substep old after a stepSimulation call of several substeps.
            point = self.payload_position + (relative + (0.5 * start_time) * slope) * start_time
            lever = point - self.tip - self._to_inertial(self._local_offset(*origin_q))
            tx, ty, tz = self._to_base(np.cross(lever, forces[:, piece])).T
            for _ in range(n_sub):
                origin_q = (q1, q2)
                s1, c1, s2, c2 = np.sin(q1), np.cos(q1), np.sin(q2), np.cos(q2)
                cs = ml2 * c2 * s2
                a1 = (c2 * (fx * c1 + fz * s1) - ty + 2.0 * cs * w1 * w2) / (ml2 * c2 * c2 + m11_rest)
                a2 = (fy * c2 + s2 * (fz * c1 - fx * s1) + tx * c1 + tz * s1 - cs * w1 * w1) / m22
                w1 = w1 + h * a1
                w2 = w2 + h * a2
                q1 = q1 + h * w1
                q2 = q2 + h * w2
            start_time += tau
        self.q = np.stack([q1, q2], axis=-1)
        self.qd = np.stack([w1, w2], axis=-1)
        self.tip, self.tip_backward_velocity = tip_end, u_end
        self.previous_relative_velocity = self.relative_velocity
        self.relative_velocity = self._relative()
        self.payload_position = self.tip + self.offset()

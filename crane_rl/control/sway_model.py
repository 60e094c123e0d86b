"""The linear sway model that the model-based references (LQG, MPC) are designed on.

Small angles, one horizontal inertial axis at a time. The payload's horizontal offset from the
suspension point, ``d = L (sin mu_in cos mu_out e_r + sin mu_out e_t)`` (eq. 2.1 projected on the
horizontal plane, the same offset DPF feeds back in eqs. 3.24-3.25), obeys the linearised
pendulum of eqs. 2.2-2.3 with a moving support:

    d'' = -omega_n^2 d - c d' - s'' + e,        omega_n^2 = g / L,

where ``s`` is the suspension point (boom tip or trolley), ``c`` the damping factor of eqs.
2.2-2.3 (it acts on the payload's velocity relative to the suspension point, as in the scenes)
and ``e`` every other horizontal acceleration (a gust's force over the payload mass).

The controlled quantity is the suspension point relative to the operator's inertial target
``x_op`` (eqs. 3.22-3.23 / 3.26-3.27): ``o = s - x_op`` and its rate ``z = o'``. The drives are
velocity sources that reach a commanded rate by a linear ramp over one control period, so over a
step of length ``h`` the suspension point's relative velocity ramps from ``z_prev`` to the command
``z`` and its acceleration is ``(z - z_prev) / h + a_op`` (``a_op``, the operator target's own
acceleration, joins ``e``). Per axis the exact discretisation of that ramp is

    x = (d, d', o, z_prev),   x+ = A x + B z + E e,

with the pendulum block discretised exactly for an acceleration held over the step (matrix
exponential). The ship's motion does not appear: it moves the suspension point through the ship
pose, which the tracking compensates (its velocity is fed forward in the drive-rate command), so
it enters only the drive limits (``crane_rl.control.mpc``). Not modelled: the vertical motion of
the suspension point (the parametric excitation of heave), large angles, the coupling of the two
axes at large angles. Both axes share the matrices.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm, solve_discrete_are

__all__ = ["AxisModel", "SwayWeights", "axis_model", "estimator_transition", "kalman_gain", "lqr_gain", "stage_cost"]


@dataclass(frozen=True)
class AxisModel:
    """The discrete model of one horizontal axis over steps of ``step`` seconds (module docstring)."""

    a: np.ndarray  # (4, 4)
    b: np.ndarray  # (4,)
    e: np.ndarray  # (4,) an acceleration held over the step
    step: float
    omega_n: float
    damping: float

    @property
    def pendulum_transition(self) -> np.ndarray:
        """(d, d') -> (d, d') over one step without input (2, 2)."""
        return self.a[:2, :2]

    @property
    def pendulum_input(self) -> np.ndarray:
        """(d, d') response to an acceleration held over one step (2,); the support's enters with a minus."""
        return self.e[:2]


def axis_model(omega_n: float, damping: float, step: float) -> AxisModel:
    """The exact discretisation of the module docstring's model for a step of ``step`` s."""
    if not (math.isfinite(omega_n) and omega_n > 0):
        raise ValueError(f"omega_n must be a positive frequency (rad/s), got {omega_n!r}")
    if not (math.isfinite(damping) and damping >= 0):
        raise ValueError(f"damping must be a non-negative number (1/s), got {damping!r}")
    if not (math.isfinite(step) and step > 0):
        raise ValueError(f"step must be a positive number of seconds, got {step!r}")
    continuous = np.array([[0.0, 1.0], [-(omega_n**2), -damping]])
    augmented = np.zeros((3, 3))
    augmented[:2, :2] = continuous
    augmented[1, 2] = 1.0  # the held acceleration enters d''
    block = expm(augmented * step)
    phi, gamma = block[:2, :2], block[:2, 2]
    a = np.zeros((4, 4))
    a[:2, :2] = phi
    a[:2, 3] = gamma / step  # -(z - z_prev) / h: z_prev enters with a plus
    a[2, 2] = 1.0
    a[2, 3] = 0.5 * step  # o+ = o + h (z_prev + z) / 2 (the linear ramp)
    b = np.array([-gamma[0] / step, -gamma[1] / step, 0.5 * step, 1.0])
    e = np.array([gamma[0], gamma[1], 0.0, 0.0])
    return AxisModel(a=a, b=b, e=e, step=float(step), omega_n=float(omega_n), damping=float(damping))


@dataclass(frozen=True)
class SwayWeights:
    """Weights of the quadratic cost per second of one axis (each term divided by its reference scale).

    ``sway``: the sway angle ``d / L`` in ``sway_ref_deg``; ``tracking``: ``o`` in ``tracking_ref_m``
    (the crane's ``max_offset_m``: the score fails an episode whose tracking error grows by more than
    about that much); ``accel``: the suspension point's acceleration from the drives,
    ``(z - z_prev) / h``, in ``accel_ref`` m/s^2; ``velocity``: ``z`` in ``velocity_ref`` m/s."""

    sway: float = 1.0
    tracking: float = 0.1
    accel: float = 0.01
    velocity: float = 0.0
    sway_ref_deg: float = 1.0

    def __post_init__(self) -> None:
        for name in ("sway", "tracking", "accel", "velocity", "sway_ref_deg"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"SwayWeights.{name} must be a non-negative number, got {value!r}")
        if self.accel <= 0 and self.velocity <= 0:
            raise ValueError("SwayWeights needs accel > 0 or velocity > 0: the input must cost something")


def stage_cost(
    weights: SwayWeights, cable_length: float, tracking_ref: float, accel_ref: float, velocity_ref: float, step: float
) -> tuple[np.ndarray, float, np.ndarray]:
    """``(Q, R, N)`` of the per-step cost ``x'Qx + R z^2 + 2 x'N z`` (weights per second times ``step``)."""
    sway = weights.sway / (cable_length * math.radians(weights.sway_ref_deg)) ** 2
    accel = weights.accel / (accel_ref * step) ** 2  # on (z - z_prev)^2
    q = np.diag([sway, 0.0, weights.tracking / tracking_ref**2, accel]) * step
    r = (accel + weights.velocity / velocity_ref**2) * step
    n = np.array([0.0, 0.0, 0.0, -accel]) * step
    return q, float(r), n


def lqr_gain(model: AxisModel, q: np.ndarray, r: float, n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The infinite-horizon discrete LQR: ``z = -K x`` minimises the sum of the stage costs.

    Returns ``K`` (4,) and the cost-to-go matrix ``P`` (4, 4) (the MPC's terminal cost)."""
    b = model.b[:, None]
    p = solve_discrete_are(model.a, b, q, np.array([[r]]), s=n[:, None])
    k = np.linalg.solve(np.array([[r]]) + b.T @ p @ b, b.T @ p @ model.a + n[None, :])
    return k[0], p


def kalman_gain(model: AxisModel, measurement_sd: float, accel_noise_sd: float, disturbance_sd: float) -> np.ndarray:
    """The steady-state Kalman gain (3,) of the sway estimator: state ``(d, d', e)``, the pendulum block
    of ``model`` driven by the measured suspension-point acceleration and a random-walk disturbance
    acceleration ``e`` (a gust, the parametric excitation, model error), measuring ``d``.

    ``measurement_sd``: the offset's noise (m, cable length times the angle noise);
    ``accel_noise_sd``: white acceleration noise (m/s^2) on ``d''``; ``disturbance_sd``: the random
    walk's step (m/s^2 per step)."""
    for name, value in (("measurement_sd", measurement_sd), ("accel_noise_sd", accel_noise_sd)):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a positive number, got {value!r}")
    if not (math.isfinite(disturbance_sd) and disturbance_sd >= 0):
        raise ValueError(f"disturbance_sd must be a non-negative number, got {disturbance_sd!r}")
    a = estimator_transition(model)
    g = np.concatenate([model.pendulum_input, [0.0]])
    noise = accel_noise_sd**2 * np.outer(g, g) + np.diag([0.0, 0.0, disturbance_sd**2]) + 1e-12 * np.eye(3)
    c = np.array([[1.0, 0.0, 0.0]])
    p = solve_discrete_are(a.T, c.T, noise, np.array([[measurement_sd**2]]))
    return (p @ c.T / (c @ p @ c.T + measurement_sd**2))[:, 0]


def estimator_transition(model: AxisModel) -> np.ndarray:
    """The estimator's state transition (3, 3) over one step: ``(d, d', e)``, ``e`` held."""
    a = np.eye(3)
    a[:2, :2] = model.pendulum_transition
    a[:2, 2] = model.pendulum_input
    return a

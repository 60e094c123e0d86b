"""Constrained MPC on the linear sway model, causal (a wave predictor) or privileged (the true future).

The controller is :class:`~crane_rl.control.lqg.LQGController` with its regulator replaced: every
control step it solves, warm-started, a quadratic program over a receding horizon of ``knots``
steps of ``step = horizon_s / knots`` seconds (``crane_rl.control.model_settings.MPCSettings``):

- the model is the sway model discretised at ``step`` (``crane_rl.control.sway_model``), both axes
  from the Kalman filter's estimate, the offset taken about the current disturbance's equilibrium
  ``d - e / omega_n^2`` (as the LQG regulates it: a steady force's lean cannot be removed, and
  chasing it abandons the target). The causal MPC predicts no change of the disturbance; the
  privileged one is given the gusts' true change over the horizon, both as the acceleration it
  adds and as the equilibrium it moves (the cost is on ``d_j - r_j``, ``r_j`` = the change over
  ``omega_n^2``). (A first version added the gusts' absolute accelerations to the shifted state,
  counting the current gust twice, and failed the operator's job in 19 of 128 tower_v1_test
  episodes);
- the decision variables are the suspension point's relative velocity ``z`` at the knots (both
  axes), piecewise linear between them; the cost is the LQR's stage cost at ``step`` plus the
  LQR's cost-to-go as the terminal cost (so a long horizon recovers the LQR when no limit binds);
- the constraints are the drives' rate and acceleration limits, mapped through the drives'
  Jacobian at the current configuration: ``|J^-1 (z_j + x_op' - v_ship_j)| <= rate_max`` and
  ``|J^-1 ((z_j - z_{j-1}) - (v_ship_j - v_ship_{j-1}))| <= accel_max step``. The ship's velocity
  at the suspension point ``v_ship_j`` over the horizon is what costs the drives' rate: the
  causal MPC predicts it from the MRU's rates (``crane_rl.control.wave_predictor``, fitted on
  training motions only), the privileged one reads it, and the tower crane's gusts, from the env
  (``CraneEnv.privileged_preview``). The operator's rate is held over the horizon (a causal
  controller cannot know the operator's next move; neither is given it).

The limits are tightened by :data:`LIMIT_MARGIN`. The first piece is applied for one control period: ``z = z_now + (z_1 - z_now) dt / step``.
Travel limits (end stops) are not constrained: the drives clip them, the tracking cost keeps the
suspension point near the operator's target. The solver is OSQP; when it does not converge the
step falls back to the LQR's command (``fallbacks`` counts them).
"""

from __future__ import annotations

import math

import numpy as np
import osqp
from scipy import sparse

from crane_rl.control.law import DPFMeasurement
from crane_rl.control.lqg import EstimatorNoise, LQGController, StepContext
from crane_rl.control.model_settings import MPCSettings
from crane_rl.control.sway_model import SwayWeights, axis_model, lqr_gain, stage_cost
from crane_rl.control.wave_predictor import WavePredictor, WavePredictorState
from crane_rl.physics.crane_config import CraneConfig

__all__ = ["MPCController", "PreviewSource"]

#: the constraints hold the drives this fraction inside their limits: the solver's tolerance and the
#: realisation (the Jacobian at the next configuration, the extrapolated ship velocity) stay inside them
LIMIT_MARGIN = 0.02


class PreviewSource:
    """What the privileged MPC reads of the future: an env's ``privileged_preview(times_s)`` returns
    the true ship pose rates (len(times), 6) and the gust accelerations on the payload (len(times), 3)
    at those times from now (``crane_rl.envs.base.CraneEnv.privileged_preview``)."""

    def privileged_preview(self, times_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError


class _Horizon:
    """The condensed QP data of one cable length: prediction maps and the cost's Hessian."""

    def __init__(self, controller: MPCController, cable_length: float):
        n, h = controller.settings.knots, controller.step
        model = axis_model(math.sqrt(controller.gravity / cable_length), float(controller.config.damping), h)
        q, r, cross = stage_cost(
            controller.weights, cable_length, controller.tracking_ref, *controller.reference_scales, h
        )
        _, terminal = lqr_gain(model, q, r, cross)
        a, b, e = model.a, model.b, model.e
        powers = [np.eye(4)]
        for _ in range(n):
            powers.append(a @ powers[-1])
        sx = np.stack(powers)  # (n + 1, 4, 4): x_j = A^j x0 + ...
        su = np.zeros((n + 1, 4, n))
        se = np.zeros((n + 1, 4, n))
        for j in range(1, n + 1):
            for i in range(1, j + 1):
                su[j, :, i - 1] = powers[j - i] @ b
                se[j, :, i - 1] = powers[j - i] @ e
        # cost = sum_j stage(x_{j-1}, z_j) + x_n' P x_n = Z'HZ + 2 f'Z + const
        hess = r * np.eye(n)
        fx = np.zeros((n, 4))
        fe = np.zeros((n, n))
        fr = np.zeros((n, n + 1))  # a reference r_j for the offset at knot j: the cost is on d_j - r_j
        unit_d = np.array([1.0, 0.0, 0.0, 0.0])
        for j in range(1, n + 1):
            su_prev, sx_prev, se_prev = su[j - 1], sx[j - 1], se[j - 1]
            unit = np.zeros(n)
            unit[j - 1] = 1.0
            hess += su_prev.T @ q @ su_prev + np.outer(su_prev.T @ cross, unit) + np.outer(unit, su_prev.T @ cross)
            fx += su_prev.T @ q @ sx_prev + np.outer(unit, cross @ sx_prev)
            fe += su_prev.T @ q @ se_prev + np.outer(unit, cross @ se_prev)
            fr[:, j - 1] += su_prev.T @ q @ unit_d + unit * (cross @ unit_d)
        hess += su[n].T @ terminal @ su[n]
        fx += su[n].T @ terminal @ sx[n]
        fe += su[n].T @ terminal @ se[n]
        fr[:, n] += su[n].T @ terminal @ unit_d
        self.hess = 0.5 * (hess + hess.T)
        self.fx, self.fe, self.fr = fx, fe, fr
        self.omega_n = model.omega_n


class MPCController(LQGController):
    """The module docstring's MPC for one crane ``config`` at ``control_dt``.

    ``predictor``: the causal wave predictor (ship crane); ``preview``: a :class:`PreviewSource`
    (the privileged reference). Neither: the ship's velocity is held at its measured value over
    the horizon (the tower crane has none)."""

    def __init__(
        self,
        config: CraneConfig,
        control_dt: float,
        weights: SwayWeights | None = None,
        noise: EstimatorNoise | None = None,
        settings: MPCSettings | None = None,
        tracking_ref: float = 1.0,
        predictor: WavePredictor | None = None,
        preview: PreviewSource | None = None,
    ):
        if predictor is not None and preview is not None:
            raise ValueError("an MPC is causal (a predictor) or privileged (a preview), not both")
        self.settings = settings or MPCSettings()
        self.step = self.settings.horizon_s / self.settings.knots
        if self.step < control_dt - 1e-12:
            raise ValueError(
                f"the MPC's knots ({self.settings.horizon_s} s / {self.settings.knots}) are closer than the "
                f"control period ({control_dt} s)"
            )
        self.knot_times = self.step * np.arange(self.settings.knots + 1)
        if predictor is not None and predictor.horizons_s[-1] < self.knot_times[-1] - 1e-9:
            raise ValueError(
                f"the wave predictor reaches {predictor.horizons_s[-1]:.2f} s, the MPC's horizon is "
                f"{self.knot_times[-1]:.2f} s"
            )
        self.predictor = predictor
        self.preview = preview
        self._predictor_state = WavePredictorState(predictor) if predictor is not None else None
        self._horizons: dict[float, _Horizon] = {}
        self._solver: osqp.OSQP | None = None
        self._solver_key: float | None = None
        self.fallbacks = 0
        self.solves = 0
        super().__init__(config, control_dt, weights, noise, tracking_ref)

    def reset(self) -> None:
        super().reset()
        if getattr(self, "_predictor_state", None) is not None:
            self._predictor_state.reset()

    def command(self, m: DPFMeasurement, sway: np.ndarray) -> np.ndarray:
        if self._predictor_state is not None:
            self._predictor_state.push(m.platform_rate if m.platform_rate is not None else np.zeros(6))
        self._measurement = m
        return super().command(m, sway)

    # -- the horizon ---------------------------------------------------------------------------
    def _future(self, context: StepContext) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The ship's velocity at the suspension point at the knots (n + 1, 2; knot 0 = now), the
        disturbance acceleration over each step (n, 2) and the gusts' change since now at the knots
        (n + 1, 2). The state is already taken about the current disturbance's equilibrium (the
        filter's estimate, ``LQGController``), so the causal MPC predicts no change; the privileged
        one is given the true gusts' change (the module docstring says how the cost follows it)."""
        n = self.settings.knots
        m = self._measurement
        none = np.zeros((n, 2)), np.zeros((n + 1, 2))
        if self.preview is not None:
            rates, gusts = self.preview.privileged_preview(self.knot_times)
            ship = np.array([self.suspension.ship_velocity(m.drive_position, m.platform_pose, r) for r in rates])
            ship[0] = context.ship_velocity
            change = gusts[:, :2] - gusts[0, :2]
            return ship, change[:-1], change
        if self._predictor_state is not None:
            rates = self._predictor_state.predict_at(self.knot_times)
            ship = np.array([self.suspension.ship_velocity(m.drive_position, m.platform_pose, r) for r in rates])
            ship[0] = context.ship_velocity
            return ship, *none
        return np.repeat(context.ship_velocity[None, :], n + 1, axis=0), *none

    def _horizon(self, cable_length: float) -> _Horizon:
        key = round(float(cable_length), 2)
        horizon = self._horizons.get(key)
        if horizon is None:
            horizon = self._horizons[key] = _Horizon(self, max(key, 1e-2))
        return horizon

    def regulate(self, x: np.ndarray, disturbance: np.ndarray, cable_length: float, context: StepContext) -> np.ndarray:
        """Solve the QP; the first piece of its plan for one control period (module docstring)."""
        n = self.settings.knots
        horizon = self._horizon(cable_length)
        ship, dist, change = self._future(context)
        reference = change / horizon.omega_n**2  # the lean a gust's change moves the equilibrium by
        gradient = np.concatenate(
            [horizon.fx @ x[axis] + horizon.fe @ dist[:, axis] - horizon.fr @ reference[:, axis] for axis in range(2)]
        )
        lower, upper, a_values = self._constraints(context, ship, x[:, 3])
        key = round(float(cable_length), 2)
        if self._solver is None or self._solver_key != key:
            self._setup(horizon, gradient, lower, upper, a_values, key)
        else:
            self._solver.update(q=2.0 * gradient, l=lower, u=upper, Ax=a_values)
        result = self._solver.solve(raise_error=False)
        self.solves += 1
        if result.info.status_val not in (osqp.SolverStatus.OSQP_SOLVED, osqp.SolverStatus.OSQP_SOLVED_INACCURATE):
            self.fallbacks += 1
            return super().regulate(x, disturbance, cable_length, context)
        plan = result.x.reshape(2, n)
        first = plan[:, 0]
        return x[:, 3] + (first - x[:, 3]) * (self.dt / self.step)

    def _constraints(
        self, context: StepContext, ship: np.ndarray, z_now: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Bounds and the constraint matrix's values (in the fixed pattern of :meth:`_pattern`)."""
        n = self.settings.knots
        inv = context.jacobian_inverse
        rate_offset = (context.operator_rate[None, :] - ship[1:]) @ inv.T  # (n, 2 drives)
        rate_max = (1.0 - LIMIT_MARGIN) * self.rate_max
        rate_lo = (-rate_max[None, :] - rate_offset).reshape(-1)
        rate_hi = (rate_max[None, :] - rate_offset).reshape(-1)
        ship_change = np.diff(ship, axis=0) @ inv.T  # (n, 2)
        accel = (1.0 - LIMIT_MARGIN) * self.accel_max * self.step
        first = np.zeros((n, 2))
        first[0] = z_now @ inv.T  # z_0 = z_now moves to the bounds
        accel_lo = (-accel[None, :] + ship_change + first).reshape(-1)
        accel_hi = (accel[None, :] + ship_change + first).reshape(-1)
        lower = np.concatenate([rate_lo, accel_lo])
        upper = np.concatenate([rate_hi, accel_hi])
        return lower, upper, self._values(inv)

    def _values(self, inv: np.ndarray) -> np.ndarray:
        """The constraint matrix's non-zeros in the CSC order of :meth:`_pattern`: column (axis, j)
        holds the rate rows of knot j, its accel rows (+J^-1) and the next knot's accel rows (-J^-1)."""
        n = self.settings.knots
        columns = []
        for axis in range(2):
            c = inv[:, axis]
            block = np.tile(np.concatenate([c, c, -c]), n)
            columns.append(block[:-2])  # the last knot has no next knot
        return np.concatenate(columns)

    def _pattern(self) -> tuple[np.ndarray, np.ndarray]:
        """Row indices and column pointers of the constraint matrix (rows: 2n rate, 2n accel)."""
        n = self.settings.knots
        indices, indptr = [], [0]
        for _axis in range(2):
            for j in range(n):
                rows = [2 * j, 2 * j + 1, 2 * n + 2 * j, 2 * n + 2 * j + 1]
                if j + 1 < n:
                    rows += [2 * n + 2 * (j + 1), 2 * n + 2 * (j + 1) + 1]
                indices.extend(rows)
                indptr.append(len(indices))
        return np.array(indices), np.array(indptr)

    def _setup(self, horizon: _Horizon, gradient, lower, upper, a_values, key: float) -> None:
        n = self.settings.knots
        hess = sparse.block_diag([horizon.hess, horizon.hess], format="csc")
        indices, indptr = self._pattern()
        a = sparse.csc_matrix((a_values, indices, indptr), shape=(4 * n, 2 * n))
        solver = osqp.OSQP()
        solver.setup(
            P=sparse.triu(2.0 * hess, format="csc"),
            q=2.0 * gradient,
            A=a,
            l=lower,
            u=upper,
            eps_abs=1e-5,
            eps_rel=1e-5,
            max_iter=4000,
            polishing=False,
            warm_starting=True,
            verbose=False,
        )
        self._solver, self._solver_key = solver, key

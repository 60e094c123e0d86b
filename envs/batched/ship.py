"""The ship crane on the batched backend: ``ShipCraneEnv`` (eqs. 3.19-3.23) for N sub-envs at once.

Per episode each sub-env's ship-motion record is evaluated once on the control grid and one physics
substep before each control instant (as ``ShipCraneScene.reset`` does), the attitude matrices of
eq. (3.19) with it, and the operator's luff and slew profiles on the env's time grid; per step the
boom tip follows the batched drives: ``O + R_ship (R + L_b (cos luff cos slew, cos luff sin slew,
sin luff))``. The MRU's bias and white noise (``mru_bias``, ``mru_noise``) are drawn per episode from
``noise_rng`` in the PyBullet env's order. What the backend supports: ``envs/batched/vector_env.py``.
"""

from __future__ import annotations

import math

import numpy as np

from crane_rl.envs.batched.vector_env import BatchedCraneEnv
from crane_rl.envs.ship_crane import ShipCraneEnv
from crane_rl.physics.kinematics import ship_rotation_and_rate
from crane_rl.tasks.scenarios import MRU_SCALE, ShipScenario
from crane_rl.util.checks import require_range


class BatchedShipCraneEnv(BatchedCraneEnv):
    """``crane_rl/ShipCrane-v1`` and ``crane_rl/ShipCraneResonance-v1`` as batched vector envs
    (env card: ``ShipCraneEnv``)."""

    env_cls = ShipCraneEnv
    noise_width = 2 + MRU_SCALE.size

    def __init__(self, num_envs: int, **kwargs):
        super().__init__(num_envs, **kwargs)
        n = self.num_envs
        self._boom_base = np.array(self.config.boom_base, dtype=float)
        # per sub-env and control step: ship pose, rate, acceleration (6 each), attitude (3 x 3), and
        # the ship's position and attitude one physics substep earlier
        self._ship = np.zeros((n, 1, 18))
        self._rotation = np.zeros((n, 1, 3, 3))
        self._before_position = np.zeros((n, 1, 3))
        self._before_rotation = np.zeros((n, 1, 3, 3))
        self._mru_bias = np.zeros((n, 3, 6))
        self._mru_noise = np.zeros(n)

    def _start_episode(self, i: int, scenario: ShipScenario, steps: int, noise_rng: np.random.Generator):
        cfg = self.config
        luff, slew = math.radians(scenario.luff0_deg), math.radians(scenario.slew0_deg)
        require_range("luff (deg)", scenario.luff0_deg, cfg.luff_min_deg, cfg.luff_max_deg)
        require_range("slew (deg)", scenario.slew0_deg, cfg.slew_min_deg, cfg.slew_max_deg)
        motion = scenario.motion(cfg.gravity)
        n_grid = int(np.floor((motion.t_end - motion.t0) / self.control_dt + 1e-9)) + 1
        grid = motion.t0 + self.control_dt * np.arange(n_grid)
        pose, rate, accel = motion.evaluate(grid)
        rotation, rotation_rate = ship_rotation_and_rate(pose[:, 3:], rate[:, 3:])
        before = motion.position(np.maximum(grid - self.pendulum.physics_dt, motion.t0))
        for name in ("_ship", "_rotation", "_before_position", "_before_rotation"):
            self._grow(name, n_grid)
        self._ship[i, :n_grid] = np.concatenate([pose, rate, accel], axis=1)
        self._rotation[i, :n_grid] = rotation
        self._before_position[i, :n_grid] = before[:, :3]
        self._before_rotation[i, :n_grid] = ship_rotation_and_rate(before[:, 3:], np.zeros_like(before[:, 3:]))[0]
        t = self._grid(steps)
        self._grow("_operator", len(t))
        operator = scenario.operator()
        for axis, profile in enumerate((operator.axis0, operator.axis1)):
            rate_t, position = profile(t)
            self._operator[i, : len(t), 0, axis] = position
            self._operator[i, : len(t), 1, axis] = rate_t
        self._grow("_gust", len(t))  # no gusts at sea
        self.drives.reset(i, np.array([luff, slew]), scenario.drive_lag_s)
        r = self._boom_in_ship(np.array([[luff, slew]]))[0]
        tip = pose[0, :3] + rotation[0] @ r
        velocity = rate[0, :3] + rotation_rate[0] @ r
        # noise_rng's order in the PyBullet env: the episode's MRU bias, then per measurement the
        # sway sensors' two draws and the MRU's eighteen (each only where its level is non-zero)
        self._mru_bias[i] = (
            scenario.mru_bias * MRU_SCALE * noise_rng.standard_normal(MRU_SCALE.shape) if scenario.mru_bias > 0 else 0.0
        )
        self._mru_noise[i] = scenario.mru_noise
        columns = [
            c
            for c, on in ((slice(0, 2), scenario.sensor_noise_deg > 0), (slice(2, None), scenario.mru_noise > 0))
            if on
        ]
        draws = np.zeros((len(t), self.noise_width))
        raw = noise_rng.standard_normal((len(t), sum(len(range(self.noise_width)[c]) for c in columns)))
        start = 0
        for c in columns:
            width = len(range(self.noise_width)[c])
            draws[:, c] = raw[:, start : start + width]
            start += width
        return tip, velocity, float(pose[0, 5] + slew), draws

    def _boom_in_ship(self, drive_position: np.ndarray) -> np.ndarray:
        """Boom tips in the ship frame (N, 3) for (luff, slew) rows (eqs. 3.19-3.23)."""
        luff, slew = drive_position[:, 0], drive_position[:, 1]
        cl = np.cos(luff)
        direction = np.stack([cl * np.cos(slew), cl * np.sin(slew), np.sin(luff)], axis=1)
        return self._boom_base + self.config.boom_length * direction

    def _suspension(self, k: np.ndarray, positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        rows = np.arange(self.num_envs)
        before = self._before_position[rows, k] + np.einsum(
            "nij,nj->ni", self._before_rotation[rows, k], self._boom_in_ship(positions[:, 0])
        )
        end = self._ship[rows, k, :3] + np.einsum(
            "nij,nj->ni", self._rotation[rows, k], self._boom_in_ship(positions[:, 1])
        )
        return before, end

    def _heading(self, k: np.ndarray) -> np.ndarray:
        """Ship yaw plus slew, the in-plane axis of eqs. 3.24-3.25."""
        return self._ship[np.arange(self.num_envs), k, 5] + self.drives.position[:, 1]

    def _platform(self, k: np.ndarray, noise: np.ndarray) -> list[np.ndarray]:
        """Ship pose, rate and acceleration as the MRU gives them (``ShipCraneEnv._mru``)."""
        exact = self._ship[np.arange(self.num_envs), k].reshape(-1, 3, 6)
        measured = exact + self._mru_bias + self._mru_noise[:, None, None] * MRU_SCALE * noise.reshape(-1, 3, 6)
        return [measured[:, 0], measured[:, 1], measured[:, 2]]

    def _targets(self, operator_position: np.ndarray) -> np.ndarray:
        """The operator's inertial boom-tip targets as for a stationary ship (eqs. 3.22-3.23)."""
        return self._boom_in_ship(operator_position)[:, :2]

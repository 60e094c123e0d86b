"""The tower crane on the batched backend: ``TowerCraneEnv`` (eqs. 3.26-3.27) for N sub-envs at once.

Per episode the operator's jib and trolley profiles and the gust are evaluated on the control grid;
per step the trolley follows the batched drives: ``(r cos(theta), r sin(theta), h)``. What the
backend supports: ``envs/batched/vector_env.py``.
"""

from __future__ import annotations

import math

import numpy as np

from crane_rl.envs.batched.vector_env import BatchedCraneEnv
from crane_rl.envs.tower_crane import TowerCraneEnv
from crane_rl.physics.kinematics import polar_target
from crane_rl.tasks.scenarios import TowerScenario
from crane_rl.util.checks import require_range


class BatchedTowerCraneEnv(BatchedCraneEnv):
    """``crane_rl/TowerCrane-v1`` as a batched vector env (env card: ``TowerCraneEnv``)."""

    env_cls = TowerCraneEnv

    def _start_episode(self, i: int, scenario: TowerScenario, steps: int, noise_rng: np.random.Generator):
        cfg = self.config
        radius = float(scenario.trolley0)
        require_range("trolley", radius, cfg.trolley_min, cfg.trolley_max)
        jib = math.radians(scenario.jib0_deg)
        require_range("jib_angle", jib, -1e3, 1e3)
        operator = scenario.operator(
            math.radians(cfg.slew_rate_max_deg),
            math.radians(cfg.slew_accel_max_deg),
            cfg.trolley_rate_max,
            cfg.trolley_accel_max,
        )
        t = self._grid(steps)
        self._grow("_operator", len(t))
        self._grow("_gust", len(t))
        for axis, profile in enumerate((operator.axis0, operator.axis1)):
            rate, position = profile(t)
            self._operator[i, : len(t), 0, axis] = position
            self._operator[i, : len(t), 1, axis] = rate
        self._gust[i] = 0.0
        if scenario.gust_force:
            on = (scenario.gust_start_s <= t) & (t < scenario.gust_start_s + scenario.gust_duration_s)
            h = np.radians(scenario.gust_heading_deg)
            self._gust[i, : len(t)] = on[:, None] * (scenario.gust_force * np.array([np.cos(h), np.sin(h), 0.0]))
        self.drives.reset(i, np.array([jib, radius]), scenario.drive_lag_s)
        tip = np.array([radius * math.cos(jib), radius * math.sin(jib), cfg.tower_height])
        draws = noise_rng.standard_normal((len(t), 2)) if scenario.sensor_noise_deg > 0 else np.zeros((len(t), 2))
        return tip, np.zeros(3), jib, draws

    def _trolley(self, drive_position: np.ndarray) -> np.ndarray:
        angle, radius = drive_position[:, 0], drive_position[:, 1]
        height = np.full_like(radius, self.config.tower_height)
        return np.stack([radius * np.cos(angle), radius * np.sin(angle), height], axis=1)

    def _suspension(self, k: np.ndarray, positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self._trolley(positions[:, 0]), self._trolley(positions[:, 1])

    def _heading(self, k: np.ndarray) -> np.ndarray:
        return self.drives.position[:, 0]

    def _targets(self, operator_position: np.ndarray) -> np.ndarray:
        """The operator's inertial trolley targets (eqs. 3.26-3.27)."""
        return polar_target(operator_position[:, 1], operator_position[:, 0]).T

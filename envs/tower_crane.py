"""``crane_rl/TowerCrane-v0``: the thesis's scale-model tower crane (seed 5.3-5.4)."""

from __future__ import annotations

import numpy as np

from crane_rl.kinematics import polar_target
from crane_rl.scenarios import TowerScenario, sample_tower_scenario
from crane_rl.scenes.tower_crane import TowerCraneConfig, TowerCraneScene
from crane_rl.envs.base import CraneEnv, RewardWeights, check_kwargs

#: Thesis Fig. 5.11: in- and out-of-plane initial disturbances, no manoeuvre.
INITIAL_SWING_SCENARIO = TowerScenario(scenario_id="thesis-initial-swing", duration_s=20.0, task="hold",
                                       sway_in0_deg=10.0, sway_out0_deg=10.0)


class TowerCraneEnv(CraneEnv):
    """Tower crane: jib rotation and trolley. Drives: (jib angle, trolley radius).

    Randomised manoeuvres (trapezoidal jib rotations and trolley travel), initial swings, wind
    gusts and sensor noise; ``reset(options={"scenario": {...}})`` pins a scenario.
    """

    obs_fields = (("sway", 2), ("sway_rate", 2), ("drive_position", 2), ("drive_rate", 2),
                  ("operator_position", 2), ("operator_rate", 2), ("cable_length", 1))
    env_kwargs = CraneEnv.env_kwargs + ("episode_s",)

    def __init__(self, **kwargs):
        check_kwargs(type(self), kwargs)
        scene_cfg = dict(kwargs.get("scene") or {})
        scene_cfg.setdefault("control_hz", kwargs.get("control_hz", 20.0))
        scene_cfg.setdefault("physics_hz", kwargs.get("physics_hz", 240.0))
        self.config = TowerCraneConfig.from_dict(scene_cfg)
        reward = kwargs.get("reward") or {"tracking_ref": 0.05}
        super().__init__(history_s=kwargs.get("history_s", 1.5), control_hz=self.config.control_hz,
                         reward=RewardWeights(**reward) if isinstance(reward, dict) else reward,
                         sway_limit_deg=kwargs.get("sway_limit_deg", 80.0), render_mode=kwargs.get("render_mode"))
        self.randomize = bool(kwargs.get("randomize", True))
        self.episode_s = float(kwargs.get("episode_s", 20.0))
        default = kwargs.get("scenario") or INITIAL_SWING_SCENARIO
        self.default_scenario = default if isinstance(default, TowerScenario) else TowerScenario.from_dict(default)
        self.scene = TowerCraneScene(self.config, gui=self.render_mode == "human")
        self.scenario = self.default_scenario

    def _begin_episode(self, options: dict):
        pinned = options.get("scenario")
        if pinned is not None:
            scenario = pinned if isinstance(pinned, TowerScenario) else TowerScenario.from_dict(pinned)
        elif self.randomize:
            cfg = self.config
            scenario = sample_tower_scenario(self.np_random, duration_s=self.episode_s,
                                             trolley_range=(max(0.4, cfg.trolley_min), min(1.016, cfg.trolley_max)))
        else:
            scenario = self.default_scenario
        self.scenario = scenario
        self.duration_s = scenario.duration_s
        self.sensor_noise = np.radians(scenario.sensor_noise_deg)
        cfg = self.config
        self.operator = scenario.operator(np.radians(cfg.slew_rate_max_deg), np.radians(cfg.slew_accel_max_deg),
                                          cfg.trolley_rate_max, cfg.trolley_accel_max)
        return self.scene.reset(np.radians(scenario.jib0_deg), scenario.trolley0, cable_length=scenario.cable_length,
                                sway_in=np.radians(scenario.sway_in0_deg), sway_out=np.radians(scenario.sway_out0_deg),
                                payload_mass=scenario.payload_mass)

    def _before_step(self) -> None:
        self.scene.external_force = self.scenario.gust(self.t)

    def operator_target(self, command) -> np.ndarray:
        """The operator's inertial trolley target (eqs. 3.26-3.27)."""
        return polar_target(command.position[1], command.position[0])

    def _tracking_error(self, state, command) -> float:
        return float(np.linalg.norm(state.suspension_point[:2] - self.operator_target(command)))

    def _fields(self, state, command) -> dict:
        return {"drive_position": state.drive_position, "drive_rate": state.drive_rate,
                "operator_position": command.position, "operator_rate": command.rate,
                "cable_length": state.cable_length}

"""``crane_rl/ShipCrane-v0`` and ``crane_rl/ShipCraneResonance-v0``: the T-ACS ship crane at sea."""

from __future__ import annotations

import numpy as np

from crane_rl.kinematics import boom_tip_target_stationary
from crane_rl.scenarios import ShipScenario, sample_ship_scenario
from crane_rl.scenes.ship_crane import ShipCraneConfig, ShipCraneScene
from crane_rl.envs.base import CraneEnv, RewardWeights, check_kwargs

#: The thesis's chapter 4 worst case as a pinned scenario (ShipCraneResonance-v0).
RESONANCE_SCENARIO = ShipScenario(scenario_id="thesis-worst-case", duration_s=300.0, sea="worst_case",
                                  cable_length=27.1, payload_mass=20000.0, luff0_deg=45.0, slew0_deg=0.0)


class ShipCraneEnv(CraneEnv):
    """Ship-mounted boom crane driven by sea-state ship motion. Drives: (luff, slew).

    ``randomize=True`` samples a scenario from the training distribution at every reset (see
    ``crane_rl.scenarios.sample_ship_scenario``); ``randomize=False`` replays ``scenario``.
    ``reset(options={"scenario": {...}})`` pins one scenario either way.
    """

    obs_fields = (("sway", 2), ("sway_rate", 2), ("drive_position", 2), ("drive_rate", 2),
                  ("operator_position", 2), ("operator_rate", 2), ("ship_pose", 6), ("ship_rate", 6), ("ship_accel", 6),
                  ("cable_length", 1))
    env_kwargs = CraneEnv.env_kwargs + ("episode_s",)

    def __init__(self, **kwargs):
        check_kwargs(type(self), kwargs)
        scene_cfg = dict(kwargs.get("scene") or {})
        scene_cfg.setdefault("control_hz", kwargs.get("control_hz", 20.0))
        scene_cfg.setdefault("physics_hz", kwargs.get("physics_hz", 240.0))
        self.config = ShipCraneConfig.from_dict(scene_cfg)
        reward = kwargs.get("reward") or {}
        super().__init__(history_s=kwargs.get("history_s", 5.0), control_hz=self.config.control_hz,
                         reward=RewardWeights(**reward) if isinstance(reward, dict) else reward,
                         sway_limit_deg=kwargs.get("sway_limit_deg", 80.0), render_mode=kwargs.get("render_mode"))
        self.randomize = bool(kwargs.get("randomize", True))
        self.episode_s = float(kwargs.get("episode_s", 120.0))
        default = kwargs.get("scenario") or RESONANCE_SCENARIO
        self.default_scenario = default if isinstance(default, ShipScenario) else ShipScenario.from_dict(default)
        self.scene = ShipCraneScene(self.config, gui=self.render_mode == "human")
        self.scenario = self.default_scenario

    def _begin_episode(self, options: dict):
        pinned = options.get("scenario")
        if pinned is not None:
            scenario = pinned if isinstance(pinned, ShipScenario) else ShipScenario.from_dict(pinned)
        elif self.randomize:
            scenario = sample_ship_scenario(self.np_random, duration_s=self.episode_s)
        else:
            scenario = self.default_scenario
        self.scenario = scenario
        self.duration_s = scenario.duration_s
        self.sensor_noise = np.radians(scenario.sensor_noise_deg)
        self.operator = scenario.operator()
        cfg = self.config
        self._luff_range = np.radians([cfg.luff_min_deg, cfg.luff_max_deg])
        return self.scene.reset(scenario.motion(cfg.gravity), np.radians(scenario.luff0_deg),
                                np.radians(scenario.slew0_deg), cable_length=scenario.cable_length,
                                sway_in=np.radians(scenario.sway_in0_deg), sway_out=np.radians(scenario.sway_out0_deg),
                                payload_mass=scenario.payload_mass)

    def operator_target(self, command) -> np.ndarray:
        """The operator's inertial boom-tip target (eqs. 3.22-3.23)."""
        cfg = self.config
        return boom_tip_target_stationary(command.position[0], command.position[1], np.array(cfg.boom_base),
                                          cfg.boom_length)

    def _tracking_error(self, state, command) -> float:
        return float(np.linalg.norm(state.suspension_point[:2] - self.operator_target(command)))

    def _fields(self, state, command) -> dict:
        return {"drive_position": state.drive_position, "drive_rate": state.drive_rate,
                "operator_position": command.position, "operator_rate": command.rate,
                "ship_pose": state.platform_pose, "ship_rate": state.platform_rate,
                "ship_accel": state.platform_accel,
                "cable_length": state.cable_length}

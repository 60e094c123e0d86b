"""``crane_rl/ShipCrane-v0`` and ``crane_rl/ShipCraneResonance-v0``: the T-ACS ship crane at sea."""

from __future__ import annotations

import numpy as np

from crane_rl.envs.base import CraneEnv
from crane_rl.physics.kinematics import boom_tip_target_stationary
from crane_rl.physics.scenes.ship_crane import ShipCraneConfig, ShipCraneScene
from crane_rl.tasks.scenarios import ShipScenario, sample_ship_scenario

#: The thesis's chapter 4 worst case as a pinned scenario (ShipCraneResonance-v0).
RESONANCE_SCENARIO = ShipScenario(
    scenario_id="thesis-worst-case",
    duration_s=300.0,
    sea="worst_case",
    cable_length=27.1,
    payload_mass=20000.0,
    luff0_deg=45.0,
    slew0_deg=0.0,
)


class ShipCraneEnv(CraneEnv):
    """Ship-mounted boom crane driven by sea-state ship motion. Drives: (luff, slew).

    ``randomize=True`` samples a scenario from the training distribution at every reset (see
    ``crane_rl.tasks.scenarios.sample_ship_scenario``); ``randomize=False`` replays ``scenario``.
    ``reset(options={"scenario": {...}})`` pins one scenario either way.
    """

    obs_fields = (
        ("sway", 2),
        ("sway_rate", 2),
        ("drive_position", 2),
        ("drive_rate", 2),
        ("operator_position", 2),
        ("operator_rate", 2),
        ("ship_pose", 6),
        ("ship_rate", 6),
        ("ship_accel", 6),
        ("cable_length", 1),
    )
    config_cls, scene_cls, scenario_cls = ShipCraneConfig, ShipCraneScene, ShipScenario
    default_scenario = RESONANCE_SCENARIO
    defaults = {"control_hz": 20.0, "history_s": 5.0, "episode_s": 120.0}

    def _sample_scenario(self) -> ShipScenario:
        return sample_ship_scenario(self.np_random, duration_s=self.episode_s)

    def _start(self, scenario: ShipScenario):
        self.operator = scenario.operator()
        return self.scene.reset(
            scenario.motion(self.config.gravity),
            np.radians(scenario.luff0_deg),
            np.radians(scenario.slew0_deg),
            cable_length=scenario.cable_length,
            sway_in=np.radians(scenario.sway_in0_deg),
            sway_out=np.radians(scenario.sway_out0_deg),
            payload_mass=scenario.payload_mass,
        )

    def operator_target(self, command) -> np.ndarray:
        """The operator's inertial boom-tip target (eqs. 3.22-3.23)."""
        cfg = self.config
        return boom_tip_target_stationary(
            command.position[0], command.position[1], np.array(cfg.boom_base), cfg.boom_length
        )

    def _fields(self, state, command) -> dict:
        return {
            "drive_position": state.drive_position,
            "drive_rate": state.drive_rate,
            "operator_position": command.position,
            "operator_rate": command.rate,
            "ship_pose": state.platform_pose,
            "ship_rate": state.platform_rate,
            "ship_accel": state.platform_accel,
            "cable_length": state.cable_length,
        }

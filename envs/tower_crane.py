"""``crane_rl/TowerCrane-v0``: the thesis's scale-model tower crane (seed 5.3-5.4)."""

from __future__ import annotations

import numpy as np

from crane_rl.envs.base import CraneEnv
from crane_rl.physics.kinematics import polar_target
from crane_rl.physics.scenes.tower_crane import TowerCraneConfig, TowerCraneScene
from crane_rl.tasks.scenarios import TowerScenario, sample_tower_scenario

#: Thesis Fig. 5.11: in- and out-of-plane initial disturbances, no manoeuvre.
INITIAL_SWING_SCENARIO = TowerScenario(
    scenario_id="thesis-initial-swing", duration_s=20.0, task="hold", sway_in0_deg=10.0, sway_out0_deg=10.0
)


class TowerCraneEnv(CraneEnv):
    """Tower crane: jib rotation and trolley. Drives: (jib angle, trolley radius).

    Randomised manoeuvres (trapezoidal jib rotations and trolley travel), initial swings, wind
    gusts and sensor noise; ``reset(options={"scenario": {...}})`` pins a scenario.
    """

    obs_fields = (
        ("sway", 2),
        ("sway_rate", 2),
        ("drive_position", 2),
        ("drive_rate", 2),
        ("operator_position", 2),
        ("operator_rate", 2),
        ("cable_length", 1),
    )
    config_cls, scene_cls, scenario_cls = TowerCraneConfig, TowerCraneScene, TowerScenario
    default_scenario = INITIAL_SWING_SCENARIO
    defaults = {"control_hz": 20.0, "history_s": 1.5, "episode_s": 20.0, "reward": {"tracking_ref": 0.05}}

    def _sample_scenario(self) -> TowerScenario:
        cfg = self.config
        return sample_tower_scenario(
            self.np_random,
            duration_s=self.episode_s,
            trolley_range=(max(0.4, cfg.trolley_min), min(1.016, cfg.trolley_max)),
        )

    def _start(self, scenario: TowerScenario):
        cfg = self.config
        self.operator = scenario.operator(
            np.radians(cfg.slew_rate_max_deg),
            np.radians(cfg.slew_accel_max_deg),
            cfg.trolley_rate_max,
            cfg.trolley_accel_max,
        )
        return self.scene.reset(
            np.radians(scenario.jib0_deg),
            scenario.trolley0,
            cable_length=scenario.cable_length,
            sway_in=np.radians(scenario.sway_in0_deg),
            sway_out=np.radians(scenario.sway_out0_deg),
            payload_mass=scenario.payload_mass,
        )

    def _before_step(self) -> None:
        self.scene.external_force = self.scenario.gust(self.t)

    def operator_target(self, command) -> np.ndarray:
        """The operator's inertial trolley target (eqs. 3.26-3.27)."""
        return polar_target(command.position[1], command.position[0])

    def _fields(self, state, command) -> dict:
        return {
            "drive_position": state.drive_position,
            "drive_rate": state.drive_rate,
            "operator_position": command.position,
            "operator_rate": command.rate,
            "cable_length": state.cable_length,
        }

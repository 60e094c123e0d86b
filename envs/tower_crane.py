"""``crane_rl/TowerCrane-v0``/``-v1``: the thesis's scale-model tower crane (env card: TowerCraneEnv)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from crane_rl.envs.base import CraneEnv, RewardWeights, keyword_arguments
from crane_rl.envs.cranes import TOWER_CRANE
from crane_rl.physics.kinematics import polar_target
from crane_rl.tasks.scenarios import TowerScenario

#: Thesis Fig. 5.11: in- and out-of-plane initial disturbances, no manoeuvre.
INITIAL_SWING_SCENARIO = TowerScenario(
    scenario_id="thesis-initial-swing", duration_s=20.0, task="hold", sway_in0_deg=10.0, sway_out0_deg=10.0
)


#: Tower rewards: the tracking error is scaled by 5 cm (the scale model's trolley travels 0.8 m).
TOWER_REWARD = RewardWeights(tracking_ref=0.05)


class TowerCraneEnv(CraneEnv):
    """``crane_rl/TowerCrane-v0``/``-v1``: the thesis's scale-model tower crane.

    ## Description
    The scale-model tower crane of the thesis (sections 5.3-5.4): a jib that rotates (45 deg/s,
    90 deg/s^2) with a trolley on it (0.2-1.05 m from the slew axis, 0.5 m/s, 2 m/s^2), a 1 m cable
    (0.498 Hz) and a 1.45 kg payload, damping factor 0.01 1/s (the relative damping of the thesis's
    Fig. 3.1). The policy corrects the operator's jib and trolley commands against the swing the
    manoeuvres, initial disturbances and wind gusts cause.

    ## Action Space
    ``Box(-1, 1, (2,), float32)``; a wrong shape or NaN: ``ValueError``. ``action_mode="rate"``
    (default): a (jib rate, trolley rate) correction added to the operator's command, scaled by
    the drive rate limits (``env.unwrapped.crane.drive_limits.rate_max``); zero is the
    uncontrolled, operator-only crane. ``action_mode="target_offset"``: an offset of the trolley's
    inertial target, (radial, tangential) to the jib's current heading, times
    ``env.unwrapped.crane.max_offset_m`` (0.1 m, a tenth of the cable), tracked with DPF's tracking
    half (``DPFLaw.track``, eqs. 3.26-3.27) without the action's own rate; zero follows the
    operator's target. ``action_mode="target_offset_ff"``: the same offset with its rate fed forward
    too (the backward difference of successive actions), as DPF tracks its own offset.

    ## Observation Space
    As for the ship crane (``ShipCraneEnv``) without ``ship_pose``/``ship_rate``/``ship_accel``:
    ``sway``, ``sway_rate``, ``drive_position``/``drive_rate`` (jib angle in rad, trolley radius in
    m), ``operator_position``/``operator_rate``, ``cable_length`` (times ``1 + cable_length_error``),
    then the sway-history window
    (``history_s`` seconds, oldest first). 73 values at the defaults.

    ## Rewards
    ``-dt * (sway_cost + tracking_cost + effort_cost)`` per step (``crane_rl.envs.base``), with
    ``e_ref`` = 0.05 m (:data:`TOWER_REWARD`): the tracking error is the trolley's distance from the
    operator's inertial target (eqs. 3.26-3.27). Each term is in ``info``; v1 adds the terminal
    penalty (Episode End). As for the ship crane, the reward is a shaped per-step cost, not the
    v1 score: that counts RMS sway relative to the operator-only crane's and DPF's, and fails an
    episode (score at most 0) whose tracking RMS exceeds the operator-only crane's by 0.25 m.

    ## Starting State
    ``randomize=True`` samples a scenario at every reset (``crane_rl.tasks.scenarios.sample_tower_scenario``):
    hold, jib rotation, trolley travel or both with trapezoidal profiles at 60% of the drive limits
    (thesis 5.4), rotations of 30-120 deg either way, trolley start and target in the crane's
    ``trolley_range`` (``env.unwrapped.crane.trolley_range``, within the config's trolley travel),
    cable 0.6-1.2 m, payload 1-2 kg, initial swing +-10 deg, a 0.5-3 N gust for 0.5-2 s in half the
    episodes, sensor noise up to 0.2 deg. ``randomize=False`` replays ``scenario`` (by default the
    thesis's Fig. 5.11 initial swing, :data:`INITIAL_SWING_SCENARIO`); ``reset(options={"scenario":
    {...}})`` pins one (keys of :class:`~crane_rl.tasks.scenarios.TowerScenario`; its realism knobs
    ``latency_steps``, ``drive_lag_s``, ``damping_scale``, ``cable_length_error`` are no-ops by
    default, ``sample_tower_scenario(rng, robust=True)`` draws them). Randomness as for the ship
    crane: v1's sensor noise comes from ``env.unwrapped.noise_rng``, seeded before the scenario.

    ## Episode End
    Terminated on a physics blow-up (``info["diverged"]``) or sway beyond ``sway_limit_deg``
    (``info["sway_limit"]``); truncated at the scenario's duration (``episode_s`` for sampled ones).
    v1 charges a termination ``info["termination_penalty"] = -(duration - t) * 2 (sway_limit /
    sway_ref)^2`` (as for the ship crane).

    ## Arguments
    As for ``ShipCraneEnv`` (an unknown keyword is a ``ValueError`` listing the valid ones);
    ``scene`` takes :class:`~crane_rl.physics.crane_config.TowerCraneConfig` fields (e.g.
    ``TowerCraneConfig.full_scale()``'s), ``reward`` defaults to :data:`TOWER_REWARD` (a mapping
    changes only the fields it names: ``{"w_smooth": 1}`` keeps the 5 cm tracking scale);
    ``benchmark_version`` and ``action_mode`` and the ``info`` keys as there.

    ## Privileged hook
    ``env.unwrapped.privileged_preview(times_s)`` returns the gusts' true accelerations of the
    payload at those times ahead (and zero ship rates): for ``preview-mpc`` only, as for the ship crane.

    ## Version History
    * v0: this benchmark's first release. The suspension-frame physics rewrite of the scene kept
      every trajectory within the golden tolerances (``tests/test_scene_golden.py``), so the id
      stayed v0. Later additions that leave it bit-identical: the realism knobs, ``action_mode``,
      the extra ``info`` keys.
    * v1: the terminal penalty and the separate noise generator (as for the ship crane).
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
    crane = TOWER_CRANE
    default_scenario = INITIAL_SWING_SCENARIO
    default_reward = TOWER_REWARD

    def __init__(
        self,
        *,
        render_mode: str | None = None,
        history_s: float = 1.5,
        reward: RewardWeights | Mapping[str, float] | None = TOWER_REWARD,
        sway_limit_deg: float = 80.0,
        scenario: TowerScenario | Mapping[str, Any] | None = None,
        randomize: bool = True,
        physics_hz: float = 240.0,
        control_hz: float = 20.0,
        scene: Mapping[str, Any] | None = None,
        episode_s: float = 20.0,
        benchmark_version: int = 0,
        action_mode: str = "rate",
        **unknown: Any,
    ):
        super().__init__(**keyword_arguments(locals()))

    def _sample_scenario(self) -> TowerScenario:
        cfg = self.config
        lo, hi = self.crane.trolley_range
        return self.crane.sample_scenario(
            self.np_random,
            duration_s=self.episode_s,
            trolley_range=(max(lo, cfg.trolley_min), min(hi, cfg.trolley_max)),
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

    def _external_force(self) -> np.ndarray:
        return self.scenario.gust(self.t)

    def _future_gust_acceleration(self, t: np.ndarray) -> np.ndarray:
        return np.array([self.scenario.gust(float(ti)) for ti in t]) / self.scenario.payload_mass

    def operator_target(self, command) -> np.ndarray:
        """The operator's inertial trolley target (eqs. 3.26-3.27)."""
        return polar_target(command.position[1], command.position[0])

    @staticmethod
    def measured_heading(fields) -> tuple[Any, Any]:
        """The jib angle, the in-plane axis of eqs. 3.26-3.27, and its rate."""
        return np.asarray(fields["drive_position"])[..., 0], np.asarray(fields["drive_rate"])[..., 0]

    def _fields(self, state, command) -> dict:
        return {
            "drive_position": state.drive_position,
            "drive_rate": state.drive_rate,
            "operator_position": command.position,
            "operator_rate": command.rate,
            "cable_length": state.cable_length,
        }

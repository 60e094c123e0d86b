"""``crane_rl/ShipCrane-v0/-v1`` and ``crane_rl/ShipCraneResonance-v0/-v1``: the T-ACS ship crane at sea (env card: ShipCraneEnv)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from crane_rl.envs.base import CraneEnv, RewardWeights, keyword_arguments
from crane_rl.envs.cranes import SHIP_CRANE
from crane_rl.physics.kinematics import boom_tip_target_stationary
from crane_rl.tasks.scenarios import MRU_SCALE, ShipScenario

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
    """``crane_rl/ShipCrane-v0``/``-v1`` and ``crane_rl/ShipCraneResonance-v0``/``-v1``: the T-ACS ship crane at sea.

    ## Description
    The thesis's ship-mounted boom crane (T-ACS crane at location 2, Table 4.1: boom base 8.281 m
    starboard, 18.136 m forward and 14.636 m above the ship's CG; boom 36.881 m) on a ship that
    moves as a sea state prescribes (heave, roll and pitch from box-hull RAOs). The payload is a
    point mass on an inextensible cable from the boom tip (section 2.1, eqs. 2.2-2.3). The policy
    corrects the operator's luff and slew commands to keep the payload from pendulating.
    ``ShipCraneResonance-v*`` is the thesis's chapter 4 worst case (:data:`RESONANCE_SCENARIO`).

    ## Action Space
    ``Box(-1, 1, (2,), float32)``; a wrong shape or NaN: ``ValueError``. ``action_mode="rate"``
    (default): a (luff, slew) rate correction added to the operator's command, scaled by the drive
    rate limits (``env.unwrapped.crane.drive_limits.rate_max``: 3 deg/s each by default); zero is the
    uncontrolled, operator-only crane. ``action_mode="target_offset"``: an offset of the boom tip's
    inertial target, (along, across) the measured slew heading (ship yaw + slew, as eqs. 3.24-3.25),
    times ``env.unwrapped.crane.max_offset_m`` (2 m, the v1 tracking margin), tracked with DPF's
    tracking half (``DPFLaw.track``: inverse kinematics with the measured ship pose, eqs.
    3.20-3.21, PD), whose feedforward carries the heading's turning but not the action's own change;
    zero holds the operator's inertial target against the ship's motion (not the operator-only
    crane). ``action_mode="target_offset_ff"``: the same offset with its rate fed forward too (the
    backward difference of successive actions), as DPF tracks its own offset: DPF's offset through
    it is DPF (``crane_rl.envs.base``).

    ## Observation Space
    A flat float32 ``Box``; ``env.unwrapped.obs_index`` names each slice: ``sway`` (2, measured
    inertial in-plane / out-of-plane angles, rad, with sensor noise), ``sway_rate`` (2, their
    backward difference), ``drive_position``/``drive_rate`` (2 + 2, luff and slew), ``operator_position``
    /``operator_rate`` (2 + 2, the operator's integrated command and rate), ``ship_pose``/``ship_rate``/
    ``ship_accel`` (6 + 6 + 6: sway, surge, heave in m, roll, pitch, yaw in rad, as a motion reference
    unit gives them: with the scenario's ``mru_noise``/``mru_bias``, if any), ``cable_length`` (1, m,
    times ``1 + cable_length_error``), then ``sway_in_history``/``sway_out_history``: the
    measured angles over the last ``history_s`` seconds, oldest first (long enough for the DPF
    delay, so DPF is a pure function of the observation). 231 values at the defaults.

    ## Rewards
    ``-dt * (sway_cost + tracking_cost + effort_cost)`` per step (``crane_rl.envs.base``), with
    ``e_ref`` = 1 m: the tracking error is the boom tip's distance from the operator's inertial
    target (eqs. 3.22-3.23). Each term is in ``info``; v1 adds ``info["termination_penalty"]`` on
    the terminating step (Episode End). The reward is a shaped per-step cost for training, *not*
    the score: the v1 score (``crane_rl.scoring.metrics_v1``) is the RMS sway relative to the
    operator-only crane's and DPF's on the same scenarios, and an episode whose tracking RMS
    exceeds the operator-only crane's by more than 2 m fails (it scores at most 0), however little
    it sways. The reward's tracking term only leans the same way. Across seas the quadratic sway
    cost is ruled by the roughest (on ship_v1_val the mean return of every reference is set by the
    few seas that reach the sway limit); ``reward={"sway_shape": "log", "sway_ref_deg": 1}`` pays a
    relative sway reduction alike in every sea, as the score does.

    ## Starting State
    ``randomize=True`` (ShipCrane-v0) samples a scenario from the training distribution at every
    reset (``crane_rl.tasks.scenarios.sample_ship_scenario``: sea state 3-6, any wave heading,
    cable 15-35 m, payload 5-30 t, luff 30-60 deg, slew +-45 deg, hold / slewing / luffing task,
    initial swing +-5 deg, sensor noise up to 0.2 deg); ``randomize=False`` (ShipCraneResonance)
    replays ``scenario``. ``reset(options={"scenario": {...}})`` pins one scenario either way (keys
    of :class:`~crane_rl.tasks.scenarios.ShipScenario`). Its realism knobs (no-ops by default, both
    versions): ``mru_noise``/``mru_bias`` (MRU white noise / per-episode bias, multiples of
    ``MRU_SCALE``: 5 cm and 0.02 deg on the pose, 2 cm/s and 0.01 deg/s, 2 cm/s^2 and 0.01 deg/s^2),
    ``latency_steps``, ``drive_lag_s``, ``damping_scale``, ``cable_length_error``
    (``crane_rl.tasks.scenarios``; ``sample_ship_scenario(rng, robust=True)`` draws them too).
    Randomness: the scenario comes from ``np_random``; in v1 all measurement noise (sway sensors,
    MRU) comes from ``env.unwrapped.noise_rng``, seeded at each reset from ``np_random`` *before*
    the scenario is sampled, so ``reset(seed=s)`` gives the same noise whether the scenario is
    sampled or pinned (v0 draws the noise from ``np_random`` after the scenario).

    ## Episode End
    Terminated on a physics blow-up (``info["diverged"]``) or sway beyond ``sway_limit_deg``
    (``info["sway_limit"]``); truncated at the scenario's duration (``episode_s`` for sampled
    scenarios, 300 s for the worst case). In v1 the terminating step's reward also carries
    ``info["termination_penalty"] = -(duration - t) * 2 (sway_limit / sway_ref)^2`` (quadratic cost): the rest of the
    scenario at the sway cost of the limit in both planes, as the metrics charge unsimulated time,
    so dying early never pays (0.0 on every other step, and always in v0).

    ## Arguments
    ``gym.make(id, **kwargs)`` passes every keyword below; an unknown one is a ``ValueError`` that
    lists the valid ones. ``render_mode``: ``"rgb_array"`` (headless TinyRenderer) or ``"human"``
    (PyBullet GUI). ``history_s``: length of the sway-history window (s). ``reward``:
    :class:`~crane_rl.envs.base.RewardWeights` or a mapping of the fields it changes. ``sway_limit_deg``:
    termination threshold. ``scenario``: the scenario replayed when ``randomize`` is False.
    ``physics_hz``/``control_hz``: simulation and control rates (physics a whole multiple of
    control). ``scene``: :class:`~crane_rl.physics.crane_config.ShipCraneConfig` fields (they
    override ``physics_hz``/``control_hz``). ``episode_s``: duration of sampled scenarios.
    ``benchmark_version``: 0 or 1, set by the id (``env.unwrapped.benchmark_version``).
    ``action_mode``: ``"rate"`` (default), ``"target_offset"`` or ``"target_offset_ff"`` (Action Space).

    ``info`` (reset and step have the same keys; reset fills step-only values with zeros, False,
    or NaN for ``rate_command``): v0's keys, plus ``rate_command`` (the drive-rate command the
    controller sent, before latency, lag and limits), ``saturated_rate``/``saturated_accel``/
    ``saturated_travel`` (per drive: which limit clipped; ``drive_saturated`` is their OR) and
    ``termination_penalty``.

    ## Privileged hook
    ``env.unwrapped.privileged_preview(times_s)`` returns the ship's true pose rates at those times
    ahead (and zero gusts): the future, for the privileged preview reference ``preview-mpc`` only
    (``crane_rl.envs.base.CraneEnv.privileged_preview``); an entry that reads it is not an entry.

    ## Version History
    * v0: this benchmark's first release. The suspension-frame physics rewrite of the scene kept
      every trajectory within the golden tolerances (``tests/test_scene_golden.py``), so the id
      stayed v0. Later additions that leave it bit-identical: the realism knobs (no-ops at their
      defaults), ``action_mode``, the extra ``info`` keys.
    * v1: a sway-limit or blow-up termination is charged the rest of the episode
      (``termination_penalty``); measurement noise draws from its own per-episode generator
      (``noise_rng``). Otherwise v0 (``tests/test_envs_v1.py`` pins that the two agree without
      noise and termination).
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
    crane = SHIP_CRANE
    default_scenario = RESONANCE_SCENARIO
    _mru_bias: np.ndarray | None = None  # this episode's MRU bias (rows pose, rate, accel); None: none

    def __init__(
        self,
        *,
        render_mode: str | None = None,
        history_s: float = 5.0,
        reward: RewardWeights | Mapping[str, float] | None = None,
        sway_limit_deg: float = 80.0,
        scenario: ShipScenario | Mapping[str, Any] | None = None,
        randomize: bool = True,
        physics_hz: float = 240.0,
        control_hz: float = 20.0,
        scene: Mapping[str, Any] | None = None,
        episode_s: float = 120.0,
        benchmark_version: int = 0,
        action_mode: str = "rate",
        **unknown: Any,
    ):
        super().__init__(**keyword_arguments(locals()))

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

    def _draw_episode_errors(self) -> None:
        """The MRU's bias for the episode: ``mru_bias`` x ``MRU_SCALE`` x a standard normal per channel."""
        level = self.scenario.mru_bias
        self._mru_bias = level * MRU_SCALE * self.noise_rng.standard_normal(MRU_SCALE.shape) if level > 0 else None

    def _mru(self, state) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Ship pose, rate and acceleration as the MRU gives them: the true ones plus the episode's
        bias and white noise of ``mru_noise`` x ``MRU_SCALE`` (the true ones, untouched, by default)."""
        exact = (state.platform_pose, state.platform_rate, state.platform_accel)
        noise = self.scenario.mru_noise
        if self._mru_bias is None and noise == 0:
            return exact
        measured = np.array(exact)
        if self._mru_bias is not None:
            measured += self._mru_bias
        if noise > 0:
            measured += noise * MRU_SCALE * self.noise_rng.standard_normal(MRU_SCALE.shape)
        return measured[0], measured[1], measured[2]

    def _future_platform_rate(self, t: np.ndarray) -> np.ndarray:
        motion = self.scene.motion
        return motion.velocity(np.minimum(motion.t0 + t, motion.t_end))

    @staticmethod
    def measured_heading(fields) -> tuple[Any, Any]:
        """Measured ship yaw plus slew, the in-plane axis of eqs. 3.24-3.25, and its rate."""
        pose, rate = np.asarray(fields["ship_pose"]), np.asarray(fields["ship_rate"])
        position, drive_rate = np.asarray(fields["drive_position"]), np.asarray(fields["drive_rate"])
        return pose[..., 5] + position[..., 1], rate[..., 5] + drive_rate[..., 1]

    def _fields(self, state, command) -> dict:
        pose, rate, accel = self._mru(state)
        return {
            "drive_position": state.drive_position,
            "drive_rate": state.drive_rate,
            "operator_position": command.position,
            "operator_rate": command.rate,
            "ship_pose": pose,
            "ship_rate": rate,
            "ship_accel": accel,
            "cable_length": state.cable_length,
        }

"""Common machinery of the crane environments (Gymnasium >= 1.0 API; README "Environment cards").

Action: Box [-1, 1]^2, in one of :data:`ACTION_MODES` (the ``action_mode`` keyword):

* ``"rate"``: a rate correction superimposed on the operator's command (the thesis's
  "transparent" superposition): drive rate command = operator rate + action * drive rate limit.
  A zero action is the uncontrolled, operator-only crane.
* ``"target_offset"``: an offset of the suspension point's inertial target, (in-plane / radial
  along the slew heading, out-of-plane / tangential) times the crane's ``max_offset_m``, which the
  crane tracks the way DPF does (``DPFLaw.track``: operator target + offset -> inverse kinematics
  with the measured ship pose, eqs. 3.20-3.21 / 3.26-3.27 -> PD with feedforward -> rate command).
  A zero action holds the operator's inertial target (a motion-compensated crane, not the
  operator-only one). The feedforward carries the offset's turning with the heading only, not the
  action's own change: the P term follows a moving offset with a lag, so DPF's own offset (eqs.
  3.24-3.25) fed through this mode damps far less than DPF (``tests/test_offset_modes.py``).
* ``"target_offset_ff"``: ``target_offset`` with the action's own rate fed forward too, as DPF feeds
  forward its offset's rate: the backward difference of successive actions over one control period
  (none on an episode's first step). DPF's offset through this mode is DPF. The difference also
  passes an action's step-to-step noise to the drives as a rate (a change of a full offset in one
  step asks for ``max_offset_m / dt``; the drive limits clip it). The observation carries the last
  step's action (``previous_offset``, :func:`mode_obs_fields`), on which the command depends.

Observation: a flat float32 vector of what a real crane measures; ``obs_index`` names every
slice (``env.unwrapped.obs_index["sway_in_history"]`` etc.). It ends with a history window of
the measured sway angles, oldest first, long enough to hold the DPF delay, so that DPF is a
pure function of the observation.

Reward (per control step, integrated over time so it does not depend on the control rate):
``r = -dt * (sway_cost + tracking_cost + effort_cost + smooth_cost)`` with
``sway_cost = x = (mu_in^2 + mu_out^2) / sway_ref^2`` (``sway_shape="log"``: ``log(1 + x)``, which pays
a relative sway reduction the same in a calm and in a rough sea, as the v1 score's per-scenario
normalisation does; the quadratic cost lets the roughest seas rule the return), ``tracking_cost = w_track (e / e_ref)^2``
(e = horizontal distance of the suspension point from the operator's inertial target),
``effort_cost = w_effort |a|^2`` and ``smooth_cost = w_smooth |a - a_prev|^2`` (the action's change
since the last step, the first step's from zero; off by default: a training term against a policy
whose output flips sign with the sensor noise, which benchmark v1 counts as chatter). Each term is
in ``info``. The ``reward`` keyword takes a :class:`RewardWeights` or a mapping that overrides only
the fields it names of the crane's own (``default_reward``: the tower scales tracking by 5 cm).

Termination: a physics blow-up (``info["diverged"]``) or sway beyond ``sway_limit_deg``
(``info["sway_limit"]``) terminates; the scenario's duration truncates. From benchmark v1 on, the
terminating step's reward also carries ``info["termination_penalty"]``, the rest of the scenario
charged at the sway cost of the limit in both planes (quadratic: ``-(duration - t) 2 (limit / sway_ref)^2``):
as the v1 metrics count unsimulated time as sway at the limit, dying early never pays.

Bounds and misuse: ``episode_s`` and a pinned scenario's ``duration_s`` are at most
:data:`~crane_rl.tasks.scenarios.MAX_DURATION_S` (3600 s) and ``history_s`` at most
:data:`MAX_HISTORY_S` (60 s); above them a :class:`~crane_rl.util.checks.LimitError` (memory grows
with both). ``step`` before ``reset`` and ``step``/``reset`` after ``close`` raise
:class:`EnvStateError`; an action that is not two finite numbers raises ``ValueError``.

Blow-ups: a diverged episode (``info["diverged"]``, e.g. an absurd gust) may leave Bullet's
multibody in a state that ``resetJointState`` does not clear, so the next ``reset`` rebuilds the
scene from the config: every episode after a blow-up is the one a fresh env would run.

Randomness: scenarios are sampled with ``np_random``. In v0 the sensor noise draws from it too; from
v1 on every measurement error (sway-sensor noise, MRU noise and bias) draws from ``noise_rng``,
seeded at each reset by ``np_random.integers(2**63)`` before the scenario is sampled, so the noise
of an episode is a function of the reset's seed alone: a pinned scenario replays the noise of the
sampled one, whatever the env did before.

Realism knobs of the scenario (``crane_rl.tasks.scenarios``; no-ops at their defaults, in every
version): ``latency_steps`` delays the drive-rate command (an env-side queue), ``drive_lag_s`` and
``damping_scale`` are handed to the scene's drives and damping at reset, ``cable_length_error``
scales the observed cable length; the ship env adds the MRU errors.
"""

from __future__ import annotations

import dataclasses
import inspect
import math
import numbers
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from crane_rl.control.gains import load_dpf_settings
from crane_rl.control.law import DPFLaw, DPFMeasurement
from crane_rl.envs.cranes import CraneSpec
from crane_rl.envs.registration import BENCHMARK_VERSIONS
from crane_rl.physics.drives import SATURATION_KINDS
from crane_rl.physics.scenes.base import SceneState
from crane_rl.tasks.scenarios import MAX_DURATION_S
from crane_rl.util.checks import refuse_unknown_fields, require_at_most, require_range

#: The action modes (module docstring).
ACTION_MODES = ("rate", "target_offset", "target_offset_ff")
#: The modes whose action is an offset of the inertial target, tracked by DPF's tracking half.
OFFSET_MODES = ("target_offset", "target_offset_ff")
#: The reward's cost terms, in the order they are summed (module docstring; each is an ``info`` key).
COST_TERMS = ("sway_cost", "tracking_cost", "effort_cost", "smooth_cost")
#: Longest sway-history window (s) in the observation: its size is history_s * control_hz per plane.
MAX_HISTORY_S = 60.0


class EnvStateError(RuntimeError):
    """``step`` before ``reset``, or ``step``/``reset`` after ``close``."""


#: Observation bounds per field (SI; generous physical limits: angles in rad, lengths in m).
OBS_BOUNDS = {
    "sway": np.pi,
    "sway_rate": 50.0,
    "drive_position": 100.0,
    "drive_rate": 10.0,
    "operator_position": 100.0,
    "operator_rate": 10.0,
    "ship_pose": 100.0,
    "ship_rate": 10.0,
    "ship_accel": 100.0,
    "cable_length": 100.0,
    "previous_offset": 1.0,
}


#: How the sway cost grows with the sway (:class:`RewardWeights` ``sway_shape``; module docstring).
SWAY_SHAPES = ("quadratic", "log")


@dataclasses.dataclass(frozen=True)
class RewardWeights:
    """Reference scales and weights of the reward terms (see the module docstring)."""

    sway_ref_deg: float = 5.0
    tracking_ref: float = 1.0
    w_track: float = 0.1
    w_effort: float = 0.01
    #: weight of the squared change of the action per step (0: off; per step, so it depends on the control rate)
    w_smooth: float = 0.0
    #: "quadratic" (x = (mu_in^2 + mu_out^2) / sway_ref^2) or "log" (log(1 + x): a relative sway reduction
    #: pays the same in every sea, as the score counts it)
    sway_shape: str = "quadratic"

    def __post_init__(self) -> None:
        if self.sway_shape not in SWAY_SHAPES:
            raise ValueError(f"reward sway_shape must be one of {SWAY_SHAPES}, got {self.sway_shape!r}")
        for name in ("sway_ref_deg", "tracking_ref", "w_track", "w_effort", "w_smooth"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise ValueError(f"reward {name} must be a number, got {value!r}")
            positive = name.endswith("_ref") or name == "sway_ref_deg"
            require_range(f"reward {name}", value, 0.0, None, low_inclusive=not positive)


def resolve_reward_weights(reward: RewardWeights | Mapping[str, Any] | None, default: RewardWeights) -> RewardWeights:
    """The env's reward weights: ``None`` is the crane's ``default``; a mapping overrides only the fields it
    names (``{"w_smooth": 1}`` on the tower keeps the tower's 5 cm tracking scale); unknown keys are refused."""
    if reward is None:
        return default
    if isinstance(reward, RewardWeights):
        return reward
    if not isinstance(reward, Mapping):
        raise TypeError(f"reward must be a RewardWeights, a mapping of its fields or None, got {type(reward).__name__}")
    refuse_unknown_fields(RewardWeights, reward, "reward")
    return dataclasses.replace(default, **reward)


def sway_cost(mu_in: Any, mu_out: Any, weights: RewardWeights) -> Any:
    """The reward's sway cost per unit time (module docstring) of sway angles in rad, scalars or arrays
    alike (both backends use it, and the v1 termination penalty charges it at the limit)."""
    x = (np.square(mu_in) + np.square(mu_out)) / math.radians(weights.sway_ref_deg) ** 2
    return np.log1p(x) if weights.sway_shape == "log" else x


def keyword_arguments(frame_locals: Mapping[str, Any]) -> dict[str, Any]:
    """A subclass ``__init__``'s keywords, for the base class: each crane's signature documents its
    own defaults (what ``help()`` and the env card show); the base does the work with them."""
    values = {k: v for k, v in frame_locals.items() if k not in ("self", "__class__", "unknown")}
    return {**values, "unknown": frame_locals.get("unknown", {})}


def mode_obs_fields(obs_fields: tuple[tuple[str, int], ...], action_mode: str) -> tuple[tuple[str, int], ...]:
    """A crane's leading observation fields in ``action_mode``: ``target_offset_ff`` adds the last step's
    action (``previous_offset``, zero before an episode's first step), because that mode's drive command
    depends on it (the action's backward difference is fed forward): without it the same action asks
    for different rates from states the agent cannot tell apart."""
    return obs_fields + ((("previous_offset", 2),) if action_mode == "target_offset_ff" else ())


def observation_layout(
    obs_fields: tuple[tuple[str, int], ...], history_len: int
) -> tuple[dict[str, slice], spaces.Box]:
    """The observation's slices by name (``obs_index``) and its Box (bounds :data:`OBS_BOUNDS`): the
    leading fields, then the in- and out-of-plane sway histories of ``history_len`` samples each."""
    obs_index: dict[str, slice] = {}
    bounds = []
    start = 0
    for name, size in obs_fields + (("sway_in_history", history_len), ("sway_out_history", history_len)):
        obs_index[name] = slice(start, start + size)
        bounds += [OBS_BOUNDS[name.replace("_in_history", "").replace("_out_history", "")]] * size
        start += size
    high = np.array(bounds, dtype=np.float32)
    return obs_index, spaces.Box(-high, high, dtype=np.float32)


def offset_tracker(crane: CraneSpec, config: Any) -> DPFLaw:
    """The offset action modes' tracker: DPF's law with the crane's tracking gains, used only
    for its tracking half (``track``), in the PyBullet and the batched envs alike."""
    gains, tracking = load_dpf_settings(crane.dpf_gains)
    reach = {"strict_reach": False} if crane.on_ship else {}
    return crane.dpf_law(gains, config, tracking, check_stability=False, **reach)


def heading_offset(
    action_m: np.ndarray, heading: Any, heading_rate: Any, lead: float, action_rate_m: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The offset modes: the action's (radial, tangential) offset in m as an inertial xy offset and
    its rate, for one env (``action_m`` (2,)) or a batch ((N, 2), headings (N,)).

    The offset is resolved along the measured heading extrapolated to t + lead, where the tracker
    evaluates its reference. Its rate is its turning with the heading plus, in ``target_offset_ff``,
    the action's own rate ``action_rate_m`` (m/s, radial and tangential) resolved the same way: the
    two terms of DPF's offset rate (``crane_rl.control.law``, the rate of eqs. 3.24-3.25)."""
    a = np.asarray(action_m, dtype=float)
    radial, tangential = a[..., :1], a[..., 1:]
    h = np.asarray(heading + lead * heading_rate, dtype=float)[..., None]
    e_r = np.concatenate([np.cos(h), np.sin(h)], axis=-1)
    e_t = np.concatenate([-e_r[..., 1:], e_r[..., :1]], axis=-1)
    rate = np.asarray(heading_rate, dtype=float)[..., None] * (radial * e_t - tangential * e_r)
    if action_rate_m is not None:
        da = np.asarray(action_rate_m, dtype=float)
        rate = rate + da[..., :1] * e_r + da[..., 1:] * e_t
    return radial * e_r + tangential * e_t, rate


class CraneEnv(gym.Env):
    """Base class; a subclass names its crane (``crane``, a :class:`CraneSpec`) and default scenario,
    gives its keyword arguments and their defaults in its own ``__init__`` signature, and
    implements how a scenario starts the scene (``_start``) and the slew heading of its measured
    fields (``measured_heading``, for the offset action modes).

    ``self.crane`` is the crane's spec with the config this env built (its drive limits are the
    scene's); ``self.config`` is that config.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 10}
    #: names and sizes of the observation's leading (non-history) fields
    obs_fields: tuple[tuple[str, int], ...] = ()
    crane: CraneSpec
    default_scenario: Any
    #: the benchmark contract this env implements (v1 envs set 1; policies such as DPF read it)
    benchmark_version: int = 0
    #: the crane's reward weights: what ``reward=None`` gives and what a ``reward`` mapping overrides
    default_reward: RewardWeights = RewardWeights()

    def __init__(
        self,
        *,
        render_mode: str | None,
        history_s: float,
        reward: RewardWeights | Mapping[str, float] | None,
        sway_limit_deg: float,
        scenario: Any,
        randomize: bool,
        physics_hz: float,
        control_hz: float,
        scene: Mapping[str, Any] | None,
        episode_s: float,
        benchmark_version: int,
        action_mode: str,
        unknown: Mapping[str, Any],
    ):
        if unknown:
            valid = sorted(
                name
                for name, p in inspect.signature(type(self)).parameters.items()
                if p.kind is inspect.Parameter.KEYWORD_ONLY
            )
            raise ValueError(f"unknown {type(self).__name__} option(s) {sorted(unknown)}; valid options are {valid}")
        if benchmark_version not in BENCHMARK_VERSIONS:
            raise ValueError(f"benchmark_version must be one of {list(BENCHMARK_VERSIONS)}, got {benchmark_version!r}")
        if action_mode not in ACTION_MODES:
            raise ValueError(f"action_mode must be one of {list(ACTION_MODES)}, got {action_mode!r}")
        require_range("history_s", history_s, 0.0, None, low_inclusive=False)
        require_at_most("history_s", history_s, MAX_HISTORY_S, "envs.base.MAX_HISTORY_S bounds the observation")
        require_range("episode_s", episode_s, 0.0, None, low_inclusive=False)
        require_at_most("episode_s", episode_s, MAX_DURATION_S, "scenarios.MAX_DURATION_S bounds memory")
        require_range("sway_limit_deg", sway_limit_deg, 0.0, 180.0, low_inclusive=False)
        self.benchmark_version = int(benchmark_version)
        self.action_mode = action_mode
        scene_cfg = dict(scene or {})
        scene_cfg.setdefault("control_hz", control_hz)
        scene_cfg.setdefault("physics_hz", physics_hz)
        self.config = self.crane.config_cls.from_dict(scene_cfg)
        self.crane = self.crane.with_config(self.config)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        self.render_mode = render_mode
        control_hz = self.config.control_hz
        self.metadata = dict(self.metadata, render_fps=int(control_hz))
        self.control_dt = 1.0 / control_hz
        self.history_len = int(np.ceil(history_s / self.control_dt - 1e-9))
        self.reward_weights = resolve_reward_weights(reward, self.default_reward)
        self.sway_limit = np.radians(sway_limit_deg)
        self.randomize = bool(randomize)
        self.episode_s = float(episode_s)
        self.default_scenario = self._as_scenario(scenario or self.default_scenario)
        self.scenario = self.default_scenario
        self.obs_fields = mode_obs_fields(type(self).obs_fields, action_mode)
        self.obs_index, self.observation_space = observation_layout(self.obs_fields, self.history_len)
        high = self.observation_space.high
        self._n_leading = sum(size for _, size in self.obs_fields)
        self._leading_low, self._leading_high = -high[: self._n_leading], high[: self._n_leading]
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self._history = np.zeros((2, self.history_len))
        self._last_obs: np.ndarray | None = None
        self._last_fields: dict[str, Any] = {}
        self._pending: list[np.ndarray] = []  # drive-rate commands on their way (latency_steps)
        self._offset_prev: np.ndarray | None = None  # target_offset_ff: the last step's action (None: new episode)
        self.noise_rng: np.random.Generator | None = None  # set at every reset (_begin_episode)
        self.t = 0.0
        self.tracker = offset_tracker(self.crane, self.config) if action_mode in OFFSET_MODES else None
        self._ready = False  # reset has run since construction (or since the last blow-up's rebuild)
        self._blown = False  # the last step diverged: rebuild the scene at the next reset
        self.scene = self.crane.scene_cls(self.config, gui=self.render_mode == "human")

    def _as_scenario(self, scenario):
        cls = self.crane.scenario_cls
        return scenario if isinstance(scenario, cls) else cls.from_dict(scenario)

    def _begin_episode(self, options: dict) -> SceneState:
        """Seed the episode's measurement noise (v1), pick its scenario (pinned, sampled or the
        default), apply its realism knobs and start the scene."""
        if self.benchmark_version >= 1:
            self.noise_rng = np.random.default_rng(int(self.np_random.integers(2**63)))
        else:
            self.noise_rng = self.np_random
        pinned = options.get("scenario")
        if pinned is not None:
            scenario = self._as_scenario(pinned)
        elif self.randomize:
            scenario = self._sample_scenario()
        else:
            scenario = self.default_scenario
        self.scenario = scenario
        self.duration_s = scenario.duration_s
        self.sensor_noise = np.radians(scenario.sensor_noise_deg)
        self.scene.set_damping(self.config.damping * scenario.damping_scale)
        self.scene.drives.set_lag(scenario.drive_lag_s)
        state = self._start(scenario)
        self._pending = [state.drive_rate.copy() for _ in range(scenario.latency_steps)]
        self._draw_episode_errors()
        return state

    # -- hooks ------------------------------------------------------------------------------
    def _operator_command(self, t: float):
        return self.operator(t)

    def operator_target(self, command) -> np.ndarray:
        """The operator's inertial (x, y) target for the suspension point."""
        raise NotImplementedError

    def _tracking_error(self, state: SceneState, command) -> float:
        """Horizontal distance (m) of the suspension point from the operator's target."""
        dx, dy = state.suspension_point[:2] - self.operator_target(command)
        return math.hypot(dx, dy)

    def _fields(self, state: SceneState, command) -> dict[str, Any]:
        raise NotImplementedError

    def _sample_scenario(self):
        """A scenario from the crane's training distribution."""
        return self.crane.sample_scenario(self.np_random, duration_s=self.episode_s)

    def _start(self, scenario) -> SceneState:
        """Set ``self.operator`` and reset the scene for ``scenario``."""
        raise NotImplementedError

    def _external_force(self) -> np.ndarray | None:
        """Force (N) on the payload during the coming control period (wind gusts); None: none."""
        return None

    def _draw_episode_errors(self) -> None:
        """Draw the episode's constant sensor errors from ``noise_rng`` (the ship's MRU bias)."""

    def _future_platform_rate(self, t: np.ndarray) -> np.ndarray:
        """The platform's true pose rates (len(t), 6) at episode times ``t`` (a land crane: zeros)."""
        return np.zeros((len(t), 6))

    def _future_gust_acceleration(self, t: np.ndarray) -> np.ndarray:
        """The gusts' true accelerations of the payload (len(t), 3) at episode times ``t`` (none: zeros)."""
        return np.zeros((len(t), 3))

    @staticmethod
    def measured_heading(fields: Mapping[str, Any]) -> tuple[Any, Any]:
        """The measured slew heading (rad, from inertial x) and its rate, from the observation's fields:
        one env's (floats) or a batch's (the batch first; the batched backend calls it too)."""
        raise NotImplementedError

    def privileged_preview(self, times_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """PRIVILEGED: what no real crane measures, the future. For the privileged preview reference
        (``preview-mpc``) only; a policy that calls it is not a benchmark entry.

        Returns the platform's true pose rates (len(times_s), 6; the ship's sway ... yaw rates,
        zeros on land) and the gusts' true accelerations of the payload (len(times_s), 3; force over
        payload mass, zeros at sea) at ``times_s`` seconds after the current step (times past the
        scenario's end read its last instant)."""
        if not self._ready:
            raise EnvStateError(f"{type(self).__name__}.privileged_preview() before reset(); call reset() first")
        times = np.asarray(times_s, dtype=float).reshape(-1)
        if not np.all(np.isfinite(times)) or np.any(times < 0):
            raise ValueError(f"preview times must be finite and >= 0 s, got {times.tolist()}")
        t = np.minimum(self.t + times, self.duration_s)
        return self._future_platform_rate(t), self._future_gust_acceleration(t)

    # -- Gymnasium API --------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if self.scene is None:
            raise EnvStateError(f"{type(self).__name__}.reset() after close(); make a new env")
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = sorted(set(options) - {"scenario"})
        if unknown:
            raise ValueError(f"unknown reset option(s) {unknown}; valid options are ['scenario']")
        if self._blown:  # module docstring: a blow-up may poison Bullet's state; start from a new scene
            self.scene.close()
            self.scene = self.crane.scene_cls(self.config, gui=self.render_mode == "human")
            self._blown = False
        self._ready = False
        state = self._begin_episode(options)
        self._ready = True
        self.t = 0.0
        measured = self._measure(state)
        self._history[:] = measured[:, None]
        command = self._operator_command(self.t)
        self._command = command
        self._offset_prev = None
        obs = self._observation(state, command, measured)
        costs = dict.fromkeys(COST_TERMS, 0.0)
        self._last_action = np.zeros(2)
        info = self._info(state, command, np.zeros(2), costs, self._tracking_error(state, command))
        info.update(rate_command=np.full(2, np.nan), diverged=False, sway_limit=False, termination_penalty=0.0)
        return obs, info

    def step(self, action):
        if self.scene is None:
            raise EnvStateError(f"{type(self).__name__}.step() after close(); make a new env")
        if not self._ready:
            raise EnvStateError(f"{type(self).__name__}.step() before reset(); call reset() first")
        try:
            a = np.asarray(action, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"action must be 2 numbers, got {action!r}") from None
        if a.shape != (2,):
            raise ValueError(f"action must have shape (2,), got shape {a.shape}")
        if not (math.isfinite(a[0]) and math.isfinite(a[1])):
            raise ValueError(f"action contains NaN or inf: {a.tolist()}")
        a = np.minimum(np.maximum(a, -1.0), 1.0)
        command = self._command  # the operator's command at self.t, computed by the last reset/step
        force = self._external_force()
        if self.tracker is None:
            rate_command = command.rate + a * self.scene.drives.limits.rate_max
        else:
            rate_command = self._track_offset(a)
        applied = rate_command
        if self._pending:
            self._pending.append(rate_command)
            applied = self._pending.pop(0)
        state = self.scene.step(applied, 0.0, force)
        self.t += self.control_dt
        next_command = self._command = self._operator_command(self.t)
        diverged = bool(state.diverged)
        self._blown |= diverged
        if diverged:
            measured = self._history[:, -1]
        else:
            measured = self._measure(state)
            self._history[:, :-1] = self._history[:, 1:]
            self._history[:, -1] = measured
        w = self.reward_weights
        change, self._last_action = a - self._last_action, a
        if diverged:
            tracking_error = float("nan")
            costs = dict.fromkeys(COST_TERMS, 0.0)
        else:
            tracking_error = self._tracking_error(state, next_command)
            costs = {
                "sway_cost": float(sway_cost(state.sway_in, state.sway_out, w)),
                "tracking_cost": float(w.w_track * (tracking_error / w.tracking_ref) ** 2),
                "effort_cost": float(w.w_effort * a @ a),
                "smooth_cost": float(w.w_smooth * change @ change),
            }
        reward = -self.control_dt * sum(costs.values())
        sway_limit = (not diverged) and max(abs(state.sway_in), abs(state.sway_out)) > self.sway_limit
        terminated = bool(diverged or sway_limit)
        truncated = bool((not terminated) and self.t >= self.duration_s - 1e-9)
        penalty = self._termination_penalty() if terminated and self.benchmark_version >= 1 else 0.0
        if penalty:
            reward += penalty
        obs = self._last_obs.copy() if diverged else self._observation(state, next_command, measured)
        info = self._info(state, next_command, a, costs, tracking_error)
        info.update(
            rate_command=np.array(rate_command, dtype=float),
            diverged=diverged,
            sway_limit=bool(sway_limit),
            termination_penalty=float(penalty),
        )
        return obs, float(reward), terminated, truncated, info

    def _termination_penalty(self) -> float:
        """The rest of the scenario at the sway cost of the limit in both planes (v1; module docstring)."""
        limit_cost = sway_cost(self.sway_limit, self.sway_limit, self.reward_weights)
        return -max(self.duration_s - self.t, 0.0) * float(limit_cost)

    def _track_offset(self, a: np.ndarray) -> np.ndarray:
        """The offset modes: the rate command that tracks operator target + offset (module
        docstring; the offset along the measured heading: :func:`heading_offset`)."""
        f = self._last_fields
        law = self.tracker
        action_rate = None
        if self.action_mode == "target_offset_ff":
            previous = a if self._offset_prev is None else self._offset_prev
            action_rate = (a - previous) * (self.crane.max_offset_m / self.control_dt)
            self._offset_prev = a.copy()
        offset, offset_rate = heading_offset(
            a * self.crane.max_offset_m, *self.measured_heading(f), law.lead, action_rate
        )
        measurement = DPFMeasurement(
            operator_position=f["operator_position"],
            operator_rate=f["operator_rate"],
            drive_position=f["drive_position"],
            drive_rate=f["drive_rate"],
            cable_length=float(f["cable_length"]),
            platform_pose=f.get("ship_pose", np.zeros(6)),
            platform_rate=f.get("ship_rate"),
            platform_accel=f.get("ship_accel"),
        )
        return law.track(measurement, offset, offset_rate).rate_command

    def _measure(self, state: SceneState) -> np.ndarray:
        """Sway angles as the encoders give them: true angles plus the scenario's sensor noise."""
        noise = self.sensor_noise * self.noise_rng.standard_normal(2) if self.sensor_noise > 0 else 0.0
        return np.array([state.sway_in, state.sway_out]) + noise

    def _observation(self, state: SceneState, command, measured: np.ndarray) -> np.ndarray:
        fields = self._fields(state, command)
        fields["cable_length"] = fields["cable_length"] * (1.0 + self.scenario.cable_length_error)
        fields["sway"] = measured
        fields["previous_offset"] = np.zeros(2) if self._offset_prev is None else self._offset_prev
        # Encoders give angles; rates are their backward difference, noise included.
        fields["sway_rate"] = (self._history[:, -1] - self._history[:, -2]) / self.control_dt
        obs = np.empty(self.observation_space.shape, dtype=np.float32)
        for name, _ in self.obs_fields:
            obs[self.obs_index[name]] = fields[name]
        leading = obs[: self._n_leading]  # the history needs no clipping: angles lie within +-pi
        np.minimum(np.maximum(leading, self._leading_low, out=leading), self._leading_high, out=leading)
        obs[self.obs_index["sway_in_history"]] = self._history[0]
        obs[self.obs_index["sway_out_history"]] = self._history[1]
        self._last_obs, self._last_fields = obs, fields
        return obs

    def _info(self, state: SceneState, command, action: np.ndarray, costs: dict, tracking_error: float) -> dict:
        info = {
            "t": self.t,
            "sway_in_deg": float(np.degrees(state.sway_in)),
            "sway_out_deg": float(np.degrees(state.sway_out)),
            "drive_position": state.drive_position.copy(),
            "drive_rate": state.drive_rate.copy(),
            "drive_saturated": state.drive_saturated.copy(),
            **{f"saturated_{kind}": state.drive_saturation[i].copy() for i, kind in enumerate(SATURATION_KINDS)},
            "operator_position": command.position.copy(),
            "operator_rate": command.rate.copy(),
            "tracking_error": float(tracking_error),
            "action": np.asarray(action, dtype=float).copy(),
            "scenario_id": self.scenario.scenario_id,
        }
        info.update(costs)
        return info

    def render(self):
        if self.render_mode == "rgb_array":
            return self.scene.render_rgb()
        return None

    def close(self):
        if self.scene is not None:
            self.scene.close()
            self.scene = None

"""Common machinery of the crane environments (Gymnasium >= 1.0 API; README "Environment cards").

Action: Box [-1, 1]^2, a rate correction superimposed on the operator's command (the thesis's
"transparent" superposition): drive rate command = operator rate + action * drive rate limit.
A zero action is the uncontrolled, operator-only crane.

Observation: a flat float32 vector of what a real crane measures; ``obs_index`` names every
slice (``env.unwrapped.obs_index["sway_in_history"]`` etc.). It ends with a history window of
the measured sway angles, oldest first, long enough to hold the DPF delay, so that DPF is a
pure function of the observation.

Reward (per control step, integrated over time so it does not depend on the control rate):
``r = -dt * (sway_cost + tracking_cost + effort_cost)`` with
``sway_cost = (mu_in^2 + mu_out^2) / sway_ref^2``, ``tracking_cost = w_track (e / e_ref)^2``
(e = horizontal distance of the suspension point from the operator's inertial target) and
``effort_cost = w_effort |a|^2``. Each term is in ``info``.

Termination: a physics blow-up (``info["diverged"]``) or sway beyond ``sway_limit_deg``
(``info["sway_limit"]``) terminates; the scenario's duration truncates.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from crane_rl.envs.cranes import CraneSpec
from crane_rl.physics.scenes.base import SceneState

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
}


@dataclass(frozen=True)
class RewardWeights:
    """Reference scales and weights of the reward terms (see the module docstring)."""

    sway_ref_deg: float = 5.0
    tracking_ref: float = 1.0
    w_track: float = 0.1
    w_effort: float = 0.01


class CraneEnv(gym.Env):
    """Base class; a subclass names its crane (``crane``, a :class:`CraneSpec`) and default scenario,
    gives its keyword arguments and their defaults in its own ``__init__`` signature, and
    implements how a scenario starts the scene (``_start``).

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
        unknown: Mapping[str, Any],
    ):
        if unknown:
            valid = sorted(
                name
                for name, p in inspect.signature(type(self)).parameters.items()
                if p.kind is inspect.Parameter.KEYWORD_ONLY
            )
            raise ValueError(f"unknown {type(self).__name__} option(s) {sorted(unknown)}; valid options are {valid}")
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
        reward = reward or {}
        self.reward_weights = RewardWeights(**reward) if isinstance(reward, Mapping) else reward
        self.sway_limit = np.radians(sway_limit_deg)
        self.randomize = bool(randomize)
        self.episode_s = float(episode_s)
        self.default_scenario = self._as_scenario(scenario or self.default_scenario)
        self.scenario = self.default_scenario
        self.obs_index: dict[str, slice] = {}
        bounds = []
        start = 0
        fields = self.obs_fields + (("sway_in_history", self.history_len), ("sway_out_history", self.history_len))
        for name, size in fields:
            self.obs_index[name] = slice(start, start + size)
            bounds += [OBS_BOUNDS[name.replace("_in_history", "").replace("_out_history", "")]] * size
            start += size
        high = np.array(bounds, dtype=np.float32)
        self.observation_space = spaces.Box(-high, high, dtype=np.float32)
        self._n_leading = sum(size for _, size in self.obs_fields)
        self._leading_low, self._leading_high = -high[: self._n_leading], high[: self._n_leading]
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self._history = np.zeros((2, self.history_len))
        self._last_obs: np.ndarray | None = None
        self.t = 0.0
        self.scene = self.crane.scene_cls(self.config, gui=self.render_mode == "human")

    def _as_scenario(self, scenario):
        cls = self.crane.scenario_cls
        return scenario if isinstance(scenario, cls) else cls.from_dict(scenario)

    def _begin_episode(self, options: dict) -> SceneState:
        """Pick the episode's scenario (pinned, sampled or the default) and start the scene."""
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
        return self._start(scenario)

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

    # -- Gymnasium API --------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = sorted(set(options) - {"scenario"})
        if unknown:
            raise ValueError(f"unknown reset option(s) {unknown}; valid options are ['scenario']")
        state = self._begin_episode(options)
        self.t = 0.0
        measured = self._measure(state)
        self._history[:] = measured[:, None]
        command = self._operator_command(self.t)
        self._command = command
        obs = self._observation(state, command, measured)
        info = self._info(state, command, np.zeros(2), {}, self._tracking_error(state, command))
        return obs, info

    def step(self, action):
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (2,):
            raise ValueError(f"action must have shape (2,), got shape {a.shape}")
        if not (math.isfinite(a[0]) and math.isfinite(a[1])):
            raise ValueError(f"action contains NaN or inf: {a.tolist()}")
        a = np.minimum(np.maximum(a, -1.0), 1.0)
        command = self._command  # the operator's command at self.t, computed by the last reset/step
        force = self._external_force()
        rate_command = command.rate + a * self.scene.drives.limits.rate_max
        state = self.scene.step(rate_command, 0.0, force)
        self.t += self.control_dt
        next_command = self._command = self._operator_command(self.t)
        diverged = bool(state.diverged)
        if diverged:
            measured = self._history[:, -1]
        else:
            measured = self._measure(state)
            self._history[:, :-1] = self._history[:, 1:]
            self._history[:, -1] = measured
        w = self.reward_weights
        sway_ref = math.radians(w.sway_ref_deg)
        if diverged:
            tracking_error = float("nan")
            costs = {"sway_cost": 0.0, "tracking_cost": 0.0, "effort_cost": 0.0}
        else:
            tracking_error = self._tracking_error(state, next_command)
            costs = {
                "sway_cost": float((state.sway_in**2 + state.sway_out**2) / sway_ref**2),
                "tracking_cost": float(w.w_track * (tracking_error / w.tracking_ref) ** 2),
                "effort_cost": float(w.w_effort * a @ a),
            }
        reward = -self.control_dt * sum(costs.values())
        sway_limit = (not diverged) and max(abs(state.sway_in), abs(state.sway_out)) > self.sway_limit
        terminated = bool(diverged or sway_limit)
        truncated = bool((not terminated) and self.t >= self.duration_s - 1e-9)
        obs = self._last_obs.copy() if diverged else self._observation(state, next_command, measured)
        info = self._info(state, next_command, a, costs, tracking_error)
        info.update(diverged=diverged, sway_limit=bool(sway_limit))
        return obs, float(reward), terminated, truncated, info

    def _measure(self, state: SceneState) -> np.ndarray:
        """Sway angles as the encoders give them: true angles plus the scenario's sensor noise."""
        noise = self.sensor_noise * self.np_random.standard_normal(2) if self.sensor_noise > 0 else 0.0
        return np.array([state.sway_in, state.sway_out]) + noise

    def _observation(self, state: SceneState, command, measured: np.ndarray) -> np.ndarray:
        fields = self._fields(state, command)
        fields["sway"] = measured
        # Encoders give angles; rates are their backward difference, noise included.
        fields["sway_rate"] = (self._history[:, -1] - self._history[:, -2]) / self.control_dt
        obs = np.empty(self.observation_space.shape, dtype=np.float32)
        for name, _ in self.obs_fields:
            obs[self.obs_index[name]] = fields[name]
        leading = obs[: self._n_leading]  # the history needs no clipping: angles lie within +-pi
        np.minimum(np.maximum(leading, self._leading_low, out=leading), self._leading_high, out=leading)
        obs[self.obs_index["sway_in_history"]] = self._history[0]
        obs[self.obs_index["sway_out_history"]] = self._history[1]
        self._last_obs = obs
        return obs

    def _info(self, state: SceneState, command, action: np.ndarray, costs: dict, tracking_error: float) -> dict:
        info = {
            "t": self.t,
            "sway_in_deg": float(np.degrees(state.sway_in)),
            "sway_out_deg": float(np.degrees(state.sway_out)),
            "drive_position": state.drive_position.copy(),
            "drive_rate": state.drive_rate.copy(),
            "drive_saturated": state.drive_saturated.copy(),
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

"""A Gymnasium ``VectorEnv`` that steps N crane envs in one process with array arithmetic over the batch.

``gym.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point")`` builds it for every
``crane_rl/`` id (the crane subclasses: ``envs/batched/tower.py``, ``ship.py``). Sub-env ``i``
behaves as the PyBullet env of the same id (``crane_rl.envs.base``'s contract: observation layout
and ``obs_index``, reward, v1 termination penalty, truncation, ``info`` keys as arrays over the
batch with Gymnasium's ``_key`` masks) and draws what the PyBullet env draws: seeded from
``seed + i`` as ``SyncVectorEnv`` seeds its sub-envs, scenario from ``np_random``, v1 measurement
noise from the per-episode ``noise_rng`` (drawn per episode in advance: the same numbers in the
same order), so a batched env and a ``SyncVectorEnv`` of the PyBullet envs meet the same scenarios
and, pinned to the same actions, the same observations (``tests/test_batched.py`` measures how
close). The pendulum is integrated as Bullet integrates it (``pendulum.py``).

Supported: every action mode (the offset modes track with the batched DPF law's tracking half,
``crane_rl.control.batched_law.batched_track``), every realism knob (``latency_steps``, ``drive_lag_s``,
``damping_scale``, ``cable_length_error``, the ship's MRU noise and bias), sensor noise, sampled and
pinned scenarios (``reset(options={"scenario": d})`` pins ``d`` in every sub-env, a list pins one
per sub-env), Gymnasium's next-step autoreset. Not supported (``NotImplementedError``):
``render_mode``, benchmark v0's noise stream (the v0 ids keep their
PyBullet vector envs; only the v1 ids register this one), control rates at which the scene steps
one substep per Bullet call.

Bad input: an action of the wrong shape, or NaN/inf in a sub-env's action, is a ``ValueError``
naming the sub-env; unknown reset options or scenario keys are refused as the PyBullet env refuses
them. A physics blow-up terminates that sub-env only (``info["diverged"]``).
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Mapping
from types import SimpleNamespace
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding

from crane_rl.control.batched_law import FIELDS, SHIP_FIELDS, batched_track
from crane_rl.envs.base import (
    ACTION_MODES,
    OFFSET_MODES,
    CraneEnv,
    heading_offset,
    mode_obs_fields,
    observation_layout,
    offset_tracker,
    resolve_reward_weights,
    sway_cost,
)
from crane_rl.envs.batched.drives import BatchedDrives
from crane_rl.envs.batched.pendulum import BatchedPendulum
from crane_rl.physics.drives import SATURATION_KINDS

#: the keywords of the PyBullet envs that the batched envs take too (their defaults: the crane's env class)
ENV_KEYWORDS = (
    "render_mode",
    "history_s",
    "reward",
    "sway_limit_deg",
    "scenario",
    "randomize",
    "physics_hz",
    "control_hz",
    "scene",
    "episode_s",
    "benchmark_version",
    "action_mode",
)


class BatchedCraneEnv(gym.vector.VectorEnv):
    """Base class: a crane subclass names its PyBullet env class (``env_cls``: obs fields, crane spec,
    defaults, scenario sampling) and implements the crane's kinematics on the batch:
    ``_start_episode`` (one sub-env's per-episode grids), ``_suspension`` (suspension points one
    substep before the period's end and at its end), ``_heading``, ``_platform``, ``_targets``.
    """

    env_cls: type[CraneEnv]
    #: standard normals per measurement: the two sway sensors, then (ship) the 18 MRU channels
    noise_width = 2
    metadata = {"autoreset_mode": gym.vector.AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int, **kwargs: Any):
        unknown = sorted(set(kwargs) - set(ENV_KEYWORDS))
        if unknown:
            raise ValueError(
                f"unknown {type(self).__name__} option(s) {unknown}; valid options are {list(ENV_KEYWORDS)}"
            )
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        signature = inspect.signature(self.env_cls).parameters
        o = {name: kwargs.get(name, signature[name].default) for name in ENV_KEYWORDS}
        if o["render_mode"] is not None:
            raise NotImplementedError("the batched backend does not render; use the PyBullet env (gym.make) to render")
        if o["action_mode"] not in ACTION_MODES:
            raise ValueError(f"action_mode must be one of {list(ACTION_MODES)}, got {o['action_mode']!r}")
        if o["benchmark_version"] < 1:
            raise NotImplementedError("the batched backend implements benchmark v1 (its separate noise stream) only")
        n = self.num_envs = int(num_envs)
        self.benchmark_version = int(o["benchmark_version"])
        self.action_mode = o["action_mode"]
        scene_cfg = dict(o["scene"] or {})
        scene_cfg.setdefault("control_hz", o["control_hz"])
        scene_cfg.setdefault("physics_hz", o["physics_hz"])
        spec = self.env_cls.crane
        self.config = spec.config_cls.from_dict(scene_cfg)
        self.crane = spec.with_config(self.config)
        self.tracker = offset_tracker(self.crane, self.config) if self.action_mode in OFFSET_MODES else None
        self.control_dt = 1.0 / self.config.control_hz
        self.history_len = int(np.ceil(o["history_s"] / self.control_dt - 1e-9))
        self.reward_weights = resolve_reward_weights(o["reward"], self.env_cls.default_reward)
        self.sway_limit = math.radians(o["sway_limit_deg"])
        #: the v1 termination penalty's cost per second: the sway cost of the limit in both planes
        self._limit_cost = float(sway_cost(self.sway_limit, self.sway_limit, self.reward_weights))
        self.randomize = bool(o["randomize"])
        self.episode_s = float(o["episode_s"])
        self.default_scenario = self._as_scenario(o["scenario"] or self.env_cls.default_scenario)
        self.obs_fields = mode_obs_fields(self.env_cls.obs_fields, self.action_mode)
        self.obs_index, self.single_observation_space = observation_layout(self.obs_fields, self.history_len)
        self.single_action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space, n)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, n)
        self._n_leading = sum(size for _, size in self.obs_fields)
        high = self.single_observation_space.high[: self._n_leading]
        self._leading_low, self._leading_high = -high, high
        self.pendulum = BatchedPendulum(self.config, n)
        self.drives = BatchedDrives(self.config.drive_limits(), self.control_dt, n)
        substeps = self.pendulum.substeps
        self._fractions = np.array([(substeps - 1) / substeps, 1.0])
        self.np_randoms: list[np.random.Generator] = [seeding.np_random()[0] for _ in range(n)]
        self.scenarios: list[Any] = [self.default_scenario] * n
        self.t = np.zeros(n)
        self.step_index = np.zeros(n, dtype=int)
        self.duration = np.ones(n)
        self.history = np.zeros((n, 2, self.history_len))
        self.sensor_noise = np.zeros(n)
        self.cable_length_error = np.zeros(n)
        self.latency = np.zeros(n, dtype=int)
        self._queue = np.zeros((n, 1, 2))
        self._noise = np.zeros((n, 1, self.noise_width))  # per measurement: the episode's noise draws
        self._operator = np.zeros((n, 1, 2, 2))  # per step: (position, rate) of the two axes
        self._gust = np.zeros((n, 1, 3))
        self._last_obs = np.zeros((n,) + self.single_observation_space.shape, dtype=np.float32)
        self._autoreset = np.zeros(n, dtype=bool)
        self._last_action = np.zeros((n, 2))  # for the reward's smooth_cost
        self._offset_prev = np.full((n, 2), np.nan)  # target_offset_ff: the last step's action (NaN: none yet)
        self._fields: dict[str, np.ndarray] = {}  # the last observation's fields (set by reset)

    # -- per crane ------------------------------------------------------------------------------
    def _as_scenario(self, scenario):
        cls = self.env_cls.crane.scenario_cls
        return scenario if isinstance(scenario, cls) else cls.from_dict(scenario)

    def _sample_scenario(self, rng: np.random.Generator):
        """A scenario from the crane's training distribution: the PyBullet env's own sampler, run on
        this sub-env's generator and this env's crane and settings."""
        env = SimpleNamespace(crane=self.crane, config=self.config, np_random=rng, episode_s=self.episode_s)
        return self.env_cls._sample_scenario(env)

    def _start_episode(self, i: int, scenario, steps: int, noise_rng: np.random.Generator):
        """Fill sub-env ``i``'s per-episode grids for ``steps`` control steps; return its suspension
        point and velocity, heading, drive start, and the measurement-noise draws per measurement."""
        raise NotImplementedError

    def _suspension(self, k: np.ndarray, positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Suspension points (N, 3) one substep before the end and at the end of the step into grid
        index ``k``, from the drive positions at those times (N, 2, n_drives)."""
        raise NotImplementedError

    def _heading(self, k: np.ndarray) -> np.ndarray:
        """In-plane heading (N,) at grid index ``k``."""
        raise NotImplementedError

    def _platform(self, k: np.ndarray, noise: np.ndarray) -> list[np.ndarray]:
        """The measured ship fields at ``k`` (none for a land crane), with the step's MRU draws."""
        return []

    def _targets(self, operator_position: np.ndarray) -> np.ndarray:
        """The operator's inertial (x, y) targets of the suspension point (N, 2)."""
        raise NotImplementedError

    # -- episodes ------------------------------------------------------------------------------
    def _episode_steps(self, scenario) -> int:
        """Control steps of an episode, and one to spare (the grids hold one more time than this)."""
        return int(math.ceil(scenario.duration_s / self.control_dt - 1e-9)) + 1

    def _grid(self, steps: int) -> np.ndarray:
        """The env's times t_k (s): k additions of the control period, as ``CraneEnv`` accumulates them."""
        return np.concatenate([[0.0], np.cumsum(np.full(steps, self.control_dt))])

    def _reset_one(self, i: int, pinned) -> None:
        rng = self.np_randoms[i]
        noise_rng = np.random.default_rng(int(rng.integers(2**63)))
        if pinned is not None:
            scenario = self._as_scenario(pinned)
        elif self.randomize:
            scenario = self._sample_scenario(rng)
        else:
            scenario = self.default_scenario
        steps = self._episode_steps(scenario)
        tip, tip_velocity, heading, noise = self._start_episode(i, scenario, steps, noise_rng)
        self.scenarios[i] = scenario
        self.duration[i] = scenario.duration_s
        self.sensor_noise[i] = math.radians(scenario.sensor_noise_deg)
        self.cable_length_error[i] = scenario.cable_length_error
        self.latency[i] = scenario.latency_steps
        self._grow("_noise", len(noise))
        self._noise[i] = 0.0
        self._noise[i, : len(noise)] = noise
        self.pendulum.reset(
            i,
            tip,
            tip_velocity,
            scenario.cable_length,
            math.radians(scenario.sway_in0_deg),
            math.radians(scenario.sway_out0_deg),
            scenario.payload_mass,
            heading,
            self.config.damping * scenario.damping_scale,
        )
        self.t[i] = 0.0
        self.step_index[i] = 0
        self._last_action[i] = 0.0
        self._offset_prev[i] = np.nan

    def _grow(self, name: str, length: int) -> None:
        """Lengthen a per-step array (axis 1) so every sub-env's episode fits."""
        array = getattr(self, name)
        if array.shape[1] < length:
            pad = np.zeros((array.shape[0], length - array.shape[1]) + array.shape[2:], dtype=array.dtype)
            setattr(self, name, np.concatenate([array, pad], axis=1))

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict | None = None):
        """Reset every sub-env: sub-env i seeded from ``seed + i`` (or ``seed[i]``), as SyncVectorEnv."""
        options = dict(options or {})
        unknown = sorted(set(options) - {"scenario"})
        if unknown:
            raise ValueError(f"unknown reset option(s) {unknown}; valid options are ['scenario']")
        n = self.num_envs
        seeds = [None if seed is None else seed + i for i in range(n)] if not isinstance(seed, list) else seed
        if len(seeds) != n:
            raise ValueError(f"reset got {len(seeds)} seeds for {n} sub-envs")
        pinned = options.get("scenario")
        if pinned is None or isinstance(pinned, (Mapping, self.env_cls.crane.scenario_cls)):
            pinned = [pinned] * n
        elif len(pinned) != n:
            raise ValueError(f"options['scenario'] must be one scenario or a list of {n}, got a list of {len(pinned)}")
        for i, s in enumerate(seeds):
            if s is not None:
                self.np_randoms[i] = seeding.np_random(s)[0]
        mask = np.ones(n, dtype=bool)
        for i in range(n):
            self._reset_one(i, pinned[i])
        self._autoreset[:] = False
        obs, info = self._reset_observation(mask)
        return obs, info

    def _reset_observation(self, mask: np.ndarray) -> tuple[np.ndarray, dict]:
        """Measure the freshly reset sub-envs in ``mask``: their observation and reset info."""
        idx = np.flatnonzero(mask)
        k = self.step_index
        measured, noise = self._measure(k)
        self.history[idx] = measured[idx, :, None]
        self._grow("_queue", int(self.latency.max()) + 1)
        self._queue[idx] = 0.0  # the drives start at rest: the latency queue holds zero rates
        obs, info = self._observe(k, measured, noise)
        self._last_obs[idx] = obs[idx]
        zeros = np.zeros(self.num_envs)
        info.update(
            sway_cost=zeros.copy(),
            tracking_cost=zeros.copy(),
            effort_cost=zeros.copy(),
            smooth_cost=zeros.copy(),
            action=np.zeros((self.num_envs, 2)),
            rate_command=np.full((self.num_envs, 2), np.nan),
            diverged=np.zeros(self.num_envs, dtype=bool),
            sway_limit=np.zeros(self.num_envs, dtype=bool),
            termination_penalty=zeros.copy(),
            tracking_error=self._tracking_error(k),
        )
        return obs, _with_masks(info, mask)

    def reset_sub_envs(self, mask: np.ndarray) -> tuple[np.ndarray, dict]:
        """Reset the sub-envs in ``mask`` now (next scenario from their own generators), so that a
        same-step autoreset (SB3's ``VecEnv``) can replace their final observation; the rest are
        left as they are. Returns the whole batch's observation and the reset info."""
        mask = np.asarray(mask, dtype=bool)
        for i in np.flatnonzero(mask):
            self._reset_one(int(i), None)
        self._autoreset &= ~mask
        obs, info = self._reset_observation(mask)
        return np.where(mask[:, None], obs, self._last_obs), info

    # -- stepping ------------------------------------------------------------------------------
    def step(self, actions):
        n = self.num_envs
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != (n, 2):
            raise ValueError(f"actions must have shape ({n}, 2), got shape {a.shape}")
        bad = ~np.isfinite(a).all(axis=1) & ~self._autoreset
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise ValueError(f"action of sub-env {i} contains NaN or inf: {a[i].tolist()}")
        a = np.minimum(np.maximum(np.nan_to_num(a), -1.0), 1.0)
        k = np.minimum(self.step_index, self._operator.shape[1] - 2)
        rows = np.arange(n)
        if self.tracker is None:
            rate_command = self._operator[rows, k, 1] + a * self.drives.rate_max
        else:
            rate_command = self._track_offset(a)
        self._queue[:, 1:] = self._queue[:, :-1].copy()
        self._queue[:, 0] = rate_command
        applied = self._queue[rows, self.latency]
        force = self._gust[rows, k]
        positions = self.drives.advance(applied, self._fractions)
        tip_before, tip_end = self._suspension(k + 1, positions)
        with np.errstate(all="ignore"):
            self.pendulum.advance(tip_before, tip_end, force)
        self.t = self.t + self.control_dt
        self.step_index = k + 1
        k1 = k + 1
        measured, noise = self._measure(k1)
        diverged = self._diverged
        measured = np.where(diverged[:, None], self.history[:, :, -1], measured)
        self.history = np.where(diverged[:, None, None], self.history, np.roll(self.history, -1, axis=2))
        self.history[:, :, -1] = np.where(diverged[:, None], self.history[:, :, -1], measured)
        w = self.reward_weights
        mu = self._sway
        tracking_error = np.where(diverged, np.nan, self._tracking_error(k1))
        sway_costs = np.where(diverged, 0.0, sway_cost(mu[:, 0], mu[:, 1], w))
        tracking_cost = np.where(diverged, 0.0, w.w_track * (tracking_error / w.tracking_ref) ** 2)
        effort_cost = np.where(diverged, 0.0, w.w_effort * (a[:, 0] * a[:, 0] + a[:, 1] * a[:, 1]))
        change, self._last_action = a - self._last_action, a.copy()
        smooth_cost = np.where(diverged, 0.0, w.w_smooth * (change[:, 0] * change[:, 0] + change[:, 1] * change[:, 1]))
        reward = -self.control_dt * (sway_costs + tracking_cost + effort_cost + smooth_cost)
        with np.errstate(invalid="ignore"):
            sway_limit = ~diverged & (np.abs(mu).max(axis=1) > self.sway_limit)
        terminated = diverged | sway_limit
        truncated = ~terminated & (self.t >= self.duration - 1e-9)
        penalty = np.where(terminated, -np.maximum(self.duration - self.t, 0.0) * self._limit_cost, 0.0)
        reward = reward + penalty
        last = self._last_obs
        obs, info = self._observe(k1, measured, noise)
        obs[diverged] = last[diverged]
        self._last_obs = obs.copy()
        info.update(
            sway_cost=sway_costs,
            tracking_cost=tracking_cost,
            effort_cost=effort_cost,
            smooth_cost=smooth_cost,
            tracking_error=tracking_error,
            action=a,
            rate_command=rate_command,
            diverged=diverged,
            sway_limit=sway_limit,
            termination_penalty=penalty,
        )
        info = _with_masks(info, np.ones(n, dtype=bool))
        if self._autoreset.any():
            mask = self._autoreset.copy()
            for i in np.flatnonzero(mask):
                self._reset_one(int(i), None)
            reset_obs, reset_info = self._reset_observation(mask)
            obs[mask] = reset_obs[mask]
            reward[mask], terminated[mask], truncated[mask] = 0.0, False, False
            for key, value in reset_info.items():
                if not key.startswith("_"):
                    info[key][mask] = value[mask]
        self._autoreset = terminated | truncated
        return obs, reward, terminated, truncated, info

    def _track_offset(self, a: np.ndarray) -> np.ndarray:
        """The offset modes: ``CraneEnv._track_offset`` on the batch, from the fields of the last
        observation. Sub-envs awaiting their autoreset (their step is discarded; a diverged one has
        no finite measurement) keep the operator's rate."""
        f = self._fields
        if not f:
            raise RuntimeError(f"{type(self).__name__}.step() before reset(); call reset() first")
        live = ~self._autoreset
        rate = f["operator_rate"].copy()
        if not live.any():
            return rate
        law = self.tracker
        action_rate = None
        if self.action_mode == "target_offset_ff":
            previous = np.where(np.isnan(self._offset_prev), a, self._offset_prev)
            action_rate = ((a - previous) * (self.crane.max_offset_m / self.control_dt))[live]
            self._offset_prev = np.where(live[:, None], a, self._offset_prev)
        heading, heading_rate = self.env_cls.measured_heading(f)
        offset, offset_rate = heading_offset(
            a[live] * self.crane.max_offset_m, heading[live], heading_rate[live], law.lead, action_rate
        )
        measurement = {name: f[name][live] for name in FIELDS[:4]}  # cable_length (FIELDS[4]) is (N, 1) here
        measurement["cable_length"] = f["cable_length"][live, 0]
        if "ship_pose" in f:
            for ours, law_name in zip(("ship_pose", "ship_rate", "ship_accel"), SHIP_FIELDS):
                measurement[law_name] = f[ours][live]
        rate[live] = batched_track(law, measurement, offset, offset_rate)
        return rate

    # -- measurement ----------------------------------------------------------------------------
    def _measure(self, k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """True sway angles and cable length at grid index ``k``; returns the measured angles (with
        the sensor noise) and the step's remaining per-measurement noise draws (the ship's MRU)."""
        offset = self.pendulum.offset()
        length = np.sqrt((offset * offset).sum(axis=1))
        heading = self._heading(k)
        c, s = np.cos(heading), np.sin(heading)
        along = offset[:, 0] * c + offset[:, 1] * s
        across = offset[:, 1] * c - offset[:, 0] * s
        with np.errstate(invalid="ignore", divide="ignore"):
            mu_out = np.arcsin(np.clip(across / length, -1.0, 1.0))
        mu_in = np.arctan2(along, -offset[:, 2])
        finite = np.isfinite(length) & np.isfinite(self.pendulum.relative_velocity).all(axis=1)
        self._diverged = ~finite | ~(length <= 1.5 * np.maximum(self.pendulum.length, 1e-6))
        self._sway = np.where(finite[:, None], np.stack([mu_in, mu_out], axis=1), np.nan)
        self._length = length
        draws = self._noise[np.arange(self.num_envs), k]
        measured = self._sway + self.sensor_noise[:, None] * draws[:, :2]
        return measured, draws[:, 2:]

    def _tracking_error(self, k: np.ndarray) -> np.ndarray:
        target = self._targets(self._operator[np.arange(self.num_envs), k, 0])
        d = self.pendulum.tip[:, :2] - target
        return np.hypot(d[:, 0], d[:, 1])

    def _observe(self, k: np.ndarray, measured: np.ndarray, noise: np.ndarray) -> tuple[np.ndarray, dict]:
        rows = np.arange(self.num_envs)
        operator = self._operator[rows, k]
        fields = {
            "sway": measured,
            "sway_rate": (self.history[:, :, -1] - self.history[:, :, -2]) / self.control_dt
            if self.history_len > 1
            else np.zeros_like(measured),
            "drive_position": self.drives.position,
            "drive_rate": self.drives.rate,
            "operator_position": operator[:, 0],
            "operator_rate": operator[:, 1],
            "cable_length": (self._length * (1.0 + self.cable_length_error))[:, None],
            "previous_offset": np.nan_to_num(self._offset_prev, nan=0.0),
        }
        fields.update(zip(("ship_pose", "ship_rate", "ship_accel"), self._platform(k, noise)))
        self._fields = fields  # what the target_offset mode tracks from at the next step
        obs = np.empty((self.num_envs,) + self.single_observation_space.shape, dtype=np.float32)
        for name, _ in self.obs_fields:
            obs[:, self.obs_index[name]] = fields[name]
        leading = obs[:, : self._n_leading]
        np.minimum(np.maximum(leading, self._leading_low, out=leading), self._leading_high, out=leading)
        obs[:, self.obs_index["sway_in_history"]] = self.history[:, 0]
        obs[:, self.obs_index["sway_out_history"]] = self.history[:, 1]
        saturation = self.drives.saturation
        info = {
            "t": self.t.copy(),
            "sway_in_deg": np.degrees(self._sway[:, 0]),
            "sway_out_deg": np.degrees(self._sway[:, 1]),
            "drive_position": self.drives.position.copy(),
            "drive_rate": self.drives.rate.copy(),
            "drive_saturated": self.drives.saturated,
            **{f"saturated_{kind}": saturation[:, j].copy() for j, kind in enumerate(SATURATION_KINDS)},
            "operator_position": operator[:, 0].copy(),
            "operator_rate": operator[:, 1].copy(),
            "scenario_id": np.array([s.scenario_id for s in self.scenarios], dtype=object),
        }
        return obs, info

    def close_extras(self, **kwargs: Any) -> None:
        """Nothing to release: no PyBullet client, no worker processes."""


def _with_masks(info: dict, mask: np.ndarray) -> dict:
    """Gymnasium's vector ``info``: every key an array over the batch, with its ``_key`` mask."""
    return {**info, **{f"_{key}": mask.copy() for key in info}}

"""The model-based reference policies: ``lqr`` (causal LQG), ``mpc`` (causal MPC with a wave
predictor) and ``preview-mpc`` (the privileged preview reference), on the env's observation.

Each reads the named observation slices (``env.unwrapped.obs_index``), hands the measurement to
its controller (``crane_rl.control.lqg`` / ``crane_rl.control.mpc``) and returns the rate
correction relative to the operator, normalised by the drive rate limits and clipped to [-1, 1]
(the env's action convention in ``action_mode="rate"``), like DPF. Unlike DPF they keep state (the
Kalman filter's estimate, the predictor's history): ``predict``'s ``episode_start`` resets it, as
the evaluator, the residual wrappers and the batched training env pass it (without it, a row's
controller carries on: pass ``episode_start`` at every episode's first observation). A batch of
observations keeps one controller per row.

``preview-mpc`` is privileged: it reads the true future ship motion and gusts through the env's
``privileged_preview`` hook (``crane_rl.envs.base``). It is not a submittable entry and not a
proven bound; the leaderboard marks it.

The weights (``configs/model_based.yaml``) were tuned on the val suites under the v1 score
(``crane-rl tune-model-based``); the wave predictor (``configs/wave_predictor.json``) was fitted
on ship motions drawn from the training distribution only (``crane-rl fit-wave-predictor``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from crane_rl.baselines.observation import measurement_fields, measurement_from_observation
from crane_rl.control.batched_lqg import BatchedLQG
from crane_rl.control.law import DPFMeasurement
from crane_rl.control.lqg import LQGController
from crane_rl.control.model_settings import load_model_based_settings
from crane_rl.control.mpc import MPCController

__all__ = ["MODEL_BASED_NAMES", "PRIVILEGED_NAMES", "ModelBasedPolicy", "make_model_based"]

#: The model-based reference policies, by name.
MODEL_BASED_NAMES = ("lqr", "mpc", "preview-mpc")
#: Policies that read what a real crane cannot measure (the future): never ranked as entries.
PRIVILEGED_NAMES = ("preview-mpc",)


class ModelBasedPolicy:
    """A controller with ``reset()`` and ``command(measurement, sway) -> drive rates`` as a policy
    with SB3's ``predict`` on the env's raw observation (module docstring)."""

    def __init__(
        self,
        env,
        build_controller: Callable[[], Any],
        single_env: bool = False,
        build_batch: Callable[[int], BatchedLQG] | None = None,
    ):
        base = env.unwrapped
        crane = base.crane
        if base.action_mode != "rate":
            raise ValueError(
                f"the model-based references command drive rates: they need action_mode='rate', "
                f"not {base.action_mode!r}"
            )
        self.index = base.obs_index
        self.obs_size = int(base.observation_space.shape[-1])
        self.crane_name = crane.name
        self.is_ship = crane.on_ship
        self.rate_max = np.asarray(crane.drive_limits.rate_max, dtype=float)
        self._build = build_controller
        self._single_env = single_env
        self._controllers: list[Any] = []
        self._build_batch = build_batch
        self._batch: BatchedLQG | None = None

    def _measurement(self, obs: np.ndarray) -> tuple[DPFMeasurement, np.ndarray]:
        return measurement_from_observation(obs, self.index, self.is_ship), obs[self.index["sway"]]

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        obs = np.asarray(obs, dtype=np.float64)
        rows = obs[None, :] if obs.ndim == 1 else obs
        if rows.ndim != 2 or rows.shape[1] != self.obs_size:
            raise ValueError(
                f"this policy was built for the {self.crane_name} crane's observation of {self.obs_size} values, "
                f"got shape {obs.shape}"
            )
        if self._single_env and len(rows) > 1:
            raise ValueError("this policy reads its env's privileged preview: it acts on one env, not a batch")
        starts = np.zeros(len(rows), dtype=bool) if episode_start is None else np.asarray(episode_start, dtype=bool)
        starts = np.broadcast_to(starts.reshape(-1), (len(rows),))
        if self._build_batch is not None:
            actions = self._act_batch(rows, starts)
            return (actions[0] if obs.ndim == 1 else actions), state
        while len(self._controllers) < len(rows):
            self._controllers.append(self._build())
        actions = np.empty((len(rows), 2))
        for i, row in enumerate(rows):
            controller = self._controllers[i]
            if starts[i]:
                controller.reset()
            measurement, sway = self._measurement(row)
            rate = controller.command(measurement, sway)
            actions[i] = np.clip((rate - measurement.operator_rate) / self.rate_max, -1.0, 1.0)
        actions = actions.astype(np.float32)
        return (actions[0] if obs.ndim == 1 else actions), state

    def _act_batch(self, rows: np.ndarray, starts: np.ndarray) -> np.ndarray:
        """All rows in one pass of the batched controller. A new batch size starts every row afresh (the
        row-by-row path carries its first rows over): batched training and validation keep their size."""
        if self._batch is None or self._batch.n != len(rows):
            self._batch = self._build_batch(len(rows))
        self._batch.reset(starts)
        fields = measurement_fields(rows, self.index, self.is_ship)
        rate = self._batch.command(fields, rows[:, self.index["sway"]])
        return np.clip((rate - fields["operator_rate"]) / self.rate_max, -1.0, 1.0).astype(np.float32)


def make_model_based(name: str, env, batched: bool = False, **overrides: Any) -> ModelBasedPolicy:
    """``lqr``, ``mpc`` or ``preview-mpc`` for ``env`` (module docstring), with the packaged settings
    of its crane; ``overrides`` replace settings fields (``weights``, ``noise``, ``horizon_s``, ...).

    ``batched`` (``lqr`` only): run a batch of observations through one
    :class:`~crane_rl.control.batched_lqg.BatchedLQG` instead of a controller per row, the same
    commands to rounding while the batch keeps its size (a new size starts every row afresh) and many
    times faster (residual training on the batched backend). Off by default: the leaderboard's ``lqr``
    rows were recorded row by row and reproduce that way."""
    if batched and name != "lqr":
        raise ValueError(f"only lqr has a batched controller, not {name!r}")
    if name not in MODEL_BASED_NAMES:
        raise ValueError(
            f"unknown model-based policy {name!r}; the model-based references are {list(MODEL_BASED_NAMES)}"
        )
    base = env.unwrapped
    crane = base.crane
    settings = load_model_based_settings(crane.name, **overrides)
    config, dt = crane.config, base.control_dt
    if name == "lqr":

        def build():
            return LQGController(config, dt, settings.weights, settings.noise, tracking_ref=crane.max_offset_m)

        return ModelBasedPolicy(env, build, build_batch=(lambda n: BatchedLQG(build(), n)) if batched else None)
    if name == "mpc":
        predictor = settings.wave_predictor() if crane.on_ship else None

        def build():
            return MPCController(
                config, dt, settings.weights, settings.noise, settings.mpc, crane.max_offset_m, predictor=predictor
            )

        return ModelBasedPolicy(env, build)

    if not callable(getattr(base, "privileged_preview", None)):
        raise ValueError(f"preview-mpc reads the env's privileged_preview hook, which {type(base).__name__} lacks")

    def build_preview():
        return MPCController(
            config, dt, settings.weights, settings.noise, settings.mpc, crane.max_offset_m, preview=base
        )

    return ModelBasedPolicy(env, build_preview, single_env=True)

"""The built-in reference policies: every policy answers SB3's ``predict`` signature.

``predict(obs, state=None, episode_start=None, deterministic=True) -> (action, state)`` accepts
one raw observation (shape (D,)) or a batch (N, D), so one evaluator serves classical and
learned policies alike (README "Policies").
"""

from __future__ import annotations

import dataclasses
from importlib.resources import files
from pathlib import Path
from typing import Any

import numpy as np

from crane_rl.baselines.model_based import MODEL_BASED_NAMES, PRIVILEGED_NAMES, make_model_based
from crane_rl.baselines.observation import measurement_fields, measurement_from_observation
from crane_rl.control.batched_law import batched_command, batched_offset_components
from crane_rl.control.gains import DPFGains, TrackingGains, load_dpf_entry

#: The built-in reference policies, by name (the one list: evaluation, residual bases and the
#: weights-only format derive theirs from it): DPF's and the model-based ones (``model_based``).
POLICY_NAMES = ("zero", "dpf", "dpf-tuned", "dpf-unfiltered", *MODEL_BASED_NAMES)
#: The references a residual policy may be built on: every causal one (not the privileged preview).
RESIDUAL_BASE_NAMES = tuple(name for name in POLICY_NAMES if name not in PRIVILEGED_NAMES)


class _BatchPolicy:
    """Single observations go to ``_act``, batches (N, D) to ``_act_batch`` (by default ``_act`` row
    by row; the reference policies act on the whole batch in one call)."""

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        obs = np.asarray(obs, dtype=np.float64)
        if obs.ndim == 1:
            return self._act(obs).astype(np.float32), state
        return self._act_batch(obs).astype(np.float32), state

    def _act(self, obs: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _act_batch(self, obs: np.ndarray) -> np.ndarray:
        return np.stack([self._act(o) for o in obs])


class ZeroPolicy(_BatchPolicy):
    """The uncontrolled, operator-only crane: the lower reference (score 0)."""

    def _act(self, obs: np.ndarray) -> np.ndarray:
        return np.zeros(2)

    def _act_batch(self, obs: np.ndarray) -> np.ndarray:
        return np.zeros((len(obs), 2))


class DPFPolicy(_BatchPolicy):
    """Delayed-position feedback (seed ch. 3) as a pure function of the env's observation.

    Reads the named observation slices (``env.unwrapped.obs_index``), runs the DPF law on the
    sway history window and returns the rate correction relative to the operator, normalised by
    the drive rate limits and clipped to [-1, 1] (the env's action convention). In the
    ``target_offset_ff`` action mode it returns its delayed offset instead (eqs. 3.24-3.25, slew
    frame, over ``max_offset_m``), which that mode tracks as DPF tracks it. The crane (its law,
    gain set, config and drive limits) comes from the env's spec, ``env.unwrapped.crane``.

    ``filtered``: read the sway window through the gain set's measurement filter
    (``filter_half_width_s``, ``crane_rl.control.law``). None (default) follows the env's benchmark
    version: filtered on v1, unfiltered on v0, whose archived leaderboard rows were made with the
    unfiltered law and must keep reproducing bit for bit.

    ``offset_in_plain_mode``: act with the offset in the ``target_offset`` mode too, which lags it
    (``tools/probe_offset_modes.py`` measures how much); refused by default.
    """

    def __init__(
        self,
        env,
        gains_name: str | None = None,
        gains_file: str | Path | None = None,
        gains: DPFGains | None = None,
        tracking: TrackingGains | None = None,
        delay_fraction: float | None = None,
        filtered: bool | None = None,
        offset_in_plain_mode: bool = False,
    ):
        base = env.unwrapped
        crane = base.crane
        mode = getattr(base, "action_mode", "rate")
        allowed = ("rate", "target_offset_ff", *(("target_offset",) if offset_in_plain_mode else ()))
        if mode not in allowed:
            raise ValueError(
                f"DPF needs action_mode 'rate' (drive rates) or 'target_offset_ff' (its offset of eqs. "
                f"3.24-3.25, whose rate that mode feeds forward), not {mode!r}: without the feedforward "
                "the tracker lags DPF's moving offset (crane_rl.envs.base)"
            )
        self.offset_action = mode != "rate"
        self.max_offset_m = crane.max_offset_m
        self.index = base.obs_index
        self.rate_max = np.asarray(crane.drive_limits.rate_max, dtype=float)
        self.is_ship = crane.on_ship
        name = gains_name or crane.dpf_gains
        file_gains, file_tracking, file_fraction = load_dpf_entry(name, gains_file)
        self.gains = gains or file_gains
        if not (base.benchmark_version >= 1 if filtered is None else filtered):
            self.gains = dataclasses.replace(self.gains, filter_half_width_s=0.0)
        self.tracking = tracking or file_tracking
        self.delay_fraction = file_fraction if delay_fraction is None else delay_fraction
        self._law_cls = crane.dpf_law
        self._config, self._dt, self._history_len = crane.config, base.control_dt, base.history_len
        self._gravity = crane.config.gravity
        self._laws: dict[float, object] = {}
        self.law = self._law(crane.config.cable_length)

    def _law(self, cable_length: float):
        """The DPF law for this cable (one law when the delays are fixed; cached per 1 cm otherwise)."""
        key = 0.0 if self.delay_fraction is None else round(float(cable_length), 2)
        law = self._laws.get(key)
        if law is None:
            gains = self.gains
            if self.delay_fraction is not None:
                tau = self.delay_fraction * 2.0 * np.pi * np.sqrt(max(key, 1e-3) / self._gravity)
                gains = dataclasses.replace(gains, tau_in=tau, tau_out=tau)
            extra = {"strict_reach": False} if self.is_ship else {}

            def build(gains: DPFGains):
                return self._law_cls(
                    gains,
                    self._config,
                    self.tracking,
                    history_dt=self._dt,
                    check_stability=self.delay_fraction is None,
                    **extra,
                )

            law = build(gains)
            # A delay that grows with the cable (delay_fraction) can outgrow the observation's window
            # together with the filter around the read point: the filter then narrows, one sample at a
            # time, to what the window holds (a long cable swings slowly, so a narrower fit still sees it).
            while law.history_samples > self._history_len and law.gains.filter_half_width_s > 0:
                narrower = max(law.gains.filter_half_width_s - self._dt, 0.0)
                law = build(dataclasses.replace(law.gains, filter_half_width_s=narrower if narrower > 1e-9 else 0.0))
            if law.history_samples > self._history_len:
                raise ValueError(
                    f"the DPF delays need {law.history_samples} history samples but the env's "
                    f"observation holds {self._history_len}; raise the env's history_s"
                )
            self._laws[key] = law
        return law

    def _act(self, obs: np.ndarray) -> np.ndarray:
        if self.offset_action:
            return self._act_batch(obs[None])[0]
        ix = self.index
        measurement = measurement_from_observation(obs, ix, self.is_ship)
        operator_rate = measurement.operator_rate
        history = np.column_stack([obs[ix["sway_in_history"]], obs[ix["sway_out_history"]]])
        rate = self._law(measurement.cable_length).command(measurement, history)
        return np.clip((rate - operator_rate) / self.rate_max, -1.0, 1.0)

    def _act_batch(self, obs: np.ndarray) -> np.ndarray:
        """The whole batch in one call of the batched law (``crane_rl.control.batched_law``), one
        call per distinct law (one, unless the delays follow each row's cable length)."""
        ix = self.index
        fields = measurement_fields(obs, ix, self.is_ship)
        history = np.stack([obs[:, ix["sway_in_history"]], obs[:, ix["sway_out_history"]]], axis=2)
        laws = [self._law(length) for length in fields["cable_length"]]
        out = np.empty((len(obs), 2))
        for law in {id(law): law for law in laws}.values():
            rows = np.array([other is law for other in laws])
            if self.offset_action:
                out[rows] = batched_offset_components(law, history[rows], fields["cable_length"][rows])
            else:
                out[rows] = batched_command(law, {k: v[rows] for k, v in fields.items()}, history[rows])
        if self.offset_action:
            return np.clip(out / self.max_offset_m, -1.0, 1.0)
        return np.clip((out - fields["operator_rate"]) / self.rate_max, -1.0, 1.0)


def make_reference(name: str, env, **kwargs: Any) -> _BatchPolicy:
    """A built-in reference policy by name (one of ``POLICY_NAMES``): ``"zero"``, ``"dpf"`` (the
    thesis's gains for this env), ``"dpf-tuned"`` (gains tuned on the train and val suites,
    ``configs/dpf_tuned.yaml``) -- both with the measurement filter on the v1 envs only -- or
    ``"dpf-unfiltered"`` (the thesis's gains without the filter on every version: the base the
    archived residual models were trained on), or a model-based reference (``"lqr"``, ``"mpc"``,
    the privileged ``"preview-mpc"``: ``crane_rl.baselines.model_based``). These never load files of
    others, so residual bases (training, reloading, weights-only models) are resolved here.
    """
    if name in MODEL_BASED_NAMES:
        return make_model_based(name, env, **kwargs)
    if name == "zero":
        return ZeroPolicy()
    if name == "dpf":
        return DPFPolicy(env, **kwargs)
    if name == "dpf-unfiltered":
        return DPFPolicy(env, filtered=False, **kwargs)
    if name == "dpf-tuned":
        return DPFPolicy(
            env,
            gains_name=env.unwrapped.crane.tuned_gains_for(env.unwrapped.benchmark_version),
            gains_file=files("crane_rl.configs") / "dpf_tuned.yaml",
            **kwargs,
        )
    raise ValueError(f"unknown reference policy {name!r}; the built-in reference policies are {list(POLICY_NAMES)}")


def make_training_base(name: str, env) -> _BatchPolicy:
    """A residual's base as batched training and its validations run it: ``make_reference``'s, except
    that ``lqr`` acts on a batch as one batched controller (``crane_rl.control.batched_lqg``: the same
    commands to rounding; 16x faster on the ship at 64 rows, ``tools/bench_lqg_base.py``). Evaluations
    build the row-by-row reference."""
    return make_reference(name, env, **({"batched": True} if name == "lqr" else {}))

"""``TrainConfig``: every setting of one training run, typed and validated before anything starts.

``crane-rl train`` builds one from its flags (:mod:`crane_rl.baselines.train_cli`), the sweep from
its YAML (``train_args`` keys are these field names), Python code directly::

    from crane_rl.baselines import TrainConfig, train

    run_dir = train(TrainConfig(algo="ppo", env_id="crane_rl/TowerCrane-v0", seed=0, timesteps=10_000))

Invalid values raise ``ValueError`` naming the field (``TrainConfig.n_envs must be ...``). The
hyperparameters themselves (SB3's constructor arguments) are checked when the run starts, since
that needs Stable-Baselines3.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from crane_rl.baselines.action_repeat import check_action_repeat
from crane_rl.baselines.hyperparams import ALGOS
from crane_rl.baselines.policies import RESIDUAL_BASE_NAMES
from crane_rl.baselines.residual import check_filter_s
from crane_rl.baselines.runfiles import default_run_dir
from crane_rl.baselines.training_envs import check_env_id, val_suite
from crane_rl.scoring.versions import benchmark_version

__all__ = ["SELECTIONS", "VEC_ENVS", "TrainConfig", "train_config_fields"]

VEC_ENVS = ("subproc", "dummy", "batched")
#: how the best model is chosen: benchmark v1's IQM score on the val suite, or the validation return
SELECTIONS = ("v1-score", "return")


@dataclass(frozen=True)
class TrainConfig:
    """One training run (or its resumption). Paths may be given as strings."""

    algo: str
    """``ppo`` or ``sac``"""
    env_id: str
    """a registered env id, e.g. ``crane_rl/ShipCrane-v0``"""
    seed: int
    residual: bool = False
    """learn a residual on top of ``residual_base``: ``clip(a_base + residual_scale * a)``"""
    residual_base: str = "dpf"
    """a built-in causal reference policy (``RESIDUAL_BASE_NAMES``)"""
    residual_scale: float = 0.5
    residual_filter_s: float = 0.0
    """time constant (s) of the residual's first-order low-pass (0: none; ``residual.filter_gain``)"""
    action_repeat: int = 1
    """env steps each decision is held for (``action_repeat.ActionRepeat``; the validations hold it too).
    Budgets, frequencies and curves stay in env steps: the agent makes ``ceil(timesteps / action_repeat)``
    decisions, and SB3's own hyperparameters (``learning_starts``, ``train_freq``, ``buffer_size``, ``n_steps``)
    count decisions. v1-score selection only (its validations hold the decisions too)"""
    timesteps: int | None = None
    """total env steps (None: the hyperparameter file's ``n_timesteps``)"""
    n_envs: int | None = None
    """parallel envs (None: the hyperparameter file's ``n_envs``; a resume keeps the run's)"""
    vec_env: str = "subproc"
    """n_envs > 1: one subprocess per env (``subproc``) or all in this process (``dummy``)"""
    stagger_resets: bool = False
    """cut every sub-env's first episode at a uniformly drawn step, so that the sub-envs' episodes do not
    run in lock-step (``batched_vec_env.BatchedVecEnv``; ``vec_env="batched"`` only)"""
    noise_correlation_s: float = 0.0
    """PPO only: correlation time (s) of the exploration noise, an AR(1) process per env instead of SB3's
    white noise (``correlated_noise``; 0: white)"""
    run_dir: Path | None = None
    """None: ``runs/{algo}[-residual]/{env-name}/seed{N}``"""
    resume: bool = False
    """continue from the latest checkpoint in ``run_dir``"""
    hyperparams: Path | None = None
    """rl-zoo3-style YAML (None: the packaged ``configs/hyperparams/{algo}.yaml``)"""
    params: dict[str, Any] = field(default_factory=dict)
    """hyperparameter overrides, merged over the file's entry"""
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    """keyword arguments of ``gym.make``, e.g. ``{"episode_s": 2.0}``"""
    eval_episodes: int | None = None
    """validation episodes per evaluation (0: no evaluation; None: the whole val suite for
    ``v1-score`` selection, 10 for ``return``)"""
    selection: str | None = None
    """model selection (``SELECTIONS``): ``v1-score`` (the IQM v1 score on the env's val suite, on the
    batched backend; the default on v1 ids with a val suite) or ``return`` (v0's, the default elsewhere)"""
    eval_freq: int | None = None
    """evaluate every N env steps (None: n_timesteps / 10)"""
    checkpoint_freq: int | None = None
    """checkpoint every N env steps (None: n_timesteps / 10)"""
    progress: bool = False
    """SB3's progress bar"""
    export_weights: Path | None = None
    """also write the selected model as a weights-only folder here: the best by v1 score
    (``best/``) under v1-score selection, else the final model"""
    verbose: int = 1

    def __post_init__(self) -> None:
        for name in ("run_dir", "hyperparams", "export_weights"):
            value = getattr(self, name)
            if isinstance(value, str):
                object.__setattr__(self, name, Path(value))  # frozen: normalise once, here
            elif value is not None and not isinstance(value, Path):
                _fail(name, "a path (str or Path) or None", value)
        if self.algo not in ALGOS:
            _fail("algo", f"one of {list(ALGOS)}", self.algo)
        if not isinstance(self.env_id, str):
            _fail("env_id", "an env id string", self.env_id)
        try:
            check_env_id(self.env_id)
        except ValueError as exc:
            raise ValueError(f"TrainConfig.env_id: {exc}") from None
        for name in ("residual", "resume", "progress", "stagger_resets"):
            if not isinstance(getattr(self, name), bool):
                _fail(name, "true or false", getattr(self, name))
        _check_int("seed", self.seed, minimum=None)
        for name in ("timesteps", "n_envs", "eval_freq", "checkpoint_freq"):
            _check_int(name, getattr(self, name), minimum=1, optional=True)
        _check_int("eval_episodes", self.eval_episodes, minimum=0, optional=True)
        if self.selection is not None and self.selection not in SELECTIONS:
            _fail("selection", f"one of {list(SELECTIONS)} or None", self.selection)
        if self.selection == "v1-score" and default_selection(self.env_id) != "v1-score":
            _fail("selection", f"'return' on {self.env_id} (no benchmark-v1 val suite to score on)", self.selection)
        _check_int("verbose", self.verbose, minimum=0)
        if self.residual_base not in RESIDUAL_BASE_NAMES:
            _fail(
                "residual_base", f"a built-in causal reference policy {list(RESIDUAL_BASE_NAMES)}", self.residual_base
            )
        scale = self.residual_scale
        if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not math.isfinite(scale) or scale <= 0:
            _fail("residual_scale", "a positive number", scale)
        object.__setattr__(self, "residual_scale", float(scale))
        try:
            object.__setattr__(self, "residual_filter_s", check_filter_s(self.residual_filter_s))
        except ValueError:
            _fail("residual_filter_s", "a number >= 0 (s)", self.residual_filter_s)
        noise_s = self.noise_correlation_s
        if (
            isinstance(noise_s, bool)
            or not isinstance(noise_s, (int, float))
            or not math.isfinite(noise_s)
            or noise_s < 0
        ):
            _fail("noise_correlation_s", "a number >= 0 (s)", noise_s)
        if noise_s > 0 and self.algo != "ppo":
            _fail("noise_correlation_s", f"0 unless algo is 'ppo' (algo is {self.algo!r})", noise_s)
        object.__setattr__(self, "noise_correlation_s", float(noise_s))
        if self.vec_env not in VEC_ENVS:
            _fail("vec_env", f"one of {list(VEC_ENVS)}", self.vec_env)
        try:
            object.__setattr__(self, "action_repeat", check_action_repeat(self.action_repeat))
        except ValueError:
            _fail("action_repeat", "an integer >= 1 (env steps per decision)", self.action_repeat)
        if self.action_repeat > 1:
            self._check_repeat_allowed()
        if self.stagger_resets and self.vec_env != "batched":
            _fail("stagger_resets", f"false unless vec_env is 'batched' (vec_env is {self.vec_env!r})", True)
        for name in ("params", "env_kwargs"):
            value = getattr(self, name)
            if not isinstance(value, dict) or not all(isinstance(k, str) for k in value):
                _fail(name, "a mapping with string keys", value)
            object.__setattr__(self, name, dict(value))  # a copy: the caller's mapping may change later

    def _check_repeat_allowed(self) -> None:
        """What action repeat is not wired for yet (refused rather than silently trained differently)."""
        if self.noise_correlation_s > 0:
            _fail("action_repeat", "1 with correlated exploration noise (noise_correlation_s > 0)", self.action_repeat)
        if self.resolved_selection != "v1-score":
            _fail("action_repeat", "1 unless the selection is 'v1-score' (the held validations)", self.action_repeat)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> TrainConfig:
        """A TrainConfig from a plain mapping of field -> value (unknown fields are refused by name)."""
        unknown = sorted(set(data) - set(train_config_fields()))
        if unknown:
            raise ValueError(f"unknown TrainConfig field(s) {unknown}; valid fields are {train_config_fields()}")
        return cls(**data)

    def to_dict(self) -> dict[str, Any]:
        """Plain data (paths as strings): what config.yaml records and ``from_dict`` reads back."""
        return {k: str(v) if isinstance(v, Path) else v for k, v in dataclasses.asdict(self).items()}

    @property
    def resolved_run_dir(self) -> Path:
        """``run_dir``, or the default folder of this algo, env, residual setting and seed."""
        if self.run_dir is not None:
            return self.run_dir
        return default_run_dir(self.algo, self.env_id, self.seed, self.residual)

    @property
    def resolved_selection(self) -> str:
        """``selection``, or the env's default (:func:`default_selection`)."""
        return self.selection or default_selection(self.env_id)

    @property
    def resolved_eval_episodes(self) -> int | None:
        """``eval_episodes``, or its default: None (every val scenario) for v1-score, 10 for return."""
        if self.eval_episodes is not None:
            return self.eval_episodes
        return None if self.resolved_selection == "v1-score" else 10

    @property
    def residual_spec(self) -> dict | None:
        """``{"base": ..., "scale": ...}`` for a residual run (as config.yaml records it), else None;
        with ``"filter_s"`` when the residual is filtered (unfiltered runs keep the record they had)."""
        if not self.residual:
            return None
        spec = {"base": self.residual_base, "scale": self.residual_scale}
        return {**spec, "filter_s": self.residual_filter_s} if self.residual_filter_s else spec


def default_selection(env_id: str) -> str:
    """``v1-score`` on an env of benchmark v1 with a val suite, else ``return``."""
    return "v1-score" if benchmark_version(env_id) >= 1 and val_suite(env_id) is not None else "return"


def train_config_fields() -> list[str]:
    """The field names of :class:`TrainConfig`, in declaration order."""
    return [f.name for f in dataclasses.fields(TrainConfig)]


def _fail(name: str, expected: str, value) -> None:
    raise ValueError(f"TrainConfig.{name} must be {expected}, got {value!r}")


def _check_int(name: str, value, minimum: int | None, optional: bool = False) -> None:
    if value is None and optional:
        return
    if isinstance(value, bool) or not isinstance(value, int) or (minimum is not None and value < minimum):
        bound = "an integer" if minimum is None else f"an integer >= {minimum}"
        _fail(name, bound + (" or None" if optional else ""), value)

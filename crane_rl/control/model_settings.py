"""Settings of the model-based references (``configs/model_based.yaml``), one block per crane.

Each block holds the LQR/MPC stage-cost weights (:class:`~crane_rl.control.sway_model.SwayWeights`),
the Kalman filter's design noise (:class:`~crane_rl.control.lqg.EstimatorNoise`) and the MPC's
horizon (:class:`MPCSettings`); the ship block names the wave predictor's coefficient file. The
file ships with the package (``crane_rl.configs``), so a checkout and an install read the same one.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from importlib.resources import files
from typing import Any

from crane_rl.control.lqg import EstimatorNoise
from crane_rl.control.sway_model import SwayWeights
from crane_rl.control.wave_predictor import WavePredictor
from crane_rl.util.checks import from_mapping, parse_yaml, require_range

__all__ = ["MPCSettings", "ModelBasedSettings", "load_model_based_settings"]

SETTINGS_FILE = "model_based.yaml"


@dataclass(frozen=True)
class MPCSettings:
    """The MPC's receding horizon: ``horizon_s`` seconds in ``knots`` steps (the suspension point's
    relative velocity is piecewise linear between knots; the first piece is re-planned every control step)."""

    horizon_s: float = 4.0
    knots: int = 20

    def __post_init__(self) -> None:
        require_range("horizon_s", self.horizon_s, 0.0, 120.0, low_inclusive=False)
        require_range("knots", self.knots, 1, 200)


@dataclass(frozen=True)
class ModelBasedSettings:
    """One crane's block of ``configs/model_based.yaml`` (module docstring)."""

    weights: SwayWeights = field(default_factory=SwayWeights)
    noise: EstimatorNoise = field(default_factory=EstimatorNoise)
    mpc: MPCSettings = field(default_factory=MPCSettings)
    wave_predictor_file: str | None = None

    def wave_predictor(self) -> WavePredictor:
        """The packaged wave predictor this block names."""
        if self.wave_predictor_file is None:
            raise ValueError("these model-based settings name no wave predictor (a land crane needs none)")
        return WavePredictor.load(files("crane_rl.configs") / self.wave_predictor_file)


_PARTS = {"weights": SwayWeights, "noise": EstimatorNoise, "mpc": MPCSettings}


def settings_from_mapping(values: dict[str, Any], where: str) -> ModelBasedSettings:
    """A :class:`ModelBasedSettings` from a mapping; unknown keys are errors that name ``where``."""
    unknown = sorted(set(values) - {f.name for f in dataclasses.fields(ModelBasedSettings)})
    if unknown:
        raise ValueError(
            f"unknown key(s) {unknown} in {where}; valid keys are {sorted(_PARTS) + ['wave_predictor_file']}"
        )
    parts = {name: from_mapping(cls, values.get(name) or {}, f"{where}.{name}") for name, cls in _PARTS.items()}
    return ModelBasedSettings(**parts, wave_predictor_file=values.get("wave_predictor_file"))


def load_model_based_settings(crane: str, **overrides: Any) -> ModelBasedSettings:
    """The packaged settings of ``crane`` (``"ship"`` / ``"tower"``); ``overrides`` replace whole fields
    (a ``SwayWeights`` for ``weights``, ...)."""
    text = (files("crane_rl.configs") / SETTINGS_FILE).read_text()
    blocks = parse_yaml(text, SETTINGS_FILE)
    if crane not in blocks:
        raise ValueError(f"{SETTINGS_FILE} has no block for crane {crane!r}; it has {sorted(blocks)}")
    settings = settings_from_mapping(blocks[crane] or {}, f"{SETTINGS_FILE}:{crane}")
    return dataclasses.replace(settings, **overrides) if overrides else settings

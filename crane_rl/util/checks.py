"""Small helpers that turn bad input into errors naming the field and the allowed range."""

from __future__ import annotations

import argparse
import dataclasses
import math
from collections.abc import Mapping
from typing import Any, TypeVar

import numpy as np
import yaml

T = TypeVar("T")


class LimitError(ValueError):
    """A value above a documented maximum (an episode length, a history window): the maxima keep an
    env's memory and time bounded, so an absurd setting fails here instead of at the kernel's OOM killer."""


def require_at_most(name: str, value: float, maximum: float, why: str) -> None:
    """:class:`LimitError` naming ``name``, ``maximum`` and ``why`` if ``value`` is above ``maximum``
    (call :func:`require_range` first for the value's type and lower bound)."""
    if float(value) > maximum:
        raise LimitError(f"{name} must be at most {maximum:g} ({why}), got {value!r}")


def require_range(
    name: str,
    value: float,
    low: float | None = None,
    high: float | None = None,
    low_inclusive: bool = True,
    high_inclusive: bool = True,
) -> None:
    """Raise ValueError naming ``name`` and the allowed interval if ``value`` is outside it or not finite."""
    lo_br, hi_br = ("[" if low_inclusive else "("), ("]" if high_inclusive else ")")
    allowed = f"{lo_br}{'-inf' if low is None else low}, {'inf' if high is None else high}{hi_br}"
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number in {allowed}, got {value!r}") from None
    bad = not math.isfinite(v)
    if low is not None:
        bad |= v < low if low_inclusive else v <= low
    if high is not None:
        bad |= v > high if high_inclusive else v >= high
    if bad:
        raise ValueError(f"{name} must be in {allowed}, got {value!r}")


def refuse_unknown_fields(cls: type, values: Mapping[str, Any], what: str | None = None) -> None:
    """Refuse keys of ``values`` that are not fields of dataclass ``cls``, listing the valid ones."""
    fields = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(values) - fields)
    if unknown:
        raise ValueError(f"unknown {what or cls.__name__} key(s) {unknown}; valid keys are {sorted(fields)}")


def from_mapping(cls: type[T], values: Mapping[str, Any] | None, what: str | None = None) -> T:
    """Build dataclass ``cls`` from a mapping, refusing unknown keys with the list of valid ones."""
    values = dict(values or {})
    refuse_unknown_fields(cls, values, what)
    return cls(**values)


def require_divides(physics_hz: float, control_hz: float) -> int:
    """Physics and control rates must divide: return the number of physics substeps per control step."""
    require_range("physics_hz", physics_hz, 0.0, None, low_inclusive=False)
    require_range("control_hz", control_hz, 0.0, physics_hz, low_inclusive=False)
    ratio = physics_hz / control_hz
    substeps = int(round(ratio))
    if abs(ratio - substeps) > 1e-9 * ratio:
        raise ValueError(
            f"physics_hz ({physics_hz}) must be an integer multiple of control_hz ({control_hz}); "
            f"their ratio is {ratio:.6g}"
        )
    return substeps


def int_at_least(minimum: int):
    """An argparse ``type``: an integer >= ``minimum``, with a message naming the bound."""

    def parse(text: str) -> int:
        value = int(text)
        if value < minimum:
            raise argparse.ArgumentTypeError(f"must be >= {minimum}, got {value}")
        return value

    parse.__name__ = f"int>={minimum}"
    return parse


def require_positive(name: str, value: float, unit: str) -> float:
    """``value`` as a float, or ValueError naming ``name`` unless it is finite and > 0 (``unit`` for the message)."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number > 0 {unit}, got {value!r}") from None
    if not math.isfinite(v) or v <= 0.0:
        raise ValueError(f"{name} must be finite and > 0 {unit}, got {value!r}")
    return v


def require_generator(rng: object) -> None:
    """TypeError unless ``rng`` is a NumPy Generator: all randomness flows from the env's ``np_random``."""
    if not isinstance(rng, np.random.Generator):
        raise TypeError(
            f"rng must be a numpy.random.Generator (e.g. env.np_random or "
            f"np.random.default_rng(seed)), got {type(rng).__name__}"
        )


def parse_yaml(text: str, source: str) -> Any:
    """``yaml.safe_load(text)``; a syntax error becomes a ValueError naming ``source``, line and column
    (what a user editing a config needs, instead of PyYAML's traceback)."""
    try:
        return yaml.safe_load(text)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"{source}:{mark.line + 1}:{mark.column + 1}" if mark is not None else source
        raise ValueError(f"{where}: YAML syntax error: {exc.problem or exc.context}") from None
    except yaml.YAMLError as exc:
        raise ValueError(f"{source}: not valid YAML: {exc}") from None

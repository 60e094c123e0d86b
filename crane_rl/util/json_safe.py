"""The one rule for turning Python and NumPy values into strict JSON.

JSON has no NaN or infinity; Python's ``json`` writes them anyway (as ``NaN``, which other readers
refuse). Every file crane-rl writes goes through :func:`to_json_safe`: non-finite floats become
``null`` (a missing value, which is what they mean in a metric or a statistic), NumPy scalars and
arrays become numbers and lists, paths become strings, and anything else its ``repr`` (for the
informational blocks that echo a configuration).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np


def to_json_safe(value: Any) -> Any:
    """A copy of ``value`` that ``json.dumps(..., allow_nan=False)`` accepts (rules in the module docstring)."""
    if isinstance(value, dict):
        return {str(k): to_json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [to_json_safe(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if value is None or isinstance(value, (bool, int, str)):
        return value
    if isinstance(value, Path):
        return str(value)
    return repr(value)


def json_text(value: Any, indent: int = 2) -> str:
    """Strict JSON text of ``value`` (through :func:`to_json_safe`), with a final newline."""
    return json.dumps(to_json_safe(value), indent=indent, allow_nan=False) + "\n"

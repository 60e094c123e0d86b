"""Which benchmark version an env id or suite belongs to, and the metric module that scores it.

Benchmark v0 (the ``-v0`` ids) is scored by the frozen :mod:`crane_rl.scoring.metrics`; v1 (the
``-v1`` ids) by :mod:`crane_rl.scoring.metrics_v1`. One rule, read off the id, so an evaluation
and the leaderboard can never disagree about it.
"""

from __future__ import annotations

from types import ModuleType

from crane_rl.scoring import metrics as metrics_v0
from crane_rl.scoring import metrics_v1


def benchmark_version(env_id: str) -> int:
    """0 or 1 from an env id's version suffix (``crane_rl/ShipCrane-v1`` -> 1)."""
    return 1 if env_id.endswith("-v1") else 0


def metric_module(env_id: str) -> ModuleType:
    """The metric module that scores episodes of ``env_id``."""
    return metrics_v1 if benchmark_version(env_id) == 1 else metrics_v0

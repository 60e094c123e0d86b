"""crane-rl: cargo-pendulation control benchmark for ship-mounted and tower cranes.

Physics follows the seed thesis (Masoud, "A Control System for the Reduction of Cargo
Pendulation of Ship-Mounted Cranes"), chapters 2-5.

``crane_rl.evaluate_policy(policy, suite=...)`` scores a policy object on a frozen suite
(:mod:`crane_rl.evaluation.in_process`); it is resolved on first use (PEP 562), so that
``import crane_rl`` stays as light as the envs need (no pandas, SB3 or leaderboard code).
"""

import importlib

from crane_rl.envs.registration import ENV_IDS, register_envs
from crane_rl.util.provenance import package_version

__version__ = package_version()
__all__ = ["ENV_IDS", "__version__", "evaluate_policy"]

#: public names resolved lazily, with the module that defines them
_LAZY = {"evaluate_policy": "crane_rl.evaluation.in_process"}


def __getattr__(name: str):
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'crane_rl' has no attribute {name!r}")


register_envs()

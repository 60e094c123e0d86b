"""crane-rl: cargo-pendulation control benchmark for ship-mounted and tower cranes.

Physics follows the seed thesis (Masoud, "A Control System for the Reduction of Cargo
Pendulation of Ship-Mounted Cranes"), chapters 2-5.
"""

from crane_rl.envs.registration import ENV_IDS, register_envs
from crane_rl.util.provenance import package_version

__version__ = package_version()
__all__ = ["ENV_IDS", "__version__"]

register_envs()

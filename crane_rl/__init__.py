"""crane-rl: cargo-pendulation control benchmark for ship-mounted and tower cranes.

Physics follows the seed thesis (Masoud, "A Control System for the Reduction of Cargo
Pendulation of Ship-Mounted Cranes"), chapters 2-5.
"""

__version__ = "0.1.0"

from crane_rl.envs.registration import ENV_IDS, register_envs  # noqa: E402

register_envs()

"""crane-rl: cargo-pendulation control benchmark for ship-mounted and tower cranes.

Physics follows the seed thesis (Masoud, "A Control System for the Reduction of Cargo
Pendulation of Ship-Mounted Cranes"), chapters 2-5.
"""

__version__ = "0.1.0"

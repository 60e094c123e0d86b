"""Physical constants shared by the crane physics, the control law and the reports."""

from __future__ import annotations

#: Gravitational acceleration (m/s^2) of the pendulum, the scenes and the DPF design (thesis
#: chapter 2 uses g = 9.81). The sea-state model (``crane_rl.physics.sea.waves``) keeps its own
#: standard gravity for the wave dispersion relation.
GRAVITY = 9.81

"""Physical constants shared by the crane physics, the control law and the reports."""

from __future__ import annotations

#: Gravitational acceleration (m/s^2) of the pendulum: the scenes, the DPF design (omega_n =
#: sqrt(g / L), eq. 3.10) and the committed results all use this value. The sea-state model
#: (``crane_rl.physics.sea.waves``) keeps its own standard gravity, 9.80665, for the wave
#: dispersion relation.
GRAVITY = 9.81

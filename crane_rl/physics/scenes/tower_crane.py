"""Tower crane: a rotating jib with a trolley, the cable hanging from the trolley (seed 3.4, 5.3).

The default is the thesis's scale model (section 5.3): trolley up to about 1 m (40 in) from the
slew axis, 1 m cable (0.498 Hz), a 1:24 model of a 20 t container. ``TowerCraneConfig.full_scale``
gives a full-size variant. The drives are (jib rotation, trolley radius); the suspension point
is the trolley, eqs. (3.26)-(3.27): ``(r cos(theta), r sin(theta), h)``. PyBullet simulates the
pendulum hanging from it (``scenes.base``); tower, jib and trolley are kinematic.
"""

from __future__ import annotations

import numpy as np

from crane_rl.physics.bullet import pybullet
from crane_rl.physics.crane_config import TowerCraneConfig
from crane_rl.physics.scenes.base import CraneScene, SceneState
from crane_rl.util.checks import require_range


class TowerCraneScene(CraneScene):
    """PyBullet tower crane. Drives: (jib angle in rad, trolley radius in m)."""

    def __init__(self, config: TowerCraneConfig | None = None, gui: bool = False):
        self.config = config or TowerCraneConfig()
        super().__init__(self.config, gui)

    def reset(
        self,
        jib_angle: float = 0.0,
        trolley: float | None = None,
        cable_length: float | None = None,
        sway_in: float = 0.0,
        sway_out: float = 0.0,
        payload_mass: float | None = None,
    ) -> SceneState:
        """Place jib, trolley and payload (inertial sway angles in rad) at rest, t = 0."""
        cfg = self.config
        radius = cfg.trolley_max if trolley is None else float(trolley)
        require_range("trolley", radius, cfg.trolley_min, cfg.trolley_max)
        require_range("jib_angle", jib_angle, -1e3, 1e3)
        length = cfg.cable_length if cable_length is None else float(cable_length)
        self.t = 0.0
        self.drives.reset(np.array([jib_angle, radius]))
        tip, tip_velocity = self._trolley(self.drives.position, self.drives.rate)
        return self._reset_pendulum(tip, tip_velocity, length, sway_in, sway_out, payload_mass)

    def _trolley(self, position: np.ndarray, rate: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Inertial trolley position and velocity for drive (angle, radius) states, eqs. (3.26)-(3.27)."""
        (angle, radius), (angle_rate, radius_rate) = position, rate
        c, s = np.cos(angle), np.sin(angle)
        tip = np.array([radius * c, radius * s, self.config.tower_height])
        velocity = np.array([radius_rate * c - radius * s * angle_rate, radius_rate * s + radius * c * angle_rate, 0.0])
        return tip, velocity

    def _suspension_at_step_end(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        positions, rates = self.drives.advance(self.drive_command, self._end_fractions)
        tip_before, _ = self._trolley(positions[0], rates[0])
        return (tip_before, *self._trolley(self.drives.position, self.drives.rate))

    def _heading(self) -> float:
        return float(self.drives.position[0])

    # -- display -------------------------------------------------------------------------------
    def _create_visuals(self) -> None:
        cfg = self.config
        v = self.client.createVisualShape
        scale = cfg.jib_length
        tower = v(
            pybullet.GEOM_BOX,
            halfExtents=[0.03 * scale, 0.03 * scale, cfg.tower_height / 2],
            visualFramePosition=[0, 0, cfg.tower_height / 2],
            rgbaColor=[0.6, 0.6, 0.6, 1],
        )
        jib = v(
            pybullet.GEOM_BOX,
            halfExtents=[cfg.jib_length / 2, 0.02 * scale, 0.02 * scale],
            visualFramePosition=[cfg.jib_length / 2, 0, 0.03 * scale],
            rgbaColor=[0.9, 0.7, 0.1, 1],
        )
        trolley = v(pybullet.GEOM_BOX, halfExtents=[0.03 * scale] * 3, rgbaColor=[0.3, 0.3, 0.3, 1])
        self._visual_body(tower)
        self._jib, self._trolley_body = self._visual_body(jib), self._visual_body(trolley)

    def _place_visuals(self) -> None:
        orientation = self.client.getQuaternionFromEuler([0.0, 0.0, float(self.drives.position[0])])
        self.client.resetBasePositionAndOrientation(self._jib, [0.0, 0.0, self.config.tower_height], orientation)
        self.client.resetBasePositionAndOrientation(self._trolley_body, self._tip.tolist(), orientation)

    def _camera(self):
        cfg = self.config
        focus = [0.0, 0.0, cfg.tower_height - 0.6 * cfg.cable_length]
        d = 2.2 * cfg.jib_length
        return [d, -d, cfg.tower_height + 0.3 * d], focus, [0.0, 0.0, 1.0]

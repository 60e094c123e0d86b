"""Record reference trajectories of both crane scenes for tests/test_scene_golden.py.

The committed ``scene_golden.npz`` was recorded at commit 33777ae with the original full-chain
PyBullet model (every ship and crane joint a motor-driven link). The test pins the current
scenes to it, so that a change of the physics implementation keeps the trajectories. Re-run this
script only when the physics is meant to change, and say so in the commit.

    python tests/data/make_scene_golden.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from crane_rl.physics.constants import GRAVITY
from crane_rl.physics.scenes.ship_crane import ShipCraneScene
from crane_rl.physics.scenes.tower_crane import TowerCraneScene
from crane_rl.physics.sea.records import worst_case_motion

DURATION_S = 60.0


def ship_commands(t: float) -> tuple[np.ndarray, float]:
    """Luff and slew rate commands (rad/s) and hoist rate (m/s) exercising all drives."""
    rates = np.radians([1.5 * np.sin(0.3 * t), 2.0 * np.cos(0.2 * t)])
    hoist = 0.5 if 20.0 <= t < 30.0 else (-0.4 if 40.0 <= t < 45.0 else 0.0)
    return rates, hoist


def tower_commands(t: float) -> tuple[np.ndarray, float]:
    rates = np.array([np.radians(30.0) * np.sin(0.8 * t), 0.3 * np.cos(0.5 * t)])
    hoist = 0.1 if 10.0 <= t < 13.0 else 0.0
    return rates, hoist


def record(scene, commands, steps: int) -> dict[str, np.ndarray]:
    rows = []
    state = scene.state
    for _ in range(steps + 1):
        rows.append(
            np.concatenate(
                [
                    [
                        state.t,
                        state.sway_in,
                        state.sway_out,
                        state.sway_in_rate,
                        state.sway_out_rate,
                        state.cable_length,
                    ],
                    state.payload_position,
                    state.payload_velocity,
                    state.suspension_point,
                    state.drive_position,
                ]
            )
        )
        rates, hoist = commands(state.t)
        state = scene.step(rates, hoist)
    return np.array(rows)


def main() -> None:
    ship = ShipCraneScene()
    motion = worst_case_motion(np.sqrt(GRAVITY / ship.config.cable_length), duration_s=DURATION_S + 5.0, ramp_s=10.0)
    ship.reset(motion, np.radians(45.0), np.radians(10.0), sway_in=np.radians(5.0), sway_out=np.radians(-2.0))
    ship_rows = record(ship, ship_commands, int(DURATION_S * ship.config.control_hz))
    tower = TowerCraneScene()
    tower.reset(jib_angle=0.2, trolley=0.6, sway_in=np.radians(8.0), sway_out=np.radians(3.0))
    tower_rows = record(tower, tower_commands, int(DURATION_S * tower.config.control_hz))
    columns = np.array(
        [
            "t",
            "sway_in",
            "sway_out",
            "sway_in_rate",
            "sway_out_rate",
            "cable_length",
            "payload_x",
            "payload_y",
            "payload_z",
            "payload_vx",
            "payload_vy",
            "payload_vz",
            "tip_x",
            "tip_y",
            "tip_z",
            "drive_0",
            "drive_1",
        ]
    )
    np.savez_compressed(Path(__file__).with_name("scene_golden.npz"), ship=ship_rows, tower=tower_rows, columns=columns)


if __name__ == "__main__":
    main()

"""The scenes against trajectories recorded with the original full-chain PyBullet model.

``tests/data/scene_golden.npz`` was recorded (``tests/data/make_scene_golden.py``) when every
ship and crane joint was a motor-driven link of one 11-link multibody. The current scenes simulate
only the pendulum, in the frame translating with the suspension point (``crane_rl.physics.scenes.base``).
Both integrate the same equations, so their trajectories must agree; the tolerances are stated
per quantity and time window (the ship's worst case reaches 40 deg of sway, where differences of
integration grow as in any chaotic swing).
"""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from crane_rl.physics.constants import GRAVITY
from crane_rl.physics.scenes.ship_crane import ShipCraneScene
from crane_rl.physics.scenes.tower_crane import TowerCraneScene
from crane_rl.physics.sea.records import worst_case_motion

DATA = Path(__file__).parent / "data"
_spec = importlib.util.spec_from_file_location("make_scene_golden", DATA / "make_scene_golden.py")
recorder = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(recorder)
DURATION_S, record, ship_commands, tower_commands = (
    recorder.DURATION_S,
    recorder.record,
    recorder.ship_commands,
    recorder.tower_commands,
)
GOLDEN = np.load(DATA / "scene_golden.npz")
COLUMNS = list(GOLDEN["columns"])


def _column(rows, name):
    return rows[:, COLUMNS.index(name)]


@pytest.fixture(scope="module")
def ship_rows():
    scene = ShipCraneScene()
    motion = worst_case_motion(np.sqrt(GRAVITY / scene.config.cable_length), duration_s=DURATION_S + 5.0, ramp_s=10.0)
    scene.reset(motion, np.radians(45.0), np.radians(10.0), sway_in=np.radians(5.0), sway_out=np.radians(-2.0))
    rows = record(scene, ship_commands, int(DURATION_S * scene.config.control_hz))
    scene.close()
    return rows


@pytest.fixture(scope="module")
def tower_rows():
    scene = TowerCraneScene()
    scene.reset(jib_angle=0.2, trolley=0.6, sway_in=np.radians(8.0), sway_out=np.radians(3.0))
    rows = record(scene, tower_commands, int(DURATION_S * scene.config.control_hz))
    scene.close()
    return rows


def _max_sway_error_deg(rows, golden, t_max):
    window = _column(golden, "t") <= t_max + 1e-9
    return max(
        np.degrees(np.abs(_column(rows, name) - _column(golden, name))[window].max())
        for name in ("sway_in", "sway_out")
    )


def test_ship_matches_full_chain_model(ship_rows):
    golden = GOLDEN["ship"]
    assert ship_rows.shape == golden.shape
    # The old chain's drive motors lagged their targets by up to 1.5e-4 rad (solver tolerance),
    # which moves the 37 m boom's tip by up to 0.6 mm; the new drives are exact.
    for name in ("drive_0", "drive_1"):
        assert np.abs(_column(ship_rows, name) - _column(golden, name)).max() < 2e-4
    for name in ("tip_x", "tip_y", "tip_z"):
        assert np.abs(_column(ship_rows, name) - _column(golden, name)).max() < 1e-3
    assert np.abs(_column(ship_rows, "cable_length") - _column(golden, "cable_length")).max() < 3e-3
    # Measured: 0.012 deg over the first 30 s, 0.014 deg over 60 s (sway up to 40 deg).
    assert _max_sway_error_deg(ship_rows, golden, 30.0) < 0.02
    assert _max_sway_error_deg(ship_rows, golden, DURATION_S) < 0.03


def test_tower_matches_full_chain_model(tower_rows):
    """The old chain's jib and trolley motors lagged by up to 2e-3 rad / 1.3 mm under this
    violent run (30 deg/s slews, trolley end stops), which put its sway 0.13 deg off the exact
    solution where the new scene is 0.05 deg off (tests/test_physics.py, moving drives); the
    two therefore differ by up to 0.3 deg here."""
    golden = GOLDEN["tower"]
    assert tower_rows.shape == golden.shape
    for name in ("drive_0", "drive_1"):
        assert np.abs(_column(tower_rows, name) - _column(golden, name)).max() < 3e-3
    assert np.abs(_column(tower_rows, "cable_length") - _column(golden, "cable_length")).max() < 1e-3
    # Measured: 0.20 deg over the first 30 s, 0.31 deg over 60 s (sway up to 17 deg).
    assert _max_sway_error_deg(tower_rows, golden, 30.0) < 0.25
    assert _max_sway_error_deg(tower_rows, golden, DURATION_S) < 0.4

"""Analytic rates of the crane kinematics against central differences of the positions."""

import numpy as np

from crane_rl.physics.kinematics import boom_tip_in_ship, boom_tip_in_ship_rate, ship_rotation, ship_rotation_and_rate


def test_ship_rotation_rate_matches_finite_difference():
    rng = np.random.default_rng(0)
    attitude, rate = rng.uniform(-0.5, 0.5, (5, 3)), rng.uniform(-0.2, 0.2, (5, 3))
    rotation, rotation_rate = ship_rotation_and_rate(attitude, rate)
    eps = 1e-6
    for i in range(5):
        assert np.allclose(rotation[i], ship_rotation(*attitude[i]), atol=1e-14)
        numeric = (ship_rotation(*(attitude[i] + eps * rate[i])) - ship_rotation(*(attitude[i] - eps * rate[i]))) / (
            2 * eps
        )
        assert np.allclose(rotation_rate[i], numeric, atol=1e-9)


def test_boom_tip_rate_matches_finite_difference():
    base, length = np.array([8.0, 18.0, 14.6]), 36.9
    luff, slew, luff_rate, slew_rate, eps = 0.7, -0.4, 0.03, -0.05, 1e-6
    numeric = (
        boom_tip_in_ship(luff + eps * luff_rate, slew + eps * slew_rate, base, length)
        - boom_tip_in_ship(luff - eps * luff_rate, slew - eps * slew_rate, base, length)
    ) / (2 * eps)
    assert np.allclose(boom_tip_in_ship_rate(luff, slew, luff_rate, slew_rate, length), numeric, atol=1e-8)

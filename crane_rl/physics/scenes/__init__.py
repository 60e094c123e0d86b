"""PyBullet crane scenes: the ship-mounted boom crane and the tower crane."""

"""Registration of the crane_rl/ environment ids (called by ``import crane_rl``)."""

from __future__ import annotations

import gymnasium as gym

ENV_IDS = ("crane_rl/ShipCrane-v0", "crane_rl/ShipCraneResonance-v0", "crane_rl/TowerCrane-v0")


def register_envs() -> None:
    """Register every id once (idempotent, so re-imports and subprocess workers are safe)."""
    specs = {
        "crane_rl/ShipCrane-v0": ("crane_rl.envs.ship_crane:ShipCraneEnv", {"randomize": True}),
        "crane_rl/ShipCraneResonance-v0": ("crane_rl.envs.ship_crane:ShipCraneEnv", {"randomize": False}),
        "crane_rl/TowerCrane-v0": ("crane_rl.envs.tower_crane:TowerCraneEnv", {"randomize": True}),
    }
    for env_id, (entry_point, kwargs) in specs.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=entry_point, kwargs=kwargs, disable_env_checker=False)

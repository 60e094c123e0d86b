"""Registration of the crane_rl/ environment ids (called by ``import crane_rl``)."""

from __future__ import annotations

import gymnasium as gym

#: The ship crane's ids: the randomised training env first, then the pinned thesis worst case.
SHIP_ENV_IDS = ("crane_rl/ShipCrane-v0", "crane_rl/ShipCraneResonance-v0")
TOWER_ENV_IDS = ("crane_rl/TowerCrane-v0",)
ENV_IDS = SHIP_ENV_IDS + TOWER_ENV_IDS


def register_envs() -> None:
    """Register every id once (idempotent, so re-imports and subprocess workers are safe)."""
    specs = {
        SHIP_ENV_IDS[0]: ("crane_rl.envs.ship_crane:ShipCraneEnv", {"randomize": True}),
        SHIP_ENV_IDS[1]: ("crane_rl.envs.ship_crane:ShipCraneEnv", {"randomize": False}),
        TOWER_ENV_IDS[0]: ("crane_rl.envs.tower_crane:TowerCraneEnv", {"randomize": True}),
    }
    for env_id, (entry_point, kwargs) in specs.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=entry_point, kwargs=kwargs, disable_env_checker=False)

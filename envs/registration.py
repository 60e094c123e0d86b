"""Registration of the crane_rl/ environment ids (called by ``import crane_rl``).

Every crane env exists in each benchmark version (:data:`BENCHMARK_VERSIONS`): the same class,
registered as ``...-v<version>`` with ``benchmark_version=<version>`` (the env cards' Version
History says what each version changes). The ``-v0`` ids stay bit-identical to their first release.
"""

from __future__ import annotations

import gymnasium as gym

#: The benchmark versions of the env contract; version v is the ids ending in ``-v<v>``.
BENCHMARK_VERSIONS = (0, 1)
#: The ship crane's ids per version (index = version): the randomised training env first, then the
#: pinned thesis worst case.
SHIP_ENV_IDS_BY_VERSION = tuple(
    (f"crane_rl/ShipCrane-v{v}", f"crane_rl/ShipCraneResonance-v{v}") for v in BENCHMARK_VERSIONS
)
TOWER_ENV_IDS_BY_VERSION = tuple((f"crane_rl/TowerCrane-v{v}",) for v in BENCHMARK_VERSIONS)
#: Every id of a crane, oldest version first.
SHIP_ENV_IDS = tuple(env_id for ids in SHIP_ENV_IDS_BY_VERSION for env_id in ids)
TOWER_ENV_IDS = tuple(env_id for ids in TOWER_ENV_IDS_BY_VERSION for env_id in ids)
ENV_IDS = SHIP_ENV_IDS + TOWER_ENV_IDS


def register_envs() -> None:
    """Register every id once (idempotent, so re-imports and subprocess workers are safe)."""
    ship_env, tower_env = "crane_rl.envs.ship_crane:ShipCraneEnv", "crane_rl.envs.tower_crane:TowerCraneEnv"
    # From v1 on, gym.make_vec(id, num_envs=N) builds the batched NumPy backend (crane_rl.envs.batched).
    batched = {
        ship_env: "crane_rl.envs.batched.ship:BatchedShipCraneEnv",
        tower_env: "crane_rl.envs.batched.tower:BatchedTowerCraneEnv",
    }
    specs = {}
    for version in BENCHMARK_VERSIONS:
        (ship, resonance), (tower,) = SHIP_ENV_IDS_BY_VERSION[version], TOWER_ENV_IDS_BY_VERSION[version]
        for env_id, entry_point, randomize in (
            (ship, ship_env, True),
            (resonance, ship_env, False),
            (tower, tower_env, True),
        ):
            specs[env_id] = (entry_point, {"randomize": randomize, "benchmark_version": version})
    for env_id, (entry_point, kwargs) in specs.items():
        if env_id not in gym.registry:
            vector = batched[entry_point] if kwargs["benchmark_version"] >= 1 else None
            gym.register(
                id=env_id, entry_point=entry_point, vector_entry_point=vector, kwargs=kwargs, disable_env_checker=False
            )

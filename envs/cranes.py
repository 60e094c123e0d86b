"""One spec per crane: every per-crane fact the envs, policies, evaluator and reports need.

A :class:`CraneSpec` names the crane (``"ship"`` / ``"tower"``), its registered env ids (per
benchmark version), the
classes that build it (config, scene, scenario, DPF law), its DPF gain sets, its evaluation
suites and its training distribution's facts, together with the :class:`CraneConfig` it was
built with (so the drive limits are the ones the scene enforces). ``env.unwrapped.crane`` is the
spec of that env (with the env's config); :func:`crane_spec` and :func:`crane_spec_for_env_id`
look up the default-config specs.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

from crane_rl.control.law import DPFLaw, ShipCraneDPF, TowerCraneDPF
from crane_rl.envs.registration import SHIP_ENV_IDS_BY_VERSION, TOWER_ENV_IDS_BY_VERSION
from crane_rl.physics.crane_config import CraneConfig, ShipCraneConfig, TowerCraneConfig
from crane_rl.physics.drives import DriveLimits
from crane_rl.physics.scenes.base import CraneScene
from crane_rl.physics.scenes.ship_crane import ShipCraneScene
from crane_rl.physics.scenes.tower_crane import TowerCraneScene
from crane_rl.tasks.scenarios import (
    TOWER_TROLLEY_RANGE,
    ShipScenario,
    TowerScenario,
    sample_ship_scenario,
    sample_tower_scenario,
)

__all__ = ["CraneSuites", "CraneSpec", "CRANES", "SHIP_CRANE", "TOWER_CRANE", "crane_spec", "crane_spec_for_env_id"]


@dataclass(frozen=True)
class CraneSuites:
    """Names of a crane's evaluation suites (``crane_rl.tasks.suites``; ``train`` is the sampler)."""

    train: str
    val: str
    test: str
    ood: str
    quick: str
    robust: str | None = None  # from benchmark v1 on

    @classmethod
    def for_crane(cls, name: str, version: int) -> CraneSuites:
        """The suites of benchmark ``version``: ``<crane>_<split>`` in v0, ``<crane>_v1_<split>`` in v1."""
        if version == 0:
            return cls(*(f"{name}_{split}" for split in ("train", "val", "test", "ood", "quick")))
        return cls(*(f"{name}_v{version}_{split.name}" for split in dataclasses.fields(cls)))

    @property
    def evaluation(self) -> tuple[str, ...]:
        """The suites every published entry is scored on (held out: never trained or tuned on)."""
        return tuple(s for s in (self.test, self.ood, self.robust) if s is not None)


@dataclass(frozen=True)
class CraneSpec:
    """What makes one crane of the benchmark.

    ``env_ids_by_version``: registered ids per benchmark version (index = version), the randomised
    training env first; ``env_ids`` all of them. ``max_offset_m``: the largest offset (m) of the
    suspension point's inertial target that an action commands in the envs' ``target_offset`` action
    mode (a full action of 1 in one direction). ``on_ship``: the crane stands
    on a moving ship, so its observation carries ``ship_pose``/``ship_rate``/``ship_accel`` and
    DPF inverts the kinematics with the measured ship pose (eqs. 3.20-3.21). ``dpf_gains``: the
    thesis's gain set in ``configs/dpf_gains.yaml``; ``tuned_gains_by_version``: the tuned one in
    ``configs/dpf_tuned.yaml`` per benchmark version (each version tunes under its own score);
    ``suites_by_version``: the suites of each benchmark version. ``trolley_range``: trolley radii (m) of the training
    distribution (tower only). ``config``: the crane's parameters as built.
    """

    name: str
    env_ids_by_version: tuple[tuple[str, ...], ...]
    config_cls: type[CraneConfig]
    scene_cls: type[CraneScene]
    scenario_cls: type
    sample_scenario: Callable
    dpf_law: type[DPFLaw]
    on_ship: bool
    dpf_gains: str
    tuned_gains_by_version: tuple[str, ...]
    suites_by_version: tuple[CraneSuites, ...]
    config: CraneConfig
    max_offset_m: float
    trolley_range: tuple[float, float] | None = None

    @property
    def env_ids(self) -> tuple[str, ...]:
        """Every registered id of this crane, oldest benchmark version first."""
        return tuple(env_id for ids in self.env_ids_by_version for env_id in ids)

    @property
    def env_id(self) -> str:
        """The randomised training env's id in benchmark v0 (the v0 suites' env)."""
        return self.env_id_for(0)

    def env_id_for(self, version: int) -> str:
        """The randomised training env's id in benchmark ``version``."""
        return self.env_ids_by_version[self._version(version)][0]

    def _version(self, version: int) -> int:
        if not 0 <= version < len(self.env_ids_by_version):
            raise ValueError(
                f"unknown benchmark version {version!r}; versions are {list(range(len(self.env_ids_by_version)))}"
            )
        return version

    def suites_for(self, version: int) -> CraneSuites:
        """The suites of benchmark ``version``."""
        return self.suites_by_version[self._version(version)]

    def tuned_gains_for(self, version: int) -> str:
        """The tuned DPF gain set of benchmark ``version`` (``configs/dpf_tuned.yaml``)."""
        return self.tuned_gains_by_version[self._version(version)]

    @property
    def drive_limits(self) -> DriveLimits:
        """Rate, acceleration and travel limits of the two drives, from ``config``."""
        return self.config.drive_limits()

    def with_config(self, config: CraneConfig) -> CraneSpec:
        """This spec for a crane built with ``config``."""
        if not isinstance(config, self.config_cls):
            raise TypeError(f"the {self.name} crane needs a {self.config_cls.__name__}, got {type(config).__name__}")
        return dataclasses.replace(self, config=config)


SHIP_CRANE = CraneSpec(
    name="ship",
    env_ids_by_version=SHIP_ENV_IDS_BY_VERSION,
    config_cls=ShipCraneConfig,
    scene_cls=ShipCraneScene,
    scenario_cls=ShipScenario,
    sample_scenario=sample_ship_scenario,
    dpf_law=ShipCraneDPF,
    on_ship=True,
    dpf_gains="ship_crane",
    tuned_gains_by_version=("ship_crane", "ship_crane_v1"),
    suites_by_version=(CraneSuites.for_crane("ship", 0), CraneSuites.for_crane("ship", 1)),
    config=ShipCraneConfig(),
    max_offset_m=2.0,  # the v1 tracking margin (metrics_v1.TRACKING_MARGIN_M): a full offset still passes
)
TOWER_CRANE = CraneSpec(
    name="tower",
    env_ids_by_version=TOWER_ENV_IDS_BY_VERSION,
    config_cls=TowerCraneConfig,
    scene_cls=TowerCraneScene,
    scenario_cls=TowerScenario,
    sample_scenario=sample_tower_scenario,
    dpf_law=TowerCraneDPF,
    on_ship=False,
    dpf_gains="tower_crane",
    tuned_gains_by_version=("tower_crane", "tower_crane_v1"),
    suites_by_version=(CraneSuites.for_crane("tower", 0), CraneSuites.for_crane("tower", 1)),
    config=TowerCraneConfig(),
    max_offset_m=0.1,  # a tenth of the 1 m cable: DPF's k L sin(mu) at a 10 deg swing is of that order
    trolley_range=TOWER_TROLLEY_RANGE,
)
#: Every crane by name.
CRANES: dict[str, CraneSpec] = {spec.name: spec for spec in (SHIP_CRANE, TOWER_CRANE)}


def crane_spec(name: str) -> CraneSpec:
    """The spec of crane ``name`` (``"ship"`` or ``"tower"``), with its default config."""
    try:
        return CRANES[name]
    except KeyError:
        raise ValueError(f"unknown crane {name!r}; cranes are {sorted(CRANES)}") from None


def crane_spec_for_env_id(env_id: str) -> CraneSpec:
    """The spec of the crane that the registered ``env_id`` simulates (default config)."""
    for spec in CRANES.values():
        if env_id in spec.env_ids:
            return spec
    raise ValueError(f"no crane is registered as {env_id!r}; ids are {[i for s in CRANES.values() for i in s.env_ids]}")

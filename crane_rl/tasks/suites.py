"""Evaluation suites: frozen lists of pinned scenarios, shipped as ``crane_rl.configs/suites/*.yaml``.

``train`` is the sampling distribution (the env's own sampler, described by
``<crane>_train.yaml``, not a list); ``val`` (for tuning and model selection), ``test`` (held out:
never used for training or tuning) and ``ood`` (harder seas, longer cables) are frozen files; the
``quick`` suites (2-3 scenarios) serve smoke tests and the README's example.

The files were generated ONCE by :func:`generate_suites` (seed :data:`GENERATOR_SEED`) and
committed; from then on **the files are the truth**: evaluation never regenerates them, and a
change to the samplers in ``crane_rl.tasks.scenarios`` does not change a suite. Every result records
:func:`suite_hash` (sha256 of the file's bytes) and the leaderboard refuses results whose suite
file has changed since.

Each frozen file holds ``name``, ``env_id``, ``crane``, ``split``, ``description``, ``generator``
(how it was made) and ``scenarios``: a list of scenario dicts (the keys of
:class:`~crane_rl.tasks.scenarios.ShipScenario` / :class:`~crane_rl.tasks.scenarios.TowerScenario`) plus
``seed``, the ``reset(seed=...)`` of that episode (it seeds the env's ``np_random``: the sensor
noise). The evaluator runs ``env.reset(seed=seed, options={"scenario": scenario})``.

Seeds. Scenario contents are drawn from ``SeedSequence(GENERATOR_SEED, spawn_key=(k,))`` with a
different ``k`` per suite; episode seeds are ``SEED_BASE[suite] + i`` (1.1e6 ... 2.4e6, disjoint per
suite). Training should use seeds below 1e6; the sea seeds (``sea_seed``) are 31-bit random draws
and the generator checks that no two scenarios of any suite share one.

Out-of-distribution suites (honest about what is and is not "unseen"):

- ``ship_ood``: sea states 6-7 (Hs 4-9 m; training uses codes 3-6, so code 7, Hs 6-9 m, and the
  longer peak periods that come with it are unseen, and code 6 is twice as frequent) and cable
  length 35-45 m (training: 15-35 m; pendulum periods 11.9-13.5 s, close to the long-period waves of
  these seas). Wave headings stay uniform over 0-360 deg as in training: there are no "unseen"
  headings to draw, since training covers all of them. A first draft concentrated the headings in
  the beam-sea bands (75-105 / 255-285 deg) on top of sea states 6-7; with the box-hull RAOs that
  gives tens of degrees of roll, the uncontrolled crane hit the 80 deg sway limit in almost every
  episode (the score would measure only the termination penalty) and DPF's inverse kinematics failed, so
  it was dropped before the files were frozen. Everything else as in training.
- ``tower_ood``: cable length 1.2-1.45 m (training 0.6-1.2 m; the scene allows up to 1.5 m), and a
  wind gust in every episode of 3-5 N for 1-3 s (training: half the episodes, 0.5-3 N for 0.5-2 s).
  Everything else as in training.
"""

from __future__ import annotations

import dataclasses
import hashlib
from dataclasses import dataclass, field
from importlib.resources import files
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from crane_rl.tasks.scenarios import (
    TOWER_TROLLEY_RANGE,
    ShipScenario,
    TowerScenario,
    sample_ship_scenario,
    sample_tower_scenario,
)
from crane_rl.tasks.suite_pins import SUITE_SHA256

__all__ = [
    "Suite",
    "available_suites",
    "load_suite",
    "suite_hash",
    "suite_path",
    "generate_suites",
    "GENERATOR_SEED",
    "GENERATOR_SEED_V1",
    "SUITE_SPECS",
    "SUITE_SPECS_V1",
    "SHIP_ENV_ID",
    "TOWER_ENV_ID",
]

#: v0's env ids (the ids of every other version differ in the suffix)
SHIP_ENV_ID = "crane_rl/ShipCrane-v0"
TOWER_ENV_ID = "crane_rl/TowerCrane-v0"
#: The seed the committed v0 suite files were generated with.
GENERATOR_SEED = 20240611
SUITE_PACKAGE = "crane_rl.configs"
SUITE_DIR = "suites"

#: name -> (crane, split, size, spawn key, episode-seed base) of benchmark v0's frozen suites
SUITE_SPECS: dict[str, tuple[str, str, int, int, int]] = {
    "tower_val": ("tower", "val", 16, 11, 1_100_000),
    "tower_test": ("tower", "test", 32, 12, 1_200_000),
    "tower_ood": ("tower", "ood", 16, 13, 1_300_000),
    "tower_quick": ("tower", "quick", 3, 14, 1_400_000),
    "ship_val": ("ship", "val", 8, 21, 2_100_000),
    "ship_test": ("ship", "test", 16, 22, 2_200_000),
    "ship_ood": ("ship", "ood", 8, 23, 2_300_000),
    "ship_quick": ("ship", "quick", 2, 24, 2_400_000),
}

#: The seed of benchmark v1's suite files.
GENERATOR_SEED_V1 = 20261215
#: benchmark v1's frozen suites: large enough to rank (IQM intervals), with the robust split; the
#: tower's spawn keys are 31-35 and episode seeds 3.1e6-3.5e6, the ship's 41-45 and 4.1e6-4.5e6
_V1_SIZES = {"tower": {"quick": 3}, "ship": {"quick": 2}}
SUITE_SPECS_V1: dict[str, tuple[str, str, int, int, int]] = {
    f"{crane}_v1_{split}": (crane, split, _V1_SIZES[crane].get(split, size), 10 * c + k, c * 1_000_000 + k * 100_000)
    for c, crane in ((3, "tower"), (4, "ship"))
    for k, (split, size) in enumerate((("val", 64), ("test", 128), ("ood", 64), ("quick", 0), ("robust", 64)), 1)
}

_SHIP_DURATION_S = 120.0
_TOWER_DURATION_S = 20.0

_DESCRIPTIONS = {
    "val": "validation suite: drawn from the training distribution; use it for tuning and model selection",
    "test": "held-out test suite: drawn from the training distribution; never train or tune on it",
    "quick": "smoke-test suite (a few scenarios from the training distribution, disjoint from val/test)",
    "ship_ood": (
        "out-of-distribution: sea states 6-7 (Hs 4-9 m; training 3-6), cables 35-45 m (training 15-35 m); wave headings "
        "uniform as in training (no heading is unseen); otherwise the training distribution"
    ),
    "tower_ood": (
        "out-of-distribution: cables 1.2-1.45 m (training 0.6-1.2 m), a 3-5 N gust for 1-3 s in every "
        "episode (training: 50%, 0.5-3 N, 0.5-2 s); otherwise the training distribution"
    ),
    "robust": (
        "robustness: the training distribution with the realism knobs drawn from ROBUST_RANGES "
        "(crane_rl.tasks.scenarios): MRU noise and bias (ship), actuator latency, drive lag, damping and "
        "cable-length model mismatch; never train or tune on it"
    ),
}


def _train_specs(version: int) -> dict[str, dict]:
    """The training distributions (the env's own sampler) of one benchmark version."""
    infix = "" if version == 0 else f"v{version}_"
    return {
        f"ship_{infix}train": {
            "env_id": f"crane_rl/ShipCrane-v{version}",
            "crane": "ship",
            "sampler": "crane_rl.tasks.scenarios:sample_ship_scenario",
            "params": {"duration_s": _SHIP_DURATION_S, "sea_states": [3, 4, 5, 6]},
        },
        f"tower_{infix}train": {
            "env_id": f"crane_rl/TowerCrane-v{version}",
            "crane": "tower",
            "sampler": "crane_rl.tasks.scenarios:sample_tower_scenario",
            "params": {"duration_s": _TOWER_DURATION_S, "trolley_range": list(TOWER_TROLLEY_RANGE)},
        },
    }


@dataclass(frozen=True)
class Suite:
    """A loaded suite. ``kind`` is ``"frozen"`` (a list of scenarios) or ``"sampler"`` (train)."""

    name: str
    env_id: str
    crane: str
    split: str
    kind: str
    description: str
    scenarios: tuple[dict, ...] = ()
    seeds: tuple[int, ...] = ()
    sampler: dict | None = None
    hash: str = ""
    path: str = ""
    generator: dict = field(default_factory=dict)

    @property
    def scenario_ids(self) -> list[str]:
        return [s["scenario_id"] for s in self.scenarios]

    def __len__(self) -> int:
        return len(self.scenarios)


def _suite_root():
    return files(SUITE_PACKAGE).joinpath(SUITE_DIR)


def available_suites() -> list[str]:
    """Names of the shipped suites (frozen and train)."""
    root = _suite_root()
    try:
        return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".yaml"))
    except FileNotFoundError:
        return []


def suite_path(name: str):
    """The suite file (a Traversable); ValueError listing the available suites if unknown."""
    if not isinstance(name, str) or not name or "/" in name or "\\" in name or name.startswith("."):
        raise ValueError(f"unknown suite {name!r}; available suites: {', '.join(available_suites())}")
    path = _suite_root().joinpath(f"{name}.yaml")
    if not path.is_file():
        raise ValueError(f"unknown suite {name!r}; available suites: {', '.join(available_suites())}")
    return path


def suite_hash(name: str) -> str:
    """sha256 of the suite file's bytes."""
    return hashlib.sha256(suite_path(name).read_bytes()).hexdigest()


def load_suite(name: str) -> Suite:
    """Load and validate a shipped suite (every scenario is checked against its dataclass)."""
    path = suite_path(name)
    raw = path.read_bytes()
    digest = hashlib.sha256(raw).hexdigest()
    pinned = SUITE_SHA256.get(name)
    if pinned is None or digest != pinned:
        raise ValueError(
            f"suite file {name}.yaml has sha256 {digest[:12]}, but the package pins "
            f"{'no suite of that name' if pinned is None else pinned[:12]}: frozen suites never change; "
            "save a changed suite under a new name and pin it (tools/pin_suites.py)"
        )
    data = yaml.safe_load(raw)
    if not isinstance(data, dict):
        raise ValueError(f"suite file {name}.yaml is not a mapping")
    crane = data.get("crane")
    if crane not in ("ship", "tower"):
        raise ValueError(f"suite {name}: crane must be 'ship' or 'tower', got {crane!r}")
    if data.get("kind") == "sampler":
        return Suite(
            name=name,
            env_id=data["env_id"],
            crane=crane,
            split="train",
            kind="sampler",
            description=data.get("description", ""),
            sampler=dict(data["sampler"]),
            hash=digest,
            path=str(path),
        )
    cls = ShipScenario if crane == "ship" else TowerScenario
    scenarios, seeds = [], []
    for i, item in enumerate(data.get("scenarios") or []):
        item = dict(item)
        if "seed" not in item or "scenario_id" not in item:
            raise ValueError(f"suite {name}: scenario {i} needs 'scenario_id' and 'seed'")
        seed = item.pop("seed")
        if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
            raise ValueError(f"suite {name}: scenario {item['scenario_id']} seed must be a non-negative int")
        scenarios.append(cls.from_dict(item).to_dict())
        seeds.append(seed)
    ids = [s["scenario_id"] for s in scenarios]
    if not ids:
        raise ValueError(f"suite {name} has no scenarios")
    if len(set(ids)) != len(ids):
        raise ValueError(f"suite {name}: duplicate scenario_id(s)")
    return Suite(
        name=name,
        env_id=data["env_id"],
        crane=crane,
        split=data.get("split", ""),
        kind="frozen",
        description=data.get("description", ""),
        scenarios=tuple(scenarios),
        seeds=tuple(seeds),
        hash=digest,
        path=str(path),
        generator=dict(data.get("generator") or {}),
    )


# ----------------------------------------------------------------------------- generator


def _rounded(d: dict) -> dict:
    return {k: (round(v, 4) if isinstance(v, float) else v) for k, v in d.items()}


def _ship_ood(rng: np.random.Generator, scenario_id: str) -> ShipScenario:
    base = sample_ship_scenario(rng, duration_s=_SHIP_DURATION_S, sea_states=(6, 7), scenario_id=scenario_id)
    return dataclasses.replace(base, cable_length=float(rng.uniform(35.0, 45.0)))


def _tower_ood(rng: np.random.Generator, scenario_id: str) -> TowerScenario:
    base = sample_tower_scenario(
        rng, duration_s=_TOWER_DURATION_S, trolley_range=TOWER_TROLLEY_RANGE, scenario_id=scenario_id
    )
    return dataclasses.replace(
        base,
        cable_length=float(rng.uniform(1.2, 1.45)),
        gust_force=float(rng.uniform(3.0, 5.0)),
        gust_duration_s=float(rng.uniform(1.0, 3.0)),
        gust_heading_deg=float(rng.uniform(0.0, 360.0)),
        gust_start_s=float(rng.uniform(0.1, 0.6) * _TOWER_DURATION_S),
    )


def _sample(crane: str, split: str, rng: np.random.Generator, scenario_id: str):
    """One scenario of a suite's split: ood has its own recipe, robust adds the realism knobs."""
    if split == "ood":
        return _ship_ood(rng, scenario_id) if crane == "ship" else _tower_ood(rng, scenario_id)
    robust = split == "robust"
    if crane == "ship":
        return sample_ship_scenario(rng, duration_s=_SHIP_DURATION_S, scenario_id=scenario_id, robust=robust)
    return sample_tower_scenario(
        rng, duration_s=_TOWER_DURATION_S, trolley_range=TOWER_TROLLEY_RANGE, scenario_id=scenario_id, robust=robust
    )


def _header(name: str, seed: int) -> str:
    return (
        f"# crane-rl evaluation suite {name!r}: FROZEN. Generated once by\n"
        f"# crane_rl.tasks.suites.generate_suites(seed={seed}) and committed; never regenerated at\n"
        f"# evaluation time. Editing this file changes its hash and invalidates stored results.\n"
    )


def generate_suites(
    seed: int = GENERATOR_SEED, out_dir: str | Path | None = None, overwrite: bool = False, version: int = 0
) -> dict[str, Path]:
    """Write every suite file of one benchmark version (frozen lists and the train descriptions) into
    ``out_dir`` (default: the package's ``configs/suites``). Refuses to overwrite existing files
    unless ``overwrite``: the committed files are frozen; this function documents how they were made.

    Version 0 uses :data:`SUITE_SPECS` (seed :data:`GENERATOR_SEED`), version 1
    :data:`SUITE_SPECS_V1` (seed :data:`GENERATOR_SEED_V1`). Scenario contents of suite ``name`` come
    from ``default_rng(SeedSequence(seed, spawn_key=(k,)))`` with ``k`` its spawn key; episode ``i``
    has reset seed ``base + i``.
    """
    specs = {0: SUITE_SPECS, 1: SUITE_SPECS_V1}[version]
    out = Path(out_dir) if out_dir is not None else Path(str(_suite_root()))
    out.mkdir(parents=True, exist_ok=True)
    texts: dict[str, str] = {}
    sea_seeds: dict[int, str] = {}
    for name, (crane, split, size, key, seed_base) in specs.items():
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(key,)))
        items = []
        for i in range(size):
            scenario = _sample(crane, split, rng, f"{name}-{i:03d}")
            d = _rounded(scenario.to_dict())
            if crane == "ship":
                if d["sea_seed"] in sea_seeds:
                    raise RuntimeError(
                        f"sea_seed {d['sea_seed']} drawn twice ({sea_seeds[d['sea_seed']]}, {d['scenario_id']})"
                    )
                sea_seeds[d["sea_seed"]] = d["scenario_id"]
            items.append({"scenario_id": d.pop("scenario_id"), "seed": seed_base + i, **d})
        doc = {
            "name": name,
            "kind": "frozen",
            "env_id": f"crane_rl/{'ShipCrane' if crane == 'ship' else 'TowerCrane'}-v{version}",
            "crane": crane,
            "split": split,
            "description": _DESCRIPTIONS.get(f"{crane}_{split}", _DESCRIPTIONS.get(split, "")),
            "generator": {
                "function": "crane_rl.tasks.suites:generate_suites",
                "seed": seed,
                "version": version,
                "spawn_key": key,
                "episode_seed_base": seed_base,
            },
            "scenarios": items,
        }
        texts[name] = _header(name, seed) + yaml.safe_dump(doc, sort_keys=False, width=120)
    for name, spec in _train_specs(version).items():
        doc = {
            "name": name,
            "kind": "sampler",
            "env_id": spec["env_id"],
            "crane": spec["crane"],
            "split": "train",
            "description": (
                "training distribution: the env samples a fresh scenario at every reset from its "
                "np_random; not a list. Use reset seeds below 1000000 (the frozen suites' episode "
                "seeds start at 1100000)."
            ),
            "sampler": {"function": spec["sampler"], "params": spec["params"]},
        }
        texts[name] = (
            f"# crane-rl suite {name!r}: the training DISTRIBUTION (the env's own sampler), not a frozen list.\n"
        ) + yaml.safe_dump(doc, sort_keys=False, width=120)
    paths = {}
    for name in texts:
        path = out / f"{name}.yaml"
        if path.exists() and not overwrite:
            raise FileExistsError(
                f"{path} exists: suite files are frozen; pass overwrite=True only to re-create "
                "them deliberately (this invalidates every stored result)"
            )
        paths[name] = path
    for name, text in texts.items():
        paths[name].write_text(text)
    return paths


def suite_summary(suite: Suite) -> dict[str, Any]:
    """A short description of a frozen suite's contents (counts per task / sea state, ranges)."""
    sc = suite.scenarios
    out: dict[str, Any] = {"name": suite.name, "env_id": suite.env_id, "n": len(sc)}
    tasks: dict[str, int] = {}
    for s in sc:
        tasks[s["task"]] = tasks.get(s["task"], 0) + 1
    out["tasks"] = tasks
    out["cable_length"] = [min(s["cable_length"] for s in sc), max(s["cable_length"] for s in sc)]
    if suite.crane == "ship":
        states: dict[int, int] = {}
        for s in sc:
            states[s["sea_state"]] = states.get(s["sea_state"], 0) + 1
        out["sea_states"] = dict(sorted(states.items()))
        out["hs"] = [min(s["hs"] for s in sc), max(s["hs"] for s in sc)]
    else:
        gusts = [s["gust_force"] for s in sc if s["gust_force"] > 0]
        out["gusts"] = len(gusts)
        out["gust_force"] = [min(gusts), max(gusts)] if gusts else []
    return out

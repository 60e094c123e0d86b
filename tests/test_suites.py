"""The frozen suites: pinned by hash in the package, v1's sizes and contents."""

from __future__ import annotations

import shutil
from importlib.resources import files

import pytest

from crane_rl.tasks import suites
from crane_rl.tasks.suite_pins import SUITE_SHA256


def test_every_shipped_suite_is_pinned_and_loads():
    assert set(suites.available_suites()) == set(SUITE_SHA256)
    for name in SUITE_SHA256:
        assert suites.load_suite(name).hash == SUITE_SHA256[name]


def test_an_edited_suite_is_refused(tmp_path, monkeypatch):
    root = tmp_path / "suites"
    shutil.copytree(str(files("crane_rl.configs") / "suites"), root)
    path = root / "tower_v1_test.yaml"
    path.write_text(path.read_text().replace("cable_length: 0.", "cable_length: 1.", 1))
    (root / "tower_v1_mine.yaml").write_text((root / "tower_v1_quick.yaml").read_text())
    monkeypatch.setattr(suites, "_suite_root", lambda: root)
    with pytest.raises(ValueError, match="tower_v1_test.yaml has sha256 .* but the package pins .*frozen suites"):
        suites.load_suite("tower_v1_test")
    with pytest.raises(ValueError, match="pins no suite of that name"):
        suites.load_suite("tower_v1_mine")
    assert suites.load_suite("tower_v1_quick").name == "tower_v1_quick"


@pytest.mark.parametrize("crane", ["ship", "tower"])
def test_v1_suites_are_large_enough_to_rank(crane):
    sizes = {split: len(suites.load_suite(f"{crane}_v1_{split}")) for split in ("val", "test", "ood", "robust")}
    assert sizes["test"] >= 128 and sizes["ood"] >= 64 and sizes["robust"] >= 64 and sizes["val"] >= 64
    for split in ("val", "test", "ood", "robust", "quick"):
        assert suites.load_suite(f"{crane}_v1_{split}").env_id.endswith("-v1")


@pytest.mark.parametrize("crane", ["ship", "tower"])
def test_robust_suites_use_the_realism_knobs_and_the_others_do_not(crane):
    robust = suites.load_suite(f"{crane}_v1_robust").scenarios
    test = suites.load_suite(f"{crane}_v1_test").scenarios
    assert all(s["damping_scale"] != 1.0 for s in robust) and all(s["damping_scale"] == 1.0 for s in test)
    assert len({s["latency_steps"] for s in robust}) > 1
    if crane == "ship":
        assert all(s["mru_noise"] > 0 for s in robust) and all(s["mru_noise"] == 0 for s in test)


def test_v1_scenarios_and_seeds_are_disjoint_from_each_other_and_from_v0():
    names = [n for n in SUITE_SHA256 if not n.endswith("_train")]
    seeds = [seed for n in names for seed in suites.load_suite(n).seeds]
    assert len(seeds) == len(set(seeds))
    sea = [s["sea_seed"] for n in names if n.startswith("ship") for s in suites.load_suite(n).scenarios]
    assert len(sea) == len(set(sea))


def test_the_v1_generator_reproduces_the_frozen_v1_files(tmp_path):
    """The committed v1 suite files are exactly what generate_suites(version=1) writes: the
    generator documents how they were made, and nothing in them was edited by hand."""
    written = suites.generate_suites(seed=suites.GENERATOR_SEED_V1, version=1, out_dir=tmp_path)
    assert len(written) == 12
    for name, path in written.items():
        assert path.read_bytes() == (files("crane_rl.configs") / "suites" / f"{name}.yaml").read_bytes(), name

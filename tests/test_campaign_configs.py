"""The packaged sweep configs (the campaign's entries, results/campaign/PLAN.md) load and validate, and a
continuation config (``<base>_<steps>``, a seed that had not plateaued trained on) keeps its base's recipe.

A continuation resumes the base run's folder, so a recipe that drifted from the base's (one more edit to
the base after the continuation was written, a typo in a copied value) would train the last steps of a
seed under other hyperparameters than its first, and its row would not be the entry's."""

from __future__ import annotations

import re
from importlib.resources import files

import pytest
import yaml

pytest.importorskip("stable_baselines3")

from crane_rl.evaluation.sweep import load_sweep_config  # noqa: E402
from crane_rl.evaluation.sweep.config import packaged_sweeps  # noqa: E402

SWEEPS = files("crane_rl.configs") / "sweeps"
CONTINUATION = re.compile(r"(?P<base>.+)_(?P<steps>\d+(?:\.\d+)?e\d+)")
# What a continuation changes: where it writes, which seeds it continues, and how far.
CONTINUATION_KEYS = {"name", "out", "seeds", "timesteps"}


def _raw(name: str) -> dict:
    return yaml.safe_load((SWEEPS / f"{name}.yaml").read_text())


@pytest.mark.parametrize("name", packaged_sweeps())
def test_packaged_sweep_validates_with_its_hyperparameters_and_envs(name):
    cfg = load_sweep_config(name)  # check_runtime: SB3 arguments, env kwargs, every job's TrainConfig
    assert cfg.name == name, "a sweep's name is its file's name (the runs, logs and notes cite it)"


def _continuations() -> list[str]:
    return [n for n in packaged_sweeps() if CONTINUATION.fullmatch(n)]


def test_there_are_continuations_to_check():
    assert _continuations(), "no <base>_<steps> sweep config found: the pattern below no longer matches"


@pytest.mark.parametrize("name", _continuations())
def test_continuation_keeps_its_base_recipe(name):
    match = CONTINUATION.fullmatch(name)
    base_name = match["base"]
    assert base_name in packaged_sweeps(), f"{name} continues {base_name}, which is not a packaged sweep"
    base, cont = _raw(base_name), _raw(name)
    changed = {k for k in set(base) | set(cont) if base.get(k) != cont.get(k)}
    assert changed <= CONTINUATION_KEYS, f"{name} changes {sorted(changed - CONTINUATION_KEYS)} of {base_name}"
    assert cont["timesteps"] == int(float(match["steps"])), "the name's step count is the budget"
    assert cont["timesteps"] > base["timesteps"], "a continuation trains further than its base"
    assert set(cont["seeds"]) <= set(base["seeds"]), "it continues seeds that the base trained"

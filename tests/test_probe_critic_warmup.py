"""tools/probe_critic_warmup.py swaps the library's checkpoint callback only while its own run trains."""

from __future__ import annotations

import pytest

pytest.importorskip("stable_baselines3")

import crane_rl.baselines.callbacks as callbacks  # noqa: E402,TID253 - the module the tool swaps a class of


def test_the_swapped_checkpoint_class_is_restored_when_the_run_fails(load_tool):
    tool = load_tool("probe_critic_warmup")
    before = callbacks.AtomicCheckpoint
    with pytest.raises(ValueError, match="TrainConfig.timesteps"):
        tool.main(["1", "dpf", "unused", "-5"])  # refused when the run is configured, after the swap
    assert callbacks.AtomicCheckpoint is before

"""tools/rerun_episode.py: a recorded reference episode re-runs to its CSV; a missing episode is named."""

from __future__ import annotations

from pathlib import Path

import pytest

ROW = Path(__file__).resolve().parents[1] / "results" / "v1" / "eval" / "tower_v1_val" / "dpf.json"


def test_a_reference_episode_reproduces_and_an_unknown_one_is_named(load_tool, capsys):
    tool = load_tool("rerun_episode")
    found = tool.rerun(ROW, "tower_v1_val-000")
    assert len(found) > 10 and max(rel for *_, rel in found) < 1e-9  # DPF: numpy only, this machine's last bits
    tool.main([str(ROW), "tower_v1_val-000"])
    assert "| rms_sway_deg |" in capsys.readouterr().out
    with pytest.raises(SystemExit, match="no episode 'tower_v1_val-999'"):
        tool.rerun(ROW, "tower_v1_val-999")

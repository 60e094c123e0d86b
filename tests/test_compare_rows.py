"""tools/compare_rows.py: rows paired by scenario, relative differences per metric, identity columns ignored."""

from __future__ import annotations

import json

import pandas as pd


def _row(root, name, values, commit="e" * 40, seed_label=None, scenarios=("s-000", "s-001")):
    folder = root / "tower_v1_test"
    folder.mkdir(parents=True, exist_ok=True)
    frame = pd.DataFrame(
        {"scenario_id": list(scenarios), "seed_label": seed_label, "rms_sway_deg": values, "tracking_rms_m": [0.1, 0.2]}
    )
    frame.to_csv(folder / f"{name}.csv", index=False)
    (folder / f"{name}.json").write_text(json.dumps({"provenance": {"git_commit": commit}}))


def test_rows_are_paired_by_scenario_and_compared_relatively(load_tool, tmp_path, capsys):
    tool = load_tool("compare_rows")
    old, new = tmp_path / "old", tmp_path / "new"
    _row(old, "a-seed0", [2.0, 4.0], seed_label=0)
    _row(new, "a-seed0", [2.0, 4.0])  # made without --seed-label: the same episodes
    _row(old, "b", [2.0, 4.0])
    _row(new, "b", [2.0, 4.002])
    _row(old, "c", [2.0, 4.0])
    _row(new, "c", [2.0, 4.0], scenarios=("s-000", "s-002"))
    _row(new, "d", [1.0, 1.0], commit="f" * 40)  # another commit's row: left out under --commit
    found = dict(tool.compare(old, new, "eee", ("rms_sway_deg",)))
    assert set(found) == {"tower_v1_test/a-seed0", "tower_v1_test/b", "tower_v1_test/c"}
    assert found["tower_v1_test/a-seed0"] == {"rms_sway_deg": 0.0, "every metric": 0.0}
    assert abs(found["tower_v1_test/b"]["rms_sway_deg"] - 5e-4) < 1e-12
    assert found["tower_v1_test/c"] == "different scenarios"
    assert dict(tool.compare(old, new, None, ("rms_sway_deg",)))["tower_v1_test/d"] == "missing on one side"

    assert tool.main([str(old), str(new), "--commit", "eee", "--columns", "rms_sway_deg"]) == 0
    printed = capsys.readouterr().out
    assert "3 rows: 2 compared, 1 identical in every metric" in printed
    assert "largest relative difference in rms_sway_deg: 5.0e-04 (tower_v1_test/b)" in printed
    assert tool.main([str(old), str(new), "--commit", "0000"]) == 1

"""The thesis-reproduction driver: quick runs write the report, figures and metrics."""

from __future__ import annotations

import json
import math

import pytest

from crane_rl.reports.reproduction import EXPERIMENTS, run_reproduction, ship_scale_model_config


def test_scale_model_config_is_the_1_to_24_model():
    cfg = ship_scale_model_config()
    assert cfg.boom_length == pytest.approx(36.881 / 24)
    assert cfg.cable_length == 1.0
    assert cfg.natural_period == pytest.approx(2.006, abs=1e-3)
    assert cfg.control_hz == 60.0


def test_unknown_experiment_is_refused(tmp_path):
    with pytest.raises(ValueError, match="unknown experiment"):
        run_reproduction(tmp_path, quick=True, experiments=["ch9"])


@pytest.mark.slow
def test_quick_reproduction_writes_report(tmp_path):
    summary = run_reproduction(tmp_path, quick=True)
    report = (tmp_path / "REPORT.md").read_text()
    assert "| experiment | quantity | thesis value | ours |" in report
    assert "Quick mode" in report
    for e in summary["experiments"]:
        assert e.rows, e.key
        for fig in e.figures:
            assert (tmp_path / fig).stat().st_size > 10_000
        assert not any(r.diverged for r in e.runs.values()), e.key
    assert {e.key for e in summary["experiments"]} == set(EXPERIMENTS)
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert set(metrics["metrics"]) == set(EXPERIMENTS)
    m = metrics["metrics"]
    # the controller works even in the shortened runs
    ch4 = m["ch4_worst_case"]
    assert ch4["controlled_peak_deg"][0] < 0.2 * ch4["uncontrolled_peak_deg"][0]
    assert m["ch5_tower_disturbance"]["settle_0p5deg_s"] < 5.0
    assert math.isclose(
        m["ch5_tower_disturbance"]["decay_measured"][0], m["ch5_tower_disturbance"]["decay_predicted"], rel_tol=0.05
    )


def test_one_quick_experiment(tmp_path):
    """A single short experiment end to end (fast enough for the default test run)."""
    summary = run_reproduction(tmp_path, quick=True, experiments=["ch5_tower_disturbance"])
    assert (tmp_path / "REPORT.md").is_file()
    assert (tmp_path / "fig5_11_tower_disturbance.png").is_file()
    assert summary["metrics"]["ch5_tower_disturbance"]["settle_0p5deg_s"] < 5.0

"""crane-rl throughput: the command runs and writes consistent figures (speed targets live in results/perf.md)."""

import json

from crane_rl.reports.throughput import write_perf


def test_throughput_writes_consistent_figures(tmp_path):
    data = write_perf(
        tmp_path, duration_s=1.0, repeats=1, vector_sizes=(1,), training=False, batched_sizes=(1, 4), memory_envs=2
    )
    for scene in data["scenes"].values():
        assert scene["sim_s_per_wall_s"] > 0 and scene["raw_sim_s_per_wall_s"] > 0
        assert abs(scene["step_over_raw"] - scene["raw_sim_s_per_wall_s"] / scene["sim_s_per_wall_s"]) < 1e-9
    for env in data["envs"].values():
        assert env["env_steps_per_s"] > 0 and set(env["vector_steps_per_s"]) == {"1"}
    assert json.loads((tmp_path / "perf.json").read_text())["scenes"].keys() == data["scenes"].keys()
    assert "| ship_crane |" in (tmp_path / "perf.md").read_text()
    for entry in data["batched"].values():
        assert set(entry["batched_steps_per_s"]) == {"1", "4"}
        for n, rate in entry["batched_steps_per_s"].items():
            assert abs(entry["speedup"][n] - rate / entry["pybullet_env_steps_per_s"]) < 1e-9
    assert data["batched"]["crane_rl/ShipCrane-v1"]["peak_memory_bytes"]["2"] > 0
    assert "batched N=4" in (tmp_path / "perf.md").read_text()

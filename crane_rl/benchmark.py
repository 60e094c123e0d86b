"""Throughput benchmark: simulated seconds per wall second, and scene cost over raw PyBullet stepping.

``run_benchmark`` measures, per scene at its default rates in this one process (PyBullet DIRECT
is single-threaded, so this is one core):

* ``sim_s_per_wall_s`` of ``scene.step`` (the full control step: drive and platform targets,
  damping force, substeps, measurement);
* ``raw_sim_s_per_wall_s``: ``stepSimulation`` alone on the very same multibody for the same
  number of substeps (no motor targets, no damping, no measurement);
* their ratio (scene step time over raw stepping time), the Python overhead factor.

Each figure is the median of ``repeats`` alternating trials so both see the same machine load.
"""

from __future__ import annotations

import json
import os
import platform
import time
from pathlib import Path
from statistics import median

import numpy as np
import pybullet

from crane_rl.motion import worst_case_motion
from crane_rl.scenes.ship_crane import ShipCraneScene
from crane_rl.scenes.tower_crane import TowerCraneScene


def _ship_scene(duration_s: float):
    scene = ShipCraneScene()
    motion = worst_case_motion(np.sqrt(9.81 / scene.config.cable_length), duration_s=duration_s + 10.0, ramp_s=10.0)

    def reset():
        scene.reset(motion, np.radians(45.0), 0.0)

    return scene, reset, np.array([0.001, 0.001])


def _tower_scene(duration_s: float):
    scene = TowerCraneScene()

    def reset():
        scene.reset(jib_angle=0.0, trolley=0.5, sway_in=0.1)

    return scene, reset, np.array([0.01, 0.0])


SCENES = {"ship_crane": _ship_scene, "tower_crane": _tower_scene}


def _time_scene(scene, reset, command, steps: int) -> float:
    reset()
    start = time.perf_counter()
    for _ in range(steps):
        scene.step(command)
    return time.perf_counter() - start


def _time_raw(scene, reset, steps: int) -> float:
    reset()
    client = scene.client
    n = steps * scene.substeps
    start = time.perf_counter()
    for _ in range(n):
        client.stepSimulation()
    return time.perf_counter() - start


def run_benchmark(duration_s: float = 60.0, repeats: int = 5) -> dict:
    """Measure every scene; return a JSON-able dict with the figures and the machine."""
    results = {}
    for name, factory in SCENES.items():
        scene, reset, command = factory(duration_s)
        steps = int(round(duration_s / scene.control_dt))
        scene_times, raw_times = [], []
        for _ in range(repeats):
            scene_times.append(_time_scene(scene, reset, command, steps))
            raw_times.append(_time_raw(scene, reset, steps))
        t_scene, t_raw = median(scene_times), median(raw_times)
        results[name] = {
            "physics_hz": 1.0 / scene.physics_dt,
            "control_hz": 1.0 / scene.control_dt,
            "simulated_s": duration_s,
            "sim_s_per_wall_s": duration_s / t_scene,
            "raw_sim_s_per_wall_s": duration_s / t_raw,
            "step_over_raw": t_scene / t_raw,
            "control_steps_per_s": steps / t_scene,
        }
        scene.close()
    return {"scenes": results, "machine": machine_description(), "repeats": repeats}


def machine_description() -> dict:
    return {
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "cpu_count": os.cpu_count(),
        "python": platform.python_version(),
        "pybullet_api": pybullet.getAPIVersion(),
        "note": "one process, PyBullet DIRECT (single-threaded); medians of alternating trials",
    }


def write_perf(outdir: Path = Path("results"), **kwargs) -> dict:
    """Run the benchmark and write ``perf.json`` and ``perf.md`` (atomically) into ``outdir``."""
    data = run_benchmark(**kwargs)
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    m = data["machine"]
    lines = [
        "# Performance",
        "",
        "Regenerate with `crane-rl benchmark` (writes this file and perf.json).",
        "",
        f"Machine: {m['platform']}, {m['processor']}, {m['cpu_count']} logical CPUs, Python {m['python']}; "
        f"{m['note']}, {data['repeats']} trials.",
        "",
        "| scene | physics Hz | control Hz | sim s / wall s (scene step) | sim s / wall s (raw stepSimulation) | step / raw |",
        "|---|---|---|---|---|---|",
    ]
    for name, r in data["scenes"].items():
        lines.append(f"| {name} | {r['physics_hz']:.0f} | {r['control_hz']:.0f} | {r['sim_s_per_wall_s']:.1f} | "
                     f"{r['raw_sim_s_per_wall_s']:.1f} | {r['step_over_raw']:.2f} |")
    _atomic_write(outdir / "perf.json", json.dumps(data, indent=2))
    _atomic_write(outdir / "perf.md", "\n".join(lines) + "\n")
    return data


def _atomic_write(path: Path, text: str) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)

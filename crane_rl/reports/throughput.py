"""Throughput benchmark: simulated seconds per wall second, and scene cost over raw PyBullet stepping.

``run_benchmark`` measures, per scene at its default rates in this one process (PyBullet DIRECT
is single-threaded, so this is one core):

* ``sim_s_per_wall_s`` of ``scene.step`` (the full control step: crane kinematics, suspension
  frame forcing, damping, Bullet's substeps, measurement);
* ``raw_sim_s_per_wall_s``: ``stepSimulation`` alone on the very same multibody (the pendulum)
  for the same simulated time and substeps (no kinematics, no forcing, no measurement);
* their ratio (scene step time over raw stepping time), the Python overhead factor.

``write_perf`` adds the environments (``gym.make``, vectorised with AsyncVectorEnv) and training
throughput of PPO and SAC through ``crane-rl train``.

Each figure is the median of ``repeats`` trials after one untimed warm-up (scene and raw trials
alternate so both see the same machine load). On the shared 2-core VM single trials of the same
code vary by up to +-20%, so compare figures from one run only.
"""

from __future__ import annotations

import json
import os
import platform
import tempfile
import time
import tracemalloc
from pathlib import Path
from statistics import median

import gymnasium as gym
import numpy as np

from crane_rl.baselines.hyperparams import parse_params
from crane_rl.baselines.train_config import TrainConfig
from crane_rl.baselines.training import run_training
from crane_rl.physics.bullet import pybullet
from crane_rl.physics.scenes.ship_crane import ShipCraneScene
from crane_rl.physics.scenes.tower_crane import TowerCraneScene
from crane_rl.physics.sea.records import worst_case_motion
from crane_rl.util.atomic import write_file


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
    n = steps * scene.calls_per_step  # the stepSimulation calls of a control period
    start = time.perf_counter()
    for _ in range(n):
        client.stepSimulation()
    return time.perf_counter() - start


def env_throughput(env_id: str, steps: int) -> float:
    """Environment steps per second of one ``gym.make(env_id)`` under a constant small action."""
    env = gym.make(env_id)
    env.reset(seed=0)
    action = np.full(2, 0.01, dtype=np.float32)
    start = time.perf_counter()
    for _ in range(steps):
        *_, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    elapsed = time.perf_counter() - start
    env.close()
    return steps / elapsed


def vector_throughput(env_id: str, n_envs: int, steps: int, mode: str = "async") -> float:
    """Total environment steps per second of a Gymnasium vector env of ``n_envs`` sub-envs:
    ``mode="async"`` one process per env, ``"vector_entry_point"`` the batched NumPy backend
    (``crane_rl.envs.batched``, N sub-envs in this one process); autoresets included, the reset
    before timing is not timed."""
    envs = gym.make_vec(env_id, num_envs=n_envs, vectorization_mode=mode)
    envs.reset(seed=0)
    action = np.full((n_envs, 2), 0.01, dtype=np.float32)
    start = time.perf_counter()
    for _ in range(steps):
        envs.step(action)
    elapsed = time.perf_counter() - start
    envs.close()
    return n_envs * steps / elapsed


def batched_peak_memory(env_id: str, n_envs: int, episode_s: float) -> float:
    """Peak memory (bytes, Python and NumPy allocations, tracemalloc) of building, resetting and
    stepping a batched env of ``n_envs`` sub-envs with ``episode_s``-second sampled episodes."""
    tracemalloc.start()
    envs = gym.make_vec(env_id, num_envs=n_envs, vectorization_mode="vector_entry_point", episode_s=episode_s)
    envs.reset(seed=0)
    envs.step(np.zeros((n_envs, 2), dtype=np.float32))
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    envs.close()
    return float(peak)


def batched_comparison(
    env_ids: tuple[str, ...],
    sizes: tuple[int, ...],
    steps: int,
    memory_envs: int = 1024,
    memory_episode_s: float = 120.0,
) -> dict:
    """Side by side in this one run: the PyBullet env's steps/s and the batched backend's at each N,
    their ratio, and (ship ids) the batched env's peak memory at ``memory_envs`` sub-envs."""
    out = {}
    for env_id in env_ids:
        env_throughput(env_id, steps // 4)  # warm-up
        single = env_throughput(env_id, steps)
        rates = {str(n): vector_throughput(env_id, n, max(steps // n, 20), mode="vector_entry_point") for n in sizes}
        entry = {
            "pybullet_env_steps_per_s": single,
            "batched_steps_per_s": rates,
            "speedup": {n: r / single for n, r in rates.items()},
        }
        if memory_envs and "Ship" in env_id:
            entry["peak_memory_bytes"] = {str(memory_envs): batched_peak_memory(env_id, memory_envs, memory_episode_s)}
        out[env_id] = entry
    return out


#: Training-throughput runs: (algo, n_envs, vec_env, timesteps, extra hyperparameters). SAC learns
#: from its first step so the figure is its steady state (gradient updates included).
TRAINING_RUNS = (
    ("ppo", 1, "dummy", 4096, ()),
    ("ppo", 2, "subproc", 4096, ()),
    ("sac", 1, "dummy", 1500, ("learning_starts=0",)),
)


def training_throughput(
    algo: str, env_id: str, n_envs: int, vec_env: str, timesteps: int, params: tuple[str, ...] = ()
) -> float:
    """Environment steps per second of ``crane-rl train`` (packaged hyperparameters, no evaluation).

    ``params``: hyperparameter overrides as ``crane-rl train --params`` takes them (``KEY=VALUE``).
    """
    with tempfile.TemporaryDirectory() as tmp:
        config = TrainConfig(
            algo=algo,
            env_id=env_id,
            seed=0,
            timesteps=timesteps,
            n_envs=n_envs,
            vec_env=vec_env,
            eval_episodes=0,
            checkpoint_freq=timesteps,
            verbose=0,
            run_dir=Path(tmp) / "run",
            params=parse_params(list(params)),
        )
        return run_training(config).steps_per_s


#: The batched backend's ids and sizes (``batched_comparison``).
BATCHED_IDS = ("crane_rl/TowerCrane-v1", "crane_rl/ShipCrane-v1")
BATCHED_SIZES = (1, 16, 64, 256, 1024)


def run_benchmark(
    duration_s: float = 60.0,
    repeats: int = 5,
    vector_sizes: tuple[int, ...] = (1, 2, 4),
    training: bool = True,
    batched_sizes: tuple[int, ...] = BATCHED_SIZES,
    memory_envs: int = 1024,
) -> dict:
    """Measure every scene, env and vector size; return a JSON-able dict with the machine.

    ``batched_sizes``: the batched backend's N (empty: skip it); ``memory_envs``: the N of its
    memory figure with 120 s ship episodes (0: skip)."""
    results = {}
    for name, factory in SCENES.items():
        scene, reset, command = factory(duration_s)
        steps = int(round(duration_s / scene.control_dt))
        _time_scene(scene, reset, command, steps)  # warm-up, not timed: the first runs of a process are slower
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
    envs = {}
    for env_id, scene_name in (("crane_rl/ShipCrane-v0", "ship_crane"), ("crane_rl/TowerCrane-v0", "tower_crane")):
        steps = int(duration_s * 20)
        env_throughput(env_id, steps)  # warm-up
        rates = [env_throughput(env_id, steps) for _ in range(repeats)]
        env_rate = median(rates)
        envs[env_id] = {
            "env_steps_per_s": env_rate,
            "sim_s_per_wall_s": env_rate / 20.0,
            "env_step_over_raw": results[scene_name]["raw_sim_s_per_wall_s"] / (env_rate / 20.0),
            "vector_steps_per_s": {str(n): vector_throughput(env_id, n, steps // n) for n in vector_sizes},
        }
    trainings = []
    if training:
        for algo, n_envs, vec_env, timesteps, params in TRAINING_RUNS:
            trainings.append(
                {
                    "algo": algo,
                    "env_id": "crane_rl/ShipCrane-v0",
                    "n_envs": n_envs,
                    "vec_env": vec_env,
                    "timesteps": timesteps,
                    "params": list(params),
                    "env_steps_per_s": training_throughput(
                        algo, "crane_rl/ShipCrane-v0", n_envs, vec_env, timesteps, params
                    ),
                }
            )
    batched = batched_comparison(BATCHED_IDS, batched_sizes, int(duration_s * 20), memory_envs) if batched_sizes else {}
    return {
        "scenes": results,
        "envs": envs,
        "batched": batched,
        "training": trainings,
        "machine": machine_description(),
        "repeats": repeats,
    }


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
        "Regenerate with `crane-rl throughput` (writes this file and perf.json).",
        "",
        f"Machine: {m['platform']}, {m['processor']}, {m['cpu_count']} logical CPUs, Python {m['python']}; "
        f"{m['note']}, {data['repeats']} trials.",
        "",
        "| scene | physics Hz | control Hz | sim s / wall s (scene step) | sim s / wall s (raw stepSimulation) | step / raw |",
        "|---|---|---|---|---|---|",
    ]
    for name, r in data["scenes"].items():
        lines.append(
            f"| {name} | {r['physics_hz']:.0f} | {r['control_hz']:.0f} | {r['sim_s_per_wall_s']:.1f} | "
            f"{r['raw_sim_s_per_wall_s']:.1f} | {r['step_over_raw']:.2f} |"
        )
    lines += [
        "",
        "Environments at their default rates (physics 240 Hz, control 20 Hz); `env step / raw` is the wall",
        "time of an env step over raw stepSimulation of the same multibody for the same simulated time.",
        "",
        "| env | env steps/s | sim s / wall s | env step / raw | "
        + " | ".join(f"AsyncVectorEnv n={n} steps/s" for n in next(iter(data["envs"].values()))["vector_steps_per_s"])
        + " |",
        "|---|---|---|---|" + "---|" * len(next(iter(data["envs"].values()))["vector_steps_per_s"]),
    ]
    for env_id, r in data["envs"].items():
        vec = " | ".join(f"{v:.0f}" for v in r["vector_steps_per_s"].values())
        lines.append(
            f"| {env_id} | {r['env_steps_per_s']:.0f} | {r['sim_s_per_wall_s']:.1f} | "
            f"{r['env_step_over_raw']:.2f} | {vec} |"
        )
    if data["training"]:
        lines += [
            "",
            "Training throughput (`crane-rl train`, packaged hyperparameters, torch on 1 thread, no evaluation):",
            "",
            "| algo | env | n_envs | vec env | timesteps | env steps/s |",
            "|---|---|---|---|---|---|",
        ]
        for r in data["training"]:
            extra = f" ({', '.join(r['params'])})" if r["params"] else ""
            lines.append(
                f"| {r['algo']}{extra} | {r['env_id']} | {r['n_envs']} | {r['vec_env']} | {r['timesteps']} | "
                f"{r['env_steps_per_s']:.0f} |"
            )
    if data["batched"]:
        sizes = list(next(iter(data["batched"].values()))["batched_steps_per_s"])
        lines += [
            "",
            'Batched NumPy backend (`gym.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point")`, one',
            "process, one core) against the PyBullet env in the same run; env steps/s (speed-up over PyBullet):",
            "",
            "| env | PyBullet env steps/s | " + " | ".join(f"batched N={n}" for n in sizes) + " | peak memory |",
            "|---|---|" + "---|" * len(sizes) + "---|",
        ]
        for env_id, r in data["batched"].items():
            cells = " | ".join(f"{r['batched_steps_per_s'][n]:.0f} ({r['speedup'][n]:.1f}x)" for n in sizes)
            memory = ", ".join(
                f"{v / 2**30:.2f} GiB at N={n}, 120 s" for n, v in r.get("peak_memory_bytes", {}).items()
            )
            lines.append(f"| {env_id} | {r['pybullet_env_steps_per_s']:.0f} | {cells} | {memory or '-'} |")
    write_file(outdir / "perf.json", json.dumps(data, indent=2))
    write_file(outdir / "perf.md", "\n".join(lines) + "\n")
    return data

"""Learning curves: ``crane-rl curves`` plots every training run's validation return beside the references.

Usage::

    crane-rl curves [--runs runs] [--out results/learning_curves]

Reads the ``evaluations.npz`` that ``crane-rl train`` writes in each run folder
(:func:`crane_rl.baselines.runfiles.default_run_dir`: ``runs/<algo>[-residual]/<EnvName>/seed<N>/``;
SB3's EvalCallback log: the return of each validation episode at each evaluation) and draws one
figure per env with one line per run. Training validates on the first N scenarios of the env's
frozen val suite (:func:`crane_rl.baselines.training_envs.eval_scenarios`), so the zero, DPF and
tuned DPF references are run here on exactly those N pinned episodes (dotted, dashed, dash-dot).

The curves are the **return** (the shaped training reward summed over an episode), not the
benchmark's score: the log holds one number per episode, and the score needs each episode's RMS
sway and tracking error. The axis says so. A run trained with ``env_kwargs`` (e.g. a shorter
``episode_s``) is drawn against references on the benchmark env and is flagged in the legend.

Writes ``<out>/<EnvName>.png`` and ``<out>/final_val_return.csv`` (last and best evaluation of each
run, and the references). Refuses (exit status 2, nothing written) when it finds no run.
"""

from __future__ import annotations

import argparse
import io
import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pandas as pd
import yaml

from crane_rl.baselines import make_policy
from crane_rl.baselines.training_envs import eval_scenarios
from crane_rl.evaluation.evaluate import run_episode
from crane_rl.scoring.versions import metric_module
from crane_rl.util.atomic import write_files
from crane_rl.util.commands import add_command

__all__ = ["REFERENCE_STYLES", "add_curves_parser", "find_runs", "learning_curves", "reference_returns"]

#: the references drawn beside the runs, with their line styles
REFERENCE_STYLES = {"zero": ":", "dpf": "--", "dpf-tuned": "-."}


def find_runs(runs_root: Path) -> dict[str, list[Path]]:
    """``evaluations.npz`` of every run under ``runs_root/<entry>/<EnvName>/seed<N>/``, by env id."""
    by_env: dict[str, list[Path]] = {}
    for path in sorted(Path(runs_root).glob("*/*/seed*/evaluations.npz")):
        by_env.setdefault(f"crane_rl/{path.parts[-3]}", []).append(path)
    return by_env


def reference_returns(env_id: str, n_episodes: int) -> dict[str, float]:
    """Mean return of each reference over the first ``n_episodes`` validation episodes of ``env_id``."""
    metrics = metric_module(env_id)
    env = gym.make(env_id)
    try:
        out = {}
        for name in REFERENCE_STYLES:
            policy = make_policy(name, env)
            returns = [
                run_episode(env, policy, reset["options"]["scenario"], reset["seed"], name, metrics)["episode_return"]
                for reset in eval_scenarios(env_id, n_episodes)
            ]
            out[name] = float(np.mean(returns))
        return out
    finally:
        env.close()


def _run_info(run_dir: Path) -> tuple[dict, str | None]:
    config = yaml.safe_load((run_dir / "config.yaml").read_text()) if (run_dir / "config.yaml").is_file() else {}
    prov = run_dir / "provenance.json"
    commit = json.loads(prov.read_text()).get("git_commit") if prov.is_file() else None
    return config or {}, commit


def learning_curves(runs_root: Path = Path("runs"), out_dir: Path = Path("results/learning_curves")) -> pd.DataFrame:
    """Plot and tabulate every run's validation curve (module docstring); returns the table."""
    by_env = find_runs(runs_root)
    if not by_env:
        raise FileNotFoundError(
            f"no training runs under {runs_root}/: expected <algo>[-residual]/<EnvName>/seed<N>/evaluations.npz "
            "as crane-rl train writes them (a run with --eval-episodes 0 has none); nothing was written"
        )
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows: list[dict] = []
    files: dict[str, bytes | str] = {}
    for env_id, paths in by_env.items():
        fig, ax = plt.subplots(figsize=(8, 4.5))
        entries = sorted({p.parts[-4] for p in paths})
        n_episodes = 0
        labelled: set[str] = set()
        for path in paths:
            with np.load(path) as data:
                timesteps, mean = data["timesteps"], data["results"].mean(axis=1)
                n_episodes = max(n_episodes, data["results"].shape[1])
            entry, seed = path.parts[-4], path.parts[-2]
            config, commit = _run_info(path.parent)
            flag = " (env_kwargs)" if config.get("env_kwargs") else ""
            label = None if entry in labelled else entry + flag  # one legend line per entry
            labelled.add(entry)
            ax.plot(timesteps, mean, color=f"C{entries.index(entry)}", marker=".", label=label)
            rows.append(
                {
                    "env_id": env_id,
                    "entry": entry,
                    "seed": seed,
                    "timesteps": int(timesteps[-1]),
                    "final_val_return": float(mean[-1]),
                    "best_val_return": float(mean.max()),
                    "env_kwargs": json.dumps(config.get("env_kwargs") or {}),
                    "git_commit": commit,
                }
            )
        for name, value in reference_returns(env_id, n_episodes).items():
            ax.axhline(value, ls=REFERENCE_STYLES[name], color="k", lw=1.2, label=f"{name} (same val episodes)")
            rows.append(
                {
                    "env_id": env_id,
                    "entry": name,
                    "seed": "-",
                    "timesteps": 0,
                    "final_val_return": value,
                    "best_val_return": value,
                    "env_kwargs": "{}",
                    "git_commit": None,
                }
            )
        ax.set_xlabel("environment steps")
        ax.set_ylabel(f"mean return, {n_episodes} val episodes\n(training reward, not the benchmark score)")
        ax.set_yscale("symlog", linthresh=1.0)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        ax.set_title(f"{env_id}: validation return during training (higher is better)")
        fig.tight_layout()
        png = io.BytesIO()
        fig.savefig(png, format="png", dpi=110)
        files[f"{env_id.split('/')[-1]}.png"] = png.getvalue()
        plt.close(fig)
    table = pd.DataFrame(rows)
    files["final_val_return.csv"] = table.to_csv(index=False)
    write_files([(Path(out_dir) / name, data) for name, data in files.items()])
    return table


def add_curves_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``crane-rl curves`` (``set_defaults(func=...)``; the func returns an exit code)."""
    p = add_command(
        subparsers, "curves", help="plot the training runs' validation curves beside the references", doc=__doc__
    )
    p.add_argument("--runs", default="runs", help="root of the crane-rl train run folders")
    p.add_argument("--out", default="results/learning_curves", help="where the PNGs and the CSV go")
    p.set_defaults(func=_run_cli)
    return p


def _run_cli(args: argparse.Namespace) -> int:
    table = learning_curves(Path(args.runs), Path(args.out))
    print(table.to_string(index=False))
    print(f"wrote {args.out}/")
    return 0

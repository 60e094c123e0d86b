"""Learning curves: ``crane-rl curves`` plots every training run's validation curve beside the references.

Usage::

    crane-rl curves [--runs runs ...] [--out results/learning_curves]

Reads the run folders ``crane-rl train`` writes (``runs/<algo>[-residual]/<EnvName>/seed<N>/``, or
any folder below ``--runs`` holding a run, e.g. a sweep's) and the campaign's committed records
(``results/campaign/<entry>/seed<N>/``):

- **v1-score runs** (the default on the v1 ids): ``scores.csv``
  (:mod:`crane_rl.baselines.score_log`), the IQM benchmark-v1 score of the deterministic policy
  on the env's val suite at every validation. One figure per env, the score against env steps and
  against the training's wall-clock seconds, one line per run; horizontal lines at the zero policy
  (0, dotted), DPF (1, dashed) and tuned DPF (its IQM score on the same val scenarios, computed
  here with the same scorer, dash-dot). Table ``final_val_score.csv``: last and best score of each
  run, its steps and wall seconds, and the references.
- **return runs** (v0; ``--selection return``): SB3's ``evaluations.npz``, the mean validation
  **return** (the shaped training reward, not the benchmark's score; the axis says so) against env
  steps, beside the references' returns on the same pinned episodes. Table ``final_val_return.csv``.

A run trained with ``env_kwargs`` (e.g. another ``action_mode``) is flagged in the legend.
Writes ``<out>/<EnvName>.png`` and the tables; refuses (exit status 2, nothing written) when it
finds no run.
"""

from __future__ import annotations

import argparse
import io
import json
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pandas as pd
import yaml

from crane_rl.baselines import make_policy
from crane_rl.baselines.score_log import SCORE_LOG, read_scores
from crane_rl.baselines.suite_score import SuiteScorer
from crane_rl.baselines.training_envs import eval_scenarios, val_suite
from crane_rl.evaluation.evaluate import run_episode
from crane_rl.scoring.versions import metric_module
from crane_rl.util.atomic import write_files
from crane_rl.util.commands import add_command

__all__ = [
    "REFERENCE_STYLES",
    "add_curves_parser",
    "find_runs",
    "learning_curves",
    "reference_returns",
    "reference_scores",
]

#: the references drawn beside the runs, with their line styles
REFERENCE_STYLES = {"zero": ":", "dpf": "--", "dpf-tuned": "-."}


def find_runs(*roots: Path) -> dict[str, list[Path]]:
    """Folders ``seed<N>/`` below any of ``roots`` with a validation log (``scores.csv`` or
    ``evaluations.npz``), by env id.

    Two layouts are read: a run folder as ``crane-rl train`` writes it (``<algo>/<EnvName>/seed<N>/``)
    and a committed campaign record (``results/campaign/<entry>/seed<N>/``: the run's ``scores.csv``
    and ``config.yaml`` only), so a fresh checkout redraws every entry's curve. The env is the
    ``env_id`` of the folder's ``config.yaml``, else its parent folder's name; a folder naming neither
    a registered env is left out with a warning (a half-written or foreign ``config.yaml``)."""
    by_env: dict[str, list[Path]] = {}
    found = {
        p.parent for root in roots for name in (SCORE_LOG, "evaluations.npz") for p in Path(root).rglob(f"seed*/{name}")
    }
    for run_dir in sorted(found):
        env_id = _env_id(run_dir)
        if env_id is None:
            print(f"crane-rl curves: skipping {run_dir}: its config.yaml names no registered env", file=sys.stderr)
            continue
        by_env.setdefault(env_id, []).append(run_dir)
    return by_env


def _env_id(run_dir: Path) -> str | None:
    """The run's env id: its config's ``env_id``, else ``crane_rl/<parent folder>``; None when neither
    is registered."""
    config, _ = _run_info(run_dir)
    for candidate in (config.get("env_id"), f"crane_rl/{run_dir.parts[-2]}"):
        if isinstance(candidate, str) and candidate in gym.registry:
            return candidate
    return None


def reference_scores(env_id: str, n_episodes: int | None) -> dict[str, float]:
    """IQM v1 score of each reference on the first ``n_episodes`` scenarios of ``env_id``'s val suite
    (zero 0 and DPF 1 by construction, tuned DPF measured): the runs' scorer, the runs' scenarios."""
    scorer = SuiteScorer(val_suite(env_id), n_episodes=n_episodes)
    env = scorer.make_env()
    try:
        return {name: scorer.score(make_policy(name, env), env).iqm_score for name in REFERENCE_STYLES}
    finally:
        env.close()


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
    """The run's ``config.yaml`` (empty when missing or unreadable) and its provenance's git commit."""
    try:
        config = yaml.safe_load((run_dir / "config.yaml").read_text())
    except (OSError, yaml.YAMLError):
        config = None
    try:
        commit = json.loads((run_dir / "provenance.json").read_text()).get("git_commit")
    except (OSError, ValueError, AttributeError):
        commit = None  # a campaign record keeps no provenance
    return config if isinstance(config, dict) else {}, commit


def _entry(run_dir: Path) -> str:
    """The curve's entry: a sweep job's sweep and algo folder (two sweeps share algo folders such as
    ``ppo-residual``); else the algo folder of a run folder (``<algo>/<EnvName>/seed<N>``) or the
    entry folder of a campaign record (``<entry>/seed<N>``). An unreadable ``job.json`` falls back
    to the folders."""
    try:
        sweep = json.loads((run_dir / "job.json").read_text()).get("sweep")
    except (OSError, ValueError, AttributeError):
        sweep = None
    if isinstance(sweep, str) and sweep:
        return f"{sweep} ({run_dir.parts[-3]})"
    env_folder = (_env_id(run_dir) or "").split("/")[-1]
    return run_dir.parts[-3] if run_dir.parts[-2] == env_folder else run_dir.parts[-2]


def _label(entry: str, config: dict, labelled: set[str]) -> str | None:
    """One legend line per entry, flagged when the run changed the env."""
    if entry in labelled:
        return None
    labelled.add(entry)
    return entry + (f" {json.dumps(config['env_kwargs'])}" if config.get("env_kwargs") else "")


def _entry_style(index: int) -> dict:
    """The line style of the ``index``-th entry: matplotlib's ten colours, then the same colours with
    another marker, so that no two of up to thirty entries look alike (a campaign plot holds a dozen)."""
    return {"color": f"C{index % 10}", "marker": ".x^"[index // 10 % 3]}


def _score_figure(plt, env_id: str, run_dirs: list[Path], rows: list[dict]):
    """The v1-score curves of one env against env steps and wall-clock seconds."""
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5), sharey=True)
    entries = sorted({_entry(d) for d in run_dirs})
    labelled: set[str] = set()
    n_episodes = 0
    for run_dir in run_dirs:
        log = read_scores(run_dir / SCORE_LOG)
        if not log:
            continue
        entry, seed = _entry(run_dir), run_dir.parts[-1]
        config, commit = _run_info(run_dir)
        n_episodes = max(n_episodes, log[-1].episodes)
        label = _label(entry, config, labelled)
        score = [r.iqm_score for r in log]
        for ax, x in zip(axes, ([r.env_steps for r in log], [r.wall_s for r in log])):
            ax.plot(x, score, label=label, **_entry_style(entries.index(entry)))
        best = max(log, key=lambda r: r.iqm_score)
        rows.append(
            {
                "env_id": env_id,
                "entry": entry,
                "seed": seed,
                "env_steps": log[-1].env_steps,
                "wall_s": log[-1].wall_s,
                "final_val_score": log[-1].iqm_score,
                "best_val_score": best.iqm_score,
                "best_at_steps": best.env_steps,
                "episodes": log[-1].episodes,
                "env_kwargs": json.dumps(config.get("env_kwargs") or {}),
                "git_commit": commit,
            }
        )
    suite = val_suite(env_id).name
    references = reference_scores(env_id, n_episodes)
    for name, value in references.items():
        for ax in axes:
            ax.axhline(value, ls=REFERENCE_STYLES[name], color="k", lw=1.2, label=f"{name} ({value:.3f})")
        rows.append(
            {"env_id": env_id, "entry": name, "seed": "-", "env_steps": 0, "wall_s": 0.0, "final_val_score": value,
             "best_val_score": value, "best_at_steps": 0, "episodes": n_episodes, "env_kwargs": "{}",
             "git_commit": None}
        )  # fmt: skip
    axes[0].set_xlabel("environment steps")
    axes[1].set_xlabel("training wall-clock seconds (validation included)")
    axes[0].set_ylabel(f"IQM v1 score, {n_episodes} scenarios of {suite}\n(0 = operator only, 1 = DPF)")
    low, high = axes[0].get_ylim()
    axes[0].set_ylim(low, max(high, max(references.values()) + 0.05 * (high - low)))  # every line in view
    for ax in axes:
        ax.grid(alpha=0.3)
    # below the figure, not on the curves (the saved image grows to hold it: bbox_inches="tight")
    fig.legend(*axes[1].get_legend_handles_labels(), loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=2, fontsize=8)
    fig.suptitle(f"{env_id}: benchmark v1 validation score during training (higher is better)")
    return fig


def _return_figure(plt, env_id: str, run_dirs: list[Path], rows: list[dict]):
    """The validation-return curves (return selection, v0) of one env."""
    fig, ax = plt.subplots(figsize=(8, 4.5))
    entries = sorted({_entry(d) for d in run_dirs})
    n_episodes = 0
    labelled: set[str] = set()
    for run_dir in run_dirs:
        with np.load(run_dir / "evaluations.npz") as data:
            timesteps, mean = data["timesteps"], data["results"].mean(axis=1)
            n_episodes = max(n_episodes, data["results"].shape[1])
        entry, seed = _entry(run_dir), run_dir.parts[-1]
        config, commit = _run_info(run_dir)
        label = _label(entry, config, labelled)
        ax.plot(timesteps, mean, label=label, **_entry_style(entries.index(entry)))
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
            {"env_id": env_id, "entry": name, "seed": "-", "timesteps": 0, "final_val_return": value,
             "best_val_return": value, "env_kwargs": "{}", "git_commit": None}
        )  # fmt: skip
    ax.set_xlabel("environment steps")
    ax.set_ylabel(f"mean return, {n_episodes} val episodes\n(training reward, not the benchmark score)")
    ax.set_yscale("symlog", linthresh=1.0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"{env_id}: validation return during training (higher is better)")
    return fig


def learning_curves(
    runs_roots: Path | list[Path] = Path("runs"), out_dir: Path = Path("results/learning_curves")
) -> pd.DataFrame:
    """Plot and tabulate every run's validation curve below ``runs_roots`` (module docstring); returns
    the table (the score table when there are v1-score runs, else the return table)."""
    roots = [runs_roots] if isinstance(runs_roots, (str, Path)) else list(runs_roots)
    by_env = find_runs(*roots)
    if not by_env:
        raise FileNotFoundError(
            f"no training runs under {', '.join(f'{r}/' for r in roots)}: expected <algo>[-residual]/<EnvName>/seed<N>/ with scores.csv "
            "or evaluations.npz as crane-rl train writes them, or a campaign record <entry>/seed<N>/ (a run with --eval-episodes 0 has none); "
            "nothing was written"
        )
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tables: dict[str, list[dict]] = {"score": [], "return": []}
    files: dict[str, bytes | str] = {}
    for env_id, run_dirs in by_env.items():
        scored = [d for d in run_dirs if (d / SCORE_LOG).is_file()]
        kind, dirs = ("score", scored) if scored else ("return", run_dirs)
        figure = _score_figure if kind == "score" else _return_figure
        fig = figure(plt, env_id, dirs, tables[kind])
        fig.tight_layout()
        png = io.BytesIO()
        fig.savefig(png, format="png", dpi=110, bbox_inches="tight")
        files[f"{env_id.split('/')[-1]}.png"] = png.getvalue()
        plt.close(fig)
    frames = {kind: pd.DataFrame(rows) for kind, rows in tables.items() if rows}
    for kind, frame in frames.items():
        files[f"final_val_{kind}.csv"] = frame.to_csv(index=False)
    write_files([(Path(out_dir) / name, data) for name, data in files.items()])
    return frames.get("score", frames.get("return"))


def add_curves_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``crane-rl curves`` (``set_defaults(func=...)``; the func returns an exit code)."""
    p = add_command(
        subparsers, "curves", help="plot the training runs' validation curves beside the references", doc=__doc__
    )
    p.add_argument(
        "--runs",
        nargs="+",
        default=["runs"],
        help="roots of the crane-rl train run folders or of committed campaign records (results/campaign/<entry>)",
    )
    p.add_argument("--out", default="results/learning_curves", help="where the PNGs and the CSV go")
    p.set_defaults(func=_run_cli)
    return p


def _run_cli(args: argparse.Namespace) -> int:
    table = learning_curves([Path(r) for r in args.runs], Path(args.out))
    print(table.to_string(index=False))
    print(f"wrote {args.out}/")
    return 0

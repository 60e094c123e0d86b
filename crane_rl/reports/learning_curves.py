"""Learning curves: ``crane-rl curves`` plots every training run's validation return.

Reads the ``evaluations.npz`` that ``crane-rl train`` writes in each run folder
(``runs/<entry>/<crane>/seed<N>/``: mean return over the val-suite episodes at each evaluation)
and draws one panel per crane with one line per run, beside the zero and DPF references on the
same val episodes (from ``crane-rl evaluate zero|dpf --suite <crane>_val``). Writes
``results/v0/learning_curves/<crane>.png`` and ``final_val_return.csv`` (last evaluation of each
run against the references).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import pandas as pd

from crane_rl.envs.cranes import CRANES


def _reference_returns(eval_root: Path, suite: str, n_episodes: int) -> dict[str, float]:
    """Mean return of zero / dpf over the first ``n_episodes`` of the val suite (as the callback)."""
    refs = {}
    for name in ("zero", "dpf", "dpf-tuned"):
        path = eval_root / suite / f"{name}.csv"
        if path.is_file():
            table = pd.read_csv(path)
            refs[name] = float(table["episode_return"].iloc[:n_episodes].mean())
    return refs


def learning_curves(
    runs_root: Path = Path("runs"),
    eval_root: Path = Path("results/v0/eval"),
    out_dir: Path = Path("results/v0/learning_curves"),
) -> pd.DataFrame:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir.mkdir(parents=True, exist_ok=True)
    rows = []
    for crane, spec in CRANES.items():
        suite = spec.suites_for(0).val
        runs = sorted(Path(runs_root).glob(f"*/{crane}/seed*/evaluations.npz"))
        if not runs:
            continue
        fig, ax = plt.subplots(figsize=(8, 4.5))
        n_episodes = 0
        for path in runs:
            data = np.load(path)
            entry, seed = path.parts[-4], path.parts[-2]
            mean = data["results"].mean(axis=1)
            n_episodes = data["results"].shape[1]
            color = f"C{sorted({p.parts[-4] for p in runs}).index(entry)}"
            ax.plot(data["timesteps"], mean, color=color, alpha=0.8, label=entry if seed == "seed0" else None)
            config = (
                json.loads((path.parent / "provenance.json").read_text())
                if (path.parent / "provenance.json").is_file()
                else {}
            )
            rows.append(
                {
                    "crane": crane,
                    "entry": entry,
                    "seed": seed,
                    "timesteps": int(data["timesteps"][-1]),
                    "final_val_return": float(mean[-1]),
                    "best_val_return": float(mean.max()),
                    "git_commit": config.get("git_commit"),
                }
            )
        for name, value in _reference_returns(Path(eval_root), suite, n_episodes).items():
            ax.axhline(value, ls="--", color="k" if name == "dpf" else "0.6", lw=1, label=f"{name} (val)")
            rows.append(
                {
                    "crane": crane,
                    "entry": name,
                    "seed": "-",
                    "timesteps": 0,
                    "final_val_return": value,
                    "best_val_return": value,
                    "git_commit": None,
                }
            )
        ax.set_xlabel("environment steps")
        ax.set_ylabel(f"mean return on {n_episodes} {suite} episodes")
        ax.set_yscale("symlog", linthresh=1.0)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        ax.set_title(f"{crane} crane: validation return during training (higher is better)")
        fig.tight_layout()
        fig.savefig(out_dir / f"{crane}.png", dpi=110)
        plt.close(fig)
    table = pd.DataFrame(rows)
    table.to_csv(out_dir / "final_val_return.csv", index=False)
    return table


def add_curves_parser(subparsers) -> None:
    p = subparsers.add_parser("curves", help="plot the training runs' validation curves beside zero and DPF")
    p.add_argument("--runs", default="runs")
    p.add_argument("--eval", default="results/v0/eval")
    p.add_argument("--out", default="results/v0/learning_curves")
    p.set_defaults(func=_run_cli)


def _run_cli(args: argparse.Namespace) -> int:
    table = learning_curves(Path(args.runs), Path(args.eval), Path(args.out))
    print(table.to_string(index=False))
    return 0

"""Re-check an Optuna study's best trials on other training seeds, beside the packaged hyperparameters.

    python tools/recheck_trials.py STUDY_DIR [--top 3] [--seeds 1 2] [--out DIR]

A ``crane-rl tune`` trial's value is the best val score of one training seed (the study's
``--seed``) at a reduced budget, the maximum over a study's trials of such single-seed values is
optimistic: part of the best trial's lead is its seed's luck. Before a winner replaces the packaged
rl-zoo3 entry it is re-trained here on other seeds with the trial's exact settings (its ``config.yaml``
``cli`` section: hyperparameters, residual scale, budget, validation), and so is the packaged entry
(the same settings with the packaged hyperparameters and the default residual scale): the table
gives each candidate's best val score per seed and their mean. Still the val suite: a re-check of the
selection's luck, not a held-out score. Finished runs of the same settings are kept, so a re-run resumes.
"""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from crane_rl.baselines.score_log import SCORE_LOG, read_scores
from crane_rl.baselines.train_config import TrainConfig
from crane_rl.baselines.training import train

PACKAGED = "packaged"


def candidates(study_dir: Path, top: int) -> dict[str, dict]:
    """The ``top`` complete trials by value and the packaged entry, as ``TrainConfig`` fields."""
    trials = pd.read_csv(study_dir / "trials.csv")
    best = trials[trials.state == "COMPLETE"].nlargest(top, "value")
    if best.empty:
        raise SystemExit(f"{study_dir}/trials.csv has no complete trial")
    out = {f"trial{n}": _cli(study_dir / "trials" / str(n)) for n in best.number}
    first = next(iter(out.values()))
    out[PACKAGED] = {**first, "hyperparams": None, "params": {}, "residual_scale": TrainConfig.residual_scale}
    return out


def _cli(trial_dir: Path) -> dict:
    config = yaml.safe_load((trial_dir / "config.yaml").read_text())
    return dict(config["cli"])


def best_score(run_dir: Path) -> float:
    """The run's best val score after the start (the model selection's, as the study's objective)."""
    scores = [r.iqm_score for r in read_scores(run_dir / SCORE_LOG) if r.env_steps > 0]
    if not scores:
        raise ValueError(f"{run_dir / SCORE_LOG}: no validation after the start")
    return max(scores)


def finished(run_dir: Path, config: TrainConfig) -> bool:
    """Whether ``run_dir`` holds a finished run of exactly ``config`` (``model.zip`` is written last,
    ``config.yaml`` first): a killed run, or one of other settings left in the folder, is retrained."""
    try:
        recorded = yaml.safe_load((run_dir / "config.yaml").read_text())["cli"]
    except (OSError, yaml.YAMLError, KeyError, TypeError):
        return False
    return (run_dir / "model.zip").is_file() and recorded == config.to_dict()


def recheck(study_dir: Path, top: int, seeds: list[int], out: Path) -> pd.DataFrame:
    rows = []
    for name, cli in candidates(study_dir, top).items():
        for seed in seeds:
            run_dir = out / name / f"seed{seed}"
            config = TrainConfig.from_dict(
                {**cli, "seed": seed, "run_dir": str(run_dir), "resume": False, "verbose": 0}
            )
            if not finished(run_dir, config):
                shutil.rmtree(run_dir, ignore_errors=True)  # its budget is one checkpoint: nothing to resume
                train(config)
            rows.append({"candidate": name, "seed": seed, "best_val_score": best_score(run_dir)})
            print(f"{name} seed {seed}: {rows[-1]['best_val_score']:.4f}", flush=True)
    return pd.DataFrame(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study_dir", type=Path)
    parser.add_argument("--top", type=int, default=3)
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--out", type=Path, default=None, help="default: STUDY_DIR/recheck")
    args = parser.parse_args()
    table = recheck(args.study_dir, args.top, args.seeds, args.out or args.study_dir / "recheck")
    summary = table.groupby("candidate", sort=False).best_val_score.agg(["mean", "min", "max", "count"])
    print("| candidate | mean best val score | min | max | seeds |\n|---|---|---|---|---|")
    for name, r in summary.iterrows():
        print(f"| {name} | {r['mean']:.4f} | {r['min']:.4f} | {r['max']:.4f} | {int(r['count'])} |")
    print(f"spread of the packaged entry's seeds: {np.ptp(table[table.candidate == PACKAGED].best_val_score):.4f}")


if __name__ == "__main__":
    main()

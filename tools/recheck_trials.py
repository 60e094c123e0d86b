"""Re-check an Optuna study's best trials on other training seeds, beside the packaged hyperparameters.

    python tools/recheck_trials.py STUDY_DIR [--top 3] [--seeds 1 2] [--reference-hyperparams FILE]
        [--reference-action-repeat K] [--out DIR]

A ``crane-rl tune`` trial's value is the val score (its best, or its tail) of one training seed (the
study's ``--seed``) at a reduced budget, the maximum over a study's trials of such single-seed values is
optimistic: part of the best trial's lead is its seed's luck. Before a winner replaces the packaged
rl-zoo3 entry it is re-trained here on other seeds with the trial's exact settings (its ``config.yaml``
``cli`` section: hyperparameters, residual scale, budget, validation), and so is the packaged entry
(the same settings with the packaged hyperparameters, the default residual scale and one decision per env
step, or ``--reference-action-repeat K``'s hold where the study sampled the hold), or the study's own
base (``--reference-hyperparams``, the study's ``--hyperparams`` file) where the study did not start from the
packaged entry. The table gives each candidate's best val score and tail score per seed and their means:
the tail (``crane_rl.evaluation.tune.objective.tail_mean_score``, the mean of the validations from half
the budget on) is what a study run with ``--objective tail`` ranked by. Still the val suite: a re-check of
the selection's luck, not a held-out score. Finished runs of the same settings are kept, so a re-run resumes.
"""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

import pandas as pd
import yaml

from crane_rl.baselines.score_log import SCORE_LOG, read_scores
from crane_rl.baselines.train_config import TrainConfig
from crane_rl.baselines.training import train
from crane_rl.evaluation.tune.objective import tail_mean_score

PACKAGED = "packaged"


def candidates(
    study_dir: Path, top: int, reference_hyperparams: Path | None = None, reference_action_repeat: int = 1
) -> dict[str, dict]:
    """The ``top`` complete trials by value and the reference, as ``TrainConfig`` fields: the packaged
    entry, or the rl-zoo3 file ``reference_hyperparams`` (named by its stem)."""
    trials = pd.read_csv(study_dir / "trials.csv")
    best = trials[trials.state == "COMPLETE"].nlargest(top, "value")
    if best.empty:
        raise SystemExit(f"{study_dir}/trials.csv has no complete trial")
    out = {f"trial{n}": _cli(study_dir / "trials" / str(n)) for n in best.number}
    first = next(iter(out.values()))
    reference = {
        **first,
        "params": {},
        "residual_scale": TrainConfig.residual_scale,
        "action_repeat": reference_action_repeat,
    }
    if reference_hyperparams is None:
        out[PACKAGED] = {**reference, "hyperparams": None}
    else:
        if not reference_hyperparams.is_file():
            raise SystemExit(f"--reference-hyperparams {reference_hyperparams}: no such file")
        if reference_hyperparams.stem in out or reference_hyperparams.stem == PACKAGED:
            raise SystemExit(
                f"--reference-hyperparams {reference_hyperparams}: its stem names a candidate; rename the file"
            )
        out[reference_hyperparams.stem] = {**reference, "hyperparams": str(reference_hyperparams)}
    return out


def _cli(trial_dir: Path) -> dict:
    """A trial's ``cli`` section; a missing, corrupt or foreign ``config.yaml`` stops with its path."""
    path = trial_dir / "config.yaml"
    try:
        return dict(yaml.safe_load(path.read_text())["cli"])
    except (OSError, yaml.YAMLError, KeyError, TypeError, ValueError) as error:
        raise SystemExit(f"{path}: not a crane-rl tune trial's config ({error})") from error


def best_score(run_dir: Path) -> float:
    """The run's best val score after the start (the model selection's; a `best` study's objective)."""
    scores = [r.iqm_score for r in read_scores(run_dir / SCORE_LOG) if r.env_steps > 0]
    if not scores:
        raise ValueError(f"{run_dir / SCORE_LOG}: no validation after the start")
    return max(scores)


def finished(run_dir: Path, config: TrainConfig) -> bool:
    """Whether ``run_dir`` holds a finished run of exactly ``config`` (``model.zip`` is written last,
    ``config.yaml`` first): a killed run, or one of other settings left in the folder, is retrained. The
    record is read back as a TrainConfig, so a run recorded before a field existed (``action_repeat``)
    compares with that field's default."""
    try:
        recorded = yaml.safe_load((run_dir / "config.yaml").read_text())["cli"]
        recorded = TrainConfig.from_dict(recorded).to_dict()
    except (OSError, yaml.YAMLError, KeyError, TypeError, ValueError):
        return False
    return (run_dir / "model.zip").is_file() and recorded == config.to_dict()


def recheck(
    study_dir: Path,
    top: int,
    seeds: list[int],
    out: Path,
    reference_hyperparams: Path | None = None,
    reference_action_repeat: int = 1,
) -> pd.DataFrame:
    rows = []
    for name, cli in candidates(study_dir, top, reference_hyperparams, reference_action_repeat).items():
        for seed in seeds:
            run_dir = out / name / f"seed{seed}"
            config = TrainConfig.from_dict(
                {**cli, "seed": seed, "run_dir": str(run_dir), "resume": False, "verbose": 0}
            )
            if not finished(run_dir, config):
                shutil.rmtree(run_dir, ignore_errors=True)  # its budget is one checkpoint: nothing to resume
                train(config)
            best, tail = best_score(run_dir), tail_mean_score(run_dir, config.timesteps)
            rows.append({"candidate": name, "seed": seed, "best_val_score": best, "tail_val_score": tail})
            print(f"{name} seed {seed}: best {best:.4f}, tail {tail:.4f}", flush=True)
    return pd.DataFrame(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study_dir", type=Path)
    parser.add_argument("--top", type=int, default=3)
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    parser.add_argument(
        "--reference-hyperparams", type=Path, default=None,
        help="the reference's rl-zoo3 file (the study's --hyperparams base); default: the packaged entry",
    )  # fmt: skip
    parser.add_argument(
        "--reference-action-repeat", type=int, default=1, help="env steps per decision of the reference (default 1)"
    )
    parser.add_argument("--out", type=Path, default=None, help="default: STUDY_DIR/recheck")
    args = parser.parse_args()
    out = args.out or args.study_dir / "recheck"
    table = recheck(args.study_dir, args.top, args.seeds, out, args.reference_hyperparams, args.reference_action_repeat)
    print(summary_table(table))


def summary_table(table: pd.DataFrame) -> str:
    """Per candidate, in the order trained (the reference last): the mean, min and max over seeds of the
    best and the tail val scores, as Markdown."""
    lines = [
        "| candidate | mean best val score | min | max | mean tail val score | min | max | seeds |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, runs in table.groupby("candidate", sort=False):
        best, tail = runs.best_val_score, runs.tail_val_score
        lines.append(
            f"| {name} | {best.mean():.4f} | {best.min():.4f} | {best.max():.4f} "
            f"| {tail.mean():.4f} | {tail.min():.4f} | {tail.max():.4f} | {len(runs)} |"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    main()

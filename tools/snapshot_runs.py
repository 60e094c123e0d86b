"""Save the resumable state of a sweep's unfinished seeds, to carry a campaign across sessions.

    python tools/snapshot_runs.py runs/campaign/tower_scratch_sac_held [MORE_OUT ...] \\
        [--dest results/campaign/in_progress]

A session's machine does not survive it, and ``runs/`` is git-ignored (results/campaign/PLAN.md,
"Across sessions"). For every seed folder ``<out>/<label>/<Env>/seed<N>`` that has not finished (no
``done.json``), this copies what ``crane-rl sweep`` needs to resume it from its newest checkpoint to
``<dest>/<out name>/<label>/<Env>/seed<N>``: ``config.yaml``, ``job.json``, ``provenance.json``,
``scores.csv``, ``best/``, and the newest ``checkpoints/model_{T}_steps.zip`` with its companions
(``vecnormalize_{T}_steps.pkl``; for SAC ``replay_buffer_{T}_steps.pkl``). Left out: TensorBoard logs,
older checkpoints, the worker's lock and log. Each seed's copy is assembled beside its destination and
renamed into place, so an earlier snapshot is replaced whole or not at all. A seed without a checkpoint
is skipped (it would start over anyway); a finished seed is skipped (land it with tools/land_seed.sh).

The next session restores with ``cp -r <dest>/<out name> runs/campaign/`` and re-runs the sweep command;
the seed's ``scores.csv`` rows after the checkpoint are dropped on resume. Safe while the job runs: a
checkpoint's companions are written before its model zip, and the two newest buffers are kept.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

from crane_rl.baselines.runfiles import latest_checkpoint

RUN_FILES = ("config.yaml", "job.json", "provenance.json", "scores.csv")


def seed_folders(out: Path) -> list[Path]:
    """The job folders of a sweep's out folder (``<label>/<Env>/seed<N>``), sorted."""
    return sorted(p for p in out.glob("*/*/seed*") if p.is_dir() and (p / "config.yaml").is_file())


def snapshot_seed(run: Path, dest: Path) -> str:
    """Copy one unfinished seed's resumable state to ``dest``; returns what was done, in words."""
    if (run / "done.json").is_file():
        return "finished: skipped (land it with tools/land_seed.sh)"
    newest = latest_checkpoint(run)
    if newest is None:
        return "no checkpoint yet: skipped"
    _, model_zip = newest
    step_tag = model_zip.name[len("model_") : -len(".zip")]  # "{T}_steps"
    companions = [
        model_zip,
        *(model_zip.with_name(f"{kind}_{step_tag}.pkl") for kind in ("vecnormalize", "replay_buffer")),
    ]
    staging = dest.with_name(f".{dest.name}.partial")
    shutil.rmtree(staging, ignore_errors=True)
    (staging / "checkpoints").mkdir(parents=True)
    for name in RUN_FILES:
        if (run / name).is_file():
            shutil.copy2(run / name, staging / name)
    if (run / "best").is_dir():
        shutil.copytree(run / "best", staging / "best")
    for path in companions:
        if path.is_file():
            shutil.copy2(path, staging / "checkpoints" / path.name)
    old = dest.with_name(f".{dest.name}.old")
    shutil.rmtree(old, ignore_errors=True)
    if dest.exists():
        dest.rename(old)
    staging.rename(dest)
    shutil.rmtree(old, ignore_errors=True)
    size_mb = sum(p.stat().st_size for p in dest.rglob("*") if p.is_file()) / 1e6
    return f"saved {model_zip.name} ({size_mb:.1f} MB; SB3 counts decisions, not env steps, under a hold)"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("outs", nargs="+", type=Path, help="sweep out folders (runs/campaign/<entry>)")
    parser.add_argument("--dest", type=Path, default=Path("results/campaign/in_progress"))
    args = parser.parse_args(argv)
    for out in args.outs:
        if not out.is_dir():
            print(f"snapshot_runs: {out} is not a folder", file=sys.stderr)
            return 2
        for run in seed_folders(out):
            relative = run.relative_to(out)
            print(f"{out.name}/{relative}: {snapshot_seed(run, args.dest / out.name / relative)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

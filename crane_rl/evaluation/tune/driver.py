"""``run_tune``: check the flags, open or resume the study, run its workers, write the outputs and the summary."""

from __future__ import annotations

import os
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path

from crane_rl.baselines.action_repeat import check_action_repeat
from crane_rl.evaluation.sweep.backends import BACKENDS
from crane_rl.evaluation.tune.objective import TRIALS
from crane_rl.evaluation.tune.outputs import export_study, value_name
from crane_rl.evaluation.tune.spaces import base_params
from crane_rl.evaluation.tune.study import absolute_url, default_study_name, display_url, open_study, trial_counts
from crane_rl.evaluation.tune.workers import run_pool, run_ray, run_worker

__all__ = ["TuneResult", "run_tune"]

_NAME = re.compile(r"^[A-Za-z0-9_.-]+$")


@dataclass
class TuneResult:
    study_name: str
    storage: str
    """the storage URL, password hidden"""
    out: Path
    target: int
    counts: dict[str, int]
    best_value: float | None = None
    best_trial: int | None = None
    errors: list[str] = field(default_factory=list)

    @property
    def exit_code(self) -> int:
        return 0 if self.counts.get("finished", 0) >= self.target and not self.errors else 1


def _enqueue_base(study, settings: dict, name: str, action_repeat: int | None) -> None:
    """A fresh study's first trial is its base entry, where the space can give every one of its values."""
    params, why_not = base_params(settings, action_repeat=action_repeat)
    if params is None:
        print(f"crane-rl tune {name}: the base entry is not enqueued as a trial: {why_not}", flush=True)
        return
    study.enqueue_trial(params, user_attrs={"enqueued": "base entry"}, skip_if_exists=True)
    print(f"crane-rl tune {name}: the first trial is the base entry ({params})", flush=True)


def run_tune(
    settings: dict,
    *,
    trials: int = 30,
    out: str | os.PathLike | None = None,
    storage: str | None = None,
    study_name: str | None = None,
    workers: int = 1,
    backend: str = "local",
    address: str | None = None,
    connect_timeout: float = 15.0,
    heartbeat: int = 60,
    pruner_startup: int = 5,
    pruner_warmup_evals: int = 1,
    export_only: bool = False,
    base_action_repeat: int | None = None,
    command: str | None = None,
    verbose: int = 1,
) -> TuneResult:
    """Create or resume the study of ``settings`` (:func:`study_settings`) and run trials until it
    holds ``trials`` finished ones (the package docstring); write the outputs. ``base_action_repeat``:
    the hold of the base entry enqueued as a fresh study's first trial, where the space samples the
    hold (the packaged entries act every env step, which a held space may not hold)."""
    for name, value, low in (
        ("trials", trials, 1),
        ("workers", workers, 1),
        ("heartbeat", heartbeat, 1),
        ("pruner_startup", pruner_startup, 0),
        ("pruner_warmup_evals", pruner_warmup_evals, 0),
    ):
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            raise ValueError(f"--{name.replace('_', '-')} must be an integer >= {low}, got {value!r}")
    if backend not in BACKENDS:
        raise ValueError(f"unknown backend {backend!r}; valid backends are {list(BACKENDS)}")
    if address is not None and backend != "ray":
        raise ValueError("--address is for --backend ray only")
    if base_action_repeat is not None:
        check_action_repeat(base_action_repeat, where="--base-action-repeat")
        if "action_repeat" not in settings["space"]:
            raise ValueError(
                "--base-action-repeat sets the base trial's hold where the study samples it: this study's hold "
                f"is fixed at {settings['action_repeat']} (--action-repeat, or a space without action_repeat)"
            )
    name = study_name or default_study_name(settings)
    if not _NAME.match(name):
        raise ValueError(f"--study-name must be made of [A-Za-z0-9_.-], got {name!r}")
    out = Path(out) if out is not None else Path("runs") / "tune" / name
    if storage is None:
        out.mkdir(parents=True, exist_ok=True)
    url = absolute_url(storage or f"sqlite:///{out.absolute() / 'study.db'}")
    shown = display_url(url)
    if export_only:
        study = open_study(url, name, settings, create=False)
    else:
        study = open_study(url, name, settings)
        numbers = {t.number for t in study.trials}
        strays = sorted(
            p.name for p in (out / TRIALS).glob("*") if p.is_dir() and not (p.name.isdigit() and int(p.name) in numbers)
        )
        if strays:
            raise ValueError(
                f"{out / TRIALS} holds folders that are not trials of study {name!r} in {shown}: {strays[:5]}; "
                "choose another --out (or delete them)"
            )
    errors: list[str] = []
    if not export_only:
        out.mkdir(parents=True, exist_ok=True)
        before = trial_counts(study)
        print(
            f"crane-rl tune {name}: {before['finished']}/{trials} finished trials in {shown}; "
            f"{workers} {backend} worker(s) -> {out}",
            flush=True,
        )
        if not study.trials:
            _enqueue_base(study, settings, name, base_action_repeat)
        elif base_action_repeat is not None:
            print(f"crane-rl tune {name}: --base-action-repeat ignored: the study has its trials", flush=True)
        spec = {
            "settings": settings,
            "storage": url,
            "study_name": name,
            "out": str(out.absolute()),
            "trials": trials,
            "heartbeat": heartbeat,
            "pruner_startup": pruner_startup,
            "pruner_warmup_evals": pruner_warmup_evals,
            "command": command,
            "verbose": verbose,
        }
        if before["finished"] < trials:
            if backend == "ray":
                errors = run_ray(spec, workers, address, connect_timeout)
            elif workers == 1:
                try:
                    run_worker(spec)
                except RuntimeError as exc:
                    errors = [str(exc)]
            else:
                errors = run_pool(spec, workers)
    study = open_study(url, name, settings, create=False)  # a fresh read of what every worker wrote
    out.mkdir(parents=True, exist_ok=True)
    export_study(study, out, command)
    complete = [t for t in study.get_trials(deepcopy=False) if t.value is not None and t.state.name == "COMPLETE"]
    best = max(complete, key=lambda t: t.value) if complete else None
    result = TuneResult(
        name,
        shown,
        out,
        trials,
        trial_counts(study),
        best.value if best else None,
        best.number if best else None,
        errors,
    )
    words = {"COMPLETE": "complete", "PRUNED": "pruned", "FAIL": "failed", "RUNNING": "running", "WAITING": "waiting"}
    counts = ", ".join(f"{v} {words.get(k, k.lower())}" for k, v in result.counts.items() if k != "finished")
    print(
        f"crane-rl tune {name}: {result.counts['finished']}/{trials} finished ({counts or 'no trials'})"
        + (f"; best trial {best.number}: {value_name(settings)} {best.value:.4f}" if best else "")
        + f"; wrote {out}/trials.csv, README.md"
        + (", best.yaml" if best else ""),
        flush=True,
    )
    for error in errors:
        print(f"crane-rl tune: {error}", file=sys.stderr)
    return result

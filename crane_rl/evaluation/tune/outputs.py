"""A study's outputs: ``trials.csv``, ``best.yaml`` (an rl-zoo3 entry) and ``README.md``, written atomically.

They are rewritten from the storage alone (after every trial, at the end, and by ``--export-only``),
so they always show what the study holds.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import yaml

from crane_rl.evaluation.tune.study import SETTINGS_ATTR, import_optuna, objective_of
from crane_rl.util.atomic import write_files

__all__ = ["export_study", "objective_text", "value_name"]


def value_name(settings: dict) -> str:
    """A trial's value, named in the progress lines by the study's ``objective`` setting."""
    return "tail mean IQM v1 score" if objective_of(settings) == "tail" else "IQM v1 score"


def objective_text(settings: dict) -> str:
    """What a trial's value is, in words, by the study's ``objective`` setting."""
    if objective_of(settings) == "tail":
        return f"the mean IQM v1 score of a trial's validations from {settings.get('timesteps', 0) // 2} env steps on"
    return "the best IQM v1 score over a trial's validations after the start"


def _cell(value):
    return json.dumps(value, sort_keys=True) if isinstance(value, (dict, list)) else value


def export_study(study, out: Path, command: str | None = None) -> list[Path]:
    """Write ``trials.csv``, ``best.yaml`` (when a trial completed) and ``README.md`` into ``out``."""
    optuna = import_optuna()
    out = Path(out)
    settings = study.user_attrs.get(SETTINGS_ATTR) or {}
    trials = study.get_trials(deepcopy=False)
    attrs = ("number", "state", "value", "datetime_start", "datetime_complete", "duration", "params", "user_attrs")
    if trials:
        table = study.trials_dataframe(attrs=(*attrs, "intermediate_values"), multi_index=False)
        table = table.apply(lambda col: col.map(_cell))
    else:
        table = pd.DataFrame(columns=list(attrs))
    files_out: list[tuple[Path, str]] = [(out / "trials.csv", table.to_csv(index=False))]
    complete = [t for t in trials if t.state == optuna.trial.TrialState.COMPLETE]
    best = max(complete, key=lambda t: t.value) if complete else None
    if best is not None:
        files_out.append((out / "best.yaml", _best_yaml(study.study_name, settings, best)))
    files_out.append((out / "README.md", _readme(study, settings, trials, best, command)))
    write_files(files_out)
    return [path for path, _ in files_out]


def _best_yaml(name: str, settings: dict, best) -> str:
    entry = dict(best.user_attrs["hyperparams"])
    base = settings.get("base_hyperparams", {})
    if "n_timesteps" in base:
        entry["n_timesteps"] = base["n_timesteps"]
    residual = ""
    if settings.get("residual"):
        scale = best.user_attrs.get("residual_scale", settings.get("residual_scale"))
        residual = (
            f"# residual on {settings['residual_base']}: crane-rl train --residual --residual-base "
            f"{settings['residual_base']} --residual-scale {scale}\n"
        )
    repeat = best.user_attrs.get("action_repeat", settings.get("action_repeat") or 1)
    if repeat != 1:
        residual += f"# each decision held for {repeat} env steps: crane-rl train --action-repeat {repeat}\n"
    header = (
        f"# crane-rl tune, study {name}: the best of its trials, trial {best.number}, value {best.value:.6g}\n"
        f"# ({objective_text(settings)}) on {settings.get('val_suite')} ({settings.get('val_episodes')} episodes),\n"
        f"# as an rl-zoo3 entry for configs/hyperparams/{settings.get('algo')}.yaml. Trials trained "
        f"{settings.get('timesteps')} env steps (n_envs {settings.get('n_envs')}, vec_env {settings.get('vec_env')}, "
        f"seed {settings.get('seed')});\n# n_timesteps is the packaged entry's.\n" + residual
    )
    return header + yaml.dump({settings.get("env_id", "env"): entry}, Dumper=_ZooDumper, sort_keys=False)


class _ZooDumper(yaml.SafeDumper):
    """YAML as the packaged files write it: text holding a single quote in double quotes."""


_ZooDumper.add_representer(
    str,
    lambda dumper, text: dumper.represent_scalar("tag:yaml.org,2002:str", text, style='"' if "'" in text else None),
)


def _param_text(key: str, value, hp: dict) -> str:
    """A sampled value, and what the trial trained with where that differs (PPO's fitted batch size)."""
    trained = hp.get(key, value)
    return f"{value} (trained with {trained}: fitted to the rollout)" if trained != value else f"{value}"


def _readme(study, settings: dict, trials, best, command: str | None) -> str:
    counts = {}
    for t in trials:
        counts[t.state.name] = counts.get(t.state.name, 0) + 1
    shown = {"COMPLETE": "complete", "PRUNED": "pruned", "FAIL": "failed", "RUNNING": "running", "WAITING": "waiting"}
    count_text = ", ".join(
        f"{counts.get(k, 0)} {word}"
        for k, word in shown.items()
        if counts.get(k) or k in ("COMPLETE", "PRUNED", "FAIL")
    )
    lines = [
        f"# crane-rl tune study `{study.study_name}`",
        "",
        "Written by `crane-rl tune` after every trial (`--export-only` rewrites it from the storage):",
        "",
        f"    {command}" if command else "    (run from Python: crane_rl.evaluation.tune.run_tune)",
        "",
        f"- objective (maximised): {objective_text(settings)}, on `{settings.get('val_suite')}` "
        f"({settings.get('val_episodes')} episodes; 0 = zero policy, 1 = DPF), validated every "
        f"{settings.get('eval_freq')} of its {settings.get('timesteps')} env steps",
        f"- training: {settings.get('algo')} on `{settings.get('env_id')}`"
        + (f", residual on {settings.get('residual_base')}" if settings.get("residual") else "")
        + f", n_envs {settings.get('n_envs')} ({settings.get('vec_env')}), seed {settings.get('seed')}",
        f"- trials: {count_text} ({len(trials)} in all); `trials.csv` lists them",
    ]
    if best is not None:
        lines += [
            "",
            f"## Best: trial {best.number}, value {best.value:.6g}",
            "",
            f"Its best validation after the start scored {best.user_attrs.get('best_iqm_score', best.value):.6g} at "
            f"{best.user_attrs.get('objective_num_timesteps')} env steps (the model selection's checkpoint); run folder "
            f"`{best.user_attrs.get('run_dir')}/`; the rl-zoo3 entry is `best.yaml`.",
            "",
            "| parameter | value |",
            "|---|---|",
            *[f"| {k} | {_param_text(k, v, best.user_attrs.get('hyperparams', {}))} |" for k, v in best.params.items()],
        ]
    else:
        lines += ["", "No trial has completed yet."]
    return "\n".join(lines) + "\n"

"""The objective: one short training run per trial, its value read back from the run's recorded validations.

The trial's run folder is ``<out>/trials/<number>/``; every validation after the start is reported
to the trial (the pruner may stop the training there). The value, by the study's ``objective``
setting, is the best validation after the start (``best``) or the mean of the validations from half
the budget on (``tail``), read back from the run's ``scores.csv``, checked against
``best/selection.json`` and the scores the trial was told.
"""

from __future__ import annotations

import contextlib
import math
import shutil
from pathlib import Path

from crane_rl.baselines.runfiles import write_yaml
from crane_rl.baselines.score_log import SCORE_LOG, ScoreRow, read_scores, read_selection
from crane_rl.baselines.train_config import TrainConfig
from crane_rl.baselines.training import train
from crane_rl.evaluation.tune.spaces import trial_hyperparams
from crane_rl.evaluation.tune.study import import_optuna, objective_of

__all__ = ["LOG", "TRIALS", "make_objective", "recorded_best_score", "tail_mean_score"]

#: the trials' run folders, ``<out>/trials/<number>/``, and each one's training output
TRIALS = "trials"
LOG = "train.log"


def _check(condition: bool, where: Path, what: str) -> None:
    if not condition:
        raise ValueError(f"{where}: {what}")


def recorded_best_score(
    run_dir: Path, suite: str, episodes: int, timesteps: int, reported: list[ScoreRow] | None = None
) -> tuple[float, int]:
    """(best IQM v1 score after the start, its env step) of a finished trial's run (the objective:
    the package docstring), read from ``best/selection.json`` and checked against ``scores.csv`` (and
    the rows the trial was told, ``reported``): the suite, the episode count, finite scores, steps
    rising to the budget, the selection the log's best after the start (the model selection's rule)."""
    run_dir = Path(run_dir)
    path = run_dir / "best" / "selection.json"
    try:
        selection = read_selection(run_dir / "best")
    except ValueError as exc:
        raise ValueError(f"{path}: not JSON ({exc})") from None
    _check(isinstance(selection, dict), path, "missing, or not a JSON object")
    _check(selection.get("selected_by") == "v1-score", path, f"selected_by is {selection.get('selected_by')!r}")
    _check(selection.get("suite") == suite, path, f"suite is {selection.get('suite')!r}, not {suite!r}")
    _check(selection.get("episodes") == episodes, path, f"episodes is {selection.get('episodes')!r}, not {episodes}")
    score, step = selection.get("iqm_score"), selection.get("num_timesteps")
    _check(isinstance(score, float) and math.isfinite(score), path, f"iqm_score {score!r} is not a finite number")
    _check(isinstance(step, int) and not isinstance(step, bool), path, f"num_timesteps {step!r} is not an integer")
    log = run_dir / SCORE_LOG
    rows = read_scores(log)
    _check(bool(rows), log, "missing or empty")
    steps = [r.env_steps for r in rows]
    _check(steps == sorted(set(steps)) and steps[0] >= 0, log, f"env_steps {steps} do not rise")
    _check(
        steps[-1] >= timesteps, log, f"the last validation is at {steps[-1]} env steps, before the budget {timesteps}"
    )
    _check(all(r.episodes == episodes for r in rows), log, f"not every validation scored {episodes} episodes")
    _check(all(math.isfinite(r.iqm_score) for r in rows), log, "a score is not finite")
    trained = [r for r in rows if r.env_steps > 0]
    _check(bool(trained), log, "no validation after the start")
    best = max(r.iqm_score for r in trained)  # the selection never takes the start (ScoreEval)
    _check(step > 0, path, f"num_timesteps {step} selects the start")
    _check(best == score, path, f"iqm_score {score!r} is not {log.name}'s best after the start {best!r}")
    _check(any(r.env_steps == step and r.iqm_score == score for r in rows), path, f"no validation at {step} scored it")
    if reported is not None:
        told = [(r.env_steps, r.iqm_score) for r in reported]
        _check(told == [(r.env_steps, r.iqm_score) for r in rows], log, f"differs from the scores reported {told}")
    return score, step


def tail_mean_score(run_dir: Path, timesteps: int) -> float:
    """The mean IQM v1 score of a finished trial's validations from half its budget ``timesteps`` on
    (the ``tail`` objective), read from the ``scores.csv`` that ``recorded_best_score`` has checked.
    Where the best validation rewards a recipe that peaks once and collapses, this one asks that the
    score be reached and held, as a longer run of the recipe needs."""
    rows = [r for r in read_scores(Path(run_dir) / SCORE_LOG) if 2 * r.env_steps >= timesteps]
    if not rows:  # a finished run's last validation is at its budget; a killed or foreign one may have none
        raise ValueError(f"{Path(run_dir) / SCORE_LOG}: no validation from {timesteps // 2} env steps on")
    return math.fsum(r.iqm_score for r in rows) / len(rows)


def make_objective(settings: dict, out: Path, verbose: int = 1):
    """The study's objective: one training run per trial (the package docstring), its value by the study's
    ``objective`` setting (``recorded_best_score`` or ``tail_mean_score``)."""
    optuna = import_optuna()
    out = Path(out)

    def run(trial) -> float:
        hp, fields = trial_hyperparams(trial, settings)
        run_dir = out / TRIALS / str(trial.number)
        if (run_dir / "config.yaml").exists():
            raise ValueError(f"{run_dir} already holds a run (another study's trial?); use another --out")
        run_dir.mkdir(parents=True, exist_ok=True)
        hp_file = run_dir / "hyperparams.yaml"
        write_yaml(hp_file, {settings["env_id"]: hp})
        trial.set_user_attr("hyperparams", hp)
        trial.set_user_attr("run_dir", f"{TRIALS}/{trial.number}")
        for key, value in fields.items():
            if key == "residual_scale" or value != TrainConfig.action_repeat:  # (studies before the option: none)
                trial.set_user_attr(key, value)
        config = TrainConfig(
            algo=settings["algo"],
            env_id=settings["env_id"],
            seed=settings["seed"],
            residual=settings["residual"],
            residual_base=settings["residual_base"] or "dpf",
            residual_scale=fields.get("residual_scale") or TrainConfig.residual_scale,
            action_repeat=fields["action_repeat"],
            timesteps=settings["timesteps"],
            n_envs=settings["n_envs"],
            vec_env=settings["vec_env"],
            run_dir=run_dir,
            hyperparams=hp_file,
            env_kwargs=settings["env_kwargs"],
            eval_episodes=settings["eval_episodes"],
            selection="v1-score",
            eval_freq=settings["eval_freq"],
            checkpoint_freq=settings["timesteps"],
            verbose=verbose,
        )
        reported: list[ScoreRow] = []
        steps_told: set[int] = set()

        def on_score(row: ScoreRow) -> None:
            reported.append(row)
            if row.env_steps == 0:
                return  # the untrained policy (a residual's base): not the trial's result
            # a held trial validates at its first decision past each mark (25008 env steps at K = 16 for a
            # mark at 25000): told at the mark, so that the pruner compares trials of every K at one step
            step = row.env_steps // settings["eval_freq"] * settings["eval_freq"]
            step = row.env_steps if step == 0 or step in steps_told else step
            steps_told.add(step)
            trial.report(row.iqm_score, step)
            if row.env_steps >= settings["timesteps"]:
                return  # the budget is spent: pruning saves nothing, and the trial's value is its own record
            if trial.should_prune():
                trial.set_user_attr("pruned_at_steps", row.env_steps)
                raise optuna.TrialPruned(f"IQM v1 score {row.iqm_score:.4f} at {row.env_steps} env steps")

        try:
            with (
                open(run_dir / LOG, "a", buffering=1) as log,
                contextlib.redirect_stdout(log),
                contextlib.redirect_stderr(log),
            ):
                train(config, on_score=on_score)
        finally:
            shutil.rmtree(run_dir / "checkpoints", ignore_errors=True)  # heavy (SAC's buffer); trials never resume
        score, step = recorded_best_score(
            run_dir, settings["val_suite"], settings["val_episodes"], settings["timesteps"], reported
        )
        trial.set_user_attr("objective_num_timesteps", step)
        trial.set_user_attr("best_iqm_score", score)
        if objective_of(settings) == "tail":
            return tail_mean_score(run_dir, settings["timesteps"])
        return score

    def objective(trial) -> float:
        try:
            return run(trial)
        except optuna.TrialPruned:
            raise
        except Exception as exc:  # a failed trial: its error is kept with it (and in trials.csv)
            trial.set_user_attr("error", f"{type(exc).__name__}: {exc}"[:2000])
            raise

    return objective

"""crane-rl tune: a CI-sized Optuna study end to end (its outputs, the objective is the run's recorded
best score, a re-run resumes it to N trials, on a stand-in Ray too), a stale running trial failed and
re-queued, pruning through train's on_score hook, and bad input refused before any trial."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
import yaml

pytest.importorskip("stable_baselines3")
optuna = pytest.importorskip("optuna")

from crane_rl.baselines.hyperparams import load_hyperparams  # noqa: E402
from crane_rl.baselines.score_log import read_scores, read_selection  # noqa: E402
from crane_rl.cli import main as cli_main  # noqa: E402
from crane_rl.evaluation.tune import (  # noqa: E402
    default_study_name,
    fit_batch_size,
    load_spaces,
    make_objective,
    merge_policy_kwargs,
    open_study,
    run_tune,
    study_settings,
)
from crane_rl.evaluation.tune import objective as tune_objective  # noqa: E402
from crane_rl.evaluation.tune.spaces import base_params  # noqa: E402
from crane_rl.evaluation.tune.study import SETTINGS_ATTR, make_pruner  # noqa: E402

TOWER = "crane_rl/TowerCrane-v1"
SHORT = {"episode_s": 2.0}
#: a CI-sized base entry: 4 batched envs, rollouts of 64 steps
HP = {
    TOWER: {
        "n_timesteps": 128,
        "policy": "MlpPolicy",
        "n_envs": 4,
        "normalize": "{'norm_obs': True, 'norm_reward': True}",
        "n_steps": 16,
        "batch_size": 64,
        "n_epochs": 1,
        "policy_kwargs": "dict(net_arch=[16, 16])",
    }
}
SPACE = {
    "ppo": {
        "learning_rate": {"type": "float", "low": 1.0e-4, "high": 1.0e-3, "log": True},
        "n_epochs": {"type": "int", "low": 1, "high": 2},
        "batch_size": {"type": "categorical", "choices": [48, 64, 256]},  # 48 and 256 are fitted to 32 and 64
        "net_arch": {"type": "categorical", "choices": {"tiny": [8], "small": [16, 16]}},
        "log_std_init": {"type": "float", "low": -2.0, "high": 0.0},
        "residual_scale": {"type": "float", "low": 0.1, "high": 1.0},
    }
}
STATES = optuna.trial.TrialState


def _inputs(tmp_path: Path, space: dict | None = None, hyperparams: dict | None = None) -> tuple[Path, Path]:
    hp, spaces = tmp_path / "hp.yaml", tmp_path / "space.yaml"
    hp.write_text(yaml.safe_dump(hyperparams or HP))
    spaces.write_text(yaml.safe_dump(space or SPACE))
    return hp, spaces


def _argv(tmp_path: Path, trials: int, *extra: str, timesteps: int = 128) -> list[str]:
    hp, spaces = _inputs(tmp_path)
    return [
        "tune",
        "--algo",
        "ppo",
        "--env",
        TOWER,
        "--residual",
        "--trials",
        str(trials),
        "--timesteps",
        str(timesteps),
        "--n-envs",
        "4",
        "--eval-freq",
        "64",
        "--eval-episodes",
        "2",
        "--env-kwargs",
        json.dumps(SHORT),
        "--hyperparams",
        str(hp),
        "--spaces",
        str(spaces),
        "--out",
        str(tmp_path / "study"),
        *extra,
    ]


def _settings(tmp_path: Path, hyperparams: dict | None = None) -> dict:
    hp, spaces = _inputs(tmp_path, hyperparams=hyperparams)
    return study_settings(
        "ppo",
        TOWER,
        residual=True,
        timesteps=128,
        n_envs=4,
        eval_freq=64,
        eval_episodes=2,
        env_kwargs=SHORT,
        hyperparams=hp,
        spaces=spaces,
    )


def _load(out: Path, name: str = "ppo-residual-TowerCrane-v1"):
    return optuna.load_study(study_name=name, storage=f"sqlite:///{out / 'study.db'}")


def test_study_writes_outputs_scores_the_recorded_best_and_resumes_to_n_trials(tmp_path, fake_ray, capsys):
    out = tmp_path / "study"
    assert cli_main(_argv(tmp_path, 2)) == 0
    not_enqueued = "the base entry is not enqueued as a trial: the base entry does not set log_std_init"
    assert not_enqueued in capsys.readouterr().out
    study = _load(out)
    assert [t.state for t in study.trials] == [STATES.COMPLETE] * 2
    for t in study.trials:
        run_dir = out / "trials" / str(t.number)
        rows = read_scores(run_dir / "scores.csv")
        # the objective is the best validation after the start (step 0 is the residual's base: no floor under it)
        assert t.value == max(r.iqm_score for r in rows[1:]) and t.user_attrs["objective_num_timesteps"] > 0
        assert read_selection(run_dir / "best")["iqm_score"] == t.value  # the model selection's rule
        assert t.intermediate_values == {r.env_steps: r.iqm_score for r in rows[1:]}
        assert [r.env_steps for r in rows] == [0, 64, 128] and all(r.episodes == 2 for r in rows)
        hp = yaml.safe_load((run_dir / "hyperparams.yaml").read_text())[TOWER]
        assert hp == t.user_attrs["hyperparams"] and (16 * 4) % hp["batch_size"] == 0  # fitted: no truncated batch
        assert hp["batch_size"] == {48: 32, 64: 64, 256: 64}[t.params["batch_size"]]
        assert hp["policy_kwargs"].startswith(
            f"dict(net_arch={SPACE['ppo']['net_arch']['choices'][t.params['net_arch']]}"
        )
        assert yaml.safe_load((run_dir / "config.yaml").read_text())["residual"]["scale"] == t.params["residual_scale"]
        assert not (run_dir / "checkpoints").exists()
    table = pd.read_csv(out / "trials.csv")
    assert list(table["number"]) == [0, 1] and list(table["state"]) == ["COMPLETE"] * 2
    assert list(table["value"]) == [t.value for t in study.trials]
    best = max(study.trials, key=lambda t: t.value)
    entry = load_hyperparams("ppo", TOWER, out / "best.yaml")  # a valid rl-zoo3 entry, keyed by env id
    assert entry == {**best.user_attrs["hyperparams"], "n_timesteps": 128}
    text = (out / "best.yaml").read_text()
    assert f"--residual-scale {best.params['residual_scale']}" in text
    assert "normalize: \"{'norm_obs': True, 'norm_reward': True}\"" in text  # as the packaged files quote it
    readme = (out / "README.md").read_text()
    assert "2 complete, 0 pruned, 0 failed" in readme and f"## Best: trial {best.number}" in readme
    assert "crane-rl tune --algo ppo --env crane_rl/TowerCrane-v1 --residual --trials 2" in readme

    # the same command again: the study is complete, no trial runs
    assert cli_main(_argv(tmp_path, 2)) == 0
    assert len(_load(out).trials) == 2
    # other settings are refused, naming what differs
    capsys.readouterr()
    assert cli_main(_argv(tmp_path, 2, timesteps=256)) == 2
    assert "other settings (timesteps: 128 -> 256)" in capsys.readouterr().err
    # more trials: the study grows to exactly 3, here through the Ray backend (a stand-in ray)
    fake = fake_ray("worker")
    assert cli_main(_argv(tmp_path, 3, "--backend", "ray", "--workers", "2")) == 0
    assert fake.options == {"num_cpus": 1, "max_retries": 0} and fake.submitted == [0, 1]
    study = _load(out)
    assert [t.state for t in study.trials] == [STATES.COMPLETE] * 3
    assert len(pd.read_csv(out / "trials.csv")) == 3
    # --export-only rewrites the outputs from the storage alone
    (out / "trials.csv").unlink()
    assert cli_main(_argv(tmp_path, 3, "--export-only")) == 0
    assert len(pd.read_csv(out / "trials.csv")) == 3


def test_tail_objective_is_the_mean_from_half_the_budget_and_never_mixed_with_best(tmp_path, capsys):
    """--objective tail: a trial's value is the mean of its validations from half its budget on (one that
    peaks and collapses no longer outranks one that holds), its best validation kept beside it; the study
    is refused with the other objective, and a study stored before the choice counts as ``best``."""
    out = tmp_path / "study"
    assert cli_main(_argv(tmp_path, 1, "--objective", "tail", timesteps=192)) == 0
    (trial,) = _load(out).trials
    rows = read_scores(out / "trials" / "0" / "scores.csv")
    assert [r.env_steps for r in rows] == [0, 64, 128, 192]
    assert trial.value == pytest.approx((rows[2].iqm_score + rows[3].iqm_score) / 2, abs=1e-12)
    assert trial.user_attrs["best_iqm_score"] == max(r.iqm_score for r in rows[1:])
    printed = capsys.readouterr().out
    assert f"trial 0 complete tail mean IQM v1 score {trial.value:.4f} (best" in printed
    assert f"best trial 0: tail mean IQM v1 score {trial.value:.4f}" in printed
    readme = (out / "README.md").read_text()
    assert "the mean IQM v1 score of a trial's validations from 96 env steps on" in readme
    assert "--objective tail" in readme
    assert cli_main(_argv(tmp_path, 1, timesteps=192)) == 2
    assert "other settings (objective: 'tail' -> 'best')" in capsys.readouterr().err

    settings = _settings(tmp_path)
    url = f"sqlite:///{tmp_path / 'old.db'}"
    study = open_study(url, "old", settings)
    study.set_user_attr(SETTINGS_ATTR, {k: v for k, v in settings.items() if k != "objective"})  # before the choice
    assert open_study(url, "old", settings).user_attrs[SETTINGS_ATTR] == study.user_attrs[SETTINGS_ATTR]
    with pytest.raises(ValueError, match="objective: 'best' -> 'tail'"):
        open_study(url, "old", {**settings, "objective": "tail"})
    with pytest.raises(ValueError, match="objective 'last' is not one of"):
        study_settings("ppo", TOWER, objective="last")
    (tmp_path / "killed").mkdir()
    (tmp_path / "killed" / "scores.csv").write_text((out / "trials" / "0" / "scores.csv").read_text())
    with pytest.raises(ValueError, match="killed/scores.csv: no validation from 200 env steps on"):
        tune_objective.tail_mean_score(tmp_path / "killed", 400)  # a run killed before half its budget


@pytest.mark.filterwarnings("ignore:Heartbeat of storage")  # study.ask() here plays the killed process
def test_stale_running_trial_is_failed_requeued_and_not_counted(tmp_path):
    """A trial left RUNNING by a killed process (its heartbeat stopped) is failed, its parameters run
    again as a new trial, and only finished trials count towards --trials."""
    settings = _settings(tmp_path)
    out = tmp_path / "study"
    out.mkdir()
    study = open_study(f"sqlite:///{out / 'study.db'}", default_study_name(settings), settings, heartbeat=1)
    stale = study.ask()
    lr = stale.suggest_float("learning_rate", 1.0e-4, 1.0e-3, log=True)
    study._storage.record_heartbeat(stale._trial_id)
    time.sleep(3.5)  # past the grace period of 2 heartbeats (the database's clock has whole seconds)
    result = run_tune(settings, trials=1, out=out, heartbeat=1)
    assert result.exit_code == 0 and result.counts["finished"] == 1
    trials = _load(out).trials
    assert [t.state for t in trials] == [STATES.FAIL, STATES.COMPLETE]
    assert trials[1].params["learning_rate"] == lr and trials[1].system_attrs["failed_trial"] == 0
    assert "1 complete, 0 pruned, 1 failed" in (out / "README.md").read_text()


class _PruneAfterStart(optuna.pruners.BasePruner):
    def prune(self, study, trial) -> bool:
        return (trial.last_step or 0) > 0


def test_pruned_trial_stops_its_training_at_the_pruned_validation(tmp_path):
    settings = _settings(tmp_path)
    pruner = make_pruner(settings, startup=5, warmup_evals=1)
    assert (pruner._n_startup_trials, pruner._n_warmup_steps) == (5, 64)
    study = optuna.create_study(direction="maximize", pruner=_PruneAfterStart())
    study.optimize(make_objective(settings, tmp_path, verbose=0), n_trials=1)
    trial = study.trials[0]
    assert trial.state == STATES.PRUNED and trial.user_attrs["pruned_at_steps"] == 64
    run_dir = tmp_path / "trials" / "0"
    assert [r.env_steps for r in read_scores(run_dir / "scores.csv")] == [0, 64]
    assert sorted(trial.intermediate_values) == [64]  # step 0 (the untrained policy) is not reported
    assert not (run_dir / "model.zip").exists()  # stopped before the end of its 128 steps


class _PruneAtTheBudget(optuna.pruners.BasePruner):
    def prune(self, study, trial) -> bool:
        return (trial.last_step or 0) >= 128


def test_a_trial_that_spent_its_budget_is_not_pruned(tmp_path):
    """The validation at the end of the budget is reported but never prunes: stopping there saves no
    training, and a pruned trial would lose the value it earned (PPO's last rollout may end past the budget)."""
    study = optuna.create_study(direction="maximize", pruner=_PruneAtTheBudget())
    study.optimize(make_objective(_settings(tmp_path), tmp_path, verbose=0), n_trials=1)
    trial = study.trials[0]
    assert trial.state == STATES.COMPLETE and sorted(trial.intermediate_values) == [64, 128]


def test_a_worker_stops_after_three_failed_trials_in_a_row(tmp_path, monkeypatch):
    def broken(config, on_score=None):
        raise RuntimeError("the simulator is on fire")

    monkeypatch.setattr(tune_objective, "train", broken)  # the name make_objective calls
    result = run_tune(_settings(tmp_path), trials=5, out=tmp_path / "study")
    assert result.exit_code == 1 and result.counts == {"FAIL": 3, "finished": 0}
    assert "3 failed trials in a row" in result.errors[0] and "the simulator is on fire" in result.errors[0]
    table = pd.read_csv(tmp_path / "study" / "trials.csv")
    assert list(table["state"]) == ["FAIL"] * 3
    assert (table["user_attrs_error"] == "RuntimeError: the simulator is on fire").all()
    assert not (tmp_path / "study" / "best.yaml").exists()


@pytest.mark.parametrize(
    "entry, message",
    [
        ({"learning_rat": {"type": "float", "low": 1e-4, "high": 1e-3}}, "unknown key 'learning_rat' for ppo"),
        ({"gamma": {"type": "float", "lo": 0.9, "high": 0.99}}, "unknown field(s) ['lo'] for type float"),
        ({"n_envs": {"type": "int", "low": 1, "high": 8}}, "key 'n_envs' cannot be sampled (set by --n-envs)"),
        ({"gamma": {"type": "float", "low": 0.9, "high": 1.5}}, "hyperparameter gamma must be a number in (0, 1]"),
        ({"n_epochs": {"type": "integer", "low": 1, "high": 3}}, "unknown type 'integer'"),
        ({"net_arch": {"type": "categorical", "choices": [[64, 64]]}}, "choices must be a non-empty list"),
        ({"learning_rate": {"type": "float", "low": 0.0, "high": 1e-3, "log": True}}, "a log scale needs low > 0"),
    ],
)
def test_bad_search_space_is_refused_naming_the_key(tmp_path, entry, message):
    path = tmp_path / "space.yaml"
    path.write_text(yaml.safe_dump({"ppo": entry}))
    with pytest.raises(ValueError) as info:
        load_spaces(path)
    assert message in str(info.value) and str(path) in str(info.value)


def test_packaged_spaces_load_and_batch_size_and_policy_kwargs_helpers():
    spaces = load_spaces()
    assert set(spaces) == {"ppo", "sac"} and spaces["ppo"]["n_steps"]["choices"] == [64, 128, 256, 512, 1024]
    # the SAC space's header: a trial's cost is its replay ratio (gradient steps per env step), bounded to [1/16, 1]
    sac = spaces["sac"]
    assert max(sac["gradient_steps"]["choices"]) / min(sac["train_freq"]["choices"]) == 1
    assert min(sac["gradient_steps"]["choices"]) / max(sac["train_freq"]["choices"]) == 1 / 16
    assert fit_batch_size({"n_steps": 64, "n_envs": 64, "batch_size": 4096}) == 4096
    assert fit_batch_size({"n_steps": 100, "n_envs": 3, "batch_size": 64}) == 60
    assert fit_batch_size({"n_steps": 16, "n_envs": 1, "batch_size": 256}) == 16
    assert (
        merge_policy_kwargs("dict(net_arch=[64, 64], activation_fn=nn.Tanh)", {"net_arch": [8], "log_std_init": -1.0})
        == "dict(net_arch=[8], activation_fn=nn.Tanh, log_std_init=-1.0)"
    )
    assert merge_policy_kwargs(None, {"net_arch": [8]}) == "dict(net_arch=[8])"
    assert merge_policy_kwargs({"net_arch": [64]}, {"log_std_init": 0.5}) == {"net_arch": [64], "log_std_init": 0.5}


def test_bad_input_is_refused_before_any_trial(tmp_path, capsys):
    assert cli_main(_argv(tmp_path, 1, "--storage", "not a url")) == 2
    assert "--storage 'not a url' is not an SQLAlchemy URL" in capsys.readouterr().err
    assert cli_main(_argv(tmp_path, 1, "--storage", "postgresql://tuner:secret@127.0.0.1:1/db")) == 2
    err = capsys.readouterr().err
    assert "cannot open the study database" in err and "secret" not in err
    (tmp_path / "not-a-db").write_text("text")
    assert cli_main(_argv(tmp_path, 1, "--storage", f"sqlite:///{tmp_path / 'not-a-db'}")) == 2
    assert "DatabaseError: (sqlite3.DatabaseError) file is not a database" in capsys.readouterr().err
    assert cli_main(_argv(tmp_path, 1, "--storage", f"sqlite:///{tmp_path / 'missing' / 'study.db'}")) == 2
    assert "of the SQLite database does not exist" in capsys.readouterr().err
    stray = tmp_path / "study" / "trials" / "7"
    stray.mkdir(parents=True)
    assert cli_main(_argv(tmp_path, 1)) == 2
    assert "holds folders that are not trials of study 'ppo-residual-TowerCrane-v1'" in capsys.readouterr().err
    assert not (stray.parent / "0").exists()
    with pytest.raises(ValueError, match="not a benchmark-v1 id"):
        study_settings("ppo", "crane_rl/TowerCrane-v0")
    with pytest.raises(ValueError, match="--eval-episodes must be >= 1"):
        study_settings("ppo", TOWER, eval_episodes=0)


def test_command_line_error_is_one_line(tmp_path):
    """The installed command, run outside the checkout: an unknown space key is one error line, exit 2."""
    (tmp_path / "space.yaml").write_text(yaml.safe_dump({"ppo": {"gama": {"type": "float", "low": 0.9, "high": 0.99}}}))
    out = subprocess.run(
        [sys.executable, "-m", "crane_rl.cli", "tune", "--algo", "ppo", "--env", TOWER, "--spaces", "space.yaml"],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
    )
    assert out.returncode == 2, out.stderr
    assert out.stderr.startswith("crane-rl tune: error: space.yaml [ppo]: unknown key 'gama' for ppo; valid keys")
    assert len(out.stderr.strip().splitlines()) == 1 and not (tmp_path / "runs").exists()


@pytest.mark.slow
def test_two_local_worker_processes_share_the_study(tmp_path):
    """--workers 2: two spawn processes run the trials of one SQLite study, 3 finished, or 4.

    Checking the count and claiming a trial are two steps, so two workers that both see 2 finished
    both start one (the package docstring: at most workers - 1 more than --trials)."""
    assert cli_main(_argv(tmp_path, 3, "--workers", "2")) == 0
    trials = _load(tmp_path / "study").trials
    assert len(trials) in (3, 4) and all(t.state == STATES.COMPLETE for t in trials)
    assert len({json.dumps(t.params, sort_keys=True) for t in trials}) == len(trials)  # no worker repeated another


def test_ray_backend_connects_to_a_real_ray_only_when_installed(tmp_path, capsys):
    pytest.importorskip("ray")
    assert cli_main(_argv(tmp_path, 1, "--backend", "ray", "--address", "127.0.0.1:1", "--connect-timeout", "2")) == 2
    assert "cannot connect to Ray at '127.0.0.1:1'" in capsys.readouterr().err


def test_a_fresh_study_starts_from_its_base_entry(tmp_path, capsys):
    """Trial 0 of a fresh study is the base entry (its hyperparameters exactly), so the trials table says
    whether tuning beat the recipe it started from; a resumed study samples the rest."""
    hp = {TOWER: {**HP[TOWER], "learning_rate": 3.0e-4, "policy_kwargs": "dict(net_arch=[16, 16], log_std_init=-1.0)"}}
    settings = _settings(tmp_path, hyperparams=hp)
    out = tmp_path / "study"
    assert run_tune(settings, trials=1, out=out).exit_code == 0
    assert "the first trial is the base entry" in capsys.readouterr().out
    base = _load(out).trials[0]
    assert base.params == {
        "learning_rate": 3.0e-4,
        "n_epochs": 1,
        "batch_size": 64,
        "net_arch": "small",
        "log_std_init": -1.0,
        "residual_scale": 0.5,
    }
    assert base.user_attrs["enqueued"] == "base entry"
    trained = yaml.safe_load((out / "trials" / "0" / "hyperparams.yaml").read_text())[TOWER]
    assert trained == {**hp[TOWER], "n_timesteps": 128, "policy_kwargs": "dict(net_arch=[16, 16], log_std_init=-1.0)"}
    assert yaml.safe_load((out / "trials" / "0" / "config.yaml").read_text())["residual"]["scale"] == 0.5
    assert run_tune(settings, trials=2, out=out).exit_code == 0  # resumed: nothing enqueued again
    assert "base entry" not in capsys.readouterr().out
    assert "enqueued" not in _load(out).trials[1].user_attrs


@pytest.mark.parametrize(
    "base, space, why",
    [
        ({}, {"net_arch": {"type": "categorical", "choices": {"small": [16, 16]}}}, "does not set net_arch"),
        ({}, {"n_epochs": {"type": "int", "low": 1, "high": 5, "log": False, "step": None}}, "n_epochs 10 is not"),
        (
            {"gamma": 0.999},
            {"gamma": {"type": "float", "low": 0.9, "high": 0.99, "log": False, "step": None}},
            "gamma 0.999 is not in the space",
        ),
        (
            {"learning_rate": "lin_3e-4"},
            {"learning_rate": {"type": "float", "low": 1e-5, "high": 1e-3, "log": True, "step": None}},
            "learning_rate 'lin_3e-4' is not in the space",
        ),
        (
            {"n_epochs": 3},
            {"n_epochs": {"type": "int", "low": 2, "high": 10, "log": False, "step": 2}},
            "n_epochs 3 is not in the space",
        ),
        (
            {"policy_kwargs": "dict(net_arch=[32])"},
            {"net_arch": {"type": "categorical", "choices": {"small": [16, 16]}}},
            "net_arch [32] is not in the space",
        ),
    ],
)
def test_a_base_entry_the_space_cannot_give_is_not_enqueued(base, space, why):
    params, reason = base_params({"algo": "ppo", "n_envs": 1, "base_hyperparams": base, "space": space})
    assert params is None and why in reason  # an unset n_epochs is SB3's default, 10


def test_a_base_entry_on_a_stepped_grid_or_unset_at_a_default_in_the_space_is_enqueued():
    space = {
        "clip_range": {"type": "float", "low": 0.1, "high": 1.0, "log": False, "step": 0.1},
        "gae_lambda": {"type": "float", "low": 0.9, "high": 0.99, "log": False, "step": 0.01},
        "n_epochs": {"type": "int", "low": 1, "high": 10, "log": False, "step": None},
    }
    settings = {"algo": "ppo", "n_envs": 1, "base_hyperparams": {"clip_range": 0.3, "gae_lambda": 0.97}, "space": space}
    assert base_params(settings) == ({"clip_range": 0.3, "gae_lambda": 0.97, "n_epochs": 10}, "")


def test_a_ppo_base_whose_batch_the_study_would_refit_is_not_enqueued():
    """64 steps x 3 envs cannot hold whole mini-batches of 128: the trial would train with 96, not the entry."""
    base = {"n_steps": 64, "batch_size": 128}
    space = {"n_steps": {"type": "categorical", "choices": [64, 128]}}
    params, reason = base_params({"algo": "ppo", "n_envs": 3, "base_hyperparams": base, "space": space})
    assert params is None and "batch_size 128 would be refitted to 96 for 3 envs" in reason
    assert base_params({"algo": "ppo", "n_envs": 4, "base_hyperparams": base, "space": space})[0] == {"n_steps": 64}


def test_a_sac_space_sampling_log_std_init_without_use_sde_is_refused(tmp_path):
    """SB3's SAC actor ignores log_std_init unless use_sde: such a key would be a dimension that changes nothing."""
    (tmp_path / "space.yaml").write_text(
        yaml.safe_dump({"sac": {"log_std_init": {"type": "float", "low": -3, "high": 0}}})
    )
    with pytest.raises(ValueError, match="SB3's SAC reads it only with use_sde"):
        study_settings("sac", TOWER, env_kwargs=SHORT, spaces=tmp_path / "space.yaml")
    sde = {TOWER: {**load_hyperparams("sac", TOWER), "use_sde": True}}
    (tmp_path / "sde.yaml").write_text(yaml.safe_dump(sde))
    settings = study_settings(
        "sac", TOWER, env_kwargs=SHORT, spaces=tmp_path / "space.yaml", hyperparams=tmp_path / "sde.yaml"
    )
    assert "log_std_init" in settings["space"]  # with use_sde it is a real dimension
    packaged = study_settings("sac", TOWER, env_kwargs=SHORT, vec_env="dummy")["space"]
    assert "log_std_init" not in packaged and "action_repeat" in packaged


SAC_HP = {
    TOWER: {
        "n_timesteps": 256,
        "policy": "MlpPolicy",
        "n_envs": 1,
        "normalize": "{'norm_obs': True, 'norm_reward': False}",
        "buffer_size": 1000,
        "learning_starts": 0,
        "batch_size": 16,
        "train_freq": 4,
        "gradient_steps": 1,
        "policy_kwargs": "dict(net_arch=[8, 8])",
    }
}
HELD_SPACE = {
    "sac": {
        "learning_rate": {"type": "float", "low": 1.0e-4, "high": 1.0e-3, "log": True},
        "action_repeat": {"type": "categorical", "choices": [2, 4]},
    }
}


def test_a_study_samples_the_action_repeat_and_its_trials_train_and_export_with_it(tmp_path):
    """``action_repeat`` in a space is a TrainConfig field, not an SB3 argument: each trial trains and
    validates with its sampled hold, in env steps; best.yaml names the flag; the base entry is the one at
    one decision per step (not enqueued where the space cannot give 1) unless ``--base-action-repeat``
    gives its hold; a fixed ``--action-repeat`` is not sampled."""
    hp, spaces = _inputs(tmp_path, space=HELD_SPACE, hyperparams=SAC_HP)
    common = dict(timesteps=256, n_envs=1, eval_freq=128, eval_episodes=2, env_kwargs=SHORT, hyperparams=hp)
    fixed = study_settings("sac", TOWER, vec_env="dummy", spaces=spaces, action_repeat=4, **common)
    assert fixed["action_repeat"] == 4 and "action_repeat" not in fixed["space"]
    settings = study_settings("sac", TOWER, vec_env="dummy", spaces=spaces, **common)
    assert settings["action_repeat"] is None and "action_repeat" in settings["space"]
    assert base_params(settings) == (None, "the base entry's action_repeat 1 is not in the space")
    assert base_params(settings, action_repeat=4) == ({"learning_rate": 3e-4, "action_repeat": 4}, "")  # SB3's lr
    with pytest.raises(ValueError, match="this study's hold is fixed at 4"):
        run_tune(fixed, trials=1, out=tmp_path / "fixed", base_action_repeat=2)
    with pytest.raises(ValueError, match="--base-action-repeat must be"):
        run_tune(settings, trials=1, out=tmp_path / "zero", base_action_repeat=0)

    out = tmp_path / "study"
    run_tune(settings, trials=2, out=out, verbose=0, base_action_repeat=4)
    study = _load(out, "sac-TowerCrane-v1")
    assert [t.state for t in study.trials] == [STATES.COMPLETE] * 2
    assert study.trials[0].params["action_repeat"] == 4 and study.trials[0].user_attrs["enqueued"] == "base entry"
    for t in study.trials:
        run_dir = out / "trials" / str(t.number)
        record = yaml.safe_load((run_dir / "config.yaml").read_text())
        assert record["action_repeat"] == t.params["action_repeat"] == t.user_attrs["action_repeat"]
        assert [r.env_steps for r in read_scores(run_dir / "scores.csv")] == [0, 128, 256]
        assert read_selection(run_dir / "best")["action_repeat"] == t.params["action_repeat"]
    best = max(study.trials, key=lambda t: t.value)
    k = best.params["action_repeat"]
    assert (
        f"# each decision held for {k} env steps: crane-rl train --action-repeat {k}" in (out / "best.yaml").read_text()
    )


def test_a_study_stored_before_the_action_repeat_setting_resumes_as_one_decision_per_step(tmp_path):
    settings = _settings(tmp_path)
    assert settings["action_repeat"] == 1  # the space does not sample it
    url = f"sqlite:///{tmp_path / 'old.db'}"
    study = open_study(url, "old", settings)
    study.set_user_attr(SETTINGS_ATTR, {k: v for k, v in settings.items() if k != "action_repeat"})
    open_study(url, "old", settings)  # as that study ran: accepted
    with pytest.raises(ValueError, match="action_repeat: 1 -> 2"):
        open_study(url, "old", {**settings, "action_repeat": 2})


def test_a_held_trial_is_told_its_validations_at_the_marks_it_validated_just_past(tmp_path):
    """At K = 3 a mark every 128 env steps falls inside a decision: the validations run at 129 and 258 env
    steps (the budget of 256 rounded up to whole decisions), and the pruner is told them at 128 and 256,
    the steps at which trials of other K report theirs; the run's end (SAC collects 4 decisions at a time:
    88 decisions, 264 env steps) is validated once more and told at its own step."""
    hp, spaces = _inputs(tmp_path, space=HELD_SPACE, hyperparams=SAC_HP)
    settings = study_settings(
        "sac", TOWER, timesteps=256, n_envs=1, vec_env="dummy", eval_freq=128, eval_episodes=2,
        env_kwargs=SHORT, hyperparams=hp, spaces=spaces, action_repeat=3,
    )  # fmt: skip
    run_tune(settings, trials=1, out=tmp_path / "study", verbose=0)
    (trial,) = _load(tmp_path / "study", "sac-TowerCrane-v1").trials
    assert trial.state == STATES.COMPLETE
    rows = read_scores(tmp_path / "study" / "trials" / "0" / "scores.csv")
    assert [r.env_steps for r in rows] == [0, 129, 258, 264]
    assert trial.intermediate_values == {128: rows[1].iqm_score, 256: rows[2].iqm_score, 264: rows[3].iqm_score}

"""A campaign of bad inputs: env kwargs, scenarios, actions, hyperparameters, training configs, YAML
files, model folders, result files and CLI flags. Each case must end in a named error whose message
names the problem (never a raw traceback from deep inside a library), and nothing may be lost:
refused evaluations write nothing, a refused leaderboard writes nothing.
"""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import crane_rl  # noqa: F401
from crane_rl.baselines import TrainConfig, make_policy
from crane_rl.baselines.hyperparams import load_hyperparams
from crane_rl.cli import main as cli_main
from crane_rl.control.gains import load_dpf_settings
from crane_rl.envs.base import EnvStateError
from crane_rl.evaluation.evaluate import EvaluationError, evaluate
from crane_rl.evaluation.leaderboard import LeaderboardError, build_leaderboard
from crane_rl.evaluation.sweep.config import SweepError, load_sweep_config
from crane_rl.util.checks import LimitError

QUICK = "tower_quick"
TOWER = "crane_rl/TowerCrane-v1"
SHIP = "crane_rl/ShipCrane-v1"
NAN, INF = float("nan"), float("inf")

# ----------------------------------------------------------------------------- env kwargs

ENV_KWARGS = [
    ({"history_s": 0}, "history_s must be in"),
    ({"history_s": -1}, "history_s must be in"),
    ({"history_s": NAN}, "history_s must be in"),
    ({"history_s": "abc"}, "history_s must be a number"),
    ({"history_s": 1e7}, "history_s must be at most 60"),
    ({"episode_s": -1}, "episode_s must be in"),
    ({"episode_s": 0}, "episode_s must be in"),
    ({"episode_s": NAN}, "episode_s must be in"),
    ({"episode_s": INF}, "episode_s must be in"),
    ({"episode_s": 1e6}, "episode_s must be at most 3600"),
    ({"sway_limit_deg": 0}, "sway_limit_deg must be in"),
    ({"sway_limit_deg": 500}, "sway_limit_deg must be in"),
    ({"sway_limit_deg": NAN}, "sway_limit_deg must be in"),
    ({"physics_hz": 250}, "must be an integer multiple of control_hz"),
    ({"physics_hz": -240}, "physics_hz must be in"),
    ({"control_hz": 0}, "control_hz must be in"),
    ({"benchmark_version": 7}, "benchmark_version must be one of"),
    ({"action_mode": "teleport"}, "action_mode must be one of"),
    ({"render_mode": "cinema"}, "render_mode must be one of"),
    ({"bogus": 1}, r"unknown TowerCraneEnv option\(s\) \['bogus'\]"),
    ({"reward": {"bogus": 1}}, r"unknown reward key\(s\) \['bogus'\]"),
    ({"scene": {"bogus": 1}}, r"unknown tower crane config key\(s\)"),
    ({"scenario": {"bogus": 1}}, r"unknown tower scenario key\(s\)"),
    ({"scenario": {"duration_s": 1e6}}, "duration_s must be at most 3600"),
]


@pytest.mark.parametrize("kwargs, message", ENV_KWARGS, ids=[str(k) for k, _ in ENV_KWARGS])
def test_bad_env_kwargs(kwargs, message):
    with pytest.raises(ValueError, match=message):
        gym.make(TOWER, **kwargs)


def test_limit_error_is_a_value_error():
    with pytest.raises(LimitError):
        gym.make(SHIP, history_s=61)


# ----------------------------------------------------------------------------- scenarios

TOWER_SCENARIOS = [
    ({"duration_s": 0}, "duration_s must be in"),
    ({"duration_s": -5}, "duration_s must be in"),
    ({"duration_s": NAN}, "duration_s must be in"),
    ({"duration_s": 1e6}, "duration_s must be at most 3600"),
    ({"task": "fly"}, "scenario task must be one of"),
    ({"trolley_target": INF}, "trolley_target must be in"),
    ({"trolley_target": NAN}, "trolley_target must be in"),
    ({"trolley_target": -1.0}, "trolley_target must be in"),
    ({"trolley_target": 500.0}, "trolley_target must be in"),
    ({"trolley0": NAN}, "trolley0 must be in"),
    ({"gust_force": NAN}, "gust_force must be in"),
    ({"gust_force": INF}, "gust_force must be in"),
    ({"gust_force": 1e5}, "gust_force must be in"),
    ({"gust_start_s": NAN}, "gust_start_s must be in"),
    ({"gust_start_s": -1.0}, "gust_start_s must be in"),
    ({"gust_start_s": 1e7}, "gust_start_s must be in"),
    ({"gust_duration_s": -1.0}, "gust_duration_s must be in"),
    ({"gust_duration_s": INF}, "gust_duration_s must be in"),
    ({"gust_heading_deg": NAN}, "gust_heading_deg must be in"),
    ({"jib0_deg": INF}, "jib0_deg must be in"),
    ({"rotation_deg": 1e9}, "rotation_deg must be in"),
    ({"cable_length": 0.0}, "cable_length must be in"),
    ({"cable_length": 100.0}, "cable_length must be in"),
    ({"payload_mass": 0.0}, "payload_mass must be in"),
    ({"payload_mass": -1.0}, "payload_mass must be in"),
    ({"sway_in0_deg": 95.0}, r"sway_in \(deg\) must be in"),
    ({"sensor_noise_deg": -1.0}, "sensor_noise_deg must be in"),
    ({"sensor_noise_deg": 20.0}, "sensor_noise_deg must be in"),
    ({"latency_steps": -1}, "latency_steps must be an integer"),
    ({"latency_steps": 1.5}, "latency_steps must be an integer"),
    ({"latency_steps": True}, "latency_steps must be an integer"),
    ({"latency_steps": 1000}, "latency_steps must be an integer"),
    ({"drive_lag_s": -1.0}, "drive_lag_s must be in"),
    ({"damping_scale": -1.0}, "damping_scale must be in"),
    ({"cable_length_error": 0.9}, "cable_length_error must be in"),
    ({"warp": 9}, r"unknown tower scenario key\(s\) \['warp'\]"),
]

SHIP_SCENARIOS = [
    ({"hs": 0.0}, "hs must be in"),
    ({"hs": -1.0}, "hs must be in"),
    ({"hs": 50.0}, "hs must be in"),
    ({"hs": NAN}, "hs must be in"),
    ({"tp": 0.0}, "tp must be in"),
    ({"tp": 0.5}, "tp must be in"),
    ({"tp": 100.0}, "tp must be in"),
    ({"sea": "lava"}, "scenario sea must be one of"),
    ({"sea": "csv"}, "scenario sea 'csv' needs motion_csv"),
    ({"duration_s": 1e6}, "duration_s must be at most 3600"),
    ({"heading_deg": NAN}, "heading_deg must be in"),
    ({"gamma": 0.0}, "gamma must be in"),
    ({"mru_noise": -1.0}, "mru_noise must be in"),
    ({"task_period_s": 0.0}, "task_period_s must be in"),
    ({"roll_amp_deg": 90.0}, "roll_amp_deg must be in"),
    ({"task": "dance"}, "scenario task must be one of"),
]


@pytest.fixture(scope="module")
def tower_env():
    env = gym.make(TOWER)
    yield env
    env.close()


@pytest.fixture(scope="module")
def ship_env():
    env = gym.make(SHIP)
    yield env
    env.close()


@pytest.mark.parametrize("scenario, message", TOWER_SCENARIOS, ids=[str(k) for k, _ in TOWER_SCENARIOS])
def test_bad_tower_scenario(tower_env, scenario, message):
    with pytest.raises(ValueError, match=message):
        tower_env.reset(seed=0, options={"scenario": scenario})
    tower_env.reset(seed=0)  # the env is still usable


@pytest.mark.parametrize("scenario, message", SHIP_SCENARIOS, ids=[str(k) for k, _ in SHIP_SCENARIOS])
def test_bad_ship_scenario(ship_env, scenario, message):
    with pytest.raises(ValueError, match=message):
        ship_env.reset(seed=0, options={"scenario": scenario})


def test_bad_reset_option(tower_env):
    with pytest.raises(ValueError, match=r"unknown reset option\(s\) \['scenarios'\]"):
        tower_env.reset(options={"scenarios": {}})


# ----------------------------------------------------------------------------- actions

ACTIONS = [
    ("ab", "action must be 2 numbers"),
    (["a", "b"], "action must be 2 numbers"),
    ({}, "action must be 2 numbers"),
    (object(), "action must be 2 numbers"),
    ([1j, 0.0], "action must be 2 numbers"),
    (None, r"action must have shape \(2,\)"),
    ([0.0, 0.0, 0.0], r"action must have shape \(2,\)"),
    ([[0.0, 0.0]], r"action must have shape \(2,\)"),
    ([NAN, 0.0], "action contains NaN or inf"),
    ([0.0, INF], "action contains NaN or inf"),
    ([-INF, 0.0], "action contains NaN or inf"),
]


@pytest.mark.parametrize("action, message", ACTIONS, ids=[repr(a)[:20] for a, _ in ACTIONS])
def test_bad_action(tower_env, action, message):
    env = tower_env.unwrapped  # (gym.make's passive checker inspects only the first step)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=message):
        env.step(action)
    env.step(np.zeros(2))  # and the episode goes on


def test_step_before_reset_and_after_close():
    env = gym.make(TOWER).unwrapped
    with pytest.raises(EnvStateError, match=r"step\(\) before reset\(\)"):
        env.step(np.zeros(2))
    env.reset(seed=0)
    env.close()
    with pytest.raises(EnvStateError, match=r"step\(\) after close\(\)"):
        env.step(np.zeros(2))
    with pytest.raises(EnvStateError, match=r"reset\(\) after close\(\)"):
        env.reset(seed=0)


# ----------------------------------------------------------------------------- hyperparameters and TrainConfig

PPO_HP = [
    ({"n_steps": "abc"}, "n_steps must be an integer >= 1"),
    ({"n_steps": 0}, "n_steps must be an integer >= 1"),
    ({"n_steps": 1.5}, "n_steps must be an integer >= 1"),
    ({"batch_size": True}, "batch_size must be an integer >= 1"),
    ({"batch_size": -4}, "batch_size must be an integer >= 1"),
    ({"n_epochs": 0}, "n_epochs must be an integer >= 1"),
    ({"gamma": 0.0}, r"gamma must be a number in \(0, 1\]"),
    ({"gamma": 1.5}, r"gamma must be a number in \(0, 1\]"),
    ({"gamma": "high"}, r"gamma must be a number in \(0, 1\]"),
    ({"gae_lambda": 2.0}, r"gae_lambda must be a number in \[0, 1\]"),
    ({"learning_rate": -1}, "learning_rate must be a number >= 0"),
    ({"learning_rate": NAN}, "learning_rate must be a number >= 0"),
    ({"learning_rate": "lin_x"}, "learning_rate must be a number >= 0"),
    ({"learning_rate": "lin_-1"}, "learning_rate must be a number >= 0"),
    ({"clip_range": 0}, "clip_range must be a positive number"),
    ({"ent_coef": -1}, "ent_coef must be a number >= 0"),
    ({"vf_coef": NAN}, "vf_coef must be a number"),
    ({"max_grad_norm": 0}, "max_grad_norm must be a positive number"),
    ({"n_envs": 0}, r"n_envs must be an integer in \[1, 1024\]"),
    ({"n_envs": 5000}, r"n_envs must be an integer in \[1, 1024\]"),
    ({"n_timesteps": 0}, "n_timesteps must be a number of env steps >= 1"),
    ({"policy": 3}, "policy must be a policy name"),
    ({"policy_kwargs": 3}, "policy_kwargs must be a mapping"),
    ({"warp_drive": 1}, r"unknown hyperparameter key\(s\) \['warp_drive'\]"),
    ({"frame_stack": 4}, "not supported by crane-rl train"),
]
SAC_HP = [
    ({"buffer_size": 0}, "buffer_size must be an integer"),
    ({"tau": 0.0}, r"tau must be a number in \(0, 1\]"),
    ({"train_freq": [1, "year"]}, "train_freq must be an integer >= 1"),
    ({"train_freq": 0}, "train_freq must be an integer >= 1"),
    ({"gradient_steps": 0}, "gradient_steps must be an integer >= 1, or -1"),
    ({"learning_starts": -1}, "learning_starts must be an integer >= 0"),
    ({"ent_coef": "autox"}, "ent_coef must be a number >= 0, 'auto'"),
    ({"ent_coef": "auto_-0.1"}, "ent_coef must be a number >= 0, 'auto'"),
]


@pytest.mark.parametrize("override, message", PPO_HP, ids=[str(k) for k, _ in PPO_HP])
def test_bad_ppo_hyperparameter(override, message):
    with pytest.raises(ValueError, match=message):
        load_hyperparams("ppo", "crane_rl/TowerCrane-v0", overrides=override)


@pytest.mark.parametrize("override, message", SAC_HP, ids=[str(k) for k, _ in SAC_HP])
def test_bad_sac_hyperparameter(override, message):
    with pytest.raises(ValueError, match=message):
        load_hyperparams("sac", "crane_rl/TowerCrane-v0", overrides=override)


def test_good_special_hyperparameters_pass():
    load_hyperparams(
        "sac",
        "crane_rl/TowerCrane-v0",
        overrides={"ent_coef": "auto_0.1", "train_freq": [1, "step"], "gradient_steps": -1},
    )
    load_hyperparams("ppo", "crane_rl/TowerCrane-v0", overrides={"learning_rate": "lin_3e-4"})


TRAIN_CONFIGS = [
    ({"algo": "dqn"}, "TrainConfig.algo must be one of"),
    ({"env_id": "crane_rl/Nope-v0"}, "TrainConfig.env_id"),
    ({"seed": "x"}, "TrainConfig.seed must be an integer"),
    ({"timesteps": 0}, "TrainConfig.timesteps must be an integer >= 1"),
    ({"n_envs": 0}, "TrainConfig.n_envs must be an integer >= 1"),
    ({"vec_env": "threads"}, "TrainConfig.vec_env must be one of"),
    ({"residual": "yes"}, "TrainConfig.residual must be true or false"),
    ({"residual_scale": -1.0}, "TrainConfig.residual_scale must be a positive number"),
    ({"residual_base": "ppo"}, "TrainConfig.residual_base must be a built-in causal reference policy"),
    ({"eval_episodes": -1}, "TrainConfig.eval_episodes must be an integer >= 0"),
    ({"env_kwargs": [1]}, "TrainConfig.env_kwargs must be a mapping"),
    ({"params": 5}, "TrainConfig.params must be a mapping"),
    ({"run_dir": 5}, "TrainConfig.run_dir must be a path"),
]


@pytest.mark.parametrize("change, message", TRAIN_CONFIGS, ids=[str(k) for k, _ in TRAIN_CONFIGS])
def test_bad_train_config(change, message):
    values = {"algo": "ppo", "env_id": "crane_rl/TowerCrane-v0", "seed": 0, **change}
    with pytest.raises(ValueError, match=message):
        TrainConfig(**values)


# ----------------------------------------------------------------------------- YAML files

BAD_YAML = "crane_rl/TowerCrane-v0:\n  n_steps: [64\n  gamma: 0.99\n"


def test_yaml_syntax_error_names_file_and_line(tmp_path):
    path = tmp_path / "ppo.yaml"
    path.write_text(BAD_YAML)
    with pytest.raises(ValueError, match=rf"{path}:\d+:\d+: YAML syntax error"):
        load_hyperparams("ppo", "crane_rl/TowerCrane-v0", path)


def test_sweep_yaml_syntax_error_names_file_and_line(tmp_path):
    path = tmp_path / "sweep.yaml"
    path.write_text("name: x\nalgos: [ppo\n")
    with pytest.raises(SweepError, match=r"sweep\.yaml:\d+:\d+: YAML syntax error"):
        load_sweep_config(path)


def test_gains_yaml_syntax_error_names_file_and_line(tmp_path):
    path = tmp_path / "gains.yaml"
    path.write_text("ship: {k: [1, 2\n")
    with pytest.raises(ValueError, match=r"gains\.yaml:\d+:\d+: YAML syntax error"):
        load_dpf_settings("ship", path)


# ----------------------------------------------------------------------------- model folders

MODEL = Path(__file__).resolve().parents[1] / "results" / "models" / "ppo" / "tower" / "seed0"


def _model_case(tmp_path: Path, case: str) -> Path:
    folder = tmp_path / "model"
    if case == "missing":
        return folder
    if case in ("empty",):
        folder.mkdir()
        return folder
    shutil.copytree(MODEL, folder)
    if case == "json_garbage":
        (folder / "model.json").write_text("{nope")
    elif case == "json_empty":
        (folder / "model.json").write_text("{}")
    elif case == "json_list":
        (folder / "model.json").write_text("[]")
    elif case == "weights_garbage":
        (folder / "policy.pt").write_bytes(b"not torch")
    elif case == "weights_missing":
        (folder / "policy.pt").unlink()
    elif case == "normalization_garbage":
        (folder / "normalization.json").write_text("{nope")
    elif case == "zip_garbage":
        shutil.rmtree(folder)
        folder.mkdir()
        (folder / "model.zip").write_bytes(b"PK not a zip")
    return folder


MODEL_CASES = [
    ("missing", "model file not found"),
    ("empty", "cannot build policy"),
    ("json_garbage", "cannot build policy"),
    ("json_empty", "cannot build policy"),
    ("json_list", "cannot build policy"),
    ("weights_garbage", "cannot build policy"),
    ("weights_missing", "cannot build policy"),
    ("normalization_garbage", "cannot build policy"),
    ("zip_garbage", "cannot build policy"),
]


@pytest.mark.parametrize("case, message", MODEL_CASES, ids=[c for c, _ in MODEL_CASES])
def test_bad_model_folder_writes_nothing(tmp_path, case, message):
    folder = _model_case(tmp_path, case)
    out = tmp_path / "out"
    with pytest.raises(EvaluationError, match=message):
        evaluate(str(folder), QUICK, label="m", out_dir=out, progress=False)
    assert not out.exists()


def test_make_policy_unknown_name(tower_env):
    with pytest.raises(ValueError):
        make_policy("no-such-policy", tower_env)


# ----------------------------------------------------------------------------- result files


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    out = tmp_path_factory.mktemp("results")
    for policy in ("zero", "dpf"):
        evaluate(policy, QUICK, out_dir=out, workers=1, progress=False)
    return out


def _metric(key: str, value):
    """Set ``key`` of the first episode to ``value`` in CSV and JSON, with a matching csv_sha256."""

    def edit(folder: Path) -> None:
        summary = json.loads((folder / "dpf.json").read_text())
        lines = (folder / "dpf.csv").read_text().splitlines()
        header = lines[0].split(",")
        row = dict(zip(header, lines[1].split(",")))
        row[key] = repr(float(value))
        summary["episodes"][0][key] = None if value != value else value
        lines[1] = ",".join(row[h] for h in header)
        text = "\n".join(lines) + "\n"
        summary["csv_sha256"] = hashlib.sha256(text.encode()).hexdigest()
        (folder / "dpf.csv").write_text(text)
        (folder / "dpf.json").write_text(json.dumps(summary))

    return edit


def _summary(change):
    def edit(folder: Path) -> None:
        data = json.loads((folder / "dpf.json").read_text())
        change(data)
        (folder / "dpf.json").write_text(json.dumps(data))

    return edit


def _text(name: str, text: str):
    def edit(folder: Path) -> None:
        (folder / name).write_text(text)

    return edit


RESULT_CASES = [
    ("json_garbage", _text("dpf.json", "{nope"), "unreadable"),
    ("json_list", _text("dpf.json", "[]"), "not a crane-rl evaluation summary"),
    ("format", _summary(lambda d: d.update(format="other/1")), "not a crane-rl evaluation summary"),
    ("suite", _summary(lambda d: d.update(suite="nope")), "unknown suite 'nope'"),
    ("partial", _summary(lambda d: d.update(complete=False)), "partial run"),
    ("csv_path", _summary(lambda d: d.update(csv="../../x.csv")), "is not a file name beside it"),
    ("csv_hash", _summary(lambda d: d.update(csv_sha256="0" * 64)), "sha256 differs from the csv_sha256"),
    ("run_name", _summary(lambda d: d.update(run="dpf2")), "under another file name"),
    ("episodes", _summary(lambda d: d.update(episodes=d["episodes"][:1])), "scenarios differ"),
    ("csv_garbage", _text("dpf.csv", "a,b\n1,2\n"), "sha256 differs"),
    ("negative_rms", _metric("rms_sway_deg", -1.0), "is negative"),
    ("nan_rms", _metric("rms_sway_deg", NAN), "is not finite"),
    ("inf_peak", _metric("peak_sway_deg", INF), "is not finite"),
    ("workability", _metric("workability", 1.5), "is a fraction above 1"),
    ("saturation", _metric("saturation", 2.0), "is a fraction above 1"),
    ("diverged", _metric("diverged", 0.5), "is a flag other than 0 / 1"),
    ("return", _metric("episode_return", 5.0), "episode_return 5.0 > 0"),
    ("rms_in_above_peak", _metric("rms_sway_in_deg", 1e3), "rms_sway_in_deg .* above peak_sway_in_deg"),
    ("rms_above_peaks", _metric("rms_sway_deg", 1e3), "rms_sway_deg .* above its planes' peaks"),
    ("peak_not_max", _metric("peak_sway_deg", 1e3), "is not its planes' larger peak"),
    ("tracking", _metric("tracking_rms_m", 1e3), "tracking_rms_m .* above tracking_max_m"),
]


@pytest.mark.parametrize("case, edit, message", RESULT_CASES, ids=[c for c, _, _ in RESULT_CASES])
def test_bad_result_file_is_refused_and_nothing_written(results, tmp_path, case, edit, message):
    copy = tmp_path / "eval"
    shutil.copytree(results, copy)
    edit(copy / QUICK)
    with pytest.raises(LeaderboardError, match=message):
        build_leaderboard(copy, tmp_path / "lb", n_boot=10, plots=False)
    assert not (tmp_path / "lb").exists()


# ----------------------------------------------------------------------------- CLI flags

CLI_CASES = [
    (["evaluate", "zero", "--suite", QUICK, "--workers", "0"], "--workers"),
    (["evaluate", "zero", "--suite", QUICK, "--episodes", "0"], "--episodes"),
    (["evaluate", "zero", "--suite", QUICK, "--episodes", "999"], "--episodes must be in"),
    (["evaluate", "zero", "--suite", "nope"], "unknown suite"),
    (["evaluate", "zero", "--suite", QUICK, "--seed-label", "-1"], "--seed-label"),
    (["evaluate", "zero", "--suite", QUICK, "--label", "bad label"], "may only contain"),
    (["evaluate", "zero", "--suite", QUICK, "--label", "dpf"], "reserved for the reference policy"),
    (["evaluate", "zero", "--suite", QUICK, "--label", "x-seed1", "--seed-label", "1"], "already ends in -seed"),
    (["evaluate", "zero", "--suite", "tower_train"], "training distribution"),
    (["leaderboard", "--results", "nowhere"], "does not exist"),
    (["leaderboard", "--sample", "0"], "--sample"),
    (["train", "--algo", "dqn", "--env", TOWER, "--seed", "0"], "--algo"),
    (["train", "--algo", "ppo", "--env", TOWER, "--seed", "0", "--env-kwargs", "[1]"], "must be a JSON object"),
    (["train", "--algo", "ppo", "--env", TOWER, "--seed", "0", "--env-kwargs", "{x"], "must be a JSON object"),
    (["train", "--algo", "ppo", "--env", TOWER, "--seed", "0", "--params", "foo"], "expects KEY=VALUE"),
    (["train", "--algo", "ppo", "--env", "crane_rl/Nope-v0", "--seed", "0"], "env_id"),
    (["sweep", "no-such-sweep"], "sweep config not found"),
]


@pytest.mark.parametrize("argv, message", CLI_CASES, ids=[" ".join(a[:1] + a[-2:]) for a, _ in CLI_CASES])
def test_bad_cli_flags_exit_2_with_a_message(tmp_path, monkeypatch, capsys, argv, message):
    monkeypatch.chdir(tmp_path)
    try:
        code = cli_main(argv)
    except SystemExit as exc:  # argparse's own refusals
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2 and message in err and "Traceback" not in err
    assert not any(tmp_path.iterdir())  # nothing written

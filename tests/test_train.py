"""crane-rl train: CI-sized PPO/SAC runs end to end, reloading, resume, residual control, config errors."""

from __future__ import annotations

import json
from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest
import yaml

pytest.importorskip("stable_baselines3")

import crane_rl  # noqa: E402,F401
from crane_rl.baselines import TrainConfig, load_trained, make_policy, train  # noqa: E402
from crane_rl.baselines.hyperparams import (  # noqa: E402
    ALGOS,
    load_hyperparams,
    parse_policy_kwargs,
    resolve_hyperparams,
)
from crane_rl.baselines.residual import ResidualActionWrapper, ResidualPolicy, zero_init_residual  # noqa: E402
from crane_rl.baselines.runfiles import latest_checkpoint  # noqa: E402
from crane_rl.baselines.safe_model import load_weights  # noqa: E402
from crane_rl.baselines.train_cli import config_from_args  # noqa: E402
from crane_rl.baselines.training import run_training  # noqa: E402
from crane_rl.baselines.training_envs import eval_scenarios  # noqa: E402
from crane_rl.cli import main as cli_main  # noqa: E402


def main(argv: list[str]) -> int:
    """``crane-rl train ARGV`` through the one command-line entry point."""
    return cli_main(["train", *argv])


TOWER = "crane_rl/TowerCrane-v0"
SHORT = json.dumps({"episode_s": 2.0})  # 40 control steps per episode
PPO_CI = ["n_steps=64", "batch_size=64", "n_epochs=2", "policy_kwargs=dict(net_arch=[16, 16])"]
SAC_CI = ["learning_starts=64", "batch_size=32", "buffer_size=1000", "policy_kwargs=dict(net_arch=[16, 16])"]


def _argv(algo, run_dir, timesteps, params, *extra, n_envs=1):
    return [
        "--algo",
        algo,
        "--env",
        TOWER,
        "--seed",
        "3",
        "--timesteps",
        str(timesteps),
        "--n-envs",
        str(n_envs),
        "--run-dir",
        str(run_dir),
        "--env-kwargs",
        SHORT,
        "--eval-episodes",
        "1",
        "--eval-freq",
        "128",
        "--checkpoint-freq",
        "128",
        "--verbose",
        "0",
        "--params",
        *params,
        *extra,
    ]


def _args(*args, **kwargs) -> TrainConfig:
    """The TrainConfig of ``crane-rl train`` with :func:`_argv`'s flags."""
    return config_from_args(_argv(*args, **kwargs))


def _raw_obs(n=5, seed=0):
    env = gym.make(TOWER, episode_s=2.0)
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for _ in range(n - 1):
        obs, *_ = env.step(env.action_space.sample())
        out.append(obs)
    env.close()
    return np.stack(out)


def _check_run_files(run_dir):
    for name in ("model.zip", "vecnormalize.pkl", "config.yaml", "provenance.json"):
        assert (run_dir / name).is_file(), name
    prov = json.loads((run_dir / "provenance.json").read_text())
    assert prov["version"] == crane_rl.__version__ and prov["seed"] == 3
    assert {"torch", "stable_baselines3", "gymnasium", "pybullet"} <= set(prov["libraries"])
    assert "git_commit" in prov and prov["timestamp"]
    config = yaml.safe_load((run_dir / "config.yaml").read_text())
    assert config["env_id"] == TOWER and config["cli"]["seed"] == 3
    assert config["eval"]["scenarios"] == eval_scenarios(TOWER, 1)
    assert list((run_dir / "tb").iterdir()), "no TensorBoard logs"
    assert (run_dir / "evaluations.npz").is_file()
    return config


def _same_actions(result, run_dir):
    obs = _raw_obs()
    policy = load_trained(run_dir, gym.make(TOWER, episode_s=2.0))
    norm = result.vec_normalize.normalize_obs(obs)
    expected, _ = result.model.predict(norm, deterministic=True)
    got, _ = policy.predict(obs, deterministic=True)
    np.testing.assert_array_equal(got, expected)
    single, _ = policy.predict(obs[0], deterministic=True)  # unbatched (batched BLAS may differ by 1 ulp)
    np.testing.assert_array_equal(single, result.model.predict(norm[0], deterministic=True)[0])


def test_ppo_end_to_end_reload_and_resume(tmp_path):
    run_dir = tmp_path / "ppo"
    # SubprocVecEnv path (2 envs), through the CLI function
    assert main(_argv("ppo", run_dir, 256, PPO_CI, n_envs=2)) == 0
    config = _check_run_files(run_dir)
    assert config["resolved"]["n_envs"] == 2 and config["resolved"]["vec_normalize"]["norm_obs"] is True
    assert (run_dir / "best" / "best_model.zip").is_file() and (run_dir / "best" / "vecnormalize.pkl").is_file()
    steps, _ = latest_checkpoint(run_dir)
    assert steps == 256 and (run_dir / "checkpoints" / "vecnormalize_256_steps.pkl").is_file()

    # resume to 512 total: continues the count from the checkpoint, reloads VecNormalize
    result = run_training(_args("ppo", run_dir, 512, PPO_CI, "--resume", n_envs=2))
    assert result.num_timesteps == 512
    assert result.vec_normalize.obs_rms.count > 256  # statistics carried over, not restarted
    prov = json.loads((run_dir / "provenance.json").read_text())
    assert [s["from_timesteps"] for s in prov["training"]] == [0, 256] and prov["resumes"]
    evals = np.load(run_dir / "evaluations.npz")
    assert list(evals["timesteps"]) == [128, 256, 384, 512]
    _same_actions(result, run_dir)


def test_sac_end_to_end_reload_and_resume(tmp_path):
    run_dir = tmp_path / "sac"
    result = run_training(_args("sac", run_dir, 192, SAC_CI))
    _check_run_files(run_dir)
    assert result.num_timesteps == 192
    _same_actions(result, run_dir)
    buffers = sorted((run_dir / "checkpoints").glob("replay_buffer_*_steps.pkl"))
    # the two latest kept (a resume falls back to the previous checkpoint if the latest is corrupt)
    assert [b.name for b in buffers] == ["replay_buffer_128_steps.pkl", "replay_buffer_192_steps.pkl"]

    resumed = run_training(_args("sac", run_dir, 256, SAC_CI, "--resume"))
    assert resumed.num_timesteps == 256
    assert resumed.model.replay_buffer.size() == 256  # replay buffer reloaded (192) and extended
    _same_actions(resumed, run_dir)


def test_resume_without_checkpoint_and_existing_run_errors(tmp_path, capsys):
    assert main(_argv("ppo", tmp_path / "none", 128, PPO_CI, "--resume")) == 2
    assert "no checkpoint" in capsys.readouterr().err


def test_residual_training_starts_from_base_and_reloads(tmp_path):
    run_dir = tmp_path / "res"
    result = run_training(
        _args(
            "ppo",
            run_dir,
            128,
            PPO_CI + ["learning_rate=0.0"],
            "--residual",
            "--residual-base",
            "dpf",
            "--eval-episodes",
            "0",
            "--vec-env",
            "dummy",
            n_envs=2,
        )
    )
    assert result.num_timesteps == 128
    config = yaml.safe_load((run_dir / "config.yaml").read_text())
    assert config["residual"] == {"base": "dpf", "scale": 0.5}
    env = gym.make(TOWER, episode_s=2.0)
    policy = load_trained(run_dir, env)
    assert isinstance(policy, ResidualPolicy)
    dpf = make_policy("dpf", env)
    obs = _raw_obs()
    # learning rate 0: the zero-initialised residual is still exactly 0, so the policy is DPF
    residual, _ = result.model.predict(result.vec_normalize.normalize_obs(obs), deterministic=True)
    np.testing.assert_array_equal(residual, 0.0)
    np.testing.assert_allclose(policy.predict(obs)[0], dpf.predict(obs)[0], atol=1e-7)
    # make_policy(path) goes through load_trained
    np.testing.assert_allclose(
        make_policy(str(run_dir), env, allow_pickle=True).predict(obs)[0], dpf.predict(obs)[0], atol=1e-7
    )


def test_a_residual_on_dpf_in_the_offset_ff_mode_trains_exports_and_acts_as_dpf_there(tmp_path):
    """The offset mode that holds DPF (``target_offset_ff``) on the training path: batched backend,
    weights-only export with its action mode, and the PyBullet env of that mode loads it as DPF."""
    env_id, kwargs = "crane_rl/TowerCrane-v1", {"episode_s": 2.0, "action_mode": "target_offset_ff"}
    run_dir, weights = tmp_path / "res_ff", tmp_path / "res_ff_weights"
    config = TrainConfig(
        algo="ppo",
        env_id=env_id,
        seed=0,
        residual=True,
        timesteps=128,
        n_envs=2,
        vec_env="batched",
        run_dir=run_dir,
        env_kwargs=kwargs,
        params={
            "n_steps": 64,
            "batch_size": 64,
            "n_epochs": 1,
            "learning_rate": 0.0,
            "policy_kwargs": "dict(net_arch=[8, 8])",
        },
        eval_episodes=0,
        export_weights=weights,
        verbose=0,
    )
    run_training(config)
    assert json.loads((weights / "model.json").read_text())["action_mode"] == "target_offset_ff"
    env = gym.make(env_id, **kwargs)
    obs, _ = env.reset(seed=0)
    batch = [obs]
    for _ in range(4):
        obs, *_ = env.step(env.action_space.sample())
        batch.append(obs)
    batch = np.stack(batch)
    np.testing.assert_allclose(
        load_weights(weights, env).predict(batch)[0], make_policy("dpf", env).predict(batch)[0], atol=1e-7
    )
    with pytest.raises(ValueError, match="target_offset_ff"):
        load_weights(weights, gym.make(env_id, episode_s=2.0, action_mode="target_offset"))


class _ConstantBase:
    def __init__(self, action):
        self.action = np.asarray(action, dtype=np.float32)
        self.calls = 0

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        self.calls += 1
        assert np.asarray(obs).shape == (73,)
        return self.action.copy(), state


class _ZeroBase(_ConstantBase):
    def __init__(self):
        super().__init__([0.0, 0.0])


def test_residual_wrapper_zero_residual_applies_base_action():
    base = _ConstantBase([0.3, -0.2])
    wrapped = ResidualActionWrapper(gym.make(TOWER, episode_s=2.0), base, scale=0.5)
    direct = gym.make(TOWER, episode_s=2.0)
    obs_w, _ = wrapped.reset(seed=7)
    obs_d, _ = direct.reset(seed=7)
    np.testing.assert_array_equal(obs_w, obs_d)
    for _ in range(10):
        obs_w, r_w, *_, info = wrapped.step(np.zeros(2, dtype=np.float32))
        obs_d, r_d, *_ = direct.step(base.action)
        np.testing.assert_array_equal(info["applied_action"], info["base_action"])
        np.testing.assert_allclose(info["base_action"], base.action)
        np.testing.assert_array_equal(info["residual_action"], 0.0)
        np.testing.assert_array_equal(obs_w, obs_d)
        assert r_w == r_d
    assert base.calls == 10


def test_residual_wrapper_scale_and_clip():
    wrapped = ResidualActionWrapper(gym.make(TOWER, episode_s=2.0), _ConstantBase([0.8, -0.5]), scale=0.5)
    wrapped.reset(seed=0)
    *_, info = wrapped.step(np.array([1.0, 0.4], dtype=np.float32))
    np.testing.assert_allclose(info["applied_action"], [1.0, -0.3], atol=1e-6)  # 0.8 + 0.5 clipped to 1
    with pytest.raises(ValueError, match="scale"):
        ResidualActionWrapper(gym.make(TOWER), _ZeroBase(), scale=0.0)
    with pytest.raises(ValueError, match="shape"):
        wrapped.step(np.zeros(3))


@pytest.mark.parametrize("algo", ALGOS)
def test_zero_init_residual_gives_exactly_zero_action(algo):
    import stable_baselines3 as sb3

    cls = {"ppo": sb3.PPO, "sac": sb3.SAC}[algo]
    env = gym.make(TOWER, episode_s=2.0)
    model = cls("MlpPolicy", env, seed=0, device="cpu", policy_kwargs={"net_arch": [16, 16]})
    obs = np.random.default_rng(0).normal(size=(8, 73)).astype(np.float32)
    assert np.any(model.predict(obs, deterministic=True)[0] != 0.0)
    zero_init_residual(model)
    action, _ = model.predict(obs, deterministic=True)
    assert np.all(action == 0.0)


def test_unknown_hyperparameter_key_lists_valid_keys(tmp_path, capsys):
    assert main(_argv("ppo", tmp_path / "bad", 64, PPO_CI + ["n_step=64"])) == 2
    err = capsys.readouterr().err
    assert "unknown hyperparameter key(s) ['n_step']" in err
    assert "n_steps" in err and "n_timesteps" in err and "normalize" in err
    with pytest.raises(ValueError, match="buffer_size"):  # SAC's own keys are listed
        load_hyperparams("sac", TOWER, overrides={"n_steps_typo": 1})
    bad = tmp_path / "zoo.yaml"
    bad.write_text(yaml.safe_dump({TOWER: {"frame_stack": 4}}))
    with pytest.raises(ValueError, match="not supported"):
        load_hyperparams("ppo", TOWER, bad)


def test_unknown_env_id_lists_ids(tmp_path, capsys):
    assert (
        main(["--algo", "ppo", "--env", "crane_rl/NoSuchCrane-v0", "--seed", "0", "--run-dir", str(tmp_path / "x")])
        == 2
    )
    err = capsys.readouterr().err
    assert "crane_rl/NoSuchCrane-v0" in err and TOWER in err and "crane_rl/ShipCrane-v0" in err
    other = tmp_path / "other.yaml"
    other.write_text(yaml.safe_dump({"crane_rl/ShipCrane-v0": {"n_timesteps": 10}}))
    with pytest.raises(ValueError, match=r"env ids with hyperparameters: \['crane_rl/ShipCrane-v0'\]"):
        load_hyperparams("ppo", TOWER, other)


@pytest.mark.parametrize("algo", ALGOS)
def test_packaged_hyperparams_cover_every_env(algo):
    for env_id in crane_rl.ENV_IDS:
        res = resolve_hyperparams(algo, load_hyperparams(algo, env_id))
        assert res.policy == "MlpPolicy" and res.normalize["norm_obs"] is True
        assert res.n_timesteps >= 10_000
        assert isinstance(res.model_kwargs["policy_kwargs"]["net_arch"], list)


def test_policy_kwargs_are_read_as_a_mapping_from_text_or_refused():
    assert parse_policy_kwargs(None) == {} and parse_policy_kwargs({"net_arch": [8]}) == {"net_arch": [8]}
    assert parse_policy_kwargs("dict(net_arch=[64, 64], log_std_init=-2.0)") == {
        "net_arch": [64, 64],
        "log_std_init": -2.0,
    }
    with pytest.raises(ValueError, match="policy_kwargs must be a mapping"):
        parse_policy_kwargs("[64, 64]")
    with pytest.raises(ValueError, match="only literals, dict"):
        parse_policy_kwargs("dict(net_arch=open('x'))")


def test_train_config_api_runs_ppo_and_resume_continues(tmp_path):
    """The Python API: ``train(TrainConfig(...))`` returns the run folder; a resumed config continues it."""
    run_dir = tmp_path / "api"
    config = TrainConfig(
        algo="ppo",
        env_id=TOWER,
        seed=3,
        timesteps=128,
        n_envs=1,
        run_dir=str(run_dir),  # a str is accepted and normalised to a Path
        env_kwargs={"episode_s": 2.0},
        params={"n_steps": 64, "batch_size": 64, "n_epochs": 2, "policy_kwargs": "dict(net_arch=[16, 16])"},
        eval_episodes=1,
        eval_freq=64,
        checkpoint_freq=64,
        verbose=0,
    )
    assert config.run_dir == run_dir
    assert train(config) == run_dir
    stored = _check_run_files(run_dir)
    assert stored["cli"] == config.to_dict() and TrainConfig.from_dict(stored["cli"]) == config
    assert stored["resolved"]["n_timesteps"] == 128 and stored["hyperparams"]["n_steps"] == 64
    assert sorted(p.name for p in (run_dir / "checkpoints").glob("model_*_steps.zip")) == [
        "model_128_steps.zip",
        "model_64_steps.zip",
    ]
    with pytest.raises(ValueError, match="already holds a run"):
        train(config)

    resumed = replace(config, timesteps=256, resume=True)
    assert train(resumed) == run_dir
    assert latest_checkpoint(run_dir)[0] == 256
    prov = json.loads((run_dir / "provenance.json").read_text())
    assert [(s["from_timesteps"], s["to_timesteps"]) for s in prov["training"]] == [(0, 128), (128, 256)]
    assert len(prov["resumes"]) == 1 and prov["resumes"][0]["from_timesteps"] == 128
    assert list(np.load(run_dir / "evaluations.npz")["timesteps"]) == [64, 128, 192, 256]
    with pytest.raises(ValueError, match="--resume: seed 4 differs from the run's 3"):
        train(replace(resumed, seed=4))


@pytest.mark.parametrize(
    "change, message",
    [
        ({"algo": "dqn"}, "TrainConfig.algo must be one of ['ppo', 'sac'], got 'dqn'"),
        ({"env_id": "crane_rl/NoSuchCrane-v0"}, "TrainConfig.env_id: unknown env id 'crane_rl/NoSuchCrane-v0'"),
        ({"n_envs": 0}, "TrainConfig.n_envs must be an integer >= 1 or None, got 0"),
        ({"timesteps": "many"}, "TrainConfig.timesteps must be an integer >= 1 or None, got 'many'"),
        ({"eval_episodes": -1}, "TrainConfig.eval_episodes must be an integer >= 0 or None, got -1"),
        ({"residual": "yes"}, "TrainConfig.residual must be true or false, got 'yes'"),
        (
            {"residual_base": "ppo.zip"},
            "TrainConfig.residual_base must be a built-in causal reference policy ['zero', 'dpf'",
        ),
        ({"residual_scale": 0.0}, "TrainConfig.residual_scale must be a positive number, got 0.0"),
        ({"vec_env": "threads"}, "TrainConfig.vec_env must be one of ['subproc', 'dummy', 'batched'], got 'threads'"),
        ({"env_kwargs": '{"episode_s": 2}'}, "TrainConfig.env_kwargs must be a mapping with string keys"),
        ({"run_dir": 3}, "TrainConfig.run_dir must be a path (str or Path) or None, got 3"),
        ({"noise_correlation_s": -1.0}, "TrainConfig.noise_correlation_s must be a number >= 0 (s), got -1.0"),
        (
            {"algo": "sac", "noise_correlation_s": 1.0},
            "TrainConfig.noise_correlation_s must be 0 unless algo is 'ppo' (algo is 'sac'), got 1.0",
        ),
    ],
)
def test_bad_train_config_field_is_named(change, message):
    with pytest.raises(ValueError) as err:
        TrainConfig(**{"algo": "ppo", "env_id": TOWER, "seed": 0, **change})
    assert message in str(err.value)


def test_train_config_from_dict_refuses_unknown_fields():
    with pytest.raises(ValueError, match=r"unknown TrainConfig field\(s\) \['n_envz'\]; valid fields are \['algo'"):
        TrainConfig.from_dict({"algo": "ppo", "env_id": TOWER, "seed": 0, "n_envz": 2})

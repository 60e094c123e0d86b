"""Weights-only models: export, pickle-free reload with identical actions, gating, tamper checks."""

from __future__ import annotations

import argparse
import hashlib
import json
import pickle
import shutil

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

import crane_rl  # noqa: E402,F401
from crane_rl.baselines import load_trained, make_policy, train  # noqa: E402
from crane_rl.baselines.residual import ResidualPolicy  # noqa: E402
from crane_rl.baselines.safe_model import (  # noqa: E402
    WeightsFormatError,
    WeightsPolicy,
    add_export_parser,
    export_weights,
    filter_weights,
    is_weights_folder,
    load_weights,
)
from crane_rl.baselines.train_cli import config_from_args  # noqa: E402
from crane_rl.cli import main  # noqa: E402
from crane_rl.evaluation import evaluate as ev  # noqa: E402

TOWER = "crane_rl/TowerCrane-v0"
SHIP = "crane_rl/ShipCrane-v0"
SHORT = json.dumps({"episode_s": 2.0})
PARAMS = {
    "ppo": [
        "n_steps=64",
        "batch_size=64",
        "n_epochs=1",
        "policy_kwargs=dict(net_arch=[16, 16], activation_fn=nn.ReLU)",
    ],
    "sac": [
        "learning_starts=32",
        "batch_size=32",
        "buffer_size=500",
        "train_freq=8",
        "gradient_steps=1",
        "policy_kwargs=dict(net_arch=[16, 16])",
    ],
}


def _train(run_dir, algo, timesteps, *extra, seed=0, params=()):
    """A run through the ``crane-rl train`` flags (their mapping onto TrainConfig included)."""
    return train(
        config_from_args(
            [
                "--algo",
                algo,
                "--env",
                TOWER,
                "--seed",
                str(seed),
                "--timesteps",
                str(timesteps),
                "--n-envs",
                "1",
                "--vec-env",
                "dummy",
                "--run-dir",
                str(run_dir),
                "--env-kwargs",
                SHORT,
                "--eval-episodes",
                "0",
                "--checkpoint-freq",
                str(timesteps),
                "--verbose",
                "0",
                *extra,
                "--params",
                *PARAMS[algo],
                *params,
            ]
        )
    )


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Tiny PPO and SAC runs and a residual PPO run (learning rate 0), each exported once."""
    tmp = tmp_path_factory.mktemp("runs")
    out = {"ppo": _train(tmp / "ppo", "ppo", 128), "sac": _train(tmp / "sac", "sac", 64)}
    # residual on DPF; its train-time --export-weights hook writes a second export
    out["residual"] = _train(
        tmp / "res",
        "ppo",
        64,
        "--residual",
        "--export-weights",
        str(tmp / "res-hook"),
        seed=1,
        params=["learning_rate=0.0"],
    )
    weights = {k: export_weights(v, tmp / "weights" / k) for k, v in out.items()}
    weights["residual_hook"] = tmp / "res-hook"
    return out, weights


@pytest.fixture(scope="module")
def env():
    e = gym.make(TOWER, episode_s=2.0)
    yield e
    e.close()


def _raw_obs(env, n=6):
    obs, _ = env.reset(seed=5)
    out = [obs]
    rng = np.random.default_rng(0)
    for _ in range(n - 1):
        obs, *_ = env.step(rng.uniform(-1, 1, size=2).astype(np.float32))
        out.append(obs)
    return np.stack(out)


def _same(a, b, obs):
    for batch in (obs, obs[0]):
        got, _ = a.predict(batch, deterministic=True)
        want, _ = b.predict(batch, deterministic=True)
        assert got.shape == want.shape
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-6)
        assert np.array_equal(got, want)


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_weights_only_matches_load_trained(runs, env, algo):
    run_dirs, weights = runs
    folder = weights[algo]
    assert sorted(p.name for p in folder.iterdir()) == ["model.json", "normalization.json", "policy.pt"]
    manifest = json.loads((folder / "model.json").read_text())
    assert manifest["algo"] == algo and manifest["env_id"] == TOWER and manifest["residual"] is None
    assert manifest["observation_shape"] == [73] and manifest["action_shape"] == [2]
    assert manifest["policy_kwargs"]["net_arch"] == [16, 16]
    assert manifest["policy_kwargs"]["activation_fn"] == "relu"  # PPO: nn.ReLU given; SAC: its default
    assert json.loads((folder / "normalization.json").read_text())["norm_obs"] is True
    policy = load_weights(folder, env)
    assert isinstance(policy, WeightsPolicy)
    _same(policy, load_trained(run_dirs[algo], env), _raw_obs(env))
    # make_policy on the folder (or a file in it) goes to load_weights, no flag needed
    assert is_weights_folder(folder) and is_weights_folder(folder / "model.json")
    _same(make_policy(str(folder), env), policy, _raw_obs(env))


def test_residual_weights_equal_dpf(runs, env):
    run_dirs, weights = runs
    obs = _raw_obs(env)
    dpf = make_policy("dpf", env)
    for key in ("residual", "residual_hook"):
        policy = load_weights(weights[key], env)
        assert isinstance(policy, ResidualPolicy) and policy.scale == 0.5
        assert json.loads((weights[key] / "model.json").read_text())["residual"] == {"base": "dpf", "scale": 0.5}
        _same(policy, load_trained(run_dirs["residual"], env), obs)
        # zero-initialised residual, learning rate 0: exactly the DPF action
        np.testing.assert_allclose(policy.predict(obs)[0], dpf.predict(obs)[0], atol=1e-7)
    with pytest.raises(ValueError, match="pass the env"):
        load_weights(weights["residual"])


def test_make_policy_gates_pickles(runs, env):
    run_dirs, _ = runs
    run = run_dirs["ppo"]
    for path in (run, run / "model.zip"):
        with pytest.raises(ValueError, match="allow_pickle=True") as err:
            make_policy(str(path), env)
        assert "export-weights" in str(err.value) and "arbitrary code" in str(err.value)
    _same(make_policy(str(run), env, allow_pickle=True), load_trained(run, env), _raw_obs(env))


def test_evaluate_threads_allow_pickle(runs, tmp_path):
    run = str(runs[0]["ppo"])
    with pytest.raises(ev.EvaluationError, match="export-weights"):
        ev.evaluate(run, "tower_quick", episodes=1, out_dir=tmp_path, progress=False)
    assert not tmp_path.joinpath("tower_quick").exists()
    # workers build their policy through _worker_init with the flag
    try:
        with pytest.raises(ValueError, match="allow_pickle"):
            ev._worker_init(TOWER, run)
        ev._worker_init(TOWER, run, True)
        assert ev._WORKER["policy"].predict(ev._WORKER["env"].reset(seed=0)[0])[0].shape == (2,)
        ev._worker_init(TOWER, str(runs[1]["ppo"]))  # weights-only: no flag needed
        assert isinstance(ev._WORKER["policy"], WeightsPolicy)
    finally:
        if "env" in ev._WORKER:
            ev._WORKER["env"].close()
        ev._WORKER.clear()
    parser = argparse.ArgumentParser()
    ev.add_evaluate_parser(parser.add_subparsers(dest="command"))
    assert parser.parse_args(["evaluate", run, "--suite", "tower_quick", "--allow-pickle"]).allow_pickle is True
    assert parser.parse_args(["evaluate", run, "--suite", "tower_quick"]).allow_pickle is False


def _copy(src, tmp_path, name="copy"):
    dst = tmp_path / name
    shutil.copytree(src, dst)
    return dst


def _edit_manifest(folder, **changes):
    manifest = json.loads((folder / "model.json").read_text())
    for key, value in changes.items():
        if isinstance(value, dict) and isinstance(manifest.get(key), dict):
            manifest[key].update(value)
        else:
            manifest[key] = value
    (folder / "model.json").write_text(json.dumps(manifest))


@pytest.mark.filterwarnings("ignore:Detected pickle protocol")
def test_corrupt_tampered_and_mismatched_folders_refused(runs, env, tmp_path):
    src = runs[1]["ppo"]

    bad = _copy(src, tmp_path, "corrupt")
    (bad / "policy.pt").write_bytes(b"not a torch file")
    with pytest.raises(ValueError, match="sha256"):  # tampered / corrupt file: hash mismatch
        load_weights(bad, env)
    _edit_manifest(bad, sha256={"policy.pt": hashlib.sha256(b"not a torch file").hexdigest()})
    with pytest.raises(ValueError, match="corrupt or not a weights-only"):  # hash fixed up: torch.load refuses
        load_weights(bad, env)

    # a pickle carrying code, with a matching hash: torch.load(weights_only=True) does not run it
    evil = _copy(src, tmp_path, "evil")
    marker = tmp_path / "pwned"

    class Boom:
        def __reduce__(self):
            return (open, (str(marker), "w"))

    payload = pickle.dumps(Boom())
    (evil / "policy.pt").write_bytes(payload)
    _edit_manifest(evil, sha256={"policy.pt": hashlib.sha256(payload).hexdigest()})
    with pytest.raises(ValueError, match="policy.pt"):
        load_weights(evil, env)
    assert not marker.exists()

    norm = _copy(src, tmp_path, "norm")
    (norm / "normalization.json").write_text("{}")
    with pytest.raises(ValueError, match="normalization.json.*sha256"):
        load_weights(norm, env)

    norm2 = _copy(src, tmp_path, "norm2")  # consistent hash, but an unknown key / wrong length
    for content, match in (
        (dict(json.loads((src / "normalization.json").read_text()), extra=1), "unknown key"),
        (dict(json.loads((src / "normalization.json").read_text()), mean=[0.0]), "mean has 1"),
    ):
        data = json.dumps(content).encode()
        (norm2 / "normalization.json").write_bytes(data)
        _edit_manifest(norm2, sha256={"normalization.json": hashlib.sha256(data).hexdigest()})
        with pytest.raises(ValueError, match=match):
            load_weights(norm2, env)

    missing = _copy(src, tmp_path, "missing")
    (missing / "policy.pt").unlink()
    with pytest.raises(ValueError, match="policy.pt: missing"):
        load_weights(missing, env)

    broken = _copy(src, tmp_path, "broken")
    (broken / "model.json").write_text("{not json")
    with pytest.raises(ValueError, match="corrupt JSON"):
        load_weights(broken, env)

    for name, change, match in [
        ("unknown", {"pickle_me": 1}, r"unknown key\(s\) \['pickle_me'\]"),
        ("kwarg", {"policy_kwargs": {"features_extractor_class": "x"}}, "unknown policy_kwargs key"),
        ("act", {"policy_kwargs": {"activation_fn": "os.system"}}, "activation_fn must be one of"),
        ("base", {"residual": {"base": "evil_module:factory", "scale": 0.5}}, "not a built-in policy"),
        ("arch", {"policy_kwargs": {"net_arch": [32, 32]}}, "tensor .* has shape"),
        ("format", {"format": "crane-rl-weights/99"}, "format"),
    ]:
        folder = _copy(src, tmp_path, name)
        _edit_manifest(folder, **change)
        with pytest.raises(ValueError, match=match):
            load_weights(folder, env)

    ship = gym.make(SHIP)
    try:
        with pytest.raises(ValueError, match="expects observations of shape"):
            load_weights(src, ship)
        with pytest.raises(ValueError, match="expects observations of shape"):
            make_policy(str(src), ship)
    finally:
        ship.close()
    with pytest.raises(WeightsFormatError):
        load_weights(tmp_path / "nowhere", env)


def test_export_cli_refuses_non_empty_out(runs, tmp_path):
    out = tmp_path / "w"
    assert main(["export-weights", str(runs[0]["sac"]), str(out)]) == 0
    assert json.loads((out / "model.json").read_text())["algo"] == "sac"
    assert main(["export-weights", str(runs[0]["sac"]), str(out)]) == 2  # not empty, no --force
    assert main(["export-weights", str(runs[0]["sac"]), str(out), "--force"]) == 0
    parser = argparse.ArgumentParser()
    add_export_parser(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["export-weights", "RUN", "OUT"])
    assert (args.run_dir, args.out_dir, args.force) == ("RUN", "OUT", False)


def _episode_actions(policy, env, steps=30):
    """Deterministic actions over one short episode (the filter has state, so a whole episode)."""
    obs, _ = env.reset(seed=3)
    out, state = [], None
    for step in range(steps):
        action, state = policy.predict(obs, state=state, episode_start=np.array([step == 0]), deterministic=True)
        out.append(action)
        obs, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            break
    return np.stack(out)


def test_filtered_copy_is_the_same_policy_low_passed(runs, env, tmp_path):
    source = runs[1]["ppo"]
    with pytest.raises(WeightsFormatError, match="source folder"):
        filter_weights(source, source, 0.2)
    assert main(["export-weights", str(source), str(tmp_path / "f0"), "--output-filter-s", "0"]) == 0
    unfiltered = _episode_actions(load_weights(source, env), env)
    np.testing.assert_array_equal(_episode_actions(load_weights(tmp_path / "f0", env), env), unfiltered)

    out = filter_weights(source, tmp_path / "f2", 0.2)
    manifest = json.loads((out / "model.json").read_text())
    assert manifest["residual"] == {"base": "zero", "scale": 1.0, "filter_s": 0.2}
    assert manifest["source"]["derived_from"]["residual"] is None
    for name in ("policy.pt", "normalization.json"):
        assert (out / name).read_bytes() == (source / name).read_bytes()
    filtered = _episode_actions(load_weights(out, env), env)
    assert filtered.shape == unfiltered.shape and not np.array_equal(filtered, unfiltered)
    # the first-order low-pass of the unfiltered actions (one step of 0.05 s at the tower's 20 Hz)
    gain = -np.expm1(-env.unwrapped.control_dt / 0.2)
    np.testing.assert_allclose(filtered[0], gain * unfiltered[0], atol=1e-6)


def test_filtered_copy_of_a_residual_keeps_its_base_and_refuses_bad_input(runs, tmp_path):
    source = runs[1]["residual"]
    out = filter_weights(source, tmp_path / "r", 0.5)
    before = json.loads((source / "model.json").read_text())["residual"]
    assert json.loads((out / "model.json").read_text())["residual"] == {**before, "filter_s": 0.5}
    with pytest.raises(ValueError, match="time constant"):
        filter_weights(source, tmp_path / "bad", -1.0)
    assert not (tmp_path / "bad").exists()
    with pytest.raises(WeightsFormatError, match="not empty"):
        filter_weights(source, out, 0.1)
    tampered = tmp_path / "tampered"
    shutil.copytree(source, tampered)
    (tampered / "policy.pt").write_bytes((tampered / "policy.pt").read_bytes() + b"x")
    with pytest.raises(WeightsFormatError, match="sha256"):
        filter_weights(tampered, tmp_path / "t", 0.2)
    assert not (tmp_path / "t").exists()
    assert main(["export-weights", str(runs[0]["ppo"]), str(tmp_path / "x"), "--output-filter-s", "0.2"]) == 2
    assert main(["export-weights", str(source), str(tmp_path / "y")]) == 2  # already weights-only

"""``crane-rl dataset``: Minari datasets of pinned rollouts, loaded with Minari's own API."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import crane_rl
from crane_rl.baselines import make_policy
from crane_rl.cli import main
from crane_rl.tasks.suites import load_suite

minari = pytest.importorskip("minari", reason='the data extra: pip install ".[data]"')

DATASET_ID = "crane_rl/tower_v1_quick/dpf-v0"


@pytest.fixture(scope="module")
def quick_dataset(tmp_path_factory):
    out = tmp_path_factory.mktemp("datasets") / "tower_dpf"
    assert (
        main(["dataset", "dpf", "--suite", "tower_v1_quick", "--episodes", "2", "--out", str(out), "--no-progress"])
        == 0
    )
    return out


def _load(root, monkeypatch, dataset_id=DATASET_ID):
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(root))
    return minari.load_dataset(dataset_id)


def _fresh_rollout(env_id: str, seed: int, options: dict):
    """The policy played again, from the seed and reset options the dataset recorded."""
    env = gym.make(env_id)
    policy = make_policy("dpf", env)
    obs, _ = env.reset(seed=seed, options=options)
    observations, actions = [obs], []
    done = False
    while not done:
        action, _ = policy.predict(obs, deterministic=True)
        obs, _, terminated, truncated, _ = env.step(action)
        observations.append(obs)
        actions.append(action)
        done = terminated or truncated
    env.close()
    return np.stack(observations), np.stack(actions)


def test_dataset_replays_the_suite_episodes(quick_dataset, monkeypatch):
    """Loaded with minari.load_dataset, every episode equals a fresh DPF rollout of its recorded scenario,
    and the recorded scenario is the suite's."""
    dataset = _load(quick_dataset, monkeypatch)
    suite = load_suite("tower_v1_quick")
    assert dataset.total_episodes == 2
    metadata = list(dataset.storage.get_episode_metadata(dataset.episode_indices))
    for i, (episode, meta) in enumerate(zip(dataset.iterate_episodes(), metadata)):
        assert meta["seed"] == suite.seeds[i]
        assert meta["scenario_id"] == suite.scenarios[i]["scenario_id"]
        assert meta["options"]["scenario"] == suite.scenarios[i]
        observations, actions = _fresh_rollout(suite.env_id, meta["seed"], meta["options"])
        np.testing.assert_array_equal(episode.observations, observations)
        np.testing.assert_array_equal(episode.actions, actions)
        assert len(episode.rewards) == len(actions) and episode.truncations[-1]
        assert episode.infos["scenario_id"][0].decode() == meta["scenario_id"]


def test_dataset_metadata_names_its_origin(quick_dataset, monkeypatch):
    record = _load(quick_dataset, monkeypatch).storage.metadata["crane_rl"]
    assert record["suite"] == "tower_v1_quick" and record["suite_hash"] == load_suite("tower_v1_quick").hash
    assert record["policy"] == "dpf" and record["env_id"] == "crane_rl/TowerCrane-v1"
    assert record["benchmark_version"] == 1
    assert record["provenance"]["crane_rl_version"] == crane_rl.__version__
    assert record["scenario_ids"] == ["tower_v1_quick-000", "tower_v1_quick-001"]
    assert (quick_dataset / "dataset.json").is_file()


def test_training_distribution_episodes_are_pinned(tmp_path, monkeypatch):
    """On a *_train suite the sampler's scenario of seed i is recorded and replays the episode (written
    to a relative --out, as the README's commands do)."""
    monkeypatch.chdir(tmp_path)
    assert (
        main(["dataset", "dpf", "--suite", "tower_v1_train", "--episodes", "1", "--out", "train", "--no-progress"]) == 0
    )
    dataset = _load(tmp_path / "train", monkeypatch, "crane_rl/tower_v1_train/dpf-v0")
    (meta,) = dataset.storage.get_episode_metadata([0])
    assert meta["seed"] == 0 and meta["scenario_id"] == "tower_v1_train-seed0"
    observations, actions = _fresh_rollout("crane_rl/TowerCrane-v1", 0, meta["options"])
    episode = next(dataset.iterate_episodes())
    np.testing.assert_array_equal(episode.observations, observations)
    np.testing.assert_array_equal(episode.actions, actions)


@pytest.mark.parametrize(
    "args, message",
    [
        (["no-such-policy", "--suite", "tower_v1_quick"], "unknown policy"),
        (["dpf", "--suite", "no_such_suite"], "unknown suite"),
        (["dpf", "--suite", "tower_v1_quick", "--episodes", "99"], "--episodes must be in [1, "),
        (["dpf", "--suite", "tower_v1_train"], "pass --episodes N"),
    ],
    ids=["policy", "suite", "episodes", "train-without-episodes"],
)
def test_bad_input_writes_nothing(tmp_path, capsys, args, message):
    out = tmp_path / "out"
    assert main(["dataset", *args, "--out", str(out), "--no-progress"]) == 2
    assert message in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_existing_folder_needs_force_and_force_replaces_only_datasets(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    base = ["dataset", "dpf", "--suite", "tower_v1_quick", "--episodes", "1", "--out", str(out), "--no-progress"]
    assert main(base) == 2
    assert "is not empty" in capsys.readouterr().err
    assert main([*base, "--force"]) == 2  # not a folder this command wrote
    assert "holds no crane-rl dataset" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["notes.txt", "out"]

    (out / "notes.txt").unlink()
    assert main(base) == 0  # an empty folder is fine
    assert main(base) == 2
    assert main([*base, "--force"]) == 0  # replaces its own dataset
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no staging or old folder left

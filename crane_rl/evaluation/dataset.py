"""``crane-rl dataset POLICY --suite NAME --episodes N --out DIR``: a policy's rollouts as a Minari dataset.

Why: offline RL and imitation learning start from data, and Minari is the Farama ecosystem's format
for it (``pip install "crane-rl[data]"``: Minari with its HDF5 storage, no jax). Every episode is
played as ``crane-rl evaluate`` plays it (:func:`crane_rl.evaluation.evaluate.play_episode`):
pinned, ``env.reset(seed=<episode seed>, options={"scenario": <scenario>})``, deterministic
actions, so a dataset episode of ``dpf`` on a test suite is the episode the leaderboard scored.

``POLICY`` is any :func:`crane_rl.baselines.make_policy` name (``dpf``, ``dpf-tuned``, a
weights-only model folder, ...). ``--suite`` is a frozen suite (its first ``--episodes N``
scenarios, default all) or a training distribution (``tower_v1_train``, ``ship_v1_train``: the
env's sampler draws the scenario of episode seed ``i`` for ``i = 0 .. N-1``, then the episode is
replayed pinned to that scenario, which the env reproduces exactly; ``--episodes`` is required).

``DIR`` becomes a Minari datasets root holding one dataset, ``crane_rl/<suite>/<label>-v0``::

    DIR/dataset.json                              what crane-rl wrote: id, suite, policy, episodes
    DIR/crane_rl/<suite>/<label>-v0/data/...      Minari's files (metadata.json, main_data.hdf5)

Load it with Minari's own API: ``MINARI_DATASETS_PATH=DIR`` and
``minari.load_dataset("crane_rl/<suite>/<label>-v0")``, or ``minari.MinariDataset(path to data/)``.
Per episode: observations (``T + 1``), actions (the action space's float32, what the env was fed),
rewards, terminations, truncations and the env's infos (reset and every step); the episode
metadata (``dataset.storage.get_episode_metadata``) holds the reset ``seed``, ``options`` (the
scenario: ``{"scenario": {...}}``, replayable as the reset options) and ``scenario_id``. The dataset
metadata's ``crane_rl`` entry names the suite (and its hash), the policy (and the sha256 of a
model folder), the env id, the benchmark version and the provenance (crane-rl version, git commit,
library versions). HDF5 attributes hold no null, so a scenario field that is ``None`` (a ship
scenario's ``motion_csv``, ``sea_state`` of a regular sea) is left out of ``options``: ``None`` is
those fields' default, so the recorded options pin the same scenario.

Bad input (an unknown policy or suite, ``--episodes`` out of range, a non-empty ``DIR`` without
``--force``) is refused before any episode runs, and nothing is written. The dataset is built in a
temporary folder beside ``DIR`` and moved into place when complete; ``--force`` replaces only a
folder that holds a dataset this command wrote (``dataset.json``).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import shutil
import tempfile
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym
import numpy as np

from crane_rl.evaluation.evaluate import (
    EvaluationError,
    build_env_and_policy,
    check_policy_name,
    default_label,
    play_episode,
    policy_sha256,
)
from crane_rl.scoring.versions import benchmark_version
from crane_rl.tasks.suites import Suite, load_suite
from crane_rl.util.atomic import write_file
from crane_rl.util.checks import int_at_least
from crane_rl.util.commands import add_command
from crane_rl.util.json_safe import json_text, to_json_safe
from crane_rl.util.provenance import provenance

__all__ = ["DATASET_FORMAT", "MARKER", "DatasetError", "DatasetResult", "add_dataset_parser", "write_dataset"]

DATASET_FORMAT = "crane-rl-dataset/1"
#: the file that marks a folder as one this command wrote (and ``--force`` may replace)
MARKER = "dataset.json"
_INSTALL_HINT = 'Minari is not installed: pip install "crane-rl[data]" (Minari with its HDF5 storage)'


class DatasetError(EvaluationError):
    """Bad input for a dataset, or a failed rollout; nothing has been written."""


@dataclass
class DatasetResult:
    dataset_id: str
    out_dir: Path
    n_episodes: int
    n_steps: int


def _episode_plan(suite: Suite, episodes: int | None) -> list[tuple[int, dict | None]]:
    """``(episode seed, scenario or None)``: a frozen suite's first N scenarios, or N sampler seeds."""
    if suite.kind == "frozen":
        n = len(suite) if episodes is None else int(episodes)
        if not 1 <= n <= len(suite):
            raise DatasetError(f"--episodes must be in [1, {len(suite)}] for suite {suite.name!r}, got {episodes}")
        return [(int(suite.seeds[i]), dict(suite.scenarios[i])) for i in range(n)]
    if episodes is None or int(episodes) < 1:
        raise DatasetError(f"suite {suite.name!r} is a training distribution: pass --episodes N (N >= 1)")
    return [(i, None) for i in range(int(episodes))]


def _sampled_scenario(env, suite: Suite, seed: int) -> dict:
    """The scenario the env's sampler draws for reset seed ``seed``, named after the suite and seed."""
    env.reset(seed=seed)
    scenario = env.unwrapped.scenario.to_dict()
    scenario["scenario_id"] = f"{suite.name}-seed{seed}"
    return scenario


def _stack(values: list) -> np.ndarray:
    return np.stack([np.asarray(v) for v in values])


def _infos(reset_info: dict, step_infos: list[dict]) -> dict[str, np.ndarray]:
    """Minari's layout: one array per info key, the reset's entry first (``T + 1`` rows)."""
    records = [reset_info, *step_infos]
    keys = [k for k in reset_info if k != "reward"]
    missing = sorted({k for r in records for k in keys if k not in r})
    if missing:
        raise DatasetError(f"the env's infos lack key(s) {missing} at some step; every step must give the same keys")
    # strings (scenario_id) as a list: Minari stores a list of str as an HDF5 string dataset
    return {
        k: [str(r[k]) for r in records] if isinstance(reset_info[k], str) else _stack([r[k] for r in records])
        for k in keys
    }


def _storable_options(scenario: dict) -> dict:
    """The reset options as HDF5 attributes can hold them (``None`` fields left out: see the module docstring)."""
    return {"scenario": {k: v for k, v in scenario.items() if v is not None}}


def _buffer(index: int, seed: int, scenario: dict, episode, action_dtype):
    from minari.data_collector import EpisodeBuffer

    return EpisodeBuffer(
        id=index,
        seed=seed,
        options=_storable_options(scenario),
        observations=_stack(episode.observations),
        actions=_stack(episode.actions).astype(action_dtype),
        rewards=list(episode.rewards),
        terminations=list(episode.terminations),
        truncations=list(episode.truncations),
        infos=_infos(episode.reset_info, episode.infos),
    )


@contextlib.contextmanager
def _datasets_root(root: Path) -> Iterator[None]:
    """Minari finds datasets under ``MINARI_DATASETS_PATH``: point it at ``root`` for the block."""
    before = os.environ.get("MINARI_DATASETS_PATH")
    os.environ["MINARI_DATASETS_PATH"] = str(root)
    try:
        yield
    finally:
        if before is None:
            os.environ.pop("MINARI_DATASETS_PATH", None)
        else:
            os.environ["MINARI_DATASETS_PATH"] = before


def _check_out_dir(out: Path, force: bool) -> None:
    if out.exists() and not out.is_dir():
        raise DatasetError(f"{out} exists and is not a folder")
    if out.is_dir() and any(out.iterdir()):
        if not force:
            raise DatasetError(f"{out} is not empty; choose a new --out or pass --force to replace its dataset")
        if not (out / MARKER).is_file():
            raise DatasetError(
                f"{out} holds no crane-rl dataset ({MARKER}); --force replaces only a folder this command wrote"
            )


def _install_staged(staging: Path, out: Path) -> None:
    """Move the finished dataset into ``out`` (replacing a previous dataset there)."""
    old = None
    if out.exists():
        old = out.with_name(f".{out.name}.old-{os.getpid()}")
        os.replace(out, old)
    os.replace(staging, out)
    if old is not None:
        shutil.rmtree(old)


def write_dataset(
    policy: str,
    suite: str,
    out_dir: str | os.PathLike,
    *,
    episodes: int | None = None,
    label: str | None = None,
    force: bool = False,
    allow_pickle: bool = False,
    progress: bool = True,
) -> DatasetResult:
    """Roll ``policy`` out on ``suite`` and write a Minari dataset into ``out_dir`` (module docstring)."""
    try:
        import minari
    except ImportError:
        raise DatasetError(_INSTALL_HINT) from None
    s = load_suite(suite)  # ValueError listing the suites if unknown
    plan = _episode_plan(s, episodes)
    label = label or default_label(policy)
    dataset_id = f"crane_rl/{s.name}/{label}-v0"
    try:
        minari.dataset.minari_dataset.parse_dataset_id(dataset_id)
    except ValueError:
        raise DatasetError(
            f"label {label!r} does not make a Minari dataset id ({dataset_id!r}); pass --label"
        ) from None
    out = Path(out_dir)
    _check_out_dir(out, force)
    check_policy_name(policy)
    try:
        env, pol = build_env_and_policy(s.env_id, policy, allow_pickle)
    except Exception as exc:  # noqa: BLE001 - any load failure is the user's input
        raise DatasetError(f"cannot build policy {policy!r} for {s.env_id}: {type(exc).__name__}: {exc}") from exc

    from tqdm.auto import tqdm

    buffers, scenarios = [], []
    try:
        for index, (seed, scenario) in enumerate(
            tqdm(plan, desc=f"{label} on {s.name}", unit="ep", disable=not progress)
        ):
            scenario = scenario or _sampled_scenario(env, s, seed)
            try:
                episode = play_episode(env, pol, scenario, seed, policy)
            except Exception as exc:  # noqa: BLE001
                raise DatasetError(
                    f"episode {scenario['scenario_id']} (seed {seed}) failed: {type(exc).__name__}: {exc}"
                ) from exc
            buffers.append(_buffer(index, seed, scenario, episode, env.action_space.dtype))
            scenarios.append(scenario)
        return _write(minari, buffers, scenarios, env, s, policy, label, dataset_id, out)
    finally:
        env.close()


def _write(minari, buffers, scenarios, env: gym.Env, s: Suite, policy: str, label: str, dataset_id: str, out: Path):
    """Write the dataset into a staging folder beside ``out``, then move it into place."""
    out.parent.mkdir(parents=True, exist_ok=True)
    # absolute: Minari joins MINARI_DATASETS_PATH with the dataset id and resolves it more than once
    staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-", dir=out.parent.resolve()))
    policy_path = Path(policy)
    record = to_json_safe(
        {
            "format": DATASET_FORMAT,
            "dataset_id": dataset_id,
            "suite": s.name,
            "suite_hash": s.hash,
            "suite_kind": s.kind,
            "env_id": s.env_id,
            "benchmark_version": benchmark_version(s.env_id),
            "policy": policy,
            "policy_sha256": policy_sha256(policy_path) if policy_path.exists() else None,
            "label": label,
            "n_episodes": len(buffers),
            "n_steps": int(sum(len(b.rewards) for b in buffers)),
            "episode_seeds": [b.seed for b in buffers],
            "scenario_ids": [sc["scenario_id"] for sc in scenarios],
            "provenance": provenance(minari_version=minari.__version__),
        }
    )
    try:
        with _datasets_root(staging), warnings.catch_warnings():
            # Minari asks for an author e-mail and a code permalink; a generated dataset has neither
            warnings.filterwarnings("ignore", message=r"`(author_email|code_permalink)` is set to None")
            dataset = minari.create_dataset_from_buffers(
                dataset_id=dataset_id,
                buffer=buffers,
                env=env,
                eval_env=env,
                algorithm_name=label,
                author="crane-rl dataset (generated)",
                description=f"crane-rl: {policy} on the {s.name} suite ({s.env_id}), {len(buffers)} pinned episodes",
                requirements=[f"crane-rl=={record['provenance']['crane_rl_version']}"],
            )
            dataset.storage.update_metadata({"crane_rl": record})
            dataset.storage.update_episode_metadata([{"scenario_id": sc["scenario_id"]} for sc in scenarios])
        write_file(staging / MARKER, json_text(record, indent=1))
        _install_staged(staging, out)
    finally:
        if staging.exists():
            shutil.rmtree(staging)
    return DatasetResult(dataset_id, out, record["n_episodes"], record["n_steps"])


# ----------------------------------------------------------------------------- CLI


def _run_cli(args: argparse.Namespace) -> int:
    result = write_dataset(
        args.policy,
        args.suite,
        args.out,
        episodes=args.episodes,
        label=args.label,
        force=args.force,
        allow_pickle=args.allow_pickle,
        progress=not args.no_progress,
    )
    print(f"wrote {result.dataset_id} ({result.n_episodes} episodes, {result.n_steps} steps) into {result.out_dir}/")
    print(
        f"load it with: MINARI_DATASETS_PATH={result.out_dir} python -c \"import minari; minari.load_dataset('{result.dataset_id}')\""
    )
    return 0


def add_dataset_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``crane-rl dataset`` (``set_defaults(func=...)``; the func returns an exit code)."""
    p = add_command(
        subparsers, "dataset", help="a policy's pinned rollouts on a suite as a Minari dataset", doc=__doc__
    )
    p.add_argument("policy", help="dpf, dpf-tuned, zero, a weights-only model folder or module:factory")
    p.add_argument(
        "--suite", required=True, help="a frozen suite (tower_v1_test, ...) or a training one (tower_v1_train)"
    )
    p.add_argument(
        "--episodes",
        type=int_at_least(1),
        help="episodes: a frozen suite's first N (default all); required for *_train",
    )
    p.add_argument("--out", required=True, help="output folder (a Minari datasets root)")
    p.add_argument("--label", help="the dataset's name (default: the policy name)")
    p.add_argument("--force", action="store_true", help="replace a dataset this command wrote into --out")
    p.add_argument("--allow-pickle", action="store_true", help="allow a pickled SB3 model (your own runs only)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_run_cli, error_note="nothing was written")
    return p

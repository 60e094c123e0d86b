"""``crane-rl leaderboard --verify``: re-run recorded episodes and refuse results they do not reproduce.

The integrity checks (:mod:`~crane_rl.evaluation.leaderboard.integrity`) catch files that disagree
with each other; a result edited consistently (CSV, summary and ``csv_sha256`` together) passes
them. Evaluations are deterministic (a pinned scenario, its seed, a deterministic policy), so the
proof is to run the episodes again: for every run, ``sample`` of its scenarios (all with
``sample=None``; chosen with ``seed``) are re-evaluated from the policy its summary records (a
reference name or a model folder, relative to the working directory as written) and every metric
must equal the CSV's to :data:`REPRODUCE_RTOL`. Not bit for bit: numpy's SIMD kernels and torch's
matrix kernels differ in the last bit between CPU types, which moves a re-run on another machine by
~1e-15 (references) to a few 1e-6 (the archived residual SAC agents, whose chattering amplifies
it) relative; an edited number (the tampering test scales one by 1%) is far outside that. A model folder that no
longer hashes to the recorded ``policy_sha256`` (today's file set, or the one before weights were
hashed) is a note, not a refusal: its metadata may have changed since (the v0 residual models'
``model.json`` did) while its actions did not, and the re-run is the proof. Pickled SB3 models are
re-run only with ``allow_pickle``.
"""

from __future__ import annotations

import math
from pathlib import Path

import gymnasium as gym
import numpy as np

from crane_rl.baselines import POLICY_NAMES, make_policy
from crane_rl.baselines.factory import policy_env_kwargs
from crane_rl.evaluation.evaluate import LEGACY_POLICY_FILE_SUFFIXES, policy_sha256, run_episode
from crane_rl.evaluation.leaderboard.integrity import same_number
from crane_rl.evaluation.leaderboard.runs import Run
from crane_rl.scoring.versions import metric_module
from crane_rl.tasks.suites import load_suite

__all__ = ["REPRODUCE_RTOL", "reproduces", "verify_runs"]

#: how close a re-run metric must be to the recorded one (module docstring: CPUs differ in the last bit)
REPRODUCE_RTOL = 1e-4


def reproduces(again: object, recorded: object) -> bool:
    """A re-run metric equal to the recorded one to :data:`REPRODUCE_RTOL` (NaN/None equal to each other)."""
    if same_number(again, recorded):
        return True
    x = float("nan") if again is None else float(again)
    y = float("nan") if recorded is None else float(recorded)
    return math.isclose(x, y, rel_tol=REPRODUCE_RTOL, abs_tol=1e-12)


def _hash_note(run: Run) -> str | None:
    """A note if ``run``'s model folder no longer hashes to its recorded ``policy_sha256``."""
    policy = str(run.summary.get("policy"))
    path = Path(policy)
    recorded = run.summary.get("policy_sha256")
    if policy in POLICY_NAMES or recorded in (policy_sha256(path), policy_sha256(path, LEGACY_POLICY_FILE_SUFFIXES)):
        return None
    return f"{run.path}: the model {policy} no longer hashes to its recorded policy_sha256 {str(recorded)[:12]}"


def verify_runs(
    by_suite: dict[str, list[Run]], sample: int | None = None, seed: int = 0, allow_pickle: bool = False
) -> tuple[list[str], int, list[str]]:
    """(problems, episodes re-run, notes) over every run (module docstring); no problems: all reproduced."""
    if sample is not None and sample < 1:
        raise ValueError(f"--sample must be >= 1, got {sample}")
    rng = np.random.default_rng(seed)
    problems: list[str] = []
    notes: list[str] = []
    n_run = 0
    for suite in sorted(by_suite):
        spec = load_suite(suite)
        metrics = metric_module(spec.env_id)
        index = {sid: i for i, sid in enumerate(spec.scenario_ids)}
        env = gym.make(spec.env_id)
        try:
            for run in sorted(by_suite[suite], key=lambda r: r.run):
                policy_name = str(run.summary["policy"])
                if policy_name not in POLICY_NAMES and not Path(policy_name).exists():
                    problems.append(
                        f"{run.path}: its policy {policy_name!r} is not here (verify where it was evaluated)"
                    )
                    continue
                note = _hash_note(run)
                if note:
                    notes.append(note)
                ids = sorted(run.episodes)
                if sample is not None and sample < len(ids):
                    ids = sorted(rng.choice(ids, size=sample, replace=False).tolist())
                run_env = env
                try:
                    kwargs = policy_env_kwargs(policy_name)  # a model's recorded action mode
                    run_env = gym.make(spec.env_id, **kwargs) if kwargs else env
                    policy = make_policy(policy_name, run_env, allow_pickle=allow_pickle)
                except Exception as exc:  # noqa: BLE001 - a model that no longer loads is a finding
                    problems.append(
                        f"{run.path}: cannot rebuild its policy {policy_name!r}: {type(exc).__name__}: {exc}"
                    )
                    if run_env is not env:
                        run_env.close()
                    continue
                for sid in ids:
                    i = index[sid]
                    again = run_episode(run_env, policy, spec.scenarios[i], spec.seeds[i], policy_name, metrics)
                    n_run += 1
                    differ = [k for k in metrics.METRIC_NAMES if not reproduces(again[k], run.episodes[sid][k])]
                    if differ:
                        k = differ[0]
                        problems.append(
                            f"{run.path}: {sid} does not reproduce: {k} is {again[k]!r} re-run, "
                            f"{run.episodes[sid][k]!r} recorded ({len(differ)} metric(s) differ)"
                        )
                if run_env is not env:
                    run_env.close()
        finally:
            env.close()
    return problems, n_run, notes

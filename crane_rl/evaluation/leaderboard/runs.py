"""Reading evaluation summaries for the leaderboard, and refusing the ones it cannot trust.

A run is one ``crane-rl evaluate`` summary (``<results>/<suite>/<run>.json``). A run named
``<label>-seed<N>`` belongs to entry ``<label>`` with training seed ``N``. Refusals (a clear
message listing the offending files, nothing written): a summary computed with another metric
version than its benchmark version's (v0: the file hash of :mod:`crane_rl.scoring.metrics`; v1:
the declared version of :mod:`crane_rl.scoring.metrics_v1`), or on a suite file that has changed
since, mixed hashes in one folder, a partial run, or a run whose scenarios do not match its suite;
and everything :mod:`~crane_rl.evaluation.leaderboard.integrity` checks (the CSV rows, which are
what is scored, against the summary and its ``csv_sha256``; impossible values; duplicate runs;
reference entries that are not their reference policy).
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path

from crane_rl.evaluation.leaderboard.integrity import (
    csv_episodes,
    duplicate_problems,
    episode_problems,
    reference_problems,
)
from crane_rl.scoring.versions import metric_module
from crane_rl.tasks.suites import Suite, available_suites, load_suite

_SEED_RE = re.compile(r"^(?P<entry>.+)-seed(?P<seed>\d+)$")


class LeaderboardError(ValueError):
    """Results that cannot be aggregated; nothing has been written."""


def entry_and_seed(run: str) -> tuple[str, int | None]:
    """``ppo-seed3`` -> ``("ppo", 3)``; ``dpf`` -> ``("dpf", None)``."""
    m = _SEED_RE.match(run)
    return (m.group("entry"), int(m.group("seed"))) if m else (run, None)


@dataclass
class Run:
    """One evaluation summary, with its episodes keyed by scenario id."""

    path: Path
    run: str
    entry: str
    seed: int | None
    suite: str
    summary: dict
    episodes: dict[str, dict] = field(default_factory=dict)

    def values(self, key: str, scenario_ids: list[str]) -> list[float]:
        """``key`` of this run's episodes, in the order of ``scenario_ids``."""
        return [float(self.episodes[i][key]) for i in scenario_ids]


def _check_summary(p: Path, data: object, known: set[str], suites: dict[str, Suite]) -> tuple[list[str], Run | None]:
    if not isinstance(data, dict) or data.get("format") != "crane-rl-eval/1":
        return [f"{p}: not a crane-rl evaluation summary"], None
    suite = data.get("suite")
    if suite not in known:
        return [f"{p}: unknown suite {suite!r}"], None
    spec = suites.setdefault(suite, load_suite(suite))
    problems = []
    if p.parent.name != suite:
        problems.append(f"{p}: summary of suite {suite!r} in folder {p.parent.name!r}")
    expected = metric_module(spec.env_id).METRICS_HASH
    if data.get("metrics_hash") != expected:
        problems.append(
            f"{p}: metrics_hash {str(data.get('metrics_hash'))[:12]} != current {expected[:12]} "
            f"(computed with another version of {metric_module(spec.env_id).__name__})"
        )
    if data.get("suite_hash") != spec.hash:
        problems.append(
            f"{p}: suite_hash {str(data.get('suite_hash'))[:12]} != current "
            f"{spec.hash[:12]} (the suite file {suite}.yaml has changed)"
        )
    if not data.get("complete"):
        problems.append(f"{p}: partial run ({data.get('n_episodes')} of {data.get('n_scenarios_suite')} scenarios)")
    name = str(data.get("run", p.stem))
    entry, seed = entry_and_seed(name)
    run = Run(path=p, run=name, entry=entry, seed=seed, suite=suite, summary=data)
    if name != p.stem:
        problems.append(f"{p}: holds the run {name!r} under another file name")
    problems += reference_problems(str(p), entry, seed, data)
    found, run.episodes = csv_episodes(p, data, metric_module(spec.env_id).METRIC_NAMES)
    if found or not run.episodes:
        return [*problems, *(found or [f"{p}: no episodes"])], None
    for sid, ep in run.episodes.items():
        problems += episode_problems(str(p.with_name(data["csv"])), sid, ep)
    if sorted(run.episodes) != sorted(spec.scenario_ids):
        problems.append(f"{p}: scenarios differ from the suite's")
    return problems, run


def collect(results_dir: str | Path) -> dict[str, list[Run]]:
    """Read and check every summary under ``results_dir/<suite>/*.json``; group them by suite."""
    root = Path(results_dir)
    if not root.is_dir():
        raise LeaderboardError(f"results folder {root} does not exist; run `crane-rl evaluate` first")
    paths = sorted(root.glob("*/*.json"))
    if not paths:
        raise LeaderboardError(f"no evaluation summaries (*.json) in {root}/<suite>/; run `crane-rl evaluate` first")
    known = set(available_suites())
    suites: dict[str, Suite] = {}
    problems: list[str] = []
    runs: list[Run] = []
    for p in paths:
        try:
            data = json.loads(p.read_text())
        except (OSError, json.JSONDecodeError) as exc:
            problems.append(f"{p}: unreadable ({exc})")
            continue
        found, run = _check_summary(p, data, known, suites)
        problems += found
        if run is not None:
            runs.append(run)
    problems += duplicate_problems(
        [(str(r.path), r.suite, r.entry, r.episodes, r.summary.get("policy_sha256")) for r in runs]
    )
    # Mixed hashes inside one folder are refused even if each matched *a* version.
    for folder in sorted({r.path.parent for r in runs}):
        inside = [r for r in runs if r.path.parent == folder]
        for key in ("metrics_hash", "suite_hash"):
            if len({r.summary.get(key) for r in inside}) > 1:
                problems.append(
                    f"{folder}: mixed {key}s in one folder: "
                    + ", ".join(f"{r.path.name}={str(r.summary.get(key))[:12]}" for r in inside)
                )
    if problems:
        raise LeaderboardError(
            "refusing to build the leaderboard; re-run `crane-rl evaluate` for these results "
            "(or remove them):\n  " + "\n  ".join(problems)
        )
    by_suite: dict[str, list[Run]] = {}
    for r in runs:
        by_suite.setdefault(r.suite, []).append(r)
    return by_suite

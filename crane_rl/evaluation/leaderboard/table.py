"""One suite's leaderboard table: normalised scores, their intervals and the physical metrics.

Per suite (= task) and entry: the per-episode normalised score (0 = zero policy, 1 = DPF, higher
is better; v1 clips an episode that abandons the operator's target to at most 0), its IQM over
training seeds x scenarios with a 95% two-stage stratified-bootstrap interval, the probability of
improvement over DPF and over tuned DPF, and physical metrics (sway, tracking, smoothness,
saturation, failures). The score's breakdown by sea state (ship) or task (tower) comes with it.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field

import numpy as np

from crane_rl.baselines.model_based import PRIVILEGED_NAMES
from crane_rl.evaluation.leaderboard.runs import Run
from crane_rl.scoring import metrics as metrics_v0
from crane_rl.scoring import metrics_v1, stats
from crane_rl.scoring.versions import benchmark_version, metric_module
from crane_rl.tasks.suites import load_suite

#: the score's normalisers: 0 and 1 of every suite's scale
REFERENCES = ("zero", "dpf")
#: the strongest classical reference the probability of improvement is also measured against
TUNED_REFERENCE = "dpf-tuned"
#: a learned entry is ranked (its claim counts) with at least this many training seeds
MIN_RANKED_SEEDS = 3
#: a learned entry that claims to beat a reference needs at least this many (the campaign protocol)
CLAIM_SEEDS = 5
#: the scenario field the score is broken down by, per crane
BREAKDOWN_KEY = {"ship": "sea_state", "tower": "task"}


def entry_rng(seed: int, entry: str, *stream: int) -> np.random.Generator:
    """The bootstrap generator of one entry's statistic: seeded by the entry's name (CRC-32), not by
    its rank, so an entry's intervals stay the same when another entry joins the table."""
    return np.random.default_rng([seed, zlib.crc32(entry.encode()), *stream])


def rank_note(row: dict) -> str:
    """What a table says after an entry's seed count when it is not ranked, and why."""
    if row.get("privileged"):
        return " (privileged: reads the future; not an entry)"
    return "" if row["ranked"] else " (not ranked)"


@dataclass
class SuiteTable:
    rows: list[dict]
    scores: dict[str, np.ndarray]
    breakdown: list[dict] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


def _by_seed(runs: list[Run]) -> list[Run]:
    return sorted(runs, key=lambda r: -1 if r.seed is None else r.seed)


def _matrix(runs: list[Run], key: str, ids: list[str]) -> np.ndarray:
    """(seeds, scenarios) of ``key``; NaN where a run's episodes lack it (a v0 run has no v1 metric)."""
    return np.array(
        [[float(r.episodes[i].get(key, np.nan)) for i in ids] for r in _by_seed(runs)],
        dtype=float,
    )


def residual_base(runs: list[Run]) -> str:
    """The base policy an entry's summaries record it as a residual on (``crane-rl evaluate`` writes
    the model's residual record); ``""`` for no residual, an unreadable record or seeds that disagree."""
    bases = set()
    for r in runs:
        record = r.summary.get("residual")
        bases.add(str(record.get("base") or "") if isinstance(record, dict) else "")
    return bases.pop() if len(bases) == 1 else ""


def _summary(x: np.ndarray, how: str) -> float:
    x = x[np.isfinite(x)]
    if not x.size:
        return float("nan")
    return float(np.median(x) if how == "median" else np.mean(x))


def _code_note(suite: str, runs: list[Run]) -> str | None:
    code = {(r.summary.get("provenance") or {}).get("source_hash") for r in runs}
    if len(code) <= 1:
        return None
    return (
        f"{suite}: the runs were computed with different code versions (provenance source_hash / git commit "
        "differ): "
        + ", ".join(
            f"{r.run}={str((r.summary.get('provenance') or {}).get('source_hash'))[:8]}"
            f"@{str((r.summary.get('provenance') or {}).get('git_commit'))[:8]}"
            for r in runs
        )
        + "; re-run them on one version for a clean comparison"
    )


def suite_table(suite: str, runs: list[Run], n_boot: int, seed: int) -> SuiteTable:
    """The rows, score matrices, breakdown and notes of one suite (module docstring)."""
    spec = load_suite(suite)
    ids = spec.scenario_ids
    version = benchmark_version(spec.env_id)
    metric = metric_module(spec.env_id).SCORE_METRIC
    entries: dict[str, list[Run]] = {}
    for r in runs:
        entries.setdefault(r.entry, []).append(r)
    missing = [ref for ref in REFERENCES if ref not in entries]
    if missing:
        return SuiteTable([], {}, notes=[f"{suite}: skipped, no {' / '.join(missing)} reference result"])

    s_zero = _matrix(entries["zero"], metric, ids).mean(axis=0)
    s_dpf = _matrix(entries["dpf"], metric, ids).mean(axis=0)
    gap = metrics_v0.reference_gap(s_zero, s_dpf)
    if version == 1:
        track_zero = _matrix(entries["zero"], "tracking_rms_m", ids).mean(axis=0)
        failed = {
            e: metrics_v1.tracking_failed(_matrix(rs, "tracking_rms_m", ids), track_zero, spec.crane)
            for e, rs in entries.items()
        }
        scores = {e: metrics_v1.scores(_matrix(rs, metric, ids), s_zero, gap, failed[e]) for e, rs in entries.items()}
    else:
        failed = {e: np.zeros((len(rs), len(ids)), dtype=bool) for e, rs in entries.items()}
        scores = {e: metrics_v0.normalised_scores(_matrix(rs, metric, ids), s_zero, gap) for e, rs in entries.items()}
    notes = [n for n in [_code_note(suite, runs)] if n]
    if not np.all(scores["zero"] == 0.0):
        raise AssertionError(f"{suite}: normalisation broken: the zero policy does not score 0 everywhere")
    dpf_iqm = stats.iqm(scores["dpf"])
    if failed["dpf"].any():
        notes.append(
            f"{suite}: DPF fails the operator's job on {int(failed['dpf'].sum())} episode(s) (their scores are "
            f"clipped to <= 0), so its IQM is {dpf_iqm:.4f} rather than exactly 1"
        )
    elif abs(dpf_iqm - 1.0) > 1e-9:
        raise AssertionError(f"{suite}: normalisation broken: IQM dpf = {dpf_iqm!r} (must be 1)")

    order = sorted(entries, key=lambda e: (e not in REFERENCES, -stats.iqm(scores[e]), e))
    rows = []
    for e in order:
        sc, rs = scores[e], entries[e]
        point, lo, hi = stats.stratified_bootstrap_ci(sc, "iqm", n_boot=n_boot, rng=entry_rng(seed, e))
        p, plo, phi = stats.probability_of_improvement_ci(sc, scores["dpf"], n_boot=n_boot, rng=entry_rng(seed, e, 1))
        pt, ptlo, pthi = (float("nan"),) * 3
        dt, dtlo, dthi = (float("nan"),) * 3
        if TUNED_REFERENCE in scores:
            pt, ptlo, pthi = stats.probability_of_improvement_ci(
                sc, scores[TUNED_REFERENCE], n_boot=n_boot, rng=entry_rng(seed, e, 2)
            )
            dt, dtlo, dthi = stats.paired_difference_ci(
                sc, scores[TUNED_REFERENCE], "iqm", n_boot=n_boot, rng=entry_rng(seed, e, 3)
            )
        base = residual_base(rs)
        db, dblo, dbhi = (float("nan"),) * 3
        if base in scores and base != e:  # what the learned part adds to its base, paired
            db, dblo, dbhi = stats.paired_difference_ci(
                sc, scores[base], "iqm", n_boot=n_boot, rng=entry_rng(seed, e, 4)
            )
        deterministic = all(r.seed is None for r in rs)

        def phys(key: str, how: str, rs: list[Run] = rs) -> float:
            return _summary(_matrix(rs, key, ids), how)

        episodes = [ep for r in rs for ep in r.episodes.values()]
        rows.append(
            {
                "suite": suite,
                "benchmark": f"v{version}",
                "env_id": spec.env_id,
                "entry": e,
                "n_seeds": sc.shape[0],
                "seeds": " ".join("-" if r.seed is None else str(r.seed) for r in _by_seed(rs)),
                "deterministic": deterministic,
                "ranked": bool((deterministic or len(rs) >= MIN_RANKED_SEEDS) and e not in PRIVILEGED_NAMES),
                "privileged": e in PRIVILEGED_NAMES,
                "n_scenarios": sc.shape[1],
                "iqm_score": point,
                "ci_low": lo,
                "ci_high": hi,
                "mean_score": float(sc.mean()),
                "median_score": float(np.median(sc)),
                "poi_vs_dpf": p,
                "poi_ci_low": plo,
                "poi_ci_high": phi,
                "poi_vs_dpf_tuned": pt,
                "poi_tuned_ci_low": ptlo,
                "poi_tuned_ci_high": pthi,
                "iqm_diff_vs_dpf_tuned": dt,
                "diff_tuned_ci_low": dtlo,
                "diff_tuned_ci_high": dthi,
                "residual_base": base,
                "iqm_diff_vs_base": db,
                "diff_base_ci_low": dblo,
                "diff_base_ci_high": dbhi,
                "n_failed": int(failed[e].sum()),
                "n_episodes": int(failed[e].size),
                "median_rms_sway_deg": phys("rms_sway_deg", "median"),
                "median_peak_sway_deg": phys("peak_sway_deg", "median"),
                "median_residual_sway_deg": phys("residual_sway_deg", "median"),
                "mean_workability": phys("workability", "mean"),
                "median_tracking_rms_m": phys("tracking_rms_m", "median"),
                "median_sign_changes_per_s": phys("sign_changes_per_s", "median"),
                "median_correction_tv_per_s": phys("correction_tv_per_s", "median"),
                "mean_saturation": phys("saturation", "mean"),
                "mean_saturation_rate": phys("saturation_rate", "mean"),
                "mean_saturation_accel": phys("saturation_accel", "mean"),
                "mean_saturation_travel": phys("saturation_travel", "mean"),
                "diverged": int(sum(bool(ep["diverged"]) for ep in episodes)),
                "sway_limit": int(sum(bool(ep["sway_limit"]) for ep in episodes)),
                "dpf_relative_sway_iqm": 1.0 - gap,
                "metrics_hash": metric_module(spec.env_id).METRICS_HASH,
                "suite_hash": spec.hash,
            }
        )
    return SuiteTable(rows, {e: scores[e] for e in order}, _breakdown(spec, order, scores), notes)


def _breakdown(spec, order: list[str], scores: dict[str, np.ndarray]) -> list[dict]:
    """IQM score per entry and group of scenarios (sea state or task)."""
    key = BREAKDOWN_KEY[spec.crane]
    groups: dict[str, list[int]] = {}
    for j, scenario in enumerate(spec.scenarios):
        groups.setdefault(str(scenario.get(key)), []).append(j)
    rows = []
    for group in sorted(groups):
        cols = groups[group]
        for e in order:
            rows.append(
                {
                    "suite": spec.name,
                    "group_by": key,
                    "group": group,
                    "entry": e,
                    "n_scenarios": len(cols),
                    "iqm_score": float(stats.iqm(scores[e][:, cols])),
                }
            )
    return rows

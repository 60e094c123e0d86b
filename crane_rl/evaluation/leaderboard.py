"""``crane-rl leaderboard``: aggregate evaluation summaries into ``results/leaderboard.{md,csv}``.

Usage::

    crane-rl leaderboard [--results results/eval] [--out results] [--n-boot 2000] [--seed 0]

Reads ``<results>/<suite>/*.json`` (written by ``crane-rl evaluate``; ``partial/`` sub-folders are
not read) and, per suite (= task), for every entry:

- the per-episode normalised score of :mod:`crane_rl.scoring.metrics` (0 = zero policy, 1 = DPF, higher is
  better), built from the entry's score metric S (RMS sway) and the ``zero`` and ``dpf`` references
  on the same scenarios (paired by ``scenario_id``);
- its IQM over training seeds x scenarios with a 95% two-stage stratified-bootstrap interval
  (:func:`crane_rl.scoring.stats.stratified_bootstrap_ci`);
- the probability of improvement over DPF, P(entry > DPF), per scenario and averaged, with its
  bootstrap interval (:func:`crane_rl.scoring.stats.probability_of_improvement_ci`);
- physical metrics: median peak sway, median RMS sway, mean workability, mean saturation time,
  median tracking RMS, divergence / sway-limit counts.

Entries: a run named ``<label>-seed<N>`` belongs to entry ``<label>`` with training seed ``N``;
several seeds of one entry become the rows of its score matrix. Zero must score 0 and DPF 1 by
construction: this is asserted.

Refusals (a clear message listing the offending files, nothing written): a summary computed with
another metrics module (``metrics_hash`` != :data:`crane_rl.scoring.metrics.METRICS_HASH`), or on a suite
file that has changed since (``suite_hash`` != the shipped file's hash), mixed hashes in one
folder, a partial run, or a run whose scenarios do not match its suite. A suite without both the
``zero`` and ``dpf`` references cannot be normalised and is skipped with a note. Runs of one suite made with
different code (provenance ``source_hash``: environments and policies can change without touching
the metric) are accepted but flagged in the notes.

Outputs: ``<out>/leaderboard.md``, ``<out>/leaderboard.csv``, ``<out>/leaderboard_scores.png``
(IQM and intervals per suite) and ``<out>/leaderboard_profile.png`` (performance profiles:
fraction of runs x scenarios with normalised score > tau).
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from crane_rl.scoring import metrics as M
from crane_rl.scoring import stats
from crane_rl.tasks.suites import available_suites, load_suite
from crane_rl.util.atomic import write_file

__all__ = ["LeaderboardError", "collect", "build_leaderboard", "add_leaderboard_parser", "entry_and_seed"]

REFERENCES = ("zero", "dpf")
_SEED_RE = re.compile(r"^(?P<entry>.+)-seed(?P<seed>\d+)$")


class LeaderboardError(ValueError):
    """Results that cannot be aggregated; nothing has been written."""


def entry_and_seed(run: str) -> tuple[str, int | None]:
    """``ppo-seed3`` -> ``("ppo", 3)``; ``dpf`` -> ``("dpf", None)``."""
    m = _SEED_RE.match(run)
    return (m.group("entry"), int(m.group("seed"))) if m else (run, None)


@dataclass
class Run:
    path: Path
    run: str
    entry: str
    seed: int | None
    suite: str
    summary: dict
    s: dict[str, float] = field(default_factory=dict)  # scenario_id -> score metric


def collect(results_dir: str | Path) -> dict[str, list[Run]]:
    """Read and check every summary under ``results_dir/<suite>/*.json``; group them by suite."""
    root = Path(results_dir)
    if not root.is_dir():
        raise LeaderboardError(f"results folder {root} does not exist; run `crane-rl evaluate` first")
    paths = sorted(p for p in root.glob("*/*.json"))
    if not paths:
        raise LeaderboardError(f"no evaluation summaries (*.json) in {root}/<suite>/; run `crane-rl evaluate` first")
    known = set(available_suites())
    problems: list[str] = []
    runs: list[Run] = []
    suite_hashes: dict[str, str] = {}
    for p in paths:
        try:
            data = json.loads(p.read_text())
        except (OSError, json.JSONDecodeError) as exc:
            problems.append(f"{p}: unreadable ({exc})")
            continue
        if not isinstance(data, dict) or data.get("format") != "crane-rl-eval/1":
            problems.append(f"{p}: not a crane-rl evaluation summary")
            continue
        suite = data.get("suite")
        if suite not in known:
            problems.append(f"{p}: unknown suite {suite!r}")
            continue
        if suite not in suite_hashes:
            suite_hashes[suite] = load_suite(suite).hash
        if p.parent.name != suite:
            problems.append(f"{p}: summary of suite {suite!r} in folder {p.parent.name!r}")
        if data.get("metrics_hash") != M.METRICS_HASH:
            problems.append(
                f"{p}: metrics_hash {str(data.get('metrics_hash'))[:12]} != current {M.METRICS_HASH[:12]} "
                "(computed with another version of crane_rl/metrics.py)"
            )
        if data.get("suite_hash") != suite_hashes[suite]:
            problems.append(
                f"{p}: suite_hash {str(data.get('suite_hash'))[:12]} != current "
                f"{suite_hashes[suite][:12]} (the suite file {suite}.yaml has changed)"
            )
        if not data.get("complete"):
            problems.append(f"{p}: partial run ({data.get('n_episodes')} of {data.get('n_scenarios_suite')} scenarios)")
        entry, seed = entry_and_seed(str(data.get("run", p.stem)))
        run = Run(path=p, run=str(data.get("run", p.stem)), entry=entry, seed=seed, suite=suite, summary=data)
        try:
            run.s = {e["scenario_id"]: float(e[M.SCORE_METRIC]) for e in data["episodes"]}
        except (KeyError, TypeError, ValueError) as exc:
            problems.append(f"{p}: episodes lack {M.SCORE_METRIC} ({exc})")
            continue
        runs.append(run)
    # Mixed hashes inside one folder are refused even if each matched *a* version.
    for folder in sorted({r.path.parent for r in runs}):
        inside = [r for r in runs if r.path.parent == folder]
        for key in ("metrics_hash", "suite_hash"):
            values = {r.summary.get(key) for r in inside}
            if len(values) > 1:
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


def _suite_table(suite: str, runs: list[Run], n_boot: int, seed: int) -> tuple[list[dict], dict, str | None]:
    """Rows of one suite's table, the per-entry score matrices (for plots) and a note."""
    spec = load_suite(suite)
    ids = spec.scenario_ids
    problems = [f"{r.path}: scenarios differ from the suite's" for r in runs if sorted(r.s) != sorted(ids)]
    if problems:
        raise LeaderboardError("refusing to build the leaderboard:\n  " + "\n  ".join(problems))
    entries: dict[str, list[Run]] = {}
    for r in runs:
        entries.setdefault(r.entry, []).append(r)
    missing = [ref for ref in REFERENCES if ref not in entries]
    if missing:
        return [], {}, f"{suite}: skipped, no {' / '.join(missing)} reference result (run crane-rl evaluate)"

    def matrix(rs: list[Run], key: str = M.SCORE_METRIC) -> np.ndarray:
        rs = sorted(rs, key=lambda r: -1 if r.seed is None else r.seed)
        if key == M.SCORE_METRIC:
            return np.array([[r.s[i] for i in ids] for r in rs])
        return np.array(
            [[{e["scenario_id"]: e[key] for e in r.summary["episodes"]}[i] for i in ids] for r in rs], dtype=float
        )

    s_zero = matrix(entries["zero"]).mean(axis=0)
    s_dpf = matrix(entries["dpf"]).mean(axis=0)
    gap = M.reference_gap(s_zero, s_dpf)
    scores = {e: M.normalised_scores(matrix(rs), s_zero, gap) for e, rs in entries.items()}
    z_iqm, d_iqm = stats.iqm(scores["zero"]), stats.iqm(scores["dpf"])
    if not (abs(z_iqm) < 1e-9 and abs(d_iqm - 1.0) < 1e-9 and np.all(scores["zero"] == 0.0)):
        raise AssertionError(f"{suite}: normalisation broken: IQM zero = {z_iqm!r}, dpf = {d_iqm!r} (must be 0 and 1)")
    code = {(r.summary.get("provenance") or {}).get("source_hash") for r in runs}
    note = None
    if len(code) > 1:
        note = (
            f"{suite}: the runs were computed with different code versions (provenance source_hash / git commit "
            "differ): "
            + ", ".join(
                f"{r.run}={str((r.summary.get('provenance') or {}).get('source_hash'))[:8]}"
                f"@{str((r.summary.get('provenance') or {}).get('git_commit'))[:8]}"
                for r in runs
            )
            + "; re-run them on one version for a clean comparison"
        )
    order = sorted(entries, key=lambda e: (e not in REFERENCES, -stats.iqm(scores[e]), e))
    rows = []
    for k, e in enumerate(order):
        sc = scores[e]
        point, lo, hi = stats.stratified_bootstrap_ci(sc, "iqm", n_boot=n_boot, rng=np.random.default_rng([seed, k]))
        p, plo, phi = stats.probability_of_improvement_ci(
            sc, scores["dpf"], n_boot=n_boot, rng=np.random.default_rng([seed, k, 1])
        )

        def phys(key: str, how: str, e: str = e) -> float:
            x = matrix(entries[e], key)
            x = x[np.isfinite(x)]
            return float(np.median(x) if how == "median" else np.mean(x))

        rows.append(
            {
                "suite": suite,
                "env_id": spec.env_id,
                "entry": e,
                "n_seeds": sc.shape[0],
                "n_scenarios": sc.shape[1],
                "seeds": " ".join(
                    "-" if r.seed is None else str(r.seed)
                    for r in sorted(entries[e], key=lambda r: -1 if r.seed is None else r.seed)
                ),
                "iqm_score": point,
                "ci_low": lo,
                "ci_high": hi,
                "mean_score": float(sc.mean()),
                "median_score": float(np.median(sc)),
                "poi_vs_dpf": p,
                "poi_ci_low": plo,
                "poi_ci_high": phi,
                "median_rms_sway_deg": phys("rms_sway_deg", "median"),
                "median_peak_sway_deg": phys("peak_sway_deg", "median"),
                "median_residual_sway_deg": phys("residual_sway_deg", "median"),
                "mean_workability": phys("workability", "mean"),
                "mean_saturation": phys("saturation", "mean"),
                "median_tracking_rms_m": phys("tracking_rms_m", "median"),
                "diverged": int(sum(bool(ep["diverged"]) for r in entries[e] for ep in r.summary["episodes"])),
                "sway_limit": int(sum(bool(ep["sway_limit"]) for r in entries[e] for ep in r.summary["episodes"])),
                "dpf_relative_sway_iqm": 1.0 - gap,
                "metrics_hash": M.METRICS_HASH,
                "suite_hash": spec.hash,
            }
        )
    return rows, {e: scores[e] for e in order}, note


_CSV_COLUMNS = (
    "suite",
    "env_id",
    "entry",
    "n_seeds",
    "seeds",
    "n_scenarios",
    "iqm_score",
    "ci_low",
    "ci_high",
    "mean_score",
    "median_score",
    "poi_vs_dpf",
    "poi_ci_low",
    "poi_ci_high",
    "median_rms_sway_deg",
    "median_peak_sway_deg",
    "median_residual_sway_deg",
    "mean_workability",
    "mean_saturation",
    "median_tracking_rms_m",
    "diverged",
    "sway_limit",
    "dpf_relative_sway_iqm",
    "metrics_hash",
    "suite_hash",
)


def _markdown(rows: list[dict], notes: list[str], n_boot: int, results_dir: Path, has_plots: bool) -> str:
    lines = [
        "# crane-rl leaderboard",
        "",
        f"Generated by `crane-rl leaderboard --results {results_dir}` from the summaries of `crane-rl evaluate`.",
        f"Metrics module hash `{M.METRICS_HASH[:16]}`; score metric S = `{M.SCORE_METRIC}` (RMS of the sway "
        "magnitude over the episode, lower is better).",
        "",
        "**Score** (per episode, higher is better): `(1 - r) / (1 - r_DPF)` with `r = S / S_zero` on the same "
        "scenario and `r_DPF` the suite's IQM of DPF's `S_DPF / S_zero`; so 0 = uncontrolled (zero policy) and "
        "1 = the thesis's DPF, by construction (asserted). "
        f"**IQM** over training seeds x scenarios, **95% CI** by a two-stage stratified bootstrap ({n_boot} "
        "replicates: scenarios resampled, then seeds within each scenario; the normalisation constants stay those "
        "of the full suite, so zero's interval is [0, 0] and DPF's shows how much its IQM moves with the scenario "
        "sample). **P(>DPF)**: probability of improvement "
        "over DPF (Mann-Whitney U / (n m) per scenario, averaged over scenarios; ties count 1/2), with its bootstrap "
        "CI. Physical metrics over all episodes of the entry: median peak sway and RMS sway (deg), mean workability "
        f"(fraction of time with sway < {M.WORKABILITY_BOUND_DEG:g} deg), mean fraction of time with a drive "
        "saturated. Deterministic references have one run; learned entries need several seeds.",
        "",
    ]
    for suite in dict.fromkeys(r["suite"] for r in rows):
        sr = [r for r in rows if r["suite"] == suite]
        spec = load_suite(suite)
        lines += [
            f"## {suite} (`{sr[0]['env_id']}`, {sr[0]['n_scenarios']} scenarios, suite hash "
            f"`{sr[0]['suite_hash'][:12]}`)",
            "",
            f"{spec.description}.",
            "",
            f"DPF's typical RMS sway relative to the uncontrolled crane (IQM of S_DPF / S_zero): "
            f"{sr[0]['dpf_relative_sway_iqm']:.3f}.",
            "",
            "| entry | seeds | IQM score [95% CI] | P(>DPF) [95% CI] | median peak sway (deg) | "
            "median RMS sway (deg) | workability | saturation | diverged / sway-limit |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        for r in sr:
            lines.append(
                f"| {r['entry']} | {r['n_seeds']} | {r['iqm_score']:.3f} [{r['ci_low']:.3f}, {r['ci_high']:.3f}] "
                f"| {r['poi_vs_dpf']:.2f} [{r['poi_ci_low']:.2f}, {r['poi_ci_high']:.2f}] "
                f"| {r['median_peak_sway_deg']:.2f} | {r['median_rms_sway_deg']:.3f} "
                f"| {r['mean_workability']:.3f} | {r['mean_saturation']:.3f} | {r['diverged']} / {r['sway_limit']} |"
            )
        lines.append("")
    if notes:
        lines += ["## Notes", ""] + [f"- {n}" for n in notes] + [""]
    if has_plots:
        lines += [
            "## Plots",
            "",
            "![scores](leaderboard_scores.png)",
            "",
            "![performance profiles](leaderboard_profile.png)",
            "",
        ]
    return "\n".join(lines)


def _plots(
    score_mats: dict[str, dict[str, np.ndarray]], rows: list[dict], out: Path, n_boot: int, seed: int
) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    suites = list(score_mats)
    paths = []
    ncols = min(3, len(suites))
    nrows = -(-len(suites) // ncols)
    height = 1.5 + 0.45 * max(len(v) for v in score_mats.values())
    fig, axes = plt.subplots(nrows, ncols, figsize=(4.6 * ncols, height * nrows), squeeze=False)
    for ax in axes.ravel()[len(suites) :]:
        ax.set_visible(False)
    for ax, suite in zip(axes.ravel(), suites):
        sr = [r for r in rows if r["suite"] == suite][::-1]
        y = np.arange(len(sr))
        ax.errorbar(
            [r["iqm_score"] for r in sr],
            y,
            xerr=[[r["iqm_score"] - r["ci_low"] for r in sr], [r["ci_high"] - r["iqm_score"] for r in sr]],
            fmt="o",
            capsize=4,
        )
        ax.axvline(0.0, color="0.6", lw=0.8, ls="--")
        ax.axvline(1.0, color="0.6", lw=0.8, ls="--")
        ax.set_yticks(y, [r["entry"] for r in sr])
        ax.set_ylim(-0.6, len(sr) - 0.4)
        ax.set_title(suite)
        ax.set_xlabel("IQM normalised score (0 zero, 1 DPF)")
    fig.tight_layout()
    p = out / "leaderboard_scores.png"
    fig.savefig(p, dpi=120)
    plt.close(fig)
    paths.append(p)

    fig, axes = plt.subplots(nrows, ncols, figsize=(4.6 * ncols, 3.4 * nrows), squeeze=False)
    for ax in axes.ravel()[len(suites) :]:
        ax.set_visible(False)
    for ax, suite in zip(axes.ravel(), suites):
        mats = score_mats[suite]
        allv = np.concatenate([m.ravel() for m in mats.values()])
        taus = np.linspace(min(-0.5, allv.min()), max(2.0, np.quantile(allv, 0.99)), 200)
        for k, (entry, m) in enumerate(mats.items()):
            prof, lo, hi = stats.performance_profile(
                m, taus, n_boot=min(n_boot, 500), rng=np.random.default_rng([seed, 99, k])
            )
            ax.plot(taus, prof, label=entry)
            ax.fill_between(taus, lo, hi, alpha=0.2)
        ax.set_title(suite)
        ax.set_xlabel("normalised score tau")
        ax.set_ylabel("fraction of runs x scenarios > tau")
        ax.set_ylim(-0.02, 1.02)
        ax.legend(fontsize=8)
    fig.tight_layout()
    p = out / "leaderboard_profile.png"
    fig.savefig(p, dpi=120)
    plt.close(fig)
    paths.append(p)
    return paths


def build_leaderboard(
    results_dir: str | Path = "results/eval",
    out_dir: str | Path | None = "results",
    n_boot: int = 2000,
    seed: int = 0,
    plots: bool = True,
) -> dict[str, Any]:
    """Aggregate, check and (with ``out_dir``) write the leaderboard; returns rows, scores, notes, paths."""
    by_suite = collect(results_dir)
    rank = {"test": 0, "ood": 1, "val": 2, "quick": 3}
    order = sorted(by_suite, key=lambda s: (load_suite(s).crane, rank.get(load_suite(s).split, 9), s))
    rows: list[dict] = []
    mats: dict[str, dict[str, np.ndarray]] = {}
    notes: list[str] = []
    for suite in order:
        r, m, note = _suite_table(suite, by_suite[suite], n_boot, seed)
        rows += r
        if m:
            mats[suite] = m
        if note:
            notes.append(note)
    if not rows:
        raise LeaderboardError("no suite has both the zero and dpf references: " + "; ".join(notes))
    paths: list[Path] = []
    if out_dir is not None:
        out = Path(out_dir)
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=list(_CSV_COLUMNS), lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{r[k]:.6g}" if isinstance(r[k], float) else r[k]) for k in _CSV_COLUMNS})
        if plots:
            out.mkdir(parents=True, exist_ok=True)
            paths += _plots(mats, rows, out, n_boot, seed)
        write_file(out / "leaderboard.csv", buf.getvalue())
        write_file(out / "leaderboard.md", _markdown(rows, notes, n_boot, Path(results_dir), plots))
        paths = [out / "leaderboard.md", out / "leaderboard.csv"] + paths
    return {"rows": rows, "scores": mats, "notes": notes, "paths": paths}


def _run_cli(args: argparse.Namespace) -> int:
    try:
        result = build_leaderboard(args.results, args.out, n_boot=args.n_boot, seed=args.seed, plots=not args.no_plots)
    except (ValueError, FileNotFoundError) as exc:
        print(f"crane-rl leaderboard: error: {exc}", file=sys.stderr)
        return 2
    for r in result["rows"]:
        print(
            f"{r['suite']:12s} {r['entry']:16s} IQM {r['iqm_score']:7.3f} [{r['ci_low']:.3f}, {r['ci_high']:.3f}]  "
            f"P(>DPF) {r['poi_vs_dpf']:.2f}  peak sway {r['median_peak_sway_deg']:.2f} deg"
        )
    for n in result["notes"]:
        print(f"note: {n}")
    print("wrote " + ", ".join(str(p) for p in result["paths"]))
    return 0


def add_leaderboard_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``crane-rl leaderboard`` (``set_defaults(func=...)``; the func returns an exit code)."""
    p = subparsers.add_parser(
        "leaderboard",
        help="aggregate evaluation summaries into results/leaderboard.{md,csv}",
        description=__doc__.split("\n\n")[0],
    )
    p.add_argument("--results", default="results/eval", help="folder of <suite>/<run>.json summaries")
    p.add_argument("--out", default="results", help="where leaderboard.md/.csv and the plots go")
    p.add_argument("--n-boot", type=int, default=2000, help="bootstrap replicates")
    p.add_argument("--seed", type=int, default=0, help="bootstrap seed")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.set_defaults(func=_run_cli)
    return p

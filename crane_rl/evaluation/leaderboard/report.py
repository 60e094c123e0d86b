"""``crane-rl leaderboard``: the tables, CSV files and plots built from the checked runs.

Usage::

    crane-rl leaderboard [--results results/v1/eval] [--out results/v1] [--n-boot 2000] [--seed 0]
                         [--verify [--sample N] [--allow-pickle]]

Reads ``<results>/<suite>/*.json`` (written by ``crane-rl evaluate``; ``partial/`` sub-folders are
not read), checks them (:mod:`~crane_rl.evaluation.leaderboard.runs`), scores them
(:mod:`~crane_rl.evaluation.leaderboard.table`) and writes ``leaderboard.md``,
``leaderboard.csv``, ``leaderboard_breakdown.csv`` (IQM score by sea state / task),
``leaderboard_scores.png`` (IQM, intervals and per-seed IQMs per suite; the axis is set by the
references' scale and entries beyond it are drawn at the edge, labelled with their value) and
``leaderboard_profile.png`` (performance profiles) and ``leaderboard.html`` (all of it on one
self-contained, sortable page: :mod:`~crane_rl.evaluation.leaderboard.html`).

``--verify`` first re-runs episodes of every run from its recorded policy (all of them, or
``--sample N`` per run chosen with ``--seed``) and refuses the results if any metric differs
(:mod:`~crane_rl.evaluation.leaderboard.verify`): the check that catches a result edited
consistently. Run it from the folder the results were evaluated in (model paths are relative).
"""

from __future__ import annotations

import argparse
import csv
import io
from pathlib import Path
from typing import Any

import numpy as np

from crane_rl.evaluation.leaderboard.html import leaderboard_html
from crane_rl.evaluation.leaderboard.runs import LeaderboardError, collect
from crane_rl.evaluation.leaderboard.table import (
    CLAIM_SEEDS,
    MIN_RANKED_SEEDS,
    REFERENCES,
    TUNED_REFERENCE,
    entry_rng,
    rank_note,
    suite_table,
)
from crane_rl.evaluation.leaderboard.verify import REPRODUCE_RTOL, verify_runs
from crane_rl.scoring import metrics as metrics_v0
from crane_rl.scoring import metrics_v1, stats
from crane_rl.tasks.suites import load_suite
from crane_rl.util.atomic import write_files
from crane_rl.util.checks import int_at_least
from crane_rl.util.commands import add_command

CSV_COLUMNS = (
    "suite",
    "benchmark",
    "env_id",
    "entry",
    "n_seeds",
    "seeds",
    "ranked",
    "privileged",
    "n_scenarios",
    "iqm_score",
    "ci_low",
    "ci_high",
    "mean_score",
    "median_score",
    "poi_vs_dpf",
    "poi_ci_low",
    "poi_ci_high",
    "poi_vs_dpf_tuned",
    "poi_tuned_ci_low",
    "poi_tuned_ci_high",
    "iqm_diff_vs_dpf_tuned",
    "diff_tuned_ci_low",
    "diff_tuned_ci_high",
    "residual_base",
    "iqm_diff_vs_base",
    "diff_base_ci_low",
    "diff_base_ci_high",
    "n_failed",
    "n_episodes",
    "median_rms_sway_deg",
    "median_peak_sway_deg",
    "median_residual_sway_deg",
    "mean_workability",
    "median_tracking_rms_m",
    "median_sign_changes_per_s",
    "median_correction_tv_per_s",
    "mean_saturation",
    "mean_saturation_rate",
    "mean_saturation_accel",
    "mean_saturation_travel",
    "diverged",
    "sway_limit",
    "dpf_relative_sway_iqm",
    "metrics_hash",
    "suite_hash",
)
BREAKDOWN_COLUMNS = ("suite", "group_by", "group", "entry", "n_scenarios", "iqm_score")
#: the score axis of the plots: the references' scale with room on both sides
SCORE_AXIS = (-1.0, 2.0)


def _csv_text(rows: list[dict], columns: tuple[str, ...]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(columns), lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: (f"{r[k]:.6g}" if isinstance(r[k], float) else r[k]) for k in columns})
    return buf.getvalue()


def _f(x: float, fmt: str) -> str:
    return "-" if not np.isfinite(x) else format(x, fmt)


def _interval(r: dict, point: str, prefix: str, fmt: str) -> str:
    """``point [low, high]`` of row ``r`` (``-`` where the suite has no tuned DPF row)."""
    if not np.isfinite(r[point]):
        return "-"
    return f"{r[point]:{fmt}} [{r[prefix + '_ci_low']:{fmt}}, {r[prefix + '_ci_high']:{fmt}}]"


_SCORE_TEXT = {
    0: (
        "**Score** (per episode, higher is better): `(1 - r) / (1 - r_DPF)` with `r = S / S_zero` on the same "
        "scenario and `r_DPF` the suite's IQM of DPF's `S_DPF / S_zero`; so 0 = uncontrolled (zero policy) and "
        "1 = the thesis's DPF, by construction (asserted). S = RMS sway over the episode (benchmark v0)."
    ),
    1: (
        "**Score** (benchmark v1, per episode, higher is better): v0's `(1 - r) / (1 - r_DPF)` with `r = S / S_zero` "
        "on the same scenario and `r_DPF` the suite's IQM of DPF's `S_DPF / S_zero` (S = RMS sway), except that an "
        "episode whose tracking RMS exceeds the operator-only crane's on the same scenario by more than "
        f"{metrics_v1.TRACKING_MARGIN_M['ship']:g} m (ship) / {metrics_v1.TRACKING_MARGIN_M['tower']:g} m (tower) "
        "*fails* and scores at most 0 (**failed**: such episodes of all seeds). Smoothness: sign changes per "
        "second of the controller's correction to the operator's drive rates (median over episodes); saturation "
        "split into rate / acceleration / travel limits (mean fraction of steps)."
    ),
}


#: the headroom line of a suite: the references from the weakest to the privileged one
HEADROOM = (
    ("zero", "zero"),
    ("dpf", "DPF"),
    ("dpf-tuned", "tuned DPF"),
    ("lqr", "LQG"),
    ("mpc", "MPC"),
    ("preview-mpc", "privileged preview MPC"),
)


def _headroom_line(sr: list[dict]) -> list[str]:
    """``zero 0 -> DPF 1 -> tuned DPF -> LQG -> MPC -> privileged preview`` with the suite's IQM scores."""
    by_entry = {r["entry"]: r for r in sr}
    if "lqr" not in by_entry and "mpc" not in by_entry:
        return []
    steps = [f"{label} {by_entry[e]['iqm_score']:.2f}" for e, label in HEADROOM if e in by_entry]
    return ["Headroom (IQM score): " + " -> ".join(steps) + ".", ""]


def _claimant(r: dict) -> str:
    """An entry's name in the claim line, marked when it has fewer training seeds than a claim needs."""
    if r["deterministic"] or r["n_seeds"] >= CLAIM_SEEDS:  # a deterministic policy has no training seeds
        return r["entry"]
    return f"{r['entry']} ({r['n_seeds']} seeds, short of the {CLAIM_SEEDS} a claim needs)"


def _comparison_line(sr: list[dict]) -> list[str]:
    """Which ranked, causal entries beat tuned DPF by the paired interval, out of how many were compared
    (every comparison at 95% may claim by chance, so the count of comparisons belongs to the claim)."""
    compared = [
        r
        for r in sr
        if r["ranked"] and r["entry"] not in (*REFERENCES, TUNED_REFERENCE) and np.isfinite(r["diff_tuned_ci_low"])
    ]
    if not compared:
        return []
    above = [_claimant(r) for r in compared if r["diff_tuned_ci_low"] > 0.0]
    return [
        f"Above tuned DPF (paired 95% interval of the IQM difference above 0): {', '.join(above) or 'none'}; "
        f"{len(compared)} ranked entr{'y' if len(compared) == 1 else 'ies'} compared.",
        "",
    ]


def _residual_line(sr: list[dict]) -> list[str]:
    """Each residual entry against its own base, paired: what its learned part adds (the base may be
    far above or below tuned DPF, so the comparison with tuned DPF alone does not say it). A residual
    on the zero policy is the whole policy (a filtered policy from scratch): its line would restate
    its score, so it is left out."""
    parts = [
        f"{r['entry']} on {r['residual_base']} {_interval(r, 'iqm_diff_vs_base', 'diff_base', '+.3f')}"
        for r in sr
        if np.isfinite(r["iqm_diff_vs_base"]) and r["residual_base"] != "zero"
    ]
    if not parts:
        return []
    return ["Residual entries against their own base (IQM difference [paired 95% CI]): " + "; ".join(parts) + ".", ""]


def _suite_markdown(suite: str, sr: list[dict]) -> list[str]:
    spec = load_suite(suite)
    v1 = sr[0]["benchmark"] == "v1"
    lines = [
        f"## {suite} (`{sr[0]['env_id']}`, {sr[0]['n_scenarios']} scenarios, suite hash `{sr[0]['suite_hash'][:12]}`)",
        "",
        f"{spec.description}.",
        "",
        f"DPF's typical RMS sway relative to the uncontrolled crane (IQM of S_DPF / S_zero): "
        f"{sr[0]['dpf_relative_sway_iqm']:.3f}.",
        "",
    ]
    if v1:
        lines += [
            "| entry | seeds | IQM score [95% CI] | P(>DPF) | P(>tuned DPF) [95% CI] | IQM - tuned DPF [paired 95% CI] "
            "| failed | median RMS sway (deg) | median tracking (m) | sign changes / s | "
            "saturation rate / accel / travel | diverged / sway-limit |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|",
        ]
    else:
        lines += [
            "| entry | seeds | IQM score [95% CI] | P(>DPF) [95% CI] | median peak sway (deg) | "
            "median RMS sway (deg) | workability | saturation | diverged / sway-limit |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
    for r in sr:
        seeds = f"{r['n_seeds']}" + rank_note(r)
        score = f"{r['iqm_score']:.3f} [{r['ci_low']:.3f}, {r['ci_high']:.3f}]"
        if v1:
            lines.append(
                f"| {r['entry']} | {seeds} | {score} | {r['poi_vs_dpf']:.2f} | {_interval(r, 'poi_vs_dpf_tuned', 'poi_tuned', '.2f')} "
                f"| {_interval(r, 'iqm_diff_vs_dpf_tuned', 'diff_tuned', '+.3f')} "
                f"| {r['n_failed']} / {r['n_episodes']} | {r['median_rms_sway_deg']:.3f} "
                f"| {_f(r['median_tracking_rms_m'], '.3f')} | {_f(r['median_sign_changes_per_s'], '.2f')} "
                f"| {_f(r['mean_saturation_rate'], '.3f')} / {_f(r['mean_saturation_accel'], '.3f')} / "
                f"{_f(r['mean_saturation_travel'], '.3f')} | {r['diverged']} / {r['sway_limit']} |"
            )
        else:
            lines.append(
                f"| {r['entry']} | {seeds} | {score} "
                f"| {r['poi_vs_dpf']:.2f} [{r['poi_ci_low']:.2f}, {r['poi_ci_high']:.2f}] "
                f"| {r['median_peak_sway_deg']:.2f} | {r['median_rms_sway_deg']:.3f} "
                f"| {r['mean_workability']:.3f} | {r['mean_saturation']:.3f} | {r['diverged']} / {r['sway_limit']} |"
            )
    lines.append("")
    return lines


def _breakdown_markdown(suite: str, breakdown: list[dict]) -> list[str]:
    br = [b for b in breakdown if b["suite"] == suite]
    if not br:
        return []
    groups = list(dict.fromkeys(b["group"] for b in br))
    entries = list(dict.fromkeys(b["entry"] for b in br))
    size = {b["group"]: b["n_scenarios"] for b in br}
    value = {(b["group"], b["entry"]): b["iqm_score"] for b in br}
    lines = [
        f"IQM score by {br[0]['group_by'].replace('_', ' ')}:",
        "",
        "| entry | " + " | ".join(f"{g} ({size[g]})" for g in groups) + " |",
        "|---|" + "---|" * len(groups),
    ]
    lines += [f"| {e} | " + " | ".join(f"{value[g, e]:.2f}" for g in groups) + " |" for e in entries]
    return [*lines, ""]


def _markdown(rows: list[dict], breakdown: list[dict], notes: list[str], n_boot: int, results_dir: Path) -> str:
    versions = sorted({int(r["benchmark"][1:]) for r in rows})
    hashes = ", ".join(f"v{v}: `{(metrics_v1 if v else metrics_v0).METRICS_HASH[:16]}`" for v in versions)
    lines = [
        "# crane-rl leaderboard",
        "",
        f"Generated by `crane-rl leaderboard --results {results_dir}` from the summaries of `crane-rl evaluate`.",
        f"Metric hash {hashes}.",
        "",
        *[_SCORE_TEXT[v] for v in versions],
        "",
        f"**IQM** over training seeds x scenarios, **95% CI** by a two-stage stratified bootstrap ({n_boot} "
        "replicates: scenarios resampled, then seeds within each scenario; the normalisation constants stay those "
        "of the full suite, so zero's interval is [0, 0] and DPF's shows how much its IQM moves with the scenario "
        "sample). **P(>DPF)**, **P(>tuned DPF)**: probability of improvement (Mann-Whitney U / (n m) per scenario, "
        "averaged over scenarios; ties count 1/2). **IQM - tuned DPF**: the entry's IQM score minus tuned DPF's with "
        "a paired bootstrap interval (every replicate draws one sample of scenarios for both, then the entry's seeds "
        "within it, so the spread of the seas both meet cancels); an interval above 0 is the benchmark's evidence "
        "that an entry beats tuned DPF. Deterministic references have one run; a learned entry with "
        f"fewer than {MIN_RANKED_SEEDS} training seeds is shown but **not ranked**: its claim does not count.",
        "",
    ]
    for suite in dict.fromkeys(r["suite"] for r in rows):
        suite_rows = [r for r in rows if r["suite"] == suite]
        lines += _suite_markdown(suite, suite_rows)
        lines += _headroom_line(suite_rows)
        if suite_rows[0]["benchmark"] == "v1":
            lines += _comparison_line(suite_rows) + _residual_line(suite_rows)
        lines += _breakdown_markdown(suite, breakdown)
    if notes:
        lines += ["## Notes", ""] + [f"- {n}" for n in notes] + [""]
    lines += [
        "## Plots",
        "",
        "![scores](leaderboard_scores.png)",
        "",
        "![performance profiles](leaderboard_profile.png)",
        "",
    ]
    return "\n".join(lines)


def _plots(score_mats: dict[str, dict[str, np.ndarray]], rows: list[dict], seed: int) -> dict[str, bytes]:
    """The two PNG figures (file name -> bytes): IQM and intervals per suite, performance profiles."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    suites = list(score_mats)
    ncols = min(3, len(suites))
    nrows = -(-len(suites) // ncols)
    lo_axis, hi_axis = SCORE_AXIS
    files = {}

    height = 1.5 + 0.45 * max(len(v) for v in score_mats.values())
    fig, axes = plt.subplots(nrows, ncols, figsize=(4.8 * ncols, height * nrows), squeeze=False)
    for ax in axes.ravel()[len(suites) :]:
        ax.set_visible(False)
    for ax, suite in zip(axes.ravel(), suites):
        sr = [r for r in rows if r["suite"] == suite][::-1]
        for y, r in enumerate(sr):
            x, lo, hi = r["iqm_score"], r["ci_low"], r["ci_high"]
            shown = min(max(x, lo_axis), hi_axis)
            ax.plot([max(lo, lo_axis), min(hi, hi_axis)], [y, y], color="C0", lw=2)
            ax.plot(shown, y, "o", color="C0" if shown == x else "C3")
            if shown != x:
                ax.annotate(f"{x:.2f}", (shown, y), textcoords="offset points", xytext=(4, 4), fontsize=7, color="C3")
            per_seed = stats.iqm(score_mats[suite][r["entry"]], axis=1)
            if len(per_seed) > 1:
                ax.plot(np.clip(per_seed, lo_axis, hi_axis), np.full(len(per_seed), y + 0.2), "|", color="0.3")
        ax.axvline(0.0, color="0.6", lw=0.8, ls="--")
        ax.axvline(1.0, color="0.6", lw=0.8, ls="--")
        ax.set_yticks(np.arange(len(sr)), [r["entry"] + ("" if r["ranked"] else " *") for r in sr])
        ax.set_ylim(-0.6, len(sr) - 0.4)
        ax.set_xlim(lo_axis - 0.05, hi_axis + 0.05)
        ax.set_title(suite)
        ax.set_xlabel("IQM score (0 zero, 1 DPF); | per seed; * not ranked")
    fig.tight_layout()
    files["leaderboard_scores.png"] = _png(fig)
    plt.close(fig)

    fig, axes = plt.subplots(nrows, ncols, figsize=(4.8 * ncols, 3.4 * nrows), squeeze=False)
    for ax in axes.ravel()[len(suites) :]:
        ax.set_visible(False)
    taus = np.linspace(lo_axis, hi_axis, 200)
    for ax, suite in zip(axes.ravel(), suites):
        for entry, m in score_mats[suite].items():
            prof, lo, hi = stats.performance_profile(m, taus, n_boot=300, rng=entry_rng(seed, entry, 99))
            ax.plot(taus, prof, label=entry, ls="--" if entry in ("zero", "dpf", TUNED_REFERENCE) else "-")
            ax.fill_between(taus, lo, hi, alpha=0.2)
        ax.set_title(suite)
        ax.set_xlabel("normalised score tau")
        ax.set_ylabel("fraction of runs x scenarios > tau")
        ax.set_ylim(-0.02, 1.02)
        ax.legend(fontsize=7)
    fig.tight_layout()
    files["leaderboard_profile.png"] = _png(fig)
    plt.close(fig)
    return files


def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    return buf.getvalue()


def build_leaderboard(
    results_dir: str | Path = "results/v1/eval",
    out_dir: str | Path | None = "results/v1",
    n_boot: int = 2000,
    seed: int = 0,
    plots: bool = True,
    verify: bool = False,
    sample: int | None = None,
    allow_pickle: bool = False,
) -> dict[str, Any]:
    """Aggregate, check and (with ``out_dir``) write the leaderboard; returns rows, scores, notes, paths
    (and ``verified``: the number of episodes re-run). ``verify``: re-run ``sample`` episodes per run
    (all: None), chosen with ``seed``, first (module docstring)."""
    by_suite = collect(results_dir)
    verified, verify_notes = 0, []
    if verify:
        problems, verified, verify_notes = verify_runs(by_suite, sample=sample, seed=seed, allow_pickle=allow_pickle)
        if problems:
            raise LeaderboardError(
                "refusing to build the leaderboard: re-running recorded episodes does not reproduce these "
                "results:\n  " + "\n  ".join(problems)
            )
    rank = {"test": 0, "ood": 1, "robust": 2, "val": 3, "quick": 4}
    specs = {s: load_suite(s) for s in by_suite}
    order = sorted(by_suite, key=lambda s: (specs[s].crane, rank.get(specs[s].split, 9), s))
    rows: list[dict] = []
    breakdown: list[dict] = []
    mats: dict[str, dict[str, np.ndarray]] = {}
    notes: list[str] = list(verify_notes)
    for suite in order:
        table = suite_table(suite, by_suite[suite], n_boot, seed)
        rows += table.rows
        breakdown += table.breakdown
        notes += table.notes
        if table.scores:
            mats[suite] = table.scores
    if not rows:
        raise ValueError("no suite has both the zero and dpf references: " + "; ".join(notes))
    paths: list[Path] = []
    if out_dir is not None:
        out = Path(out_dir)
        files = {
            "leaderboard.md": _markdown(rows, breakdown, notes, n_boot, Path(results_dir)),
            "leaderboard.csv": _csv_text(rows, CSV_COLUMNS),
            "leaderboard_breakdown.csv": _csv_text(breakdown, BREAKDOWN_COLUMNS),
        }
        if plots:
            files.update(_plots(mats, rows, seed))
        images = {name: data for name, data in files.items() if name.endswith(".png")}
        files["leaderboard.html"] = leaderboard_html(rows, by_suite, images, notes, out, SCORE_AXIS)
        write_files([(out / name, data) for name, data in files.items()])
        paths = [out / name for name in files]
    return {
        "rows": rows,
        "breakdown": breakdown,
        "scores": mats,
        "notes": notes,
        "paths": paths,
        "verified": verified,
    }


def _run_cli(args: argparse.Namespace) -> int:
    result = build_leaderboard(
        args.results,
        args.out,
        n_boot=args.n_boot,
        seed=args.seed,
        plots=not args.no_plots,
        verify=args.verify,
        sample=args.sample,
        allow_pickle=args.allow_pickle,
    )
    if args.verify:
        print(
            f"verified: {result['verified']} re-run episode(s) reproduce every recorded metric "
            f"(to {REPRODUCE_RTOL:g} relative: CPUs differ in the last bits)"
        )
    for r in result["rows"]:
        print(
            f"{r['suite']:16s} {r['entry']:16s} IQM {r['iqm_score']:7.3f} [{r['ci_low']:.3f}, {r['ci_high']:.3f}]  "
            f"P(>DPF) {r['poi_vs_dpf']:.2f}  failed {r['n_failed']}/{r['n_episodes']}"
        )
    for n in result["notes"]:
        print(f"note: {n}")
    print("wrote " + ", ".join(str(p) for p in result["paths"]))
    return 0


def add_leaderboard_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``crane-rl leaderboard`` (``set_defaults(func=...)``; the func returns an exit code)."""
    p = add_command(subparsers, "leaderboard", help="aggregate evaluation summaries into a leaderboard", doc=__doc__)
    p.add_argument("--results", default="results/v1/eval", help="folder of <suite>/<run>.json summaries")
    p.add_argument("--out", default="results/v1", help="where leaderboard.md/.csv and the plots go")
    p.add_argument("--n-boot", type=int, default=2000, help="bootstrap replicates")
    p.add_argument("--seed", type=int, default=0, help="bootstrap seed (and --verify's choice of episodes)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument("--verify", action="store_true", help="first re-run recorded episodes; refuse any that differ")
    p.add_argument("--sample", type=int_at_least(1), help="--verify: episodes re-run per run (default: all)")
    p.add_argument("--allow-pickle", action="store_true", help="--verify: allow re-running pickled SB3 models")
    p.set_defaults(func=_run_cli, error_note="nothing was written")
    return p


__all__ = ["CSV_COLUMNS", "build_leaderboard", "add_leaderboard_parser"]

"""``leaderboard.html``: the leaderboard as one self-contained page, sortable, with the plots inside.

Markdown shows the numbers; a reader comparing entries wants to sort by another column, see how
wide each interval is against the 0 (zero) and 1 (DPF) marks, and open an entry's episodes. The
page does that without a server or a network: inline CSS and JS (no CDN), the PNG plots embedded
as base64, the confidence intervals drawn as CSS bars on the plots' score axis, and relative links
to every run's per-episode CSV (valid while the page sits where ``crane-rl leaderboard`` wrote it,
beside the results folder it read). It holds no ``http(s)`` URL, so it works offline and leaks
nothing when opened.
"""

from __future__ import annotations

import base64
import html
import os
from pathlib import Path

import numpy as np

from crane_rl.evaluation.leaderboard.runs import Run
from crane_rl.evaluation.leaderboard.table import rank_note

__all__ = ["leaderboard_html"]

#: (header, row key, number format or None for text) of each table column
COLUMNS = (
    ("entry", "entry", None),
    ("seeds", "n_seeds", "d"),
    ("IQM score", "iqm_score", ".3f"),
    ("95% CI", "ci_low", None),
    ("P(>DPF)", "poi_vs_dpf", ".2f"),
    ("P(>tuned DPF)", "poi_vs_dpf_tuned", ".2f"),
    ("IQM - tuned DPF", "iqm_diff_vs_dpf_tuned", "+.3f"),
    ("IQM - own base (residual)", "iqm_diff_vs_base", "+.3f"),
    ("failed", "n_failed", "d"),
    ("median RMS sway (deg)", "median_rms_sway_deg", ".3f"),
    ("median tracking (m)", "median_tracking_rms_m", ".3f"),
    ("sign changes / s", "median_sign_changes_per_s", ".2f"),
    ("diverged / sway-limit", "diverged", None),
    ("episodes (CSV)", "entry", None),
)

_CSS = """
body{font-family:system-ui,sans-serif;margin:1.5em;color:#222;max-width:1400px}
table{border-collapse:collapse;margin:.5em 0 1.5em;font-size:.9em}
th,td{border-bottom:1px solid #ddd;padding:.3em .6em;text-align:right;white-space:nowrap}
th{cursor:pointer;background:#f4f4f4;user-select:none}th:after{content:" \\2195";color:#aaa}
th.asc:after{content:" \\2191";color:#222}th.desc:after{content:" \\2193";color:#222}
td.text{text-align:left}tr.ref td.text:first-child{font-style:italic}tr.unranked{color:#888}
.ci{position:relative;width:180px;height:12px;background:#fafafa;border:1px solid #eee}
.ci .bar{position:absolute;top:3px;height:6px;background:#4a7fb5}
.ci .pt{position:absolute;top:0;width:2px;height:12px;background:#c03}
.ci .mark{position:absolute;top:0;width:1px;height:12px;background:#999}
img{max-width:100%}code{background:#f4f4f4;padding:0 .2em}
"""

# Sorting: a click on a header orders the rows of its table by the cells' data-v (numbers when
# every cell has one, else text); a second click reverses.
_JS = """
document.querySelectorAll("table.board").forEach(function(table){
  table.querySelectorAll("th").forEach(function(th, col){
    th.addEventListener("click", function(){
      var body = table.tBodies[0], rows = Array.from(body.rows);
      var asc = !th.classList.contains("asc");
      table.querySelectorAll("th").forEach(function(h){h.classList.remove("asc","desc");});
      th.classList.add(asc ? "asc" : "desc");
      var key = function(r){var v = r.cells[col].dataset.v; var x = parseFloat(v); return isNaN(x) ? v : x;};
      rows.sort(function(a, b){var x = key(a), y = key(b); return (x < y ? -1 : x > y ? 1 : 0) * (asc ? 1 : -1);});
      rows.forEach(function(r){body.appendChild(r);});
    });
  });
});
document.body.dataset.sortable = "yes";
"""


def _fmt(value: object, fmt: str) -> str:
    x = float(value)  # type: ignore[arg-type]
    return "-" if not np.isfinite(x) else format(int(x) if fmt == "d" else x, fmt)


def _ci_bar(row: dict, axis: tuple[float, float]) -> str:
    lo_axis, hi_axis = axis

    def pos(x: float) -> float:
        return 100.0 * (min(max(x, lo_axis), hi_axis) - lo_axis) / (hi_axis - lo_axis)

    lo, hi, point = pos(row["ci_low"]), pos(row["ci_high"]), pos(row["iqm_score"])
    marks = "".join(f'<span class="mark" style="left:{pos(m):.1f}%"></span>' for m in (0.0, 1.0))
    return (
        f'<div class="ci" title="[{row["ci_low"]:.3f}, {row["ci_high"]:.3f}]">{marks}'
        f'<span class="bar" style="left:{lo:.1f}%;width:{max(hi - lo, 0.5):.1f}%"></span>'
        f'<span class="pt" style="left:{point:.1f}%"></span></div>'
    )


def _csv_links(runs: list[Run], out_dir: Path) -> str:
    links = []
    for r in sorted(runs, key=lambda r: r.run):
        csv_path = r.path.with_name(str(r.summary.get("csv", f"{r.run}.csv")))
        href = Path(os.path.relpath(csv_path.resolve(), out_dir.resolve())).as_posix()
        links.append(f'<a href="{html.escape(href)}">{html.escape(r.run)}</a>')
    return " ".join(links)


def _cell(header: str, key: str, fmt: str | None, row: dict, runs: list[Run], out_dir: Path, axis) -> str:
    if header == "95% CI":
        return f'<td data-v="{row["ci_low"]:.6g}">{_ci_bar(row, axis)}</td>'
    if header == "episodes (CSV)":
        return f'<td class="text" data-v="{html.escape(row["entry"])}">{_csv_links(runs, out_dir)}</td>'
    if header == "diverged / sway-limit":
        return f'<td data-v="{row["diverged"] + row["sway_limit"]}">{row["diverged"]} / {row["sway_limit"]}</td>'
    if fmt is None:
        text = html.escape(str(row[key]) + rank_note(row))
        return f'<td class="text" data-v="{html.escape(str(row[key]))}">{text}</td>'
    value = float(row[key])
    return f'<td data-v="{value if np.isfinite(value) else ""}">{_fmt(value, fmt)}</td>'


def _suite_table(suite: str, rows: list[dict], runs: list[Run], out_dir: Path, axis) -> str:
    by_entry: dict[str, list[Run]] = {}
    for r in runs:
        by_entry.setdefault(r.entry, []).append(r)
    head = "".join(f"<th>{html.escape(h)}</th>" for h, _, _ in COLUMNS)
    body = []
    for row in rows:
        classes = " ".join(
            c for c, on in (("ref", row["entry"] in ("zero", "dpf")), ("unranked", not row["ranked"])) if on
        )
        cells = "".join(_cell(h, k, f, row, by_entry.get(row["entry"], []), out_dir, axis) for h, k, f in COLUMNS)
        body.append(f'<tr class="{classes}" data-entry="{html.escape(row["entry"])}">{cells}</tr>')
    return (
        f'<section id="suite-{html.escape(suite)}"><h2>{html.escape(suite)} '
        f"(<code>{html.escape(rows[0]['env_id'])}</code>, {rows[0]['n_scenarios']} scenarios)</h2>"
        f'<table class="board"><thead><tr>{head}</tr></thead><tbody>{"".join(body)}</tbody></table></section>'
    )


def leaderboard_html(
    rows: list[dict],
    runs: dict[str, list[Run]],
    images: dict[str, bytes],
    notes: list[str],
    out_dir: Path,
    score_axis: tuple[float, float],
) -> str:
    """The page (module docstring): one sortable table per suite, the plots, the notes.

    :param rows: the leaderboard rows (``build_leaderboard``'s), in display order
    :param runs: the checked runs per suite (``collect``'s), for the CSV links
    :param images: PNG bytes by file name (embedded as base64, in this order)
    :param notes: the leaderboard's notes
    :param out_dir: where the page is written (links are relative to it)
    :param score_axis: the score range of the CI bars (the plots' axis)
    """
    sections = [
        _suite_table(suite, [r for r in rows if r["suite"] == suite], runs.get(suite, []), out_dir, score_axis)
        for suite in dict.fromkeys(r["suite"] for r in rows)
    ]
    pictures = [
        f'<figure><img alt="{html.escape(name)}" src="data:image/png;base64,{base64.b64encode(data).decode()}">'
        f"<figcaption>{html.escape(name)}</figcaption></figure>"
        for name, data in images.items()
    ]
    notes_html = "".join(f"<li>{html.escape(n)}</li>" for n in notes)
    lo, hi = score_axis
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>crane-rl leaderboard</title>'
        f"<style>{_CSS}</style></head><body><h1>crane-rl leaderboard</h1>"
        "<p>Score per episode: 0 = the uncontrolled crane (zero policy), 1 = the thesis's DPF; IQM over training "
        f"seeds x scenarios. Bars: 95% stratified-bootstrap interval on [{lo:g}, {hi:g}] (grey marks at 0 and 1, "
        "red tick the IQM). Click a header to sort; <code>leaderboard.md</code> beside this page explains every "
        "column.</p>"
        + "".join(sections)
        + (f"<h2>Notes</h2><ul>{notes_html}</ul>" if notes else "")
        + ("<h2>Plots</h2>" + "".join(pictures) if pictures else "")
        + f"<script>{_JS}</script></body></html>\n"
    )

"""What the leaderboard checks before it believes a result: its rows, their values, their uniqueness.

The per-episode CSV rows are the one source of truth. A summary JSON is accepted only if its CSV
is there, hashes to the recorded ``csv_sha256``, names the same run, label, policy, suite,
scenarios and seeds, and carries exactly the JSON's per-episode metrics; the leaderboard then
scores the CSV's numbers. Edited metrics in either file alone, or a garbage CSV, are refused.

Impossible values are refused whatever both files say: a non-finite or negative metric (the
return is the one that may be negative: it must be <= 0, the reward being a cost), a fraction
outside [0, 1], a flag other than 0 / 1, an RMS above the peak it is bounded by, a peak that is
not the larger of its planes, a tracking RMS above its maximum.

Duplicates are refused: two runs of one suite with identical per-episode rows (a file copied under
another name, counted as a second seed; references may coincide with each other), and two runs of
learned entries whose model folders hash alike (``policy_sha256``). A reference entry (``zero``,
``dpf``, ``dpf-tuned``, ``dpf-unfiltered``) is accepted only if its summary names that reference
policy, with no seed: the references set every score's scale.

Tampering that keeps both files and the hash consistent is caught only by re-running episodes
(``crane-rl leaderboard --verify``, :mod:`~crane_rl.evaluation.leaderboard.verify`).
"""

from __future__ import annotations

import csv
import hashlib
import io
import math
from pathlib import Path

from crane_rl.baselines import POLICY_NAMES

__all__ = [
    "FRACTIONS",
    "FLAGS",
    "csv_episodes",
    "duplicate_problems",
    "episode_problems",
    "reference_problems",
    "same_number",
]

#: metrics that are fractions of the episode or of a limit
FRACTIONS = (
    "workability",
    "saturation",
    "completed",
    "peak_rate_0",
    "peak_rate_1",
    "saturation_rate",
    "saturation_accel",
    "saturation_travel",
)
#: metrics that are 0 / 1 flags
FLAGS = ("diverged", "sway_limit")
#: (bounded, bound): bounded <= bound (up to rounding)
_ORDER = (
    ("rms_sway_in_deg", "peak_sway_in_deg"),
    ("rms_sway_out_deg", "peak_sway_out_deg"),
    ("tracking_rms_m", "tracking_max_m"),
)
_ROUNDING = 1e-9
_IDENTITY_COLUMNS = ("run", "label", "policy", "suite")


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        return float("nan")


def same_number(a: object, b: object) -> bool:
    """Equal numbers (NaN equal to NaN and to JSON's null)."""
    x = float("nan") if a is None else float(a)
    y = float("nan") if b is None else float(b)
    return (math.isnan(x) and math.isnan(y)) or x == y


def csv_episodes(json_path: Path, summary: dict, metric_names: tuple[str, ...]) -> tuple[list[str], dict[str, dict]]:
    """(problems, episodes by scenario id) of a summary's CSV, checked against the summary (module docstring)."""
    name = summary.get("csv")
    if not isinstance(name, str) or Path(name).name != name or not name.endswith(".csv"):
        return [f"{json_path}: its csv field {name!r} is not a file name beside it"], {}
    path = json_path.with_name(name)
    try:
        data = path.read_bytes()
    except OSError as exc:
        return [f"{json_path}: its per-episode CSV {path.name} is unreadable ({exc})"], {}
    if hashlib.sha256(data).hexdigest() != summary.get("csv_sha256"):
        return [f"{path}: sha256 differs from the csv_sha256 its summary records (edited or replaced)"], {}
    try:
        rows = list(csv.DictReader(io.StringIO(data.decode("utf-8"))))
    except (UnicodeDecodeError, csv.Error) as exc:
        return [f"{path}: not a CSV ({exc})"], {}
    problems = []
    json_episodes = summary.get("episodes") if isinstance(summary.get("episodes"), list) else []
    ids = [r.get("scenario_id") for r in rows]
    if ids != summary.get("scenario_ids") or ids != [e.get("scenario_id") for e in json_episodes]:
        return [f"{path}: its scenarios differ from its summary's"], {}
    episodes: dict[str, dict] = {}
    for row, ep in zip(rows, json_episodes):
        sid = row["scenario_id"]
        for col in _IDENTITY_COLUMNS:
            if row.get(col) != str(summary.get(col)):
                problems.append(
                    f"{path}: {sid}: {col} {row.get(col)!r} differs from the summary's {summary.get(col)!r}"
                )
        if not same_number(row.get("episode_seed"), ep.get("episode_seed")):
            problems.append(f"{path}: {sid}: episode_seed differs from the summary's")
        values = {}
        for key in metric_names:
            if key not in row:
                problems.append(f"{path}: lacks the metric column {key}")
                return problems, {}
            values[key] = _number(row[key])
            if not same_number(values[key], ep.get(key)):
                problems.append(f"{path}: {sid}: {key} {row[key]} in the CSV, {ep.get(key)!r} in the summary JSON")
        episodes[sid] = values
    return problems, episodes


def episode_problems(where: str, scenario_id: str, ep: dict[str, float]) -> list[str]:
    """The impossible values of one episode's metrics (module docstring)."""
    out = []
    for key, v in ep.items():
        if not math.isfinite(v):
            out.append(f"{where}: {scenario_id}: {key} is not finite ({v})")
        elif key == "episode_return":
            if v > 0:
                out.append(f"{where}: {scenario_id}: episode_return {v} > 0 (the reward is a cost)")
        elif v < 0:
            out.append(f"{where}: {scenario_id}: {key} {v} is negative")
        elif key in FRACTIONS and v > 1.0 + _ROUNDING:
            out.append(f"{where}: {scenario_id}: {key} {v} is a fraction above 1")
        elif key in FLAGS and v not in (0.0, 1.0):
            out.append(f"{where}: {scenario_id}: {key} {v} is a flag other than 0 / 1")
    if out:
        return out
    get = ep.get
    for low, high in _ORDER:
        if low in ep and high in ep and ep[low] > ep[high] * (1 + _ROUNDING) + _ROUNDING:
            out.append(f"{where}: {scenario_id}: {low} {ep[low]} above {high} {ep[high]}")
    if {"rms_sway_deg", "peak_sway_in_deg", "peak_sway_out_deg"} <= set(ep):
        bound = math.hypot(get("peak_sway_in_deg"), get("peak_sway_out_deg"))
        if ep["rms_sway_deg"] > bound * (1 + _ROUNDING) + _ROUNDING:
            out.append(f"{where}: {scenario_id}: rms_sway_deg {ep['rms_sway_deg']} above its planes' peaks ({bound})")
    if {"peak_sway_deg", "peak_sway_in_deg", "peak_sway_out_deg"} <= set(ep):
        if not same_number(ep["peak_sway_deg"], max(get("peak_sway_in_deg"), get("peak_sway_out_deg"))):
            out.append(f"{where}: {scenario_id}: peak_sway_deg {ep['peak_sway_deg']} is not its planes' larger peak")
    return out


def reference_problems(where: str, entry: str, seed: int | None, summary: dict) -> list[str]:
    """A reference entry must be its own policy, without a seed (module docstring)."""
    if entry not in POLICY_NAMES:
        return []
    if summary.get("policy") != entry or seed is not None or summary.get("label") != entry:
        return [
            f"{where}: the reference entry {entry!r} must be an evaluation of the policy {entry!r} under its own "
            f"label, without a seed; it is {summary.get('policy')!r} labelled {summary.get('label')!r}"
        ]
    return []


def duplicate_problems(runs: list[tuple[str, str, str, dict[str, dict], str | None]]) -> list[str]:
    """Duplicates among (path, suite, entry, episodes, policy_sha256) runs (module docstring)."""
    out = []
    rows_seen: dict[tuple, tuple[str, str]] = {}
    hash_seen: dict[tuple[str, str], str] = {}
    for path, suite, entry, episodes, policy_hash in runs:
        key = (suite, tuple((sid, tuple(sorted(ep.items()))) for sid, ep in sorted(episodes.items())))
        if key in rows_seen:
            other, other_entry = rows_seen[key]
            if not (entry in POLICY_NAMES and other_entry in POLICY_NAMES):
                out.append(f"{path}: its per-episode rows are identical to {other}'s (a copied result)")
        else:
            rows_seen[key] = (path, entry)
        if policy_hash and entry not in POLICY_NAMES:
            if (suite, policy_hash) in hash_seen:
                out.append(
                    f"{path}: its model folder has the same weights hash (policy_sha256 {policy_hash[:12]}) as "
                    f"{hash_seen[(suite, policy_hash)]}'s: one model counted twice"
                )
            else:
                hash_seen[(suite, policy_hash)] = path
    return out

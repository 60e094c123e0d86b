"""Print the README's headline table (test, ood and robust rows of a v1 leaderboard.csv) as markdown.

python tools/leaderboard_table.py [results/v1/leaderboard.csv]
"""

import sys

import pandas as pd


def _cell(x: float, fmt: str) -> str:
    return "-" if pd.isna(x) else format(x, fmt)


def _difference(r) -> str:
    if pd.isna(r.iqm_diff_vs_dpf_tuned):
        return "-"
    return f"{r.iqm_diff_vs_dpf_tuned:+.2f} [{r.diff_tuned_ci_low:+.2f}, {r.diff_tuned_ci_high:+.2f}]"


def main(path: str = "results/v1/leaderboard.csv") -> None:
    table = pd.read_csv(path)
    table = table[table["suite"].str.endswith(("_test", "_ood", "_robust"))]
    print(
        "| suite | entry | seeds | IQM score [95% CI] | P(>DPF) | P(>tuned DPF) | IQM - tuned DPF [paired 95% CI] "
        "| failed | median RMS sway (deg) | median tracking (m) | sign changes / s |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in table.itertuples():
        flag = getattr(r, "privileged", False)
        privileged = not pd.isna(flag) and bool(flag)
        seeds = f"{r.n_seeds}" + (" (privileged)" if privileged else "" if r.ranked else " (not ranked)")
        print(
            f"| {r.suite} | {r.entry} | {seeds} | {r.iqm_score:.2f} [{r.ci_low:.2f}, {r.ci_high:.2f}] | "
            f"{r.poi_vs_dpf:.2f} | {_cell(r.poi_vs_dpf_tuned, '.2f')} | {_difference(r)} | {r.n_failed}/{r.n_episodes} | "
            f"{r.median_rms_sway_deg:.2f} | {_cell(r.median_tracking_rms_m, '.3f')} | "
            f"{_cell(r.median_sign_changes_per_s, '.2f')} |"
        )


if __name__ == "__main__":
    main(*sys.argv[1:])

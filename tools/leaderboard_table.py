"""Print the README's headline table (test and ood rows of results/leaderboard.csv) as markdown.

python tools/leaderboard_table.py [results/leaderboard.csv]
"""

import sys

import pandas as pd


def main(path: str = "results/leaderboard.csv") -> None:
    table = pd.read_csv(path)
    table = table[table["suite"].str.endswith(("_test", "_ood"))]
    print("| suite | entry | seeds | IQM score [95% CI] | P(>DPF) | median RMS sway (deg) | workability |")
    print("|---|---|---|---|---|---|---|")
    for r in table.itertuples():
        print(
            f"| {r.suite} | {r.entry} | {r.n_seeds} | {r.iqm_score:.2f} [{r.ci_low:.2f}, {r.ci_high:.2f}] | "
            f"{r.poi_vs_dpf:.2f} | {r.median_rms_sway_deg:.2f} | {r.mean_workability:.2f} |"
        )


if __name__ == "__main__":
    main(*sys.argv[1:])

"""The README's published table is the committed leaderboard's, as ``tools/leaderboard_table.py`` prints it.

The table is pasted by hand after each ``crane-rl leaderboard``; a pasted table left behind by a later
rebuild would publish numbers that no command in the repository prints any more.
"""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _table(text: str) -> list[str]:
    lines = text.splitlines()
    start = next((i for i, line in enumerate(lines) if line.startswith("| suite | entry | seeds | IQM score")), None)
    assert start is not None, "no published table (its header '| suite | entry | seeds | IQM score ...')"
    end = start
    while end < len(lines) and lines[end].startswith("|"):
        end += 1
    return lines[start:end]


def test_the_readme_table_is_the_committed_leaderboards(load_tool, capsys):
    load_tool("leaderboard_table").main(str(ROOT / "results" / "v1" / "leaderboard.csv"))
    printed = _table(capsys.readouterr().out)
    published = _table((ROOT / "README.md").read_text())
    assert len(printed) > 2, "tools/leaderboard_table.py printed no rows"
    stale = sorted(set(published) ^ set(printed))
    assert published == printed, f"README.md's table differs from results/v1/leaderboard.csv: {stale[:6]}"

"""leaderboard.html: every entry of leaderboard.md on one offline page; rendered in headless Chromium (slow)."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

from crane_rl.evaluation.evaluate import evaluate
from crane_rl.evaluation.leaderboard import build_leaderboard

SUITE = "tower_v1_quick"
CHROMIUM = Path("/usr/bin/chromium")


@pytest.fixture(scope="module")
def board(tmp_path_factory):
    """zero, dpf and a one-seed "learned" entry (the unfiltered law under another label), on tower_v1_quick."""
    root = tmp_path_factory.mktemp("board")
    for policy in ("zero", "dpf"):
        evaluate(policy, SUITE, out_dir=root / "eval", progress=False)
    evaluate("dpf-unfiltered", SUITE, out_dir=root / "eval", label="mine", seed_label=0, progress=False)
    build_leaderboard(root / "eval", root / "board", n_boot=50)
    return root


def _md_entries(markdown: str) -> set[tuple[str, str]]:
    """(suite, entry) of every row of leaderboard.md's score tables."""
    found, suite = set(), None
    for line in markdown.splitlines():
        if m := re.match(r"^## (\S+) \(", line):
            suite = m.group(1)
        elif suite and line.startswith("| ") and not line.startswith("| entry |"):
            found.add((suite, line.split("|")[1].strip().removesuffix(" (not ranked)")))
    return found


def test_html_holds_every_entry_and_no_url(board):
    page = (board / "board" / "leaderboard.html").read_text()
    entries = _md_entries((board / "board" / "leaderboard.md").read_text())
    assert {e for _, e in entries} >= {"zero", "dpf", "mine"}
    for suite, entry in entries:
        section = page.split(f'<section id="suite-{suite}">')[1].split("</section>")[0]
        assert f'data-entry="{entry}"' in section, (suite, entry)
    assert not re.search(r"https?://", page), "the page must work offline"
    assert page.count("data:image/png;base64,") == 2
    for href in re.findall(r'href="([^"]+)"', page):  # per-episode CSVs, relative to the page
        assert (board / "board" / href).is_file(), href
    assert "(not ranked)" in page  # one seed


@pytest.mark.slow
@pytest.mark.skipif(not CHROMIUM.exists(), reason="needs /usr/bin/chromium (Debian: apt-get install chromium)")
def test_html_renders_in_headless_chromium(board):
    page = board / "board" / "leaderboard.html"
    dom = subprocess.run(
        [str(CHROMIUM), "--headless", "--no-sandbox", "--disable-gpu", "--dump-dom", page.as_uri()],
        capture_output=True,
        text=True,
        timeout=120,
    ).stdout
    assert 'data-sortable="yes"' in dom  # the inline script ran
    text = re.sub(r"<[^>]+>", " ", dom.split("<tbody>")[1].split("</tbody>")[0])
    for word in ("zero", "dpf", "mine (not ranked)", "1.000", "0.000"):
        assert word in text, word

"""The README's submission steps, run as written in a fresh clone, change no committed file.

Why: a newcomer follows them literally from the root of a clone, so a step that writes into a
published folder (results/) would silently overwrite a committed row. The test runs the README's
"Submitting an agent" block with bash in a ``git clone`` of this checkout, with one change, a tiny
training budget, and requires that ``git status`` shows only new files under the README's own
folders, and that the leaderboard it builds ranks the new entry beside the references.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: where the README says the steps write (runs/ is also ignored by .gitignore)
OWN_FOLDERS = ("runs/", "my_models/", "my_eval/", "my_board/")
#: the only edit to the README's commands: training for one PPO rollout instead of the YAML's budget
TINY_BUDGET = " --timesteps 1024 --eval-episodes 0 --no-progress"


def _git(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True, timeout=120)


def _submission_block() -> str:
    readme = (ROOT / "README.md").read_text()
    section = re.search(r"^### Submitting an agent\n(.*?)(?=^##|\Z)", readme, flags=re.S | re.M)
    assert section, "README.md has no '### Submitting an agent' section"
    block = re.search(r"```bash\n(.*?)```", section.group(1), flags=re.S)
    assert block, "the submission section has no ```bash block"
    return block.group(1)


def test_submission_block_is_what_the_test_runs():
    """The block trains once, so the budget edit lands on exactly one line."""
    lines = [line for line in _submission_block().splitlines() if line.startswith("crane-rl train ")]
    assert len(lines) == 1, lines


@pytest.mark.slow
def test_readme_submission_steps_change_no_committed_file(tmp_path):
    if shutil.which("git") is None or _git("rev-parse", "--show-toplevel", cwd=ROOT).returncode != 0:
        pytest.skip("not in a git checkout")
    before = _git("status", "--porcelain", cwd=ROOT).stdout
    clone = tmp_path / "clone"
    cloned = _git("clone", "--quiet", str(ROOT), str(clone), cwd=tmp_path)
    assert cloned.returncode == 0, cloned.stderr
    script = "\n".join(
        line + TINY_BUDGET if line.startswith("crane-rl train ") else line for line in _submission_block().splitlines()
    )
    bin_dir = str(Path(sys.executable).parent)  # the crane-rl of the environment under test
    env = {**os.environ, "PATH": bin_dir + os.pathsep + os.environ.get("PATH", "")}
    run = subprocess.run(
        ["bash", "-euo", "pipefail", "-c", script], cwd=clone, env=env, capture_output=True, text=True, timeout=1800
    )
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]

    status = _git("status", "--porcelain", "--untracked-files=normal", cwd=clone).stdout.splitlines()
    changed = [line for line in status if not line.startswith("?? ")]
    assert not changed, f"the submission steps changed committed files: {changed}"
    strays = [line[3:] for line in status if not line[3:].startswith(OWN_FOLDERS)]
    assert not strays, f"the submission steps wrote outside {OWN_FOLDERS}: {strays}"
    board = (clone / "my_board" / "leaderboard.md").read_text()
    assert "ppo" in board and "dpf-tuned" in board
    assert _git("status", "--porcelain", cwd=ROOT).stdout == before  # the checkout itself is untouched

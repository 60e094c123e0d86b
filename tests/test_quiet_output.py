"""No command prints PyBullet's start-up lines; PyBullet's errors still surface."""

from __future__ import annotations

import importlib.util
import subprocess
import sys

import pytest

CHATTER = ("pybullet build time", "argv[0]=")


@pytest.mark.parametrize(
    "argv",
    [
        ["evaluate", "zero", "--suite", "tower_quick", "--episodes", "1", "--workers", "2", "--no-progress"],
        ["evaluate", "dpf", "--suite", "tower_quick", "--episodes", "1", "--workers", "1", "--no-progress"],
        pytest.param(
            ["dataset", "dpf", "--suite", "tower_v1_quick", "--episodes", "1", "--no-progress"],
            marks=pytest.mark.skipif(importlib.util.find_spec("minari") is None, reason="the data extra"),
        ),
    ],
    ids=["worker-processes", "in-process", "dataset"],
)
def test_cli_prints_no_pybullet_start_up_lines(argv, tmp_path):
    out = subprocess.run(
        [sys.executable, "-m", "crane_rl.cli", *argv, "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,  # outside the checkout, which would shadow the installed package on sys.path
    )
    assert out.returncode == 0, out.stderr
    for line in CHATTER:
        assert line not in out.stdout + out.stderr, (line, out.stdout, out.stderr)


def test_import_and_connect_are_quiet_but_errors_still_raise(tmp_path):
    code = (
        "import crane_rl.physics.bullet as b\n"
        "c = b.connect(False)\n"
        "c.disconnect()\n"
        "try:\n"
        "    c.stepSimulation()\n"
        "except b.pybullet.error as exc:\n"
        "    print('raised:', exc)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert not any(line in out.stdout + out.stderr for line in CHATTER), out.stdout + out.stderr
    assert "raised:" in out.stdout

"""crane-rl render: an animation of the pinned episode, refused cleanly where it cannot be written."""

from __future__ import annotations

import pytest
from PIL import Image

from crane_rl.cli import main
from crane_rl.reports import render


def test_render_writes_an_animated_gif(tmp_path):
    out = tmp_path / "x.gif"
    assert main(["render", "dpf", "--suite", "tower_quick", "--scenario", "0", "--out", str(out)]) == 0
    with Image.open(out) as gif:
        assert gif.n_frames >= 20
        assert gif.size[0] <= 800  # small: one low-resolution panel


def test_render_refusals(tmp_path, monkeypatch):
    with pytest.raises(ValueError, match=r"\.gif or \.mp4"):
        render.render_comparison(["dpf"], "tower_quick", 0, tmp_path / "x.avi")
    with pytest.raises(ValueError, match=r"--scenario must be in \[0, 2\]"):
        render.rollout("dpf", "tower_quick", 3, stride=10)
    monkeypatch.setattr("matplotlib.animation.writers.is_available", lambda name: False)
    with pytest.raises(ValueError, match="needs ffmpeg"):
        render.render_comparison(["dpf"], "tower_quick", 0, tmp_path / "x.mp4")
    assert not any(tmp_path.iterdir())


def test_compare_shares_the_scenario():
    """Side by side means the same pinned episode: the same start, and DPF damps what zero leaves swinging."""
    zero, dpf = (render.rollout(p, "tower_quick", 0, stride=50) for p in ("zero", "dpf"))
    assert zero.sway_in_deg[0] == dpf.sway_in_deg[0] and zero.t == dpf.t
    assert len(zero.frames) == len(zero.frame_t) == 9  # 400 steps: frames at 0, 50, ..., 400
    assert max(map(abs, dpf.sway_in_deg[-100:])) < max(map(abs, zero.sway_in_deg[-100:]))


class _NeedsItsState:
    """Refuses a step whose state was not handed back (held decisions, a filter, the LQG keep one)."""

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        if state is None and not bool(episode_start[0]):
            raise AssertionError("the state of the previous step was not passed back")
        return [0.0, 0.0], (0 if state is None else state + 1)


def stateful_policy(env):
    return _NeedsItsState()


def test_render_threads_a_stateful_policy_s_state():
    rollout = render.rollout(f"{__name__}:stateful_policy", "tower_quick", 0, stride=100)
    assert len(rollout.t) > 300  # the whole episode ran

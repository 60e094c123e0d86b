"""``crane-rl render``: watch policies handle one suite scenario, side by side, with their sway traced below.

Usage::

    crane-rl render POLICY --suite NAME --scenario I [--compare zero,dpf] --out FILE.gif|.mp4
                    [--stride N] [--fps F] [--allow-pickle]

A table of RMS sway says *how much* a controller damps; an animation shows *how*: whether it
chases the swing, chatters, or drags the load off the operator's target. Every policy runs the
same pinned episode as ``crane-rl evaluate`` runs it (``reset(seed=<scenario seed>,
options={"scenario": ...})``, deterministic actions), one panel each, from the env's headless
TinyRenderer frames (``render_mode="rgb_array"``); under the pictures the in-plane (solid) and
out-of-plane (dashed) sway angles of every policy are traced with a cursor at the frame's time.
Every ``--stride``-th control step becomes a frame (default: about :data:`TARGET_FRAMES` frames
per episode), played at ``--fps``. A GIF is written with Pillow (a matplotlib dependency); an MP4
needs ffmpeg on the PATH and is refused with a clear message otherwise. A policy that ends its
episode early (sway limit) holds its last picture.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
from pathlib import Path

import gymnasium as gym
import numpy as np

from crane_rl.baselines import make_policy
from crane_rl.baselines.factory import policy_env_kwargs
from crane_rl.tasks.suites import load_suite
from crane_rl.util.checks import int_at_least
from crane_rl.util.commands import add_command

__all__ = ["TARGET_FRAMES", "Rollout", "add_render_parser", "render_comparison", "rollout"]

#: frames per animation when no stride is given: smooth enough to follow a swing, small as a GIF
TARGET_FRAMES = 100


@dataclass
class Rollout:
    """One policy's pinned episode: the sway at every control step and the pictures at the stride."""

    policy: str
    t: list[float] = field(default_factory=list)
    sway_in_deg: list[float] = field(default_factory=list)
    sway_out_deg: list[float] = field(default_factory=list)
    frames: list[np.ndarray] = field(default_factory=list)
    frame_t: list[float] = field(default_factory=list)

    def keep(self, info: dict, frame: np.ndarray | None) -> None:
        """Record a step's ``info`` (and its picture, where one was taken)."""
        self.t.append(float(info["t"]))
        self.sway_in_deg.append(float(info["sway_in_deg"]))
        self.sway_out_deg.append(float(info["sway_out_deg"]))
        if frame is not None:
            self.frames.append(frame)
            self.frame_t.append(self.t[-1])


def rollout(policy: str, suite: str, scenario: int, stride: int | None, allow_pickle: bool = False) -> Rollout:
    """Run ``policy`` on scenario ``scenario`` of ``suite``, keeping every ``stride``-th frame.

    :param stride: control steps per frame; ``None`` picks about :data:`TARGET_FRAMES` frames
    """
    s = load_suite(suite)
    if s.kind != "frozen":
        raise ValueError(f"suite {s.name!r} is a training sampler; render a scenario of a frozen suite")
    if not 0 <= scenario < len(s):
        raise ValueError(f"--scenario must be in [0, {len(s) - 1}] for suite {s.name!r}, got {scenario}")
    env = gym.make(s.env_id, render_mode="rgb_array", **policy_env_kwargs(policy))  # a model's action mode
    try:
        pol = make_policy(policy, env, allow_pickle=allow_pickle)
        spec = dict(s.scenarios[scenario])
        obs, info = env.reset(seed=int(s.seeds[scenario]), options={"scenario": spec})
        steps = round(float(spec["duration_s"]) / env.unwrapped.control_dt)
        stride = stride or max(1, steps // TARGET_FRAMES)
        out = Rollout(policy)
        out.keep(info, env.render())
        state = None  # a stateful policy's (a filter, held decisions), as the evaluation threads it
        for k in range(1, steps + 1):
            action, state = pol.predict(obs, state=state, episode_start=np.array([k == 1]), deterministic=True)
            obs, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
            out.keep(info, env.render() if done or k % stride == 0 else None)
            if done:
                break
        return out
    finally:
        env.close()


def _writer(out: Path, fps: float):
    from matplotlib import animation

    suffix = out.suffix.lower()
    if suffix == ".gif":
        return animation.PillowWriter(fps=fps)
    if suffix == ".mp4":
        if not animation.writers.is_available("ffmpeg"):
            raise ValueError("writing an .mp4 needs ffmpeg on the PATH (e.g. apt-get install ffmpeg); or write a .gif")
        return animation.FFMpegWriter(fps=fps)
    raise ValueError(f"--out must end in .gif or .mp4, got {out.name!r}")


def render_comparison(
    policies: list[str],
    suite: str,
    scenario: int,
    out: str | Path,
    *,
    stride: int | None = None,
    fps: float = 10.0,
    allow_pickle: bool = False,
) -> tuple[Path, int]:
    """Animate ``policies`` on one scenario side by side (module docstring); returns (file, frame count)."""
    out = Path(out)
    writer = _writer(out, fps)  # refuse a bad suffix or a missing encoder before simulating
    runs = [rollout(p, suite, scenario, stride, allow_pickle) for p in policies]

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n_frames = max(len(r.frames) for r in runs)
    fig = plt.figure(figsize=(3.2 * len(runs), 3.9), dpi=80)
    grid = fig.add_gridspec(2, len(runs), height_ratios=[2.4, 1.0])
    images = []
    for j, r in enumerate(runs):
        ax = fig.add_subplot(grid[0, j])
        images.append(ax.imshow(r.frames[0]))
        ax.set_title(r.policy, fontsize=10)
        ax.axis("off")
    trace = fig.add_subplot(grid[1, :])
    for j, r in enumerate(runs):
        trace.plot(r.t, r.sway_in_deg, color=f"C{j}", lw=1, label=f"{r.policy} in-plane")
        trace.plot(r.t, r.sway_out_deg, color=f"C{j}", lw=1, ls="--", label=f"{r.policy} out-of-plane")
    cursor = trace.axvline(0.0, color="k", lw=0.8)
    trace.set_xlabel("t (s)", fontsize=8)
    trace.set_ylabel("sway (deg)", fontsize=8)
    trace.tick_params(labelsize=7)
    trace.legend(fontsize=6, ncol=len(runs), loc="upper right")
    fig.suptitle(f"{suite} scenario {scenario}", fontsize=9)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    longest = max(runs, key=lambda r: len(r.frames))
    with writer.saving(fig, str(out), dpi=80):
        for k in range(n_frames):
            for image, r in zip(images, runs):
                image.set_data(r.frames[min(k, len(r.frames) - 1)])
            cursor.set_xdata([longest.frame_t[k]] * 2)
            writer.grab_frame()
    plt.close(fig)
    return out, n_frames


def _run_cli(args: argparse.Namespace) -> int:
    policies = list(dict.fromkeys([args.policy, *[p for p in (args.compare or "").split(",") if p]]))
    out, n = render_comparison(
        policies, args.suite, args.scenario, args.out, stride=args.stride, fps=args.fps, allow_pickle=args.allow_pickle
    )
    print(f"wrote {out} ({n} frames, {out.stat().st_size / 1e6:.2f} MB): {', '.join(policies)} on {args.suite}")
    return 0


def add_render_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``crane-rl render`` (``set_defaults(func=...)``; the func returns an exit code)."""
    p = add_command(subparsers, "render", help="animate policies on one suite scenario (GIF / MP4)", doc=__doc__)
    p.add_argument("policy", help="zero, dpf, dpf-tuned, a weights-only model folder, ... (as for evaluate)")
    p.add_argument("--suite", required=True, help="a frozen suite, e.g. tower_v1_quick, ship_v1_test")
    p.add_argument("--scenario", type=int_at_least(0), default=0, help="index of the scenario in the suite")
    p.add_argument("--compare", help="more policies side by side, comma-separated, e.g. zero,dpf")
    p.add_argument("--out", required=True, help="FILE.gif (Pillow) or FILE.mp4 (needs ffmpeg)")
    p.add_argument("--stride", type=int_at_least(1), help=f"control steps per frame (default: ~{TARGET_FRAMES} frames)")
    p.add_argument("--fps", type=float, default=10.0, help="playback frames per second")
    p.add_argument("--allow-pickle", action="store_true", help="allow a pickled SB3 model (your own runs only)")
    p.set_defaults(func=_run_cli)
    return p

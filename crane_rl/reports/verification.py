"""Physics verification of the PyBullet scenes against the analytic pendulum and first principles.

``write_verification(outdir)`` regenerates ``results/verification/``: the thesis's section 2.2
experiment (Fig. 2.2 style), the chapter 4 uncontrolled worst case (Fig. 4.2 style) with
PyBullet beside the analytic model, and a report with energy drift, small-angle period,
agreement horizon and physics-step convergence. The same functions back the tests.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from crane_rl.physics.analytic_pendulum import SuspensionPath, boom_tip_path, simulate_pendulum
from crane_rl.physics.constants import GRAVITY
from crane_rl.physics.crane_config import ShipCraneConfig, TowerCraneConfig
from crane_rl.physics.kinematics import heading_radial, payload_offset_from_angles, sway_angles
from crane_rl.physics.scenes.ship_crane import ShipCraneScene
from crane_rl.physics.scenes.tower_crane import TowerCraneScene
from crane_rl.physics.sea.records import MotionRecord, worst_case_motion
from crane_rl.util.atomic import write_files
from crane_rl.util.json_safe import json_text
from crane_rl.util.provenance import provenance

#: Thesis chapter 4: boom over the side at 45 deg luff.
WORST_CASE_LUFF = np.radians(45.0)
#: Ramp-in of prescribed motion (one pendulum period) so the platform starts smoothly (no kick at t = 0).
RAMP_S = 10.0


@dataclass
class Trajectory:
    """Inertial sway angles (rad) of one run, sampled at the control rate."""

    t: np.ndarray
    sway_in: np.ndarray
    sway_out: np.ndarray


def run_ship_scene(
    config: ShipCraneConfig,
    motion: MotionRecord,
    duration_s: float,
    *,
    luff: float = WORST_CASE_LUFF,
    slew: float = 0.0,
    sway0: tuple[float, float] = (0.0, 0.0),
) -> Trajectory:
    """Uncontrolled ship crane (drives held) driven by ``motion`` for ``duration_s`` seconds."""
    scene = ShipCraneScene(config)
    try:
        scene.reset(motion, luff, slew, sway_in=sway0[0], sway_out=sway0[1])
        n = int(round(duration_s / scene.control_dt))
        out = np.empty((n, 3))
        hold = np.zeros(2)
        for i in range(n):
            s = scene.step(hold)
            out[i] = (s.t, s.sway_in, s.sway_out)
    finally:
        scene.close()
    return Trajectory(out[:, 0], out[:, 1], out[:, 2])


def analytic_ship(
    config: ShipCraneConfig,
    motion: MotionRecord,
    t: np.ndarray,
    luff: float = WORST_CASE_LUFF,
    slew: float = 0.0,
    sway0: tuple[float, float] = (0.0, 0.0),
    form: str = "angles",
) -> Trajectory:
    """The same run through the analytic model (eqs. 2.1-2.3) with the boom-tip path of eq. (3.19)."""
    path = boom_tip_path(motion, luff, slew, np.array(config.boom_base), config.boom_length)
    grid = np.concatenate([[motion.t0], t])
    sol = simulate_pendulum(
        path,
        config.cable_length,
        config.damping,
        grid,
        sway0=sway0,
        radial=(np.cos(slew), np.sin(slew), 0.0),
        gravity=config.gravity,
        form=form,
    )
    return Trajectory(sol.t[1:], sol.sway_in[1:], sol.sway_out[1:])


def section_2_2_motion(duration_s: float, length: float = 24.849, gravity: float = GRAVITY) -> MotionRecord:
    """Thesis section 2.2 base excitation (eqs. 2.11-2.13): 0.5 m, 0.25 m at w_n, 0.125 m at 2 w_n.

    Applied as ship sway/surge/heave (pure translation moves the boom tip by the same amount).
    """
    omega = np.sqrt(gravity / length)
    t = np.arange(0.0, duration_s + 1e-9, 0.02)
    channels = np.zeros((len(t), 6))
    channels[:, 0] = 0.5 * np.sin(omega * t)
    channels[:, 1] = 0.25 * np.sin(omega * t)
    channels[:, 2] = 0.125 * np.sin(2.0 * omega * t)
    return MotionRecord(t, channels).with_ramp(RAMP_S)


def section_2_2_config() -> ShipCraneConfig:
    """Thesis section 2.2 pendulum: L = 24.849 m (10 s period), damping factor 0.007."""
    return ShipCraneConfig(cable_length=24.849, damping=0.007)


def worst_case(
    config: ShipCraneConfig | None = None, duration_s: float = 320.0
) -> tuple[ShipCraneConfig, MotionRecord]:
    """Thesis chapter 4 worst case: roll 2 deg, pitch 1 deg at w_n, heave 0.305 m at 2 w_n."""
    config = config or ShipCraneConfig()
    omega = np.sqrt(config.gravity / config.cable_length)
    return config, worst_case_motion(omega, duration_s=duration_s, ramp_s=RAMP_S)


def free_swing_energy_drift(duration_s: float = 100.0, amplitude_deg: float = 10.0) -> float:
    """Relative change of the payload's mechanical energy over a free swing with damping off.

    Normalised by the swing energy m g L (1 - cos(amplitude)), the part that can drift.
    """
    config = ShipCraneConfig(damping=0.0)
    scene = ShipCraneScene(config)
    try:
        still = MotionRecord(np.linspace(0.0, duration_s + 1.0, 8), np.zeros((8, 6)))
        a = np.radians(amplitude_deg)
        scene.reset(still, WORST_CASE_LUFF, 0.0, sway_in=a, sway_out=0.5 * a)
        e0 = scene.payload_energy()
        for _ in range(int(round(duration_s / scene.control_dt))):
            scene.step(np.zeros(2))
        drift = scene.payload_energy() - e0
    finally:
        scene.close()
    swing = config.payload_mass * config.gravity * config.cable_length * (1.0 - np.cos(a) * np.cos(0.5 * a))
    return float(drift / swing)


def measured_period(trajectory: Trajectory) -> float:
    """Mean period between upward zero crossings of the in-plane angle (linear interpolation)."""
    mu, t = trajectory.sway_in, trajectory.t
    idx = np.where((mu[:-1] < 0.0) & (mu[1:] >= 0.0))[0]
    crossings = t[idx] - mu[idx] * (t[idx + 1] - t[idx]) / (mu[idx + 1] - mu[idx])
    return float(np.mean(np.diff(crossings)))


def small_angle_periods(amplitude_deg: float = 0.5, duration_s: float = 60.0) -> dict[str, tuple[float, float]]:
    """(measured, 2 pi sqrt(L/g)) for a small free swing in both scenes, damping off."""
    a = np.radians(amplitude_deg)
    ship_cfg = ShipCraneConfig(damping=0.0)
    still = MotionRecord(np.linspace(0.0, duration_s + 1.0, 8), np.zeros((8, 6)))
    ship = run_ship_scene(ship_cfg, still, duration_s, sway0=(a, 0.0))
    tower_cfg = TowerCraneConfig(damping=0.0)
    scene = TowerCraneScene(tower_cfg)
    try:
        scene.reset(sway_in=a)
        rows = [(s.t, s.sway_in, s.sway_out) for s in (scene.step(np.zeros(2)) for _ in range(int(duration_s * 60)))]
    finally:
        scene.close()
    tower = Trajectory(*np.array(rows).T)
    return {
        "ship": (measured_period(ship), ship_cfg.natural_period),
        "tower": (measured_period(tower), tower_cfg.natural_period),
    }


def tower_drive_commands(t: float) -> np.ndarray:
    """Jib and trolley rate commands of the moving-drive check: a 30 deg/s slew swing and a trolley
    run of +-0.3 m, inside every limit and end stop (so the drive motion is exactly piecewise
    quadratic, as ``tower_drive_path`` assumes)."""
    return np.array([np.radians(30.0) * np.sin(0.8 * t), 0.15 * np.cos(0.5 * t)])


def tower_drive_path(positions: np.ndarray, rates: np.ndarray, dt: float, height: float) -> SuspensionPath:
    """Exact trolley path of rate-limited drives sampled at control steps (positions, rates (n, 2)).

    Within a control step each drive's rate ramps linearly (``RateLimitedDrives``), so its angle or
    radius is quadratic; the trolley position, velocity and acceleration follow from eqs.
    (3.26)-(3.27): ``a = (r'' - r theta'^2) e_r + (r theta'' + 2 r' theta') e_t``.
    """

    def path(t: float):
        j = min(int(t // dt), len(positions) - 2)
        f = t - j * dt
        accel = (rates[j + 1] - rates[j]) / dt
        (angle, radius), (angle_rate, radius_rate) = (
            positions[j] + rates[j] * f + 0.5 * accel * f * f,
            rates[j] + accel * f,
        )
        angle_accel, radius_accel = accel
        e_r = np.array([np.cos(angle), np.sin(angle), 0.0])
        e_t = np.array([-e_r[1], e_r[0], 0.0])
        return (
            radius * e_r + np.array([0.0, 0.0, height]),
            radius_rate * e_r + radius * angle_rate * e_t,
            (radius_accel - radius * angle_rate**2) * e_r + (radius * angle_accel + 2 * radius_rate * angle_rate) * e_t,
        )

    return path


def tower_moving_drives_error(physics_hz: float, duration_s: float = 30.0) -> float:
    """Largest sway difference (deg) of the tower scene under ``tower_drive_commands`` against the
    analytic pendulum (Cartesian form) hanging from the exact trolley path of the same drive run."""
    config = TowerCraneConfig(physics_hz=physics_hz)
    scene = TowerCraneScene(config)
    sway0 = (np.radians(8.0), np.radians(3.0))
    jib0 = 0.2
    try:
        scene.reset(jib_angle=jib0, trolley=0.6, sway_in=sway0[0], sway_out=sway0[1])
        n = int(round(duration_s / scene.control_dt))
        positions, rates, sway = [scene.drives.position.copy()], [scene.drives.rate.copy()], [(0.0, 0.0)]
        sway[0] = (scene.state.sway_in, scene.state.sway_out)
        for _ in range(n):
            s = scene.step(tower_drive_commands(scene.t))
            positions.append(scene.drives.position.copy())
            rates.append(scene.drives.rate.copy())
            sway.append((s.sway_in, s.sway_out))
        dt = scene.control_dt
    finally:
        scene.close()
    positions, rates, sway = np.array(positions), np.array(rates), np.array(sway)
    t = dt * np.arange(n + 1)
    e_r0 = heading_radial(jib0)
    ref = simulate_pendulum(
        tower_drive_path(positions, rates, dt, config.tower_height),
        config.cable_length,
        config.damping,
        t,
        sway0=sway0,
        radial=tuple(e_r0),
        form="cartesian",
    )
    # The reference resolves its angles along the initial jib heading; re-resolve along the moving jib.
    ref_sway = np.array(
        [
            sway_angles(payload_offset_from_angles(a, b, config.cable_length, e_r0), heading_radial(th))
            for a, b, th in zip(ref.sway_in, ref.sway_out, positions[:, 0])
        ]
    )
    return max_abs_deg(sway - ref_sway)


def step_convergence(duration_s: float = 200.0, rates: tuple[float, ...] = (240.0, 480.0, 960.0)) -> dict:
    """Worst-case peak sway (deg) over ``duration_s`` at successively doubled physics rates, the
    observed order of convergence and each rate's relative error against the Richardson
    extrapolation of the last two (Bullet's semi-implicit Euler is first order)."""
    cfg, motion = worst_case(duration_s=duration_s + 1.0)
    runs = [run_ship_scene(ShipCraneConfig(physics_hz=hz), motion, duration_s) for hz in rates]
    out: dict = {"physics_hz": list(rates)}
    for plane in ("in", "out"):
        peaks = np.array([max_abs_deg(getattr(r, f"sway_{plane}")) for r in runs])
        order = float(np.log2(abs(peaks[-3] - peaks[-2]) / abs(peaks[-2] - peaks[-1])))
        limit = peaks[-1] + (peaks[-1] - peaks[-2]) / (2.0**order - 1.0)
        out[plane] = {
            "peaks_deg": peaks.tolist(),
            "order": order,
            "extrapolated_deg": float(limit),
            "rel_error": (np.abs(peaks - limit) / abs(limit)).tolist(),
        }
    return out


def max_abs_deg(x: np.ndarray) -> float:
    return float(np.degrees(np.max(np.abs(x))))


def write_verification(
    outdir: Path = Path("results/verification"), worst_case_s: float = 300.0, section_2_2_s: float = 600.0
) -> dict:
    """Run every verification and write plots, ``summary.json`` and ``REPORT.md`` into ``outdir``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    summary: dict = {}

    # Section 2.2 (Fig. 2.2): the pendulum under x/y at w_n, z at 2 w_n.
    cfg22 = section_2_2_config()
    motion22 = section_2_2_motion(section_2_2_s + 1.0)
    pyb22 = run_ship_scene(cfg22, motion22, section_2_2_s)
    ana22 = analytic_ship(cfg22, motion22, pyb22.t)
    window = pyb22.t <= 60.0
    summary["section_2_2"] = {
        "duration_s": section_2_2_s,
        "peak_in_deg": max_abs_deg(pyb22.sway_in),
        "peak_out_deg": max_abs_deg(pyb22.sway_out),
        "analytic_peak_in_deg": max_abs_deg(ana22.sway_in),
        "analytic_peak_out_deg": max_abs_deg(ana22.sway_out),
        "max_error_first_60s_deg": max_abs_deg(
            np.concatenate([(pyb22.sway_in - ana22.sway_in)[window], (pyb22.sway_out - ana22.sway_out)[window]])
        ),
    }
    _plot_pair(
        plt,
        pyb22,
        ana22,
        outdir / "section_2_2.png",
        "Section 2.2: spherical pendulum, base excitation at w_n (x, y) and 2 w_n (z)",
    )

    # Chapter 4 worst case, uncontrolled (Fig. 4.2).
    cfg4, motion4 = worst_case(duration_s=worst_case_s + 1.0)
    pyb4 = run_ship_scene(cfg4, motion4, worst_case_s)
    ana4 = analytic_ship(cfg4, motion4, pyb4.t)
    error = np.degrees(np.maximum(np.abs(pyb4.sway_in - ana4.sway_in), np.abs(pyb4.sway_out - ana4.sway_out)))
    horizons = {f"{h}s": float(error[pyb4.t <= h].max()) for h in (30, 60, 100, 200, 300) if h <= worst_case_s}
    half = run_ship_scene(ShipCraneConfig(physics_hz=2 * cfg4.physics_hz), motion4, worst_case_s)
    convergence = {}
    for label, mask in (("first_200s", pyb4.t <= 200.0), ("full_run", pyb4.t <= worst_case_s)):
        for plane in ("in", "out"):
            a = max_abs_deg(getattr(pyb4, f"sway_{plane}")[mask])
            b = max_abs_deg(getattr(half, f"sway_{plane}")[mask])
            convergence[f"peak_{plane}_{label}_rel_change"] = abs(a - b) / b
        rms_a = np.sqrt(np.mean(pyb4.sway_in[mask] ** 2))
        rms_b = np.sqrt(np.mean(half.sway_in[mask] ** 2))
        convergence[f"rms_in_{label}_rel_change"] = float(abs(rms_a - rms_b) / rms_b)
    summary["worst_case"] = {
        "duration_s": worst_case_s,
        "peak_in_deg": max_abs_deg(pyb4.sway_in),
        "peak_out_deg": max_abs_deg(pyb4.sway_out),
        "analytic_peak_in_deg": max_abs_deg(ana4.sway_in),
        "analytic_peak_out_deg": max_abs_deg(ana4.sway_out),
        "thesis_peak_in_deg": 70.0,
        "thesis_peak_out_deg": 65.0,
        "max_error_up_to_deg": horizons,
        "step_halving": convergence,
    }
    _plot_pair(
        plt,
        pyb4,
        ana4,
        outdir / "worst_case_uncontrolled.png",
        "Chapter 4 worst case, uncontrolled (Fig. 4.2): roll 2 deg, pitch 1 deg at w_n, heave 0.305 m at 2 w_n",
    )

    summary["step_convergence_first_200s"] = step_convergence(min(200.0, worst_case_s))
    summary["tower_moving_drives_max_error_30s_deg"] = {
        f"{hz:.0f}Hz": tower_moving_drives_error(hz) for hz in (240.0, 480.0)
    }
    summary["energy_drift_100s_damping_off"] = free_swing_energy_drift()
    summary["small_angle_period_s"] = {
        k: {"measured": m, "theory": th, "rel_error": abs(m - th) / th} for k, (m, th) in small_angle_periods().items()
    }
    summary["provenance"] = provenance()
    write_files([(outdir / "summary.json", json_text(summary)), (outdir / "REPORT.md", _report(summary))])
    return summary


def _plot_pair(plt, pyb: Trajectory, ana: Trajectory, path: Path, title: str) -> None:
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    for ax, plane, label in ((axes[0], "in", "(a) in-plane"), (axes[1], "out", "(b) out-of-plane")):
        ax.plot(ana.t, np.degrees(getattr(ana, f"sway_{plane}")), color="0.6", lw=1.5, label="analytic (eqs. 2.1-2.3)")
        ax.plot(pyb.t, np.degrees(getattr(pyb, f"sway_{plane}")), color="C0", lw=0.8, label="PyBullet")
        ax.set_ylabel(f"{label} angle (deg)")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper left")
    axes[1].set_xlabel("time (s)")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _report(s: dict) -> str:
    w, s22 = s["worst_case"], s["section_2_2"]
    conv = w["step_halving"]
    sc = s["step_convergence_first_200s"]
    per = s["small_angle_period_s"]
    horizons = ", ".join(f"{k}: {v:.3g} deg" for k, v in w["max_error_up_to_deg"].items())
    return f"""# Physics verification

Regenerate with `crane-rl verify` (writes this folder). Numbers below are measured by that command.

## Chapter 4 worst case, uncontrolled (Fig. 4.2)

Boom over the side, 45 deg luff, cable 27.1 m, damping factor 0.002, roll 2 deg and pitch 1 deg at
w_n, heave 0.305 m at 2 w_n, {RAMP_S:.0f} s smooth ramp-in, {w["duration_s"]:.0f} s.

| quantity | thesis | ours (PyBullet) | ours (analytic) |
|---|---|---|---|
| peak in-plane sway (deg) | about {w["thesis_peak_in_deg"]:.0f} | {w["peak_in_deg"]:.1f} | {w["analytic_peak_in_deg"]:.1f} |
| peak out-of-plane sway (deg) | about {w["thesis_peak_out_deg"]:.0f} | {w["peak_out_deg"]:.1f} | {w["analytic_peak_out_deg"]:.1f} |

![worst case](worst_case_uncontrolled.png)

PyBullet against the analytic model (largest angle difference up to each time): {horizons}.
The forced response is chaotic at large amplitude: tiny differences grow by orders of magnitude
after about 100 s, so point-wise agreement is meaningful over the first ~100 s and the peak
statistics (not the trajectories) are what to compare afterwards.

Physics-step convergence (240 Hz against 480 Hz), relative change:
peak in-plane over the first 200 s {conv["peak_in_first_200s_rel_change"]:.2%}, out-of-plane
{conv["peak_out_first_200s_rel_change"]:.2%}; over the full run in-plane {conv["peak_in_full_run_rel_change"]:.2%},
out-of-plane {conv["peak_out_full_run_rel_change"]:.2%}; RMS in-plane over the full run
{conv["rms_in_full_run_rel_change"]:.2%}. The full-run peak is a statistic of a chaotic
trajectory, which is why it moves more than the first-200-s peak.

Order of convergence (peak sway over the first 200 s at {", ".join(f"{hz:.0f}" for hz in sc["physics_hz"])} Hz):
in-plane {", ".join(f"{p:.3f}" for p in sc["in"]["peaks_deg"])} deg, observed order {sc["in"]["order"]:.2f};
out-of-plane {", ".join(f"{p:.3f}" for p in sc["out"]["peaks_deg"])} deg, observed order {sc["out"]["order"]:.2f}.
Against the Richardson extrapolation the default 240 Hz is off by {sc["in"]["rel_error"][0]:.2%} in-plane and
{sc["out"]["rel_error"][0]:.2%} out-of-plane (Bullet's semi-implicit Euler is first order; pass
`physics_hz=480` to an env or scene to halve that).

## Section 2.2 (Fig. 2.2)

L = 24.849 m, damping factor 0.007, base amplitudes 0.5 m, 0.25 m at w_n and 0.125 m at 2 w_n,
{s22["duration_s"]:.0f} s. Peak in-plane {s22["peak_in_deg"]:.1f} deg (analytic {s22["analytic_peak_in_deg"]:.1f}),
out-of-plane {s22["peak_out_deg"]:.1f} deg (analytic {s22["analytic_peak_out_deg"]:.1f}); PyBullet
against analytic over the first 60 s: {s22["max_error_first_60s_deg"]:.2g} deg.

![section 2.2](section_2_2.png)

## Moving drives (tower crane)

Scale-model tower crane, jib slewing at up to 30 deg/s (sinusoidal, 0.8 rad/s) while the trolley
runs +-0.3 m, 8/3 deg initial sway, 30 s, against the analytic pendulum (Cartesian form) hanging
from the exact trolley path of the same drive run (`verification.tower_drive_path`): largest
sway difference {s["tower_moving_drives_max_error_30s_deg"]["240Hz"]:.3f} deg at 240 Hz physics,
{s["tower_moving_drives_max_error_30s_deg"]["480Hz"]:.3f} deg at 480 Hz (first-order convergence, Bullet's
semi-implicit Euler).

## Conservation and period

- Free swing (10 deg in-plane, 5 deg out-of-plane), damping off, 100 s: energy drift
  {s["energy_drift_100s_damping_off"]:.2e} of the swing energy.
- Small-angle period (0.5 deg): ship crane {per["ship"]["measured"]:.4f} s against
  2 pi sqrt(L/g) = {per["ship"]["theory"]:.4f} s ({per["ship"]["rel_error"]:.2e}); tower crane
  {per["tower"]["measured"]:.4f} s against {per["tower"]["theory"]:.4f} s ({per["tower"]["rel_error"]:.2e}).
"""

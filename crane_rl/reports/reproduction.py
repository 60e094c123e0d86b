"""Reproduction of the seed thesis's simulations and experiments (chapters 4 and 5) in PyBullet.

``run_reproduction(outdir, quick=False)`` simulates every experiment controlled (DPF) beside
uncontrolled (operator only), writes thesis-style figures (in-plane and out-of-plane angle vs
time, two panels, uncontrolled grey / controlled black), ``metrics.json`` and ``REPORT.md``
with a table "experiment | quantity | thesis value | ours". Every number in "ours" is measured
from the runs; the thesis column quotes the thesis's text.

Setup choices the thesis does not fix (all written into the report):

* Full-scale ship drives. The thesis assumes drives "strong enough to move the boom rapidly"
  (section 3.3) and gives no numbers. Holding the boom tip's inertial position against the
  worst-case 2-deg roll needs about 1.9 deg/s and 1.1 deg/s^2 of luff (computed in the report), and
  the operator's 90-deg-every-40-s sweep alone needs 7.1 deg/s and 1.1 deg/s^2 of slew. The
  reproduction uses luff 3 deg/s, slew 10 deg/s, 2 deg/s^2 on both (:func:`reproduction_ship_config`,
  explicit values so the results do not move with the scene's defaults); the worst case is also run
  with weaker example drives (luff 2 deg/s, slew 3 deg/s, 1 deg/s^2) to show what they do.
* Scale ship model (chapter 5): :func:`ship_scale_model_config`, the full-scale geometry divided
  by 24, 1 m cable (0.498 Hz), control at 60 Hz, the payload 20000/24^3 kg, damping 0.01 1/s
  (the same relative damping, 0.0032, as the full-scale 0.002 1/s), lab-servo drive limits
  (luff 20 deg/s, slew 60 deg/s, 60 deg/s^2): Froude scaling of the full-scale drives (rates x
  sqrt(24), accelerations x 24) would give luff 9.8 deg/s, just what the worst case needs, and the
  thesis's 8-s sweep needs 35 deg/s of slew.
* Uncontrolled = the drives track the operator's own angles (:class:`crane_rl.control.controller.OperatorOnly`);
  controlled = :class:`crane_rl.control.law.ShipCraneDPF` / :class:`crane_rl.control.law.TowerCraneDPF` with the
  gains of ``configs/dpf_gains.yaml``. The ship excitation starts abruptly at t = 0, as the seed's
  sines do (no ramp).
* Actuator effort. Drive torques are not modelled (the boom and slew inertias of the scene are
  placeholders), so power is replaced by two documented proxies over the drive rates q':
  ``E_rate = integral sum q'^2 dt`` (rad^2/s; a viscous-loss proxy) and
  ``E_inertial = integral sum |q'' q'| dt`` (rad^2/s^2; energy per unit drive inertia).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from crane_rl.control.controller import DPFController, OperatorOnly
from crane_rl.control.gains import load_dpf_settings
from crane_rl.control.law import DPFMeasurement, ShipCraneDPF, TowerCraneDPF
from crane_rl.control.stability import decay_rate, envelope_growth_rate
from crane_rl.envs.cranes import SHIP_CRANE, TOWER_CRANE
from crane_rl.physics.crane_config import INCH, ShipCraneConfig, TowerCraneConfig
from crane_rl.physics.scenes.ship_crane import ShipCraneScene
from crane_rl.physics.scenes.tower_crane import TowerCraneScene
from crane_rl.physics.sea.records import worst_case_motion
from crane_rl.tasks.operator_profiles import Hold, OperatorProfile, SinusoidalSweep, Trapezoid
from crane_rl.util.atomic import write_file
from crane_rl.util.json_safe import json_text
from crane_rl.util.provenance import provenance

__all__ = ["run_reproduction", "reproduction_ship_config", "ship_scale_model_config", "Run", "simulate", "EXPERIMENTS"]

DEG = math.pi / 180.0


# --------------------------------------------------------------------------------------------
# configurations
# --------------------------------------------------------------------------------------------
#: Weaker example drive limits, too weak for the thesis's worst case (see the report).
WEAK_SHIP_DRIVES = dict(luff_rate_max_deg=2.0, slew_rate_max_deg=3.0, luff_accel_max_deg=1.0, slew_accel_max_deg=1.0)


def reproduction_ship_config(**overrides) -> ShipCraneConfig:
    """Full-scale ship crane with drives strong enough for the thesis's chapter-4 runs."""
    values = dict(luff_rate_max_deg=3.0, slew_rate_max_deg=10.0, luff_accel_max_deg=2.0, slew_accel_max_deg=2.0)
    values.update(overrides)
    return ShipCraneConfig(**values)


def ship_scale_model_config(scale: float = 24.0, **overrides) -> ShipCraneConfig:
    """The thesis's 1:24 T-ACS crane model on the Carpal-wrist platform (section 5.1), see module doc."""
    base = ShipCraneConfig()
    scaled = dict(
        boom_base=tuple(float(v) / scale for v in base.boom_base),
        boom_length=base.boom_length / scale,
        cable_length=1.0,
        payload_mass=base.payload_mass / scale**3,
        payload_size=tuple(float(v) / scale for v in base.payload_size),
        damping=0.01,
        luff_rate_max_deg=20.0,
        slew_rate_max_deg=60.0,
        luff_accel_max_deg=60.0,
        slew_accel_max_deg=60.0,
        hoist_rate_max=base.hoist_rate_max / math.sqrt(scale),
        cable_length_min=0.2,
        cable_length_max=2.5,
        physics_hz=240.0,
        control_hz=60.0,
    )
    return ShipCraneConfig(**{**scaled, **overrides})


# --------------------------------------------------------------------------------------------
# one simulated run
# --------------------------------------------------------------------------------------------
@dataclass
class Run:
    """Time series of one simulated run (SI, radians); metrics in degrees."""

    label: str
    dt: float
    t: np.ndarray
    sway_in: np.ndarray
    sway_out: np.ndarray
    drive_position: np.ndarray
    drive_rate: np.ndarray
    drive_saturated: np.ndarray
    operator_position: np.ndarray
    operator_rate: np.ndarray
    payload_xy: np.ndarray
    suspension_xy: np.ndarray
    controller_on: np.ndarray
    diverged: bool = False
    wall_s: float = 0.0
    switch_time: float | None = None

    def _window(self, t0: float = -math.inf, t1: float = math.inf) -> np.ndarray:
        return (self.t >= t0 - 1e-9) & (self.t <= t1 + 1e-9)

    def peak_deg(self, which: str = "in", t0: float = -math.inf, t1: float = math.inf) -> float:
        x = self.sway_in if which == "in" else self.sway_out
        w = self._window(t0, t1)
        return float(np.degrees(np.max(np.abs(x[w])))) if w.any() else float("nan")

    def first_time_above(self, threshold_deg: float, which: str = "in") -> float | None:
        x = np.abs(self.sway_in if which == "in" else self.sway_out)
        i = np.nonzero(x > threshold_deg * DEG)[0]
        return float(self.t[i[0]]) if i.size else None

    def settle_time(self, threshold_deg: float, after: float = 0.0, which: str = "both") -> float | None:
        """First time >= ``after`` from which the sway stays below the threshold to the end (None: never)."""
        if which == "both":
            x = np.maximum(np.abs(self.sway_in), np.abs(self.sway_out))
        else:
            x = np.abs(self.sway_in if which == "in" else self.sway_out)
        above = np.nonzero((x >= threshold_deg * DEG) & (self.t >= after - 1e-9))[0]
        if above.size == 0:
            return float(after)
        last = above[-1]
        return None if last >= len(self.t) - 1 else float(self.t[last + 1])

    def saturation_fraction(self) -> np.ndarray:
        """Fraction of control steps in which each drive saturated (rate, acceleration or travel)."""
        return self.drive_saturated[1:].mean(axis=0) if len(self.t) > 1 else np.zeros(2)

    def peak_rate(self, t0: float = -math.inf) -> np.ndarray:
        w = self._window(t0)
        return np.max(np.abs(self.drive_rate[w]), axis=0)

    def energy_proxies(self) -> tuple[float, float]:
        """(E_rate = int sum q'^2 dt, E_inertial = int sum |q'' q'| dt) over the run."""
        r = self.drive_rate
        e_rate = float(np.sum(r[1:] ** 2) * self.dt)
        acc = np.diff(r, axis=0) / self.dt
        mid = 0.5 * (r[1:] + r[:-1])
        e_in = float(np.sum(np.abs(acc * mid)) * self.dt)
        return e_rate, e_in

    def max_control_offset(self) -> np.ndarray:
        """Largest |drive position - operator position| (the controller's own action)."""
        return np.max(np.abs(self.drive_position - self.operator_position), axis=0)


def simulate(
    scene,
    reset: Callable[[], object],
    operator: OperatorProfile,
    law,
    duration: float,
    controlled: bool | Callable[[object], bool] = True,
    label: str = "",
) -> Run:
    """Run ``scene`` for ``duration`` s. ``controlled``: True (DPF from the start), False (operator
    only) or a predicate on the state that switches DPF on (and keeps it on) once true."""
    wall0 = time.perf_counter()
    state = reset()
    ctl = DPFController(law)
    ctl.reset(state)
    open_loop = OperatorOnly.for_law(law)
    on = controlled is True
    switch = controlled if callable(controlled) else None
    n = int(round(duration / scene.control_dt))
    rec = {
        k: []
        for k in (
            "t",
            "sway_in",
            "sway_out",
            "drive_position",
            "drive_rate",
            "drive_saturated",
            "operator_position",
            "operator_rate",
            "payload_xy",
            "suspension_xy",
            "controller_on",
        )
    }
    switch_time = None

    def record(st, op, is_on):
        rec["t"].append(st.t)
        rec["sway_in"].append(st.sway_in)
        rec["sway_out"].append(st.sway_out)
        rec["drive_position"].append(st.drive_position.copy())
        rec["drive_rate"].append(st.drive_rate.copy())
        rec["drive_saturated"].append(st.drive_saturated.copy())
        rec["operator_position"].append(op.position)
        rec["operator_rate"].append(op.rate)
        rec["payload_xy"].append(st.payload_position[:2].copy())
        rec["suspension_xy"].append(st.suspension_point[:2].copy())
        rec["controller_on"].append(is_on)

    diverged = False
    for _ in range(n):
        op = operator(state.t)
        if not on and switch is not None and switch(state):
            on, switch_time = True, float(state.t)
        record(state, op, on)
        if on:
            u = ctl(state, op)
        else:
            ctl.observe(state)
            u = open_loop.command(DPFMeasurement.from_state(state, op))
        state = scene.step(u)
        if state.diverged:
            diverged = True
            break
    record(state, operator(state.t), on)
    arrays = {k: np.asarray(v) for k, v in rec.items()}
    return Run(
        label=label,
        dt=scene.control_dt,
        diverged=diverged,
        wall_s=time.perf_counter() - wall0,
        switch_time=switch_time,
        **arrays,
    )


# --------------------------------------------------------------------------------------------
# experiments
# --------------------------------------------------------------------------------------------
@dataclass
class Row:
    experiment: str
    quantity: str
    thesis: str
    ours: str


@dataclass
class Experiment:
    key: str
    title: str
    runs: dict[str, Run] = field(default_factory=dict)
    rows: list[Row] = field(default_factory=list)
    metrics: dict = field(default_factory=dict)
    figures: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


def _f(x, nd: int = 2) -> str:
    if x is None:
        return "never"
    if isinstance(x, (tuple, list, np.ndarray)):
        return " / ".join(_f(v, nd) for v in x)
    return f"{x:.{nd}f}"


def _ship_runs(
    cfg: ShipCraneConfig,
    gain_set: str,
    duration: float,
    operator: OperatorProfile,
    motion_kwargs: dict,
    sway_in0: float = 0.0,
    controlled_modes=(("uncontrolled", False), ("controlled", True)),
) -> dict[str, Run]:
    gains, tracking = load_dpf_settings(gain_set)
    gains = dataclasses.replace(gains, filter_half_width_s=0.0)  # the thesis's law: these runs have no sensor noise
    omega = math.sqrt(cfg.gravity / cfg.cable_length)
    motion = worst_case_motion(omega, duration_s=duration + 2.0, **motion_kwargs)
    luff0, slew0 = operator(0.0).position
    runs = {}
    for label, mode in controlled_modes:
        scene = ShipCraneScene(cfg)
        law = ShipCraneDPF(gains, cfg, tracking)
        try:
            runs[label] = simulate(
                scene,
                lambda scene=scene: scene.reset(motion, luff0, slew0, sway_in=sway_in0),
                operator,
                law,
                duration,
                mode,
                label,
            )
        finally:
            scene.close()
    return runs


def _kinematic_luff_need(cfg: ShipCraneConfig, luff: float, roll_amp: float, omega: float) -> tuple[float, float]:
    """Luff rate and acceleration amplitudes (rad/s, rad/s^2) that hold the boom tip's inertial
    radial position against a roll of ``roll_amp`` at ``omega`` (linearised eq. 3.20, boom over the side)."""
    lb, rz = cfg.boom_length, cfg.boom_base[2]
    gain = (rz + lb * math.sin(luff)) / (lb * math.sin(luff))  # d luff / d roll
    return gain * roll_amp * omega, gain * roll_amp * omega**2


def exp_ch4_worst_case(quick: bool) -> Experiment:
    e = Experiment("ch4_worst_case", "Ch. 4 worst case (Figs. 4.2, 4.3)")
    cfg = reproduction_ship_config()
    duration = 30.0 if quick else 320.0
    op = OperatorProfile.hold(45 * DEG, 0.0)
    e.runs = _ship_runs(cfg, SHIP_CRANE.dpf_gains, duration, op, {})
    default = _ship_runs(
        ShipCraneConfig(**WEAK_SHIP_DRIVES),
        SHIP_CRANE.dpf_gains,
        duration,
        op,
        {},
        controlled_modes=(("controlled, weak drives", True),),
    )
    e.runs.update(default)
    u, c, d = e.runs["uncontrolled"], e.runs["controlled"], e.runs["controlled, weak drives"]
    omega = math.sqrt(cfg.gravity / cfg.cable_length)
    need_rate, need_acc = _kinematic_luff_need(cfg, 45 * DEG, 2 * DEG, omega)
    ex = "Fig. 4.2 worst case"
    t_ss = 0.5 * duration
    e.rows += [
        Row(
            ex,
            f"uncontrolled peak in-plane / out-of-plane, {duration:.0f} s (deg)",
            "~70 / ~65",
            _f((u.peak_deg("in"), u.peak_deg("out")), 1),
        ),
        Row(
            ex,
            "controlled peak in-plane / out-of-plane (deg)",
            "< 1.5 / < 1",
            _f((c.peak_deg("in"), c.peak_deg("out"))),
        ),
        Row(
            ex,
            f"controlled peak after {t_ss:.0f} s, in / out (deg; the peak above is the start-up transient)",
            "-",
            _f((c.peak_deg("in", t_ss), c.peak_deg("out", t_ss))),
        ),
        Row(
            "Fig. 4.3 controller actions", "max luff / slew rate (deg/s)", "< 1 / < 0.5", _f(np.degrees(c.peak_rate()))
        ),
        Row(
            "Fig. 4.3 controller actions",
            "max luff / slew rate after 20 s (deg/s)",
            "< 1 / < 0.5",
            _f(np.degrees(c.peak_rate(20.0))),
        ),
        Row(
            "Fig. 4.3 controller actions",
            "kinematic need: luff rate / accel. to hold the tip against 2 deg roll (deg/s, deg/s^2; computed)",
            "-",
            _f((math.degrees(need_rate), math.degrees(need_acc))),
        ),
        Row(
            "Fig. 4.3 controller actions",
            "max luff / slew excursion from operator (deg)",
            "-",
            _f(np.degrees(c.max_control_offset())),
        ),
        Row(ex, "controlled: drive saturation, luff / slew (fraction of steps)", "-", _f(c.saturation_fraction(), 3)),
        Row(
            ex,
            "controlled with weak drives (luff 2, slew 3 deg/s, 1 deg/s^2): peak in / out (deg)",
            "-",
            _f((d.peak_deg("in"), d.peak_deg("out")), 2),
        ),
        Row(
            ex,
            f"  weak drives: peak after {t_ss:.0f} s in / out (deg); saturation luff / slew (fraction of steps)",
            "-",
            _f((d.peak_deg("in", t_ss), d.peak_deg("out", t_ss))) + "; " + _f(d.saturation_fraction(), 3),
        ),
        Row(ex, "controlled effort E_rate / E_inertial (proxies; uncontrolled: 0)", "-", _f(c.energy_proxies(), 4)),
    ]
    e.metrics = {
        "uncontrolled_peak_deg": [u.peak_deg("in"), u.peak_deg("out")],
        "controlled_peak_deg": [c.peak_deg("in"), c.peak_deg("out")],
        "controlled_peak_rate_deg_s": np.degrees(c.peak_rate()).tolist(),
        "controlled_peak_rate_after_20s_deg_s": np.degrees(c.peak_rate(20.0)).tolist(),
        "kinematic_luff_need_deg": [math.degrees(need_rate), math.degrees(need_acc)],
        "controlled_saturation": c.saturation_fraction().tolist(),
        "controlled_steady_peak_deg": [c.peak_deg("in", t_ss), c.peak_deg("out", t_ss)],
        "weak_drives_peak_deg": [d.peak_deg("in"), d.peak_deg("out")],
        "weak_drives_steady_peak_deg": [d.peak_deg("in", t_ss), d.peak_deg("out", t_ss)],
        "weak_drives_saturation": d.saturation_fraction().tolist(),
        "controlled_energy_proxies": list(c.energy_proxies()),
    }
    e.notes.append(
        f"Holding the boom tip's inertial position against the 2-deg roll at {omega:.4f} rad/s needs a luff-rate "
        f"amplitude of {math.degrees(need_rate):.2f} deg/s (d luff/d roll = (R_z + L_b sin 45)/(L_b sin 45) = "
        f"{(cfg.boom_base[2] + cfg.boom_length * math.sin(45 * DEG)) / (cfg.boom_length * math.sin(45 * DEG)):.3f}), "
        "so the thesis's '< 1 deg/s' cannot hold for this geometry if the tip tracks its inertial target; the "
        "pitch likewise needs about half of it in slew. A 1 deg/s^2 luff acceleration is below the "
        f"{math.degrees(need_acc):.2f} deg/s^2 needed, hence the saturation of the weak-drive run. The controlled "
        "peaks occur in the first minute: the seed's sines start abruptly, the boom must jump to full rate at "
        "t = 0, and the resulting kick decays at the DPF rate; the steady state is much smaller."
    )
    return e


def exp_ch4_slewing(quick: bool) -> Experiment:
    e = Experiment("ch4_slewing", "Ch. 4 worst case while slewing 90 deg and back every 40 s (Fig. 4.4)")
    cfg = reproduction_ship_config()
    duration = 30.0 if quick else 320.0
    op = OperatorProfile(Hold(45 * DEG), SinusoidalSweep(0.0, 90 * DEG, 40.0))
    e.runs = _ship_runs(cfg, SHIP_CRANE.dpf_gains, duration, op, {})
    u, c = e.runs["uncontrolled"], e.runs["controlled"]
    eu, ec = u.energy_proxies(), c.energy_proxies()
    ex = "Fig. 4.4 slewing 90 deg / 40 s"
    e.rows += [
        Row(
            ex,
            "uncontrolled peak in-plane / out-of-plane (deg)",
            "~85 / ~80",
            _f((u.peak_deg("in"), u.peak_deg("out")), 1),
        ),
        Row(
            ex, "controlled peak in-plane / out-of-plane (deg)", "< 8 / < 8", _f((c.peak_deg("in"), c.peak_deg("out")))
        ),
        Row(
            ex,
            "controlled max luff / slew rate (deg/s) [operator sweep alone: slew 7.07]",
            "-",
            _f(np.degrees(c.peak_rate())),
        ),
        Row(ex, "controlled drive saturation, luff / slew (fraction of steps)", "-", _f(c.saturation_fraction(), 3)),
        Row(
            ex,
            "actuator effort controlled / uncontrolled, E_rate proxy",
            "~1.2 (input power)",
            _f(ec[0] / eu[0] if eu[0] > 0 else float("nan"), 3),
        ),
        Row(
            ex,
            "actuator effort controlled / uncontrolled, E_inertial proxy",
            "~1.2 (input power)",
            _f(ec[1] / eu[1] if eu[1] > 0 else float("nan"), 3),
        ),
    ]
    e.metrics = {
        "uncontrolled_peak_deg": [u.peak_deg("in"), u.peak_deg("out")],
        "controlled_peak_deg": [c.peak_deg("in"), c.peak_deg("out")],
        "controlled_peak_rate_deg_s": np.degrees(c.peak_rate()).tolist(),
        "controlled_saturation": c.saturation_fraction().tolist(),
        "energy_uncontrolled": list(eu),
        "energy_controlled": list(ec),
    }
    return e


def exp_ch4_disturbance(quick: bool) -> Experiment:
    e = Experiment("ch4_disturbance", "Ch. 4 worst case with a 60 deg initial in-plane disturbance (Fig. 4.5)")
    cfg = reproduction_ship_config()
    duration = 40.0 if quick else 320.0
    op = OperatorProfile.hold(45 * DEG, 0.0)
    e.runs = _ship_runs(cfg, SHIP_CRANE.dpf_gains, duration, op, {}, sway_in0=60 * DEG)
    u, c = e.runs["uncontrolled"], e.runs["controlled"]
    ex = "Fig. 4.5 60 deg initial disturbance"
    t_tail = max(duration - 100.0, duration / 2)
    gains, _ = load_dpf_settings(SHIP_CRANE.dpf_gains)
    predicted = decay_rate(gains.k_in, gains.tau_in, math.sqrt(cfg.gravity / cfg.cable_length), cfg.damping)
    t_fit = min(100.0, duration)
    w = c.t <= t_fit
    fit = -envelope_growth_rate(c.t[w], c.sway_in[w])
    e.rows += [
        Row(ex, "uncontrolled peak in-plane (deg)", "~100", _f(u.peak_deg("in"), 1)),
        Row(
            ex,
            f"controlled envelope decay rate over 0-{t_fit:.0f} s, measured / eq. 3.10 (1/s)",
            "-",
            _f((fit, predicted), 4),
        ),
        Row(
            ex,
            "controlled: time until in-plane stays < 2 deg (s)",
            "'dropped rapidly'",
            _f(c.settle_time(2.0, which="in"), 1),
        ),
        Row(
            ex,
            "  for comparison: ln(60/2) / (eq. 3.10 decay rate) (s; computed)",
            "-",
            _f(math.log(30.0) / predicted, 1),
        ),
        Row(ex, f"controlled peak in-plane after {t_tail:.0f} s (deg)", "< 2", _f(c.peak_deg("in", t_tail))),
        Row(
            ex,
            "controlled max luff / slew rate (deg/s); saturation luff / slew (fraction)",
            "-",
            _f(np.degrees(c.peak_rate())) + "; " + _f(c.saturation_fraction(), 3),
        ),
    ]
    e.metrics = {
        "uncontrolled_peak_in_deg": u.peak_deg("in"),
        "controlled_settle_2deg_s": c.settle_time(2.0, which="in"),
        "controlled_decay_rate_fit": fit,
        "decay_rate_predicted": predicted,
        "controlled_tail_peak_in_deg": c.peak_deg("in", t_tail),
        "controlled_peak_rate_deg_s": np.degrees(c.peak_rate()).tolist(),
        "controlled_saturation": c.saturation_fraction().tolist(),
    }
    return e


def _scale_motion_kwargs() -> dict:
    return dict(heave_amp_m=0.0127)


def _scale_uncontrolled_rows(ex: str, u: Run) -> list[Row]:
    """The scale model's uncontrolled rows, as Figs. 5.2 and 5.3 report them: the thesis's experiment was
    stopped when the in-plane angle passed 70 deg, about 10 s in."""
    return [
        Row(
            ex,
            "uncontrolled: time to reach 70 deg in-plane (s)",
            "~10 (experiment stopped)",
            _f(u.first_time_above(70.0), 1),
        ),
        Row(
            ex,
            "uncontrolled peak in-plane / out-of-plane in the first 10 s (deg)",
            "~70 / -",
            _f((u.peak_deg("in", t1=10.0), u.peak_deg("out", t1=10.0)), 1),
        ),
    ]


def _drive_effort_row(ex: str, c: Run) -> Row:
    return Row(
        ex,
        "controlled max luff / slew rate (deg/s); saturation (fraction)",
        "-",
        _f(np.degrees(c.peak_rate()), 1) + "; " + _f(c.saturation_fraction(), 3),
    )


def _scale_metrics(u: Run, c: Run) -> dict:
    return {
        "uncontrolled_t70_s": u.first_time_above(70.0),
        "uncontrolled_peak_10s_deg": [u.peak_deg("in", t1=10.0), u.peak_deg("out", t1=10.0)],
        "controlled_peak_deg": [c.peak_deg("in"), c.peak_deg("out")],
        "controlled_peak_rate_deg_s": np.degrees(c.peak_rate()).tolist(),
        "controlled_saturation": c.saturation_fraction().tolist(),
    }


def exp_ch5_scale_worst_case(quick: bool) -> Experiment:
    e = Experiment("ch5_scale_worst_case", "Ch. 5 scale ship model, worst case (Fig. 5.2)")
    cfg = ship_scale_model_config()
    duration = 12.0 if quick else 60.0
    op = OperatorProfile.hold(45 * DEG, 0.0)
    e.runs = _ship_runs(cfg, "ship_scale_model", duration, op, _scale_motion_kwargs())
    u, c = e.runs["uncontrolled"], e.runs["controlled"]
    ex = "Fig. 5.2 scale model worst case"
    e.rows += _scale_uncontrolled_rows(ex, u)
    e.rows += [
        Row(
            ex,
            f"uncontrolled peak in-plane / out-of-plane, {duration:.0f} s (deg)",
            "-",
            _f((u.peak_deg("in"), u.peak_deg("out")), 1),
        ),
        Row(
            ex,
            f"controlled peak in-plane / out-of-plane, {duration:.0f} s (deg)",
            "< 1.5 / < 2",
            _f((c.peak_deg("in"), c.peak_deg("out"))),
        ),
        Row(
            ex,
            f"controlled peak after {0.5 * duration:.0f} s, in / out (deg)",
            "-",
            _f((c.peak_deg("in", 0.5 * duration), c.peak_deg("out", 0.5 * duration))),
        ),
        _drive_effort_row(ex, c),
    ]
    e.metrics = _scale_metrics(u, c)
    return e


def exp_ch5_scale_slewing(quick: bool) -> Experiment:
    e = Experiment(
        "ch5_scale_slewing", "Ch. 5 scale ship model, worst case while slewing 0-90 deg every 8 s (Fig. 5.3)"
    )
    cfg = ship_scale_model_config()
    duration = 12.0 if quick else 60.0
    op = OperatorProfile(Hold(45 * DEG), SinusoidalSweep(0.0, 90 * DEG, 8.0))
    e.runs = _ship_runs(cfg, "ship_scale_model", duration, op, _scale_motion_kwargs())
    u, c = e.runs["uncontrolled"], e.runs["controlled"]
    ex = "Fig. 5.3 scale model slewing 90 deg / 8 s"
    e.rows += _scale_uncontrolled_rows(ex, u)
    e.rows += [
        Row(
            ex, "controlled peak in-plane / out-of-plane (deg)", "< 6 / < 6", _f((c.peak_deg("in"), c.peak_deg("out")))
        ),
        _drive_effort_row(ex, c),
    ]
    e.metrics = _scale_metrics(u, c)
    return e


def exp_ch5_scale_disturbance(quick: bool) -> Experiment:
    e = Experiment("ch5_scale_disturbance", "Ch. 5 scale ship model, controller switched on above 20 deg (Fig. 5.4)")
    cfg = ship_scale_model_config()
    duration = 18.0 if quick else 45.0
    op = OperatorProfile.hold(45 * DEG, 0.0)
    e.runs = _ship_runs(
        cfg,
        "ship_scale_model",
        duration,
        op,
        _scale_motion_kwargs(),
        controlled_modes=(("uncontrolled", False), ("controlled", lambda st: abs(st.sway_in) > 20 * DEG)),
    )
    u, c = e.runs["uncontrolled"], e.runs["controlled"]
    ts = c.switch_time
    ex = "Fig. 5.4 scale model, DPF on above 20 deg"
    gains, _ = load_dpf_settings("ship_scale_model")
    predicted = decay_rate(gains.k_in, gains.tau_in, math.sqrt(cfg.gravity / cfg.cable_length), cfg.damping)
    settle = c.settle_time(1.0, after=ts, which="in") if ts is not None else None
    settle2 = c.settle_time(2.0, after=ts, which="in") if ts is not None else None
    e.rows += [
        Row(
            ex,
            "controller switched on at (s) / in-plane then (deg)",
            "'after a few seconds' / > 20",
            (_f(ts, 2) + " / " + _f(c.peak_deg("in", ts, ts), 1)) if ts is not None else "never",
        ),
        Row(
            ex,
            "time from switch-on until in-plane stays < 1 deg (s)",
            "< 10",
            _f(None if settle is None else settle - ts, 1),
        ),
        Row(
            ex,
            "time from switch-on until in-plane stays < 2 deg (s)",
            "-",
            _f(None if settle2 is None else settle2 - ts, 1),
        ),
        Row(
            ex,
            "  for comparison: ln(20/1) / (eq. 3.10 decay rate) (s; computed)",
            "-",
            _f(math.log(20.0) / predicted, 1),
        ),
        Row(
            ex,
            "controlled peak in-plane from switch-on + 10 s to end (deg)",
            "< 1",
            _f(c.peak_deg("in", (ts or 0.0) + 10.0)),
        ),
        Row(
            ex,
            "controlled max luff / slew rate after switch-on (deg/s); saturation (fraction)",
            "-",
            _f(np.degrees(c.peak_rate(ts or 0.0)), 1) + "; " + _f(c.saturation_fraction(), 3),
        ),
    ]
    e.metrics = {
        "switch_time_s": ts,
        "settle_1deg_after_switch_s": None if settle is None else settle - ts,
        "settle_2deg_after_switch_s": None if settle2 is None else settle2 - ts,
        "peak_in_after_10s_deg": c.peak_deg("in", (ts or 0.0) + 10.0),
        "uncontrolled_peak_deg": [u.peak_deg("in"), u.peak_deg("out")],
    }
    e.notes.append(
        "Fig. 5.4: the run starts uncontrolled (the delay line records from t = 0) and DPF is switched "
        "on at the first control step with |in-plane| > 20 deg, as in the thesis's experiment. The drop "
        "follows the decay rate of eq. 3.10 for k = 0.1, tau = 0.5 s (computed row); the thesis's "
        "experiment dropped faster than that linear prediction."
    )
    return e


def _tower_runs(cfg: TowerCraneConfig, duration: float, operator: OperatorProfile, sway=(0.0, 0.0)) -> dict[str, Run]:
    gains, tracking = load_dpf_settings(TOWER_CRANE.dpf_gains)
    gains = dataclasses.replace(gains, filter_half_width_s=0.0)  # the thesis's law: these runs have no sensor noise
    jib0, r0 = operator(0.0).position
    runs = {}
    for label, mode in (("uncontrolled", False), ("controlled", True)):
        scene = TowerCraneScene(cfg)
        law = TowerCraneDPF(gains, cfg, tracking)
        try:
            runs[label] = simulate(
                scene,
                lambda scene=scene: scene.reset(jib0, r0, sway_in=sway[0], sway_out=sway[1]),
                operator,
                law,
                duration,
                mode,
                label,
            )
        finally:
            scene.close()
    return runs


def _path_deviation(run: Run) -> float:
    """RMS horizontal distance (m) of the payload from the operator's commanded trolley position."""
    th, r = run.operator_position[:, 0], run.operator_position[:, 1]
    target = np.column_stack([r * np.cos(th), r * np.sin(th)])
    return float(np.sqrt(np.mean(np.sum((run.payload_xy - target) ** 2, axis=1))))


def _tower_manoeuvre_rows(e: Experiment, ex: str, t_end: float, duration: float) -> None:
    u, c = e.runs["uncontrolled"], e.runs["controlled"]
    t_res = t_end + 2.0
    e.rows += [
        Row(
            ex,
            "peak in-plane / out-of-plane during the move, uncontrolled (deg)",
            "-",
            _f((u.peak_deg("in", t1=t_end), u.peak_deg("out", t1=t_end))),
        ),
        Row(
            ex,
            "peak in-plane / out-of-plane during the move, controlled (deg)",
            "about as large (start of accel./decel.)",
            _f((c.peak_deg("in", t1=t_end), c.peak_deg("out", t1=t_end))),
        ),
        Row(
            ex,
            f"residual in / out from {t_res:.1f} s to {duration:.0f} s, uncontrolled (deg)",
            "persists",
            _f((u.peak_deg("in", t_res), u.peak_deg("out", t_res))),
        ),
        Row(
            ex,
            f"residual in / out from {t_res:.1f} s to {duration:.0f} s, controlled (deg)",
            "virtually zero",
            _f((c.peak_deg("in", t_res), c.peak_deg("out", t_res))),
        ),
        Row(
            ex,
            "RMS payload deviation from the operator's path, uncontrolled / controlled (m)",
            "controlled smaller",
            _f((_path_deviation(u), _path_deviation(c)), 4),
        ),
        Row(ex, "controlled saturation jib / trolley (fraction of steps)", "-", _f(c.saturation_fraction(), 3)),
    ]
    e.metrics.update(
        {
            "move_end_s": t_end,
            "peak_during_uncontrolled_deg": [u.peak_deg("in", t1=t_end), u.peak_deg("out", t1=t_end)],
            "peak_during_controlled_deg": [c.peak_deg("in", t1=t_end), c.peak_deg("out", t1=t_end)],
            "residual_uncontrolled_deg": [u.peak_deg("in", t_res), u.peak_deg("out", t_res)],
            "residual_controlled_deg": [c.peak_deg("in", t_res), c.peak_deg("out", t_res)],
            "path_rms_m": [_path_deviation(u), _path_deviation(c)],
        }
    )


def exp_ch5_tower_rotary(quick: bool) -> Experiment:
    e = Experiment("ch5_tower_rotary", "Ch. 5 tower crane, 90 deg jib rotation at 40 in (Figs. 5.6-5.8)")
    cfg = TowerCraneConfig()
    move = Trapezoid(start=0.0, distance=90 * DEG, cruise_rate=20 * DEG, accel=20 * DEG, t_start=1.0)
    duration = 10.0 if quick else 15.0
    e.runs = _tower_runs(cfg, duration, OperatorProfile(move, Hold(40 * INCH)))
    _tower_manoeuvre_rows(e, "Fig. 5.7 rotary mode", move.t_end, duration)
    e.notes.append(
        f"Rotary move (Fig. 5.6 gives no numbers): trapezoid 90 deg, 20 deg/s^2, cruise 20 deg/s, "
        f"from 1.0 s to {move.t_end:.2f} s, trolley at 40 in = {40 * INCH:.3f} m."
    )
    return e


def exp_ch5_tower_gantry(quick: bool) -> Experiment:
    e = Experiment("ch5_tower_gantry", "Ch. 5 tower crane, trolley 10 in -> 40 in (Figs. 5.9-5.10)")
    cfg = TowerCraneConfig()
    move = Trapezoid(start=10 * INCH, distance=30 * INCH, cruise_rate=0.25, accel=0.5, t_start=1.0)
    duration = 10.0 if quick else 15.0
    e.runs = _tower_runs(cfg, duration, OperatorProfile(Hold(0.0), move))
    _tower_manoeuvre_rows(e, "Fig. 5.10 gantry mode", move.t_end, duration)
    e.notes.append(
        f"Gantry move (Fig. 5.9 gives no numbers): trapezoid 10 in -> 40 in, 0.5 m/s^2, cruise 0.25 m/s, "
        f"from 1.0 s to {move.t_end:.2f} s."
    )
    return e


def exp_ch5_tower_disturbance(quick: bool) -> Experiment:
    e = Experiment("ch5_tower_disturbance", "Ch. 5 tower crane, initial in- and out-of-plane disturbances (Fig. 5.11)")
    cfg = TowerCraneConfig()
    duration = 10.0
    sway = (5 * DEG, 5 * DEG)
    e.runs = _tower_runs(cfg, duration, OperatorProfile.hold(0.0, 0.6), sway)
    u, c = e.runs["uncontrolled"], e.runs["controlled"]
    gains, _ = load_dpf_settings(TOWER_CRANE.dpf_gains)
    omega = math.sqrt(cfg.gravity / cfg.cable_length)
    predicted = decay_rate(gains.k_in, gains.tau_in, omega, cfg.damping)
    fit_in = envelope_growth_rate(c.t, c.sway_in, t_start=0.5)
    fit_out = envelope_growth_rate(c.t, c.sway_out, t_start=0.5)
    ex = "Fig. 5.11 tower disturbances 5 / 5 deg"
    settle = c.settle_time(0.5)
    e.rows += [
        Row(ex, "controlled: time until in- and out-of-plane stay < 0.5 deg (s)", "< 5", _f(settle, 2)),
        Row(ex, "uncontrolled: in / out after 5 s (deg)", "-", _f((u.peak_deg("in", 5.0), u.peak_deg("out", 5.0)))),
        Row(
            ex,
            "decay rate, in-plane / out-of-plane, measured (1/s; envelope fit from 0.5 s)",
            "-",
            _f((-fit_in, -fit_out), 3),
        ),
        Row(ex, "decay rate predicted by eq. 3.10 (crane_rl.control.stability.decay_rate, 1/s)", "-", _f(predicted, 3)),
    ]
    e.metrics = {
        "settle_0p5deg_s": settle,
        "decay_measured": [-fit_in, -fit_out],
        "decay_predicted": predicted,
        "uncontrolled_after_5s_deg": [u.peak_deg("in", 5.0), u.peak_deg("out", 5.0)],
    }
    e.notes.append(
        "Fig. 5.11's disturbance size is not given; 5 deg in-plane plus 5 deg out-of-plane, released at "
        "rest with the controller on from t = 0, trolley at 0.6 m."
    )
    return e


EXPERIMENTS: dict[str, Callable[[bool], Experiment]] = {
    "ch4_worst_case": exp_ch4_worst_case,
    "ch4_slewing": exp_ch4_slewing,
    "ch4_disturbance": exp_ch4_disturbance,
    "ch5_scale_worst_case": exp_ch5_scale_worst_case,
    "ch5_scale_slewing": exp_ch5_scale_slewing,
    "ch5_scale_disturbance": exp_ch5_scale_disturbance,
    "ch5_tower_rotary": exp_ch5_tower_rotary,
    "ch5_tower_gantry": exp_ch5_tower_gantry,
    "ch5_tower_disturbance": exp_ch5_tower_disturbance,
}


# --------------------------------------------------------------------------------------------
# figures
# --------------------------------------------------------------------------------------------
_STYLE = {
    "uncontrolled": dict(color="0.6", lw=0.8),
    "controlled": dict(color="k", lw=0.9),
    "controlled, weak drives": dict(color="tab:red", lw=0.7, alpha=0.8),
}


def _plot_angles(e: Experiment, outdir: Path, name: str, runs: list[str] | None = None) -> str:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for label in runs or list(e.runs):
        r = e.runs[label]
        for ax, x in zip(axes, (r.sway_in, r.sway_out)):
            ax.plot(r.t, np.degrees(x), label=label, **_STYLE.get(label, {}))
    for ax, what in zip(axes, ("(a) in-plane", "(b) out-of-plane")):
        ax.set_ylabel(f"{what} angle (deg)")
        ax.grid(alpha=0.3)
    c = e.runs.get("controlled")
    if c is not None and c.switch_time is not None:
        for ax in axes:
            ax.axvline(c.switch_time, color="tab:blue", ls="--", lw=0.8, label="DPF on")
    axes[0].legend(loc="upper left", fontsize=8)
    axes[1].set_xlabel("time (s)")
    fig.suptitle(e.title, fontsize=10)
    fig.tight_layout()
    fig.savefig(outdir / name, dpi=110)
    plt.close(fig)
    return name


def _plot_zoom(e: Experiment, outdir: Path, name: str, label: str = "controlled") -> str:
    import matplotlib.pyplot as plt

    r = e.runs[label]
    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    for ax, x, what in zip(axes, (r.sway_in, r.sway_out), ("(a) in-plane", "(b) out-of-plane")):
        ax.plot(r.t, np.degrees(x), "k", lw=0.8)
        ax.set_ylabel(f"{what} (deg)")
        ax.grid(alpha=0.3)
    axes[1].set_xlabel("time (s)")
    fig.suptitle(f"{e.title}: {label} only", fontsize=10)
    fig.tight_layout()
    fig.savefig(outdir / name, dpi=110)
    plt.close(fig)
    return name


def _plot_actions(e: Experiment, outdir: Path, name: str) -> str:
    import matplotlib.pyplot as plt

    r = e.runs["controlled"]
    fig, axes = plt.subplots(2, 2, figsize=(10, 6), sharex=True)
    for j, what in enumerate(("luff", "slew")):
        axes[0, j].plot(r.t, np.degrees(r.drive_position[:, j] - r.operator_position[:, j]), "k", lw=0.8)
        axes[0, j].set_ylabel(f"{what} - operator (deg)")
        axes[1, j].plot(r.t, np.degrees(r.drive_rate[:, j]), "k", lw=0.8)
        axes[1, j].set_ylabel(f"{what} rate (deg/s)")
        axes[1, j].set_xlabel("time (s)")
        for ax in axes[:, j]:
            ax.grid(alpha=0.3)
    fig.suptitle("Controller-commanded (a) luffing and (b) slewing actions (Fig. 4.3)", fontsize=10)
    fig.tight_layout()
    fig.savefig(outdir / name, dpi=110)
    plt.close(fig)
    return name


def _plot_payload_xy(e: Experiment, outdir: Path, name: str) -> str:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for label, r in e.runs.items():
        for j, ax in enumerate(axes):
            ax.plot(r.t, r.payload_xy[:, j], label=f"payload, {label}", **_STYLE.get(label, {}))
    r = e.runs["uncontrolled"]
    th, rad = r.operator_position[:, 0], r.operator_position[:, 1]
    for j, ax in enumerate(axes):
        ax.plot(r.t, (rad * np.cos(th), rad * np.sin(th))[j], "b--", lw=0.8, label="operator path")
        ax.set_ylabel(f"({'ab'[j]}) {'xy'[j]} (m)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[1].set_xlabel("time (s)")
    fig.suptitle(f"{e.title}: payload motion", fontsize=10)
    fig.tight_layout()
    fig.savefig(outdir / name, dpi=110)
    plt.close(fig)
    return name


_FIGURES = {
    "ch4_worst_case": [
        ("fig4_2_worst_case.png", "angles"),
        ("fig4_2_controlled_zoom.png", "zoom"),
        ("fig4_3_controller_actions.png", "actions"),
    ],
    "ch4_slewing": [("fig4_4_slewing.png", "angles"), ("fig4_4_controlled_zoom.png", "zoom")],
    "ch4_disturbance": [("fig4_5_disturbance.png", "angles")],
    "ch5_scale_worst_case": [("fig5_2_scale_worst_case.png", "angles"), ("fig5_2_controlled_zoom.png", "zoom")],
    "ch5_scale_slewing": [("fig5_3_scale_slewing.png", "angles")],
    "ch5_scale_disturbance": [("fig5_4_scale_disturbance.png", "angles")],
    "ch5_tower_rotary": [("fig5_7_tower_rotary.png", "angles"), ("fig5_8_tower_rotary_payload.png", "xy")],
    "ch5_tower_gantry": [("fig5_10_tower_gantry.png", "angles"), ("fig5_10_tower_gantry_payload.png", "xy")],
    "ch5_tower_disturbance": [("fig5_11_tower_disturbance.png", "angles")],
}


def _make_figures(e: Experiment, outdir: Path) -> None:
    for name, kind in _FIGURES.get(e.key, []):
        if kind == "angles":
            e.figures.append(_plot_angles(e, outdir, name))
        elif kind == "zoom":
            e.figures.append(_plot_zoom(e, outdir, name))
        elif kind == "actions":
            e.figures.append(_plot_actions(e, outdir, name))
        elif kind == "xy":
            e.figures.append(_plot_payload_xy(e, outdir, name))


# --------------------------------------------------------------------------------------------
# report
# --------------------------------------------------------------------------------------------
def _write_report(outdir: Path, experiments: list[Experiment], quick: bool, wall_s: float) -> Path:
    prov = provenance()
    libs = prov["libraries"]
    ship_g, ship_t = load_dpf_settings(SHIP_CRANE.dpf_gains)
    scale_g, scale_t = load_dpf_settings("ship_scale_model")
    tower_g, tower_t = load_dpf_settings(TOWER_CRANE.dpf_gains)
    rc, sc, tc = reproduction_ship_config(), ship_scale_model_config(), TowerCraneConfig()
    lines = [
        "# Reproduction of the seed thesis, chapters 4-5 (crane-rl, PyBullet)",
        "",
        f"Generated by `crane_rl.reports.reproduction.run_reproduction(quick={quick})` in {wall_s:.0f} s wall time. "
        "Every value in the column 'ours' is measured from the simulated runs; the column 'thesis' quotes the "
        "thesis's text (Masoud, chapters 4-5).",
        "",
        f"Provenance: crane_rl {prov['crane_rl_version']}, git {str(prov['git_commit'])[:12]}"
        f"{' (dirty tree)' if prov['git_dirty'] else ''}, Python {prov['python']}, numpy {libs['numpy']}, "
        f"scipy {libs['scipy']}, pybullet {libs['pybullet']}.",
        "",
    ]
    if quick:
        lines += ["**Quick mode: shortened runs (for tests); numbers are not comparable with the thesis.**", ""]
    lines += [
        "## Setup",
        "",
        "- Controller: `crane_rl.control.law` (seed Fig. 3.5): operator target (eqs. 3.22-3.23 / 3.26-3.27) + gain x "
        "delayed payload offset (eqs. 3.24-3.25) -> inverse kinematics with the measured ship pose "
        "(eqs. 3.20-3.21) -> PD tracking (reference-rate feedforward + proportional term with a braking "
        "curve) -> drive rate commands, clipped by the scene's drives. The reference is evaluated one control "
        "period ahead (the drives' response time); the ship-pose rate and acceleration it needs are estimated "
        "from the last three measured poses.",
        f"- Gains (`configs/dpf_gains.yaml`): ship k = {ship_g.k_in}, tau = {ship_g.tau_in} s, Kp = {ship_t.kp[0]} 1/s; "
        f"scale ship model k = {scale_g.k_in}, tau = {scale_g.tau_in} s, Kp = {scale_t.kp[0]} 1/s; tower k = {tower_g.k_in}, "
        f"tau = {tower_g.tau_in} s, Kp = {tower_t.kp[0]} 1/s. Kp is kept below about a third of the pendulation "
        "frequency: with larger Kp the tracking loop runs away when a drive saturates in acceleration "
        "(seen during development in the worst case with 1 deg/s^2 ship drives; not a row of this report).",
        "- Uncontrolled: the drives track the operator's own angles with the same PD (`OperatorOnly`).",
        f"- Full-scale ship (ch. 4): `ShipCraneConfig` geometry (T-ACS crane location 2), 27.1 m cable, damping "
        f"{rc.damping} 1/s, {rc.control_hz:g} Hz control, {rc.physics_hz:g} Hz physics. Drives: luff {rc.luff_rate_max_deg} "
        f"deg/s, slew {rc.slew_rate_max_deg} deg/s, {rc.luff_accel_max_deg} deg/s^2 (`reproduction_ship_config`; "
        "weaker example drives, luff 2 / slew 3 deg/s and 1 deg/s^2, cannot execute the thesis's slewing profile "
        "and saturate in the worst case, see the rows 'weak drives').",
        f"- Scale ship model (ch. 5): `ship_scale_model_config` (1:24 geometry, 1 m cable, payload "
        f"{sc.payload_mass:.3f} kg = 20000/24^3 kg; damping"
        f" {sc.damping} 1/s, {sc.control_hz:g} Hz control, drives luff "
        f"{sc.luff_rate_max_deg} deg/s, slew {sc.slew_rate_max_deg} deg/s, {sc.luff_accel_max_deg} deg/s^2); excitation "
        "roll 2 deg and pitch 1 deg at 0.498 Hz, heave 1.27 cm at twice it.",
        f"- Tower crane (ch. 5): `TowerCraneConfig` scale model (1 m cable, {tc.payload_mass} kg, damping "
        f"{tc.damping} 1/s, {tc.control_hz:g} Hz control).",
        "- Effort proxies (drive torques are not modelled): E_rate = integral of sum q'^2 dt (rad^2/s), "
        "E_inertial = integral of sum |q'' q'| dt (rad^2/s^2, energy per unit drive inertia). The thesis's "
        "'about 20 % more input power' is compared with their ratio in the slewing run, the only run in which "
        "the uncontrolled drives move.",
        "- Saturation: fraction of control steps in which the drive model clipped the command (rate, "
        "acceleration or travel).",
        "",
        "## Results",
        "",
        "| experiment | quantity | thesis value | ours |",
        "|---|---|---|---|",
    ]
    for e in experiments:
        for r in e.rows:
            lines.append(f"| {r.experiment} | {r.quantity} | {r.thesis} | {r.ours} |")
    lines += ["", "## Figures and notes", ""]
    for e in experiments:
        lines.append(f"### {e.title}")
        lines.append("")
        for fig in e.figures:
            lines.append(f"![{fig}]({fig})")
        for note in e.notes:
            lines.append("")
            lines.append(note)
        walls = ", ".join(f"{k}: {v.wall_s:.1f} s" for k, v in e.runs.items())
        div = [k for k, v in e.runs.items() if v.diverged]
        lines.append("")
        lines.append(f"Wall time per run: {walls}." + (f" DIVERGED: {div}." if div else ""))
        lines.append("")
    path = outdir / "REPORT.md"
    path.write_text("\n".join(lines) + "\n")
    return path


def run_reproduction(
    outdir: Path | str = Path("results/reproduction"),
    quick: bool = False,
    experiments: list[str] | None = None,
    verbose: bool = False,
) -> dict:
    """Run the reproduction experiments, write figures, ``metrics.json`` and ``REPORT.md`` into ``outdir``.

    ``quick`` shortens every run (for tests: the whole set takes well under a minute).
    ``experiments`` selects a subset of :data:`EXPERIMENTS` by key. Returns a summary dict
    (metrics per experiment, the report path, the wall time).
    """
    import matplotlib

    matplotlib.use("Agg")
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    keys = list(EXPERIMENTS) if experiments is None else list(experiments)
    unknown = [k for k in keys if k not in EXPERIMENTS]
    if unknown:
        raise ValueError(f"unknown experiment(s) {unknown}; available: {list(EXPERIMENTS)}")
    wall0 = time.perf_counter()
    done = []
    for key in keys:
        t0 = time.perf_counter()
        e = EXPERIMENTS[key](quick)
        _make_figures(e, outdir)
        done.append(e)
        if verbose:
            print(f"[reproduce] {key}: {time.perf_counter() - t0:.1f} s", flush=True)
            for r in e.rows:
                print(f"    {r.quantity}: thesis {r.thesis} | ours {r.ours}", flush=True)
    wall = time.perf_counter() - wall0
    report = _write_report(outdir, done, quick, wall)
    metrics = {e.key: e.metrics for e in done}
    summary = {
        "quick": quick,
        "wall_s": wall,
        "provenance": provenance(),
        "metrics": metrics,
        "rows": [dataclasses.asdict(r) for e in done for r in e.rows],
    }
    write_file(outdir / "metrics.json", json_text(summary))
    summary["report"] = str(report)
    summary["experiments"] = done
    return summary


if __name__ == "__main__":  # pragma: no cover
    import argparse

    p = argparse.ArgumentParser(description="Reproduce the seed thesis's chapters 4-5")
    p.add_argument("--outdir", default="results/reproduction")
    p.add_argument("--quick", action="store_true")
    p.add_argument("--only", nargs="*", default=None)
    a = p.parse_args()
    s = run_reproduction(Path(a.outdir), a.quick, a.only, verbose=True)
    print(f"wrote {s['report']} in {s['wall_s']:.0f} s")

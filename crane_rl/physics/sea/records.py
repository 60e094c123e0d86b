"""Ship-motion time series: the scenario input that drives the ship's motion platform.

A :class:`MotionRecord` holds the six rigid-body motions of the ship on *its own* time
grid and interpolates them with one cubic spline, so the physics step of the simulator
never changes the scenario (a step-convergence study must be able to
converge). Positions, velocities and accelerations all come from the same spline, so the
platform's target velocities are consistent with its target positions.

Conventions (README, "Physics"): SI units and radians; ship frame x starboard, y forward,
z up, origin at the ship's centre of gravity. The six channels, always in this order::

    sway (x, m), surge (y, m), heave (z, m),
    roll (rad, about the forward y axis; positive = starboard side down),
    pitch (rad, about the starboard x axis; positive = bow up),
    yaw (rad, about z; positive = bow to port).

The signs of roll and pitch follow the right-hand rule about the axes above.

Sources of records:

* :func:`worst_case_motion` -- the seed thesis's deterministic worst case (chapter 4):
  roll 2 deg and pitch 1 deg at the pendulum's natural frequency (primary resonance),
  heave 0.305 m (1 ft) at twice it (principal parametric resonance).
* :func:`crane_rl.physics.sea.synthesis.irregular_ship_motion` -- random irregular seas through RAOs.
* :meth:`MotionRecord.from_csv` -- measured ship motion (degrees in the file).
"""

from __future__ import annotations

import csv
import io
import math
import os
from pathlib import Path
from typing import Union

import numpy as np
from scipy.interpolate import CubicSpline

from crane_rl.util.atomic import write_file

__all__ = [
    "CHANNELS",
    "CSV_COLUMNS",
    "MotionRecord",
    "smoothstep5",
    "worst_case_motion",
]

#: The six motion channels, in the fixed column order of every motion array.
CHANNELS: tuple[str, ...] = ("sway", "surge", "heave", "roll", "pitch", "yaw")

_LINEAR = ("sway", "surge", "heave")
_ANGULAR = ("roll", "pitch", "yaw")

#: Every column name :meth:`MotionRecord.from_csv` accepts (``t`` is required).
CSV_COLUMNS: tuple[str, ...] = (
    ("t",)
    + tuple(f"{c}_m" for c in _LINEAR)
    + tuple(f"{c}_deg" for c in _ANGULAR)
    + tuple(f"{c}_rad" for c in _ANGULAR)
)

# Column name -> (channel index, factor to SI).
_CSV_MAP: dict[str, tuple[int, float]] = {}
for _i, _c in enumerate(CHANNELS):
    if _c in _LINEAR:
        _CSV_MAP[f"{_c}_m"] = (_i, 1.0)
    else:
        _CSV_MAP[f"{_c}_deg"] = (_i, math.pi / 180.0)
        _CSV_MAP[f"{_c}_rad"] = (_i, 1.0)
del _i, _c

PathLike = Union[str, "os.PathLike[str]"]


def smoothstep5(x: np.ndarray | float) -> np.ndarray:
    """Quintic smoothstep ``10 x^3 - 15 x^4 + 6 x^5`` clipped to [0, 1].

    It rises from 0 to 1 on [0, 1] with zero first *and* second derivative at both ends
    (C2), so multiplying a motion by it starts the platform at rest: zero position,
    velocity and acceleration at t = 0 (a platform that jumps to a
    non-zero velocity kicks the pendulum).
    """
    x = np.clip(np.asarray(x, dtype=float), 0.0, 1.0)
    return x * x * x * (10.0 + x * (-15.0 + 6.0 * x))


class MotionRecord:
    """Six-channel ship motion on its own time grid, interpolated by one cubic spline.

    Parameters
    ----------
    t:
        Sample times in seconds, shape ``(N,)``, finite, strictly increasing, ``N >= 4``.
    channels:
        Motions, shape ``(N, 6)``, columns in :data:`CHANNELS` order (m and rad).

    The spline (``scipy.interpolate.CubicSpline``, not-a-knot ends, one spline over all
    six columns) is built once here. Queries outside ``[t0, t_end]`` raise ``ValueError``
    rather than extrapolate: a scenario that ends early is a bug, not something to paper
    over. Arrays are stored as read-only copies, so a record is effectively immutable.
    """

    #: Relative tolerance (of the record's time scale) for queries just past the ends.
    TIME_EPS = 1e-9

    def __init__(self, t: np.ndarray, channels: np.ndarray) -> None:
        t = np.array(t, dtype=float, copy=True)
        channels = np.array(channels, dtype=float, copy=True)
        if t.ndim != 1:
            raise ValueError(f"MotionRecord: t must be 1-D with shape (N,), got shape {t.shape}")
        n = t.shape[0]
        if n < 4:
            raise ValueError(f"MotionRecord: need at least 4 samples for cubic interpolation, got {n}")
        if channels.shape != (n, 6):
            raise ValueError(
                f"MotionRecord: channels must have shape (N, 6) = ({n}, 6) in the order "
                f"{CHANNELS}, got shape {channels.shape}"
            )
        if not np.all(np.isfinite(t)):
            bad = int(np.flatnonzero(~np.isfinite(t))[0])
            raise ValueError(f"MotionRecord: t must be finite; t[{bad}] = {t[bad]}")
        if not np.all(np.isfinite(channels)):
            r, c = (int(v[0]) for v in np.nonzero(~np.isfinite(channels)))
            raise ValueError(
                f"MotionRecord: channels must be finite; sample {r} of channel '{CHANNELS[c]}' is {channels[r, c]}"
            )
        dt = np.diff(t)
        if np.any(dt <= 0.0):
            bad = int(np.flatnonzero(dt <= 0.0)[0])
            raise ValueError(
                f"MotionRecord: t must be strictly increasing; t[{bad + 1}] = {t[bad + 1]} <= t[{bad}] = {t[bad]}"
            )
        t.setflags(write=False)
        channels.setflags(write=False)
        self._t = t
        self._x = channels
        self._spline = CubicSpline(t, channels, axis=0)
        eps = self.TIME_EPS * max(1.0, abs(t[0]), abs(t[-1]), t[-1] - t[0])
        self._lo = float(t[0]) - eps
        self._hi = float(t[-1]) + eps

    # ------------------------------------------------------------------ properties
    @property
    def t(self) -> np.ndarray:
        """Sample times (s), read-only, shape ``(N,)``."""
        return self._t

    @property
    def channels(self) -> np.ndarray:
        """Sampled motions (m, rad), read-only, shape ``(N, 6)`` in :data:`CHANNELS` order."""
        return self._x

    @property
    def t0(self) -> float:
        """First sample time (s)."""
        return float(self._t[0])

    @property
    def t_end(self) -> float:
        """Last sample time (s)."""
        return float(self._t[-1])

    @property
    def duration(self) -> float:
        """``t_end - t0`` (s)."""
        return float(self._t[-1] - self._t[0])

    def __len__(self) -> int:
        return int(self._t.shape[0])

    def __repr__(self) -> str:
        return f"MotionRecord(N={len(self)}, t0={self.t0:g} s, t_end={self.t_end:g} s, channels={CHANNELS})"

    # ------------------------------------------------------------------ evaluation
    def _check(self, t: np.ndarray | float) -> np.ndarray:
        tq = np.asarray(t, dtype=float)
        if tq.ndim == 0:
            v = float(tq)
            lo = hi = v
        elif tq.size:
            lo, hi = float(tq.min()), float(tq.max())
        else:
            return tq
        if not (lo >= self._lo and hi <= self._hi):
            if math.isnan(lo) or math.isnan(hi) or math.isinf(lo) or math.isinf(hi):
                raise ValueError("MotionRecord: query time must be finite (got NaN or inf)")
            bad = lo if lo < self._lo else hi
            raise ValueError(
                f"MotionRecord: time {bad:.9g} s is outside the record's range [{self.t0:.9g}, {self.t_end:.9g}] s"
            )
        if lo < self._t[0] or hi > self._t[-1]:
            tq = np.clip(tq, self._t[0], self._t[-1])  # within the tolerance: clamp
        return tq

    def _eval(self, t: np.ndarray | float, orders: tuple[int, ...]) -> list[np.ndarray]:
        tq = self._check(t)
        return [self._spline(tq, nu) for nu in orders]

    def position(self, t: np.ndarray | float) -> np.ndarray:
        """Interpolated motions at time(s) ``t``; shape ``t.shape + (6,)`` (m, rad)."""
        return self._eval(t, (0,))[0]

    def velocity(self, t: np.ndarray | float) -> np.ndarray:
        """First time derivative of the spline; shape ``t.shape + (6,)`` (m/s, rad/s)."""
        return self._eval(t, (1,))[0]

    def acceleration(self, t: np.ndarray | float) -> np.ndarray:
        """Second time derivative of the spline; shape ``t.shape + (6,)`` (m/s^2, rad/s^2)."""
        return self._eval(t, (2,))[0]

    def evaluate(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(position, velocity, acceleration)`` at ``t`` with a single range check.

        Meant for the control loop: one call per control step with the vector of substep
        times. Each array has shape ``t.shape + (6,)``.
        """
        pos, vel, acc = self._eval(t, (0, 1, 2))
        return pos, vel, acc

    # ------------------------------------------------------------------ transforms
    def with_ramp(self, ramp_s: float) -> MotionRecord:
        """A new record whose channels are multiplied by a C2 ramp over the first ``ramp_s`` s.

        The ramp is the quintic smoothstep :func:`smoothstep5` of ``(t - t0) / ramp_s``:
        position, velocity and acceleration of the ramped motion are all zero at ``t0``,
        so the motion platform starts from rest (an abrupt start kicks the payload). ``ramp_s = 0``
        returns an unramped copy.
        """
        ramp_s = float(ramp_s)
        if not np.isfinite(ramp_s) or ramp_s < 0.0:
            raise ValueError(f"with_ramp: ramp_s must be a finite number >= 0 s, got {ramp_s}")
        if ramp_s > self.duration:
            raise ValueError(f"with_ramp: ramp_s = {ramp_s} s is longer than the record ({self.duration} s)")
        if ramp_s == 0.0:
            return MotionRecord(self._t, self._x)
        w = smoothstep5((self._t - self._t[0]) / ramp_s)
        return MotionRecord(self._t, self._x * w[:, None])

    # ------------------------------------------------------------------ CSV I/O
    @classmethod
    def from_csv(cls, path: PathLike) -> MotionRecord:
        """Read a measured motion record from a CSV file.

        Format: one header row, then one row per sample; comma separated; lines starting
        with ``#`` and blank lines are skipped. Column ``t`` (seconds, strictly increasing)
        is required; any of ``sway_m``, ``surge_m``, ``heave_m``, ``roll_deg``,
        ``pitch_deg``, ``yaw_deg`` (or ``roll_rad``/``pitch_rad``/``yaw_rad``) may follow
        in any order, at least one of them; a missing channel is zero. Column names are
        case-insensitive and may be padded with spaces. At least 4 data rows.

        Raises ``FileNotFoundError`` for a missing file and ``ValueError`` (naming the
        file, the column or line, and what is allowed) for any malformed content.
        """
        p = Path(path)
        where = f"motion CSV '{p}'"
        if not p.is_file():
            raise FileNotFoundError(f"{where}: file not found")
        with open(p, newline="", encoding="utf-8-sig") as fh:
            reader = csv.reader(fh)
            header: list[str] | None = None
            header_line = 0
            rows: list[tuple[int, list[str]]] = []
            for fields in reader:
                if not fields or all(not f.strip() for f in fields):
                    continue
                if fields[0].lstrip().startswith("#"):
                    continue
                if header is None:
                    header = [f.strip().lower() for f in fields]
                    header_line = reader.line_num
                else:
                    rows.append((reader.line_num, fields))
        if header is None:
            raise ValueError(f"{where}: file is empty (expected a header row with column 't')")

        valid = ", ".join(CSV_COLUMNS)
        seen: set[str] = set()
        for name in header:
            if name == "":
                raise ValueError(f"{where}: empty column name in the header (line {header_line})")
            if name in seen:
                raise ValueError(f"{where}: column '{name}' appears more than once")
            seen.add(name)
            if name != "t" and name not in _CSV_MAP:
                raise ValueError(f"{where}: unknown column '{name}'; valid columns are: {valid}")
        if "t" not in seen:
            raise ValueError(f"{where}: missing required time column 't' (seconds); header is {header}")
        for c in _ANGULAR:
            if f"{c}_deg" in seen and f"{c}_rad" in seen:
                raise ValueError(f"{where}: both '{c}_deg' and '{c}_rad' given; use exactly one unit per channel")
        motion_cols = [h for h in header if h != "t"]
        if not motion_cols:
            raise ValueError(
                f"{where}: no motion column; give at least one of: " + ", ".join(c for c in CSV_COLUMNS if c != "t")
            )
        if len(rows) < 4:
            raise ValueError(f"{where}: need at least 4 data rows, found {len(rows)}")

        data = np.empty((len(rows), len(header)), dtype=float)
        for r, (line, fields) in enumerate(rows):
            if len(fields) != len(header):
                raise ValueError(
                    f"{where}: line {line} (data row {r + 1}) has {len(fields)} fields, the header has {len(header)}"
                )
            for j, s in enumerate(fields):
                try:
                    v = float(s)
                except ValueError:
                    raise ValueError(
                        f"{where}: non-numeric value {s.strip()!r} in column '{header[j]}' at "
                        f"line {line} (data row {r + 1}); every value must be a finite number"
                    ) from None
                if not math.isfinite(v):
                    raise ValueError(
                        f"{where}: value {s.strip()!r} in column '{header[j]}' at line {line} "
                        f"(data row {r + 1}) is not finite; NaN and inf are not allowed"
                    )
                data[r, j] = v

        t = data[:, header.index("t")]
        dt = np.diff(t)
        if np.any(dt <= 0.0):
            b = int(np.flatnonzero(dt <= 0.0)[0])
            raise ValueError(
                f"{where}: column 't' must be strictly increasing; t = {float(t[b + 1])!r} at line "
                f"{rows[b + 1][0]} (data row {b + 2}) is not greater than t = {float(t[b])!r} at line "
                f"{rows[b][0]}"
            )
        channels = np.zeros((len(rows), 6))
        for j, name in enumerate(header):
            if name == "t":
                continue
            k, factor = _CSV_MAP[name]
            channels[:, k] = data[:, j] * factor
        return cls(t, channels)

    def to_csv(self, path: PathLike) -> None:
        """Write the record as CSV (``t, sway_m, surge_m, heave_m, roll_deg, pitch_deg, yaw_deg``).

        Angles are written in degrees (the format people measure in). Values use 17
        significant digits, so :meth:`from_csv` reads back the same record to rounding of
        the degree conversion. The write is atomic (``crane_rl.util.atomic``), so a crash never
        leaves half a file.
        """
        out = np.empty((len(self), 7))
        out[:, 0] = self._t
        out[:, 1:4] = self._x[:, 0:3]
        out[:, 4:7] = np.degrees(self._x[:, 3:6])
        header = ["t"] + [f"{c}_m" for c in _LINEAR] + [f"{c}_deg" for c in _ANGULAR]
        text = io.StringIO()
        text.write(",".join(header) + "\n")
        np.savetxt(text, out, delimiter=",", fmt="%.17g")
        write_file(Path(path), text.getvalue())


def worst_case_motion(
    omega_n: float,
    roll_amp_deg: float = 2.0,
    pitch_amp_deg: float = 1.0,
    heave_amp_m: float = 0.305,
    duration_s: float = 600.0,
    dt: float | None = None,
    ramp_s: float = 0.0,
) -> MotionRecord:
    """The seed thesis's worst-case ship excitation (chapter 4, Fig. 4.2).

    ``roll = A_r sin(w t)``, ``pitch = A_p sin(w t)`` at the payload pendulum's natural
    frequency ``w = omega_n`` (primary resonance) and ``heave = A_h sin(2 w t)`` at twice
    it (principal parametric resonance); sway, surge and yaw are zero. Seed defaults:
    roll 2 deg, pitch 1 deg, heave 0.305 m (1 ft); the full-scale pendulum (27.1 m cable)
    has ``omega_n = 2 pi * 0.096 rad/s``.

    Parameters
    ----------
    omega_n:
        Excitation (pendulum natural) angular frequency, rad/s, > 0.
    duration_s:
        Record length (s); the default 600 s covers the >= 300 s episodes of
        ``ShipCraneResonance-v0``.
    dt:
        Largest sample spacing of the record (s; the grid is uniform and ends exactly at
        ``duration_s``); default ``period / 200``, which makes the cubic
        spline's acceleration error negligible (~1e-6 relative).
    ramp_s:
        Optional C2 ramp-in (see :meth:`MotionRecord.with_ramp`); the seed starts the
        sines abruptly (0 = no ramp), which already has zero position at t = 0 but not
        zero velocity.
    """
    omega_n = float(omega_n)
    if not np.isfinite(omega_n) or omega_n <= 0.0:
        raise ValueError(f"worst_case_motion: omega_n must be > 0 rad/s, got {omega_n}")
    for name, val in (
        ("roll_amp_deg", roll_amp_deg),
        ("pitch_amp_deg", pitch_amp_deg),
        ("heave_amp_m", heave_amp_m),
    ):
        if not np.isfinite(val):
            raise ValueError(f"worst_case_motion: {name} must be finite, got {val}")
    duration_s = float(duration_s)
    if not np.isfinite(duration_s) or duration_s <= 0.0:
        raise ValueError(f"worst_case_motion: duration_s must be > 0 s, got {duration_s}")
    period = 2.0 * math.pi / omega_n
    if dt is None:
        dt = period / 200.0
    dt = float(dt)
    if not np.isfinite(dt) or dt <= 0.0:
        raise ValueError(f"worst_case_motion: dt must be > 0 s, got {dt}")
    n = int(math.ceil(duration_s / dt - 1e-9)) + 1
    n = max(n, 4)
    t = np.linspace(0.0, duration_s, n)
    ch = np.zeros((n, 6))
    s = np.sin(omega_n * t)
    ch[:, 2] = heave_amp_m * np.sin(2.0 * omega_n * t)
    ch[:, 3] = math.radians(roll_amp_deg) * s
    ch[:, 4] = math.radians(pitch_amp_deg) * s
    rec = MotionRecord(t, ch)
    if ramp_s:
        rec = rec.with_ramp(ramp_s)
    return rec

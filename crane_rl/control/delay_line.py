"""Fractional delay line of the DPF controller (thesis sections 3.3-3.4, eqs. 3.24-3.25).

DPF feeds back the sway angles of ``tau_in`` / ``tau_out`` seconds ago. The delays need not be
whole numbers of control periods (the thesis's delay line is fractional), so the delayed values
and rates are interpolated from a window of past samples: :func:`delayed_value`,
:func:`delayed_rate` (pure functions of the window) and :class:`DelayLine` (a ring buffer that
holds the window during a simulation).

Measurement filter: :func:`filtered_value_rate` reads the same delayed point through a centred
Savitzky-Golay fit. The encoders' sensor noise makes the central-difference rate of
:func:`delayed_rate` a noise amplifier (std sqrt(2) sigma / dt), and DPF feeds that rate forward
into the drive commands. Because DPF reads the window ``tau - lead`` seconds back, samples on
*both* sides of the delayed point exist, so a fit centred on it smooths without the phase lag a
causal filter would add to the loop of eq. 3.10.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from scipy.signal import savgol_coeffs

__all__ = [
    "INDEX_EPS",
    "SAVGOL_ORDER",
    "delayed_value",
    "delayed_rate",
    "savgol_taps",
    "filtered_value_rate",
    "DelayLine",
]

#: Relative tolerance under which a fractional sample index counts as a whole one.
INDEX_EPS = 1e-9

#: Polynomial order of the measurement filter. Cubic rather than quadratic: the cubic fit's
#: derivative keeps unit gain at the pendulation frequency over a window 2.5 times longer than the
#: quadratic's (tower crane, 20 Hz, half-width 0.5 s: rate gain 0.987 vs 0.756 at Omega = 3.13
#: rad/s), so the loop keeps the designed k and tau of eq. 3.10 while the window does the smoothing.
SAVGOL_ORDER = 3


def _check_delay(n: int, dt: float, delay: float) -> None:
    if not (math.isfinite(dt) and dt > 0):
        raise ValueError(f"sample spacing dt must be a positive number, got {dt}")
    if n < 1:
        raise ValueError("the history is empty: it needs at least one sample")
    if not math.isfinite(delay) or delay < 0:
        raise ValueError(f"delay must be a finite number >= 0 s, got {delay}")
    span = (n - 1) * dt
    if delay > span * (1 + INDEX_EPS) + 1e-12:
        raise ValueError(
            f"delay {delay:.6g} s is longer than the history window: {n} samples at dt = {dt:.6g} s "
            f"span only {span:.6g} s (need at least {math.ceil(delay / dt - INDEX_EPS) + 1} samples)"
        )


def delayed_value(history: np.ndarray, dt: float, delay: float) -> np.ndarray | float:
    """Value ``delay`` seconds before the newest sample, by linear interpolation.

    ``history`` has shape (N,) or (N, ...) with the LAST element the newest sample and a spacing
    of ``dt`` seconds. The delay need not be a multiple of dt (the thesis's delay line is
    fractional). Exact for signals that are linear between samples. Raises ValueError for
    ``delay < 0`` or ``delay > (N - 1) dt``.
    """
    h = np.asarray(history, dtype=float)
    n = h.shape[0] if h.ndim else 0
    x = _fractional_index(n, dt, delay)
    i = int(math.floor(x))
    if i >= n - 1:
        return h[n - 1].copy() if h.ndim > 1 else float(h[n - 1])
    frac = x - i
    out = h[i] * (1.0 - frac) + h[i + 1] * frac
    return out if h.ndim > 1 else float(out)


def delayed_rate(history: np.ndarray, dt: float, delay: float) -> np.ndarray | float:
    """Time derivative of the history at ``delay`` s before the newest sample.

    Central difference of :func:`delayed_value` over ``[delay - dt/2, delay + dt/2]`` (shifted to
    a one-sided difference at the ends of the window); exact for quadratics sampled at dt when the
    delay is a whole number of samples plus a half, and second-order accurate otherwise.
    """
    h = np.asarray(history, dtype=float)
    n = h.shape[0] if h.ndim else 0
    _check_delay(n, float(dt), float(delay))
    if n < 2:
        return np.zeros(h.shape[1:]) if h.ndim > 1 else 0.0
    span = (n - 1) * dt
    half = 0.5 * dt
    lo, hi = delay - half, delay + half
    if lo < 0.0:
        lo, hi = 0.0, min(dt, span)
    elif hi > span:
        lo, hi = max(span - dt, 0.0), span
    # older sample is at the larger delay
    return (delayed_value(h, dt, lo) - delayed_value(h, dt, hi)) / (hi - lo)


def _fractional_index(n: int, dt: float, delay: float) -> float:
    """Index (0 = oldest) of the point ``delay`` s before the newest of ``n`` samples."""
    _check_delay(n, float(dt), float(delay))
    x = (n - 1) - float(delay) / float(dt)
    r = round(x)
    if abs(x - r) < INDEX_EPS * max(1.0, n):
        x = float(r)
    return min(max(x, 0.0), n - 1.0)


@functools.lru_cache(maxsize=256)
def savgol_taps(
    n: int, dt: float, delay: float, half_width: int, order: int = SAVGOL_ORDER
) -> tuple[int, np.ndarray, np.ndarray]:
    """FIR taps of the filtered read: ``(start, value_taps, rate_taps)`` over ``h[start : start + len]``.

    A polynomial of degree ``order`` is least-squares fitted to the ``2 m + 1`` samples centred on
    the sample nearest to the delayed point (``m = half_width``, clipped to the samples that exist
    on the newer side: a centred fit cannot use the future) and evaluated at the *fractional*
    offset f (|f| <= 1/2) of the delayed point from that sample, so the fractional delay line stays
    exact for polynomials up to that degree. With ``savgol_coeffs``' derivatives at the centre,
    d_k, the fitted polynomial is sum_k d_k f^k / k!; its value and its derivative (divided by dt)
    at f are linear in the window, hence the taps. ValueError if the window lacks ``m`` older
    samples or the fit is underdetermined (``2 m + 1 <= order``).
    """
    x = _fractional_index(n, dt, delay)
    centre = int(round(x))
    m = min(int(half_width), n - 1 - centre)
    if 2 * m + 1 <= order:
        raise ValueError(
            f"Savitzky-Golay half-width {m} samples (of {half_width} asked, delay {delay:.6g} s at dt = "
            f"{dt:.6g} s) is too short for a degree-{order} fit: need 2 m + 1 > {order}"
        )
    if centre - m < 0:
        raise ValueError(
            f"the filtered read at {delay:.6g} s needs {m} samples older than it, the window of {n} samples "
            f"at dt = {dt:.6g} s has {centre}"
        )
    f = x - centre
    d = [savgol_coeffs(2 * m + 1, order, deriv=k, delta=1.0, use="dot") for k in range(order + 1)]
    value = sum(d[k] * f**k / math.factorial(k) for k in range(order + 1))
    rate = sum(d[k] * f ** (k - 1) / math.factorial(k - 1) for k in range(1, order + 1)) / dt
    value.setflags(write=False)
    rate.setflags(write=False)
    return centre - m, value, rate


def filtered_value_rate(
    history: np.ndarray, dt: float, delay: float, half_width: int
) -> tuple[np.ndarray | float, np.ndarray | float]:
    """Value and rate ``delay`` s before the newest sample, through a centred Savitzky-Golay fit.

    ``half_width`` in samples (see :func:`savgol_taps`); 0 is the unfiltered read,
    :func:`delayed_value` and :func:`delayed_rate`, bit for bit.
    """
    if half_width == 0:
        return delayed_value(history, dt, delay), delayed_rate(history, dt, delay)
    h = np.asarray(history, dtype=float)
    n = h.shape[0] if h.ndim else 0
    start, value, rate = savgol_taps(n, float(dt), float(delay), int(half_width))
    window = h[start : start + value.size]
    v, r = np.tensordot(value, window, axes=1), np.tensordot(rate, window, axes=1)
    return (v, r) if h.ndim > 1 else (float(v), float(r))


class DelayLine:
    """Ring buffer of the last ``capacity_s`` seconds of a signal sampled every ``dt`` seconds.

    ``push(x)`` appends the newest sample; ``read(delay)`` interpolates with :func:`delayed_value`
    on :meth:`window`. Before the buffer has filled, the missing past is the *first* pushed value
    held constant (the payload hung at its initial angle before t = 0), so a read never fails
    for a delay within the capacity.
    """

    def __init__(self, capacity_s: float, dt: float):
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"DelayLine: dt must be a positive number, got {dt}")
        if not (math.isfinite(capacity_s) and capacity_s >= 0):
            raise ValueError(f"DelayLine: capacity_s must be a finite number >= 0, got {capacity_s}")
        self.dt = float(dt)
        self.capacity_s = float(capacity_s)
        self.size = int(math.ceil(capacity_s / dt - INDEX_EPS)) + 1
        self._buf: np.ndarray | None = None
        self._head = 0  # index of the newest sample

    @classmethod
    def with_samples(cls, n_samples: int, dt: float) -> DelayLine:
        line = cls((int(n_samples) - 1) * dt, dt)
        line.size = int(n_samples)
        return line

    def reset(self, x0: np.ndarray | float | None = None) -> None:
        """Forget the past; with ``x0`` fill the whole window with it."""
        self._buf = None
        self._head = 0
        if x0 is not None:
            self.push(x0)

    def push(self, x: np.ndarray | float) -> None:
        x = np.asarray(x, dtype=float)
        if self._buf is None:
            self._buf = np.repeat(x[None, ...], self.size, axis=0)
            self._head = self.size - 1
            return
        if x.shape != self._buf.shape[1:]:
            raise ValueError(f"DelayLine.push: sample shape {x.shape} differs from {self._buf.shape[1:]}")
        self._head = (self._head + 1) % self.size
        self._buf[self._head] = x

    def window(self) -> np.ndarray:
        """The stored samples, oldest first, newest last: shape (size, ...)."""
        if self._buf is None:
            raise ValueError("DelayLine is empty: push a sample first")
        return np.roll(self._buf, self.size - 1 - self._head, axis=0)

    def read(self, delay: float) -> np.ndarray | float:
        return delayed_value(self.window(), self.dt, delay)

    def __len__(self) -> int:
        return self.size

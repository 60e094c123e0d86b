"""DPF gains and tracking gains, and the gain sets of ``configs/dpf_gains.yaml``.

:class:`DPFGains` are the thesis's gain k and delay tau of the in-plane and out-of-plane loops
(eqs. 3.24-3.25); their stability follows from eq. 3.10 (:meth:`DPFGains.check`).
:class:`TrackingGains` are the PD tracking of the reference drive positions
(``crane_rl.control.law``). The gain sets ship with the package (``crane_rl.configs``) and are
read through importlib.resources, so the installed package and a checkout read the same file.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, fields
from importlib.resources import files
from pathlib import Path
from typing import Any

import numpy as np

from crane_rl.control.stability import UnstableGainWarning, check_gain_delay, filtered_decay_rate
from crane_rl.util.checks import parse_yaml

__all__ = ["DPFGains", "TrackingGains", "load_dpf_entry", "load_dpf_settings", "load_dpf_gains"]


@dataclass(frozen=True)
class DPFGains:
    """Gains and delays (s) of the in-plane and out-of-plane loops (eqs. 3.24-3.25).

    |k| < 1 is required: eq. 3.10 is a neutral delay equation whose difference operator is unstable
    for |k| >= 1 (ValueError). Whether a pair is *stable* depends on the pendulum; use
    :meth:`check` (the controllers call it) to get the predicted decay rates and an
    ``UnstableGainWarning`` with the growth rate for unstable pairs.

    ``filter_half_width_s``: half-width (s) of the centred Savitzky-Golay fit through which the law
    reads the delayed sway angles and rates (``crane_rl.control.delay_line.filtered_value_rate``);
    0 reads them unfiltered (linear interpolation and central differences), the thesis's law.
    """

    k_in: float
    k_out: float
    tau_in: float
    tau_out: float
    filter_half_width_s: float = 0.0

    def __post_init__(self) -> None:
        for name in ("k_in", "k_out", "tau_in", "tau_out", "filter_half_width_s"):
            v = getattr(self, name)
            if not isinstance(v, (int, float, np.floating, np.integer)) or not math.isfinite(float(v)):
                raise ValueError(f"DPFGains.{name} must be a finite number, got {v!r}")
        for name in ("k_in", "k_out"):
            if abs(getattr(self, name)) >= 1.0:
                raise ValueError(
                    f"DPFGains.{name} = {getattr(self, name)}: |k| must be < 1. The controlled pendulum "
                    "(eq. 3.10) is a neutral delay equation; for |k| >= 1 its difference operator "
                    "mu'(t) + k mu'(t - tau) is unstable and no delay stabilises the loop"
                )
        for name in ("tau_in", "tau_out", "filter_half_width_s"):
            if getattr(self, name) < 0:
                raise ValueError(f"DPFGains.{name} must be >= 0 s, got {getattr(self, name)}")

    @classmethod
    def uniform(cls, k: float, tau: float) -> DPFGains:
        return cls(k, k, tau, tau)

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> DPFGains:
        values = dict(values)
        half_width = float(values.pop("filter_half_width_s", 0.0))
        if set(values) == {"k", "tau"}:
            return cls(*(float(values["k"]),) * 2, *(float(values["tau"]),) * 2, half_width)
        names = {f.name for f in fields(cls)} - {"filter_half_width_s"}
        unknown = sorted(set(values) - names)
        missing = sorted(names - set(values))
        if unknown or missing:
            raise ValueError(
                f"DPF gains: unknown keys {unknown}, missing keys {missing}; give {sorted(names)} or just k "
                "and tau (and optionally filter_half_width_s)"
            )
        return cls(**{k: float(v) for k, v in values.items()}, filter_half_width_s=half_width)

    @property
    def max_delay(self) -> float:
        return max(self.tau_in, self.tau_out)

    def check(
        self,
        omega_n: float,
        c: float = 0.0,
        history_s: float | None = None,
        sampling: tuple[float, float, float] | None = None,
    ) -> tuple[float, float]:
        """Predicted decay rates (1/s) of the in-plane and out-of-plane loops (eq. 3.10).

        Uses :func:`crane_rl.control.stability.check_gain_delay`: ValueError if a delay exceeds
        ``history_s``, ``UnstableGainWarning`` (with the growth rate) for an unstable pair. With a
        measurement filter and ``sampling = (dt, lead, kp)`` (the law's sample period, look-ahead
        and PD gain) the rates are those of the filtered, sampled loop
        (:func:`crane_rl.control.stability.filtered_decay_rate`): the filter's taps are delays too.
        """
        rates = []
        for k, tau in ((self.k_in, self.tau_in), (self.k_out, self.tau_out)):
            if k == 0.0:  # no feedback: the open pendulum decays at c
                if history_s is not None and tau > history_s:
                    raise ValueError(f"delay tau={tau} s exceeds the available history of {history_s} s")
                rates.append(float(c))
            elif self.filter_half_width_s > 0 and sampling is not None:
                dt, lead, kp = sampling
                half_width = int(round(self.filter_half_width_s / dt))
                rates.append(filtered_decay_rate(k, tau, omega_n, c, dt, lead, half_width, kp))
                if rates[-1] <= 0:
                    warnings.warn(
                        f"DPF gain k={k}, delay tau={tau} s with a {self.filter_half_width_s} s measurement "
                        f"filter is unstable: predicted growth rate {-rates[-1]:.4g} 1/s",
                        UnstableGainWarning,
                        stacklevel=2,
                    )
            else:
                rates.append(float(check_gain_delay(k, tau, omega_n, c, history_s)))
        return rates[0], rates[1]


@dataclass(frozen=True)
class TrackingGains:
    """PD tracking of the reference drive positions (see ``crane_rl.control.law``).

    ``kp``: proportional gains (1/s) for the two drives; ``feedforward``: add the exact reference
    rate (the PD's derivative part); ``brake_fraction``: fraction b of each drive's acceleration
    limit used by the braking curve |p| <= sqrt(2 b a_max |e|) (0 disables it); ``lead_s``: look-ahead
    (s) compensating the drives' response, None = one control period (see ``crane_rl.control.law``).
    """

    kp: tuple[float, float] = (2.0, 2.0)
    feedforward: bool = True
    brake_fraction: float = 0.5
    lead_s: float | None = None

    def __post_init__(self) -> None:
        kp = tuple(float(v) for v in np.broadcast_to(np.asarray(self.kp, dtype=float), (2,)))
        object.__setattr__(self, "kp", kp)
        if not all(math.isfinite(v) and v >= 0 for v in kp):
            raise ValueError(f"TrackingGains.kp must be two finite numbers >= 0 (1/s), got {self.kp}")
        if not (math.isfinite(self.brake_fraction) and 0.0 <= self.brake_fraction <= 1.0):
            raise ValueError(f"TrackingGains.brake_fraction must be in [0, 1], got {self.brake_fraction}")
        if self.lead_s is not None and not (math.isfinite(self.lead_s) and self.lead_s >= 0):
            raise ValueError(f"TrackingGains.lead_s must be None or a finite number >= 0 s, got {self.lead_s}")

    @classmethod
    def from_dict(cls, values: Mapping[str, Any] | None) -> TrackingGains:
        values = dict(values or {})
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - names)
        if unknown:
            raise ValueError(f"tracking gains: unknown keys {unknown}; valid keys are {sorted(names)}")
        if "kp" in values:
            values["kp"] = tuple(np.broadcast_to(np.asarray(values["kp"], dtype=float), (2,)))
        return cls(**values)


def _gains_file(path: str | Path | None) -> Path | Any:
    """``path``, or the packaged ``dpf_gains.yaml`` (a Traversable)."""
    if path is None:
        return files("crane_rl.configs") / "dpf_gains.yaml"
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"DPF gains file '{p}' not found")
    return p


def _load_yaml(path: str | Path | None) -> dict:
    file = _gains_file(path)
    data = parse_yaml(file.read_text(), str(file))
    if not isinstance(data, dict):
        raise ValueError("DPF gains file must map crane names to gain settings")
    return data


def load_dpf_entry(name: str, path: str | Path | None = None) -> tuple[DPFGains, TrackingGains, float | None]:
    """Gains, tracking gains and optional ``delay_fraction`` of one crane's entry.

    ``delay_fraction`` (tuned entries only): the delays become that fraction of the measured
    cable's natural period 2 pi sqrt(L/g) instead of fixed seconds, so one setting serves every
    cable length (the best delay is a fixed fraction of T, Fig. 3.2).
    """
    data = _load_yaml(path)
    if name not in data:
        raise ValueError(f"unknown DPF gain set '{name}'; available: {sorted(data)}")
    entry = dict(data[name])
    entry.pop("description", None)
    entry.pop("tuning", None)
    fraction = entry.pop("delay_fraction", None)
    tracking = TrackingGains.from_dict(entry.pop("tracking", None))
    return DPFGains.from_dict(entry), tracking, None if fraction is None else float(fraction)


def load_dpf_settings(name: str, path: str | Path | None = None) -> tuple[DPFGains, TrackingGains]:
    """Gains and tracking gains of one crane (``ship_crane``, ``ship_scale_model``, ``tower_crane``)."""
    gains, tracking, _ = load_dpf_entry(name, path)
    return gains, tracking


def load_dpf_gains(name: str, path: str | Path | None = None) -> DPFGains:
    """The seed's default gains for ``name`` from ``configs/dpf_gains.yaml`` (or ``path``)."""
    return load_dpf_settings(name, path)[0]

"""Aggregate statistics of the leaderboard, after rliable (Agarwal et al., "Deep RL at the Edge of the
Statistical Precipice", NeurIPS 2021). Pure numpy (plus ``scipy.stats.trim_mean``), seeded.

Score matrices are ``(n_runs, n_tasks)``: rows are the training seeds of one entry (a classical
controller has one run), columns the scenarios of a suite, aligned across entries by scenario_id
(the paired design: every entry meets the same seas).

- :func:`iqm`: interquartile mean, the mean of the middle 50% of all runs x tasks
  (``trim_mean(x, 0.25)``, as rliable's ``aggregate_iqm``).
- :func:`stratified_bootstrap_ci`: percentile-bootstrap confidence interval of a statistic.
  rliable's ``StratifiedBootstrap`` resamples the runs with replacement independently within each
  task (the tasks are a fixed benchmark). Our scenarios are a *sample* of a distribution of seas, so
  by default every replicate first resamples the scenarios with replacement and then, within each
  drawn scenario (its stratum), the runs with replacement: a two-stage bootstrap over training seeds
  x scenarios. It captures both the seed-to-seed and the scenario-to-scenario variability and is
  somewhat conservative when both are present. ``resample_tasks=False`` gives rliable's exact scheme.
- :func:`probability_of_improvement`: P(X > Y) = the Mann-Whitney U statistic / (n m) per task
  (ties count 1/2), averaged over tasks, i.e. rliable's ``probability_of_improvement``. Paired by
  scenario: X's runs on scenario j are only compared with Y's runs on scenario j.
  :func:`probability_of_improvement_ci` bootstraps it the same two-stage way, resampling X's and Y's
  runs independently within each (shared) drawn scenario.
- :func:`paired_difference_ci`: the difference of a statistic (the IQM) between two entries and its
  interval, paired by scenario: every replicate draws one sample of scenarios for both entries
  (then each entry's runs within it), so the scenario-to-scenario spread both share cancels and
  the interval says whether X's IQM is above Y's on this distribution of seas. It is the
  comparison the learned entries are judged by against tuned DPF.
- :func:`performance_profile`: fraction of runs x tasks with score > tau (rliable's score
  distribution), with an optional bootstrap band.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from scipy.stats import trim_mean

__all__ = [
    "iqm",
    "stratified_bootstrap_ci",
    "probability_of_improvement",
    "probability_of_improvement_ci",
    "paired_difference_ci",
    "performance_profile",
    "as_generator",
]

Statistic = Callable[[np.ndarray], float] | str


def as_generator(rng: np.random.Generator | int | None) -> np.random.Generator:
    """A seeded Generator (``None`` means seed 0: results never depend on the wall clock)."""
    if isinstance(rng, np.random.Generator):
        return rng
    return np.random.default_rng(0 if rng is None else rng)


def iqm(x: np.ndarray | Sequence[float], axis: int | None = None) -> float | np.ndarray:
    """Interquartile mean: mean of the middle 50% (25% trimmed from each end), over all values
    (``axis=None``) or along ``axis``."""
    a = np.asarray(x, dtype=float)
    if a.size == 0:
        raise ValueError("iqm of an empty array")
    if axis is None:
        return float(trim_mean(a.ravel(), 0.25))
    return trim_mean(a, 0.25, axis=axis)


def _matrix(scores, name: str = "scores") -> np.ndarray:
    a = np.asarray(scores, dtype=float)
    if a.ndim == 1:
        a = a[None, :]
    if a.ndim != 2 or a.size == 0:
        raise ValueError(f"{name} must be a non-empty (n_runs, n_tasks) array, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains NaN or inf")
    return a


def _apply(statistic: Statistic, samples: np.ndarray) -> np.ndarray:
    """``statistic`` of every replicate of ``samples`` (B, R, T) -> (B,)."""
    flat = samples.reshape(samples.shape[0], -1)
    if statistic == "iqm":
        return trim_mean(flat, 0.25, axis=1)
    if statistic == "mean":
        return flat.mean(axis=1)
    if statistic == "median":
        return np.median(flat, axis=1)
    if callable(statistic):
        return np.array([statistic(s) for s in samples])
    raise ValueError(f"statistic must be 'iqm', 'mean', 'median' or a callable, got {statistic!r}")


def _point(statistic: Statistic, a: np.ndarray) -> float:
    return float(_apply(statistic, a[None])[0])


def _check_bootstrap(n_boot: int, confidence: float) -> None:
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must be in (0, 1), got {confidence}")
    if n_boot < 1:
        raise ValueError(f"n_boot must be >= 1, got {n_boot}")


def _draw(rng: np.random.Generator, n_boot: int, n_runs: int, n_tasks: int, resample_tasks: bool):
    tasks = (
        rng.integers(0, n_tasks, size=(n_boot, n_tasks))
        if resample_tasks
        else np.broadcast_to(np.arange(n_tasks), (n_boot, n_tasks))
    )
    runs = rng.integers(0, n_runs, size=(n_boot, n_runs, n_tasks))
    return tasks, runs


def stratified_bootstrap_ci(
    scores,
    statistic: Statistic = "iqm",
    n_boot: int = 2000,
    confidence: float = 0.95,
    rng: np.random.Generator | int | None = None,
    resample_tasks: bool = True,
) -> tuple[float, float, float]:
    """``(point, low, high)``: the statistic of ``scores`` (n_runs, n_tasks) and its percentile
    bootstrap interval (see the module docstring for the resampling scheme)."""
    a = _matrix(scores)
    _check_bootstrap(n_boot, confidence)
    gen = as_generator(rng)
    n_runs, n_tasks = a.shape
    tasks, runs = _draw(gen, n_boot, n_runs, n_tasks, resample_tasks)
    samples = a[runs, tasks[:, None, :]]  # (B, R, T)
    reps = _apply(statistic, samples)
    alpha = 1.0 - confidence
    low, high = np.quantile(reps, [alpha / 2, 1.0 - alpha / 2])
    return _point(statistic, a), float(low), float(high)


def _poi(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Per-replicate P(X > Y): x (B, n, T), y (B, m, T) -> (B,)."""
    gt = (x[:, :, None, :] > y[:, None, :, :]).mean(axis=(1, 2))
    eq = (x[:, :, None, :] == y[:, None, :, :]).mean(axis=(1, 2))
    return (gt + 0.5 * eq).mean(axis=1)


def probability_of_improvement(x, y) -> float:
    """P(X > Y): per task (column), U / (n m) over X's n runs and Y's m runs (ties 1/2), averaged
    over the tasks. ``x`` (n, T) and ``y`` (m, T) are aligned by task (scenario). Higher scores are
    better; for a lower-is-better metric pass its negative."""
    a, b = _matrix(x, "x"), _matrix(y, "y")
    if a.shape[1] != b.shape[1]:
        raise ValueError(f"x and y must have the same tasks (columns): {a.shape[1]} != {b.shape[1]}")
    return float(_poi(a[None], b[None])[0])


def probability_of_improvement_ci(
    x,
    y,
    n_boot: int = 2000,
    confidence: float = 0.95,
    rng: np.random.Generator | int | None = None,
    resample_tasks: bool = True,
) -> tuple[float, float, float]:
    """``(point, low, high)`` of :func:`probability_of_improvement` with a percentile bootstrap:
    scenarios resampled (shared by X and Y), then X's and Y's runs independently within each."""
    a, b = _matrix(x, "x"), _matrix(y, "y")
    if a.shape[1] != b.shape[1]:
        raise ValueError(f"x and y must have the same tasks (columns): {a.shape[1]} != {b.shape[1]}")
    gen = as_generator(rng)
    n_tasks = a.shape[1]
    tasks, runs_x = _draw(gen, n_boot, a.shape[0], n_tasks, resample_tasks)
    runs_y = gen.integers(0, b.shape[0], size=(n_boot, b.shape[0], n_tasks))
    reps = np.empty(n_boot)
    chunk = max(1, int(2e7 // max(1, a.shape[0] * b.shape[0] * n_tasks)))
    for start in range(0, n_boot, chunk):
        sl = slice(start, start + chunk)
        reps[sl] = _poi(a[runs_x[sl], tasks[sl, None, :]], b[runs_y[sl], tasks[sl, None, :]])
    alpha = 1.0 - confidence
    low, high = np.quantile(reps, [alpha / 2, 1.0 - alpha / 2])
    return float(_poi(a[None], b[None])[0]), float(low), float(high)


def paired_difference_ci(
    x,
    y,
    statistic: Statistic = "iqm",
    n_boot: int = 2000,
    confidence: float = 0.95,
    rng: np.random.Generator | int | None = None,
) -> tuple[float, float, float]:
    """``(point, low, high)`` of ``statistic(x) - statistic(y)`` for ``x`` (n, T) and ``y`` (m, T)
    aligned by task (scenario), with a paired percentile bootstrap: each replicate resamples the
    scenarios once for both, then X's and Y's runs independently within each drawn scenario. An
    interval whose low end is above 0 says X's statistic beats Y's on the scenario distribution
    (with a deterministic Y of one run, only the scenarios and X's seeds vary)."""
    a, b = _matrix(x, "x"), _matrix(y, "y")
    if a.shape[1] != b.shape[1]:
        raise ValueError(f"x and y must have the same tasks (columns): {a.shape[1]} != {b.shape[1]}")
    _check_bootstrap(n_boot, confidence)
    gen = as_generator(rng)
    tasks, runs_x = _draw(gen, n_boot, a.shape[0], a.shape[1], resample_tasks=True)
    runs_y = gen.integers(0, b.shape[0], size=(n_boot, b.shape[0], b.shape[1]))
    reps = _apply(statistic, a[runs_x, tasks[:, None, :]]) - _apply(statistic, b[runs_y, tasks[:, None, :]])
    alpha = 1.0 - confidence
    low, high = np.quantile(reps, [alpha / 2, 1.0 - alpha / 2])
    return _point(statistic, a) - _point(statistic, b), float(low), float(high)


def performance_profile(
    scores,
    taus,
    n_boot: int = 0,
    confidence: float = 0.95,
    rng: np.random.Generator | int | None = None,
    resample_tasks: bool = True,
):
    """Fraction of runs x tasks with score > tau for every tau. With ``n_boot > 0`` returns
    ``(profile, low, high)`` (pointwise percentile band from the same two-stage bootstrap),
    otherwise the profile alone."""
    a = _matrix(scores)
    t = np.asarray(taus, dtype=float).reshape(-1)
    profile = (a.reshape(-1, 1) > t).mean(axis=0)
    if n_boot <= 0:
        return profile
    gen = as_generator(rng)
    tasks, runs = _draw(gen, n_boot, a.shape[0], a.shape[1], resample_tasks)
    samples = a[runs, tasks[:, None, :]].reshape(n_boot, -1)
    reps = (samples[:, :, None] > t).mean(axis=1)  # (B, len(t))
    alpha = 1.0 - confidence
    low, high = np.quantile(reps, [alpha / 2, 1.0 - alpha / 2], axis=0)
    return profile, low, high

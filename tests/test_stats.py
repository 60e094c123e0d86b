"""crane_rl.scoring.stats: IQM, the stratified bootstrap, probability of improvement, performance profiles."""

import numpy as np
import pytest
from scipy.stats import mannwhitneyu

from crane_rl.scoring import stats


def test_iqm_known_arrays():
    assert stats.iqm(np.arange(1, 9)) == pytest.approx(4.5)  # middle 50%: 3, 4, 5, 6
    assert stats.iqm([0, 0, 1, 2, 3, 4, 100, 1000]) == pytest.approx(2.5)  # outliers trimmed
    assert stats.iqm(np.arange(100).reshape(4, 25)) == pytest.approx(49.5)  # over all runs x tasks
    with pytest.raises(ValueError):
        stats.iqm([])


def test_bootstrap_ci_covers_true_iqm():
    """~95% of the intervals contain the population IQM (runs x scenarios with a scenario effect)."""
    rng = np.random.default_rng(123)
    n_seeds, n_scen = 3, 30
    big = rng.gamma(2.0, 1.0, size=2_000_000) + rng.normal(0.0, 0.5, size=2_000_000)
    true_iqm = stats.iqm(big)
    hits, reps = 0, 200
    for _ in range(reps):
        scen = rng.gamma(2.0, 1.0, size=n_scen)
        x = scen[None, :] + rng.normal(0.0, 0.5, size=(n_seeds, n_scen))
        point, lo, hi = stats.stratified_bootstrap_ci(x, "iqm", n_boot=1000, rng=rng)
        assert lo <= point <= hi
        hits += lo <= true_iqm <= hi
    assert 0.88 <= hits / reps <= 0.99, hits / reps


def test_bootstrap_seeded_and_degenerate_cases():
    x = np.random.default_rng(0).normal(size=(2, 10))
    assert stats.stratified_bootstrap_ci(x, rng=5) == stats.stratified_bootstrap_ci(x, rng=5)
    # one run and the tasks held fixed (rliable's scheme): nothing to resample
    p, lo, hi = stats.stratified_bootstrap_ci(x[:1], resample_tasks=False, n_boot=200)
    assert p == lo == hi
    const = np.ones((1, 8))
    assert stats.stratified_bootstrap_ci(const, "mean", n_boot=100) == (1.0, 1.0, 1.0)
    with pytest.raises(ValueError):
        stats.stratified_bootstrap_ci(np.array([[np.nan, 1.0]]))


def test_probability_of_improvement():
    rng = np.random.default_rng(1)
    x = rng.normal(size=(5, 12))
    assert stats.probability_of_improvement(x, x) == pytest.approx(0.5)  # identical samples
    assert stats.probability_of_improvement(x + 100.0, x) == 1.0  # dominating
    assert stats.probability_of_improvement(x - 100.0, x) == 0.0
    # per task, U / (n m) as scipy's Mann-Whitney U; averaged over tasks
    y = rng.normal(size=(3, 12))
    per_task = [mannwhitneyu(x[:, j], y[:, j]).statistic / (5 * 3) for j in range(12)]
    assert stats.probability_of_improvement(x, y) == pytest.approx(np.mean(per_task))
    assert stats.probability_of_improvement([[1.0, 5.0]], [[2.0, 2.0]]) == 0.5  # paired by task
    p, lo, hi = stats.probability_of_improvement_ci(x + 100.0, x, n_boot=200)
    assert p == lo == hi == 1.0
    p, lo, hi = stats.probability_of_improvement_ci(x + 0.3, x, n_boot=500, rng=2)
    assert lo < p < hi and p > 0.5
    with pytest.raises(ValueError):
        stats.probability_of_improvement(x, y[:, :3])


def test_paired_difference_ci_cancels_the_shared_scenario_spread():
    rng = np.random.default_rng(3)
    y = rng.normal(scale=10.0, size=(1, 40))  # scenarios differ far more than the entries do
    x = y + 0.1
    point, lo, hi = stats.paired_difference_ci(x, y, n_boot=300, rng=0)
    assert point == pytest.approx(stats.iqm(x) - stats.iqm(y))
    assert lo == pytest.approx(0.1) and hi == pytest.approx(0.1)  # same draws for both: only the shift is left
    # unpaired, the same shift would be lost in the scenario spread
    _, ulo, uhi = stats.stratified_bootstrap_ci(y, n_boot=300, rng=0)
    assert uhi - ulo > 10 * (hi - lo + 0.1)
    # seeds of X vary: the interval covers the shift and stays above 0
    xs = y + 0.1 + rng.normal(scale=0.05, size=(5, 40))
    point, lo, hi = stats.paired_difference_ci(xs, y, n_boot=500, rng=1)
    assert 0.0 < lo < 0.1 < hi
    point, lo, hi = stats.paired_difference_ci(y, xs, n_boot=500, rng=1)  # and the reverse is below 0
    assert hi < 0.0
    with pytest.raises(ValueError, match="same tasks"):
        stats.paired_difference_ci(x, y[:, :3])
    with pytest.raises(ValueError, match="NaN"):
        stats.paired_difference_ci(x * np.nan, y)


def test_performance_profile():
    s = np.array([[0.0, 0.5, 1.0, 1.5]])
    np.testing.assert_allclose(stats.performance_profile(s, [-1.0, 0.25, 1.0, 2.0]), [1.0, 0.75, 0.25, 0.0])
    prof, lo, hi = stats.performance_profile(s, [0.25], n_boot=200)
    assert lo[0] <= prof[0] <= hi[0]

"""PPO's exploration noise correlated in time (``baselines.correlated_noise``): its statistics, that PPO's
likelihoods are the white-noise ones, and a training run that uses, records and resumes it."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
import yaml

pytest.importorskip("stable_baselines3")

import torch as th  # noqa: E402,TID253 - the SB3 distribution's test
from stable_baselines3 import PPO  # noqa: E402,TID253
from stable_baselines3.common.distributions import DiagGaussianDistribution  # noqa: E402,TID253

from crane_rl.baselines import TrainConfig  # noqa: E402
from crane_rl.baselines.correlated_noise import (  # noqa: E402,TID253 - its test
    CorrelatedDiagGaussian,
    noise_correlation,
    use_correlated_noise,
)
from crane_rl.baselines.training import run_training  # noqa: E402


def test_noise_correlation_is_the_exponential_of_the_step_over_the_time_constant():
    assert noise_correlation(2.0, 0.05) == pytest.approx(math.exp(-0.025))
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="noise correlation time must be a positive number of seconds"):
            noise_correlation(bad, 0.05)
    with pytest.raises(ValueError, match="control period must be a positive number"):
        noise_correlation(1.0, 0.0)


def _noise_series(rho: float, rows: int = 4000, steps: int = 60) -> np.ndarray:
    """The noise (sample - mean) / std of ``steps`` successive calls on ``rows`` rows, (steps, rows)."""
    th.manual_seed(0)
    dist = CorrelatedDiagGaussian(1, rho)
    mean, log_std = th.full((rows, 1), 0.3), th.tensor([math.log(0.2)])
    out = []
    for _ in range(steps):
        dist.proba_distribution(mean, log_std)
        out.append(((dist.sample() - 0.3) / 0.2)[:, 0].numpy())
    return np.array(out)


@pytest.mark.parametrize("rho", [0.0, 0.9, 0.975])
def test_the_noise_keeps_a_unit_marginal_and_has_the_ar1_correlation(rho):
    eps = _noise_series(rho)
    n = eps.size
    tol = 5.0 / math.sqrt(n)  # several standard errors of the pooled estimates
    assert abs(eps.std() - 1.0) < 5 * tol  # stationary from the first call (no warm-up)
    assert abs(eps[0].std() - 1.0) < 5.0 / math.sqrt(eps.shape[1])
    lag1 = np.mean(eps[1:] * eps[:-1]) / np.mean(eps**2)
    assert abs(lag1 - rho) < 5 * tol
    # the step-to-step change, which target_offset_ff feeds forward, shrinks by sqrt(2 (1 - rho))
    assert np.diff(eps, axis=0).std() == pytest.approx(math.sqrt(2 * (1 - rho)), rel=0.03)


def test_a_new_batch_shape_starts_a_fresh_stationary_state():
    th.manual_seed(1)
    dist = CorrelatedDiagGaussian(2, 0.99)
    dist.proba_distribution(th.zeros(8, 2), th.zeros(2))
    dist.sample()
    dist.proba_distribution(th.zeros(1, 2), th.zeros(2))
    assert dist.sample().shape == (1, 2)


def test_likelihoods_and_the_deterministic_action_are_the_white_noise_ones():
    """PPO's ratios and its entropy bonus are computed on the per-step marginal, as for white noise."""
    mean, log_std = th.randn(16, 2), th.tensor([-1.0, -2.0])
    actions = th.randn(16, 2)
    white = DiagGaussianDistribution(2).proba_distribution(mean, log_std)
    colored = CorrelatedDiagGaussian(2, 0.95).proba_distribution(mean, log_std)
    assert th.equal(colored.log_prob(actions), white.log_prob(actions))
    assert th.equal(colored.entropy(), white.entropy())
    assert th.equal(colored.get_actions(deterministic=True), mean)
    with pytest.raises(ValueError, match=r"AR\(1\) coefficient must lie in \[0, 1\)"):
        CorrelatedDiagGaussian(2, 1.0)


def test_the_noise_needs_a_diagonal_gaussian_policy():
    model = PPO("MlpPolicy", "Pendulum-v1", use_sde=True, n_steps=8, batch_size=8, device="cpu")
    with pytest.raises(ValueError, match="needs PPO with a diagonal-Gaussian policy .*StateDependentNoiseDistribution"):
        use_correlated_noise(model, 1.0, 0.05)


def test_training_explores_with_it_records_it_and_resumes_only_with_it(tmp_path):
    run_dir = tmp_path / "run"
    config = TrainConfig(
        algo="ppo",
        env_id="crane_rl/TowerCrane-v1",
        seed=0,
        timesteps=128,
        n_envs=2,
        vec_env="batched",
        run_dir=run_dir,
        env_kwargs={"episode_s": 2.0, "action_mode": "target_offset_ff"},
        params={"n_steps": 32, "batch_size": 64, "n_epochs": 1, "policy_kwargs": "dict(net_arch=[8, 8])"},
        noise_correlation_s=1.0,
        eval_episodes=0,
        checkpoint_freq=64,
        verbose=0,
    )
    result = run_training(config)
    dist = result.model.policy.action_dist
    assert isinstance(dist, CorrelatedDiagGaussian) and dist.rho == pytest.approx(math.exp(-0.05))
    stored = yaml.safe_load((run_dir / "config.yaml").read_text())
    assert stored["noise_correlation_s"] == 1.0 and stored["cli"]["noise_correlation_s"] == 1.0
    with pytest.raises(ValueError, match="--resume: noise_correlation_s 0.0 differs from the run's 1.0"):
        run_training(replace(config, resume=True, timesteps=192, noise_correlation_s=0.0))
    resumed = run_training(replace(config, resume=True, timesteps=192))
    assert resumed.num_timesteps == 192 and isinstance(resumed.model.policy.action_dist, CorrelatedDiagGaussian)

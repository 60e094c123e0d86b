"""Exploration noise correlated in time for PPO: an AR(1) (discrete Ornstein-Uhlenbeck) process.

SB3's PPO explores with white Gaussian noise: each step's action is ``mean + std * eps`` with a fresh
``eps``. In the ``target_offset_ff`` action mode that is hostile: the mode feeds the backward
difference of successive actions forward as a drive rate (``crane_rl.envs.base``), so a new noise value
every 0.05 s becomes rate commands of several m/s, and the agent learns under that noise. With
``eps_t = rho eps_{t-1} + sqrt(1 - rho^2) xi_t`` (``rho = exp(-dt / tau)``, ``xi`` white) each step's
marginal is still ``N(mean, std^2)``, so PPO's likelihood ratios (computed on that marginal, as for
SB3's white noise) are unchanged in form, while the step-to-step change of the noise shrinks by
``sqrt(2 (1 - rho))`` (0.22 at tau 2 s and 20 Hz). The idea is the colored-noise exploration of
Eberhard et al., "Pink noise is all you need" (ICLR 2023); this is its one-time-scale variant, whose
time constant can be set against the crane's pendulum period.

The noise is a training setting, as SB3's ``action_noise`` is for its off-policy algorithms, not part
of the policy: :func:`use_correlated_noise` swaps the policy's action distribution in place, the
saved weights and the weights-only format are those of the plain ``MlpPolicy``, and a resumed run
swaps it in again (``training``). The noise runs per action row and does not restart at an episode's
reset (the process is stationary). Deterministic actions (evaluation) are the mean, untouched.

This module subclasses an SB3 distribution, so it imports torch and SB3 at the top and is itself one
of the optional heavy modules (``banned-module-level-imports`` in pyproject.toml): import it where it
is used.
"""

from __future__ import annotations

import math

import torch as th  # noqa: TID253 - see the docstring
from stable_baselines3.common.distributions import DiagGaussianDistribution  # noqa: TID253

__all__ = ["CorrelatedDiagGaussian", "noise_correlation", "use_correlated_noise"]


def noise_correlation(correlation_s: float, control_dt: float) -> float:
    """The AR(1) coefficient ``rho = exp(-dt / tau)`` of a correlation time ``tau`` (s) at step ``dt`` (s)."""
    if not (math.isfinite(correlation_s) and correlation_s > 0):
        raise ValueError(f"noise correlation time must be a positive number of seconds, got {correlation_s!r}")
    if not (math.isfinite(control_dt) and control_dt > 0):
        raise ValueError(f"control period must be a positive number of seconds, got {control_dt!r}")
    return math.exp(-control_dt / correlation_s)


class CorrelatedDiagGaussian(DiagGaussianDistribution):
    """SB3's diagonal Gaussian whose samples draw their noise from an AR(1) process (module docstring).

    ``log_prob``, ``entropy`` and ``mode`` are the parent's (the per-step marginal); only ``sample``
    differs. The process state is one row per action row of the last call; a call with another batch
    shape (a single observation's ``predict``) starts a fresh, stationary state."""

    def __init__(self, action_dim: int, rho: float):
        super().__init__(action_dim)
        if not (0.0 <= rho < 1.0):
            raise ValueError(f"AR(1) coefficient must lie in [0, 1), got {rho!r}")
        self.rho = float(rho)
        self._eps: th.Tensor | None = None

    def sample(self) -> th.Tensor:
        mean, std = self.distribution.mean, self.distribution.stddev
        fresh = th.randn_like(mean)
        if self._eps is None or self._eps.shape != mean.shape:
            self._eps = fresh  # the stationary marginal: N(0, 1)
        else:
            self._eps = self.rho * self._eps + math.sqrt(1.0 - self.rho**2) * fresh
        return mean + std * self._eps


def use_correlated_noise(model, correlation_s: float, control_dt: float) -> None:
    """Make ``model`` (SB3 PPO with a diagonal-Gaussian policy) explore with AR(1) noise of
    correlation time ``correlation_s`` (s) at control period ``control_dt`` (s); in place."""
    policy = model.policy
    dist = policy.action_dist
    if type(dist) is not DiagGaussianDistribution:
        raise ValueError(
            "correlated exploration noise needs PPO with a diagonal-Gaussian policy (not gSDE, not SAC's "
            f"squashed one); this policy's action distribution is {type(dist).__name__}"
        )
    policy.action_dist = CorrelatedDiagGaussian(dist.action_dim, noise_correlation(correlation_s, control_dt))

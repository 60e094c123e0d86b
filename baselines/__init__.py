"""Policies compared by the benchmark (imported as crane_rl.baselines)."""

from crane_rl.baselines.policies import POLICY_NAMES, DPFPolicy, ZeroPolicy, make_policy

__all__ = ["POLICY_NAMES", "DPFPolicy", "ZeroPolicy", "make_policy"]

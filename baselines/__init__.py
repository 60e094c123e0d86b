"""Policies compared by the benchmark (imported as crane_rl.baselines)."""

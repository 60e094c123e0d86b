"""Gymnasium environments built on crane_rl (imported as crane_rl.envs)."""

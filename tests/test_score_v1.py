"""Benchmark v1's score on real episodes: abandoning the operator's target and dying early never pay."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from crane_rl.baselines import make_policy
from crane_rl.evaluation.evaluate import run_episode
from crane_rl.scoring import metrics as metrics_v0
from crane_rl.scoring import metrics_v1
from crane_rl.tasks.suites import load_suite

TOWER = "crane_rl/TowerCrane-v1"


def _metrics(env, policy, scenario, seed):
    return run_episode(env, policy, scenario, seed, metrics=metrics_v1)


def _score(entry: dict, zero: dict, dpf: dict) -> float:
    """The v1 score of one episode on a one-scenario suite (zero and DPF on the same scenario)."""
    gap = metrics_v0.reference_gap([zero["rms_sway_deg"]], [dpf["rms_sway_deg"]])
    failed = metrics_v1.tracking_failed(np.array([entry["tracking_rms_m"]]), [zero["tracking_rms_m"]], "tower")
    return float(metrics_v1.scores(np.array([entry["rms_sway_deg"]]), [zero["rms_sway_deg"]], gap, failed)[0])


def test_an_episode_that_abandons_the_target_scores_at_most_zero():
    """Freezing the crane (cancelling the operator's commands) on a manoeuvre sways less than the
    operator-only crane, so v0's score rewards it; v1 fails it for leaving the load behind."""
    suite = load_suite("tower_v1_quick")
    env = gym.make(TOWER)

    class Freeze:
        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            rate = obs[env.unwrapped.obs_index["operator_rate"]]
            return np.clip(-rate / env.unwrapped.crane.drive_limits.rate_max, -1, 1).astype(np.float32), state

    for i in (1, 2):  # a trolley move, and a rotation with a trolley move
        scenario, seed = dict(suite.scenarios[i]), suite.seeds[i]
        assert scenario["task"] in ("trolley", "rotate_trolley")
        zero, dpf = (_metrics(env, make_policy(name, env), scenario, seed) for name in ("zero", "dpf"))
        frozen = _metrics(env, Freeze(), scenario, seed)
        gap = metrics_v0.reference_gap([zero["rms_sway_deg"]], [dpf["rms_sway_deg"]])
        assert metrics_v0.normalised_scores(np.array([frozen["rms_sway_deg"]]), [zero["rms_sway_deg"]], gap)[0] > 0
        assert frozen["tracking_rms_m"] > zero["tracking_rms_m"] + metrics_v1.TRACKING_MARGIN_M["tower"]
        assert _score(frozen, zero, dpf) == 0.0
        assert _score(dpf, zero, dpf) == pytest.approx(1.0) and _score(zero, zero, dpf) == 0.0
    env.close()


def test_a_sway_limit_termination_scores_below_a_full_uncontrolled_episode():
    scenario = dict(load_suite("tower_v1_quick").scenarios[0], sway_in0_deg=15.0, sensor_noise_deg=0.0)
    env = gym.make(TOWER, sway_limit_deg=20.0)
    zero, dpf = (_metrics(env, make_policy(name, env), scenario, 0) for name in ("zero", "dpf"))

    class Pump:
        """Accelerates the suspension point against the swing's rate: pumps energy in until the limit."""

        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            rate = obs[env.unwrapped.obs_index["sway_rate"]]
            return np.array([-np.sign(rate[1]), -np.sign(rate[0])], dtype=np.float32), state

    pumped = _metrics(env, Pump(), scenario, 0)
    env.close()
    assert pumped["sway_limit"] and not zero["sway_limit"]
    assert _score(pumped, zero, dpf) < _score(zero, zero, dpf) == 0.0

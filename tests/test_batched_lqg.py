"""The batched LQG (crane_rl.control.batched_lqg) is the scalar LQG, row for row, through resets."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import crane_rl.envs  # noqa: F401  (registers the ids)
from crane_rl.baselines.model_based import make_model_based
from crane_rl.control.batched_lqg import BatchedLQG
from crane_rl.control.lqg import LQGController
from crane_rl.control.mpc import MPCController


@pytest.mark.parametrize(
    "env_id, episode_s", [("crane_rl/ShipCrane-v1", 4.0), ("crane_rl/TowerCrane-v1", 1.5)], ids=["ship", "tower"]
)
def test_batched_lqg_commands_are_the_scalar_controllers(env_id, episode_s):
    """Six sub-envs of random training draws (different cables and seas), through two autoresets each,
    and one row reset by hand mid-episode: the scalar controllers' actions to float32 rounding."""
    env = gym.make_vec(env_id, num_envs=6, vectorization_mode="vector_entry_point", episode_s=episode_s)
    obs, _ = env.reset(seed=7)
    per_row, batched = make_model_based("lqr", env), make_model_based("lqr", env, batched=True)
    starts, ended = np.ones(6, dtype=bool), np.zeros(6, dtype=bool)
    steps = int(2.5 * episode_s * env.unwrapped.config.control_hz)
    resets = 0
    for k in range(steps):
        if k == 17:
            starts = starts.copy()
            starts[2] = True  # a row's controller forgets its episode; the others carry on
        a, _ = per_row.predict(obs, episode_start=starts)
        b, _ = batched.predict(obs, episode_start=starts)
        assert b.shape == (6, 2) and b.dtype == np.float32
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-6, err_msg=f"step {k}")  # NaN fails too
        obs, _, terminated, truncated, _ = env.step(a)
        # next-step autoreset: the observation after a terminal one is the new episode's first
        starts, ended = ended, terminated | truncated
        resets += int(starts.sum())
    assert resets >= 12
    assert np.abs(a).max() > 1e-3  # the controller acts: the comparison is not of zeros


def test_only_the_lqr_regulator_is_batched():
    env = gym.make("crane_rl/TowerCrane-v1")
    with pytest.raises(ValueError, match="only lqr has a batched controller"):
        make_model_based("mpc", env, batched=True)
    lqr = make_model_based("lqr", env)._build()
    assert isinstance(lqr, LQGController) and not isinstance(lqr, MPCController)
    mpc = make_model_based("mpc", env)._build()
    with pytest.raises(TypeError, match="replaces the LQR regulator"):
        BatchedLQG(mpc, 2)
    batch = BatchedLQG(lqr, 3)
    with pytest.raises(ValueError, match="3 rows of 2 drives"):
        batch.command({"drive_position": np.zeros((2, 2))}, np.zeros((2, 2)))
    fields = {"drive_position": np.zeros((3, 2)), "drive_rate": np.zeros((3, 2)), "cable_length": np.ones((3, 1))}
    with pytest.raises(ValueError, match=r"cable_length must have shape \(3,\)"):
        batch.command(fields, np.zeros((3, 2)))
    with pytest.raises(ValueError, match="mask of this batch's 3 rows"):
        batch.reset(np.ones(2, dtype=bool))

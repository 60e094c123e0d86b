"""Model selection by the v1 score: the batched scorer equals the leaderboard's score on PyBullet,
the callback's log and selection survive a resume, and saved models record what they were trained
and selected with (action mode included, honoured by evaluation)."""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

import crane_rl  # noqa: E402,F401
from crane_rl.baselines import TrainConfig, load_trained, make_policy, train  # noqa: E402
from crane_rl.baselines.factory import policy_env_kwargs  # noqa: E402
from crane_rl.baselines.safe_model import WeightsFormatError, export_weights, load_weights  # noqa: E402
from crane_rl.baselines.score_log import ScoreRow, plateau, read_scores, read_selection, write_scores  # noqa: E402
from crane_rl.baselines.suite_score import SuiteScorer  # noqa: E402
from crane_rl.evaluation.evaluate import run_episode  # noqa: E402
from crane_rl.scoring import metrics as metrics_v0  # noqa: E402
from crane_rl.scoring import metrics_v1  # noqa: E402

TOWER = "crane_rl/TowerCrane-v1"
PARAMS = {"n_steps": 64, "batch_size": 64, "n_epochs": 1, "policy_kwargs": "dict(net_arch=[16, 16])"}


def test_batched_scores_equal_pybullet_episodes_scored_as_the_leaderboard_does():
    """3 val scenarios: every v1 metric of dpf-tuned on the batched backend equals the PyBullet env's
    (crane-rl evaluate's run_episode), and the scores equal the leaderboard's formula on them."""
    scorer = SuiteScorer("tower_v1_val", n_episodes=3)
    env = gym.make(TOWER)
    s = scorer.suite
    pybullet = {
        name: [
            run_episode(env, make_policy(name, env), sc, seed, metrics=metrics_v1)
            for sc, seed in zip(s.scenarios, s.seeds)
        ]
        for name in ("zero", "dpf", "dpf-tuned")
    }
    env.close()
    batched_env = scorer.make_env()
    result = scorer.score(make_policy("dpf-tuned", batched_env), batched_env)
    for got, want in zip(result.episodes, pybullet["dpf-tuned"]):
        assert set(got) == set(want)
        for key in want:
            np.testing.assert_allclose(got[key], want[key], rtol=1e-9, atol=1e-12, err_msg=key)

    def column(name, key):
        return np.array([e[key] for e in pybullet[name]])

    s_zero = column("zero", metrics_v1.SCORE_METRIC)
    gap = metrics_v0.reference_gap(s_zero, column("dpf", metrics_v1.SCORE_METRIC))
    failed = metrics_v1.tracking_failed(
        column("dpf-tuned", "tracking_rms_m"), column("zero", "tracking_rms_m"), "tower"
    )
    want = metrics_v1.scores(column("dpf-tuned", metrics_v1.SCORE_METRIC), s_zero, gap, failed)
    np.testing.assert_allclose(result.scores, want, rtol=0, atol=1e-9)
    dpf = scorer.score(make_policy("dpf", batched_env), batched_env)
    assert dpf.iqm_score == pytest.approx(1.0, abs=1e-12)  # DPF fails none of these: the 1 of the scale


@pytest.mark.slow
@pytest.mark.parametrize("name", ["dpf", "dpf-tuned"])
def test_batched_iqm_score_equals_evaluate_policy_on_the_whole_val_suite(name):
    scorer = SuiteScorer("tower_v1_val")
    env = scorer.make_env()
    got = scorer.score(make_policy(name, env), env).iqm_score
    env.close()
    pybullet_env = gym.make(TOWER)
    want = crane_rl.evaluate_policy(make_policy(name, pybullet_env), "tower_v1_val", n_boot=10).iqm_score
    pybullet_env.close()
    assert got == pytest.approx(want, abs=1e-9)


def test_scorer_refuses_what_it_cannot_score():
    with pytest.raises(ValueError, match="v0"):
        SuiteScorer("tower_val")
    with pytest.raises(ValueError, match="sampler"):
        SuiteScorer("tower_v1_train")
    with pytest.raises(ValueError, match="n_episodes"):
        SuiteScorer("tower_v1_val", n_episodes=0)
    with pytest.raises(ValueError, match="TrainConfig.selection"):
        TrainConfig(algo="ppo", env_id="crane_rl/TowerCrane-v0", seed=0, selection="v1-score")
    assert TrainConfig(algo="ppo", env_id=TOWER, seed=0).resolved_selection == "v1-score"
    assert TrainConfig(algo="ppo", env_id="crane_rl/TowerCrane-v0", seed=0).resolved_selection == "return"


def test_score_log_round_trip_and_bad_log(tmp_path):
    rows = [ScoreRow(0, 0.5, 1.0, 0.99, -4.1, 64), ScoreRow(2048, 3.25, 1.0123456789012345, 1.0, -4.0, 64)]
    write_scores(tmp_path / "scores.csv", rows)
    assert read_scores(tmp_path / "scores.csv") == rows
    (tmp_path / "bad.csv").write_text("steps,score\n1,2\n")
    with pytest.raises(ValueError, match="columns"):
        read_scores(tmp_path / "bad.csv")


def test_v1_selection_logs_selects_resumes_and_exports(tmp_path):
    run_dir = tmp_path / "res"
    config = TrainConfig(
        algo="ppo",
        env_id=TOWER,
        seed=0,
        residual=True,
        timesteps=256,
        n_envs=4,
        vec_env="batched",
        eval_freq=128,
        eval_episodes=2,
        run_dir=run_dir,
        params=PARAMS,
        env_kwargs={"episode_s": 2.0},
        verbose=0,
    )
    train(config)
    rows = read_scores(run_dir / "scores.csv")
    assert [r.env_steps for r in rows] == [0, 128, 256] and all(r.episodes == 2 for r in rows)
    assert rows[0].iqm_score == pytest.approx(1.0, abs=1e-12)  # the zero-initialised residual is DPF
    selection = read_selection(run_dir / "best")
    # the start (the base itself) is logged but never selected: the best validation after it is
    assert selection["selected_by"] == "v1-score" and selection["num_timesteps"] > 0
    assert selection["iqm_score"] == max(r.iqm_score for r in rows[1:])
    # a kill after a later evaluation than the last checkpoint: the resumed log drops that row
    write_scores(run_dir / "scores.csv", [*rows, replace(rows[-1], env_steps=300, iqm_score=-5.0)])
    train(replace(config, resume=True, timesteps=512))
    again = read_scores(run_dir / "scores.csv")
    assert [r.env_steps for r in again] == [0, 128, 256, 384, 512] and again[:3] == rows
    assert again[3].wall_s >= rows[2].wall_s

    weights = export_weights(run_dir / "best", tmp_path / "weights")
    manifest = json.loads((weights / "model.json").read_text())
    assert manifest["action_mode"] == "rate"
    assert manifest["source"]["selection"] == read_selection(run_dir / "best")
    assert (
        manifest["source"]["seed"] == 0
        and manifest["source"]["num_timesteps"] == manifest["source"]["selection"]["num_timesteps"]
    )


def test_recorded_action_mode_is_honoured_and_old_manifests_mean_rate(tmp_path):
    run_dir = tmp_path / "offset"
    train(
        TrainConfig(
            algo="ppo",
            env_id=TOWER,
            seed=0,
            timesteps=64,
            n_envs=1,
            vec_env="dummy",
            eval_episodes=0,
            run_dir=run_dir,
            params=PARAMS,
            env_kwargs={"episode_s": 2.0, "action_mode": "target_offset"},
            verbose=0,
        )
    )
    # the trusted run itself (pickles): its config.yaml records the mode, and a rate env is refused
    assert policy_env_kwargs(str(run_dir)) == {"action_mode": "target_offset"}
    with pytest.raises(ValueError, match="action_mode='target_offset'"):
        load_trained(run_dir, gym.make(TOWER))
    load_trained(run_dir, gym.make(TOWER, action_mode="target_offset"))
    with pytest.raises(ValueError, match="DPF needs action_mode .rate."):  # nor may DPF act where it lags
        make_policy("dpf", gym.make(TOWER, action_mode="target_offset"))
    weights = export_weights(run_dir, tmp_path / "weights")
    assert policy_env_kwargs(str(weights)) == {"action_mode": "target_offset"}
    manifest = json.loads((weights / "model.json").read_text())
    assert manifest["source"]["selection"] == {"selected_by": "final", "num_timesteps": 64}
    with pytest.raises(WeightsFormatError, match="action_mode='target_offset'"):
        load_weights(weights, gym.make(TOWER))
    load_weights(weights, gym.make(TOWER, action_mode="target_offset"))
    del manifest["action_mode"]  # a model.json written before the key: a rate model
    (weights / "model.json").write_text(json.dumps(manifest))
    assert policy_env_kwargs(str(weights)) == {}
    load_weights(weights, gym.make(TOWER))


def test_plateau_rule():
    def rows(scores, step=1_000_000):
        return [ScoreRow(i * step, float(i), s, s, -1.0, 64) for i, s in enumerate(scores)]

    flat = rows([1.0, 1.05, 1.08, 1.09, 1.09, 1.095])  # 5e6 steps; last fifth: 4e6 -> 5e6, +0.005
    assert plateau(flat, 5_000_000).reached
    assert not plateau(flat, 6_000_000).reached  # below the minimum budget
    rising = rows([1.0, 1.02, 1.04, 1.06, 1.08, 1.12])
    assert not plateau(rising, 5_000_000).reached and plateau(rising, 5_000_000).improvement == pytest.approx(
        0.04 / 1.08
    )
    below = rows([-0.5, -0.2, -0.1, -0.05, -0.04, -0.03])  # below DPF: the gain on the score's scale
    assert plateau(below, 5_000_000).improvement == pytest.approx(0.01)
    assert not plateau([], 1).reached


def test_the_reference_returns_tool_scores_the_references_under_a_runs_reward():
    """tools/reference_returns.py: the references' score (zero 0, DPF 1) and their mean return under
    the reward a run trained with; another reward changes the return, not the score."""
    tool = Path(__file__).resolve().parents[1] / "tools" / "reference_returns.py"

    def table(*args: str) -> dict[str, tuple[float, float]]:
        out = subprocess.run([sys.executable, str(tool), "tower_v1_quick", *args, "--policies", "zero", "dpf"],
                             capture_output=True, text=True, timeout=300)  # fmt: skip
        assert out.returncode == 0, out.stderr
        rows = [line.strip("|").split("|") for line in out.stdout.splitlines() if line.startswith(("| zero", "| dpf"))]
        return {name.strip(): (float(score), float(ret)) for name, score, ret in rows}

    quadratic, log = table(), table('{"reward": {"sway_shape": "log", "sway_ref_deg": 1.0}}')
    assert quadratic["zero"][0] == log["zero"][0] == 0.0 and quadratic["dpf"][0] == log["dpf"][0] == 1.0
    assert quadratic["dpf"][1] > quadratic["zero"][1] and log["dpf"][1] > log["zero"][1]
    assert quadratic["dpf"][1] != log["dpf"][1]
    refused = subprocess.run([sys.executable, str(tool), "tower_v1_quick", '{"action_mode": "target_offset"}'],
                             capture_output=True, text=True, timeout=300)  # fmt: skip
    assert refused.returncode == 2 and "rate mode" in refused.stderr

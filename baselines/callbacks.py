"""SB3 callbacks of crane-rl train: atomic checkpoints and model selection on fixed validation scenarios.

Two selections: :class:`ScoreEval` by benchmark v1's score on the val suite (the default on the v1
envs: what the leaderboard ranks by), :class:`ScenarioEval` by the validation return (v0's).

This module subclasses Stable-Baselines3 classes, so it imports SB3 at the top and is itself one
of the optional heavy modules (``banned-module-level-imports`` in pyproject.toml): import it
inside the functions that train, never at the top of a module that must load without the rl extra.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback, EvalCallback  # noqa: TID253 - see the docstring

from crane_rl.baselines.action_repeat import hold_decisions
from crane_rl.baselines.residual import compose_residual
from crane_rl.baselines.runfiles import save_atomic, save_checkpoint, write_json
from crane_rl.baselines.score_log import SCORE_LOG, SELECTION_FILE, ScoreRow, read_scores, read_selection, write_scores
from crane_rl.baselines.suite_score import SuiteScorer

__all__ = ["AtomicCheckpoint", "SaveVecNormalize", "ScenarioEval", "ScoreEval"]


class AtomicCheckpoint(BaseCallback):
    """Every ``every`` of SB3's steps (env steps, or decisions of a held run): VecNormalize stats, replay
    buffer (latest only), then the model.

    The model zip is written last and every file is renamed into place, so the newest
    ``model_{T}_steps.zip`` always has complete companions.
    """

    def __init__(self, every: int, path: Path, verbose: int = 0):
        super().__init__(verbose)
        self.every = int(every)
        self.path = Path(path)
        self._mark = None

    def _init_callback(self) -> None:
        self.path.mkdir(parents=True, exist_ok=True)
        self._mark = self.model.num_timesteps // self.every

    def _on_step(self) -> bool:
        mark = self.num_timesteps // self.every
        if mark > self._mark:
            self._mark = mark
            save_checkpoint(self.model, self.path)
        return True


class SaveVecNormalize(BaseCallback):
    """On a new best model: save the VecNormalize statistics beside it (``best/vecnormalize.pkl``)."""

    def __init__(self, path: Path):
        super().__init__(0)
        self.path = Path(path)

    def _on_step(self) -> bool:
        vn = self.model.get_vec_normalize_env()
        if vn is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            save_atomic(vn.save, self.path)
        return True


class ScenarioEval(EvalCallback):
    """EvalCallback on a fixed scenario list, every ``every`` env steps (resume-consistent).

    Also logs eval/peak_sway_deg (mean over episodes of the episode's peak sway) and
    eval/diverged (fraction of episodes ended by a physics blow-up).
    """

    def __init__(self, eval_env, every: int, previous: Path | None = None, **kwargs):
        super().__init__(eval_env, eval_freq=1, **kwargs)
        self.every = int(every)
        self._mark = None
        self._peak = 0.0
        self._peaks: list[float] = []
        self._diverged: list[bool] = []
        if previous is not None and previous.exists():  # resume: keep the history and the best score
            with np.load(previous, allow_pickle=True) as old:
                self.evaluations_timesteps = [int(t) for t in old["timesteps"]]
                self.evaluations_results = [list(r) for r in old["results"]]
                self.evaluations_length = [list(r) for r in old["ep_lengths"]]
            if self.evaluations_results:
                self.best_mean_reward = float(max(np.mean(r) for r in self.evaluations_results))

    def _init_callback(self) -> None:
        super()._init_callback()
        self._mark = self.model.num_timesteps // self.every

    def _log_success_callback(self, locals_, globals_) -> None:
        super()._log_success_callback(locals_, globals_)
        info = locals_["info"]
        self._peak = max(self._peak, abs(info.get("sway_in_deg", 0.0)), abs(info.get("sway_out_deg", 0.0)))
        if locals_["done"]:
            self._peaks.append(self._peak)
            self._diverged.append(bool(info.get("diverged", False)))
            self._peak = 0.0
            if len(self._peaks) == self.n_eval_episodes:  # recorded before EvalCallback dumps
                self.logger.record("eval/peak_sway_deg", float(np.mean(self._peaks)))
                self.logger.record("eval/diverged", float(np.mean(self._diverged)))

    def _on_step(self) -> bool:
        mark = self.num_timesteps // self.every
        if mark <= self._mark:
            return True
        self._mark = mark
        self.eval_env.env_method("rewind")
        self._peak, self._peaks, self._diverged = 0.0, [], []
        return super()._on_step()


class _CurrentPolicy:
    """The model being trained as a policy on RAW observations: its VecNormalize's statistics are
    applied, never updated (``normalize_obs`` reads them), and its action is deterministic."""

    def __init__(self, model):
        self.model = model

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        x = np.asarray(obs, dtype=np.float32)
        vn = self.model.get_vec_normalize_env()
        return self.model.predict(x if vn is None else vn.normalize_obs(x), deterministic=True)


class ScoreEval(BaseCallback):
    """Model selection by benchmark v1's score: every ``every`` env steps (and at the start and the
    end of training), the IQM v1 score of the current deterministic policy on ``scorer``'s val
    scenarios (:class:`~crane_rl.baselines.suite_score.SuiteScorer`, batched backend); the best
    policy so far goes to ``<run_dir>/best/`` (``best_model.zip``, ``vecnormalize.pkl``, then
    ``selection.json`` naming its step and score), every score to ``<run_dir>/scores.csv``
    (:mod:`crane_rl.baselines.score_log`).

    The validation at the start is logged (the curve's first point) but never selected: it scores the
    untrained policy, which for a residual run is its base exactly (the residual starts at zero), so
    selecting it would publish the base under a learned entry's name (the leaderboard refuses such a
    copy). The selection is the best validation after the start, as ``crane-rl tune``'s objective.

    ``resume``: continue the run's log (rows after the resumed checkpoint are dropped) and its best
    score (``selection.json``'s, which stays valid: that policy was saved and scored).

    ``training_base``: run a residual's base as batched training runs it (``make_training_base``), so
    that the validations score the policy the batched env trained.

    ``on_score``: called with every validation's row once it is logged (and a new best saved); an
    exception it raises ends the training there (``crane-rl tune`` raises Optuna's TrialPruned).

    ``action_repeat`` K: the model decides every K env steps (:mod:`crane_rl.baselines.action_repeat`), so
    the validations hold its decisions the same way (under a residual, the learned part only, as the
    training env holds it), and ``every``, the log and the selection count env steps: K x SB3's steps.
    """

    def __init__(
        self,
        scorer: SuiteScorer,
        every: int,
        run_dir: Path,
        residual: dict | None,
        resume: bool,
        verbose: int = 0,
        on_score: Callable[[ScoreRow], None] | None = None,
        training_base: bool = False,
        action_repeat: int = 1,
    ):
        super().__init__(verbose)
        self.action_repeat = int(action_repeat)
        self.training_base = training_base
        self.on_score = on_score
        self.scorer = scorer
        self.every = int(every)
        self.run_dir = Path(run_dir)
        self.residual = residual
        self.resume = resume
        self.best_dir = self.run_dir / "best"
        self.rows: list[ScoreRow] = []
        self.best = -math.inf

    @property
    def env_steps(self) -> int:
        """The env steps trained so far (SB3 counts decisions)."""
        return int(self.model.num_timesteps) * self.action_repeat

    def _init_callback(self) -> None:
        steps = self.env_steps
        self._env = self.scorer.make_env()
        learned = hold_decisions(_CurrentPolicy(self.model), self.action_repeat)
        residual, base = self.residual, self.training_base
        self._policy = compose_residual(residual, learned, self._env, training_base=base) if residual else learned
        if self.resume:
            self.rows = [r for r in read_scores(self.run_dir / SCORE_LOG) if r.env_steps <= steps]
            selection = read_selection(self.best_dir)
            if selection and selection.get("num_timesteps", 0) > 0:
                self.best = max([r.iqm_score for r in self.rows if r.env_steps > 0] + [selection["iqm_score"]])
            # else nothing after the start was selected yet (or an older run selected its start): the
            # next validation is saved
        self._wall0 = self.rows[-1].wall_s if self.rows else 0.0
        self._t0 = time.perf_counter()
        self._mark = steps // self.every
        if not self.rows:
            self._evaluate()  # the starting point of the curve (a residual run starts at its base)

    def _on_step(self) -> bool:
        mark = self.env_steps // self.every
        if mark > self._mark:
            self._mark = mark
            self._evaluate()
        return True

    def _on_training_end(self) -> None:
        if not self.rows or self.rows[-1].env_steps != self.env_steps:
            self._evaluate()
        self._env.close()

    def _evaluate(self) -> None:
        result = self.scorer.score(self._policy, self._env)
        steps = self.env_steps
        row = ScoreRow(
            env_steps=steps,
            wall_s=round(self._wall0 + time.perf_counter() - self._t0, 3),
            iqm_score=result.iqm_score,
            mean_score=float(np.mean(result.scores)),
            mean_return=result.mean_return,
            episodes=len(result.scores),
        )
        self.rows.append(row)
        write_scores(self.run_dir / SCORE_LOG, self.rows)
        self.logger.record("eval/v1_iqm_score", row.iqm_score)
        self.logger.record("eval/mean_return", row.mean_return)
        if steps > 0 and row.iqm_score > self.best:
            self.best = row.iqm_score
            self.best_dir.mkdir(parents=True, exist_ok=True)
            vn = self.model.get_vec_normalize_env()
            if vn is not None:
                save_atomic(vn.save, self.best_dir / "vecnormalize.pkl")
            save_atomic(self.model.save, self.best_dir / "best_model.zip")
            write_json(
                self.best_dir / SELECTION_FILE,
                {
                    "selected_by": "v1-score",
                    "suite": self.scorer.suite.name,
                    "episodes": row.episodes,
                    "num_timesteps": steps,
                    "iqm_score": row.iqm_score,
                    "mean_return": row.mean_return,
                    **({"action_repeat": self.action_repeat} if self.action_repeat > 1 else {}),
                },
            )
        if self.verbose:
            print(
                f"v1 score eval at {steps} steps: IQM {row.iqm_score:.4f} (best {self.best:.4f}), "
                f"mean return {row.mean_return:.2f}"
            )
        if self.on_score is not None:
            self.on_score(row)

"""SB3 callbacks of crane-rl train: atomic checkpoints and evaluation on fixed validation scenarios.

This module subclasses Stable-Baselines3 classes, so it imports SB3 at the top and is itself one
of the optional heavy modules (``banned-module-level-imports`` in pyproject.toml): import it
inside the functions that train, never at the top of a module that must load without the rl extra.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback, EvalCallback  # noqa: TID253 - see the docstring

from crane_rl.baselines.runfiles import save_atomic, save_checkpoint

__all__ = ["AtomicCheckpoint", "SaveVecNormalize", "ScenarioEval"]


class AtomicCheckpoint(BaseCallback):
    """Every ``every`` env steps: VecNormalize stats, replay buffer (latest only), then the model.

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

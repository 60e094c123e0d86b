"""``crane-rl train``: PPO / SAC (optionally residual on top of DPF) with Stable-Baselines3.

Usage::

    crane-rl train --algo {ppo,sac} --env ID --seed N [--residual [--residual-base dpf] [--residual-scale 0.5]]
                   [--timesteps T] [--n-envs N] [--vec-env {subproc,dummy}] [--run-dir DIR] [--resume]
                   [--hyperparams FILE] [--params KEY=VALUE ...] [--env-kwargs JSON] [--eval-episodes N]
                   [--eval-freq N] [--checkpoint-freq N] [--progress/--no-progress] [--verbose N]
                   [--export-weights DIR]

Hyperparameters come from ``configs/hyperparams/{algo}.yaml`` (shipped as ``crane_rl.configs``),
in rl-zoo3's format keyed by env id, so the same files work with rl-zoo3's ``train.py``
(``--gym-packages crane_rl``). Residual runs use the same entry; ``--residual`` wraps the env.

Run folder (default ``runs/{algo}[-residual]/{env-name}/seed{N}``)::

    config.yaml         resolved hyperparameters, CLI arguments, env kwargs, eval scenarios
    provenance.json     package version, git commit, library versions, seed, timestamps
    model.zip           final model;  vecnormalize.pkl  its observation-normalisation statistics
    best/               best model on the validation scenarios (best_model.zip, vecnormalize.pkl)
    checkpoints/        model_{T}_steps.zip, vecnormalize_{T}_steps.pkl, replay_buffer_{T}_steps.pkl
                        (SAC; only the latest buffer is kept); ``--resume`` continues from the latest
    evaluations.npz     EvalCallback's log;  tb/  TensorBoard logs

:func:`load_trained` reloads a run (or a model file) as a policy that takes RAW observations.
It UNPICKLES (model.zip holds cloudpickle data, vecnormalize.pkl is a pickle, and unpickling can
run arbitrary code): use it for your own, trusted runs only. To share or submit a model, convert
the run to a weights-only folder (``--export-weights DIR`` here, or ``crane-rl export-weights
RUN_DIR OUT_DIR``; :mod:`crane_rl.baselines.safe_model`), which loads without unpickling.
"""

from __future__ import annotations

import argparse
import ast
import datetime as _dt
import inspect
import json
import os
import pickle
import platform
import re
import sys
import time
from dataclasses import dataclass
from functools import partial
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from crane_rl.util.atomic import write_file
from crane_rl.util.provenance import git_state

__all__ = [
    "ALGOS",
    "add_train_parser",
    "build_parser",
    "eval_scenarios",
    "load_hyperparams",
    "load_run_files",
    "load_trained",
    "train",
    "TrainedPolicy",
    "TrainResult",
]

ALGOS = ("ppo", "sac")

#: rl-zoo3 keys that are not SB3 constructor arguments. ``SUPPORTED`` ones are interpreted here;
#: the others are recognised (valid for rl-zoo3) but refused by crane-rl train, because the
#: evaluator feeds the policy raw env observations (no extra wrappers, no frame stacking).
ZOO_KEYS_SUPPORTED = ("n_timesteps", "policy", "n_envs", "normalize", "normalize_kwargs", "policy_kwargs")
ZOO_KEYS_UNSUPPORTED = ("env_wrapper", "frame_stack", "callback", "vec_env_wrapper")
#: SB3 constructor arguments that crane-rl train sets itself
MANAGED_KWARGS = ("self", "policy", "env", "tensorboard_log", "verbose", "seed", "device", "_init_setup_model")

#: First seed of the validation episodes (the env's own sampler, reset(seed=EVAL_SEED_BASE + i)).
EVAL_SEED_BASE = 10_000

CHECKPOINT_RE = re.compile(r"^model_(\d+)_steps\.zip$")


def _algo_class(algo: str):
    import stable_baselines3 as sb3

    if algo not in ALGOS:
        raise ValueError(f"unknown algo {algo!r}; valid algos are {list(ALGOS)}")
    return {"ppo": sb3.PPO, "sac": sb3.SAC}[algo]


# ----------------------------------------------------------------------------------------------
# Evaluation scenarios (the single place to swap in frozen suite files)
# ----------------------------------------------------------------------------------------------
def eval_scenarios(env_id: str, n_episodes: int) -> list[dict]:
    """Reset arguments of the validation episodes, in order: ``[{"seed": ..., "options": ...}, ...]``.

    The env's frozen ``val`` suite (configs/suites/*_val.yaml): model selection never sees the
    test or ood suites. Envs without a val suite (the deterministic ShipCraneResonance-v0) use
    seeds ``EVAL_SEED_BASE + i`` of their own reset.
    """
    if n_episodes < 0:
        raise ValueError(f"--eval-episodes must be >= 0, got {n_episodes}")
    from crane_rl.tasks.suites import available_suites, load_suite

    for name in available_suites():
        if name.endswith("_val"):
            suite = load_suite(name)
            if suite.env_id == env_id:
                return [
                    {"seed": seed, "options": {"scenario": scenario}}
                    for scenario, seed in zip(suite.scenarios, suite.seeds)
                ][:n_episodes]
    return [{"seed": EVAL_SEED_BASE + i} for i in range(n_episodes)]


def _scenario_sequence_wrapper():
    import gymnasium as gym

    class ScenarioSequence(gym.Wrapper):
        """Resets walk through a fixed list of reset arguments; ``rewind()`` restarts the list."""

        def __init__(self, env, scenarios: list[dict]):
            super().__init__(env)
            if not scenarios:
                raise ValueError("ScenarioSequence needs at least one scenario")
            self.scenarios = [dict(s) for s in scenarios]
            self._next = 0

        def rewind(self) -> None:
            self._next = 0

        def reset(self, *, seed=None, options=None):
            spec = self.scenarios[self._next % len(self.scenarios)]
            self._next += 1
            return self.env.reset(seed=spec.get("seed"), options=spec.get("options"))

    return ScenarioSequence


# ----------------------------------------------------------------------------------------------
# Hyperparameters
# ----------------------------------------------------------------------------------------------
def packaged_hyperparams_path(algo: str):
    from importlib.resources import files

    return files("crane_rl.configs") / "hyperparams" / f"{algo}.yaml"


def valid_hyperparam_keys(algo: str) -> list[str]:
    cls = _algo_class(algo)
    sb3_keys = [k for k in inspect.signature(cls.__init__).parameters if k not in MANAGED_KWARGS]
    return sorted(set(sb3_keys) | set(ZOO_KEYS_SUPPORTED) | set(ZOO_KEYS_UNSUPPORTED) | {"policy"})


def load_hyperparams(
    algo: str, env_id: str, path: str | os.PathLike | None = None, overrides: dict | None = None
) -> dict:
    """The (validated, not yet interpreted) hyperparameter entry of ``env_id`` for ``algo``."""
    _algo_class(algo)
    source = packaged_hyperparams_path(algo) if path is None else Path(path)
    try:
        text = source.read_text()
    except FileNotFoundError:
        raise FileNotFoundError(f"hyperparameter file not found: {source}") from None
    table = yaml.safe_load(text) or {}
    if not isinstance(table, dict):
        raise ValueError(f"{source}: expected a mapping of env id -> hyperparameters")
    if env_id not in table:
        raise ValueError(
            f"unknown env id {env_id!r} for {algo} in {source}; env ids with hyperparameters: {sorted(table)}"
        )
    hp = dict(table[env_id] or {})
    hp.update(overrides or {})
    validate_hyperparams(algo, hp, where=f"{source} [{env_id}]")
    return hp


def validate_hyperparams(algo: str, hp: dict, where: str = "hyperparameters") -> None:
    valid = valid_hyperparam_keys(algo)
    unknown = sorted(set(hp) - set(valid))
    if unknown:
        raise ValueError(f"{where}: unknown hyperparameter key(s) {unknown} for {algo}; valid keys are {valid}")
    refused = sorted(k for k in ZOO_KEYS_UNSUPPORTED if hp.get(k) not in (None, False, 0, [], {}))
    if refused:
        raise ValueError(
            f"{where}: rl-zoo3 key(s) {refused} are not supported by crane-rl train (the evaluator "
            "feeds policies raw env observations); remove them"
        )


_SAFE_MODULES = {
    "nn": "torch.nn",
    "th.nn": "torch.nn",
    "torch.nn": "torch.nn",
    "th.optim": "torch.optim",
    "torch.optim": "torch.optim",
}


def _safe_eval(text: str) -> Any:
    """Evaluate rl-zoo3's string forms (``"dict(net_arch=[64, 64], activation_fn=nn.Tanh)"``) safely."""
    import importlib

    def ev(node):
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant):
            return node.value
        if isinstance(node, (ast.List, ast.Tuple)):
            items = [ev(e) for e in node.elts]
            return items if isinstance(node, ast.List) else tuple(items)
        if isinstance(node, ast.Dict):
            return {ev(k): ev(v) for k, v in zip(node.keys, node.values)}
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
            return -ev(node.operand)
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "dict" and not node.args:
            return {kw.arg: ev(kw.value) for kw in node.keywords}
        if isinstance(node, ast.Attribute):
            owner = ast.unparse(node.value)
            if owner in _SAFE_MODULES:
                return getattr(importlib.import_module(_SAFE_MODULES[owner]), node.attr)
        raise ValueError(
            f"cannot evaluate {ast.unparse(node)!r} in {text!r}: only literals, dict(...) and "
            "torch.nn / torch.optim names are allowed"
        )

    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise ValueError(f"cannot parse {text!r}: {exc}") from None
    return ev(tree)


class LinearSchedule:
    """rl-zoo3's ``lin_<value>``: value * progress_remaining (picklable)."""

    def __init__(self, initial: float):
        self.initial = float(initial)

    def __call__(self, progress_remaining: float) -> float:
        return progress_remaining * self.initial

    def __repr__(self) -> str:
        return f"lin_{self.initial}"


def _schedule(value):
    if isinstance(value, str):
        if value.startswith("lin_"):
            return LinearSchedule(float(value[4:]))
        return float(value)
    return value


@dataclass
class Resolved:
    n_timesteps: int
    n_envs: int
    policy: str
    normalize: dict | None  # VecNormalize kwargs, or None for no normalisation
    model_kwargs: dict


def resolve_hyperparams(algo: str, hp: dict) -> Resolved:
    """Interpret rl-zoo3's special keys; the rest are SB3 constructor kwargs."""
    hp = dict(hp)
    for key in ZOO_KEYS_UNSUPPORTED:
        hp.pop(key, None)
    n_timesteps = int(float(hp.pop("n_timesteps", 1_000_000)))
    n_envs = int(hp.pop("n_envs", 1))
    policy = hp.pop("policy", "MlpPolicy")
    normalize = hp.pop("normalize", False)
    normalize_kwargs = hp.pop("normalize_kwargs", None) or {}
    if isinstance(normalize, str):
        normalize_kwargs = {**_safe_eval(normalize), **normalize_kwargs}
        normalize = True
    elif isinstance(normalize, dict):
        normalize_kwargs = {**normalize, **normalize_kwargs}
        normalize = True
    vec_kwargs = None
    if normalize:
        vec_kwargs = dict(normalize_kwargs)
        if "gamma" in hp:
            vec_kwargs.setdefault("gamma", hp["gamma"])
    if isinstance(hp.get("policy_kwargs"), str):
        hp["policy_kwargs"] = _safe_eval(hp["policy_kwargs"])
    for key in ("learning_rate", "clip_range", "clip_range_vf"):
        if key in hp:
            hp[key] = _schedule(hp[key])
    if isinstance(hp.get("train_freq"), list):
        hp["train_freq"] = tuple(hp["train_freq"])
    if n_timesteps < 1 or n_envs < 1:
        raise ValueError(f"n_timesteps and n_envs must be >= 1, got {n_timesteps} and {n_envs}")
    return Resolved(n_timesteps, n_envs, policy, vec_kwargs, hp)


def _parse_params(items: list[str] | None) -> dict:
    out = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise ValueError(f"--params expects KEY=VALUE, got {item!r}")
        out[key.strip()] = yaml.safe_load(value)
    return out


# ----------------------------------------------------------------------------------------------
# Environments
# ----------------------------------------------------------------------------------------------
def make_base_policy(name: str, env):
    """The residual's base policy, built by name through ``crane_rl.baselines.make_policy``.

    Training (and ``load_trained``) work on the user's own files, so a saved-model base may be
    unpickled here (``allow_pickle=True``); weights-only residual models only name built-in bases.
    """
    try:
        from crane_rl.baselines.policies import make_policy
    except ImportError as exc:  # pragma: no cover - depends on the other module being present
        raise ValueError(f"--residual needs crane_rl.baselines.policies.make_policy: {exc}") from exc
    return make_policy(name, env, allow_pickle=True)


def make_env(
    env_id: str, env_kwargs: dict | None = None, residual: dict | None = None, scenarios: list[dict] | None = None
):
    """One env with episode statistics; ``residual`` = {"base": name, "scale": s}; ``scenarios`` = eval resets.

    Training envs get gymnasium's RecordEpisodeStatistics (same ``info["episode"]`` SB3 logs),
    so subprocess workers never import torch; the in-process eval env gets SB3's Monitor.
    """
    import gymnasium as gym

    import crane_rl  # noqa: F401  (registers the ids, also in subprocess workers)
    from crane_rl.baselines.residual import ResidualActionWrapper

    env = gym.make(env_id, **(env_kwargs or {}))
    if residual:
        base = make_base_policy(residual["base"], env)
        env = ResidualActionWrapper(env, base, scale=residual["scale"])
        if "torch" in sys.modules:  # a torch base policy: one thread per worker
            sys.modules["torch"].set_num_threads(1)
    if scenarios is not None:
        from stable_baselines3.common.monitor import Monitor

        env = _scenario_sequence_wrapper()(Monitor(env), scenarios)
    else:
        env = gym.wrappers.RecordEpisodeStatistics(env)
    return env


def _check_env_id(env_id: str) -> None:
    import gymnasium as gym

    import crane_rl

    if env_id not in gym.registry:
        raise ValueError(f"unknown env id {env_id!r}; crane_rl env ids are {list(crane_rl.ENV_IDS)}")


def _make_vec_env(env_id, env_kwargs, residual, n_envs: int, vec_env: str = "subproc"):
    """SubprocVecEnv for n_envs > 1 (``vec_env="dummy"``: all envs in this process), else DummyVecEnv."""
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    fns = [partial(make_env, env_id, env_kwargs, residual) for _ in range(n_envs)]
    return SubprocVecEnv(fns) if n_envs > 1 and vec_env == "subproc" else DummyVecEnv(fns)


# ----------------------------------------------------------------------------------------------
# Files
# ----------------------------------------------------------------------------------------------
def _to_plain(obj):
    if isinstance(obj, dict):
        return {str(k): _to_plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_to_plain(v) for v in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    if obj is None or isinstance(obj, (bool, int, float, str)):
        return obj
    return repr(obj)


def write_yaml(path: Path, data) -> None:
    write_file(Path(path), yaml.safe_dump(_to_plain(data), sort_keys=False))


def write_json(path: Path, data) -> None:
    write_file(Path(path), json.dumps(_to_plain(data), indent=2) + "\n")


def _save_atomic(save_fn, path: Path) -> None:
    """``save_fn(tmp)`` then rename, so a killed run never leaves a half-written file under ``path``."""
    path = Path(path)
    tmp = path.with_name(f"{path.stem}.tmp{os.getpid()}{path.suffix}")
    save_fn(str(tmp))
    os.replace(tmp, path)


def _version(dist: str) -> str | None:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


def provenance(seed: int) -> dict:
    import crane_rl

    commit, dirty = git_state()
    return {
        "package": "crane-rl",
        "version": crane_rl.__version__,
        "git_commit": commit,
        "git_dirty": dirty,
        "seed": seed,
        "timestamp": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "command": sys.argv,
        "python": platform.python_version(),
        "platform": platform.platform(),
        "libraries": {
            name: _version(dist)
            for name, dist in [
                ("torch", "torch"),
                ("stable_baselines3", "stable-baselines3"),
                ("gymnasium", "gymnasium"),
                ("pybullet", "pybullet"),
                ("numpy", "numpy"),
            ]
        },
    }


# ----------------------------------------------------------------------------------------------
# Callbacks
# ----------------------------------------------------------------------------------------------
def _callbacks_module():
    from stable_baselines3.common.callbacks import BaseCallback, EvalCallback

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
        def __init__(self, path: Path):
            super().__init__(0)
            self.path = Path(path)

        def _on_step(self) -> bool:
            vn = self.model.get_vec_normalize_env()
            if vn is not None:
                self.path.parent.mkdir(parents=True, exist_ok=True)
                _save_atomic(vn.save, self.path)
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

    return AtomicCheckpoint, SaveVecNormalize, ScenarioEval


def save_checkpoint(model, path: Path) -> Path:
    """Write ``model_{T}_steps.zip`` (+ VecNormalize, + replay buffer with older buffers removed)."""
    path = Path(path)
    path.mkdir(parents=True, exist_ok=True)
    steps = model.num_timesteps
    vn = model.get_vec_normalize_env()
    if vn is not None:
        _save_atomic(vn.save, path / f"vecnormalize_{steps}_steps.pkl")
    if getattr(model, "replay_buffer", None) is not None:
        buffer = path / f"replay_buffer_{steps}_steps.pkl"
        _save_atomic(model.save_replay_buffer, buffer)
    zip_path = path / f"model_{steps}_steps.zip"
    _save_atomic(model.save, zip_path)
    if getattr(model, "replay_buffer", None) is not None:
        for old in path.glob("replay_buffer_*_steps.pkl"):
            if old != buffer:
                old.unlink(missing_ok=True)
    return zip_path


def latest_checkpoint(run_dir: Path) -> tuple[int, Path] | None:
    found = [
        (int(m.group(1)), p)
        for p in (Path(run_dir) / "checkpoints").glob("model_*_steps.zip")
        if (m := CHECKPOINT_RE.match(p.name))
    ]
    return max(found) if found else None


# ----------------------------------------------------------------------------------------------
# Training
# ----------------------------------------------------------------------------------------------
@dataclass
class TrainResult:
    model: Any
    vec_normalize: Any  # the training VecNormalize (closed envs; its statistics stay usable) or None
    run_dir: Path
    num_timesteps: int
    steps_per_s: float


def default_run_dir(algo: str, env_id: str, seed: int, residual: bool) -> Path:
    env_name = env_id.split("/")[-1].replace(":", "-")
    return Path("runs") / f"{algo}{'-residual' if residual else ''}" / env_name / f"seed{seed}"


def _parse_env_kwargs(text: str | None) -> dict:
    if not text:
        return {}
    try:
        value = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f"--env-kwargs must be a JSON object: {exc}") from None
    if not isinstance(value, dict):
        raise ValueError(f"--env-kwargs must be a JSON object, got {text!r}")
    return value


def _cli_record(args: argparse.Namespace) -> dict:
    return {k: v for k, v in vars(args).items() if k != "func"}


def train(args: argparse.Namespace | list[str]) -> TrainResult:
    """Run (or resume) one training run; returns the in-memory model. ``args``: parsed or argv."""
    if not isinstance(args, argparse.Namespace):
        args = build_parser().parse_args(list(args))
    import torch

    torch.set_num_threads(1)
    algo = args.algo
    cls = _algo_class(algo)
    _check_env_id(args.env)
    env_kwargs = _parse_env_kwargs(args.env_kwargs)
    residual = {"base": args.residual_base, "scale": float(args.residual_scale)} if args.residual else None
    run_dir = Path(args.run_dir) if args.run_dir else default_run_dir(algo, args.env, args.seed, args.residual)
    config_path = run_dir / "config.yaml"

    if args.resume:
        found = latest_checkpoint(run_dir)
        if found is None or not config_path.exists():
            raise FileNotFoundError(
                f"--resume: no checkpoint in {run_dir / 'checkpoints'} (or no config.yaml); "
                "start the run without --resume"
            )
        stored = yaml.safe_load(config_path.read_text())
        for key, mine in (
            ("algo", algo),
            ("env_id", args.env),
            ("seed", args.seed),
            ("residual", residual),
            ("env_kwargs", env_kwargs),
        ):
            if stored.get(key) != mine:
                raise ValueError(
                    f"--resume: {key} {mine!r} differs from the run's {stored.get(key)!r} in {config_path}"
                )
        hp = dict(stored["hyperparams"])
        if args.hyperparams or args.params:
            given = load_hyperparams(algo, args.env, args.hyperparams, _parse_params(args.params))
            if any(given.get(k) != hp.get(k) for k in set(given) | set(hp) if k not in ("n_timesteps", "n_envs")):
                print(
                    f"crane-rl train: --resume uses the run's stored hyperparameters ({config_path}); "
                    "the different --hyperparams/--params are ignored",
                    file=sys.stderr,
                )
        validate_hyperparams(algo, hp, where=str(config_path))
    else:
        if config_path.exists():
            raise ValueError(
                f"{run_dir} already holds a run (config.yaml); pass --resume to continue it, "
                "or choose another --run-dir"
            )
        hp = load_hyperparams(algo, args.env, args.hyperparams, _parse_params(args.params))
    if args.timesteps is not None:
        hp["n_timesteps"] = int(args.timesteps)
    if args.n_envs is not None and not args.resume:
        hp["n_envs"] = int(args.n_envs)
    res = resolve_hyperparams(algo, hp)
    every_eval = args.eval_freq or max(res.n_timesteps // 10, 1)
    every_ckpt = args.checkpoint_freq or max(res.n_timesteps // 10, 1)
    scenarios = eval_scenarios(args.env, args.eval_episodes)

    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    venv = _make_vec_env(args.env, env_kwargs, residual, res.n_envs, args.vec_env)
    eval_env = None
    try:
        if res.normalize is not None:
            if args.resume:
                vn_path = found[1].with_name(f"vecnormalize_{found[0]}_steps.pkl")
                if not vn_path.exists():
                    raise FileNotFoundError(f"--resume: {vn_path} is missing")
                venv = VecNormalize.load(str(vn_path), venv)
                venv.training = True
            else:
                venv = VecNormalize(venv, **res.normalize)
        if scenarios and every_eval > 0:
            eval_env = DummyVecEnv([partial(make_env, args.env, env_kwargs, residual, scenarios)])
            if res.normalize is not None:
                obs_kwargs = {k: v for k, v in res.normalize.items() if k not in ("training", "norm_reward")}
                eval_env = VecNormalize(eval_env, training=False, norm_reward=False, **obs_kwargs)

        tb_dir = str(run_dir / "tb")
        run_dir.mkdir(parents=True, exist_ok=True)
        if args.resume:
            model = cls.load(str(found[1]), env=venv, device="cpu", tensorboard_log=tb_dir, verbose=args.verbose)
            if getattr(model, "replay_buffer", None) is not None:
                buffer = found[1].with_name(f"replay_buffer_{found[0]}_steps.pkl")
                if not buffer.exists():
                    raise FileNotFoundError(f"--resume: {buffer} is missing")
                model.load_replay_buffer(str(buffer))
            model.set_random_seed(args.seed + model.num_timesteps)  # fresh episodes, reproducibly
        else:
            model = cls(
                res.policy,
                venv,
                seed=args.seed,
                tensorboard_log=tb_dir,
                verbose=args.verbose,
                device="cpu",
                **res.model_kwargs,
            )
            if residual:
                from crane_rl.baselines.residual import zero_init_residual

                zero_init_residual(model)
        start_steps = model.num_timesteps

        config = {
            "algo": algo,
            "env_id": args.env,
            "seed": args.seed,
            "residual": residual,
            "env_kwargs": env_kwargs,
            "hyperparams": hp,
            "resolved": {
                "n_timesteps": res.n_timesteps,
                "n_envs": res.n_envs,
                "policy": res.policy,
                "vec_normalize": res.normalize,
                "model_kwargs": res.model_kwargs,
            },
            "eval": {"every": every_eval, "scenarios": scenarios},
            "checkpoint_every": every_ckpt,
            "cli": _cli_record(args),
        }
        write_yaml(config_path, config)
        prov_path = run_dir / "provenance.json"
        prov = provenance(args.seed)
        if args.resume and prov_path.exists():
            old = json.loads(prov_path.read_text())
            prov = {**old, "resumes": old.get("resumes", []) + [{**prov, "from_timesteps": start_steps}]}
        write_json(prov_path, prov)

        AtomicCheckpoint, SaveVecNormalize, ScenarioEval = _callbacks_module()
        callbacks = [AtomicCheckpoint(every_ckpt, run_dir / "checkpoints")]
        if eval_env is not None:
            callbacks.append(
                ScenarioEval(
                    eval_env,
                    every_eval,
                    previous=(run_dir / "evaluations.npz") if args.resume else None,
                    n_eval_episodes=len(scenarios),
                    log_path=str(run_dir),
                    best_model_save_path=str(run_dir / "best"),
                    callback_on_new_best=SaveVecNormalize(run_dir / "best" / "vecnormalize.pkl"),
                    deterministic=True,
                    verbose=args.verbose,
                )
            )

        remaining = res.n_timesteps - start_steps
        t0 = time.perf_counter()
        if remaining > 0:
            model.learn(
                total_timesteps=remaining,
                callback=callbacks,
                progress_bar=args.progress,
                reset_num_timesteps=not args.resume,
                tb_log_name=algo,
            )
        elif args.verbose:
            print(f"crane-rl train: {run_dir} is already at {start_steps} >= {res.n_timesteps} timesteps")
        wall = time.perf_counter() - t0
        steps_per_s = (model.num_timesteps - start_steps) / wall if wall > 0 else float("nan")

        _save_atomic(model.save, run_dir / "model.zip")
        vn = model.get_vec_normalize_env()
        if vn is not None:
            _save_atomic(vn.save, run_dir / "vecnormalize.pkl")
        latest = latest_checkpoint(run_dir)
        if latest is None or latest[0] != model.num_timesteps:
            save_checkpoint(model, run_dir / "checkpoints")
        prov = json.loads(prov_path.read_text())
        segment = {
            "from_timesteps": start_steps,
            "to_timesteps": model.num_timesteps,
            "wall_s": round(wall, 2),
            "env_steps_per_s": round(steps_per_s, 1),
            "finished": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        }
        prov["training"] = prov.get("training", []) + [segment]
        write_json(prov_path, prov)
        if args.export_weights:
            from crane_rl.baselines.safe_model import export_model

            export_model(
                model,
                vn,
                config,
                args.export_weights,
                overwrite=True,
                source={
                    "model_file": "model.zip",
                    "num_timesteps": model.num_timesteps,
                    "seed": args.seed,
                    "env_kwargs": env_kwargs,
                    "hyperparams": hp,
                    **{k: prov.get(k) for k in ("version", "git_commit", "git_dirty", "libraries", "timestamp")},
                },
            )
    finally:
        venv.close()
        if eval_env is not None:
            eval_env.close()
    if args.verbose:
        print(
            f"crane-rl train: {model.num_timesteps} timesteps, {steps_per_s:.0f} env steps/s; wrote {run_dir}"
            + (f" and the weights-only {args.export_weights}" if args.export_weights else "")
        )
    return TrainResult(model, vn, run_dir, model.num_timesteps, steps_per_s)


# ----------------------------------------------------------------------------------------------
# Loading
# ----------------------------------------------------------------------------------------------
class TrainedPolicy:
    """A trained SB3 model as a policy on RAW observations (VecNormalize applied in eval mode)."""

    def __init__(self, model, vec_normalize=None, config: dict | None = None, path: Path | None = None):
        self.model = model
        self.vec_normalize = vec_normalize
        self.config = config or {}
        self.path = path
        if vec_normalize is not None:
            vec_normalize.training = False
            vec_normalize.norm_reward = False

    def normalize(self, obs) -> np.ndarray:
        obs = np.asarray(obs, dtype=np.float32)
        return obs if self.vec_normalize is None else self.vec_normalize.normalize_obs(obs)

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        return self.model.predict(
            self.normalize(obs), state=state, episode_start=episode_start, deterministic=deterministic
        )


def _find_run_files(path: Path) -> tuple[Path, Path | None, Path | None]:
    """(model zip, vecnormalize pkl or None, config.yaml or None) for a run dir or a model file."""
    path = Path(path)
    if path.is_dir():
        model_path = path / "model.zip"
        if not model_path.exists() and (path / "best_model.zip").exists():
            model_path = path / "best_model.zip"
    else:
        model_path = path if path.suffix == ".zip" or path.exists() else path.with_suffix(".zip")
    if not model_path.exists():
        raise FileNotFoundError(f"no trained model at {path} (expected a run folder with model.zip, or a .zip)")
    m = CHECKPOINT_RE.match(model_path.name)
    vn = model_path.with_name(f"vecnormalize_{m.group(1)}_steps.pkl" if m else "vecnormalize.pkl")
    config = next(
        (d / "config.yaml" for d in (model_path.parent, model_path.parent.parent) if (d / "config.yaml").exists()), None
    )
    return model_path, (vn if vn.exists() else None), config


def load_run_files(path: str | os.PathLike, device: str = "cpu"):
    """(SB3 model, VecNormalize or None, config dict, model path) of a run or model zip. UNPICKLES: trusted only."""
    model_path, vn_path, config_path = _find_run_files(Path(path))
    config = yaml.safe_load(config_path.read_text()) if config_path else {}
    algos = [config["algo"]] if config.get("algo") in ALGOS else list(ALGOS)
    errors = []
    model = None
    for algo in algos:
        try:
            model = _algo_class(algo).load(str(model_path), device=device)
            break
        except Exception as exc:  # noqa: BLE001 - try the next algorithm
            errors.append(f"{algo}: {exc}")
    if model is None:
        raise ValueError(f"cannot load {model_path} as any of {algos}: {errors}")
    wants_norm = (config.get("resolved") or {}).get("vec_normalize", True) is not None
    vec_normalize = None
    if vn_path is not None:
        with open(vn_path, "rb") as fh:
            vec_normalize = pickle.load(fh)
    elif config and wants_norm:
        raise FileNotFoundError(
            f"{model_path} was trained with VecNormalize but its statistics "
            f"({model_path.with_name('vecnormalize.pkl').name}) are missing"
        )
    return model, vec_normalize, config, model_path


def load_trained(path: str | os.PathLike, env=None, device: str = "cpu"):
    """Reload a trained model with its normalisation as a policy on RAW observations.

    TRUSTED FILES ONLY: this unpickles ``model.zip`` (SB3's cloudpickle data) and
    ``vecnormalize.pkl``, and unpickling can run arbitrary code. Use it for your own runs;
    ``make_policy`` / ``crane-rl evaluate`` call it only with ``allow_pickle=True`` /
    ``--allow-pickle``. Models from others come as weights-only folders
    (:func:`crane_rl.baselines.safe_model.load_weights`, made by ``crane-rl export-weights``).

    ``path``: a run folder (``model.zip``), its ``best/`` folder, a checkpoint or any model zip
    (``vecnormalize*.pkl`` next to it is used). For a residual run the result composes the base
    policy (built for ``env``) and the residual: ``clip(a_base + scale * a_residual)``.
    """
    model, vec_normalize, config, model_path = load_run_files(path, device)
    if env is not None and model.observation_space.shape != env.observation_space.shape:
        raise ValueError(
            f"{model_path} expects observations of shape {model.observation_space.shape}, "
            f"the env gives {env.observation_space.shape}"
        )
    policy = TrainedPolicy(model, vec_normalize, config, model_path)
    residual = config.get("residual")
    if residual:
        if env is None:
            raise ValueError(
                f"{model_path} is a residual policy on {residual['base']!r}; pass the env to build its base policy"
            )
        from crane_rl.baselines.residual import ResidualPolicy

        base = make_base_policy(residual["base"], env)
        return ResidualPolicy(base, policy, residual["scale"], env.action_space.low, env.action_space.high)
    return policy


# ----------------------------------------------------------------------------------------------
# CLI
# ----------------------------------------------------------------------------------------------
def _configure(p: argparse.ArgumentParser) -> argparse.ArgumentParser:
    p.add_argument("--algo", required=True, choices=ALGOS)
    p.add_argument("--env", required=True, help="env id, e.g. crane_rl/ShipCrane-v0")
    p.add_argument("--seed", type=int, required=True)
    p.add_argument(
        "--residual", action="store_true", help="learn a residual on top of a base policy: clip(a_base + scale * a)"
    )
    p.add_argument("--residual-base", default="dpf", help="base policy name for make_policy (default: dpf)")
    p.add_argument("--residual-scale", type=float, default=0.5, help="residual scale (default: 0.5)")
    p.add_argument("--timesteps", type=int, help="total env steps (default: the YAML's n_timesteps)")
    p.add_argument("--n-envs", type=int, help="parallel envs (default: the YAML's n_envs)")
    p.add_argument(
        "--vec-env",
        choices=("subproc", "dummy"),
        default="subproc",
        help="n_envs > 1: one subprocess per env (default) or all in this process",
    )
    p.add_argument("--run-dir", help="run folder (default: runs/{algo}[-residual]/{env-name}/seed{N})")
    p.add_argument("--resume", action="store_true", help="continue from the latest checkpoint in the run folder")
    p.add_argument("--hyperparams", help="rl-zoo3-style YAML (default: the packaged configs/hyperparams/{algo}.yaml)")
    p.add_argument("--params", nargs="+", metavar="KEY=VALUE", help="override hyperparameters (values in YAML)")
    p.add_argument("--env-kwargs", help="JSON object of env keyword arguments, e.g. '{\"episode_s\": 2.0}'")
    p.add_argument("--eval-episodes", type=int, default=10, help="validation episodes per evaluation (0: none)")
    p.add_argument("--eval-freq", type=int, help="evaluate every N env steps (default: n_timesteps / 10)")
    p.add_argument("--checkpoint-freq", type=int, help="checkpoint every N env steps (default: n_timesteps / 10)")
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=False, help="progress bar")
    p.add_argument(
        "--export-weights",
        metavar="DIR",
        help="also write the final model as a weights-only folder (safe to share; see crane-rl export-weights)",
    )
    p.add_argument("--verbose", type=int, default=1)
    p.set_defaults(func=_run)
    return p


def _run(args: argparse.Namespace) -> int:
    train(args)
    return 0


def add_train_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``train`` on a ``parser.add_subparsers()`` object (``set_defaults(func=...)`` -> int)."""
    p = subparsers.add_parser(
        "train",
        help="train PPO/SAC (optionally residual on DPF) with Stable-Baselines3",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    return _configure(p)


def build_parser() -> argparse.ArgumentParser:
    return _configure(
        argparse.ArgumentParser(
            prog="crane-rl train", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
        )
    )

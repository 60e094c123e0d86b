"""``crane-rl bc DATASET --out DIR``: behaviour cloning of a Minari dataset into a PPO-architecture policy.

Why: an offline baseline for the leaderboard, and the sanity check of the learned entries' network
(issue 15): cloned from DPF's own actions, a network of the PPO entries' architecture must score
close to DPF's 1.0, or the network, its observation normalisation or its inputs are what limits
the learned agents.

The network is the one ``crane-rl train --algo ppo`` builds for the dataset's env id: SB3's PPO
``MlpPolicy`` with ``configs/hyperparams/ppo.yaml``'s ``policy_kwargs`` (``net_arch=[64, 64]``,
tanh, orthogonal init), behind VecNormalize's observation normalisation
``clip((obs - mean) / sqrt(var + epsilon), -clip_obs, clip_obs)`` whose ``mean`` and ``var`` are
the dataset's observations' (the statistics VecNormalize's running estimate converges to on that
distribution; ``clip_obs`` and ``epsilon`` from the same entry's ``normalize`` settings, else
VecNormalize's defaults). Its deterministic action, the Gaussian's mean, is fitted to the
dataset's actions by mean squared error (Adam, shuffled minibatches, learning rate decayed linearly
to zero); the value head is left as initialised (``predict`` never uses it). The last
``--val-fraction`` of the episodes is held out, and its MSE reported, so that a poor clone can be
told apart from a poor fit.

``DATASET`` is a folder written by ``crane-rl dataset`` (one Minari dataset under it) or a Minari
dataset's ``data/`` folder. ``DIR`` receives a weights-only model (:mod:`crane_rl.baselines.safe_model`:
``policy.pt``, ``normalization.json``, ``model.json``, checked to act as the trained network does),
which ``crane-rl evaluate DIR --suite ...`` scores without unpickling anything; ``model.json``'s
``source`` records the dataset, the fit's settings and its train and validation MSE. A non-empty
``DIR`` is refused (before training) unless ``--force``.
"""

from __future__ import annotations

import argparse
import os
from dataclasses import asdict, dataclass
from pathlib import Path

import gymnasium as gym
import numpy as np

from crane_rl.baselines.hyperparams import algo_class, load_hyperparams, resolve_hyperparams
from crane_rl.baselines.safe_model import check_export_target, export_model
from crane_rl.util.checks import int_at_least
from crane_rl.util.commands import add_command

__all__ = ["BCConfig", "BCResult", "add_bc_parser", "load_transitions", "train_bc"]


@dataclass(frozen=True)
class BCConfig:
    """The fit's settings (the CLI's flags)."""

    seed: int = 0
    epochs: int = 30
    batch_size: int = 256
    learning_rate: float = 1e-3
    val_fraction: float = 0.1

    def __post_init__(self) -> None:
        if self.epochs < 1 or self.batch_size < 1:
            raise ValueError(f"epochs and batch_size must be >= 1, got {self.epochs} and {self.batch_size}")
        if not self.learning_rate > 0:
            raise ValueError(f"learning_rate must be positive, got {self.learning_rate}")
        if not 0.0 <= self.val_fraction < 1.0:
            raise ValueError(f"val_fraction must be in [0, 1), got {self.val_fraction}")


@dataclass
class BCResult:
    out_dir: Path
    env_id: str
    n_train: int
    n_val: int
    train_mse: float
    val_mse: float | None


def _data_path(dataset: Path) -> Path:
    """The Minari ``data/`` folder of ``dataset`` (itself, or the one dataset a crane-rl dataset folder holds)."""
    if (dataset / "metadata.json").is_file():
        return dataset
    found = sorted(p.parent for p in dataset.rglob("data/metadata.json")) if dataset.is_dir() else []
    if len(found) != 1:
        raise ValueError(
            f"{dataset}: expected a folder written by `crane-rl dataset` (one Minari dataset) or a Minari "
            f"dataset's data/ folder; found {len(found)} datasets there"
        )
    return found[0]


def load_transitions(dataset: str | os.PathLike):
    """``(env id, per-episode observations, per-episode actions, crane-rl metadata)`` of a Minari dataset.

    Observations are those the actions were taken on (the final observation of each episode is
    dropped).
    """
    try:
        import minari
    except ImportError:
        raise ValueError('Minari is not installed: pip install "crane-rl[data]"') from None
    data = minari.MinariDataset(_data_path(Path(dataset)))
    env_spec = data.spec.env_spec
    if env_spec is None:
        raise ValueError(f"{dataset}: the dataset names no env (Minari metadata env_spec); cannot pick the network")
    observations, actions = [], []
    for episode in data.iterate_episodes():
        observations.append(np.asarray(episode.observations[:-1], dtype=np.float32))
        actions.append(np.asarray(episode.actions, dtype=np.float32))
    if not observations:
        raise ValueError(f"{dataset}: the dataset holds no episodes")
    return env_spec.id, observations, actions, dict(data.storage.metadata.get("crane_rl") or {})


def _split(n_episodes: int, val_fraction: float) -> int:
    """Episodes used for training: all but the last ``val_fraction`` (at least one trains)."""
    return max(1, n_episodes - int(round(n_episodes * val_fraction)))


def _ppo_model(env_id: str, seed: int):
    """The PPO model ``crane-rl train --algo ppo`` would build for ``env_id`` and its VecNormalize (not stepped)."""
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    resolved = resolve_hyperparams("ppo", load_hyperparams("ppo", env_id))
    venv = DummyVecEnv([lambda: gym.make(env_id)])
    norm = {k: v for k, v in (resolved.normalize or {}).items() if k in ("clip_obs", "epsilon")}
    vec_normalize = VecNormalize(venv, training=False, norm_obs=True, norm_reward=False, **norm)
    model = algo_class("ppo")(
        resolved.policy, vec_normalize, seed=seed, device="cpu", verbose=0, **resolved.model_kwargs
    )
    return model, vec_normalize


def _fit(policy, x_train, y_train, x_val, y_val, config: BCConfig) -> tuple[float, float | None]:
    """Adam on the MSE of the policy's deterministic action; returns (train MSE, validation MSE) after the fit."""
    import torch

    policy.set_training_mode(True)
    params = [p for name, p in policy.named_parameters() if not name.startswith("value_net")]
    optimizer = torch.optim.Adam(params, lr=config.learning_rate)
    steps_per_epoch = -(-len(x_train) // config.batch_size)
    total = config.epochs * steps_per_epoch
    scheduler = torch.optim.lr_scheduler.LambdaLR(optimizer, lambda step: 1.0 - step / total)
    rng = np.random.default_rng(config.seed)
    xt, yt = torch.as_tensor(x_train), torch.as_tensor(y_train)
    for _ in range(config.epochs):
        order = torch.as_tensor(rng.permutation(len(xt)))
        for start in range(0, len(xt), config.batch_size):
            batch = order[start : start + config.batch_size]
            loss = torch.mean((policy.get_distribution(xt[batch]).mode() - yt[batch]) ** 2)
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            scheduler.step()
    policy.set_training_mode(False)

    def mse(x, y) -> float:
        with torch.no_grad():
            return float(torch.mean((policy.get_distribution(torch.as_tensor(x)).mode() - torch.as_tensor(y)) ** 2))

    return mse(x_train, y_train), (mse(x_val, y_val) if len(x_val) else None)


def train_bc(
    dataset: str | os.PathLike, out_dir: str | os.PathLike, config: BCConfig = BCConfig(), *, force: bool = False
) -> BCResult:
    """Clone ``dataset``'s actions into a weights-only PPO-architecture model in ``out_dir`` (module docstring)."""
    import torch

    check_export_target(Path(out_dir), overwrite=force)
    env_id, observations, actions, origin = load_transitions(dataset)
    n_train = _split(len(observations), config.val_fraction)
    obs_train, act_train = np.concatenate(observations[:n_train]), np.concatenate(actions[:n_train])
    obs_val = np.concatenate(observations[n_train:]) if n_train < len(observations) else obs_train[:0]
    act_val = np.concatenate(actions[n_train:]) if n_train < len(actions) else act_train[:0]

    model, vec_normalize = _ppo_model(env_id, config.seed)
    if model.observation_space.shape != obs_train.shape[1:] or model.action_space.shape != act_train.shape[1:]:
        raise ValueError(
            f"{dataset}: observations {obs_train.shape[1:]} / actions {act_train.shape[1:]} do not fit {env_id}'s "
            f"{model.observation_space.shape} / {model.action_space.shape}"
        )
    vec_normalize.obs_rms.mean = obs_train.astype(np.float64).mean(axis=0)
    vec_normalize.obs_rms.var = obs_train.astype(np.float64).var(axis=0)
    vec_normalize.obs_rms.count = float(len(obs_train))
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(config.seed)
        train_mse, val_mse = _fit(
            model.policy,
            vec_normalize.normalize_obs(obs_train),
            act_train,
            vec_normalize.normalize_obs(obs_val),
            act_val,
            config,
        )
    source = {
        "trainer": "crane-rl bc",
        "dataset": str(dataset),
        "dataset_origin": {k: origin.get(k) for k in ("dataset_id", "suite", "policy", "n_episodes", "n_steps")},
        "bc": asdict(config),
        "n_train": int(len(obs_train)),
        "n_val": int(len(obs_val)),
        "train_mse": train_mse,
        "val_mse": val_mse,
    }
    config_record = {"algo": "ppo", "env_id": env_id, "residual": None}
    out = export_model(model, vec_normalize, config_record, out_dir, source=source, overwrite=force)
    model.get_env().close()
    return BCResult(out, env_id, len(obs_train), len(obs_val), train_mse, val_mse)


# ----------------------------------------------------------------------------- CLI


def _run_cli(args: argparse.Namespace) -> int:
    config = BCConfig(
        seed=args.seed,
        epochs=args.epochs,
        batch_size=args.batch_size,
        learning_rate=args.lr,
        val_fraction=args.val_fraction,
    )
    result = train_bc(args.dataset, args.out, config, force=args.force)
    val = "none held out" if result.val_mse is None else f"{result.val_mse:.3g} on {result.n_val} held-out steps"
    print(
        f"wrote {result.out_dir}/ (PPO architecture for {result.env_id}): action MSE {result.train_mse:.3g} on "
        f"{result.n_train} training steps, {val}"
    )
    print(f"evaluate it with: crane-rl evaluate {result.out_dir} --suite <crane>_v1_test")
    return 0


def add_bc_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``crane-rl bc`` (``set_defaults(func=...)``; the func returns an exit code)."""
    p = add_command(
        subparsers,
        "bc",
        help="behaviour cloning of a Minari dataset (weights-only PPO-architecture model)",
        doc=__doc__,
    )
    p.add_argument("dataset", help="a folder written by crane-rl dataset, or a Minari dataset's data/ folder")
    p.add_argument(
        "--out", required=True, help="output folder of the weights-only model, e.g. my_models/bc/tower/seed0"
    )
    p.add_argument("--seed", type=int_at_least(0), default=0, help="torch initialisation and minibatch order")
    p.add_argument("--epochs", type=int_at_least(1), default=BCConfig.epochs)
    p.add_argument("--batch-size", type=int_at_least(1), default=BCConfig.batch_size)
    p.add_argument(
        "--lr", type=float, default=BCConfig.learning_rate, help="Adam's initial learning rate (decayed linearly to 0)"
    )
    p.add_argument(
        "--val-fraction", type=float, default=BCConfig.val_fraction, help="last fraction of the episodes held out"
    )
    p.add_argument("--force", action="store_true", help="write into a non-empty --out")
    p.set_defaults(func=_run_cli, error_note="nothing was written")
    return p

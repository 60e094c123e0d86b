"""The files of a training run folder: resolved config, provenance, checkpoints, atomic saves.

Every file is written to a temporary name and renamed into place, so a killed run never leaves a
half-written file; the newest ``checkpoints/model_{T}_steps.zip`` always has complete companions
(``vecnormalize_{T}_steps.pkl``, and for SAC ``replay_buffer_{T}_steps.pkl``; the two latest
buffers are kept, so a resume can fall back to the previous checkpoint when the latest is corrupt).
"""

from __future__ import annotations

import json
import os
import re
import shutil
from pathlib import Path

import numpy as np
import yaml

import crane_rl
from crane_rl.util.atomic import write_file
from crane_rl.util.provenance import provenance as shared_provenance

__all__ = [
    "CHECKPOINT_RE",
    "checkpoints",
    "clear_run_folder",
    "default_run_dir",
    "latest_checkpoint",
    "provenance",
    "save_atomic",
    "save_checkpoint",
    "write_json",
    "write_yaml",
]

CHECKPOINT_RE = re.compile(r"^model_(\d+)_steps\.zip$")
_BUFFER_RE = re.compile(r"^replay_buffer_(\d+)_steps\.pkl$")


def default_run_dir(algo: str, env_id: str, seed: int, residual: bool) -> Path:
    """``runs/{algo}[-residual]/{env-name}/seed{N}``."""
    env_name = env_id.split("/")[-1].replace(":", "-")
    return Path("runs") / f"{algo}{'-residual' if residual else ''}" / env_name / f"seed{seed}"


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


def save_atomic(save_fn, path: Path) -> None:
    """``save_fn(tmp)`` then rename, so a killed run never leaves a half-written file under ``path``."""
    path = Path(path)
    tmp = path.with_name(f"{path.stem}.tmp{os.getpid()}{path.suffix}")
    save_fn(str(tmp))
    os.replace(tmp, path)


def provenance(seed: int) -> dict:
    """A training run's provenance.json: the shared record (:func:`crane_rl.util.provenance.provenance`)
    with the run's seed, plus ``version``, the key the run folders and model.json's ``source`` have
    always named the package version by."""
    return {**shared_provenance(seed=seed), "version": crane_rl.__version__}


def save_checkpoint(model, path: Path) -> Path:
    """Write ``model_{T}_steps.zip`` (+ VecNormalize, + replay buffer; buffers older than the
    previous checkpoint's are removed)."""
    path = Path(path)
    path.mkdir(parents=True, exist_ok=True)
    steps = model.num_timesteps
    vn = model.get_vec_normalize_env()
    if vn is not None:
        save_atomic(vn.save, path / f"vecnormalize_{steps}_steps.pkl")
    if getattr(model, "replay_buffer", None) is not None:
        buffer = path / f"replay_buffer_{steps}_steps.pkl"
        save_atomic(model.save_replay_buffer, buffer)
    zip_path = path / f"model_{steps}_steps.zip"
    save_atomic(model.save, zip_path)
    if getattr(model, "replay_buffer", None) is not None:
        buffers = sorted(
            ((int(m.group(1)), p) for p in path.glob("replay_buffer_*_steps.pkl") if (m := _BUFFER_RE.match(p.name))),
            reverse=True,
        )
        for _, old in buffers[2:]:
            old.unlink(missing_ok=True)
    return zip_path


def checkpoints(run_dir: Path) -> list[tuple[int, Path]]:
    """(timesteps, model zip) of every checkpoint in ``run_dir/checkpoints``, newest first."""
    found = [
        (int(m.group(1)), p)
        for p in (Path(run_dir) / "checkpoints").glob("model_*_steps.zip")
        if (m := CHECKPOINT_RE.match(p.name))
    ]
    return sorted(found, reverse=True)


def latest_checkpoint(run_dir: Path) -> tuple[int, Path] | None:
    """(timesteps, model zip) of the newest checkpoint in ``run_dir/checkpoints``, or None."""
    found = checkpoints(run_dir)
    return found[0] if found else None


def clear_run_folder(run_dir: Path, keep: tuple[str, ...] = ()) -> None:
    """Empty a run folder that began but never checkpointed (it cannot resume), keeping ``keep``:
    starting it again is then the same as starting it fresh, instead of a dead end."""
    for p in Path(run_dir).iterdir():
        if p.name in keep:
            continue
        if p.is_dir() and not p.is_symlink():
            shutil.rmtree(p)
        else:
            p.unlink()

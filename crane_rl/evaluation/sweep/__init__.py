"""``crane-rl sweep``: train and evaluate an algorithm x env x residual x seed grid.

``config`` reads and checks the YAML, ``jobs`` runs one job (train -> export -> evaluate),
``backends`` runs jobs in a local process pool or on Ray, ``driver`` runs a sweep and its summary,
``cli`` is the ``crane-rl sweep`` parser (its help is the full description of the config).
"""

from crane_rl.evaluation.sweep.backends import BACKENDS, connect_ray
from crane_rl.evaluation.sweep.cli import add_sweep_parser
from crane_rl.evaluation.sweep.config import (
    EVAL_KEYS,
    VALID_KEYS,
    SweepConfig,
    SweepError,
    load_sweep_config,
    packaged_sweeps,
)
from crane_rl.evaluation.sweep.driver import SweepResult, run_sweep, summary_table
from crane_rl.evaluation.sweep.jobs import job_specs, job_state, run_job, train_config

__all__ = [
    "BACKENDS",
    "EVAL_KEYS",
    "VALID_KEYS",
    "SweepConfig",
    "SweepError",
    "SweepResult",
    "add_sweep_parser",
    "connect_ray",
    "job_specs",
    "job_state",
    "load_sweep_config",
    "packaged_sweeps",
    "run_job",
    "run_sweep",
    "summary_table",
    "train_config",
]

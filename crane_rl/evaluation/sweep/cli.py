"""``crane-rl sweep CONFIG``: train and evaluate an algorithm x env x residual x seed grid.

Usage::

    crane-rl sweep CONFIG [--backend {local,ray}] [--workers N] [--address ADDR] [--cpus-per-job N]
                          [--connect-timeout S] [--seeds N [N ...]] [--dry-run]

``CONFIG`` is a YAML file, or the name of a packaged one (``configs/sweeps/<name>.yaml``, e.g.
``tiny``, ``example``)::

    name: my-sweep                  # [A-Za-z0-9_.-]; default: the file name
    out: runs/sweeps/my-sweep       # default runs/sweeps/<name> (relative to the current folder)
    algos: [ppo, sac]
    envs: [crane_rl/TowerCrane-v0]
    seeds: [0, 1]
    residual: [false]               # optional; [false, true] trains plain and residual-on-DPF runs
    timesteps: 128                  # optional; default: the hyperparameter file's n_timesteps
    train_args:                     # optional: any other TrainConfig field (`crane-rl train` flag
      env_kwargs: {episode_s: 2.0}  #   without the dashes): env_kwargs and params as mappings,
      eval_episodes: 0              #   eval_episodes, n_envs, vec_env, hyperparams, residual_base, ...
    algo_args:                      # optional: per-algorithm train_args, merged over train_args
      ppo: {params: {n_steps: 64, batch_size: 64}}
    eval:                           # optional (no eval: training only)
      suites: [tower_quick]         # each job is evaluated on the suites of its env
      episodes: null                # null: every scenario; N: the first N (a partial result)

Every key and value is checked before any job starts (unknown keys, algorithms, env ids, suites,
TrainConfig fields and hyperparameters, env kwargs), and so is the Ray address.

Each job (one algo, env, residual, seed) works in ``<out>/<algo>[-residual]/<env-name>/seed<N>/``::

    job.json        the job's spec and fingerprints (written when it starts)
    sweep.log       the job's printed output
    (crane-rl train's run folder: config.yaml, model.zip, checkpoints/, ...)
    weights/        the weights-only export, the policy that is evaluated
    train.json      training finished (timesteps, wall time)
    done.json       the job finished: timings and result paths (written atomically, last)
    failed.json     the last attempt failed or was interrupted: the exception text and traceback

and writes its evaluations to ``<out>/eval/<suite>/<algo>[-residual]-seed<N>.{csv,json}`` (the
leaderboard's layout: ``crane-rl leaderboard`` can read ``<out>/eval``). A second invocation skips
the jobs with ``done.json``, resumes interrupted training from its latest checkpoint, skips the
training of jobs whose training finished (``train.json``) and re-runs what is missing. A finished
job whose evaluation settings changed is re-evaluated (not retrained); a job whose training
settings changed is refused (choose a new ``out`` or delete its folder). ``--seeds`` runs only the
jobs of some of the config's seeds (a sweep split across machines or sessions); their folders are
the whole config's, so a later run of the whole config skips them.

Backends: ``local`` (default) runs the jobs in a ``ProcessPoolExecutor`` (``spawn``) of
``--workers`` processes (default 1). ``ray`` runs one Ray task per job (``num_cpus=--cpus-per-job``,
default 1) on the cluster at ``--address`` (default ``auto``: ``RAY_ADDRESS`` or the cluster started
by ``ray start``; ``local``: start a Ray instance in this process, with ``--workers`` CPUs if given;
``HOST:PORT`` or ``ray://HOST:PORT``); on a multi-node cluster every node needs crane-rl installed and
``out`` on a shared file system. Ray is the optional extra ``pip install 'crane-rl[ray]'``.

At the end a summary table is printed (and written to ``<out>/summary.json``); the exit code is 0
when every job is done, 1 when any failed, 130 when interrupted, 2 for bad input (nothing started).
"""

from __future__ import annotations

import argparse
import sys

from crane_rl.evaluation.sweep.backends import BACKENDS
from crane_rl.evaluation.sweep.config import packaged_sweeps
from crane_rl.evaluation.sweep.driver import run_sweep
from crane_rl.util.checks import int_at_least
from crane_rl.util.commands import add_command

__all__ = ["add_sweep_parser"]


def _run_cli(args: argparse.Namespace) -> int:
    try:
        result = run_sweep(
            args.config,
            backend=args.backend,
            workers=args.workers,
            address=args.address,
            cpus_per_job=args.cpus_per_job,
            connect_timeout=args.connect_timeout,
            dry_run=args.dry_run,
            seeds=args.seeds,
        )
    except KeyboardInterrupt:  # before any job started (while validating or connecting)
        print("crane-rl sweep: interrupted", file=sys.stderr)
        return 130
    return result.exit_code


def add_sweep_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``crane-rl sweep`` (``set_defaults(func=...)``; the func returns an exit code)."""
    p = add_command(
        subparsers, "sweep", help="train and evaluate an algo x env x seed grid", doc=__doc__, full_doc=True
    )
    p.add_argument("config", help=f"sweep YAML file, or a packaged sweep name ({', '.join(packaged_sweeps())})")
    p.add_argument(
        "--backend",
        choices=BACKENDS,
        default="local",
        help="local: a process pool (default); ray: one Ray task per job on --address",
    )
    p.add_argument(
        "--workers",
        type=int_at_least(1),
        default=None,
        help="local: parallel worker processes (default 1); ray: most jobs in flight (default: all; "
        "with --address local also the CPUs of the started instance)",
    )
    p.add_argument(
        "--address",
        default=None,
        help="--backend ray: 'auto' (default: RAY_ADDRESS or the `ray start` cluster), 'local' (start "
        "Ray here), HOST:PORT or ray://HOST:PORT",
    )
    p.add_argument("--cpus-per-job", type=int_at_least(1), default=1, help="Ray CPUs reserved per job (default 1)")
    p.add_argument(
        "--connect-timeout", type=float, default=15.0, help="seconds to wait for the Ray address to answer (default 15)"
    )
    p.add_argument(
        "--seeds", type=int, nargs="+", default=None, help="run only these of the config's seeds (default: all)"
    )
    p.add_argument("--dry-run", action="store_true", help="validate and list the jobs and their state; run nothing")
    p.set_defaults(func=_run_cli, error_note="no job was started")
    return p

"""``crane-rl tune``: Optuna hyperparameter studies of the learned agents, on the val suite and training draws only.

Usage::

    crane-rl tune --algo {ppo,sac} --env ID [--residual [--residual-base NAME] [--residual-scale S]]
                  [--action-repeat K | --base-action-repeat K]
                  [--trials N] [--timesteps T] [--n-envs N] [--vec-env {batched,dummy,subproc}]
                  [--eval-freq N] [--eval-episodes N] [--env-kwargs JSON] [--hyperparams FILE]
                  [--spaces FILE] [--seed N] [--objective {best,tail}] [--out DIR] [--storage URL]
                  [--study-name NAME] [--workers N] [--backend {local,ray}] [--address ADDR]
                  [--connect-timeout S] [--pruner-startup N] [--pruner-warmup-evals N] [--heartbeat S]
                  [--export-only]

Each trial is one short ``crane_rl.baselines.train`` run (``TrainConfig``: the flags above, v1-score
selection, the trial's hyperparameters in ``<out>/trials/<number>/hyperparams.yaml``) in
``<out>/trials/<number>/`` (its output in ``train.log``; ``checkpoints/`` is deleted when the trial
ends, ``best/`` and ``scores.csv`` stay). The objective, maximised, is the run's best IQM v1 score on
the env's val suite (0 = zero policy, 1 = DPF), over the validations ``ScoreEval`` runs every
``--eval-freq`` env steps *after the start*: the validation at step 0 scores the untrained policy,
which for a residual is its base, and counting it would put the base's score under every trial (a
residual that only loses would tie one that holds; the model selection never takes it either). It is
read from ``best/selection.json`` and checked against ``scores.csv`` and against the scores the trial
was told during training. ``--objective tail`` makes the value the mean of the validations from half
the budget on instead: the best validation ranks a recipe that peaks once and collapses (as short
PPO rollouts and fast SAC learning rates do here) above one that reaches a little less and holds it,
and a recipe is tuned to be trained longer. Every trial records both (``best_iqm_score``,
``objective_num_timesteps``: its best validation and its step). Studies made before the choice use
``best``; a study is never resumed with the other objective. The policies train on
the training sampler's draws; test, ood and robust suites are never touched.

Pruning: every validation after the start is reported to the trial (``trial.report(score, env_steps)``); Optuna's
MedianPruner (no pruning before ``--pruner-startup`` trials finished, nor before
``--pruner-warmup-evals`` x ``--eval-freq`` env steps of a trial) stops a trial whose best score so
far is below the median of the earlier trials' scores at the same step (``optuna.TrialPruned``, raised from ``train``'s ``on_score`` hook),
never at a validation at or past the budget: stopping there saves no training and would discard the
trial's value (studies before this rule pruned some trials at their last validation).
The sampler is TPE, seeded by ``--seed`` (also every trial's training seed). A fresh study's first
trial is its base entry, enqueued (``spaces.base_params``) where the space can give every one of its
values, so the study measures the recipe it tunes under its own objective; otherwise the command names
the value it cannot give. Where the space samples the hold (``action_repeat``), the base entry's is 1
(one decision per env step) unless ``--base-action-repeat K`` gives it.

Search spaces: ``configs/tune_spaces.yaml`` (packaged as ``crane_rl.configs``; ``--spaces FILE`` for
another), one section per algorithm; its header explains the format. Keys not sampled keep the
packaged entry's values (``configs/hyperparams/<algo>.yaml``, or ``--hyperparams FILE``).

Storage: an Optuna RDB storage, any SQLAlchemy URL (``--storage postgresql://USER:PASSWORD@HOST/DB``
lets several machines share one study); default ``sqlite:///<out>/study.db`` (embedded). Re-running
the same command resumes the study (``load_if_exists``) and runs trials until it holds at least ``--trials``
finished (complete + pruned) ones; a study created with other settings (algo, env, budget, spaces,
base hyperparameters, ...) is refused. Every process beats a heartbeat (``--heartbeat`` s) for its
running trial: a trial whose process was killed is failed once its heartbeat is 2 x ``--heartbeat``
old and re-queued once with the same parameters (Optuna's RetryHeartbeatStaleTrialCallback), so
it is never counted. Default ``--out``: ``runs/tune/<study-name>``, the study name
``<algo>[-residual[-<base>]]-<env-name>``.

Parallelism: ``--workers N`` processes, each running trials against the shared storage (local
``spawn`` processes; or, with ``--backend ray``, N Ray tasks of one CPU on the cluster at
``--address`` as ``crane-rl sweep`` connects to it: every node needs crane-rl, ``<out>`` on a
shared file system, and a storage all of them reach; prefer a PostgreSQL URL to SQLite there).
Each worker's sampler is seeded from ``--seed``, its index and the study's trial count, and lies
about running trials (TPE's constant liar), so workers do not repeat each other. A worker counts the
finished and running trials before it claims one, and the two steps are not one transaction: workers
that count at the same moment can each start a trial, so a study run by N workers can end with up to
N - 1 finished trials more than ``--trials`` (real trials, kept; Optuna's MaxTrialsCallback has the
same property).

Outputs (rewritten atomically after every trial; ``--export-only`` only rewrites them from the
storage): ``<out>/trials.csv`` (the study's trials), ``<out>/best.yaml`` (the best trial's
hyperparameters as an rl-zoo3 entry keyed by env id, in the format of
``configs/hyperparams/<algo>.yaml``: paste it there; ``n_timesteps`` is the packaged entry's, the
residual scale and the trial budget are in its header) and ``<out>/README.md`` (the command, the
trial counts, the best value and parameters). Exit code 0 when the study holds ``--trials``
finished trials, 1 when a worker stopped early (3 failed trials in a row), 2 for bad input.
"""

# The modules, one job each: ``spaces`` reads and checks the search spaces and draws a trial's
# hyperparameters, ``study`` holds a study's settings, storage, sampler and pruner, ``objective`` is
# one trial (a training run and its recorded best score), ``workers`` run trials in this process, a
# local pool or on Ray, ``outputs`` writes trials.csv, best.yaml and README.md, ``driver`` is
# ``run_tune``, ``cli`` the ``crane-rl tune`` parser (its help is the docstring above).

from crane_rl.evaluation.tune.cli import add_tune_agent_parser
from crane_rl.evaluation.tune.driver import TuneResult, run_tune
from crane_rl.evaluation.tune.objective import make_objective, recorded_best_score
from crane_rl.evaluation.tune.outputs import export_study
from crane_rl.evaluation.tune.spaces import fit_batch_size, load_spaces, merge_policy_kwargs, trial_hyperparams
from crane_rl.evaluation.tune.study import default_study_name, open_study, study_settings
from crane_rl.evaluation.tune.workers import run_worker

__all__ = [
    "TuneResult",
    "add_tune_agent_parser",
    "default_study_name",
    "export_study",
    "fit_batch_size",
    "load_spaces",
    "make_objective",
    "merge_policy_kwargs",
    "open_study",
    "recorded_best_score",
    "run_tune",
    "run_worker",
    "study_settings",
    "trial_hyperparams",
]

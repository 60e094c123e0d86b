"""Policies compared by the benchmark, and their training (imported as crane_rl.baselines).

Layout (each module imports only those above it in this list):

* ``policies``: the built-in reference policies (``POLICY_NAMES``: zero, dpf, dpf-tuned, dpf-unfiltered);
  ``residual``: residual control on top of a base policy
* ``hyperparams``: rl-zoo3 YAML hyperparameters;  ``runfiles``: a run folder's files and checkpoints
* ``training_envs``: training and validation envs;  ``callbacks``: SB3 callbacks (needs SB3)
* ``loading``: reloading your own (pickled) runs;  ``safe_model``: weights-only models
* ``factory``: ``make_policy`` (name or path -> policy);  ``bc``: behaviour cloning of a Minari dataset
* ``train_config``: ``TrainConfig``;  ``training``: ``train(config)``;  ``train_cli``: ``crane-rl train``

Importing this package needs neither torch nor Stable-Baselines3; training and loading models do.
"""

from crane_rl.baselines.factory import make_policy
from crane_rl.baselines.loading import load_trained
from crane_rl.baselines.policies import POLICY_NAMES, DPFPolicy, ZeroPolicy
from crane_rl.baselines.train_config import TrainConfig
from crane_rl.baselines.training import train

__all__ = ["POLICY_NAMES", "DPFPolicy", "TrainConfig", "ZeroPolicy", "load_trained", "make_policy", "train"]

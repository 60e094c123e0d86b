"""Probe (issue 15): residual PPO with the actor frozen for its first K updates (critic burn-in).

Residual RL starts from a good policy and an untrained critic, so the first updates follow noise;
"burning in" the critic with the actor frozen is the usual remedy (Silver et al., "Residual Policy
Learning", 2018). This probe tries it on TowerCrane-v1 without adding an option to the package:
it swaps ``AtomicCheckpoint`` (every run has one) for a subclass that sets ``requires_grad`` of the
actor's parameters (policy network, action head, log-std) off until K rollouts have been collected.
Everything else is ``crane-rl train``'s. Results: results/campaign/recipe_checks.md.

    python tools/probe_critic_warmup.py K BASE RUN_DIR TIMESTEPS [KEY=VALUE ...]

KEY=VALUE override PPO hyperparameters (values in YAML), as ``crane-rl train --params``.
"""

from __future__ import annotations

import sys

import yaml

from crane_rl.baselines import TrainConfig, train

#: the recipe of results/campaign/recipe_checks.md: 64 batched envs x 256 steps per update
PARAMS = {
    "n_steps": 256,
    "batch_size": 1024,
    "n_epochs": 5,
    "gamma": 0.995,
    "policy_kwargs": "dict(net_arch=[64, 64], log_std_init=-2.5)",
}
#: the reward closer to the v1 score: sway, a light tracking term, no effort term
REWARD = {"tracking_ref": 0.05, "w_track": 0.01, "w_effort": 0.0}


def frozen_actor_checkpoint(warmup_rollouts: int) -> type:
    """``AtomicCheckpoint`` that also keeps the actor frozen for the first ``warmup_rollouts`` rollouts."""
    import crane_rl.baselines.callbacks as callbacks  # SB3 underneath: imported only to train

    class FrozenActorCheckpoint(callbacks.AtomicCheckpoint):
        def _actor(self) -> list:
            policy = self.model.policy
            return [*policy.mlp_extractor.policy_net.parameters(), *policy.action_net.parameters(), policy.log_std]

        def _on_training_start(self) -> None:
            super()._on_training_start()
            self.rollouts = 0
            for p in self._actor():
                p.requires_grad_(warmup_rollouts == 0)

        def _on_rollout_end(self) -> None:  # runs before the update of this rollout
            super()._on_rollout_end()
            self.rollouts += 1
            if self.rollouts > warmup_rollouts:
                for p in self._actor():
                    p.requires_grad_(True)

    return FrozenActorCheckpoint


def main(argv: list[str]) -> None:
    warmup, base, run_dir, steps = int(argv[0]), argv[1], argv[2], int(argv[3])
    overrides = {k: yaml.safe_load(v) for k, v in (a.split("=", 1) for a in argv[4:])}
    import crane_rl.baselines.callbacks as callbacks

    plain = callbacks.AtomicCheckpoint
    callbacks.AtomicCheckpoint = frozen_actor_checkpoint(warmup)
    try:
        _train(base, run_dir, steps, overrides)
    finally:  # whatever else trains in this process (a test session) gets the library's class back
        callbacks.AtomicCheckpoint = plain


def _train(base: str, run_dir: str, steps: int, overrides: dict) -> None:
    train(
        TrainConfig(
            algo="ppo",
            env_id="crane_rl/TowerCrane-v1",
            seed=0,
            residual=True,
            residual_base=base,
            n_envs=64,
            vec_env="batched",
            timesteps=steps,
            eval_freq=100_000,
            checkpoint_freq=100_000,
            run_dir=run_dir,
            params={**PARAMS, **overrides},
            env_kwargs={"reward": REWARD},
        )
    )


if __name__ == "__main__":
    main(sys.argv[1:])

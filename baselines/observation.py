"""The controller's measurement read off an env's flat observation, for the reference policies.

DPF and the model-based references read the same named slices (``env.unwrapped.obs_index``); this
is the one place that maps them to a :class:`~crane_rl.control.law.DPFMeasurement`.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from crane_rl.control.law import DPFMeasurement

__all__ = ["measurement_fields", "measurement_from_observation"]


def measurement_from_observation(obs: np.ndarray, index: Mapping[str, slice], on_ship: bool) -> DPFMeasurement:
    """The drives, the operator's command, the cable and (on the ship) the MRU's pose, rate and
    acceleration of one raw observation; a land crane's platform is at rest."""
    return DPFMeasurement(
        operator_position=obs[index["operator_position"]],
        operator_rate=obs[index["operator_rate"]],
        drive_position=obs[index["drive_position"]],
        drive_rate=obs[index["drive_rate"]],
        cable_length=float(obs[index["cable_length"]][0]),
        platform_pose=obs[index["ship_pose"]] if on_ship else np.zeros(6),
        platform_rate=obs[index["ship_rate"]] if on_ship else None,
        platform_accel=obs[index["ship_accel"]] if on_ship else None,
    )


def measurement_fields(obs: np.ndarray, index: Mapping[str, slice], on_ship: bool) -> dict[str, np.ndarray]:
    """The same measurement for a batch of raw observations (N, size), as arrays named like
    ``DPFMeasurement``'s fields with the batch first (``cable_length`` (N,)): what the batched laws
    (``crane_rl.control.batched_law``, ``crane_rl.control.batched_lqg``) read. A land crane has no
    platform fields."""
    fields = {
        name: obs[:, index[name]] for name in ("operator_position", "operator_rate", "drive_position", "drive_rate")
    }
    fields["cable_length"] = obs[:, index["cable_length"]][:, 0]
    if on_ship:
        fields.update(
            platform_pose=obs[:, index["ship_pose"]],
            platform_rate=obs[:, index["ship_rate"]],
            platform_accel=obs[:, index["ship_accel"]],
        )
    return fields

"""Environments for learning and batch simulation: the scenarios as control tasks behind the
Gymnasium and dm_env interfaces, a vectorised environment stepping many vehicles in compiled
code, and classical controllers as policies (docs/envs.md).

Importing this package registers auvsim/Heading-v0 and auvsim/PathFollowing-v0 with Gymnasium.

May import: controllers, auvsim.experiments, auvsim.sim, auvsim.vehicles, auvsim.physics and
the base modules.
"""

import gymnasium

from auvsim.envs.task import DOMAIN, NOMINAL, Randomisation, RewardWeights, Task

for _id, _entry in (
    ("auvsim/Heading-v0", "auvsim.envs.gym_env:HeadingEnv"),
    ("auvsim/PathFollowing-v0", "auvsim.envs.gym_env:PathFollowingEnv"),
):
    if _id not in gymnasium.registry:
        gymnasium.register(id=_id, entry_point=_entry)

__all__ = ["DOMAIN", "NOMINAL", "Randomisation", "RewardWeights", "Task"]

"""The tasks as dm_env environments (dm_control's suite conventions: named observations, a
bounded action spec, discount 0 on termination and 1 on truncation)."""

from collections import OrderedDict

import dm_env
import numpy as np
from dm_env import specs

from auvsim.envs.task import NOMINAL, Randomisation, RewardWeights, Task, rudder_action
from auvsim.experiments.scenarios import Scenario
from auvsim.vehicles.vehicle import Vehicle


class AuvDmEnv(dm_env.Environment):
    """A scenario as a dm_env.Environment; `seed` seeds the episodes' generator (as
    dm_control's task_kwargs random): the same seed, the same sequence of episodes."""

    def __init__(
        self,
        scenario: str | Scenario = "heading_change",
        vehicle: str | Vehicle | None = None,
        randomisation: Randomisation = NOMINAL,
        reward: RewardWeights | None = None,
        duration_s: float | None = None,
        seed: int | None = None,
    ):
        self.task = Task(scenario, vehicle, randomisation, reward, duration_s)
        self._rng = np.random.default_rng(seed)
        self._reset_next = True

    def reset(self) -> dm_env.TimeStep:
        self.task.reset(self._rng)
        self._reset_next = False
        return dm_env.restart(self._observation())

    def step(self, action: np.ndarray) -> dm_env.TimeStep:
        if self._reset_next:
            return self.reset()
        command, stern_cmd = self.task.begin_step(rudder_action(action))
        self.task.advance(command, stern_cmd)
        reward, terminated, truncated = self.task.end_step()
        observation = self._observation()
        if terminated or truncated:
            self._reset_next = True
            if terminated:
                return dm_env.termination(reward, observation)
            return dm_env.truncation(reward, observation)
        return dm_env.transition(reward, observation)

    def observation_spec(self) -> OrderedDict[str, specs.Array]:
        return OrderedDict(
            (name, specs.BoundedArray((size,), np.float64, -bound, bound, name))
            for name, (size, bound) in self.task.observation_layout().items()
        )

    def action_spec(self) -> specs.BoundedArray:
        return specs.BoundedArray((1,), np.float64, -1.0, 1.0, "rudder")

    def close(self) -> None:
        self.task.close()

    def _observation(self) -> OrderedDict[str, np.ndarray]:
        return OrderedDict(self.task.observation())

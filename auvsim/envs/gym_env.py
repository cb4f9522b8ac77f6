"""The tasks as Gymnasium environments (auvsim/Heading-v0, auvsim/PathFollowing-v0)."""

from typing import Any

import gymnasium
import numpy as np

from auvsim.envs.task import NOMINAL, Randomisation, RewardWeights, Task, rudder_action
from auvsim.errors import InputError
from auvsim.experiments.scenarios import Scenario
from auvsim.vehicles.vehicle import Vehicle


def flat_space(task: Task) -> gymnasium.spaces.Box:
    """The observation as one vector, its parts in `Task.observation`'s order."""
    return gymnasium.spaces.Box(-task.bounds, task.bounds, dtype=np.float64)


ACTION_SPACE = gymnasium.spaces.Box(-1.0, 1.0, (1,), np.float64)


class AuvEnv(gymnasium.Env):
    """One vehicle steering by its rudder through one scenario; one step a control period.

    Action: the rudder command over the rudder's limit, in [-1, 1] (beyond it the servo
    saturates). Observation, reward, termination and randomisation: docs/envs.md. `info`
    carries what a heading controller reads (auvsim.envs.policies.ControllerPolicy) and the
    time, every value a Python float.
    """

    metadata = {"render_modes": []}  # noqa: RUF012 (Gymnasium's convention)
    kind = ""  # "heading" or "path": the scenario must be of this kind

    def __init__(
        self,
        scenario: str | Scenario,
        vehicle: str | Vehicle | None = None,
        randomisation: Randomisation = NOMINAL,
        reward: RewardWeights | None = None,
        duration_s: float | None = None,
        record: bool = False,
    ):
        self.task = Task(scenario, vehicle, randomisation, reward, duration_s, record)
        if self.kind and self.task.kind != self.kind:
            raise InputError(
                f"scenario {self.task.scenario.name!r} is a {self.task.kind} scenario; "
                f"this environment takes {self.kind} scenarios"
            )
        self.observation_space = flat_space(self.task)
        self.action_space = ACTION_SPACE

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self.task.reset(self.np_random)
        return self._observation(), self._info()

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        command, stern_cmd = self.task.begin_step(rudder_action(action))
        self.task.advance(command, stern_cmd)
        reward, terminated, truncated = self.task.end_step()
        return self._observation(), reward, terminated, truncated, self._info()

    def close(self) -> None:
        self.task.close()

    def _observation(self) -> np.ndarray:
        return self.task.observation_vector()

    def _info(self) -> dict[str, Any]:
        info = {"time_s": float(self.task.sample.time_s), **self.task.measurement()}
        if self.task.stop_reason is not None:  # terminated by the simulator's stop: why
            info["stop_reason"] = self.task.stop_reason
        return info


class HeadingEnv(AuvEnv):
    """auvsim/Heading-v0: a heading reference (steps or tracking); heading_change by default."""

    kind = "heading"

    def __init__(self, scenario: str | Scenario = "heading_change", **kwargs: Any):
        super().__init__(scenario, **kwargs)


class PathFollowingEnv(AuvEnv):
    """auvsim/PathFollowing-v0: LOS path following; the right-angle path_tracking by default."""

    kind = "path"

    def __init__(self, scenario: str | Scenario = "path_tracking", **kwargs: Any):
        super().__init__(scenario, **kwargs)

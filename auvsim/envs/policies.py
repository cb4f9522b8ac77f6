"""Classical controllers as policies, and one episode of any policy with the paper's metrics.

A policy is a callable (observation, info) -> action. ControllerPolicy runs any `controllers`
controller on what the env's info reports (the controller protocol's inputs), so PID, ADRC,
MFAC and learned policies are compared on the same env, seeds and metrics (`evaluate`).
"""

import math
from collections.abc import Callable
from typing import Any

import numpy as np

import controllers
from auvsim.envs.gym_env import AuvEnv
from auvsim.experiments.runner import compute_metrics, make_controller
from auvsim.sim.trajectory import Trajectory

Policy = Callable[[np.ndarray, dict[str, Any]], np.ndarray]


class ControllerPolicy:
    """A heading controller as a policy: action = its rudder command over the rudder's limit
    (unclipped: beyond +-1 the servo saturates, as in run_scenario)."""

    def __init__(self, controller: controllers.HeadingController, limit_rad: float):
        self.controller = controller
        self.limit_rad = limit_rad
        self.name = getattr(controller, "name", type(controller).__name__)

    @classmethod
    def tuned(cls, name: str, env: AuvEnv) -> "ControllerPolicy":
        """The named controller with its tuned parameters for the env's vehicle and profile."""
        task = env.unwrapped.task
        profile = task.scenario.tuning_profile
        ctrl = make_controller(name, task.vehicle, task.control_period_s, profile=profile)
        return cls(ctrl, task.limit_rad)

    def reset(self) -> None:
        self.controller.reset()

    def __call__(self, observation: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        command = self.controller.step(
            info["desired_heading_rad"], info["heading_rad"], info["yaw_rate_rad_s"],
            info["rudder_rad"],
        )  # fmt: skip
        return np.array([command / self.limit_rad])


def evaluate(
    env: AuvEnv, policy: Policy, seed: int | None = None
) -> tuple[Trajectory, dict[str, float], float]:
    """One episode of `policy` on a recording env: its trajectory, the paper's metrics (as
    run_scenario computes them, on the episode's scenario; each a Python float) and the return
    (a Python float), the same types for every task (docs/envs.md)."""
    task = env.unwrapped.task
    if not task.record:
        raise ValueError("evaluate needs an env made with record=True")
    if hasattr(policy, "reset"):
        policy.reset()
    observation, info = env.reset(seed=seed)
    total = 0.0
    while True:
        action = policy(observation, info)
        observation, reward, terminated, truncated, info = env.step(action)
        total += reward
        if terminated or truncated:
            break
    # the last sample's command, asked but not applied (as Simulation.run records it)
    last = None if terminated else float(np.asarray(policy(observation, info)).reshape(-1)[0])
    traj = task.finish_record(last)
    limit_deg = math.degrees(task.plant.spec.rudder.limit_rad)
    return traj, compute_metrics(task.episode_scenario, traj, limit_deg), total

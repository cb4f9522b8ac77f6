"""N vehicles as one Gymnasium VectorEnv, their control periods run together in compiled code.

Each sub-environment is a Task (its own MjModel, MjData, plant, water and seeds), so env i of
a vector seeded s runs exactly the episodes of AuvEnv reset with seed s + i (Gymnasium's
convention). Per control period, every vehicle whose layer the compiled callback can serve
(any water but a Gauss-Markov current, no Python disturbance) runs its speed and depth holds,
servos, physics and next read in one compiled call a chunk of vehicles (auvsim.envs.kernels)
on `nthread` threads; what needs Python (the desired heading, the heading noise, the reward
and observation) follows per vehicle on this thread. The others step one by one afterwards,
on this thread, through their Python callback. Autoreset: Gymnasium's NEXT_STEP mode.
"""

from typing import Any

import gymnasium
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from auvsim.envs.batch import BatchStepper, require_served
from auvsim.envs.gym_env import ACTION_SPACE, flat_space
from auvsim.envs.kernels import DATA, READ_SIZE, VehicleTable, control_periods
from auvsim.envs.observation import observation_rows
from auvsim.envs.task import NOMINAL, Randomisation, RewardWeights, Task
from auvsim.errors import InputError
from auvsim.experiments.scenarios import Scenario
from auvsim.sim.simulation import Simulation
from auvsim.sim.state_kernel import STATE_SIZE
from auvsim.vehicles.vehicle import Vehicle

# one chunk a thread: each chunk costs the pool threads the GIL twice (start, finish); measured
# at N = 64 with the compiled period, two or four a thread were no faster (2026-12-15)
PIPELINE_CHUNKS_PER_THREAD = 1
INFO_KEYS = ("time_s", "desired_heading_rad", "heading_rad", "yaw_rate_rad_s", "rudder_rad")


class AuvVectorEnv(gymnasium.vector.VectorEnv):
    """num_envs copies of one scenario's task (each with its own randomised episodes)."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP}  # noqa: RUF012 (Gymnasium's)

    def __init__(
        self,
        num_envs: int,
        scenario: str | Scenario = "heading_change",
        vehicle: str | Vehicle | None = None,
        randomisation: Randomisation = NOMINAL,
        reward: RewardWeights | None = None,
        duration_s: float | None = None,
        nthread: int = 2,
    ):
        if num_envs < 1:
            raise ValueError(f"num_envs must be >= 1, got {num_envs}")
        first = Task(scenario, vehicle, randomisation, reward, duration_s)
        # one scenario and vehicle, loaded once
        self.tasks = [first] + [
            Task(first.scenario, first.vehicle, randomisation, reward, duration_s)
            for _ in range(num_envs - 1)
        ]
        self.num_envs = num_envs
        self.single_observation_space = flat_space(first)
        self.single_action_space = ACTION_SPACE
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._rngs: list[np.random.Generator | None] = [None] * num_envs
        self._autoreset = np.zeros(num_envs, dtype=bool)
        self._stepper: BatchStepper | None = None
        self._table = VehicleTable(num_envs)
        self._nthread = nthread

    # -- Gymnasium's API ---------------------------------------------------------------------
    def reset(
        self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        seeds = (
            [None if seed is None else seed + i for i in range(self.num_envs)]
            if not isinstance(seed, list)
            else seed
        )
        if len(seeds) != self.num_envs:
            raise ValueError(f"{len(seeds)} seeds for {self.num_envs} environments")
        for i, s in enumerate(seeds):
            self._reset_one(i, s)
        self._autoreset[:] = False
        return self._observations(), self._infos()

    def _rudder_actions(self, actions: np.ndarray) -> np.ndarray:
        """The (N,) rudder actions of (N, 1) or (N,) numbers; any other shape is refused (a
        reshape took the first column of (N, k) and gave numpy's message for the rest)."""
        n = self.num_envs
        try:
            a = np.asarray(actions, dtype=float)
        except (TypeError, ValueError):
            a = None
        if a is None or a.shape not in ((n, 1), (n,)):
            shape = "not numbers" if a is None else a.shape
            raise InputError(f"actions must be an array of shape ({n}, 1): one normalised "
                             f"rudder command in [-1, 1] per vehicle, got {shape}")  # fmt: skip
        return a.reshape(n)

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        actions = self._rudder_actions(actions)
        rewards = np.zeros(self.num_envs)
        terminated = np.zeros(self.num_envs, dtype=bool)
        truncated = np.zeros(self.num_envs, dtype=bool)
        stepping = ~self._autoreset
        for i in np.flatnonzero(self._autoreset):
            self._reset_one(i, None)
        # the batch: each chunk of vehicles one compiled call (holds, servos, physics, the
        # next read: auvsim.envs.kernels) on a pool thread, while this thread prepares the
        # next chunk, then finishes the done ones (desired heading, noise, reward: Python)
        native = np.array([t.persistent for t in self.tasks])
        order = np.flatnonzero(stepping & native)
        if len(order):
            self._step_batch(order, actions, rewards, terminated, truncated)
        # after the batch: while one of these is installed, MuJoCo's callback is Python's
        for i in np.flatnonzero(stepping & ~native):
            task = self.tasks[i]
            task.advance(*task.begin_step(actions[i]))
            rewards[i], terminated[i], truncated[i] = task.end_step()
        self._autoreset = terminated | truncated
        return self._observations(), rewards, terminated, truncated, self._infos()

    def close_extras(self, **kwargs: Any) -> None:
        for task in self.tasks:
            task.close()
        if self._stepper is not None:
            self._stepper.close()

    # -- inside ------------------------------------------------------------------------------
    def _reset_one(self, i: int, seed: int | None) -> None:
        if seed is not None or self._rngs[i] is None:
            self._rngs[i], _ = seeding.np_random(seed)
        task = self.tasks[i]
        task.reset(self._rngs[i])
        if task.persistent:  # batched: its episode's constants in the kernel's table
            self._table.load(i, task)

    def _step_batch(self, order: np.ndarray, actions: np.ndarray, rewards: np.ndarray,
                    terminated: np.ndarray, truncated: np.ndarray) -> None:  # fmt: skip
        """One control period of vehicles `order` (their layers compiled) in the kernel."""
        table, tasks = self._table, self.tasks
        require_served(table.addresses[order, DATA])
        states = np.empty((self.num_envs, STATE_SIZE))
        samples = np.empty((self.num_envs, READ_SIZE))
        # every action checked before any physics runs (the task's error names the bad one)
        for i in order[~np.isfinite(actions[order] * table.limits[order])]:
            tasks[i].take_action(actions[i])
        stepper = self._batch_stepper(tasks[order[0]].sim)
        substeps = tasks[order[0]].substeps
        chunk = -(-len(order) // (PIPELINE_CHUNKS_PER_THREAD * max(self._nthread, 1)))
        running = []
        for lo in range(0, len(order), chunk):
            hi = min(lo + chunk, len(order))
            for i in order[lo:hi]:
                table.prepare(i, tasks[i], actions[i])
            arguments = table.arguments(order, lo, hi, substeps, states, samples)
            if len(order) == 1:  # nothing to overlap: the calling thread, no hand-over
                control_periods(*arguments)
                running.append((lo, hi, None))
            else:
                running.append((lo, hi, stepper.submit_kernel(control_periods, arguments)))
        for lo, hi, future in running:
            if future is not None:
                future.result()
            for i in order[lo:hi]:
                rewards[i], terminated[i], truncated[i] = table.finish(i, tasks[i], states,
                                                                       samples)  # fmt: skip

    def _batch_stepper(self, sim: Simulation) -> BatchStepper:
        if self._stepper is None:
            columns = tuple(sim.model.actuator(n).id for n in ("rudder_servo", "stern_plane_servo"))
            self._stepper = BatchStepper(columns, self._nthread)
        return self._stepper

    def _observations(self) -> np.ndarray:
        out = np.empty((self.num_envs, len(self.tasks[0].bounds)))
        inputs = np.array([t.observation_inputs() for t in self.tasks], dtype=float)
        observation_rows(inputs, self.tasks[0].bounds, out)
        return out

    def _infos(self) -> dict[str, Any]:
        # one row a vehicle, in INFO_KEYS' order (time, then Task.measurement's), one array
        columns = np.array(
            [(t.sample.time_s, *t.measurement().values()) for t in self.tasks], dtype=float
        ).T
        infos: dict[str, Any] = {}
        for key, column in zip(INFO_KEYS, columns, strict=True):
            infos[key] = np.ascontiguousarray(column)
            infos[f"_{key}"] = np.ones(self.num_envs, dtype=bool)
        reasons = [t.stop_reason for t in self.tasks]
        if reasons.count(None) < self.num_envs:  # AuvEnv's info key, where a stop ended one
            infos["stop_reason"] = np.array(["" if r is None else r for r in reasons], dtype=object)
            infos["_stop_reason"] = np.array([r is not None for r in reasons])
        return infos

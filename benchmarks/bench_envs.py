"""Closed-loop environment steps per second, batched against bare rollout of the same physics.

Run: .venv/bin/python benchmarks/bench_envs.py [--scenario tracking] [--vehicle sailfish]
     [--periods 100] [--repeats 3] [--nthread 2]

One env step is one control period of the scenario (tracking: 0.1 s = 10 RK4 steps of
0.01 s), random rudder actions, nominal water (still: every layer served by the compiled
callback). Measured in one run, interleaved per repeat, medians:
- single: one AuvEnv stepped from a Python loop (env.step: sensors, holds, servo, mj_step);
- vector N: AuvVectorEnv(N), each chunk of vehicles' holds, servos, physics and next read in
  one compiled call (auvsim.envs.kernels) on --nthread threads, N = 1, 16, 64;
- rollout N: auvsim.envs.batch.rollout (mujoco.rollout, one MjData with its layer per
  thread) of the same N x periods x substeps physics steps from the same start, open loop:
  the bare physics, with no Python between control periods.
Env-steps/s of each, and the vector env's ratio to bare rollout at the same N and to the
single env. Not a test: the numbers depend on the machine; the ratios are what to compare.
"""

import argparse
import os
import statistics
import time

import mujoco
import numpy as np

from auvsim.envs.batch import rollout
from auvsim.envs.gym_env import AuvEnv
from auvsim.envs.task import Task
from auvsim.envs.vector import AuvVectorEnv

SIZES = (1, 16, 64)


class Clock:
    """Wall and process CPU time (all threads) of a block, as env-steps per second of each:
    on a shared machine the CPU rate shows the work done whatever else runs."""

    def __init__(self, env_steps: int):
        self.env_steps = env_steps

    def __enter__(self) -> "Clock":
        self.wall, self.cpu = time.perf_counter(), time.process_time()
        return self

    def __exit__(self, *exc: object) -> None:
        self.rates = (
            self.env_steps / (time.perf_counter() - self.wall),
            self.env_steps / (time.process_time() - self.cpu),
        )


def time_single(scenario: str, vehicle: str, periods: int) -> tuple[float, float]:
    env = AuvEnv(scenario, vehicle)
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, (periods, 1))
    env.reset(seed=0)
    with Clock(periods) as clock:
        for a in actions:
            env.step(a)
    return clock.rates


def time_vector(
    scenario: str, vehicle: str, n: int, periods: int, nthread: int
) -> tuple[float, float]:
    env = AuvVectorEnv(n, scenario, vehicle, nthread=nthread)
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, (periods, n, 1))
    env.reset(seed=0)
    try:
        with Clock(n * periods) as clock:
            for a in actions:
                env.step(a)
        return clock.rates
    finally:
        env.close()


def time_rollout(
    scenario: str, vehicle: str, n: int, periods: int, nthread: int
) -> tuple[float, float]:
    tasks = [Task(scenario, vehicle) for _ in range(max(nthread, 1))]
    for t in tasks:
        t.reset(np.random.default_rng(0))  # still water: the layer stays installed
    try:
        m = tasks[0].sim.model
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        state = np.empty(mujoco.mj_stateSize(m, spec))
        mujoco.mj_getState(m, tasks[0].sim.data, state, spec)
        control = np.tile(tasks[0].sim.data.ctrl, (n, 1, 1))
        nstep = periods * tasks[0].substeps
        data = [t.sim.data for t in tasks]
        with Clock(n * periods) as clock:
            rollout(m, data, np.tile(state, (n, 1)), control, nstep=nstep)
        return clock.rates
    finally:
        for t in tasks:
            t.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="tracking")
    parser.add_argument("--vehicle", default="sailfish")
    parser.add_argument("--periods", type=int, default=100)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--nthread", type=int, default=2)
    args = parser.parse_args()
    a = args
    # warm up: numba's compiled functions, thread pools
    time_vector(a.scenario, a.vehicle, 2, 2, a.nthread)
    time_rollout(a.scenario, a.vehicle, 2, 2, a.nthread)
    runs: dict[str, list[tuple[float, float]]] = {}
    for _ in range(a.repeats):
        runs.setdefault("single", []).append(time_single(a.scenario, a.vehicle, a.periods))
        for n in SIZES:
            periods = max(10, a.periods * 4 // n)  # about the same work per size
            runs.setdefault(f"vector {n}", []).append(
                time_vector(a.scenario, a.vehicle, n, periods, a.nthread)
            )
            runs.setdefault(f"rollout {n}", []).append(
                time_rollout(a.scenario, a.vehicle, n, periods, a.nthread)
            )
    wall = {k: statistics.median(r[0] for r in v) for k, v in runs.items()}
    cpu = {k: statistics.median(r[1] for r in v) for k, v in runs.items()}
    task = Task(a.scenario, a.vehicle)
    print(
        f"{a.scenario} on {a.vehicle}: one env step = {task.control_period_s} s = "
        f"{task.substeps} physics steps; {a.nthread} threads; medians of {a.repeats}; "
        f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores\n"
    )
    print(
        "| N | vector env-steps/s | bare rollout env-steps/s | vector / rollout | "
        "vector / single | vector / rollout, per CPU second |"
    )
    print("| --- | --- | --- | --- | --- | --- |")
    for n in SIZES:
        v, r = wall[f"vector {n}"], wall[f"rollout {n}"]
        ratio_cpu = cpu[f"vector {n}"] / cpu[f"rollout {n}"]
        print(
            f"| {n} | {v:,.0f} | {r:,.0f} | {v / r:.2f} | {v / wall['single']:.2f} | "
            f"{ratio_cpu:.2f} |"
        )
    print(
        f"\nsingle AuvEnv, Python loop: {wall['single']:,.0f} env-steps/s "
        f"({cpu['single']:,.0f} per CPU second)"
    )


if __name__ == "__main__":
    main()

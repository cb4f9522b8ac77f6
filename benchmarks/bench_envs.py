"""Closed-loop environment steps per second, batched against bare rollout of the same physics.

Run: .venv/bin/python benchmarks/bench_envs.py [--scenario tracking] [--vehicle sailfish]
     [--periods 100] [--repeats 3] [--nthread 2]

One env step is one control period of the scenario (tracking: 0.1 s = 10 RK4 steps of
0.01 s), random rudder actions, nominal water (still: every layer served by the compiled
callback). Measured in one run, interleaved per repeat, medians:
- single: one AuvEnv stepped from a Python loop (env.step: sensors, holds, servo, mj_step);
- vector N: AuvVectorEnv(N), physics in BatchStepper on --nthread threads, N = 1, 16, 64;
- rollout N: auvsim.envs.batch.rollout (mujoco.rollout, one MjData with its layer per
  thread) of the same N x periods x substeps physics steps from the same start, open loop:
  the bare physics, with no Python between control periods.
Env-steps/s of each, and the vector env's ratio to bare rollout at the same N and to the
single env. Not a test: the numbers depend on the machine; the ratios are what to compare.
"""

import argparse
import statistics
import time

import mujoco
import numpy as np

from auvsim.envs.batch import rollout
from auvsim.envs.gym_env import AuvEnv
from auvsim.envs.task import Task
from auvsim.envs.vector import AuvVectorEnv

SIZES = (1, 16, 64)


def time_single(scenario: str, vehicle: str, periods: int) -> float:
    env = AuvEnv(scenario, vehicle)
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, (periods, 1))
    env.reset(seed=0)
    start = time.perf_counter()
    for a in actions:
        env.step(a)
    return periods / (time.perf_counter() - start)


def time_vector(scenario: str, vehicle: str, n: int, periods: int, nthread: int) -> float:
    env = AuvVectorEnv(n, scenario, vehicle, nthread=nthread)
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, (periods, n, 1))
    env.reset(seed=0)
    try:
        start = time.perf_counter()
        for a in actions:
            env.step(a)
        return n * periods / (time.perf_counter() - start)
    finally:
        env.close()


def time_rollout(scenario: str, vehicle: str, n: int, periods: int, nthread: int) -> float:
    tasks = [Task(scenario, vehicle) for _ in range(max(nthread, 1))]
    for t in tasks:
        t.reset(np.random.default_rng(0))
        t.sim.layer.install()
    try:
        m = tasks[0].sim.model
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        state = np.empty(mujoco.mj_stateSize(m, spec))
        mujoco.mj_getState(m, tasks[0].sim.data, state, spec)
        control = np.tile(tasks[0].sim.data.ctrl, (n, 1, 1))
        nstep = periods * tasks[0].substeps
        data = [t.sim.data for t in tasks]
        start = time.perf_counter()
        rollout(m, data, np.tile(state, (n, 1)), control, nstep=nstep)
        return n * periods / (time.perf_counter() - start)
    finally:
        for t in tasks:
            t.sim.layer.remove()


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
    runs: dict[str, list[float]] = {}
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
    med = {k: statistics.median(v) for k, v in runs.items()}
    task = Task(a.scenario, a.vehicle)
    print(
        f"{a.scenario} on {a.vehicle}: one env step = {task.control_period_s} s = "
        f"{task.substeps} physics steps; {a.nthread} threads; medians of {a.repeats}\n"
    )
    print("| N | vector env-steps/s | bare rollout env-steps/s | vector / rollout | vector / single |")  # noqa: E501
    print("| --- | --- | --- | --- | --- |")
    for n in SIZES:
        v, r = med[f"vector {n}"], med[f"rollout {n}"]
        print(f"| {n} | {v:,.0f} | {r:,.0f} | {v / r:.2f} | {v / med['single']:.2f} |")
    print(f"\nsingle AuvEnv, Python loop: {med['single']:,.0f} env-steps/s")


if __name__ == "__main__":
    main()

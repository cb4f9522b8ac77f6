"""A whole closed-loop run against bare MuJoCo stepping of the same physics steps.

Run: .venv/bin/python benchmarks/bench_run.py [--repeats 5] [--duration-s 400]

The `tracking` scenario (still water, so the layer runs in the compiled callback) with the PID
controller for --duration-s, timed end to end through run_scenario (metrics included), against
the same number of mj_step calls on the same model with no layer ("bare") and with the layer
only ("layer": the physics the run pays for, without the control loop's Python). The variants
are interleaved per repeat; medians are reported with their ratios to bare. Not a test: the
numbers depend on the machine; the ratios are what to compare. Times are this process's CPU
time, so other work on a shared machine disturbs them less than wall-clock time would.
"""

import argparse
import statistics
import time
from dataclasses import replace

import mujoco

from auvsim.experiments.runner import run_scenario
from auvsim.experiments.scenarios import load_scenario
from auvsim.sim.simulation import Simulation
from auvsim.vehicles.vehicle import load_vehicle


def time_run(scenario, vehicle) -> tuple[float, int]:
    start = time.process_time()
    result = run_scenario(scenario, "pid", vehicle)
    seconds = time.process_time() - start
    samples = len(result.trajectory)
    return seconds, samples


def time_steps(vehicle, steps: int, layered: bool) -> float:
    sim = Simulation(vehicle)
    sim.reset(0.0, None, 10.0)
    m, d = sim.model, sim.data
    if layered:
        sim.layer.install()
    try:
        start = time.process_time()
        for _ in range(steps):
            mujoco.mj_step(m, d)
        return time.process_time() - start
    finally:
        if layered:
            sim.layer.remove()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--duration-s", type=float, default=400.0)
    args = parser.parse_args()
    vehicle = load_vehicle("sailfish")
    scenario = replace(load_scenario("tracking"), duration_s=args.duration_s)
    scenario = replace(
        scenario, analysis=replace(scenario.analysis, window_s=(0.0, args.duration_s))
    )
    steps = round(args.duration_s / scenario.dt_s)
    time_run(scenario, vehicle)  # warm up: numba's cache, the file cache
    runs, bare, layer = [], [], []
    for _ in range(args.repeats):
        seconds, samples = time_run(scenario, vehicle)
        runs.append(seconds)
        bare.append(time_steps(vehicle, steps, layered=False))
        layer.append(time_steps(vehicle, steps, layered=True))
    base = statistics.median(bare)
    print(
        f"{args.duration_s:g} s of tracking, PID, Sailfish: {steps} physics steps, "
        f"{samples} control samples, median of {args.repeats}"
    )
    for name, values in (("bare mj_step", bare), ("with the layer", layer),
                         ("closed-loop run", runs)):  # fmt: skip
        median = statistics.median(values)
        # each repeat's own ratio too: a shared machine's load drifts between repeats
        ratios = sorted(v / b for v, b in zip(values, bare, strict=True))
        print(f"  {name:<16} {median:7.3f} s  {median / base:5.2f} x bare  (per repeat: "
              f"median {statistics.median(ratios):.2f}, {ratios[0]:.2f}-{ratios[-1]:.2f})")
    overhead = (statistics.median(runs) - statistics.median(layer)) / samples * 1e6
    print(f"  control loop's own cost: {overhead:.1f} us per control sample")


if __name__ == "__main__":
    main()

"""Microseconds per physics step: bare mj_step against the step with the hydrodynamic layer.

Run: .venv/bin/python benchmarks/bench_physics.py [--repeats 7] [--steps 1000]

The same REMUS 100 model (the simulator's options: dt = 0.01 s, contacts off) is stepped
with no layer installed (MuJoCo's passive callback unset), with the layer served by the
compiled callback (the default for a constant current) and with the layer served by the Python
callback (what a time-varying current or a disturbance needs), in a constant current of
0.5 m/s toward 45 deg with the rudder at 10 deg, for RK4 and implicitfast. The variants are
interleaved within each repeat, and the median over the repeats is reported, so a busy machine
affects all alike. Then one Python-path HydrodynamicLayer.apply call is split into the current
update, the numba kernel and mj_factorM. Not a test: the numbers depend on the machine.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import mujoco

from auvsim.physics.currents import CurrentSpec
from auvsim.physics.layer_kernel import apply_layer
from auvsim.physics.plugin import DISPATCHER
from auvsim.sim.simulation import Simulation
from auvsim.vehicles.vehicle import load_vehicle

DT_S = 0.01
INTEGRATORS = ("rk4", "implicitfast")
CURRENT = CurrentSpec(0.5, 45.0)
VARIANTS = ("bare", "compiled", "python")  # no layer; the layer's two callbacks


def prepare(sim: Simulation, thrust_n: float = 3.86) -> None:
    """Straight and level at 1.5 m/s in the current, rudder servo at 10 deg, Prestero's thrust
    (none for the bare model: without water nothing resists the propeller's roll torque, and
    the spinning hull would go unstable within seconds)."""
    sim.reset(0.0, 1.5, 10.0)
    sim.data.ctrl[sim._act["rudder_servo"]] = math.radians(10.0)
    sim.data.ctrl[sim._act["thrust"]] = thrust_n


def time_steps(sim: Simulation, steps: int, variant: str) -> float:
    """Seconds per mj_step over `steps` steps, without the layer or with it on one callback."""
    m, d = sim.model, sim.data
    layered = variant != "bare"
    if layered:
        sim.layer.allow_native = variant == "compiled"
        sim.layer.install()
        if sim.layer.native != (variant == "compiled"):
            raise RuntimeError(f"the layer did not take the {variant} callback")
    try:
        if DISPATCHER.active != (1 if layered else 0):
            raise RuntimeError("another hydrodynamic layer is installed")
        prepare(sim, 3.86 if layered else 0.0)
        start = time.perf_counter()
        for _ in range(steps):
            mujoco.mj_step(m, d)
        elapsed = time.perf_counter() - start
    finally:
        if layered:
            sim.layer.remove()
    return elapsed / steps


def bench_steps(repeats: int, steps: int) -> dict[tuple[str, str], float]:
    vehicle = load_vehicle("remus100")
    sims = {name: Simulation(vehicle, CURRENT, dt_s=DT_S, integrator=name) for name in INTEGRATORS}
    for sim in sims.values():  # warm up: numba's kernels, caches, the allocator
        for variant in VARIANTS:
            time_steps(sim, 50, variant)
    samples: dict[tuple[str, str], list[float]] = {
        (name, variant): [] for name in INTEGRATORS for variant in VARIANTS
    }
    for _ in range(repeats):
        for name, sim in sims.items():
            for variant in VARIANTS:
                samples[(name, variant)].append(time_steps(sim, steps, variant))
    return {key: statistics.median(values) for key, values in samples.items()}


def time_calls(function, calls: int, repeats: int) -> float:
    """Median over repeats of seconds per call."""
    results = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(calls):
            function()
        results.append((time.perf_counter() - start) / calls)
    return statistics.median(results)


def bench_apply(repeats: int, calls: int = 20_000) -> dict[str, float]:
    """One layer evaluation and its parts, on a data at a moving state (layer not installed:
    the calls add to d.M and qfrc_passive repeatedly, which costs the same)."""
    sim = Simulation(load_vehicle("remus100"), CURRENT, dt_s=DT_S, integrator="implicitfast")
    prepare(sim)
    m, d, layer = sim.model, sim.data, sim.layer
    current = layer.current
    layer._bind()  # what install() does, without registering the callback

    parts = {
        "apply (total)": lambda: layer.apply(m, d),
        # a constant current is evaluated once, so apply() skips this: shown for scale
        "current.update (time-varying currents only)": lambda: current.update(d.time),
        "numba kernel apply_layer": lambda: apply_layer(sim.data.time, *layer._args),
        "mj_factorM": lambda: mujoco.mj_factorM(m, d),
    }
    for f in parts.values():  # warm up
        for _ in range(100):
            f()
    runs = {name: [] for name in parts}
    for _ in range(repeats):  # interleaved
        for name, f in parts.items():
            runs[name].append(time_calls(f, calls // repeats, 1))
    times = {name: statistics.median(v) for name, v in runs.items()}
    mujoco.mj_forward(m, d)  # undo the repeated additions
    return times


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--steps", type=int, default=1000, help="steps per timed block")
    a = parser.parse_args(argv)
    print(
        f"mujoco {mujoco.__version__}; REMUS 100, dt = {DT_S} s, current 0.5 m/s toward "
        f"45 deg, rudder 10 deg; median of {a.repeats} interleaved repeats of "
        f"{a.steps} steps"
    )
    t = bench_steps(a.repeats, a.steps)
    print()
    print(
        f"{'integrator':<13} {'bare':>8} {'compiled':>9} {'python':>8} {'ratio':>6} "
        f"{'ratio':>6} {'RTF':>6} {'RTF':>9} {'RTF':>7}"
    )
    print(
        f"{'':<13} {'us/step':>8} {'us/step':>9} {'us/step':>8} {'comp.':>6} {'pyth.':>6} "
        f"{'bare':>6} {'compiled':>9} {'python':>7}"
    )
    for name in INTEGRATORS:
        bare, comp, py = (t[(name, v)] for v in VARIANTS)
        print(
            f"{name:<13} {bare * 1e6:8.2f} {comp * 1e6:9.2f} {py * 1e6:8.2f} {comp / bare:6.2f} "
            f"{py / bare:6.2f} {DT_S / bare:6.0f} {DT_S / comp:9.0f} {DT_S / py:7.0f}"
        )
    print(
        "(ratio = layered step / bare step; RTF = simulated seconds per wall-clock second; "
        "RK4 evaluates the layer 4x a step)"
    )
    parts = bench_apply(a.repeats)
    print()
    print("one HydrodynamicLayer.apply call (Python path)     us/call")
    for name, value in parts.items():
        print(f"  {name:<32} {value * 1e6:8.2f}")
    in_apply = ("numba kernel apply_layer", "mj_factorM")
    rest = parts["apply (total)"] - sum(parts[k] for k in in_apply if k in parts)
    print(f"  {'rest (Python call overhead)':<32} {rest * 1e6:8.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

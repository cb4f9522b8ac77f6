"""Physics step with the hydrodynamic layer against bare mj_step on the same model, as CPU-time
ratios measured in one run: every shipped paper scenario's water (and disturbance), their
physical variants' (shear, eddy, irregular sea) included, and each kind of water, the gridded
field and an irregular sea of 200 components included.

Run: .venv/bin/python benchmarks/bench_water.py [--repeats 7] [--steps 1000] [--only NAME]

The Sailfish, RK4 (four layer evaluations a step), dt = 0.01 s, at 1.5 m/s and 10 m depth.
For each case the bare MjData (no layer: MuJoCo's passive callback unset) and the layered one
are stepped in alternation within each repeat, and the median over the repeats of each is
taken, so a busy machine disturbs both alike. Times are this process's CPU time
(time.process_time). "native" says whether the compiled callback serves the layer (a Python
disturbance other than the synthetic wave yaw moment, or a Gauss-Markov current, needs the
Python callback). Not a test: the numbers
depend on the machine; the ratios are what to compare (issue #13's target: 1.3x).
"""

import argparse
import dataclasses
import statistics
import time

import mujoco

from auvsim.experiments.paper import BEYOND_SCENARIOS, PAPER_SCENARIOS, PHYSICAL_SCENARIOS
from auvsim.experiments.runner import scenario_simulation
from auvsim.experiments.scenarios import load_scenario
from auvsim.physics.currents import CurrentSpec
from auvsim.physics.water import kinds as wk
from auvsim.physics.water import waves as ww
from auvsim.physics.water.example_grid import PATH
from auvsim.physics.water.field import WaterSpec
from auvsim.physics.water.gridded import load_grid
from auvsim.sim.simulation import Simulation
from auvsim.vehicles.vehicle import load_vehicle

KINDS = {
    "still": None,
    "constant current": CurrentSpec(0.5, 45.0),
    "scheduled current": CurrentSpec(0.5, 45.0).windowed(0.5, 10.0),
    "power-law profile, tidal": WaterSpec((wk.PowerLawProfile(0.5, 45.0, 100.0,
                                                              tide=wk.Tide()),)),
    "linear shear": WaterSpec((wk.LinearShear(0.5, 45.0, 0.01),)),
    "drifting eddy": WaterSpec((wk.LambOseenEddy(500.0, 50.0, 30.0, 0.0, 0.1, 0.0),)),
    "gridded (example NetCDF)": WaterSpec((load_grid(PATH),)),
    "regular wave": WaterSpec((ww.RegularWave(1.0, 6.0, 90.0),)),
    "irregular sea, 200 components": WaterSpec((ww.IrregularSea(0.9, 3.0, 30.0, 3.3, 10.0),)),
}


def cases(vehicle) -> dict[str, Simulation]:
    """name -> a Simulation of that water (the paper scenarios through the runner's own
    scenario_simulation, so their disturbances come along)."""
    out = {}
    for name in dict.fromkeys(PAPER_SCENARIOS + BEYOND_SCENARIOS + PHYSICAL_SCENARIOS):
        out[f"scenario {name}"] = scenario_simulation(load_scenario(name), vehicle)
    for name, water in KINDS.items():
        out[name] = Simulation(vehicle, water, dt_s=0.01)
    # the opt-in cheaper sea (update_period_s) at the longest period its error bound allows
    for name in ("irregular sea, 200 components", "scenario lake_40_sea"):
        sim = out[name]
        water = WaterSpec(tuple(at_limit(part) for part in sim.water_spec.parts))
        out[f"{name}, update_period_s at its limit"] = Simulation(
            vehicle, water, dt_s=0.01, disturbance=sim.layer.disturbance)
    return out


def at_limit(part: object) -> object:
    """A wave part with the longest update period its error bound allows; others as given."""
    if not isinstance(part, ww.WAVE_KINDS):
        return part
    return dataclasses.replace(part, update_period_s=ww.max_update_period(part.components_array()))


def cpu_per_step(m: mujoco.MjModel, d: mujoco.MjData, steps: int) -> float:
    start = time.process_time()
    mujoco.mj_step(m, d, steps)
    return (time.process_time() - start) / steps


def measure(sim: Simulation, repeats: int, steps: int) -> tuple[float, float, bool]:
    """(bare s/step, layered s/step, native), medians of interleaved repeats."""
    m = sim.model
    bare = mujoco.MjData(m)
    bare_times, layer_times = [], []
    with sim.layer:
        native = sim.layer.native
    for i in range(repeats + 1):  # the first round warms up (numba's cache, the allocator)
        sim.reset(0.0, None, 10.0)
        bare.qpos[:], bare.qvel[:], bare.time = sim.data.qpos, sim.data.qvel, 0.0
        t_bare = cpu_per_step(m, bare, steps)
        with sim.layer:
            sim.reset(0.0, None, 10.0)
            t_layer = cpu_per_step(m, sim.data, steps)
        if i:
            bare_times.append(t_bare)
            layer_times.append(t_layer)
    return statistics.median(bare_times), statistics.median(layer_times), native


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--steps", type=int, default=1000, help="physics steps per timed block")
    parser.add_argument("--only", default=None, help="run only the cases whose name has this")
    a = parser.parse_args(argv)
    vehicle = load_vehicle("sailfish")
    print(f"mujoco {mujoco.__version__}; Sailfish, RK4, dt 0.01 s; CPU time, median of "
          f"{a.repeats} interleaved repeats of {a.steps} steps")
    print(f"{'case':44s} {'native':>6s} {'bare us':>8s} {'layer us':>9s} {'ratio':>6s}")
    for name, sim in cases(vehicle).items():
        if a.only and a.only not in name:
            continue
        bare, layer, native = measure(sim, a.repeats, a.steps)
        print(f"{name:44s} {native!s:>6s} {bare * 1e6:8.1f} {layer * 1e6:9.1f} "
              f"{layer / bare:6.2f}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Physics step with each kind of water against bare mj_step on the same model, as ratios
measured in one run (`python benchmarks/bench_water.py`): the Sailfish, RK4, dt 0.01 s,
compiled callback (the layer says whether it is native)."""

import statistics
import time

import mujoco

from auvsim.physics.currents import CurrentSpec
from auvsim.physics.water import kinds as wk
from auvsim.physics.water import waves as ww
from auvsim.physics.water.example_grid import PATH
from auvsim.physics.water.field import WaterSpec
from auvsim.physics.water.gridded import load_grid
from auvsim.sim.simulation import Simulation
from auvsim.vehicles.vehicle import load_vehicle

STEPS, REPEATS = 2000, 5
CASES = {
    "still": None,
    "constant current": CurrentSpec(0.5, 45.0),
    "scheduled current (Table 5)": CurrentSpec(0.5, 45.0).windowed(0.5, 10.0),
    "linear shear": WaterSpec((wk.LinearShear(0.5, 45.0, 0.01),)),
    "drifting eddy": WaterSpec((wk.LambOseenEddy(500.0, 50.0, 30.0, 0.0, 0.1, 0.0),)),
    "gridded (example NetCDF)": WaterSpec((load_grid(PATH),)),
    "irregular sea, 200 components": WaterSpec((ww.IrregularSea(0.9, 3.0, 30.0, 3.3, 10.0),)),
}


def per_step(m, d) -> float:
    runs = []
    for _ in range(REPEATS):
        start = time.perf_counter()
        mujoco.mj_step(m, d, STEPS)
        runs.append((time.perf_counter() - start) / STEPS)
    return statistics.median(runs)


def main() -> None:
    vehicle = load_vehicle("sailfish")
    print(f"{'water':32s} {'native':>6s} {'bare us':>8s} {'layer us':>9s} {'ratio':>6s}")
    for name, water in CASES.items():
        sim = Simulation(vehicle, water, dt_s=0.01)
        sim.reset(0.0, None, 5.0)
        bare = mujoco.MjData(sim.model)
        bare.qpos[:], bare.qvel[:] = sim.data.qpos, sim.data.qvel
        t_bare = per_step(sim.model, bare)
        with sim.layer:
            sim.reset(0.0, None, 5.0)
            t_layer = per_step(sim.model, sim.data)
            native = sim.layer.native
        print(f"{name:32s} {native!s:>6s} {t_bare * 1e6:8.1f} {t_layer * 1e6:9.1f} "
              f"{t_layer / t_bare:6.2f}")


if __name__ == "__main__":
    main()

"""The compiled layer of two revisions of auvsim/physics/layer_kernel.py, interleaved on one
MjData: what each adds to a physics step, and its step as a ratio to bare mj_step measured in
the same run (the A/B behind docs/physics.md's kernel numbers of sessions 7 and 8).

Run: .venv/bin/python benchmarks/bench_ab.py REV_A [REV_B] [--scenario NAME ...] [--repeats 60]

REV_A, REV_B: git revisions of this repository (REV_B: the working tree's file if not given).
Each revision's kernel file is compiled as a module of its own, numba's cache off (so each
compiles: about 30 s), and its compiled passive callback is set as MuJoCo's in turn, with bare
mj_step (no callback) between, on one MjData put back to the same state before each block of
steps (300 RK4 steps of the scenario's water, its vehicle at 10 m and 1.5 m/s, from t = 30 s).
Per repeat the three blocks' CPU times (time.process_time) are taken in one go, so a busy
machine slows them alike; the medians over the repeats are reported. The layer's binding (its
table row, scratch, packed water, reduced strip rule) is made by this tree's Python code for
both, so the two revisions must share the layer's table and scratch layout (checked): what
differs is the compiled code. Not a test: the numbers depend on the machine.
"""

import argparse
import importlib.util
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import mujoco

from auvsim.experiments.runner import scenario_simulation
from auvsim.experiments.scenarios import load_scenario
from auvsim.physics import layer_kernel, native_callback
from auvsim.vehicles.vehicle import load_vehicle

KERNEL = "auvsim/physics/layer_kernel.py"
ROOT = Path(__file__).resolve().parent.parent
# what this tree's binding writes and the compiled callback reads: equal in both revisions
LAYOUT = ("FIELDS", "SCRATCH_SIZE", "KIND_CACHE", "WAVE_WORK_ROWS", "PLAN_SIZE",
          "SCALARS_SIZE", "MAX_FACTORS", "MAX_LAYERS", "RULE", "RULE_ROWS", "STEADY_KEPT",
          "YAW_TIME", "WAVE_TIME")  # fmt: skip
BLOCK_STEPS = 300


def kernel_source(revision: str | None) -> str:
    if revision is None:
        return (ROOT / KERNEL).read_text()
    return subprocess.run(["git", "-C", str(ROOT), "show", f"{revision}:{KERNEL}"], check=True,
                          capture_output=True, text=True).stdout  # fmt: skip


def compiled_callback(name: str, source: str, folder: Path) -> object:
    """The revision's passive cfunc, compiled from a module of its own (cache off)."""
    path = folder / f"kernel_{name}.py"
    path.write_text(source.replace('"cache": True', '"cache": False')
                    .replace("cache=True", "cache=False"))  # fmt: skip
    spec = importlib.util.spec_from_file_location(f"kernel_{name}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    for constant in LAYOUT:
        if getattr(module, constant, None) != getattr(layer_kernel, constant):
            raise SystemExit(f"{name}: {constant} differs from this tree's: the layer's table "
                             "and scratch layout must be the same in both revisions")
    return module.build_passive()


def measure(scenario: str, callbacks: dict[str, object], repeats: int) -> None:
    sim = scenario_simulation(load_scenario(scenario), load_vehicle("sailfish"))
    sim.reset(0.0, 1.5, 10.0)
    m, d = sim.model, sim.data
    qpos, qvel = d.qpos.copy(), d.qvel.copy()
    pointers = {"bare": None, **{name: cf.ctypes for name, cf in callbacks.items()}}

    def block(pointer: object, steps: int = BLOCK_STEPS) -> float:
        mujoco.set_mjcb_passive(pointer)
        d.qpos[:], d.qvel[:], d.time = qpos, qvel, 30.0
        start = time.process_time()
        for _ in range(steps):
            mujoco.mj_step(m, d)
        return (time.process_time() - start) / steps * 1e6

    with sim.layer:
        if not sim.layer.native:
            raise SystemExit(f"{scenario}: its layer needs the Python callback; nothing to A/B")
        served = native_callback.native_callback()
        try:
            for pointer in pointers.values():
                block(pointer, 100)  # warm up
            times: dict[str, list[float]] = {name: [] for name in pointers}
            for _ in range(repeats):
                for name, pointer in pointers.items():
                    times[name].append(block(pointer))
        finally:
            mujoco.set_mjcb_passive(served)
    bare = times["bare"]
    for name in callbacks:
        added = statistics.median(t - b for t, b in zip(times[name], bare, strict=True))
        ratio = statistics.median(t / b for t, b in zip(times[name], bare, strict=True))
        print(f"{scenario:36s} {name:>6s} {statistics.median(bare):8.2f} {added:9.2f} "
              f"{ratio:6.3f}", flush=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("rev_a")
    parser.add_argument("rev_b", nargs="?", default=None, help="default: the working tree")
    parser.add_argument("--scenario", action="append",
                        help="a shipped scenario (repeatable); default: tracking and "
                             "tracking_current_eddy")  # fmt: skip
    parser.add_argument("--repeats", type=int, default=60)
    a = parser.parse_args(argv)
    if a.repeats < 1:
        parser.error("--repeats must be at least 1")
    native_callback.native_callback()  # binds the external symbols the callbacks link to
    names = {"A": a.rev_a, "B": a.rev_b or "working tree"}
    print(f"mujoco {mujoco.__version__}; A = {names['A']}, B = {names['B']}; CPU time, "
          f"median of {a.repeats} interleaved repeats of {BLOCK_STEPS} RK4 steps; compiling "
          "both callbacks (about 30 s each)...", flush=True)
    with tempfile.TemporaryDirectory(prefix="auvsim-bench-ab-") as tmp:
        callbacks = {"A": compiled_callback("a", kernel_source(a.rev_a), Path(tmp)),
                     "B": compiled_callback("b", kernel_source(a.rev_b), Path(tmp))}  # fmt: skip
        print(f"{'scenario':36s} {'kernel':>6s} {'bare us':>8s} {'added us':>9s} "
              f"{'ratio':>6s}", flush=True)
        for scenario in a.scenario or ["tracking", "tracking_current_eddy"]:
            measure(scenario, callbacks, a.repeats)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

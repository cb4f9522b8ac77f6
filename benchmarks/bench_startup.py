"""Start-up of one process, as ratios to a bare Python start measured in the same run.

    python benchmarks/bench_startup.py [--repeats 7]

Each case is a fresh interpreter (what a command or a batch worker pays), timed end to end,
interleaved with the others, median of the repeats. The light commands (--version, list,
--help) must not load numpy, MuJoCo or numba; a simulation must (the last case includes the
compiled callback's load from numba's cache).
"""

import argparse
import statistics
import subprocess
import sys
import time

CASES = {
    "bare python": "pass",
    "auvsim --version": "from auvsim.cli import main; main(['--version'])",
    "auvsim list": "from auvsim.cli import main; main(['list'])",
    "import the simulation": "import auvsim.sim.simulation",
    "first physics step": (
        "from auvsim.vehicles.vehicle import load_vehicle; "
        "from auvsim.sim.simulation import Simulation; "
        "Simulation(load_vehicle('sailfish')).run(0.1)"
    ),
}


def seconds(code: str) -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], check=False, capture_output=True)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    for code in CASES.values():  # warm the file cache and numba's cache
        seconds(code)
    times: dict[str, list[float]] = {name: [] for name in CASES}
    for _ in range(args.repeats):
        for name, code in CASES.items():
            times[name].append(seconds(code))
    base = statistics.median(times["bare python"])
    print(f"{'case':<24} {'median s':>9} {'x bare python':>14}")
    for name, values in times.items():
        median = statistics.median(values)
        print(f"{name:<24} {median:9.3f} {median / base:14.1f}")


if __name__ == "__main__":
    main()

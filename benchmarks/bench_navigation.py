"""What the navigation sensors cost a closed-loop run: CPU time of path_tracking on the
navigation sensors over the same run on the true heading plus white noise (the baseline,
measured in the same process, interleaved), and the sensors' own time per control sample.

Run: .venv/bin/python benchmarks/bench_navigation.py
Not a test: the numbers depend on the machine.
"""

import dataclasses
import time

import numpy as np

from auvsim.experiments.runner import run_scenario
from auvsim.experiments.scenarios import load_scenario
from auvsim.navigation.specs import SensorSuite
from auvsim.navigation.suite import Navigation
from auvsim.sim.sample import Sample

REPEATS = 3
SAMPLES = 5_000


def main() -> None:
    base = load_scenario("path_tracking")
    sensed = dataclasses.replace(base, heading_noise_deg=0.0,
                                 sensors=SensorSuite(seabed_depth_m=30.0))  # fmt: skip
    for scenario in (base, sensed):  # warm: compiled kernels, the vehicle's model
        run_scenario(scenario, "pid")
    cpu = {"noise": 0.0, "sensors": 0.0}
    for _ in range(REPEATS):
        for key, scenario in (("noise", base), ("sensors", sensed)):
            start = time.process_time()
            result = run_scenario(scenario, "pid")
            cpu[key] += time.process_time() - start
    n = len(result.trajectory)
    print(f"path_tracking, pid, {n} control samples, {REPEATS} runs each (CPU time)")
    print(f"  true heading + noise: {cpu['noise'] / REPEATS:.3f} s a run")
    print(f"  navigation sensors:   {cpu['sensors'] / REPEATS:.3f} s a run, "
          f"ratio {cpu['sensors'] / cpu['noise']:.3f}")  # fmt: skip

    nav = Navigation(SensorSuite(seabed_depth_m=30.0))
    nu = np.array([0.5, 0.0, 0.0, 0.0, 0.0, 0.01])
    samples = [
        Sample(k * 0.25, np.array([0.1 * k, 0.0, 10.0]), 0.0, 0.0, 0.1, nu, nu, 0.0, 0.0)
        for k in range(SAMPLES)
    ]
    start = time.process_time()
    for s in samples:
        nav.update(s)
        nav.signals()
    per = (time.process_time() - start) / SAMPLES
    print(f"  Navigation.update + signals: {per * 1e6:.1f} us a sample (CPU)")


if __name__ == "__main__":
    main()

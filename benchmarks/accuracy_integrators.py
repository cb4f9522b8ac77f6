"""Accuracy of each integrator against the independent solve_ivp integration, and its order.

Run: .venv/bin/python benchmarks/accuracy_integrators.py   (about two minutes)
REMUS 100 at 1.5 m/s, 60 s of +-15 deg rudder zig-zag (switched every 10 s) in a 0.5 m/s
current toward 45 deg: the largest heading and position differences from tests/reference_6dof.py,
and the order seen when the time step is halved (20 s runs). The tests hold the bounds; this
prints the figures quoted in docs/physics.md.
"""

import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for tests/
from auvsim.vehicles.vehicle import load_vehicle
from tests.test_reference_integration import mujoco_and_reference


def main() -> int:
    remus = load_vehicle("remus100")
    print("60 s zig-zag in current: max |heading error| (deg), max position error (m)")
    for integrator, dt in (("rk4", 0.01), ("rk4", 0.02), ("implicitfast", 0.01),
                           ("implicitfast", 0.005), ("euler", 0.005)):  # fmt: skip
        _, heading, position = mujoco_and_reference(remus, 60.0, dt, integrator)
        print(f"  {integrator:<13} dt {dt:<6} {heading:10.5f} {position:10.5f}")
    print("order from halving dt (20 s, position error)")
    for integrator, dt in (("implicitfast", 0.01), ("rk4", 0.02)):
        errors = [mujoco_and_reference(remus, 20.0, h, integrator, every=round(0.2 / h))[2]
                  for h in (dt, dt / 2)]  # fmt: skip
        print(
            f"  {integrator:<13} dt {dt} -> {dt / 2}: order {math.log2(errors[0] / errors[1]):.2f}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())

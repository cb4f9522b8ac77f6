"""The roll mode (issue #15): the fins' linear roll damping K_up against the 6-DOF free roll
decay (the one-degree-of-freedom roll model as the known answer), and the tracking scenario's
roll and rudder after the current window."""

import math

import numpy as np
import pytest

from auvsim.experiments.runner import run_scenario
from auvsim.experiments.scenarios import load_scenario
from auvsim.physics.frames import mujoco_quat_from_euler
from auvsim.sim.simulation import Simulation


class _RolledStart(Simulation):
    """Starts rolled 2 deg to starboard."""

    def reset(self, heading_rad=0.0, speed_mps=None, depth_m=10.0):
        super().reset(heading_rad, speed_mps, depth_m)
        self.data.qpos[3:7] = mujoco_quat_from_euler(math.radians(2.0), 0.0, heading_rad)


def roll_model(vehicle, speed: float) -> tuple[float, float]:
    """Decay rate (1/s) and period (s) of J pdot = K_up U p - W z_G phi, J = Ixx + m z_G^2 -
    K_pdot about the CB; K_p|p| is negligible at these rates."""
    mass, cg, inertia = vehicle.mass_properties()
    j = inertia[0, 0] + mass * cg[2] ** 2 - vehicle.coefficients.get("K_pdot")
    stiffness = -mass * float(vehicle.model.opt.gravity[2]) * cg[2]
    rate = vehicle.coefficients.get("K_up") * speed / (2.0 * j)
    return rate, 2.0 * math.pi / math.sqrt(stiffness / j - rate * rate)


@pytest.mark.parametrize("speed", [0.5, 1.5])
def test_free_roll_decays_as_the_fins_roll_damping_says(sailfish, speed):
    run = _RolledStart(sailfish).run(30.0, 0.0, speed_mps=speed)
    t, roll = run["t_s"], run["roll_deg"]
    peaks = np.nonzero((roll[1:-1] > roll[:-2]) & (roll[1:-1] >= roll[2:]) & (roll[1:-1] > 0.02))
    peaks = peaks[0] + 1
    assert len(peaks) >= 4
    rate = np.polyfit(t[peaks], np.log(roll[peaks]), 1)[0]
    expected_rate, expected_period = roll_model(sailfish, speed)
    assert rate == pytest.approx(expected_rate, rel=0.1)
    assert np.mean(np.diff(t[peaks])) == pytest.approx(expected_period, rel=0.03)


@pytest.fixture(scope="module")
def tracking_runs():
    return {name: run_scenario(load_scenario(name), "pid").trajectory for name in
            ("tracking", "tracking_current")}  # fmt: skip


def test_roll_and_rudder_settle_after_the_current_window(tracking_runs):
    """The current (250-280 s) swings the hull in roll as it speeds up and stops; after it the
    roll and the rudder are back to what the still-water run shows (before the fins' roll
    damping: roll 1.9-3.0 deg peak to peak and 16.6 deg of rudder travel over 300-400 s)."""
    still, current = tracking_runs["tracking"], tracking_runs["tracking_current"]
    t = current["t_s"]
    after = t >= 300.0

    def travel(run) -> float:
        return float(np.sum(np.abs(np.diff(run["rudder_deg"][after]))))

    assert np.ptp(current["roll_deg"][after]) < 1.5 * np.ptp(still["roll_deg"][after])
    assert travel(current) < 1.5 * travel(still)


def test_roll_in_the_current_ramp_is_bounded_by_the_tilt_it_imposes(tracking_runs):
    """While the water accelerates laterally at a, its force acts at the CB and the hull's
    inertia at the CG: the quasi-static tilt is a/g. The 2 s smoothstep to 0.5 m/s toward
    45 deg peaks at 1.5 x 0.5 / 2 m/s^2, sin(45 deg) of it across the hull (heading near 0 at
    250 s and 280 s); the dynamic response stays within twice the static tilt."""
    run = tracking_runs["tracking_current"]
    t = run["t_s"]
    heading = run["heading_deg"][np.searchsorted(t, 250.0)]
    assert abs((heading + 180.0) % 360.0 - 180.0) < 5.0
    tilt_deg = math.degrees(1.5 * 0.5 / 2.0 * math.sin(math.radians(45.0)) / 9.81)
    window = (t >= 245.0) & (t < 300.0)
    peak = np.max(np.abs(run["roll_deg"][window]))
    assert tilt_deg < peak < 2.0 * tilt_deg

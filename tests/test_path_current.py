"""Path following in a cross current, closed loop on the simulation, against the analytic answer.

Holding a straight leg in a current with a component V across it needs a crab angle
asin(V / U) (U the speed through the water). Plain LOS makes that angle only out of the
cross-track error, psi - leg = atan(-e / lookahead), so in steady state
e = lookahead tan(asin(V / U)); integral LOS carries the angle in its integral state and
drives e to zero.
"""

import math

import pytest

from auvsim.experiments.runner import run_scenario
from auvsim.experiments.scenarios import parse_scenario

SPEED_MPS, CROSS_MPS, LOOKAHEAD_M = 1.5, 0.3, 8.0


def leg_north(integral_gain_mps: float, current_dir_deg: float = 90.0) -> dict:
    return {
        "name": "leg_in_cross_current",
        "description": "one northward leg, current toward east",
        "paper": "-",
        "duration_s": 150.0,
        "speed_mps": SPEED_MPS,
        "control_period_s": 0.1,
        "current": {"speed_mps": CROSS_MPS, "direction_deg": current_dir_deg},
        "guidance": {
            "waypoints_ne_m": [[0.0, 0.0], [1000.0, 0.0]],
            "lookahead_m": LOOKAHEAD_M,
            "acceptance_m": 5.0,
            "integral_gain_mps": integral_gain_mps,
        },
        "analysis": {"kind": "path", "window_s": [0.0, 150.0], "steady_window_s": [100.0, 150.0]},
    }


@pytest.fixture(scope="module")
def runs():
    return {
        gain: run_scenario(parse_scenario(leg_north(gain), "test"), "pid")
        for gain in (0.0, SPEED_MPS / 4.0)
    }


def test_plain_los_keeps_the_analytic_offset(runs):
    expected = LOOKAHEAD_M * math.tan(math.asin(CROSS_MPS / SPEED_MPS))  # 1.633 m, to starboard
    steady = runs[0.0].metrics["cross_track_steady_mean_m"]
    assert steady == pytest.approx(expected, rel=0.02)


def test_integral_los_removes_it_and_its_integral_holds_the_crab_angle(runs):
    result = runs[SPEED_MPS / 4.0]
    assert abs(result.metrics["cross_track_steady_mean_m"]) < 0.01
    traj = result.trajectory
    # with e = 0, psi - leg = -atan(sigma y / lookahead) = -asin(V / U)
    crab = math.atan(SPEED_MPS / 4.0 * traj["los_integral_s"][-1] / LOOKAHEAD_M)
    assert crab == pytest.approx(math.asin(CROSS_MPS / SPEED_MPS), rel=0.02)
    assert traj["heading_deg"][-1] == pytest.approx(
        360.0 - math.degrees(math.asin(CROSS_MPS / SPEED_MPS)), abs=0.2
    )


def test_a_current_along_the_leg_leaves_no_offset_and_adds_to_the_ground_speed():
    along = run_scenario(parse_scenario(leg_north(0.0, current_dir_deg=0.0), "test"), "pid")
    assert abs(along.metrics["cross_track_steady_mean_m"]) < 0.01
    traj = along.trajectory
    north_speed = (traj["x_m"][-1] - traj["x_m"][-501]) / (traj["t_s"][-1] - traj["t_s"][-501])
    assert north_speed == pytest.approx(SPEED_MPS + CROSS_MPS, rel=1e-3)  # the current is felt

"""Every controller closes the yaw loop on the REMUS simulation (tuned parameters)."""

import math

import numpy as np
import pytest

import controllers
from auvsim.experiments.autopilot import HeadingAutopilot
from auvsim.experiments.runner import make_controller
from auvsim.experiments.tuned import tuned_parameters
from auvsim.physics.currents import CurrentSpec
from auvsim.sim.simulation import Simulation

STEP_DEG = 30.0


@pytest.mark.parametrize("current", [None, CurrentSpec(0.5, 45.0)], ids=["still", "current"])
@pytest.mark.parametrize("name", list(controllers.REGISTRY))
def test_thirty_degree_heading_change_settles_within_one_degree(remus, name, current):
    assert tuned_parameters("remus100", name), "no tuned parameters shipped for REMUS"
    ctrl = make_controller(name, remus, 0.1)
    autopilot = HeadingAutopilot(ctrl, lambda s: math.radians(STEP_DEG))
    traj = Simulation(remus, current).run(
        80.0, autopilot, speed_mps=1.5, extra_signals=autopilot.signals
    )
    heading = traj["heading_unwrapped_deg"]
    limit = math.degrees(remus.spec.rudder.limit_rad)
    assert np.max(np.abs(traj["rudder_cmd_deg"])) <= limit + 1e-9
    assert np.max(np.abs(heading[traj["t_s"] >= 60.0] - STEP_DEG)) < 1.0
    assert np.max(heading) - STEP_DEG < 0.5 * STEP_DEG  # it turns without gross overshoot

"""The linear yaw model `auvsim vehicle` reports against the 6-DOF simulation, with scipy as the
linear-systems oracle: a small rudder step on the Sailfish at 1.5 m/s."""

import math

import numpy as np
import pytest
from scipy import signal

from auvsim.sim.simulation import Simulation

SPEED_MPS, DURATION_S = 1.5, 8.0


def rudder_response(vehicle, rudder_deg: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Yaw rate and rudder angle (rad) of a rudder step, minus the same run at zero rudder."""
    runs = [
        Simulation(vehicle).run(DURATION_S, math.radians(d), speed_mps=SPEED_MPS)
        for d in (rudder_deg, 0.0)
    ]
    r = np.radians(runs[0]["r_dps"] - runs[1]["r_dps"])
    rudder = np.radians(runs[0]["rudder_deg"] - runs[1]["rudder_deg"])
    return runs[0]["t_s"], r, rudder


def linear_prediction(vehicle, t, rudder) -> np.ndarray:
    ym = vehicle.yaw_model(SPEED_MPS)
    _, r, _ = signal.lsim(signal.lti([ym.k1, ym.k0], [ym.b2, ym.b1, ym.b0]), rudder, t)
    return r


@pytest.fixture(scope="module")
def responses(sailfish):
    return {deg: rudder_response(sailfish, deg) for deg in (0.1, 0.5)}


def test_small_rudder_step_follows_the_linear_model(sailfish, responses):
    t, r, rudder = responses[0.1]
    predicted = linear_prediction(sailfish, t, rudder)
    late = t >= 1.0  # past the servo's first samples
    assert np.max(np.abs(r[late] / predicted[late] - 1.0)) < 0.03
    assert abs(r[-1]) > math.radians(0.25)  # a real turn, growing (the hull is slightly unstable)


def test_the_gap_is_nonlinearity_it_grows_with_the_rudder(sailfish, responses):
    gaps = {}
    for deg, (t, r, rudder) in responses.items():
        predicted = linear_prediction(sailfish, t, rudder)
        gaps[deg] = abs(r[-1] / predicted[-1] - 1.0)
    assert gaps[0.5] > 2.0 * gaps[0.1]

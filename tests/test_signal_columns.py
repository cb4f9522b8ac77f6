"""The controllers' inner signals are recorded with their units in the column names
(ctrl_<signal>_<unit>), and the units are the right ones: each checked against a relation
that holds in those units."""

import math
import re
from dataclasses import replace

import numpy as np
import pytest

import controllers
from auvsim.errors import InputError
from auvsim.experiments.autopilot import SIGNAL_UNITS, rudder_sign
from auvsim.experiments.runner import run_scenario
from auvsim.experiments.scenarios import load_scenario
from auvsim.vehicles.vehicle import load_vehicle

UNITS = {"rad", "rad_s", "rad_s2", "rad_per_rad", "nondim"}


@pytest.fixture(scope="module")
def runs():
    vehicle = load_vehicle("remus100")
    scenario = replace(load_scenario("heading_change"), duration_s=30.0)
    return vehicle, {name: run_scenario(scenario, name, vehicle) for name in controllers.REGISTRY}


def test_every_signal_column_carries_its_unit(runs):
    vehicle, results = runs
    for name, result in results.items():
        columns = [c for c in result.trajectory.columns if c.startswith("ctrl_")]
        made = controllers.make(name, sample_time_s=0.1, rudder_limit_rad=0.5,
                                rudder_sign=rudder_sign(vehicle))  # fmt: skip
        made.step(0.1, 0.0, 0.0, 0.0)
        # one column per signal the controller itself reports, each named with a unit
        assert sorted(columns) == sorted(f"ctrl_{s}_{SIGNAL_UNITS[s]}" for s in made.signals)
        for c in columns:
            signal = c.removeprefix("ctrl_")
            assert re.fullmatch(rf".+_({'|'.join(UNITS)})", signal), c


def test_the_units_hold(runs):
    vehicle, results = runs
    sign = rudder_sign(vehicle)
    adrc = results["adrc"].trajectory
    t = adrc["t_s"]
    late = t > 25.0
    # the TD tracks the desired heading (30 deg from t = 0) in radians
    np.testing.assert_allclose(adrc["ctrl_v1_rad"][late], math.radians(30.0), atol=1e-3)
    np.testing.assert_allclose(adrc["ctrl_v2_rad_s"][late], 0.0, atol=1e-3)
    # the command u is the rudder command in radians, heading-positive
    for name, result in results.items():
        tr = result.trajectory
        np.testing.assert_allclose(tr["ctrl_u_rad"], sign * np.radians(tr["rudder_cmd_deg"]),
                                   atol=1e-12, err_msg=name)  # fmt: skip
    # PID: its three terms add up to the command (in radians) where it is not clipped
    pid = results["pid"].trajectory
    total = pid["ctrl_p_rad"] + pid["ctrl_i_rad"] + pid["ctrl_d_rad"]
    free = np.abs(total) < vehicle.spec.rudder.limit_rad
    np.testing.assert_allclose(total[free], pid["ctrl_u_rad"][free], atol=1e-12)
    # the error is the desired minus the measured heading, in radians
    error = np.radians(pid["desired_heading_deg"] - pid["measured_heading_deg"])
    np.testing.assert_allclose(pid["ctrl_e_rad"], np.remainder(error + np.pi, 2 * np.pi) - np.pi,
                               atol=1e-9)  # fmt: skip


class Own:
    """A controller of a user's, with one signal of its own."""

    name, sample_time_s = "own", 0.1

    def __init__(self, units=None):
        if units is not None:
            self.signal_units = units

    def reset(self):
        pass

    def step(self, desired, heading, yaw_rate, applied):
        return 0.0

    @property
    def signals(self):
        return {"offset": 1.5}


def test_a_signal_of_ones_own_needs_a_unit():
    scenario = replace(load_scenario("heading_change"), duration_s=1.0)
    with pytest.raises(InputError, match="controller signal 'offset' has no unit"):
        run_scenario(scenario, Own())
    traj = run_scenario(scenario, Own({"offset": "m"})).trajectory
    assert np.all(traj["ctrl_offset_m"] == 1.5)


class ListSignals(Own):
    """A controller of a user's whose signals are a list, not a mapping."""

    name = "listing"

    @property
    def signals(self):
        return [1.5]


def test_a_controller_whose_signals_are_not_a_mapping_is_refused_by_name():
    scenario = replace(load_scenario("heading_change"), duration_s=1.0)
    expected = (r"controller 'listing' \(ListSignals\): its `signals` must be a mapping "
                r"\{signal name: number\} \(dict\[str, float\].* got a list: \[1\.5\]")  # fmt: skip
    with pytest.raises(InputError, match=expected):
        run_scenario(scenario, ListSignals())

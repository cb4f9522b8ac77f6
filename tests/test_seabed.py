"""The water ends at its stated depth: a hull at or below a depth profile's or a finite-depth
wave's water_depth_m, or a scenario's sensors seabed_depth_m, is refused at the start (the
field named, with the start depth's allowed range), and a run that reaches it stops like a
diverging one (its time and state named). The hull's radius is read here from the vehicle's
geometry file, not from the code under test."""

import dataclasses
import tomllib

import numpy as np
import pytest

from auvsim.errors import InputError, SimulationDiverged
from auvsim.experiments.runner import run_scenario
from auvsim.experiments.scenarios import load_scenario
from auvsim.physics.water import kinds as wk
from auvsim.physics.water import waves as ww
from auvsim.physics.water.field import WaterSpec
from auvsim.sim.simulation import Simulation


@pytest.fixture(scope="module")
def radius(sailfish) -> float:
    with open(sailfish.folder / "geometry.toml", "rb") as f:
        return tomllib.load(f)["hull"]["diameter_m"] / 2.0


BOTTOMS = {
    "power_law water_depth_m": wk.PowerLawProfile(0.5, 45.0, 30.0),
    "log_profile water_depth_m": wk.LogProfile(0.5, 45.0, 30.0),
    "regular wave water_depth_m": ww.RegularWave(1.0, 6.0, 90.0, water_depth_m=30.0),
    "sea water_depth_m": ww.IrregularSea(0.9, 3.0, 30.0, components=20, water_depth_m=30.0),
}


@pytest.mark.parametrize("field", list(BOTTOMS))
def test_a_start_with_the_hull_below_the_water_depth_is_refused(sailfish, radius, field):
    sim = Simulation(sailfish, WaterSpec((BOTTOMS[field],)))
    sim.reset(0.0, None, 30.0 - radius - 1e-3)  # just above: fine
    for depth in (30.0 - radius, 29.95, 30.0, 45.0):
        with pytest.raises(InputError, match=rf"depth_m .* {field} = 30 m: depth_m must be in"):
            sim.reset(0.0, None, depth)
    with pytest.raises(InputError, match=field):
        sim.run(1.0, depth_m=29.95)


def test_the_shallowest_stated_depth_counts(sailfish, radius):
    water = WaterSpec((wk.PowerLawProfile(0.5, 45.0, 50.0),
                       ww.RegularWave(1.0, 6.0, 90.0, water_depth_m=20.0)))  # fmt: skip
    sim = Simulation(sailfish, water)
    with pytest.raises(InputError, match="regular wave water_depth_m = 20 m"):
        sim.reset(0.0, None, 25.0)
    deep = Simulation(sailfish, WaterSpec((ww.RegularWave(1.0, 6.0, 90.0),)))  # infinite depth
    deep.reset(0.0, None, 5000.0)


def test_a_scenarios_seabed_refuses_its_start_depth(radius):
    scenario = load_scenario("path_tracking_sensors")
    sensors = dataclasses.replace(scenario.sensors, seabed_depth_m=scenario.depth_m + radius / 2)
    short = dataclasses.replace(scenario, sensors=sensors, duration_s=1.0)
    with pytest.raises(InputError, match="sensors seabed_depth_m"):
        run_scenario(short, "pid")
    fine = dataclasses.replace(sensors, seabed_depth_m=scenario.depth_m + 2 * radius)
    run_scenario(dataclasses.replace(short, sensors=fine), "pid")


def test_a_run_that_reaches_the_water_depth_stops_with_its_state(sailfish, radius):
    """Nose down from 20 m in 30 m of water: the run stops at the first control sample where
    the hull's lowest point (the nose, pitched down: a cylinder of the hull's radius between
    its ends, read here from the geometry file) reaches the bottom, with time and state."""
    with open(sailfish.folder / "geometry.toml", "rb") as f:
        hull = tomllib.load(f)["hull"]
    nose = hull["cb_from_nose_m"]
    sim = Simulation(sailfish, WaterSpec((wk.PowerLawProfile(0.5, 45.0, 30.0),)))
    with pytest.raises(SimulationDiverged, match="power_law water_depth_m = 30 m") as caught:
        sim.run(300.0, depth_m=20.0, pitch_command=lambda s: np.radians(-30.0))
    e = caught.value
    assert 0.0 < e.time_s < 300.0
    # a stop (a batch records it), its reason the message's, without the state
    assert e.stopped and e.reason in str(e) and "state:" not in e.reason
    pitch = np.radians(e.state["pitch_deg"])
    assert pitch < 0  # nose down: the nose is the lowest point
    lowest = e.state["z_m"] - nose * np.sin(pitch) + radius * np.cos(pitch)
    assert 30.0 <= lowest < 30.0 + 0.5  # at most one sample's descent past it
    # teeth: nose up from the same start the run completes
    sim.run(20.0, depth_m=20.0, pitch_command=lambda s: np.radians(10.0))


def test_a_water_too_shallow_for_any_start_says_so(sailfish, radius):
    """An attacker's find: a 1 m deep profile read 'depth_m must be in [1, 0.838) m', an empty
    range; now the water's depth is named as too shallow for the hull at all."""
    sim = Simulation(sailfish, WaterSpec((wk.PowerLawProfile(0.5, 45.0, 1.0),)))
    with pytest.raises(InputError, match=r"power_law water_depth_m = 1 m leaves no room") as e:
        sim.run(1.0, depth_m=1.0)
    assert f"must exceed {1.0 + radius:g} m" in str(e.value)


def test_a_3d_path_below_the_seabed_is_refused_before_the_run():
    """An attacker's find: helix_descent (waypoints down to 40 m) with a 25 m DVL seabed ran
    247 s and then stopped; now it is refused at the start, naming the waypoint and the bed."""
    scenario = load_scenario("helix_descent")
    deepest = max(w[2] for w in scenario.guidance.waypoints_ned_m)
    sensors = load_scenario("path_tracking_sensors").sensors
    shallow = dataclasses.replace(sensors, seabed_depth_m=deepest - 15.0)
    with pytest.raises(InputError, match=f"the deepest waypoint's depth {deepest:g} m"):
        run_scenario(dataclasses.replace(scenario, sensors=shallow), "pid")

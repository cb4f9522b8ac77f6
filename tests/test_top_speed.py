"""A held speed must be one the vehicle's full thrust can hold: its top speed, where the
propeller's max_thrust_N equals the axial drag, is computed from the vehicle's own data and
checked here against a straight run at full thrust that settles (from below and from above)
and against the closed form from the data files; a faster speed is refused before any run
(Simulation.run, a scenario's start check, the command line), naming speed_mps, the vehicle
and the allowed range."""

import dataclasses
import math
import tomllib

import numpy as np
import pytest

from auvsim.cli import main
from auvsim.errors import InputError
from auvsim.experiments.catalog import scenario_folder, shipped_scenarios
from auvsim.experiments.runner import check_start
from auvsim.experiments.scenarios import load_scenario
from auvsim.sim.simulation import Simulation
from auvsim.vehicles.vehicle import load_vehicle

VEHICLES = ("sailfish", "remus100")
LINEAR_DRAG = -20.0  # kg/s: an X_u term added to show the solve is not the closed form's


def closed_form(name: str, linear: float = 0.0) -> float:
    """From the data files: T = c u^2 + b u with c = -X_u|u| (hydrodynamics.toml), b = -X_u,
    T = max_thrust_N (vehicle.toml): u = (sqrt(b^2 + 4 c T) - b) / (2 c)."""
    folder = load_vehicle(name).folder
    with open(folder / "hydrodynamics.toml", "rb") as f:
        c = -tomllib.load(f)["coefficients"]["X_u|u|"]["value"]
    with open(folder / "vehicle.toml", "rb") as f:
        thrust = tomllib.load(f)["propeller"]["max_thrust_N"]
    b = -linear
    return (math.sqrt(b * b + 4 * c * thrust) - b) / (2 * c)


def plant(name: str, linear: float):
    v = load_vehicle(name)
    return v if linear == 0.0 else v.with_coefficients(v.coefficients.with_values({"X_u": linear}))


CASES = [(n, 0.0) for n in VEHICLES] + [("sailfish", LINEAR_DRAG)]


@pytest.mark.parametrize(("name", "linear"), CASES)
def test_the_top_speed_is_the_closed_forms(name, linear):
    assert plant(name, linear).top_speed_mps() == pytest.approx(closed_form(name, linear),
                                                                rel=1e-10)  # fmt: skip


@pytest.mark.parametrize(("name", "linear"), CASES)
@pytest.mark.parametrize("start", ["below", "above"])
def test_a_straight_run_at_full_thrust_settles_at_the_top_speed(name, linear, start):
    """The whole simulator (MuJoCo's integration of the rigid body with its added mass, the
    thrust actuator at its ctrlrange's top, the layer's every term, the depth hold's planes)
    settles within 1 % of it, from the nominal speed and from 30 % above. A PD rudder holds
    the heading: REMUS's propeller torque rolls it 17 deg, where the depth hold's planes
    would otherwise turn it in circles (and their drag, X_vr v r, is no straight line's)."""
    v = plant(name, linear)
    top, limit = v.top_speed_mps(), v.spec.rudder.limit_rad

    def rudder(s) -> float:  # a positive rudder turns the bow to port
        return float(np.clip(2.0 * s.heading_rad + 2.0 * s.nu[5], -limit, limit))

    speed = v.spec.nominal_speed_mps if start == "below" else 1.3 * top
    traj = Simulation(v).run(150.0, rudder, control_period_s=0.1, speed_mps=speed,
                             thrust_n=v.spec.max_thrust_n)  # fmt: skip
    assert np.abs(traj["r_dps"][traj["t_s"] >= 130.0]).max() < 0.01  # straight
    u = traj["u_mps"]
    late = u[traj["t_s"] >= 130.0]
    assert np.ptp(late) < 1e-3 * top  # settled
    assert late[-1] == pytest.approx(top, rel=0.01)
    assert (u[0] < top) == (start == "below")  # it came from that side


@pytest.mark.parametrize("name", VEHICLES)
def test_a_speed_beyond_the_top_speed_is_refused_by_the_run(name):
    v = load_vehicle(name)
    top = closed_form(name)
    message = (rf"speed_mps must be in \(0, {top:g}\] m/s: the {name}'s top speed, where its "
               rf"full thrust {v.spec.max_thrust_n:g} N equals its axial drag, got")  # fmt: skip
    with pytest.raises(InputError, match=message):
        Simulation(v).run(1.0, speed_mps=top * 1.001)
    Simulation(v).run(1.0, speed_mps=top * 0.999)  # just under: held
    # with a constant thrust the speed is only the start's (a coast-down): not refused
    Simulation(v).run(1.0, speed_mps=top * 1.2, thrust_n=0.0)


def test_the_command_line_refuses_a_speed_the_vehicle_cannot_hold(tmp_path, capsys):
    out = tmp_path / "out"
    rc = main(["simulate", "--speed-mps", "12", "--duration-s", "1", "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2
    assert f"speed_mps must be in (0, {closed_form('sailfish'):g}] m/s: the sailfish's" in err
    assert "Traceback" not in err
    assert not out.exists()


@pytest.mark.parametrize("name", VEHICLES)
def test_a_scenario_asking_more_than_its_vehicle_can_hold_is_refused_before_the_run(
        tmp_path, capsys, name):  # fmt: skip
    """A scenario TOML at 2.6 m/s: more than REMUS 100 holds (2.48 m/s), less than the
    Sailfish (2.85 m/s); at 12 m/s, refused for both. `auvsim run` exits 2, writing nothing."""
    text = (scenario_folder() / "tracking.toml").read_text()
    assert "\nspeed_mps = 1.5\n" in text
    for speed, refused in ((2.6, name == "remus100"), (12.0, True)):
        path = tmp_path / f"fast_{speed:g}.toml"
        path.write_text(text.replace("\nspeed_mps = 1.5\n", f"\nspeed_mps = {speed}\n", 1))
        scenario, vehicle = load_scenario(str(path)), load_vehicle(name)
        if not refused:
            check_start(scenario, vehicle)
            continue
        top = closed_form(name)
        with pytest.raises(InputError, match=rf"scenario .*: speed_mps must be in \(0, {top:g}\]"):
            check_start(scenario, vehicle)
        out = tmp_path / f"out_{speed:g}"
        rc = main(["run", str(path), "--vehicle", name, "--out", str(out)])
        err = capsys.readouterr().err
        assert rc == 2 and f"the {name}'s top speed" in err and "Traceback" not in err, err
        assert not out.exists()


@pytest.mark.parametrize("name", VEHICLES)
@pytest.mark.parametrize("scenario", shipped_scenarios())
def test_every_shipped_scenario_is_within_its_vehicles_top_speed(scenario, name):
    s, v = load_scenario(scenario), load_vehicle(name)
    check_start(s, v)
    assert (s.speed_mps or v.spec.nominal_speed_mps) <= closed_form(name)
    # the same scenario just beyond the top speed is refused: the check looked at its speed
    with pytest.raises(InputError, match="speed_mps"):
        check_start(dataclasses.replace(s, speed_mps=closed_form(name) * 1.001), v)


def test_a_nominal_speed_above_the_top_speed_is_refused_at_load_naming_its_file(tmp_path):
    """An attacker's find: REMUS with nominal_speed_mps 2.6 loaded, then every run was refused
    as "speed_mps ... got 2.6" although the user gave no speed_mps."""
    from helpers import vehicle_variant

    top = closed_form("remus100")
    with pytest.raises(InputError, match=r"vehicle\.toml: \[vehicle\] nominal_speed_mps 2\.6 m/s "
                                         r"is above this vehicle's top speed, 2\.48452 m/s"):
        vehicle_variant(tmp_path, "remus100", {"vehicle": {"nominal_speed_mps": 2.6}})
    ok = vehicle_variant(tmp_path / "ok", "remus100", {"vehicle": {"nominal_speed_mps": top}})
    assert ok.spec.nominal_speed_mps == top

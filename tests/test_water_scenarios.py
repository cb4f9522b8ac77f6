"""The [water] table of scenarios and --water files: every kind loads into the WaterSpec the
Python API builds, bad values are refused naming the field, the water reaches the run."""

import csv
import math
import re
import shutil
import textwrap
import tomllib
from dataclasses import fields

import numpy as np
import pytest

from auvsim.cli import main
from auvsim.errors import InputError
from auvsim.experiments.catalog import scenario_folder
from auvsim.experiments.runner import scenario_simulation
from auvsim.experiments.scenarios import load_scenario, parse_scenario
from auvsim.experiments.water_tables import load_water, read_water
from auvsim.physics.currents import CurrentSpec
from auvsim.physics.water import kinds as wk
from auvsim.physics.water import waves as ww
from auvsim.physics.water.example_grid import PATH as EXAMPLE_GRID
from auvsim.physics.water.field import WaterSpec
from auvsim.physics.water.gridded import load_grid

# Each kind as TOML and as the Python API writes it.
KINDS = [
    (
        """
        [[water.depth_profile]]
        kind = "power_law"
        surface_speed_mps = 0.6
        direction_deg = 45
        water_depth_m = 40.0
        exponent = 0.2
        """,
        wk.PowerLawProfile(0.6, 45.0, 40.0, 0.2),
    ),
    (
        """
        [[water.depth_profile]]
        kind = "log"
        reference_speed_mps = 0.3
        direction_deg = -30.0
        water_depth_m = 25.0
        reference_height_m = 2.0
        roughness_m = 0.01
        """,
        wk.LogProfile(0.3, -30.0, 25.0, 2.0, 0.01),
    ),
    (
        """
        [[water.depth_profile]]
        kind = "table"
        rows = [[0, 0.4, 90], [20.0, 0.2, 100.0], [40.0, 0.05, 120.0]]
        """,
        wk.TabulatedProfile(((0.0, 0.4, 90.0), (20.0, 0.2, 100.0), (40.0, 0.05, 120.0))),
    ),
    (
        """
        [[water.shear]]
        speed_mps = 0.5
        direction_deg = 90.0
        rate_per_s = -0.01
        north_m = 10.0
        east_m = -5.0
        """,
        wk.LinearShear(0.5, 90.0, -0.01, 10.0, -5.0),
    ),
    (
        """
        [[water.eddy]]
        circulation_m2_s = 300.0
        core_radius_m = 60.0
        north_m = 100.0
        drift_east_mps = 0.05
        """,
        wk.LambOseenEddy(300.0, 60.0, 100.0, 0.0, 0.0, 0.05),
    ),
    (
        """
        [[water.shear]]
        speed_mps = 0.2
        direction_deg = 0.0
        rate_per_s = 0.02
        [water.shear.tide]
        period_s = 3600.0
        amplitude = 0.5
        phase_deg = 30.0
        mean = 1.0
        """,
        wk.LinearShear(0.2, 0.0, 0.02, tide=wk.Tide(3600.0, 0.5, 30.0, 1.0)),
    ),
    (
        """
        [water.sea]
        kind = "regular"
        height_m = 1.0
        period_s = 6.0
        direction_deg = 90.0
        phase_deg = 10.0
        water_depth_m = 30.0
        """,
        ww.RegularWave(1.0, 6.0, 90.0, 10.0, 30.0),
    ),
    (
        """
        [water.sea]
        kind = "irregular"
        hs_m = 0.8
        tp_s = 5.0
        direction_deg = 120.0
        gamma = 3.3
        spreading_s = 10.0
        components = 150
        seed = 4
        """,
        ww.IrregularSea(0.8, 5.0, 120.0, 3.3, 10.0, 150, 4),
    ),
    (
        """
        [water.sea]
        kind = "irregular"
        sea_state = 3
        direction_deg = 90.0
        """,
        ww.wmo_sea(3, direction_deg=90.0),
    ),
]


def water(text: str, folder=None) -> WaterSpec:
    return read_water("w.toml", tomllib.loads(textwrap.dedent(text))["water"], folder)


@pytest.mark.parametrize(("text", "expected"), KINDS)
def test_every_kind_loads_into_the_spec_the_python_api_builds(text, expected):
    assert water(text) == WaterSpec((expected,))


def test_the_irregular_sea_from_toml_has_the_same_components():
    """Equal specs, and so the same kernel rows (a seeded draw): the sea is the same sea."""
    spec = water(KINDS[-2][0]).parts[0]
    assert np.array_equal(spec.components_array(), KINDS[-2][1].components_array())
    code3 = water(KINDS[-1][0]).parts[0]
    assert ww.WMO_HS_BANDS_M[3][0] < code3.hs_m < ww.WMO_HS_BANDS_M[3][1]


def same_grid(a: wk.GriddedField, b: wk.GriddedField) -> bool:
    arrays = ("u_north", "u_east")
    plain = all(getattr(a, f.name) == getattr(b, f.name) for f in fields(a) if f.name not in arrays)
    return plain and all(np.array_equal(getattr(a, n), getattr(b, n)) for n in arrays)


def test_a_grid_path_is_taken_from_the_toml_files_folder(tmp_path):
    (tmp_path / "currents").mkdir()
    shutil.copy(EXAMPLE_GRID, tmp_path / "currents" / "eddy.nc")
    (tmp_path / "water.toml").write_text(
        '[water.grid]\npath = "currents/eddy.nc"\n[water.grid.tide]\nperiod_s = 7200.0\n'
    )
    (grid,) = load_water(tmp_path / "water.toml").parts
    expected = load_grid(tmp_path / "currents" / "eddy.nc", tide=wk.Tide(7200.0))
    assert same_grid(grid, expected)


def test_a_missing_netcdf_file_is_refused_with_its_path(tmp_path):
    (tmp_path / "water.toml").write_text('[water.grid]\npath = "nowhere/eddy.nc"\n')
    with pytest.raises(InputError) as exc:
        load_water(tmp_path / "water.toml")
    assert "water.grid.path" in str(exc.value)
    assert str(tmp_path / "nowhere" / "eddy.nc") in str(exc.value)


def test_a_file_that_is_not_netcdf_is_refused_naming_it(tmp_path):
    (tmp_path / "eddy.nc").write_text("not a grid")
    (tmp_path / "water.toml").write_text('[water.grid]\npath = "eddy.nc"\n')
    with pytest.raises(InputError, match=r"water.grid.path: .*eddy.nc is not a readable NetCDF"):
        load_water(tmp_path / "water.toml")


def test_the_common_tide_goes_to_every_part_without_its_own():
    spec = water(
        """
        [[water.shear]]
        speed_mps = 0.2
        direction_deg = 0.0
        rate_per_s = 0.01
        [[water.eddy]]
        circulation_m2_s = 100.0
        core_radius_m = 50.0
        [water.eddy.tide]
        period_s = 1000.0
        [water.sea]
        kind = "regular"
        height_m = 1.0
        period_s = 6.0
        [water.tide]
        period_s = 44712.0
        amplitude = 0.5
        """
    )
    shear, eddy, wave = spec.parts
    assert shear.tide == wk.Tide(44712.0, 0.5)
    assert eddy.tide == wk.Tide(1000.0)
    assert isinstance(wave, ww.RegularWave)  # waves carry no tide


SHEAR = "[[water.shear]]\nspeed_mps = 0.2\ndirection_deg = 0.0\nrate_per_s = 0.01\n"
EDDY = "[[water.eddy]]\ncirculation_m2_s = 100.0\ncore_radius_m = 50.0\n"
SEA = '[water.sea]\nkind = "irregular"\n'


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (SHEAR.replace("0.01",
         "0.5"), r"water.shear\[0\].rate_per_s must be a number in \[-0.1, 0.1\] 1/s"),
        (SHEAR + SHEAR.replace("0.2",
         "7.0"), r"water.shear\[1\].speed_mps must be a number in \[0, 5\]"),
        (EDDY.replace("50.0",
         "0.5"), r"water.eddy\[0\].core_radius_m must be a number in \[1, 500000\]"),
        (EDDY + "spin = 3\n", r"unknown field\(s\) in \[water.eddy\[0\]\]: \['spin'\]"),
        (EDDY.replace("100.0", "true"), r"water.eddy\[0\].circulation_m2_s must be a number"),
        (SHEAR + "[water.shear.tide]\nperiod_s = 60.0\n",
         r"water.shear\[0\].tide.period_s must be a number in \[600,"),
        (SEA + "sea_state = 10\n", r"water.sea.sea_state must be an integer in \[1, 9\]"),
        (SEA + "sea_state = 3\nhs_m = 1.0\n",
         "water.sea: give sea_state or hs_m and tp_s, not both"),
        (SEA + "hs_m = 1.0\n",
         "water.sea: an irregular sea needs sea_state, or both hs_m and tp_s"),
        (SEA + "hs_m = 1.0\ntp_s = 0.1\n", r"water.sea.tp_s must be a number in \[0.5, 30\] s"),
        (SEA + "hs_m = 1.0\ntp_s = 5.0\ngamma = 9\n",
         r"water.sea.gamma must be a number in \[1, 7\]"),
        (SEA + "hs_m = 1.0\ntp_s = 5.0\ncomponents = 0\n",
         r"water.sea.components must be an integer in \[1, 2000\]"),
        ('[water.sea]\nkind = "choppy"\n', 'water.sea.kind must be one of "regular", "irregular"'),
        ('[water.sea]\nkind = "regular"\nheight_m = 1.0\nperiod_s = 5.0\nwater_depth_m = 0.5\n',
         r"water.sea.water_depth_m must be a number in \[1, 11000\] m"),
        ('[[water.depth_profile]]\nkind = "log"\nreference_speed_mps = 0.3\ndirection_deg = 0\n'
         "water_depth_m = 20\nreference_height_m = 0.0001\nroughness_m = 0.01\n",
         r"water.depth_profile\[0\]: log_profile reference_height_m must be in \(0.01, 20\]"),
        ('[[water.depth_profile]]\nkind = "table"\nrows = [[10, 0.3, 0], [5, 0.2, 0]]\n',
         r"water.depth_profile\[0\]: profile rows\[1\].depth_m \(5.0\) must be deeper"),
        ('[[water.depth_profile]]\nkind = "table"\nrows = [[0, 0.3, 0], [5, 9.0, 0]]\n',
         r"water.depth_profile\[0\].rows\[1\].speed_mps must be a number in \[0, 5\]"),
        ("[water]\nshear = 3\n", "water.shear must be tables"),
        ("[water]\nswell = 3\n", r"unknown field\(s\) in \[water\]: \['swell'\]"),
    ],
)  # fmt: skip
def test_bad_water_is_refused_naming_the_file_and_field(text, message):
    with pytest.raises(InputError) as exc:
        water(text)
    assert str(exc.value).startswith("w.toml: "), exc.value
    assert re.search(message, str(exc.value)), exc.value


def test_the_examples_in_example_toml_are_valid_as_written():
    """Uncommenting the example's [water] block gives a scenario that loads (the comments
    cannot drift from the schema)."""
    text = (scenario_folder() / "example.toml").read_text()
    block = re.search(r"^# \[\[water\.depth_profile\]\].*?(?=^\[waves\])", text, re.S | re.M)
    assert block is not None
    uncommented = "\n".join(line[2:] for line in block.group(0).splitlines() if line)
    s = parse_scenario(tomllib.loads(text + uncommented), "example.toml", scenario_folder())
    kinds = [type(p) for p in s.water.parts]
    assert kinds == [wk.PowerLawProfile, wk.TabulatedProfile, wk.LinearShear, wk.LambOseenEddy,
                     wk.GriddedField, ww.IrregularSea]  # fmt: skip
    assert all(p.tide == wk.Tide(44712.0) for p in s.water.parts[:5])


def test_the_scenarios_water_reaches_the_simulation_beside_its_current(sailfish):
    text = (scenario_folder() / "heading_change_current.toml").read_text() + SHEAR
    s = parse_scenario(tomllib.loads(text), "x.toml")
    sim = scenario_simulation(s, sailfish)
    assert sim.water_spec == WaterSpec.of(s.current) + WaterSpec((wk.LinearShear(0.2, 0.0, 0.01),))
    # at the origin at 10 s (current on, ramp done): 0.5 m/s toward 45 deg plus 0.2 north
    v = sim.water.velocity(np.zeros(3), 10.0)
    expected = 0.5 * np.array([math.cos(math.pi / 4), math.sin(math.pi / 4), 0.0])
    np.testing.assert_allclose(v, expected + np.array([0.2, 0.0, 0.0]), atol=1e-12)
    # without [water] the run gets the CurrentSpec as before
    assert scenario_simulation(load_scenario("heading_change_current"), sailfish).water_spec == (
        WaterSpec.of(s.current)
    )


def first_row(path) -> dict[str, float]:
    with open(path) as f:
        return {k: float(v) for k, v in next(csv.DictReader(f)).items()}


def test_simulate_takes_a_water_file(tmp_path, capsys):
    east = SHEAR.replace("0.2", "0.3").replace("0.0\nrate", "90.0\nrate")  # 0.3 m/s east
    (tmp_path / "water.toml").write_text(east)
    out = tmp_path / "out"
    args = ["simulate", "--duration-s", "1", "--current-speed-mps", "0.4", "--out", str(out)]
    assert main([*args, "--water", str(tmp_path / "water.toml")]) == 0
    row = first_row(out / "trajectory.csv")
    # 0.4 north (the command line's current) plus 0.3 east (the shear at the origin)
    assert row["current_speed_mps"] == pytest.approx(0.5, abs=1e-9)
    assert row["current_dir_deg"] == pytest.approx(math.degrees(math.atan2(0.3, 0.4)), abs=1e-6)


@pytest.mark.parametrize("command", [["simulate", "--duration-s", "1"], ["run", "heading_change"]])
def test_a_bad_water_file_exits_2_naming_the_field(tmp_path, capsys, command):
    path = tmp_path / "water.toml"
    path.write_text(EDDY.replace("50.0", "-3.0"))
    out = tmp_path / "out"
    assert main([*command, "--water", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"{path}: water.eddy[0].core_radius_m must be a number in [1, 500000] m" in err, err
    assert not out.exists()
    path.write_text("[current]\nspeed_mps = 0.3\n")
    assert main([*command, "--water", str(path), "--out", str(out)]) == 2
    assert "unknown field(s) in the top level: ['current']; known: water" in capsys.readouterr().err
    assert main([*command, "--water", str(tmp_path / "none.toml"), "--out", str(out)]) == 2
    assert f"water file {tmp_path / 'none.toml'} does not exist" in capsys.readouterr().err


def test_a_current_only_scenario_is_unchanged():
    for name in ("heading_change_current", "tracking_current", "tracking_current_change"):
        s = load_scenario(name)
        assert s.water.is_still
        assert isinstance(s.current, CurrentSpec)


def test_the_run_record_says_what_water_the_hull_moved_in(tmp_path):
    """Found by a newcomer: a run with --water left no trace of it in its files."""
    import json

    from auvsim.physics.water import kinds as wk
    from auvsim.physics.water.field import WaterSpec
    from auvsim.sim.simulation import Simulation
    from auvsim.vehicles.vehicle import load_vehicle

    shear = wk.LinearShear(0.3, 90.0, 0.01)
    traj = Simulation(load_vehicle("sailfish"), WaterSpec((shear,))).run(1.0, rudder=0.0)
    traj.save(tmp_path / "r", "run")
    meta = json.loads((tmp_path / "r" / "run.json").read_text())
    assert meta["water"] == [{"kind": "LinearShear", "speed_mps": 0.3, "direction_deg": 90.0,
                              "rate_per_s": 0.01, "north_m": 0.0, "east_m": 0.0, "tide": None}]
    # and a nested part (its tide) and a sea, as plain JSON (a newcomer read Python reprs)
    tide = wk.Tide(period_s=44_700.0, amplitude=0.5, phase_deg=0.0, mean=1.0)
    sea = ww.IrregularSea(0.9, 3.0, 30.0, components=20)
    both = WaterSpec((wk.LinearShear(0.3, 90.0, 0.01, tide=tide), sea)).description()
    assert both[0]["tide"] == {"kind": "Tide", "period_s": 44_700.0, "amplitude": 0.5,
                               "phase_deg": 0.0, "mean": 1.0}
    assert both[1]["kind"] == "IrregularSea" and both[1]["hs_m"] == 0.9
    assert json.loads(json.dumps(both)) == both
    still = Simulation(load_vehicle("sailfish")).run(1.0, rudder=0.0)
    assert still.meta["water"] == []

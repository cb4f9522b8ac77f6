"""Scenario files: the shipped ones load; a bad field is reported by name."""

import math
import re
import tomllib

import pytest

from auvsim.errors import InputError
from auvsim.experiments import schema as sc
from auvsim.experiments.scenarios import (
    SCHEMA,
    Scenario,
    load_scenario,
    parse_scenario,
    scenario_folder,
    shipped_scenarios,
)
from auvsim.physics.water.example_grid import PATH as EXAMPLE_GRID


def base() -> dict:
    return tomllib.loads((scenario_folder() / "heading_change.toml").read_text())


def test_every_shipped_scenario_loads():
    names = shipped_scenarios()
    assert {"heading_change", "tracking_current", "lake_40", "path_tracking", "tuning"} <= set(
        names
    )
    for n in names:
        assert load_scenario(n).name == n


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda d: d.update(duration_s=-5.0), "duration_s must be a number in (0, 100000] s"),
        (lambda d: d.pop("duration_s"), "duration_s is required"),
        (lambda d: d.update(control_period_s="fast"), "control_period_s must be a number"),
        (lambda d: d["reference"].update(kind="spiral"), "reference.kind"),
        (lambda d: d["analysis"].update(kind="vibes"), "analysis.kind"),
        (lambda d: d["analysis"].update(window_s=[0.0, 500.0]), "analysis.window_s"),
        (
            lambda d: d.update(current={"speed_mps": -1.0}),
            "current.speed_mps must be a number in [0, 5] m/s",
        ),
        (lambda d: d.update(current={"speed_mps": float("nan")}), "speed_mps must be"),
        (lambda d: d.update(colour="red"), "unknown field(s) in the top level: ['colour']"),
        (lambda d: d["analysis"].update(windw_s=[0, 1]), "unknown field(s) in [analysis]"),
        (
            lambda d: d.update(guidance={"waypoints_ne_m": [[0, 0], [1, 0]], "lookahead_m": 5.0}),
            "exactly one of",
        ),
    ],
)
def test_bad_field_is_named(change, message):
    data = base()
    change(data)
    with pytest.raises(InputError, match=re.escape(message)):
        parse_scenario(data, "test.toml")


def test_unknown_scenario_lists_the_shipped_ones():
    with pytest.raises(InputError, match="heading_change"):
        load_scenario("no_such_scenario")


# -- the audit's probes (issue #10): each is refused, before anything runs, naming the field --


def minimal() -> dict:
    return {
        "name": "t",
        "duration_s": 60.0,
        "reference": {"kind": "steps", "steps": [[0.0, 30.0]]},
        "analysis": {"kind": "step", "target_deg": 30.0},
    }


def full() -> dict:
    """Every table, every key (test_the_test_scenarios_cover_every_key checks it)."""
    return {
        "name": "full",
        "description": "every key",
        "paper": "-",
        "tags": ["a", "b"],
        "vehicle": "remus100",
        "tuning_profile": "lake",
        "duration_s": 60.0,
        "dt_s": 0.01,
        "control_period_s": 0.25,
        "speed_mps": 1.2,
        "depth_m": 5.0,
        "initial_heading_deg": 10.0,
        "reference": {"kind": "steps", "steps": [[0.0, 30.0], [40.0, 50.0]]},
        "current": {
            "speed_mps": 0.2,
            "direction_deg": 45.0,
            "vertical_up_mps": 0.01,
            "changes": [[10.0, 0.4, 90.0], [20.0, 0.1, 80.0]],
            "ramp_s": 3.0,
            "gauss_markov": {
                "speed_sigma_mps": 0.05,
                "direction_sigma_deg": 4.0,
                "tau_s": 20.0,
                "seed": 5,
            },
        },
        "waves": {"rudder_moment_fraction": 0.1, "peak_period_s": 5.0, "components": 20, "seed": 2},
        "sensor": {"heading_noise_deg": 0.3, "seed": 4},
        "analysis": {
            "kind": "step",
            "window_s": [0.0, 40.0],
            "step_time_s": 0.0,
            "start_deg": 10.0,
            "target_deg": 30.0,
            "final_window_s": 5.0,
            "band_deg": 1.0,
            "steady_window_s": [20.0, 40.0],
        },
    }


def variants() -> list[dict]:
    """full() and its other layouts: sine reference, guidance and path analysis, tracking,
    a windowed current, a 3-D path and mission analysis."""
    sine = full()
    sine["reference"] = {
        "kind": "sine",
        "amplitude_deg": 8.0,
        "period_s": 50.0,
        "offset_deg": 5.0,
        "start_s": 1.0,
    }
    sine["analysis"] = {"kind": "tracking", "window_s": [0.0, 60.0]}
    path = full()
    del path["reference"]
    path["guidance"] = {
        "waypoints_ne_m": [[0.0, 0.0], [60.0, 0.0]],
        "lookahead_m": 8.0,
        "acceptance_m": 5.0,
        "integral_gain_mps": 0.1,
    }
    path["analysis"] = {"kind": "path", "window_s": [0.0, 60.0], "steady_window_s": [30.0, 60.0]}
    windowed = full()
    del windowed["current"]["changes"]
    windowed["current"]["window_s"] = [10.0, 30.0]
    sensed = full()  # [sensors] replaces [sensor]
    del sensed["sensor"]
    clock = {"rate_hz": 20.0, "latency_s": 0.05}
    sensed["sensors"] = {
        "seed": 3,
        "seabed_depth_m": 40.0,
        "ahrs": {"heading_noise_deg": 0.5, "heading_bias_deg": 0.2, "attitude_noise_deg": 0.1,
                 "attitude_bias_deg": 0.0, **clock},
        "gyro": {"noise_dps": 0.01, "bias_dps": 0.001, "bias_walk_dps_rts": 1e-4, **clock},
        "depth": {"noise_m": 0.01, "bias_m": 0.05, **clock},
        "dvl": {"mode": "water", "noise_fraction": 0.002, "noise_mps": 0.001,
                "bottom_range_m": 60.0, **clock},
        "gnss": {"noise_m": 2.0, "surface_depth_m": 0.3, **clock},
    }
    mission = full()
    del mission["reference"]
    mission["guidance"] = {
        "waypoints_ned_m": [[0.0, 0.0, 5.0], [60.0, 0.0, 8.0]],
        "lookahead_m": 8.0,
        "vertical_lookahead_m": 10.0,
        "acceptance_m": 5.0,
        "integral_gain_mps": 0.1,
        "vertical_integral_gain_mps": 0.1,
    }
    mission["analysis"] = {"kind": "mission", "window_s": [0.0, 60.0], "reach_radius_m": 4.0}
    return [full(), sine, path, windowed, sensed, mission, *watery()]


def watery() -> list[dict]:
    """full() with moving water: every kind, each layout of the sea and of a depth profile."""
    tide = {"period_s": 3600.0, "amplitude": 0.5, "phase_deg": 10.0, "mean": 1.0}
    profiles = [
        {"kind": "power_law", "surface_speed_mps": 0.4, "direction_deg": 10.0,
         "water_depth_m": 40.0, "exponent": 0.2, "tide": dict(tide)},
        {"kind": "log", "reference_speed_mps": 0.3, "direction_deg": 20.0, "water_depth_m": 30.0,
         "reference_height_m": 2.0, "roughness_m": 0.01},
        {"kind": "table", "rows": [[0.0, 0.3, 10.0], [20.0, 0.1, 30.0]]},
    ]  # fmt: skip
    every = full()
    every["water"] = {
        "depth_profile": profiles,
        "shear": [{"speed_mps": 0.2, "direction_deg": 90.0, "rate_per_s": 0.01,
                   "north_m": 5.0, "east_m": -5.0, "tide": dict(tide)}],
        "eddy": [{"circulation_m2_s": 300.0, "core_radius_m": 60.0, "north_m": 100.0,
                  "east_m": 5.0, "drift_north_mps": 0.05, "drift_east_mps": -0.05,
                  "tide": dict(tide)}],
        "grid": {"path": str(EXAMPLE_GRID), "origin_lat_deg": 60.0, "origin_lon_deg": 5.0,
                 "tide": dict(tide)},
        "tide": dict(tide),
        "sea": {"kind": "irregular", "hs_m": 0.8, "tp_s": 5.0, "direction_deg": 30.0,
                "gamma": 3.3, "spreading_s": 10.0, "components": 20, "seed": 3,
                "water_depth_m": 50.0},
    }  # fmt: skip
    coded = full()
    coded["water"] = {"sea": {"kind": "irregular", "sea_state": 3, "components": 10}}
    regular = full()
    regular["water"] = {"sea": {"kind": "regular", "height_m": 1.0, "period_s": 6.0,
                                "direction_deg": 90.0, "phase_deg": 5.0, "water_depth_m": 30.0,
                                "update_period_s": 0.1}}
    return [every, coded, regular]


def refused(data: dict, message: str) -> str:
    with pytest.raises(InputError, match=re.escape(message)) as caught:
        parse_scenario(data, "test.toml")
    return str(caught.value)


def test_the_test_scenarios_are_valid():
    for data in [minimal(), *variants()]:
        assert isinstance(parse_scenario(data, "test.toml"), Scenario)
    s = parse_scenario(variants()[3], "test.toml")
    assert [c.time_s for c in s.current.changes] == [10.0, 30.0]  # the window, as changes


FIELDS = {
    (t.path, f.key): f
    for entry in SCHEMA
    for t in (entry.tables if isinstance(entry, sc.Variants) else (entry,))
    for f in t.fields
}


def keys_in(data: dict, path: str = "") -> set[tuple[str, str]]:
    """(table, key) of every key, a nested table under the table its field refers to."""
    out = set()
    for k, v in data.items():
        out.add((path, k))
        f = FIELDS.get((path, k))
        inner = f.table if isinstance(f, sc.Subtable | sc.Subtables) else f"{path}.{k}"
        for item in v if isinstance(v, list) else [v]:
            if isinstance(item, dict):
                out |= keys_in(item, inner.lstrip("."))
    return out


def test_the_test_scenarios_cover_every_key():
    """So the nan test below reaches every number of every layout."""
    schema_keys = {
        (t.path, f.key)
        for entry in SCHEMA
        for t in (entry.tables if isinstance(entry, sc.Variants) else (entry,))
        for f in t.fields
    } | {(e.path, "kind") for e in SCHEMA if isinstance(e, sc.Variants)}
    assert set().union(*(keys_in(d) for d in variants())) == schema_keys


SEED_RULE = "must be an integer in [0, 4294967295]"


@pytest.mark.parametrize("table", ["sensor", "waves", "current.gauss_markov"])
@pytest.mark.parametrize("seed", [-1, 1.7, 3.0, 2**32, True, "7", float("nan")])
def test_seeds_are_integers_in_the_stated_range(table, seed):
    data = full()
    where = data
    for part in table.split("."):
        where = where[part]
    where["seed"] = seed
    refused(data, f"test.toml: {table}.seed {SEED_RULE}, got {seed!r}")


@pytest.mark.parametrize("seed", [0, 2**32 - 1])
def test_seeds_on_the_edges_are_accepted(seed):
    data = full()
    data["sensor"]["seed"] = data["waves"]["seed"] = seed
    data["current"]["gauss_markov"]["seed"] = seed
    s = parse_scenario(data, "test.toml")
    assert s.noise_seed == s.waves.seed == s.current.gauss_markov.seed == seed


NAME_RULE = "name must be a file-name-safe string: 1 to 100 characters"


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        ("tags", 5, "test.toml: tags must be a list of strings, got 5"),
        ("tags", ["a", 5], "test.toml: tags must be a list of strings, got ['a', 5]"),
        ("tags", "ab", "test.toml: tags must be a list of strings, got 'ab'"),
        ("vehicle", 5, "test.toml: vehicle must be one of remus100, sailfish, or the folder"),
        ("vehicle", "", "test.toml: vehicle must be one of"),
        ("vehicle", "nosuch", "test.toml: vehicle must be one of"),
        ("name", "", f"test.toml: {NAME_RULE}"),
        ("name", "../../escaped", f"test.toml: {NAME_RULE}"),
        ("name", "a/b", f"test.toml: {NAME_RULE}"),
        ("name", "a\\b", f"test.toml: {NAME_RULE}"),
        ("name", ".hidden", f"test.toml: {NAME_RULE}"),
        ("name", "x" * 101, f"test.toml: {NAME_RULE}"),
        ("name", "with space", f"test.toml: {NAME_RULE}"),
        ("name", "née", f"test.toml: {NAME_RULE}"),
        ("name", "ok\n", f"test.toml: {NAME_RULE}"),
        ("name", 5, f"test.toml: {NAME_RULE}"),
        ("description", 5, "test.toml: description must be a string, got 5"),
        ("tuning_profile", "sea", 'tuning_profile must be one of "simulation", "lake"'),
    ],
)
def test_text_fields_are_strings_and_names_are_file_stems(key, value, message):
    data = minimal()
    data[key] = value
    refused(data, message)


def test_the_name_rule_says_what_is_allowed_and_safe_names_pass():
    message = refused({**minimal(), "name": "a/b"}, NAME_RULE)
    assert "each a letter (A-Z, a-z), a digit, '_', '-' or '.', not starting with '.'" in message
    for name in ("x" * 100, "a.b-c_D9", "9", "_x", "-x", "heading_change.v2"):
        assert parse_scenario({**minimal(), "name": name}, "t.toml").name == name
    assert parse_scenario({**minimal(), "vehicle": "sailfish"}, "t.toml").vehicle == "sailfish"


def with_analysis(**changes) -> dict:
    data = minimal()
    data["analysis"].update(changes)
    return data


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (
            with_analysis(step_time_s=500.0),
            "test.toml: analysis.step_time_s = 500 must lie within analysis.window_s = [0, 60] s",
        ),
        (
            with_analysis(window_s=[10.0, 40.0], step_time_s=5.0),
            "analysis.step_time_s = 5 must lie within analysis.window_s = [10, 40] s",
        ),
        (
            {**minimal(), "duration_s": 5.0, "control_period_s": 8.0},
            "test.toml: analysis.window_s = [0.0, 5.0] holds 1 control sample(s) at "
            "control_period_s = 8 s; its metrics need at least 10",
        ),
        (
            with_analysis(window_s=[0.0, 0.8]),  # 9 samples at 0.1 s
            "analysis.window_s = [0.0, 0.8] holds 9 control sample(s)",
        ),
        (
            with_analysis(step_time_s=59.5),
            "analysis from step_time_s = 59.5 s to the window's end holds 6 control sample(s)",
        ),
        (with_analysis(window_s=[0.0, 61.0]), "analysis.window_s must lie within [0, duration_s"),
        (with_analysis(window_s=[40.0, 30.0]), "analysis.window_s must be two finite numbers"),
        (
            with_analysis(steady_window_s=[50.0, 70.0]),
            "test.toml: analysis.steady_window_s must lie within [0, duration_s = 60] s",
        ),
        (
            with_analysis(steady_window_s=[50.0, 50.5]),
            "analysis.steady_window_s = [50.0, 50.5] holds 6 control sample(s)",
        ),
        (
            with_analysis(window_s=[0.0, 20.0], step_time_s=10.0, final_window_s=11.0),
            "analysis.final_window_s = 11 must be at most the 10 s from step_time_s",
        ),
        (with_analysis(start_deg=30.0), "analysis.target_deg must differ from start_deg"),
        (with_analysis(start_deg=-330.0), "analysis.target_deg must differ from start_deg"),
        (with_analysis(kind="tracking"), 'unknown field(s) in [analysis] with kind = "tracking"'),
        (
            {**minimal(), "analysis": {"kind": "step"}},
            "test.toml: analysis.target_deg is required (a finite number (deg))",
        ),
        (
            {**minimal(), "dt_s": 0.05, "control_period_s": 0.02},
            "test.toml: control_period_s (0.02 s) must be a whole multiple (1, 2, 3, ...) of "
            "dt_s (0.05 s)",
        ),
        (
            {**minimal(), "dt_s": 0.01, "control_period_s": 0.015},
            "control_period_s (0.015 s) must be a whole multiple",
        ),
    ],
)
def test_analysis_and_time_steps_must_be_computable(data, message):
    refused(data, message)


def test_a_control_period_that_is_a_whole_multiple_is_accepted():
    for dt, h in ((0.01, 0.25), (0.02, 0.1), (0.1, 0.1), (0.01, 5.0)):
        s = parse_scenario({**minimal(), "dt_s": dt, "control_period_s": h}, "t.toml")
        assert (s.dt_s, s.control_period_s) == (dt, h)
    # exactly 10 samples in the window is enough
    ten = with_analysis(window_s=[0.0, 0.9], final_window_s=0.5)
    assert parse_scenario(ten, "t.toml").analysis.window_s[1] == 0.9


def with_current(**changes) -> dict:
    data = full()
    data["current"].update(changes)
    return data


def with_gauss_markov(**changes) -> dict:
    data = full()
    data["current"]["gauss_markov"].update(changes)
    return data


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (
            with_gauss_markov(speed_sigma_mps=19.0),
            "test.toml: current.gauss_markov.speed_sigma_mps must be a number in [0, 1] m/s, "
            "got 19.0",
        ),
        (
            with_gauss_markov(direction_sigma_deg=90.0),
            "current.gauss_markov.direction_sigma_deg must be a number in [0, 60] deg",
        ),
        (
            with_gauss_markov(tau_s=0.5),
            "current.gauss_markov.tau_s must be a number in [1, 1e+06] s",
        ),
        (with_gauss_markov(tau_s=2e6), "current.gauss_markov.tau_s must be a number in [1, 1e+06]"),
        (with_gauss_markov(sigma=1.0), "unknown field(s) in [current.gauss_markov]: ['sigma']"),
        (
            with_current(speed_mps=5.5),
            "test.toml: current.speed_mps must be a number in [0, 5] m/s",
        ),
        (
            with_current(vertical_up_mps=-2.0),
            "current.vertical_up_mps must be a number in [-1, 1] m/s",
        ),
        (
            with_current(changes=[[10.0, 6.0, 0.0]]),
            "test.toml: current.changes[0].speed_mps must be a number in [0, 5] m/s, got 6.0",
        ),
        (
            with_current(changes=[[10.0, 0.2]]),
            "current.changes[0] must be a row [time_s, speed_mps, direction_deg], got [10.0, 0.2]",
        ),
        (
            with_current(changes=[[10.0, 0.2, 0.0], [11.0, 0.3, 0.0]]),
            "test.toml: current.changes[1] time_s = 11 must be at least current.ramp_s = 3 s",
        ),
        (
            with_current(changes=[[20.0, 0.2, 0.0], [10.0, 0.3, 0.0]]),
            "current.changes[1] time_s = 10 must be at least current.ramp_s",
        ),
        (
            with_current(window_s=[10.0, 30.0]),
            "current.window_s and current.changes cannot be combined",
        ),
        (
            with_current(changes=[], window_s=[10.0, 11.0]),
            "current.window_s must start at >= 0 s and last at least current.ramp_s = 3 s",
        ),
        (
            with_current(changes=[], window_s=[-5.0, 11.0]),
            "current.window_s must start at >= 0 s",
        ),
        (with_current(gauss_markov=0.1), "current.gauss_markov must be a table"),
    ],
)
def test_currents_are_bounded(data, message):
    refused(data, message)


@pytest.mark.parametrize(
    ("table", "value", "message"),
    [
        ("current", 5, "test.toml: current must be a table, see [current], got 5"),
        ("reference", [], "test.toml: reference must be a table, see [reference], got []"),
        ("analysis", None, "test.toml: analysis must be a table"),
        ("sensor", "quiet", "test.toml: sensor must be a table"),
    ],
)
def test_tables_must_be_tables(table, value, message):
    data = minimal()
    data[table] = value
    refused(data, message)


@pytest.mark.parametrize(
    ("reference", "message"),
    [
        ({"kind": "steps", "steps": []}, "reference.steps times must increase"),
        ({"kind": "steps", "steps": [[5.0, 1.0], [5.0, 2.0]]}, "reference.steps times must"),
        ({"kind": "steps", "steps": [[0.0, 1.0], [61.0, 2.0]]}, "[0, duration_s = 60] s"),
        ({"kind": "steps", "steps": [[-1.0, 1.0]]}, "reference.steps[0].time_s must be a number"),
        ({"kind": "steps", "steps": 30.0}, "reference.steps must be a list of rows"),
        ({"kind": "steps"}, "test.toml: reference.steps is required"),
        ({"steps": [[0.0, 1.0]]}, 'test.toml: reference.kind is required (one of "steps", "sine")'),
        ({"kind": "sine", "period_s": 10.0}, "reference.amplitude_deg is required"),
        (
            {"kind": "sine", "amplitude_deg": 5.0, "period_s": 10.0, "steps": []},
            "unknown field(s) in [reference] with kind = \"sine\": ['steps']; known: kind, ",
        ),
        ({"kind": "sine", "amplitude_deg": 5.0, "period_s": 0.0}, "reference.period_s must be"),
    ],
)
def test_references_are_checked(reference, message):
    refused({**minimal(), "reference": reference}, message)


@pytest.mark.parametrize(
    ("waypoints", "message"),
    [
        ([[0.0, 0.0]], "guidance.waypoints_ne_m must be at least two waypoints"),
        ([[0.0, 0.0], [0.0, 0.0], [5.0, 0.0]], "consecutive ones different"),
        ([[0.0, 0.0], [1.0]], "guidance.waypoints_ne_m[1] must be a row [north_m, east_m]"),
    ],
)
def test_waypoints_are_checked(waypoints, message):
    data = variants()[2]
    data["guidance"]["waypoints_ne_m"] = waypoints
    refused(data, message)


def number_leaves(data, path=()):
    """(path, value) of every number in a nested dict / list, bools and strings excluded."""
    if isinstance(data, dict):
        for k, v in data.items():
            yield from number_leaves(v, (*path, k))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield from number_leaves(v, (*path, i))
    elif isinstance(data, int | float) and not isinstance(data, bool):
        yield path, data


def field_name(path: tuple) -> str:
    """How an error names the field at path: current.changes[0], analysis.window_s,
    water.shear[0].speed_mps (an item of an array of tables), water.depth_profile[2].rows[1]."""
    rows = ("steps", "changes", "waypoints_ne_m", "rows")
    name = ""
    for i, p in enumerate(path):
        if isinstance(p, str):
            name += f".{p}" if name else p
        elif path[i - 1] in rows:
            return name + f"[{p}]"
        elif isinstance(FIELDS.get((_table_of(path[:i - 1]), path[i - 1])), sc.Subtables):
            name += f"[{p}]"
        else:  # an element of a pair: the pair is named
            return name
    return name


def _table_of(keys: tuple) -> str:
    return ".".join(k for k in keys if isinstance(k, str))


def replaced(data: dict, path: tuple, value) -> dict:
    where = data
    for p in path[:-1]:
        where = where[p]
    where[path[-1]] = value
    return data


CASES = [(i, path) for i, data in enumerate(variants()) for path, _ in number_leaves(data)]


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, True, "1.0"])
@pytest.mark.parametrize(("variant", "path"), CASES, ids=[f"{i}-{p}" for i, p in CASES])
def test_no_number_anywhere_may_be_nan_inf_a_bool_or_a_string(variant, path, bad):
    data = replaced(variants()[variant], path, bad)
    message = refused(data, f"test.toml: {field_name(path)}")
    assert "must be" in message and repr(bad) in message, message


def probe_toml(duration="60.0", top="", current="", target="30.0") -> str:
    return (
        f'name = "probe"\nduration_s = {duration}\n{top}\n'
        '[reference]\nkind = "steps"\nsteps = [[0.0, 30.0]]\n'
        f"{current}\n"
        f'[analysis]\nkind = "step"\ntarget_deg = {target}\nfinal_window_s = 0.5\n'
    )


@pytest.mark.parametrize(
    ("text", "field"),
    [
        (probe_toml(duration="nan"), "duration_s"),
        (probe_toml(duration="inf"), "duration_s"),
        (probe_toml(duration="-inf"), "duration_s"),
        (probe_toml(top="speed_mps = +nan"), "speed_mps"),
        (probe_toml(current="[current]\nspeed_mps = inf"), "current.speed_mps"),
        (probe_toml(current="[current]\nchanges = [[nan, 0.2, 0.0]]"), "current.changes[0]"),
        (probe_toml(target="nan"), "analysis.target_deg"),
    ],
)
def test_toml_nan_and_inf_are_refused_naming_the_file_and_field(tmp_path, text, field):
    path = tmp_path / "probe.toml"
    path.write_text(text)
    with pytest.raises(InputError, match=re.escape(f"{path}: {field}")) as caught:
        load_scenario(path)
    assert re.search(r"got -?(nan|inf)$", str(caught.value)), caught.value
    path.write_text(re.sub(r"[+-]?(nan|inf)", "1.0", text))
    assert load_scenario(path).name == "probe"  # the same file, finite: accepted


@pytest.mark.parametrize(
    ("initial", "steps", "start", "target"),
    [
        (10.0, [[0.0, 350.0]], 10.0, 350.0),  # through north, the short way
        (350.0, [[0.0, 10.0]], 350.0, 10.0),
        (350.0, [[0.0, 370.0]], 350.0, 370.0),  # 370 is 10
        (170.0, [[0.0, -170.0]], 170.0, -170.0),  # through south
        (-30.0, [[0.0, 30.0]], -30.0, 30.0),
    ],
)
def test_steps_across_the_heading_wrap_are_accepted(initial, steps, start, target):
    data = minimal()
    data["initial_heading_deg"] = initial
    data["reference"]["steps"] = steps
    data["analysis"].update(start_deg=start, target_deg=target)
    s = parse_scenario(data, "wrap.toml")
    assert (s.analysis.start_deg, s.analysis.target_deg) == (start, target)
    sine = {
        **minimal(),
        "reference": {"kind": "sine", "amplitude_deg": 20.0, "period_s": 60.0, "offset_deg": 355.0},
    }
    sine["analysis"] = {"kind": "tracking"}
    assert parse_scenario(sine, "wrap.toml").reference.offset_deg == 355.0


def test_a_bad_scenario_file_exits_2_on_the_command_line_and_writes_nothing(tmp_path, capsys):
    from auvsim.cli import main

    path = tmp_path / "bad.toml"
    path.write_text(
        'name = "bad"\nduration_s = 5.0\ncontrol_period_s = 8.0\n'
        '[reference]\nkind = "steps"\nsteps = [[0.0, 30.0]]\n'
        '[analysis]\nkind = "step"\ntarget_deg = 30.0\n'
    )
    out = tmp_path / "out"
    assert main(["run", str(path), "--controller", "pid", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"auvsim: error: {path}: analysis.window_s = [0.0, 5.0] holds 1 control sample" in err
    assert not out.exists()


def test_the_example_scenario_loads_and_uses_every_table():
    s = load_scenario(scenario_folder() / "example.toml")
    assert s.name == "example"
    assert s.current.gauss_markov is not None and s.waves is not None and s.heading_noise_deg > 0
    assert s.analysis.steady_window_s is not None


def test_shipped_scenarios_by_name_only():
    with pytest.raises(
        InputError, match=re.escape("no scenario file or shipped scenario '../paper_tables'")
    ):
        load_scenario("../paper_tables")


def test_scenario_defaults_are_the_documented_ones():
    """docs/experiments.md: physics dt 0.01 s, depth 10 m; LOS switches legs 5 m early."""
    s = parse_scenario(minimal(), "t.toml")
    assert (s.dt_s, s.depth_m, s.control_period_s) == (0.01, 10.0, 0.1)
    data = {**minimal(), "guidance": {"waypoints_ne_m": [[0, 0], [60, 0]], "lookahead_m": 8.0}}
    del data["reference"]
    data["analysis"] = {"kind": "path"}
    assert parse_scenario(data, "t.toml").guidance.acceptance_m == 5.0

"""Scenario files: the shipped ones load; a bad field is reported by name."""

import re
import tomllib

import pytest

from auvsim.errors import InputError
from auvsim.experiments.scenarios import (
    load_scenario,
    parse_scenario,
    scenario_folder,
    shipped_scenarios,
)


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

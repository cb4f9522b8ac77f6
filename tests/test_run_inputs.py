"""What Simulation.run refuses from its callbacks, with the field named (an attacker's finds:
each of these ran to the end before, writing wrong numbers)."""

import math

import pytest

from auvsim.errors import InputError
from auvsim.sim.simulation import Simulation


@pytest.mark.parametrize(
    ("signals", "message"),
    [
        ({"t_s": -1.0}, "extra signal 't_s' is a column the run records itself"),
        ({"heading_deg": 123.0}, "extra signal 'heading_deg' is a column"),
        ({"": 1.0}, "an extra signal's name must be a non-empty string"),
    ],
)
def test_an_extra_signal_may_not_write_over_a_recorded_column(sailfish, signals, message):
    with pytest.raises(InputError, match=message):
        Simulation(sailfish).run(0.5, extra_signals=lambda: signals)


@pytest.mark.parametrize(
    ("returned", "message"),
    [
        ([2.0], r"extra_signals must return a mapping \{column name: number\} \(dict\[str, "
                r"float\]\), got a list: \[2\.0\]"),
        (2.0, r"extra_signals must return a mapping .* got a float: 2\.0"),
        ({"mine_deg": "two"}, r"extra signal 'mine_deg' must be a number, got 'two'"),
    ],
)  # fmt: skip
def test_extra_signals_of_another_type_are_refused_by_name(sailfish, returned, message):
    with pytest.raises(InputError, match=message):
        Simulation(sailfish).run(0.5, extra_signals=lambda: returned)


def test_extra_signals_of_their_own_names_are_recorded(sailfish):
    traj = Simulation(sailfish).run(0.3, extra_signals=lambda: {"mine_deg": 2.0})
    assert list(traj["mine_deg"]) == [2.0] * 4


@pytest.mark.parametrize("bad", [math.nan, -math.inf, "0.1", True])
def test_a_stern_plane_command_must_be_a_finite_number(sailfish, bad):
    with pytest.raises(InputError, match=r"stern-plane command at t = 0\.00 s \(rad\) must be"):
        Simulation(sailfish).run(0.5, stern_plane=lambda s: bad)


@pytest.mark.parametrize("field", ["pitch_rad", "position_ned_m", "nu_r"])
def test_a_hold_input_with_a_non_finite_value_is_refused(sailfish, field):
    def spoiled(s):
        value = math.nan if field == "pitch_rad" else getattr(s, field) * math.nan
        return s._replace(**{field: value})

    with pytest.raises(InputError, match=r"hold_input at t = 0\.00 s gave a non-finite"):
        Simulation(sailfish).run(0.5, hold_input=spoiled)


def test_the_recorded_heading_lies_in_0_to_360_even_a_hair_below_north(sailfish):
    # a straight run north drifts to about -1e-16 rad, which % 360 made 360.0 (an attacker's find)
    heading = Simulation(sailfish).run(2.0, 0.0)["heading_deg"]
    assert ((heading >= 0.0) & (heading < 360.0)).all(), heading
    assert (heading < 1e-9).all()


def test_a_scenario_away_from_its_profiles_tuning_conditions_gets_a_note(sailfish):
    from dataclasses import replace

    from auvsim.experiments.catalog import shipped_scenarios
    from auvsim.experiments.runner import tuning_mismatch
    from auvsim.experiments.scenarios import load_scenario

    # every shipped scenario runs at its profile's tuning speed and control period
    assert [n for n in shipped_scenarios()
            if tuning_mismatch(load_scenario(n), sailfish) is not None] == []  # fmt: skip
    path = load_scenario("path_tracking")
    note = tuning_mismatch(replace(path, speed_mps=1.0), sailfish)
    assert note == (
        "note: path_tracking runs at 1 m/s, control period 0.25 s, with the 'lake' profile's "
        "tuned parameters, tuned at 0.5 m/s, 0.25 s: they may not suit it (`auvsim tune "
        "--scenario` tunes on it)"
    )
    assert "control period 0.1 s" in tuning_mismatch(replace(path, control_period_s=0.1),
                                                      sailfish)  # fmt: skip

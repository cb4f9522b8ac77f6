"""docs/scenarios.md says where speed_mps is documented that a run refuses a speed above its
vehicle's top speed, and the top speeds it states are the vehicles' own: the closed form
sqrt(max_thrust_N / -X_u|u|) from each vehicle's data files (tests/test_top_speed.py's),
to the 3 decimals shown."""

import re

import pytest

from auvsim.experiments.scenario_docs import DOC_PATH
from tests.test_top_speed import closed_form

SHOWN = {"sailfish": "Sailfish", "remus100": "REMUS 100"}


def speed_row() -> str:
    rows = [line for line in DOC_PATH.read_text().splitlines()
            if line.startswith("| `speed_mps` |") and "surge speed held" in line]  # fmt: skip
    assert len(rows) == 1
    return rows[0]


def test_the_speed_row_says_a_speed_above_the_top_speed_is_refused():
    row = speed_row()
    assert "refuses" in row and "top speed" in row and "Vehicle.top_speed_mps" in row


@pytest.mark.parametrize("name", sorted(SHOWN))
def test_the_stated_top_speeds_are_the_vehicles_own(name):
    found = re.search(rf"{SHOWN[name]} (\d+\.\d{{3}}) m/s", speed_row())
    assert found is not None, name
    assert float(found.group(1)) == round(closed_form(name), 3)

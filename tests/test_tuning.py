"""Fair tuning: the search space, reproducibility and the tuned-parameters file."""

import math
import tomllib

import numpy as np
import pytest

from auvsim.errors import InputError
from auvsim.experiments.tuning import SearchSpace, TuningSetup, tune_controller, write_tuned


def test_search_space_maps_the_unit_cube_to_the_ranges():
    space = SearchSpace({"kp": (0.1, 10.0), "ki": (0.0, 1.0), "rho": (0.5, 1.0)})
    low, high, mid = (
        space.params(np.zeros(3)),
        space.params(np.ones(3)),
        space.params(np.full(3, 0.5)),
    )
    assert low == pytest.approx({"ki": 0.0, "kp": 0.1, "rho": 0.5})
    assert high == pytest.approx({"ki": 1.0, "kp": 10.0, "rho": 1.0})
    assert mid["kp"] == pytest.approx(1.0)  # log scale: the geometric mean of 0.1 and 10
    assert mid["ki"] == pytest.approx(0.125)  # cubic from zero: 1.0 * 0.5^3
    assert mid["rho"] == pytest.approx(0.75)  # linear


def test_tuning_is_reproducible_and_improves_on_its_first_sample(tmp_path):
    setup = TuningSetup("remus100", budget=6, initial=4, seed=1)
    seen = []
    a = tune_controller(setup, "pid", lambda n, k, c: seen.append(c))
    b = tune_controller(setup, "pid")
    assert a["parameters"] == b["parameters"] and a["cost"] == b["cost"]
    assert a["evaluations"] == 6 and len(seen) == 6
    assert a["cost"] == min(seen) <= seen[0]
    path = write_tuned(tmp_path / "tuned.toml", setup, [a], {})
    data = tomllib.loads(path.read_text())
    assert data["remus100"]["simulation"]["pid"] == pytest.approx(a["parameters"])
    assert math.isclose(data["meta"]["remus100"]["simulation"]["cost"]["pid"], a["cost"])


def test_tuning_rejects_a_budget_smaller_than_its_sample():
    with pytest.raises(InputError, match="initial"):
        tune_controller(TuningSetup("remus100", budget=4, initial=4), "pid")


def test_an_extending_controller_is_tuned_over_what_it_adds():
    from auvsim.experiments.tuned import tuned_parameters

    base = tuned_parameters("sailfish", "adrc-mfac")
    assert base
    r = tune_controller(
        TuningSetup("sailfish", budget=3, initial=2), "fuzzy-adrc-mfac", base_parameters=base
    )
    assert sorted(r["tuned_over"]) == ["a_max", "a_min", "k_a", "k_e", "k_ec"]
    assert {k: r["parameters"][k] for k in base} == base

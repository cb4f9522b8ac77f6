"""Plants that differ from the design vehicle (auvsim.experiments.robustness)."""

import numpy as np
import pytest

from auvsim.experiments.robustness import PlantError, plant_errors, robustness_scenario
from auvsim.experiments.runner import run_scenario


def test_the_box_has_every_corner():
    errors = plant_errors()
    assert len(errors) == 8 and len(set(errors)) == 8
    assert {e.rudder for e in errors} == {0.7, 1.3}


def test_a_plant_scales_only_its_coefficients(sailfish):
    error = PlantError(rudder=0.7, yaw_damping=1.3, sway_yaw=0.8)
    plant = error.plant(sailfish)
    nominal, changed = sailfish.coefficients.values, plant.coefficients.values
    for name, factor in (("Y_uudr", 0.7), ("N_uudr", 0.7), ("N_ur", 1.3), ("N_uv", 0.8)):
        assert changed[name] == pytest.approx(factor * nominal[name], rel=1e-15)
    others = set(nominal) - {"Y_uudr", "N_uudr", "N_ur", "N_uv"}
    assert all(changed[k] == nominal[k] for k in others)
    assert plant.name == sailfish.name and plant.spec is sailfish.spec
    assert sailfish.coefficients.values["N_ur"] == nominal["N_ur"]  # the design vehicle untouched


def test_the_controller_is_designed_for_the_vehicle_and_the_plant_is_simulated(sailfish):
    weak_rudder = PlantError(rudder=0.7, yaw_damping=1.0, sway_yaw=1.0)
    scenario = robustness_scenario()
    nominal = run_scenario(scenario, "pid", sailfish)
    perturbed = run_scenario(scenario, "pid", sailfish, None, weak_rudder.plant(sailfish), "weak")
    assert perturbed.parameters == nominal.parameters  # the same tuned controller ...
    assert perturbed.plant == "weak" and nominal.plant == "nominal"
    # ... on a plant that answers less to the rudder. While both rudders still slew alike (the
    # first half second), the motion is linear in the rudder's force: the yaw rate is 0.7 of
    # the nominal's. (A rising-time comparison held for the first tuned PID, not for every
    # tuning: it is the controller's answer, not the plant's.)
    early = slice(1, 6)
    n_rate, p_rate = nominal.trajectory["r_dps"][early], perturbed.trajectory["r_dps"][early]
    rudders = nominal.trajectory["rudder_deg"][early], perturbed.trajectory["rudder_deg"][early]
    assert np.allclose(*rudders, atol=1e-3)
    assert np.allclose(p_rate / n_rate, 0.7, rtol=0.01)

"""The paper's scenarios with physical disturbances (issue #13 part 5): they load as stated,
and each disturbance disturbs the heading, which a uniform current cannot."""

import math
from dataclasses import replace

import numpy as np
import pytest

from auvsim.experiments.guidance import StepProfile
from auvsim.experiments.paper_plan import PAPER_SCENARIOS, PHYSICAL_VARIANTS
from auvsim.experiments.runner import run_scenario, unwrapped_desired_deg
from auvsim.experiments.scenarios import Analysis, load_scenario
from auvsim.physics.water import kinds as wk
from auvsim.physics.water import waves as ww
from auvsim.physics.water.field import WaterSpec

HOLD_S = 60.0


def test_every_variant_is_its_paper_scenario_plus_moving_water():
    for paper_name, variants in PHYSICAL_VARIANTS.items():
        assert paper_name in PAPER_SCENARIOS
        paper = load_scenario(paper_name)
        for name in variants:
            s = load_scenario(name)
            assert s.name == name and "physical" in s.tags
            assert not s.water.is_still
            # the rest of the run is the paper-faithful one's
            same = ("duration_s", "speed_mps", "control_period_s", "reference", "guidance",
                    "current", "analysis", "heading_noise_deg", "tuning_profile")  # fmt: skip
            for key in same:
                assert getattr(s, key) == getattr(paper, key), (name, key)
            if name.endswith("_sea"):  # the sea replaces the synthetic yaw moment
                assert paper.waves is not None and s.waves is None
                assert s.depth_m == 3.0
            else:
                assert s.waves == paper.waves and s.depth_m == paper.depth_m


def test_the_stated_magnitudes():
    shear = load_scenario("heading_change_current_shear").water.parts[0]
    assert shear == wk.LinearShear(0.0, 45.0, 0.01)
    eddy = load_scenario("heading_change_current_eddy").water.parts[0]
    assert eddy.peak_speed_mps == pytest.approx(0.51, abs=0.005)
    # carried by the paper's 0.5 m/s current toward 45 deg
    assert math.hypot(eddy.drift_north_mps, eddy.drift_east_mps) == pytest.approx(0.5, abs=1e-6)
    assert math.degrees(math.atan2(eddy.drift_east_mps, eddy.drift_north_mps)) == pytest.approx(45)
    # Table 6's shear flows along the ground track: 1.5 m/s north plus 0.4 m/s toward 45 deg
    track = math.degrees(math.atan2(0.4 * math.sin(math.pi / 4), 1.5 + 0.4 * math.cos(math.pi / 4)))
    along = load_scenario("tracking_current_change_shear").water.parts[0].direction_deg
    assert along == pytest.approx(track, abs=0.01)
    (sea,) = load_scenario("lake_40_sea").water.parts
    assert isinstance(sea, ww.IrregularSea)
    assert ww.WMO_HS_BANDS_M[3][0] < sea.hs_m < ww.WMO_HS_BANDS_M[3][1]  # sea state 3
    # Hs from the generated components: 4 sqrt(m0), m0 = sum a^2 / 2
    m0 = 0.5 * np.sum(sea.components_array()[:, ww.AMPLITUDE] ** 2)
    assert 4 * math.sqrt(m0) == pytest.approx(sea.hs_m, rel=0.03)


def held(s, water: WaterSpec | None = None):
    """The scenario's water with its desired heading held at the initial heading, HOLD_S long:
    whatever moves the heading is the water (and the sensor's noise)."""
    hold = replace(
        s,
        duration_s=HOLD_S,
        reference=StepProfile(((0.0, s.initial_heading_deg),)),
        guidance=None,
        analysis=Analysis(kind="tracking", window_s=(0.0, HOLD_S)),
    )
    return hold if water is None else replace(hold, water=water)


def heading_error_rms_deg(s) -> float:
    traj = run_scenario(s, "pid").trajectory
    error = unwrapped_desired_deg(traj) - traj["heading_unwrapped_deg"]
    return float(np.sqrt(np.mean(error[traj["t_s"] >= 5.0] ** 2)))  # past the first samples


# The stated factor, and the least RMS (deg), by which each disturbance moves a held heading
# over the 5-60 s of a short run, against the same run without it (the paper's current and
# the sensor noise stay in both).
DISTURBS = {
    "heading_change_current_shear": (10.0, 0.02),
    "heading_change_current_eddy": (10.0, 0.2),
    "tracking_current_shear": (10.0, 0.02),
    "tracking_current_eddy": (10.0, 0.2),
    "tracking_current_change_shear": (10.0, 0.02),
    "tracking_current_change_eddy": (10.0, 0.2),
    "lake_40_sea": (5.0, 0.3),
    "lake_15_sea": (5.0, 0.3),
    "path_tracking_sea": (5.0, 0.3),
}


def test_every_variant_has_its_stated_factor():
    assert set(DISTURBS) == {v for vs in PHYSICAL_VARIANTS.values() for v in vs}


@pytest.mark.parametrize("name", sorted(DISTURBS))
def test_each_disturbance_disturbs_the_heading(name):
    factor, least = DISTURBS[name]
    s = load_scenario(name)
    disturbed = heading_error_rms_deg(held(s))
    calm = heading_error_rms_deg(held(s, WaterSpec()))
    assert disturbed > least, (disturbed, calm)
    assert disturbed > factor * calm, (disturbed, calm)


def test_a_uniform_current_does_not_disturb_a_held_heading():
    """The contrast: the paper's steady 0.5 m/s current from the start moves the held heading
    by nothing measurable (Galilean invariance)."""
    still = held(load_scenario("heading_change"))
    steady = replace(still, current=replace(still.current, speed_mps=0.5, direction_deg=45.0))
    assert abs(heading_error_rms_deg(steady) - heading_error_rms_deg(still)) < 1e-6

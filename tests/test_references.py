"""Desired-heading sources: steps, the tracking sine, line-of-sight guidance."""

import math

import numpy as np
import pytest

from auvsim.errors import InputError
from auvsim.experiments.guidance import LineOfSight, SineProfile, StepProfile
from auvsim.experiments.scenarios import load_scenario


def test_step_profile_switches_at_the_given_times():
    p = StepProfile(((0.0, 30.0), (40.0, 60.0)))
    assert [p.heading_deg(t) for t in (0.0, 39.99, 40.0, 100.0)] == [30.0, 30.0, 60.0, 60.0]
    with pytest.raises(InputError, match="increase"):
        StepProfile(((5.0, 1.0), (5.0, 2.0)))


def test_tracking_scenarios_have_the_papers_desired_rms():
    for name in ("tracking", "tracking_current", "tracking_current_change"):
        s = load_scenario(name)
        t = np.arange(0.0, s.duration_s, s.control_period_s)
        desired = np.array([s.reference.heading_deg(x) for x in t])
        assert math.sqrt(np.mean(desired**2)) == pytest.approx(6.2204, abs=1e-4)


def test_sine_profile_value():
    p = SineProfile(10.0, 100.0, offset_deg=5.0, start_s=10.0)
    assert p.heading_deg(0.0) == 5.0
    assert p.heading_deg(35.0) == pytest.approx(15.0)


def test_line_of_sight_on_the_line_points_along_it_and_corrects_toward_it():
    los = LineOfSight(np.array([[0.0, 0.0], [60.0, 0.0], [60.0, 60.0]]), 8.0, 5.0)
    assert los.heading_rad(10.0, 0.0, 0.0) == pytest.approx(0.0)
    # 2 m east of a northward leg (to starboard): steer back west, atan(2/8) to port
    assert los.heading_rad(10.0, 2.0, 0.25) == pytest.approx(-math.atan(2.0 / 8.0))
    assert los.cross_track_m == pytest.approx(2.0)
    # past the switch point (55 m along): the eastward second leg, 4 m south of it, which is
    # to starboard: steer east, turned atan(4/8) back to port (north)
    assert los.heading_rad(56.0, 0.0, 0.5) == pytest.approx(math.pi / 2 - math.atan(4.0 / 8.0))
    assert los.leg == 1
    assert los.cross_track_m == pytest.approx(4.0)


def test_line_of_sight_rejects_bad_waypoints():
    with pytest.raises(InputError, match="waypoints"):
        LineOfSight(np.array([[0.0, 0.0]]), 8.0, 5.0)
    with pytest.raises(InputError, match="lookahead"):
        LineOfSight(np.array([[0.0, 0.0], [1.0, 0.0]]), 0.0, 5.0)

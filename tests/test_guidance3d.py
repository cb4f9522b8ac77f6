"""3-D LOS guidance (auvsim.experiments.guidance3d) and the mission metrics
(auvsim.experiments.metrics) against hand-computed geometry, scipy's rotations and an
independent ODE integration."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

from auvsim.errors import InputError
from auvsim.experiments.guidance3d import LineOfSight3D
from auvsim.experiments.metrics import path_errors, waypoint_arrivals

DH, DV = 15.0, 20.0  # lookaheads


def path_frame(pi_h: float, pi_v: float) -> np.ndarray:
    """Fossen's path-tangential frame, R_z(pi_h) R_y(pi_v), from scipy (intrinsic z then y)."""
    return Rotation.from_euler("ZY", [pi_h, pi_v]).as_matrix()


def test_on_a_level_leg_the_errors_and_commands_are_the_hand_computed_ones():
    los = LineOfSight3D(np.array([[0.0, 0.0, 20.0], [100.0, 0.0, 20.0]]), DH, DV, 5.0)
    # 3 m to starboard (east) of a northward leg and 4 m below it
    heading, pitch = los.update(10.0, 3.0, 24.0, 0.0)
    assert (los.cross_track_m, los.vertical_track_m) == pytest.approx((3.0, 4.0))
    assert heading == pytest.approx(-math.atan(3.0 / DH))  # turn back to port
    assert pitch == pytest.approx(math.atan(4.0 / DV))  # nose up, to climb back


def test_on_a_descending_leg_it_points_along_the_leg_and_corrects_toward_it():
    # east 100 m while diving 10 m: pi_h = 90 deg, pi_v = -atan(0.1)
    los = LineOfSight3D(np.array([[0.0, 0.0, 10.0], [0.0, 100.0, 20.0]]), DH, DV, 5.0)
    heading, pitch = los.update(0.0, 50.0, 15.0, 0.0)
    assert heading == pytest.approx(math.pi / 2)
    assert pitch == pytest.approx(-math.atan(0.1))
    # 2 m north is to port of an eastward leg: steer toward south, to starboard
    heading, _ = los.update(2.0, 50.0, 15.0, 0.1)
    assert los.cross_track_m == pytest.approx(-2.0)
    assert heading == pytest.approx(math.pi / 2 + math.atan(2.0 / DH))


@pytest.mark.parametrize(
    ("leg_end", "offset"),
    [
        ((40.0, 30.0, 17.0), (12.0, 1.5, -0.7)),
        ((-60.0, -25.0, 5.0), (30.0, -4.0, 2.5)),
        ((10.0, -80.0, 30.0), (5.0, 0.3, 0.9)),
    ],
)
def test_the_path_frame_errors_are_scipys_rotation_of_the_offset(leg_end, offset):
    start = np.array([5.0, -3.0, 12.0])
    end = np.array(leg_end)
    d = end - start
    pi_h, pi_v = math.atan2(d[1], d[0]), -math.atan2(d[2], math.hypot(d[0], d[1]))
    p = start + path_frame(pi_h, pi_v) @ np.array(offset)
    los = LineOfSight3D(np.array([start, end]), DH, DV, 0.0)
    heading, pitch = los.update(*p, 0.0)
    _, y, z = offset
    assert (los.cross_track_m, los.vertical_track_m) == pytest.approx((y, z), abs=1e-9)
    assert heading == pytest.approx(math.remainder(pi_h - math.atan(y / DH), math.tau))
    assert pitch == pytest.approx(pi_v + math.atan(z / DV))
    # the metrics find the same errors from the geometry alone
    cross, vertical, depth = path_errors(p[None, :], np.array([start, end]))
    assert (cross[0], vertical[0]) == pytest.approx((y, z), abs=1e-9)
    assert depth[0] == pytest.approx((path_frame(pi_h, pi_v) @ [0.0, y, z])[2], abs=1e-9)


@pytest.mark.parametrize("second_depth_m", [10.0, 15.0])
def test_the_leg_switches_at_the_acceptance_distance_and_the_integrals_restart(second_depth_m):
    """y_i restarts on every new leg; z_i carries on to a leg of the same glide angle (here
    both level) and restarts on one of another (here diving 4.8 deg)."""
    w = np.array([[0.0, 0.0, 10.0], [60.0, 0.0, 10.0], [60.0, 60.0, second_depth_m]])
    los = LineOfSight3D(w, DH, DV, 5.0, integral_gain_mps=0.4, vertical_integral_gain_mps=0.4)
    for k in range(10):  # off the first leg to starboard and below: both integrals grow
        los.update(10.0, 1.0, 11.0, 0.1 * k)
    assert los.leg == 0 and los.integral_s > 0 and los.vertical_integral_s > 0
    los.update(54.9, 1.0, 10.0, 1.0)
    assert los.leg == 0
    before = los.vertical_integral_s
    los.update(55.1, 1.0, 10.0, 1.1)  # past 60 - 5 m along: the second leg
    assert los.leg == 1
    e, z = los.cross_track_m, los.vertical_track_m
    carried = before if second_depth_m == 10.0 else 0.0
    # each stepped once with the new leg's error from where it restarted or was carried
    assert los.integral_s == pytest.approx(0.1 * DH * e / (DH**2 + e**2))
    assert los.vertical_integral_s == pytest.approx(
        carried + 0.1 * DV * z / (DV**2 + (z + 0.4 * carried) ** 2)
    )


def test_the_integral_state_follows_its_differential_equation():
    """Held at one position, z_i obeys dz_i/dt = Dv z_e / (Dv^2 + (z_e + sigma z_i)^2);
    the explicit steps agree with solve_ivp to the order of the step."""
    sigma, z_e, h, n = 0.375, 3.0, 0.01, 2000
    los = LineOfSight3D(
        np.array([[0.0, 0.0, 10.0], [1000.0, 0.0, 10.0]]), DH, DV, 5.0,
        vertical_integral_gain_mps=sigma, max_pitch_rad=math.radians(80.0),
    )  # fmt: skip
    for k in range(n + 1):
        los.update(10.0, 0.0, 10.0 + z_e, k * h)
    exact = solve_ivp(
        lambda t, y: [DV * z_e / (DV**2 + (z_e + sigma * y[0]) ** 2)],
        (0.0, n * h), [0.0], rtol=1e-10, atol=1e-12,
    ).y[0, -1]  # fmt: skip
    assert los.vertical_integral_s == pytest.approx(exact, rel=1e-3)


def test_the_pitch_is_limited_and_the_integral_stops_at_the_limit():
    los = LineOfSight3D(
        np.array([[0.0, 0.0, 10.0], [1000.0, 0.0, 10.0]]), DH, DV, 5.0,
        vertical_integral_gain_mps=0.375,
    )  # fmt: skip
    los.update(10.0, 0.0, 200.0, 0.0)  # 190 m below: atan(190 / 20) = 84 deg wanted
    assert los.pitch_rad == pytest.approx(math.radians(20.0))
    los.update(10.0, 0.0, 200.0, 0.1)
    assert los.vertical_integral_s == 0.0


def test_a_second_call_in_the_same_sample_returns_the_first_answer():
    los = LineOfSight3D(
        np.array([[0.0, 0.0, 10.0], [100.0, 0.0, 10.0]]), DH, DV, 5.0, 0.4, 0.4
    )
    los.update(1.0, 1.0, 11.0, 0.0)
    first = los.update(5.0, 2.0, 12.0, 0.1)
    state = (los.integral_s, los.vertical_integral_s)
    assert los.update(5.0, 2.0, 12.0, 0.1) == first
    assert (los.integral_s, los.vertical_integral_s) == state


@pytest.mark.parametrize(
    ("waypoints", "match"),
    [
        ([[0.0, 0.0, 10.0]], "at least two"),
        ([[0.0, 0.0, 10.0], [0.0, 0.0, 30.0]], r"\[0\] and \[1\] must differ horizontally"),
        ([[0.0, 0.0, 10.0], [50.0, 0.0, 30.0]], "climbs or dives at 21.8 deg; at most 15"),
        ([[0.0, 0.0, 10.0], [50.0, 0.0, 0.5]], r"\[1\].depth_m must be in \[1, 11000\]"),
    ],
)
def test_bad_waypoints_are_refused_by_name(waypoints, match):
    with pytest.raises(InputError, match=match):
        LineOfSight3D(np.array(waypoints), DH, DV, 5.0)


def test_bad_lookaheads_are_refused_by_name():
    w = np.array([[0.0, 0.0, 10.0], [50.0, 0.0, 10.0]])
    with pytest.raises(InputError, match="vertical_lookahead_m must be > 0"):
        LineOfSight3D(w, DH, 0.0, 5.0)
    with pytest.raises(InputError, match="vertical_integral_gain_mps must be >= 0"):
        LineOfSight3D(w, DH, DV, 5.0, vertical_integral_gain_mps=-1.0)


# -- the metrics on hand-made tracks -----------------------------------------------------


def test_a_sine_weave_about_a_level_leg_has_the_rms_of_a_sine():
    # 2 m sideways and 0.5 m up and down, whole periods: RMS amplitude / sqrt(2)
    s = np.linspace(0.0, 100.0, 4001)[:-1]
    track = np.column_stack(
        [s, 2.0 * np.sin(2 * np.pi * s / 25.0), 20.0 + 0.5 * np.cos(2 * np.pi * s / 50.0)]
    )
    cross, vertical, depth = path_errors(track, np.array([[0.0, 0.0, 20.0], [100.0, 0.0, 20.0]]))
    assert np.sqrt(np.mean(cross**2)) == pytest.approx(2.0 / math.sqrt(2), rel=1e-9)
    assert np.sqrt(np.mean(vertical**2)) == pytest.approx(0.5 / math.sqrt(2), rel=1e-9)
    np.testing.assert_allclose(depth, vertical, atol=1e-12)  # a level leg


def test_the_turns_of_a_helix_are_told_apart_by_depth():
    k = np.arange(25)
    phi = 2 * np.pi * k / 12
    helix = np.column_stack([40 * np.sin(phi), 40 * (1 - np.cos(phi)), 10 + 10 * k / 12])
    # at the start of the second turn, 0.5 m deeper than the path: the first turn is 9.5 m up
    cross, vertical, depth = path_errors(np.array([[0.0, 0.0, 20.5]]), helix)
    # the nearest point is beside the vertex on a leg gliding at 2.3 deg: 0.5 cos^2 2.3 deg
    glide = math.atan(10.0 / 12 / (2 * 40 * math.sin(math.pi / 12)))
    assert depth[0] == pytest.approx(0.5 * math.cos(glide) ** 2, rel=1e-6)
    assert vertical[0] == pytest.approx(0.5 * math.cos(glide), rel=1e-6)
    assert abs(cross[0]) < 1e-6


def test_waypoints_are_reached_in_order_when_first_within_the_radius():
    t = np.arange(0.0, 120.0, 0.1)
    track = np.column_stack([t, np.full_like(t, 1.0), np.full_like(t, 10.0)])  # 1 m/s north
    w = np.array([[0.0, 0.0, 10.0], [50.0, 0.0, 10.0], [100.0, 0.0, 10.0], [100.0, 50.0, 10.0]])
    times, closest = waypoint_arrivals(t, track, w, 3.0)
    # 1 m off the line: within 3 m of a waypoint from sqrt(9 - 1) m before it
    np.testing.assert_allclose(times[:2], [50.0 - math.sqrt(8.0), 100.0 - math.sqrt(8.0)],
                               atol=0.1)  # fmt: skip
    assert math.isnan(times[2])
    np.testing.assert_allclose(closest[:2], 1.0, atol=1e-9)
    assert closest[2] == pytest.approx(49.0)
    # the second waypoint passed before the first counts only when reached after it
    times, _ = waypoint_arrivals(t, track, w[[0, 2, 1]], 3.0)
    assert times[0] == pytest.approx(100.0 - math.sqrt(8.0), abs=0.1) and math.isnan(times[1])

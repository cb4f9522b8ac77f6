"""Currents: direction convention, ramps, windows, derivatives, Gauss-Markov, validation."""

import math
import re

import numpy as np
import pytest

from auvsim.errors import InputError
from auvsim.physics.currents import CurrentChange, CurrentField, CurrentSpec, GaussMarkov


def at(field: CurrentField, t: float) -> tuple[np.ndarray, np.ndarray]:
    field.update(t)
    return field.velocity_ned.copy(), field.acceleration_ned.copy()


@pytest.mark.parametrize(
    ("direction_deg", "expected"),
    [
        (0.0, [0.5, 0.0]),  # toward north
        (90.0, [0.0, 0.5]),  # toward east
        (180.0, [-0.5, 0.0]),
        (270.0, [0.0, -0.5]),
        (-90.0, [0.0, -0.5]),
        (45.0, [0.5 / math.sqrt(2), 0.5 / math.sqrt(2)]),
        (135.0, [-0.5 / math.sqrt(2), 0.5 / math.sqrt(2)]),
        (390.0, [0.5 * math.sqrt(3) / 2, 0.25]),
    ],
)
def test_constant_current_points_where_the_water_flows_toward(direction_deg, expected):
    field = CurrentField(CurrentSpec(0.5, direction_deg, vertical_up_mps=0.1))
    for t in (0.0, 3.7, 1000.0):
        v, a = at(field, t)
        np.testing.assert_allclose(v, [*expected, -0.1], atol=1e-15)  # up = -z in NED
        np.testing.assert_array_equal(a, 0.0)


def test_window_before_inside_after_and_the_smoothstep_ramp():
    """0.5 m/s toward 90 deg on from 10 s to 20 s, 2 s ramps."""
    field = CurrentField(CurrentSpec(0.5, 90.0, ramp_s=2.0).windowed(10.0, 20.0))
    speed = lambda t: at(field, t)[0][1]  # noqa: E731 (toward east: all of it in y)
    for t in (0.0, 5.0, 9.999):
        np.testing.assert_array_equal(at(field, t)[0], 0.0)
    assert speed(10.0) == 0.0
    for t in (12.0, 15.0, 19.999):
        assert speed(t) == pytest.approx(0.5, abs=1e-15)
    for t in (22.0, 25.0, 100.0):
        assert abs(speed(t)) < 1e-15
    # smoothstep 3 s^2 - 2 s^3: s = 1/4 gives 5/32, s = 1/2 gives 1/2
    assert speed(10.5) == pytest.approx(0.5 * 5.0 / 32.0, rel=1e-12)
    assert speed(11.0) == pytest.approx(0.25, rel=1e-12)
    assert speed(21.0) == pytest.approx(0.25, rel=1e-12)
    # derivative 6 s (1 - s) dU / ramp, 1.5 dU / ramp at mid-ramp
    assert at(field, 11.0)[1][1] == pytest.approx(1.5 * 0.5 / 2.0, rel=1e-12)
    assert at(field, 21.0)[1][1] == pytest.approx(-1.5 * 0.5 / 2.0, rel=1e-12)
    # continuous derivative: zero at both ends of a ramp
    for t in (10.0, 12.0, 20.0, 22.0):
        assert abs(at(field, t)[1][1]) < 1e-12
        assert abs(at(field, t - 1e-9)[1][1]) < 1e-8


def test_speed_change_ramp():
    """The paper's 0.4 -> 0.7 m/s at 250 s, here with a 4 s ramp."""
    field = CurrentField(
        CurrentSpec(0.4, 0.0, changes=(CurrentChange(250.0, 0.7, 0.0),), ramp_s=4.0)
    )
    assert at(field, 249.0)[0][0] == pytest.approx(0.4, abs=1e-15)
    assert at(field, 252.0)[0][0] == pytest.approx(0.55, rel=1e-12)
    assert at(field, 252.0)[1][0] == pytest.approx(1.5 * 0.3 / 4.0, rel=1e-12)
    assert at(field, 254.0)[0][0] == pytest.approx(0.7, rel=1e-12)


def _rich_spec() -> CurrentSpec:
    return CurrentSpec(
        0.3,
        20.0,
        0.05,
        changes=(CurrentChange(3.0, 0.8, 120.0, -0.1), CurrentChange(9.0, 0.4, 350.0, 0.0)),
        ramp_s=4.0,
        gauss_markov=GaussMarkov(0.05, 8.0, 5.0, seed=3),
    )


def test_acceleration_is_the_derivative_of_the_velocity():
    field = CurrentField(_rich_spec())
    h = 1e-6
    worst = 0.0
    for t in np.linspace(0.013, 20.0, 401):
        vp, _ = at(field, t + h)
        vm, _ = at(field, t - h)
        _, a = at(field, t)
        fd = (vp - vm) / (2.0 * h)
        worst = max(worst, float(np.max(np.abs(a - fd))))
    assert worst < 1e-6, worst


@pytest.mark.parametrize(
    ("start", "end"), [(350.0, 10.0), (10.0, 350.0), (170.0, -170.0), (-170.0, 170.0), (5.0, 715.0)]
)
def test_direction_changes_turn_the_short_way(start, end):
    """350 -> 10 deg passes 0 (north), never 180; speed stays 0.5 through the turn."""
    field = CurrentField(CurrentSpec(0.5, start, changes=(CurrentChange(5.0, 0.5, end),)))
    mid = math.radians((start + end) / 2.0 if abs(end - start) < 180 else (start + end) / 2 + 180)
    if (start, end) == (5.0, 715.0):  # 715 = -5 mod 360: the short way passes 0
        mid = 0.0
    turned = []
    for t in np.linspace(5.0, 7.0, 41):
        v, _ = at(field, t)
        assert math.hypot(v[0], v[1]) == pytest.approx(0.5, rel=1e-12)
        turned.append(math.degrees(math.atan2(v[1], v[0])))
    v, _ = at(field, 6.0)  # mid-ramp: halfway round the short arc
    np.testing.assert_allclose(v[:2], [0.5 * math.cos(mid), 0.5 * math.sin(mid)], atol=1e-12)
    # the whole turn stays within the 20 deg arc between start and end
    start_v = np.array([math.cos(math.radians(start)), math.sin(math.radians(start))])
    for d in turned:
        dot = start_v @ [math.cos(math.radians(d)), math.sin(math.radians(d))]
        assert dot >= math.cos(math.radians(20.0)) - 1e-12


def test_direction_chain_keeps_turning_the_short_way():
    field = CurrentField(
        CurrentSpec(
            0.5, 350.0, changes=(CurrentChange(5.0, 0.5, 10.0), CurrentChange(10.0, 0.5, 340.0))
        )
    )
    v, _ = at(field, 11.0)  # halfway from 10 back to 340: 355 deg
    np.testing.assert_allclose(
        v[:2],
        [0.5 * math.cos(math.radians(355.0)), 0.5 * math.sin(math.radians(355.0))],
        atol=1e-12,
    )


def _gm_spec(seed: int, speed: float = 2.0) -> CurrentSpec:
    return CurrentSpec(speed, 30.0, gauss_markov=GaussMarkov(0.1, 5.0, 10.0, seed=seed))


def test_gauss_markov_same_seed_same_values_whatever_the_query_order():
    times = np.linspace(0.0, 500.0, 2001)
    a = CurrentField(_gm_spec(11))
    forward = np.array([np.concatenate(at(a, t)) for t in times])
    b = CurrentField(_gm_spec(11))
    at(b, 480.0)  # jump far ahead first, then query backwards
    backward = np.array([np.concatenate(at(b, t)) for t in times[::-1]])[::-1]
    np.testing.assert_array_equal(forward, backward)
    c = CurrentField(_gm_spec(12))
    other = np.array([np.concatenate(at(c, t)) for t in times])
    assert np.max(np.abs(other[:, :2] - forward[:, :2])) > 0.05
    # it does vary: not the plain 2 m/s
    assert np.ptp(np.hypot(forward[:, 0], forward[:, 1])) > 0.1


def test_gauss_markov_long_run_statistics():
    """Stationary first-order Gauss-Markov: std sigma, autocorrelation exp(-lag/tau).

    2000 tau after a 20 tau transient gives about 1000 independent stretches (one per 2 tau),
    so the std estimate has a relative standard error near 1/sqrt(2 * 1000) = 2.2 % and the
    autocorrelation at lag tau about 0.03: the tolerances below (10 % and 0.1) are > 3 sigma."""
    tau, sigma_u, sigma_deg = 10.0, 0.1, 5.0
    field = CurrentField(_gm_spec(5))
    times = np.arange(20 * tau, 2020 * tau, tau / 10.0)
    vel = np.array([at(field, t)[0] for t in times])
    speed = np.hypot(vel[:, 0], vel[:, 1]) - 2.0
    direction = np.degrees(np.arctan2(vel[:, 1], vel[:, 0])) - 30.0
    assert np.std(speed) == pytest.approx(sigma_u, rel=0.1)
    assert np.std(direction) == pytest.approx(sigma_deg, rel=0.1)
    assert abs(np.mean(speed)) < 0.3 * sigma_u
    x = speed - speed.mean()
    lag = 10  # one tau
    rho = float(np.mean(x[:-lag] * x[lag:]) / np.var(x))
    assert rho == pytest.approx(math.exp(-1.0), abs=0.1)


def test_gauss_markov_velocity_and_derivative_are_continuous():
    field = CurrentField(_gm_spec(2))
    knot_dt = 10.0 / 20.0  # samples every tau / 20
    eps = 1e-9
    jumps_v, jumps_a, typical = [], [], []
    for j in range(1, 200):
        t = j * knot_dt
        vm, am = at(field, t - eps)
        vp, ap = at(field, t + eps)
        jumps_v.append(np.max(np.abs(vp - vm)))
        jumps_a.append(np.max(np.abs(ap - am)))
        typical.append(np.max(np.abs(ap)))
    assert max(jumps_v) < 1e-8
    assert max(jumps_a) < 1e-6 * max(typical)


@pytest.mark.parametrize(
    ("kwargs", "field_name"),
    [
        ({"speed_mps": -0.1}, "current speed_mps must be in [0, 5] m/s"),
        ({"speed_mps": math.nan}, "current speed_mps"),
        ({"speed_mps": math.inf}, "current speed_mps"),
        ({"speed_mps": 5.01}, "current speed_mps must be in [0, 5] m/s"),
        ({"speed_mps": 10**400}, "current speed_mps must be a finite number"),
        ({"direction_deg": math.nan}, "current direction_deg"),
        ({"direction_deg": -math.inf}, "current direction_deg"),
        ({"vertical_up_mps": 1.01}, "current vertical_up_mps must be in [-1, 1] m/s"),
        ({"vertical_up_mps": -1.01}, "current vertical_up_mps must be in [-1, 1] m/s"),
        ({"ramp_s": 0.0}, "current ramp_s"),
        ({"ramp_s": -1.0}, "current ramp_s"),
        ({"ramp_s": math.nan}, "current ramp_s"),
        (
            {"changes": (CurrentChange(5.0, 0.2, 0.0), CurrentChange(6.0, 0.3, 0.0))},
            "current change 1 time_s",
        ),
        (
            {"changes": (CurrentChange(10.0, 0.2, 0.0), CurrentChange(5.0, 0.3, 0.0))},
            "current change 1 time_s",
        ),
    ],
)
def test_current_spec_refuses_values_naming_the_argument(kwargs, field_name):
    with pytest.raises(InputError, match=re.escape(field_name)):
        CurrentSpec(**kwargs)


@pytest.mark.parametrize(
    ("args", "field_name"),
    [
        ((-1.0, 0.2, 0.0), "current change time_s must be in [0, inf] s"),
        ((math.inf, 0.2, 0.0), "current change time_s"),
        ((5.0, -0.2, 0.0), "current change speed_mps must be in [0, 5] m/s"),
        ((5.0, math.nan, 0.0), "current change speed_mps"),
        ((5.0, 5.5, 0.0), "current change speed_mps must be in [0, 5] m/s"),
        ((5.0, 0.2, math.nan), "current change direction_deg"),
        ((5.0, 0.2, 0.0, 2.0), "current change vertical_up_mps must be in [-1, 1] m/s"),
    ],
)
def test_current_change_refuses_values_naming_the_argument(args, field_name):
    with pytest.raises(InputError, match=re.escape(field_name)):
        CurrentChange(*args)


@pytest.mark.parametrize(
    ("args", "field_name"),
    [
        ((-0.1, 0.0, 10.0), "gauss_markov speed_sigma_mps must be in [0, 1] m/s"),
        ((1.01, 0.0, 10.0), "gauss_markov speed_sigma_mps must be in [0, 1] m/s"),
        ((19.0, 0.0, 10.0), "gauss_markov speed_sigma_mps"),  # the audit's 19 m/s currents
        ((0.1, -1.0, 10.0), "gauss_markov direction_sigma_deg must be in [0, 60] deg"),
        ((0.1, 61.0, 10.0), "gauss_markov direction_sigma_deg must be in [0, 60] deg"),
        ((0.1, math.nan, 10.0), "gauss_markov direction_sigma_deg"),
        ((0.1, 1.0, 0.0), "gauss_markov tau_s must be in [1, 1e+06] s"),
        ((0.1, 1.0, 0.99), "gauss_markov tau_s must be in [1, 1e+06] s"),
        ((0.1, 1.0, 1.01e6), "gauss_markov tau_s must be in [1, 1e+06] s"),
        ((0.1, 1.0, math.inf), "gauss_markov tau_s"),
        ((0.1, 1.0, 10.0, -1), "gauss_markov seed must be an integer in [0, 4294967295]"),
        ((0.1, 1.0, 10.0, 2**32), "gauss_markov seed must be an integer in [0, 4294967295]"),
    ],
)
def test_gauss_markov_refuses_values_naming_the_argument(args, field_name):
    with pytest.raises(InputError, match=re.escape(field_name)):
        GaussMarkov(*args)


@pytest.mark.parametrize(
    ("make", "field_name"),
    [
        (lambda: CurrentSpec(speed_mps="0.5"), "current speed_mps must be a real number"),
        (lambda: CurrentSpec(direction_deg=None), "current direction_deg must be a real number"),
        (lambda: CurrentSpec(vertical_up_mps=True), "current vertical_up_mps"),  # bool: no
        (lambda: CurrentSpec(ramp_s="2"), "current ramp_s must be a real number"),
        (lambda: CurrentSpec(changes=[CurrentChange(1.0, 0.2, 0.0)]), "current changes"),
        (lambda: CurrentSpec(changes=((1.0, 0.2, 0.0),)), "current changes"),
        (lambda: CurrentSpec(gauss_markov={"tau_s": 5.0}), "current gauss_markov"),
        (lambda: CurrentChange("5", 0.2, 0.0), "current change time_s must be a real number"),
        (lambda: CurrentChange(5.0, [0.2], 0.0), "current change speed_mps"),
        (lambda: GaussMarkov(0.1, 1.0, 10.0, seed=1.7), "gauss_markov seed must be an integer"),
        (lambda: GaussMarkov(0.1, 1.0, 10.0, seed=3.0), "gauss_markov seed must be an integer"),
        (lambda: GaussMarkov(0.1, 1.0, 10.0, seed=True), "gauss_markov seed must be an integer"),
        (lambda: GaussMarkov("0.1", 1.0, 10.0), "gauss_markov speed_sigma_mps"),
        (lambda: CurrentSpec(0.5).windowed("10", 20.0), "current window start_s"),
    ],
)
def test_wrong_types_are_a_type_error_naming_the_argument(make, field_name):
    with pytest.raises(TypeError, match=re.escape(field_name)):
        make()


def test_values_on_the_edges_of_their_ranges_are_accepted():
    gm = GaussMarkov(1.0, 60.0, 1.0, seed=2**32 - 1)
    spec = CurrentSpec(5.0, -720.0, -1.0, (CurrentChange(0.0, 5.0, 1e6, 1.0),), 1e-3, gm)
    assert spec.gauss_markov.seed == 2**32 - 1
    assert GaussMarkov(0.0, 0.0, 1e6, seed=np.int64(7)).seed == 7
    assert CurrentSpec(np.float64(0.5), 45).speed_mps == 0.5


def test_window_must_end_after_it_starts():
    with pytest.raises(InputError, match="end_s"):
        CurrentSpec(0.5, 0.0).windowed(20.0, 10.0)
    with pytest.raises(InputError, match="time_s"):
        CurrentSpec(0.5, 0.0, ramp_s=5.0).windowed(10.0, 12.0)  # shorter than the ramp
    with pytest.raises(InputError, match=re.escape("current window start_s must be in [0, inf]")):
        CurrentSpec(0.5, 0.0).windowed(-1.0, 20.0)


def test_still_current():
    assert CurrentSpec().is_still
    assert not CurrentSpec(vertical_up_mps=0.1).is_still
    assert not CurrentSpec(0.0, changes=(CurrentChange(5.0, 0.3, 0.0),)).is_still
    assert not CurrentSpec(0.0, gauss_markov=GaussMarkov(0.1, 0.0, 5.0)).is_still

"""The reduced strip rule for water smooth on the hull's scale (`layer_kernel.smooth_rule`):
four nodes (six with a grid) whose weights reproduce the 24 stations' sums for every
polynomial of degree below their count, against the full station-by-station quadrature (the
rule switched off), and the full quadrature's own error (against 2400 stations) that bounds
what the rule needs."""

import math

import mujoco
import numpy as np
import pytest

from auvsim.physics import layer_kernel as lk
from auvsim.physics.currents import CurrentSpec
from auvsim.physics.plugin import HydrodynamicLayer
from auvsim.physics.water import kinds as wk
from auvsim.physics.water import waves as ww
from auvsim.physics.water.example_grid import PATH
from auvsim.physics.water.field import WaterField, WaterSpec
from auvsim.physics.water.gridded import load_grid
from auvsim.vehicles.estimation import hull_stations
from auvsim.vehicles.geometry import load_geometry
from auvsim.vehicles.vehicle import load_vehicle

# a hull's strip wrench differs from the full quadrature's by at most this fraction of the
# strips' own size: for the paper variants' 50 m core at the places below (measured 2.3e-6),
# and for the smallest core the rule takes, 10 reaches, anywhere (LIMIT_TOLERANCE; measured
# 2.1e-4 at worst, at half its core radius: an attacker found 7.9e-5 against a stated 1e-5);
# both far below the 24 stations' own error (the last test; docs/physics.md)
TOLERANCE = 1e-5
LIMIT_TOLERANCE = 5e-4


@pytest.fixture(scope="module")
def sailfish():
    return load_vehicle("sailfish")


def test_the_rule_reproduces_the_station_sums_of_polynomials(sailfish):
    stations = sailfish.stations()
    field = WaterField(WaterSpec((wk.LambOseenEddy(250.0, 50.0, 0.0, 0.0),)))
    rule, z_lo, z_hi, reach = lk.smooth_rule(field.kinds, field.params, stations)
    assert (z_lo, z_hi) == (-math.inf, math.inf)  # an eddy: at any depth
    assert rule.shape == (lk.SMOOTH_NODES, 4)
    x = stations[:, 0]
    h = x[1] - x[0]
    assert reach == max(abs(x[0] - h / 2), abs(x[-1] + h / 2))  # the strips' farthest end
    for degree in range(lk.SMOOTH_NODES):
        f, fr = (x / reach) ** degree, (rule[:, 0] / reach) ** degree
        for column, w in enumerate((stations[:, 1], stations[:, 2], x * stations[:, 2])):
            assert rule[:, 1 + column] @ fr == pytest.approx(w @ f, rel=1e-12, abs=1e-12)


def test_the_rule_is_taken_only_for_a_smooth_water(sailfish):
    stations = sailfish.stations()
    h = stations[1, 0] - stations[0, 0]
    reach = max(abs(stations[0, 0] - h / 2), abs(stations[-1, 0] + h / 2))

    def rule(*parts):
        field = WaterField(WaterSpec(parts))
        return lk.smooth_rule(field.kinds, field.params, stations)[0]

    big = wk.LambOseenEddy(250.0, lk.SMOOTH_RADII * reach * 1.01, 0.0, 0.0)
    small = wk.LambOseenEddy(250.0, lk.SMOOTH_RADII * reach * 0.99, 0.0, 0.0)
    assert len(rule(big)) == lk.SMOOTH_NODES
    assert len(rule(big, CurrentSpec(0.5, 45.0), ww.RegularWave(1.0, 5.0))) == lk.SMOOTH_NODES
    assert len(rule(big, load_grid(PATH))) == lk.RULE_NODES  # a grid's degree 5 needs six
    assert len(rule(small)) == 0
    assert len(rule(big, wk.TabulatedProfile(((0.0, 0.5, 0.0), (50.0, 0.2, 0.0))))) == 0
    assert len(rule(wk.PowerLawProfile(0.5, 45.0, 100.0))) == lk.SMOOTH_NODES
    field = WaterField(WaterSpec((wk.PowerLawProfile(0.5, 45.0, 100.0),
                                  wk.LogProfile(0.3, 0.0, 60.0))))  # fmt: skip
    # a profile: only below the surface (where its depth is clipped) and away from its seabed
    _, z_lo, z_hi, _ = lk.smooth_rule(field.kinds, field.params, stations)
    assert (z_lo, z_hi) == (0.0, 60.0 - lk.SMOOTH_RADII * reach)
    assert len(rule(wk.LinearShear(0.5, 45.0, 0.01))) == 0  # affine: one point already


def layer_at(vehicle, water, north, east, angles_deg, t=2.0, depth=4.0, stations=None):
    model = vehicle.compile()
    data = mujoco.MjData(model)
    data.qpos[0:3] = [north, -east, -depth]
    quat = np.zeros(4)
    mujoco.mju_euler2Quat(quat, np.radians(angles_deg), "xyz")
    data.qpos[3:7] = quat
    data.qvel[0:6] = [1.5, -0.1, 0.05, 0.02, -0.03, 0.1]
    data.time = t
    mujoco.mj_forward(model, data)
    layer = HydrodynamicLayer(model, data, vehicle.coefficients, vehicle.spec.buoyancy_n,
                              WaterField(water), stations=vehicle.stations() if stations is None
                              else stations)  # fmt: skip
    layer._bind()
    return layer


@pytest.mark.parametrize("depth", [0.2, 3.0, 10.0, 35.0, 41.2])
def test_a_profile_takes_the_rule_only_away_from_the_surface_and_the_bed(sailfish, depth):
    """A tidal power-law profile and a log profile (seabed 60 m): the rule where the hull's
    span is below the surface and 10 reaches above the bed, within TOLERANCE of the full
    quadrature; elsewhere (0.2 m: the span reaches the surface; 41.2 m: within 10 reaches of
    the bed) the full quadrature itself."""
    parts = (wk.PowerLawProfile(0.5, 45.0, 60.0, tide=wk.Tide(700.0)),
             wk.LogProfile(0.3, 20.0, 60.0), CurrentSpec(0.3, 0.0))  # fmt: skip
    layer = layer_at(sailfish, WaterSpec(parts), 5.0, 3.0, [4.0, -15.0, 70.0], depth=depth)
    fast, full = strip_wrench(layer, True), strip_wrench(layer, False)
    no_profile = strip_wrench(layer_at(sailfish, WaterSpec(parts[2:]), 5.0, 3.0,
                                       [4.0, -15.0, 70.0], depth=depth), False)  # fmt: skip
    scale = np.abs(full - no_profile).max()
    assert scale > 0.0
    reach, ez = layer._scratch[lk.RULE + 3], -layer._xmat[6]  # the axis' NED z part
    span = reach * abs(ez)
    inside = depth - span > 0.0 and depth + span <= 60.0 - lk.SMOOTH_RADII * reach
    assert inside == (depth in (3.0, 10.0, 35.0))
    if inside:
        assert np.abs(fast - full).max() <= TOLERANCE * scale
        assert not np.array_equal(fast, full)  # the rule was taken
    else:
        assert np.array_equal(fast, full)


def strip_wrench(layer, with_rule: bool) -> np.ndarray:
    count = layer._scratch[lk.RULE]
    if not with_rule:
        layer._scratch[lk.RULE] = 0.0
    d = layer.data
    qfrc, mass = d.qfrc_passive.copy(), d.M.copy()
    lk.apply_layer(d.time, *layer._args)
    d.qfrc_passive[:], d.M[:] = qfrc, mass
    layer._scratch[lk.RULE] = count
    return layer._scratch[81:87].copy()  # apply_layer's strip wrench (FRD)


@pytest.mark.parametrize("distance", [0.0, 20.0, 56.0, 150.0])
@pytest.mark.parametrize("waves", [False, True])
def test_the_rule_gives_the_full_quadratures_strip_wrench(sailfish, distance, waves):
    eddy = wk.LambOseenEddy(250.0, 50.0, 0.0, 0.0, 0.1, -0.05)  # the paper variants' eddy
    parts = (eddy, CurrentSpec(0.5, 45.0)) + ((ww.RegularWave(1.0, 5.0, 60.0),) if waves else ())
    for bearing in (0.0, 1.0, 2.5):
        north, east = distance * math.cos(bearing), distance * math.sin(bearing)
        layer = layer_at(sailfish, WaterSpec(parts), north + 0.3, east, [4.0, -9.0, 70.0])
        assert layer._scratch[lk.RULE] == lk.SMOOTH_NODES
        fast, full = strip_wrench(layer, True), strip_wrench(layer, False)
        no_eddy = strip_wrench(layer_at(sailfish, WaterSpec(parts[1:]), north + 0.3, east,
                                        [4.0, -9.0, 70.0]), False)  # fmt: skip
        scale = np.abs(full - no_eddy).max()  # the eddy's own strips
        assert scale > 0.0
        assert np.abs(fast - full).max() <= TOLERANCE * scale


@pytest.mark.parametrize(("north", "east", "depth", "inside"), [
    (-145.0, -125.0, 10.0, True),  # mid-cell on every axis
    (-105.0, 35.0, 30.0, True),
    (-150.0, -120.0, 10.0, False),  # on a north and an east cell face
    (-145.0, -125.0, 20.0, False),  # on a depth face
    (-145.0, -125.0, 80.0, True),  # below the grid (held) and mid-cell across
])  # fmt: skip
def test_a_grid_takes_the_rule_only_within_one_cell(sailfish, north, east, depth, inside):
    """Within one cell of each axis the grid's a(x) along the hull is a polynomial of degree
    5 (multilinear in three coordinates, each affine in x; G v adds the degrees of G and v),
    which the six-node rule integrates exactly: the full quadrature's strip wrench to 1e-12.
    Across a face the full quadrature itself is taken."""
    water = WaterSpec((load_grid(PATH), CurrentSpec(0.2, 30.0)))
    layer = layer_at(sailfish, water, north, east, [4.0, -15.0, 70.0], t=45.0, depth=depth)
    assert layer._scratch[lk.RULE] == lk.RULE_NODES
    fast, full = strip_wrench(layer, True), strip_wrench(layer, False)
    scale = np.abs(full).max()
    assert scale > 0.0
    if inside:
        assert np.abs(fast - full).max() <= 1e-12 * scale
        assert not np.array_equal(fast, full)  # the rule was taken
    else:
        assert np.array_equal(fast, full)


def test_the_stations_own_error_is_far_above_the_rules(sailfish):
    """What the rule's tolerance is measured against: the 24 stations' midpoint sum is
    itself a quadrature of the slender-body integral (the hull's taper and its fin section
    vary on the strips' own scale), off the converged integral (2400 stations) by more than
    a thousandth of the eddy's strips, a hundred times the rule's TOLERANCE."""
    hull, fins = load_geometry(sailfish.folder / "geometry.toml")
    fine = hull_stations(hull, fins, sailfish.coefficients.rho, count=2400)
    eddy = wk.LambOseenEddy(250.0, 50.0, 0.0, 0.0)
    parts = (eddy, CurrentSpec(0.5, 45.0))
    worst = 0.0

    def strips(stations, water_parts, north, east):
        layer = layer_at(sailfish, WaterSpec(water_parts), north, east, [4.0, -9.0, 70.0],
                         stations=stations)  # fmt: skip
        return strip_wrench(layer, False)

    for place in ((0.3, 0.0), (10.0, 17.0), (30.0, 47.0)):
        coarse = strips(None, parts, *place) - strips(None, parts[1:], *place)
        converged = strips(fine, parts, *place) - strips(fine, parts[1:], *place)
        worst = max(worst, np.abs(coarse - converged).max() / np.abs(converged).max())
    assert worst > 10 * LIMIT_TOLERANCE


@pytest.mark.parametrize("distance", [0.0, 2.0, 0.5, 1.0])  # in core radii, then 2 m
@pytest.mark.parametrize("angles", [[0.0, 0.0, 0.0], [4.0, -9.0, 70.0], [0.0, 20.0, 135.0]])
def test_the_smallest_eddy_the_rule_takes_stays_within_its_bound(sailfish, distance, angles):
    stations = sailfish.stations()
    h = stations[1, 0] - stations[0, 0]
    reach = max(abs(stations[0, 0] - h / 2), abs(stations[-1, 0] + h / 2))
    core = lk.SMOOTH_RADII * reach * 1.0001
    parts = (wk.LambOseenEddy(250.0, core, 0.0, 0.0), CurrentSpec(0.5, 45.0))
    place = 2.0 if distance == 2.0 else distance * core
    for bearing in (0.0, 1.0, 2.5):
        north, east = place * math.cos(bearing), place * math.sin(bearing)
        layer = layer_at(sailfish, WaterSpec(parts), north, east, angles)
        assert layer._scratch[lk.RULE] == lk.SMOOTH_NODES
        fast, full = strip_wrench(layer, True), strip_wrench(layer, False)
        alone = strip_wrench(layer_at(sailfish, WaterSpec(parts[1:]), north, east, angles),
                             False)  # fmt: skip
        assert np.abs(fast - full).max() <= LIMIT_TOLERANCE * np.abs(full - alone).max()

"""The reduced strip rule for water smooth on the hull's scale (`layer_kernel.smooth_rule`):
six nodes whose weights reproduce the 24 stations' sums for every polynomial of degree below
six, against the full station-by-station quadrature (the rule switched off)."""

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
from auvsim.vehicles.vehicle import load_vehicle

# a hull's strip wrench differs from the full quadrature's by at most this fraction of the
# strips' own size (measured: at most 2.5e-10 for the 50 m core, docs/physics.md)
TOLERANCE = 1e-6


@pytest.fixture(scope="module")
def sailfish():
    return load_vehicle("sailfish")


def test_the_rule_reproduces_the_station_sums_of_polynomials(sailfish):
    stations = sailfish.stations()
    field = WaterField(WaterSpec((wk.LambOseenEddy(250.0, 50.0, 0.0, 0.0),)))
    rule, z_lo, z_hi, reach = lk.smooth_rule(field.kinds, field.params, stations)
    assert (z_lo, z_hi) == (-math.inf, math.inf)  # an eddy: at any depth
    assert rule.shape == (lk.RULE_NODES, 4)
    x = stations[:, 0]
    h = x[1] - x[0]
    assert reach == max(abs(x[0] - h / 2), abs(x[-1] + h / 2))  # the strips' farthest end
    for degree in range(lk.RULE_NODES):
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
    assert len(rule(big)) == lk.RULE_NODES
    assert len(rule(big, CurrentSpec(0.5, 45.0), ww.RegularWave(1.0, 5.0))) == lk.RULE_NODES
    assert len(rule(small)) == 0
    assert len(rule(big, wk.TabulatedProfile(((0.0, 0.5, 0.0), (50.0, 0.2, 0.0))))) == 0
    assert len(rule(wk.PowerLawProfile(0.5, 45.0, 100.0))) == lk.RULE_NODES
    field = WaterField(WaterSpec((wk.PowerLawProfile(0.5, 45.0, 100.0),
                                  wk.LogProfile(0.3, 0.0, 60.0))))  # fmt: skip
    # a profile: only below the surface (where its depth is clipped) and away from its seabed
    _, z_lo, z_hi, _ = lk.smooth_rule(field.kinds, field.params, stations)
    assert (z_lo, z_hi) == (0.0, 60.0 - lk.SMOOTH_RADII * reach)
    assert len(rule(wk.LinearShear(0.5, 45.0, 0.01))) == 0  # affine: one point already


def layer_at(vehicle, water, north, east, angles_deg, t=2.0, depth=4.0):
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
                              WaterField(water), stations=vehicle.stations())  # fmt: skip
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
        assert layer._scratch[lk.RULE] == lk.RULE_NODES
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
    fast, full = strip_wrench(layer, True), strip_wrench(layer, False)
    scale = np.abs(full).max()
    assert scale > 0.0
    if inside:
        assert np.abs(fast - full).max() <= 1e-12 * scale
        assert not np.array_equal(fast, full)  # the rule was taken
    else:
        assert np.array_equal(fast, full)

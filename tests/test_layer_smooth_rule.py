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
from auvsim.physics.water.field import WaterField, WaterSpec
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
    rule = lk.smooth_rule(field.kinds, field.params, stations)
    assert rule.shape == (lk.RULE_NODES, 4)
    x = stations[:, 0]
    reach = np.abs(x).max()
    for degree in range(lk.RULE_NODES):
        f, fr = (x / reach) ** degree, (rule[:, 0] / reach) ** degree
        for column, w in enumerate((stations[:, 1], stations[:, 2], x * stations[:, 2])):
            assert rule[:, 1 + column] @ fr == pytest.approx(w @ f, rel=1e-12, abs=1e-12)


def test_the_rule_is_taken_only_for_a_smooth_water(sailfish):
    stations = sailfish.stations()
    reach = np.abs(stations[:, 0]).max()

    def rule(*parts):
        field = WaterField(WaterSpec(parts))
        return lk.smooth_rule(field.kinds, field.params, stations)

    big = wk.LambOseenEddy(250.0, lk.SMOOTH_RADII * reach * 1.01, 0.0, 0.0)
    small = wk.LambOseenEddy(250.0, lk.SMOOTH_RADII * reach * 0.99, 0.0, 0.0)
    assert len(rule(big)) == lk.RULE_NODES
    assert len(rule(big, CurrentSpec(0.5, 45.0), ww.RegularWave(1.0, 5.0))) == lk.RULE_NODES
    assert len(rule(small)) == 0
    assert len(rule(big, wk.PowerLawProfile(0.5, 45.0, 100.0))) == 0  # kinked at the surface
    assert len(rule(wk.LinearShear(0.5, 45.0, 0.01))) == 0  # affine: one point already


def layer_at(vehicle, water, north, east, angles_deg, t=2.0):
    model = vehicle.compile()
    data = mujoco.MjData(model)
    data.qpos[0:3] = [north, -east, -4.0]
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

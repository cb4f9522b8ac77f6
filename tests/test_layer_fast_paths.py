"""The compiled layer's fast paths (physics/layer_kernel.py): what a water field does not need
is skipped, with the result of the full evaluation.

- Where the skipped terms are exactly zero (no waves; no field that varies in space, so every
  strip-theory station feels the CB's acceleration), the layer's output with its own plan is
  the full plan's to the bit.
- The waves along the hull are summed by a complex recurrence from station to station; against
  the direct evaluation (every component's Airy acceleration at every station, through the
  point evaluation `WaterField.sample`, summed here in numpy) it agrees to 1e-9 of the strip
  wrench, for deep and finite-depth, long- and short-crested seas and a regular beam wave.
"""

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

S = np.diag([1.0, -1.0, -1.0])  # MuJoCo NWU/FLU <-> NED/FRD


@pytest.fixture(scope="module")
def sailfish():
    return load_vehicle("sailfish")


def moving_layer(vehicle, water: WaterSpec, stations: bool, t: float = 3.7):
    """A bound (not installed) layer of `water` on the vehicle at a turning, pitched, rolled
    state (so the hull's axis has a vertical part), forward-evaluated at time t."""
    model = vehicle.compile()
    data = mujoco.MjData(model)
    data.qpos[0:3] = [12.0, -7.0, -9.0]
    quat = np.zeros(4)
    mujoco.mju_euler2Quat(quat, np.radians([5.0, -12.0, 33.0]), "xyz")
    data.qpos[3:7] = quat
    data.qvel[0:6] = [1.4, -0.2, 0.1, 0.05, -0.03, 0.08]
    data.time = t
    mujoco.mj_forward(model, data)
    layer = HydrodynamicLayer(
        model, data, vehicle.coefficients, vehicle.spec.buoyancy_n, WaterField(water),
        stations=vehicle.stations() if stations else None,
    )  # fmt: skip
    layer._bind()
    return layer


def evaluate(layer, plan: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """One apply_layer call (with `plan` in place of the layer's own): what it writes."""
    args = list(layer._args)
    if plan is not None:
        args[next(i for i, a in enumerate(args) if a is layer._plan)] = plan
    d = layer.data
    qfrc, mass = d.qfrc_passive.copy(), d.M.copy()
    lk.apply_layer(d.time, *args)
    out = {"qfrc": d.qfrc_passive.copy(), "M": d.M.copy(), "nu_r": layer.nu_r.copy(),
           "wrench": layer.wrench.copy()}  # fmt: skip
    d.qfrc_passive[:], d.M[:] = qfrc, mass
    return out


EXACT = {
    "still": WaterSpec(),
    "constant current": WaterSpec((CurrentSpec(0.5, 45.0, vertical_up_mps=0.01),)),
    "scheduled current, mid-ramp": WaterSpec((CurrentSpec(0.2, 10.0).windowed(2.0, 10.0),)),
    "drifting eddy": WaterSpec((wk.LambOseenEddy(300.0, 8.0, 15.0, -4.0, 0.2, -0.1),)),
    "tidal power-law profile": WaterSpec((wk.PowerLawProfile(0.5, 45.0, 30.0,
                                                             tide=wk.Tide(700.0)),)),
    "gridded (example NetCDF)": WaterSpec((load_grid(PATH),)),
}


@pytest.mark.parametrize("name", list(EXACT))
def test_without_waves_the_plan_gives_the_full_evaluation_to_the_bit(sailfish, name):
    layer = moving_layer(sailfish, EXACT[name], stations=True)
    assert not layer._plan[lk.HAS_WAVES]
    fast, full = evaluate(layer), evaluate(layer, lk.FULL_PLAN)
    for key in fast:
        assert np.array_equal(fast[key], full[key]), (name, key, fast[key] - full[key])


def moved(layer, north_m: float, dt_s: float) -> None:
    """The layer's MjData elsewhere, faster the other way and later (forward-evaluated)."""
    d = layer.data
    d.qpos[0:3] += [north_m, 25.0, -6.0]
    d.qvel[0:6] *= -1.3
    d.time += dt_s
    mujoco.mj_forward(layer.model, d)


@pytest.mark.parametrize("name", list(EXACT))
def test_a_steady_water_is_sampled_once_then_kept_to_the_bit(sailfish, name):
    """Still water and a constant current are the same everywhere and always (the plan's
    STEADY): the first evaluation's sample is kept; elsewhere and later the result is still the
    full evaluation's. Every other water is sampled at each evaluation."""
    layer = moving_layer(sailfish, EXACT[name], stations=True)
    assert bool(layer._plan[lk.STEADY]) == (name in ("still", "constant current"))
    evaluate(layer)
    assert layer._scratch[lk.STEADY_KEPT] == layer._plan[lk.STEADY]
    moved(layer, 40.0, 55.0)
    fast, full = evaluate(layer), evaluate(layer, lk.FULL_PLAN)
    for key in fast:
        assert np.array_equal(fast[key], full[key]), (name, key, fast[key] - full[key])


def test_a_kept_sample_is_dropped_when_the_layer_is_bound_to_other_water(sailfish):
    layer = moving_layer(sailfish, EXACT["constant current"], stations=True)
    evaluate(layer)
    layer.current = WaterField(WaterSpec((CurrentSpec(0.9, 200.0),)))
    layer._bind()
    fast, full = evaluate(layer), evaluate(layer, lk.FULL_PLAN)
    assert np.array_equal(fast["wrench"], full["wrench"])
    kept = evaluate(moving_layer(sailfish, EXACT["constant current"], stations=True))
    assert np.max(np.abs(fast["wrench"] - kept["wrench"])) > 1e-3  # the teeth: other water


def test_the_plan_skips_the_stations_only_where_they_add_nothing(sailfish):
    """Teeth for the test above: a drifting eddy's acceleration varies along the hull, so its
    stations change the wrench and its plan keeps them; a scheduled current's does not."""
    eddy, current = EXACT["drifting eddy"], EXACT["scheduled current, mid-ramp"]
    with_st, without = (evaluate(moving_layer(sailfish, eddy, s)) for s in (True, False))
    assert moving_layer(sailfish, eddy, True)._plan[lk.FIELD_VARIES]
    assert np.max(np.abs(with_st["wrench"] - without["wrench"])) > 1e-6
    assert not moving_layer(sailfish, current, True)._plan[lk.FIELD_VARIES]


# name -> (water, whether strip theory adds anything: one steady shear's G G is zero, since
# its velocity is along its direction and varies across it, so the acceleration is uniform)
AFFINE = {
    "linear shear": (WaterSpec((wk.LinearShear(0.5, 45.0, 0.02),)), False),
    "tidal shear in a ramping current": (WaterSpec((
        CurrentSpec(0.2, 10.0, vertical_up_mps=0.01).windowed(2.0, 10.0),
        wk.LinearShear(0.5, 45.0, 0.02, tide=wk.Tide(900.0)),
        wk.LinearShear(0.1, -30.0, -0.05),
    )), True),
}


@pytest.mark.parametrize("name", list(AFFINE))
def test_an_affine_field_takes_one_point_for_the_stations(sailfish, name):
    """Uniform currents and linear shears are affine in space, so the material acceleration's
    difference from the CB's is x times its difference at one unit along the hull: the plan
    evaluates that point in place of the 24 stations. Against the full plan (every station)
    it agrees to 1e-12 of each output's largest entry (exact but for rounding); the stations'
    part is what it should be: nothing for one steady shear (G G = 0), far more than the
    rounding for crossing, tidal shears in a ramping current."""
    water, acts = AFFINE[name]
    layer = moving_layer(sailfish, water, stations=True, t=2.6)
    assert layer._plan[lk.AFFINE] and layer._plan[lk.FIELD_VARIES]
    fast, full = evaluate(layer), evaluate(layer, lk.FULL_PLAN)
    for key in fast:
        scale = np.max(np.abs(full[key]))
        assert np.max(np.abs(fast[key] - full[key])) <= 1e-12 * scale, (key, fast[key] - full[key])
    bare = evaluate(moving_layer(sailfish, water, stations=False, t=2.6))
    strip = np.max(np.abs(bare["wrench"] - full["wrench"]))
    assert strip > 1e-6 if acts else strip <= 1e-12 * np.max(np.abs(full["wrench"]))
    assert not moving_layer(sailfish, EXACT["drifting eddy"], True)._plan[lk.AFFINE]


def direct_strip(layer, field: WaterField) -> np.ndarray:
    """The strip-theory wrench (FRD) by the direct evaluation: the water's material
    acceleration at each station by the point evaluation, minus the CB's, in body axes,
    weighted by the stations' rho A dx and (rho A + m_a) dx."""
    d = layer.data
    r_nf = S @ layer._xmat.reshape(3, 3) @ S  # body FRD -> NED
    cb = S @ d.qpos[0:3]
    a_cb = field.sample(cb, d.time).acceleration
    out = np.zeros(6)
    for x, wa, wt in layer.stations:
        b = r_nf.T @ (field.sample(cb + x * r_nf[:, 0], d.time).acceleration - a_cb)
        out += [wa * b[0], wt * b[1], wt * b[2], 0.0, -x * wt * b[2], x * wt * b[1]]
    return out


SEAS = {
    "irregular sea, 200 components, deep": ww.IrregularSea(0.9, 3.0, 30.0, 3.3, 10.0),
    "short-crested sea, finite depth": ww.IrregularSea(1.5, 4.0, 120.0, 2.0, 5.0,
                                                       components=60, water_depth_m=15.0),
    "regular beam wave": ww.RegularWave(1.0, 2.5, 123.0),
}


@pytest.mark.parametrize("name", list(SEAS))
def test_the_waves_along_the_hull_are_the_direct_evaluation(sailfish, name):
    water = WaterSpec((SEAS[name], CurrentSpec(0.3, 200.0)))
    layer = moving_layer(sailfish, water, stations=True)
    plain = moving_layer(sailfish, water, stations=False)
    strip = evaluate(layer)["wrench"] - evaluate(plain)["wrench"]
    expected = direct_strip(layer, WaterField(water))
    scale = np.max(np.abs(expected))
    assert scale > 1.0  # newtons: the strip wrench is there to be compared
    rounding = 1e-13 * np.max(np.abs(evaluate(plain)["wrench"]))
    assert np.max(np.abs(strip - expected)) <= 1e-9 * scale + rounding, (strip, expected)


def test_waves_with_a_varying_field_sum_both_parts(sailfish):
    """Waves and an eddy together: the stations take the eddy point by point and the waves
    by recurrence; their sum is the direct evaluation of the whole water."""
    water = WaterSpec((SEAS["regular beam wave"], EXACT["drifting eddy"].parts[0]))
    layer = moving_layer(sailfish, water, stations=True)
    plain = moving_layer(sailfish, water, stations=False)
    strip = evaluate(layer)["wrench"] - evaluate(plain)["wrench"]
    expected = direct_strip(layer, WaterField(water))
    assert np.max(np.abs(strip - expected)) <= 1e-9 * np.max(np.abs(expected)) + 1e-11


def test_the_plan_reads_the_water(sailfish):
    plan = moving_layer(sailfish, WaterSpec((SEAS["short-crested sea, finite depth"],)),
                        True)._plan  # fmt: skip
    # waves, no varying field, finite depth, affine, not steady (the waves move)
    assert plan.tolist() == [1, 0, 1, 1, 0]
    deep = moving_layer(sailfish, WaterSpec((SEAS["regular beam wave"],
                                             wk.LinearShear(0.5, 0.0, 0.01))), True)._plan
    assert deep.tolist() == [1, 1, 0, 1, 0]
    eddy = moving_layer(sailfish, EXACT["drifting eddy"], True)._plan
    assert eddy.tolist() == [0, 1, 0, 0, 0]


def test_a_steady_eddy_keeps_the_strips_of_its_centripetal_acceleration(sailfish):
    """A steady eddy's water accelerates (toward its centre) by a different amount at each
    station: the simulator must give its layer the stations (their moment is not zero)."""
    from auvsim.sim.simulation import Simulation

    eddy = WaterSpec((wk.LambOseenEddy(300.0, 8.0, 15.0, -4.0),))
    assert len(Simulation(sailfish, current=eddy).layer.stations) > 0
    assert len(Simulation(sailfish, current=EXACT["constant current"]).layer.stations) == 0
    strips, lumped = (evaluate(moving_layer(sailfish, eddy, s)) for s in (True, False))
    assert abs(strips["wrench"][5] - lumped["wrench"][5]) > 1e-6


def test_the_stations_reuse_what_depends_on_time_only():
    """The hull's stations share the CB's time: a uniform current's schedule, a tide factor
    and a grid's time cell are computed at the CB and read at the stations. Each station's
    material acceleration (`station_acceleration`) is its own full evaluation's to the bit
    (the reference: water_point with a fresh cache, then material_acceleration), and reading
    a cache filled at another time changes it (it is read)."""
    water = WaterField(WaterSpec((
        CurrentSpec(0.2, 10.0).windowed(2.0, 10.0),
        wk.LinearShear(0.5, 45.0, 0.02, tide=wk.Tide(900.0)),
        wk.LambOseenEddy(300.0, 8.0, 15.0, -4.0, 0.2, -0.1),
        load_grid(PATH),
        wk.PowerLawProfile(0.4, 20.0, 80.0, tide=wk.Tide(700.0)),
    )))  # fmt: skip
    kinds, p = water.kinds, water.params
    rows = len(kinds)
    t = 2.6  # mid-ramp
    k = np.empty(lk.KIND_SAMPLE)
    cache = np.empty((rows, lk.KIND_CACHE))
    cb = np.empty(lk.WATER_SAMPLE)
    lk.water_point(kinds, p, t, 12.0, -7.0, 9.0, False, cb, k, cache)
    stale = np.empty((rows, lk.KIND_CACHE))
    lk.water_point(kinds, p, t + 1.0, 12.0, -7.0, 9.0, False, cb, k, stale)
    extra = np.array([0.03, -0.2, 0.01])  # a Gauss-Markov current's velocity, say
    for x in np.linspace(-1.8, 1.8, 7):
        point = (12.0 + 0.8 * x, -7.0 + 0.55 * x, 9.0 + 0.2 * x)
        full = np.empty(lk.WATER_SAMPLE)
        lk.water_point(kinds, p, t, *point, False, full, k, np.empty((rows, lk.KIND_CACHE)))
        expected = [lk.material_acceleration(full, extra, i) for i in range(3)]
        reused = lk.station_acceleration(kinds, p, t, *point, k, cache, extra)
        wrong = lk.station_acceleration(kinds, p, t, *point, k, stale, extra)
        assert np.array_equal(reused, expected), np.subtract(reused, expected)
        assert np.array_equal(np.signbit(reused), np.signbit(expected))
        assert np.max(np.abs(np.subtract(wrong, expected))) > 1e-6

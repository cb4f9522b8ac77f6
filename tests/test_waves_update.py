"""The opt-in cheaper sea (`update_period_s`): the waves on the hull from a quadratic in time
through three exact evaluations along the hull's predicted path, against the exact evaluation
(`waves_on_hull` at every time) on a moving hull, and the refusal of too long a period."""

import math

import mujoco
import numpy as np
import pytest

from auvsim.errors import InputError
from auvsim.experiments.water_tables import read_water
from auvsim.physics import layer_kernel as lk
from auvsim.physics.water import waves as ww
from auvsim.physics.water.field import WaterField, WaterSpec
from auvsim.sim.simulation import Simulation
from auvsim.vehicles.vehicle import load_vehicle

STATIONS = np.column_stack([np.linspace(-1.6, 1.9, 24), np.full(24, 20.0), np.full(24, 45.0)])


def values(field, t, p, e, v, w, period, tolerance, state):
    """(exact, interpolated) WAVE_VALUES at one evaluation: v at the CB, then the 21 sums."""
    kinds, params = field.kinds, field.params
    work = np.zeros((lk.WAVE_WORK_ROWS, lk.wave_components(kinds, params)))
    out, sums, tmp = np.zeros(18), np.zeros(21), np.zeros(18)
    lk.waves_on_hull(kinds, params, t, *p, *e, STATIONS, False, out, sums, work)
    exact = np.concatenate([out[:3], sums])
    out2, sums2 = np.zeros(18), np.zeros(21)
    lk.waves_interpolated(kinds, params, t, period, tolerance, *p, *e, np.asarray(v, float),
                          np.asarray(w, float), STATIONS, False, out2, sums2, work, state,
                          tmp)  # fmt: skip
    assert np.array_equal(out2[12:15], sums2[9:12])  # dv/dt at the CB as waves_on_hull's
    return exact, np.concatenate([out2[:3], sums2])


def run(field, period, tolerance, path, duration, dt=0.01):
    """Exact and interpolated values at RK4's evaluation times (t, t + h/2 twice, t + h)."""
    state = np.full(lk.WAVE_STATE, np.nan)
    exact, approx = [], []
    for n in range(round(duration / dt)):
        for stage in (0.0, 0.5, 0.5, 1.0):
            t = (n + stage) * dt
            p, e, v, w = path(t)
            a, b = values(field, t, p, e, v, w, period, tolerance, state)
            exact.append(a)
            approx.append(b)
    return np.array(exact), np.array(approx)


def straight(speed, heading, depth, yaw_rate=0.0):
    """A level hull at constant speed turning at a constant rate (its path is the prediction,
    but for the turn's curvature of the CB's track)."""
    def path(t):
        psi = heading + yaw_rate * t
        if yaw_rate == 0.0:
            p = (speed * t * math.cos(heading), speed * t * math.sin(heading), depth)
        else:
            p = (speed / yaw_rate * (math.sin(psi) - math.sin(heading)),
                 speed / yaw_rate * (math.cos(heading) - math.cos(psi)), depth)  # fmt: skip
        e = (math.cos(psi), math.sin(psi), 0.0)
        return p, e, (speed * e[0], speed * e[1], 0.0), (0.0, 0.0, yaw_rate)
    return path


def test_a_regular_wave_stays_within_the_interpolation_bound_and_scales_as_its_cube():
    # head sea at 1.5 m/s: every station on the predicted path, encounter w + k U
    wave = ww.RegularWave(1.0, 3.0, 180.0)
    field = WaterField(WaterSpec((wave,)))
    a, w, k = 0.5, 2 * math.pi / 3.0, ww.wavenumber(2 * math.pi / 3.0)
    omega_e, depth = w + k * 1.5, 5.0
    amplitude = a * w * math.exp(-k * depth)  # of the orbital velocity at the CB
    errors = []
    for period in (0.08, 0.04):
        exact, approx = run(field, period, 1.0, straight(1.5, 0.0, depth), 3.0)
        error = np.abs(approx[:, :3] - exact[:, :3]).max()
        bound = ww.interpolation_error_bound(omega_e, period) * amplitude
        assert error <= bound * (1 + 1e-9)
        assert error >= 0.3 * bound  # the bound is what the interpolation reaches
        errors.append(error)
    assert errors[0] / errors[1] == pytest.approx(8.0, rel=0.15)


def test_an_irregular_sea_on_a_turning_accelerating_hull_within_the_stated_limit():
    sea = ww.IrregularSea(0.9, 3.0, 30.0, 3.3, 10.0, seed=4)
    rows = sea.components_array()
    period, tolerance = 0.9 * ww.max_update_period(rows), ww.path_tolerance_m(rows)
    field = WaterField(WaterSpec((sea,)))

    def path(t):  # speeding up, turning and pitching: off the predicted path
        u, psi, theta = 1.0 + 0.3 * t, 0.3 * t, 0.1 * math.sin(t)
        x = t + 0.15 * t * t
        p = (x, 0.2 * x * x, 3.0 + 0.2 * math.sin(0.5 * t))
        e = (math.cos(theta) * math.cos(psi), math.cos(theta) * math.sin(psi),
             -math.sin(theta))  # fmt: skip
        return p, e, (u, 0.4 * x * u, 0.1 * math.cos(0.5 * t)), (0.0, 0.1 * math.cos(t), 0.3)

    exact, approx = run(field, period, tolerance, path, 4.0)
    # each quantity's error against its own range over the run: the limit on each component
    # (interpolation and stray, 2 UPDATE_ERROR_LIMIT), the sum's error is well within it
    scale = np.abs(exact).max(axis=0)
    assert (np.abs(approx - exact) <= 2 * ww.UPDATE_ERROR_LIMIT * scale).all()
    # and the interpolation is not the exact evaluation in disguise
    assert (np.abs(approx - exact) > 1e-9 * scale).any()


def test_a_reset_elsewhere_makes_a_fresh_update():
    field = WaterField(WaterSpec((ww.RegularWave(1.0, 4.0, 90.0),)))
    state = np.full(lk.WAVE_STATE, np.nan)
    args = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.05, 0.001, state)
    values(field, 0.0, (0.0, 0.0, 2.0), (1.0, 0.0, 0.0), *args)
    exact, approx = values(field, 0.01, (3.0, 1.0, 2.0), (0.0, 1.0, 0.0), *args)
    assert np.array_equal(exact, approx)  # the first node of a fresh update is exact


def test_the_layer_with_a_period_follows_the_exact_sea():
    vehicle = load_vehicle("sailfish")
    sea = dict(hs_m=0.875, tp_s=3.9, direction_deg=150.0, gamma=3.3, spreading_s=10.0, seed=3)
    rows = ww.IrregularSea(**sea).components_array()
    runs = {}
    for period in (0.0, 0.9 * ww.max_update_period(rows)):
        sim = Simulation(vehicle, WaterSpec((ww.IrregularSea(**sea, update_period_s=period),)),
                         dt_s=0.01)  # fmt: skip
        with sim.layer:
            assert sim.layer._scalars[2] == period
            sim.reset(0.0, None, 3.0)
            sim.data.qvel[0] = 1.0
            wrench = []
            for _ in range(500):
                mujoco.mj_step(sim.model, sim.data)
                wrench.append(sim.layer.wrench.copy())
        runs[period] = (sim.data.qpos.copy(), np.array(wrench))
    (q0, w0), (q1, w1) = runs.values()
    assert np.abs(q1[:3] - q0[:3]).max() < 1e-3  # m after 5 s
    scale = np.abs(w0).max(axis=0)
    assert (np.abs(w1 - w0) <= 0.01 * scale + 1e-9).all()


def test_too_long_a_period_is_refused_with_the_field_and_its_range():
    rows = ww.IrregularSea(0.9, 3.0).components_array()
    limit = ww.max_update_period(rows)
    assert 0.01 < limit < 0.2
    ww.IrregularSea(0.9, 3.0, update_period_s=limit)
    with pytest.raises(InputError, match=r"sea update_period_s.*the limit is this sea.s"):
        ww.IrregularSea(0.9, 3.0, update_period_s=1.01 * limit)
    with pytest.raises(InputError, match="regular wave update_period_s"):
        ww.RegularWave(1.0, 3.0, update_period_s=-0.01)
    # the limit is the stated bound at the significant frequency, met with equality
    omega, k = ww.significant_component(rows)
    bound = ww.interpolation_error_bound(omega + k * ww.ENCOUNTER_SPEED_M_S, limit)
    assert bound == pytest.approx(ww.UPDATE_ERROR_LIMIT, rel=1e-12)


def test_the_toml_key_reaches_the_sea_and_the_layer(tmp_path):
    table = {"sea": {"kind": "irregular", "hs_m": 0.9, "tp_s": 3.0, "update_period_s": 0.02}}
    spec = read_water("test.toml", table, tmp_path)
    assert WaterField(spec).wave_update[0] == 0.02
    table["sea"]["update_period_s"] = 0.5
    with pytest.raises(InputError, match="update_period_s"):
        read_water("test.toml", table, tmp_path)
    # the default: exact at every evaluation
    assert WaterField(WaterSpec((ww.IrregularSea(0.9, 3.0),))).wave_update == (0.0, 0.0)


def test_a_period_is_refused_for_a_hull_faster_than_its_bound_assumes():
    import copy
    from dataclasses import replace

    from auvsim.experiments.runner import check_start
    from auvsim.experiments.scenarios import load_scenario
    from auvsim.vehicles.vehicle import load_vehicle

    s = load_scenario("lake_40_sea")
    parts = tuple(replace(p, update_period_s=0.05) if isinstance(p, ww.IrregularSea) else p
                  for p in s.water.parts)  # fmt: skip
    assert parts != s.water.parts
    coarse, plant = replace(s, water=WaterSpec(parts)), copy.copy(load_vehicle("sailfish"))
    # four times the thrust (top speed 5.7 m/s): the Sailfish's own 2.85 m/s is refused
    # before the sea's bound is looked at
    plant.spec = replace(plant.spec, max_thrust_n=4 * plant.spec.max_thrust_n)
    check_start(coarse, plant)  # 0.5 m/s
    check_start(replace(coarse, speed_mps=ww.ENCOUNTER_SPEED_M_S), plant)
    with pytest.raises(InputError, match=r"speed_mps 4 m/s with a sea's update_period_s > 0"):
        check_start(replace(coarse, speed_mps=4.0), plant)
    check_start(replace(s, speed_mps=4.0), plant)  # the exact sea: any speed

"""The run loop's one compiled call a sample against the Python path it replaces: the holds'
kernel against the holds written out in Python, and whole runs against the same runs stepped
from Python (each Simulation.hold, Recorder.store, mj_step and read a call of its own)."""

import math
from dataclasses import replace

import numpy as np
import pytest

from auvsim.experiments.runner import run_scenario
from auvsim.experiments.scenarios import load_scenario
from auvsim.physics.currents import CurrentSpec
from auvsim.sim import simulation
from auvsim.sim.simulation import Simulation
from auvsim.sim.state_kernel import hold_step, py_clip

EDGES = [math.nan, -math.inf, math.inf, -0.0, 0.0, -1.0, 1.0, 0.5, -0.5, 2.0]


def same(a: float, b: float) -> bool:
    return np.float64(a).tobytes() == np.float64(b).tobytes()


def test_py_clip_is_pythons_min_max_on_ties_signed_zeros_and_nan():
    for value in EDGES:
        for low in (-1.0, -0.0, 0.0, math.nan):
            for high in (1.0, 0.0, -0.0, math.nan):
                assert same(py_clip(value, low, high), min(max(value, low), high)), (
                    value, low, high)


def python_holds(p, speed_int, depth_int, pitch_sp_given, u_rel, z, pitch, q):
    """The speed and depth holds as Simulation.hold wrote them in Python before the kernel."""
    (h, speed, depth, thrust_n, ff, kp, ki, max_pitch, depth_kp, depth_ki, pitch_kp, pitch_kd,
     stern_limit, max_thrust) = p
    if math.isnan(thrust_n):
        err_u = speed - u_rel
        thrust = ff + kp * err_u + ki * speed_int
        if 0.0 < thrust < max_thrust:
            speed_int += err_u * h
        thrust = min(max(thrust, 0.0), max_thrust)
    else:
        thrust = thrust_n
    if pitch_sp_given is None:
        err_z = z - depth
        pitch_sp = depth_kp * err_z + depth_ki * depth_int
        if abs(pitch_sp) < max_pitch:
            depth_int += err_z * h
    else:
        pitch_sp = pitch_sp_given
    pitch_sp = min(max(pitch_sp, -max_pitch), max_pitch)
    stern = pitch_kp * (pitch - pitch_sp) + pitch_kd * q
    return thrust, min(max(stern, -stern_limit), stern_limit), speed_int, depth_int


@pytest.mark.parametrize("seed", range(6))
def test_hold_step_is_the_python_holds_to_the_bit(seed):
    rng = np.random.default_rng(seed)
    thrust_n = math.nan if seed % 2 == 0 else float(rng.uniform(0, 50))
    p = np.array([0.1, 1.5, 10.0, thrust_n, 8.0, 20.0, 4.0, math.radians(20.0),
                  rng.uniform(0.01, 0.3), rng.uniform(0.0, 0.05), rng.uniform(0.5, 3.0),
                  rng.uniform(0.1, 2.0), math.radians(25.0), 40.0])  # fmt: skip
    a = b = (0.0, 0.0)
    for i in range(400):  # large errors too, so both holds saturate and stop integrating
        u_rel, z = rng.normal(1.5, 1.0), rng.normal(10.0, 5.0)
        pitch, q = rng.normal(0.0, 0.4), rng.normal(0.0, 0.3)
        given = float(rng.normal(0.0, 0.5)) if seed >= 3 and i % 3 == 0 else None
        want = python_holds(p, *b, given, u_rel, z, pitch, q)
        got = hold_step(p, *a, given is not None, 0.0 if given is None else given, u_rel, z,
                        pitch, q)
        assert all(same(x, y) for x, y in zip(got, want, strict=True)), (i, got, want)
        a, b = got[2:], want[2:]


def assert_same_columns(a, b):
    assert a.columns.keys() == b.columns.keys()
    for name in a.columns:
        assert a[name].tobytes() == b[name].tobytes(), name


@pytest.mark.parametrize("name", ["tracking", "path_tracking_sensors", "heading_change_current"])
def test_a_fused_scenario_run_records_what_the_python_path_records(name, monkeypatch):
    # the sensors scenario's holds read the navigation estimate (hold_input); the current's
    # water is read in Python after the compiled call
    scenario = replace(load_scenario(name), duration_s=20.0)
    scenario = replace(scenario, analysis=replace(scenario.analysis, window_s=(0.0, 20.0)))
    calls = []
    fused_call = simulation.control_sample
    monkeypatch.setattr(simulation, "control_sample", lambda *a: calls.append(1) or fused_call(*a))
    fused = run_scenario(scenario, "pid").trajectory
    assert len(calls) == len(fused)  # the fused path ran, every sample
    monkeypatch.setattr(Simulation, "_steps_compiled", lambda self: False)
    stepped = run_scenario(scenario, "pid").trajectory
    assert_same_columns(fused, stepped)


@pytest.mark.parametrize("current", [None, CurrentSpec(0.3, 45.0)])
def test_open_loop_stern_planes_constant_thrust_and_a_pitch_command_fuse_the_same(
    sailfish, current, monkeypatch
):
    def runs():
        sim = Simulation(sailfish, current)
        yield sim.run(15.0, math.radians(5.0), thrust_n=20.0, stern_plane=math.radians(-3.0))
        sim = Simulation(sailfish, current)
        yield sim.run(15.0, lambda s: -0.5 * s.heading_rad, control_period_s=0.2,
                      pitch_command=lambda s: math.radians(4.0) * math.sin(s.time_s))

    fused = list(runs())
    monkeypatch.setattr(Simulation, "_steps_compiled", lambda self: False)
    for a, b in zip(fused, runs(), strict=True):
        assert_same_columns(a, b)


def test_the_run_table_refuses_an_array_it_cannot_address(sailfish):
    # the compiled call reads the arrays through their addresses: a wrong shape, dtype or a
    # strided view would be read as something else, so the table is refused
    from auvsim.sim.stepping import RUN_DATA, RUN_FLOATS_SIZE, run_table
    from auvsim.sim.trajectory import BASE_COLUMNS

    sim = Simulation(sailfish)
    good = np.zeros((4, len(BASE_COLUMNS)))
    floats = np.zeros(RUN_FLOATS_SIZE)

    def table(rows, wrench=sim.layer.wrench, f=floats, stops=sim._stops):
        return run_table(sim._model_address, sim._data_address, sim._qpos, sim._qvel,
                         sim._ctrl, rows, wrench, f, stops, (0, 1, 2), (7, 8), 10, False,
                         False)  # fmt: skip

    assert table(good)[RUN_DATA] == sim._data_address
    bad = [np.zeros((4, 5)), good.astype(np.float32), np.zeros((4, 2 * len(BASE_COLUMNS)))[:, ::2]]
    for rows in bad:
        with pytest.raises(ValueError, match="contiguous float64"):
            table(rows)
    with pytest.raises(ValueError, match="contiguous float64"):
        table(good, f=np.zeros(RUN_FLOATS_SIZE - 1))
    with pytest.raises(ValueError, match="contiguous float64"):  # the stops' table too
        table(good, stops=np.repeat(sim._stops, 2)[::2])

"""The MuJoCo layer: process-global callback, clean removal, generalized forces, integrators."""

import ctypes
import math

import mujoco
import numpy as np
import pytest

from auvsim.errors import InputError
from auvsim.physics.coefficients import CoefficientSet
from auvsim.physics.currents import CurrentChange, CurrentField, CurrentSpec, GaussMarkov
from auvsim.physics.frames import S3, mujoco_quat_from_euler
from auvsim.physics.plugin import DISPATCHER, HydrodynamicLayer
from auvsim.sim.simulation import Simulation
from tests.helpers import vehicle_variant

STEPS = 150


def passive_callback():
    return mujoco.get_mjcb_passive() if hasattr(mujoco, "get_mjcb_passive") else None


@pytest.fixture(scope="module")
def heavier(tmp_path_factory, remus):
    """A second vehicle: other mass, buoyancy and rudder coefficients."""
    coefficients = dict(remus.coefficients.values)
    coefficients.update({"Y_uudr": 12.0, "N_uudr": -8.0, "N_r|r|": -40.0})
    return vehicle_variant(
        tmp_path_factory.mktemp("heavier"),
        vehicle_changes={"mass": {"mass_kg": 33.0, "buoyancy_N": 330.0}},
        coefficients=coefficients,
    )


def prepare(vehicle, current, integrator, rudder_rad, heading_rad):
    sim = Simulation(vehicle, current, dt_s=0.01, integrator=integrator)
    return sim, rudder_rad, heading_rad


def start(sim, rudder_rad, heading_rad):
    sim.reset(heading_rad, 1.5, 10.0)
    sim.data.ctrl[sim._act["rudder_servo"]] = rudder_rad
    sim.data.ctrl[sim._act["thrust"]] = 3.86


def state(sim) -> np.ndarray:
    return np.concatenate([sim.data.qpos, sim.data.qvel, sim.data.qacc])


def run_alone(setup) -> np.ndarray:
    sim, rudder, heading = prepare(*setup)
    with sim.layer:
        start(sim, rudder, heading)
        for _ in range(STEPS):
            mujoco.mj_step(sim.model, sim.data)
        return state(sim)


def test_two_simulations_stepped_alternately_match_each_run_alone(remus, heavier):
    setup_a = (remus, CurrentSpec(0.5, 45.0), "rk4", math.radians(15.0), 0.0)
    setup_b = (heavier, CurrentSpec(0.3, 200.0), "implicitfast", math.radians(-10.0), 1.0)
    alone_a, alone_b = run_alone(setup_a), run_alone(setup_b)
    a, b = prepare(*setup_a), prepare(*setup_b)
    with a[0].layer, b[0].layer:
        assert DISPATCHER.active == 2
        start(*a)
        start(*b)
        for _ in range(STEPS):
            mujoco.mj_step(a[0].model, a[0].data)
            mujoco.mj_step(b[0].model, b[0].data)
        together_a, together_b = state(a[0]), state(b[0])
    assert DISPATCHER.active == 0
    np.testing.assert_array_equal(together_a, alone_a)
    np.testing.assert_array_equal(together_b, alone_b)
    assert not np.allclose(alone_a[:7], alone_b[:7], atol=0.1)  # really two different runs


def test_removing_one_layer_keeps_the_other(remus):
    a, b = Simulation(remus), Simulation(remus)
    with a.layer:
        with b.layer:
            assert DISPATCHER.active == 2
        assert DISPATCHER.active == 1
        assert passive_callback() is not None
        a.reset()
        mujoco.mj_step(a.model, a.data)
        assert np.any(a.layer.wrench != 0.0)
    assert DISPATCHER.active == 0


def plain_copy(sim) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """A fresh compile of the same vehicle with the simulation's options, never layered."""
    m = sim.vehicle.compile()
    m.opt.timestep = sim.model.opt.timestep
    m.opt.integrator = sim.model.opt.integrator
    m.opt.disableflags = sim.model.opt.disableflags
    return m, mujoco.MjData(m)


def set_motion(m, d, rudder_rad=0.2):
    mujoco.mj_resetData(m, d)
    d.qpos[2] = -10.0
    d.qpos[3:7] = mujoco_quat_from_euler(0.1, -0.05, 0.7)
    d.qvel[:6] = [1.2, -0.3, 0.1, 0.05, -0.1, 0.2]
    d.ctrl[m.actuator("rudder_servo").id] = rudder_rad
    d.ctrl[m.actuator("thrust").id] = 3.0
    mujoco.mj_forward(m, d)


@pytest.mark.parametrize("integrator", ["rk4", "implicitfast"])
def test_after_removal_the_model_steps_like_a_plain_one(remus, integrator):
    assert passive_callback() is None
    sim = Simulation(remus, CurrentSpec(0.5, 45.0), integrator=integrator)
    m0, d0 = plain_copy(sim)
    set_motion(m0, d0)
    for _ in range(10):
        mujoco.mj_step(m0, d0)

    def ten_steps(data):
        set_motion(sim.model, data)
        for _ in range(10):
            mujoco.mj_step(sim.model, data)
        return data.qacc.copy(), data.qvel.copy(), data.qpos.copy()

    with sim.layer:
        assert passive_callback() is not None
        layered = ten_steps(sim.data)
    assert passive_callback() is None
    assert DISPATCHER.active == 0
    # the layer made a difference while installed ...
    assert not np.allclose(layered[0], d0.qacc, rtol=1e-3)
    # ... and none afterwards, on the same MjData and on a fresh one
    for data in (sim.data, mujoco.MjData(sim.model)):
        qacc, qvel, qpos = ten_steps(data)
        np.testing.assert_array_equal(qacc, d0.qacc)
        np.testing.assert_array_equal(qvel, d0.qvel)
        np.testing.assert_array_equal(qpos, d0.qpos)


def test_an_error_inside_the_context_still_removes_the_layer(remus):
    sim = Simulation(remus)
    with pytest.raises(ZeroDivisionError), sim.layer:
        assert passive_callback() is not None
        1 / 0  # noqa: B018
    assert passive_callback() is None and DISPATCHER.active == 0


# A term on every axis; with no added mass and no current the layer's generalized force is
# exactly J^T (body wrench) plus the buoyancy.
TERMS = {
    "X_u|u|": -1.62,
    "Y_uv": -28.6,
    "Z_uw": -28.6,
    "K_p|p|": -0.13,
    "M_uq": -2.0,
    "N_ur": -2.0,
    "N_uudr": -6.15,
}


def by_hand(nu_r, rudder):
    u, v, w, p, q, r = nu_r
    return np.array(
        [
            -1.62 * u * abs(u),
            -28.6 * u * v,
            -28.6 * u * w,
            -0.13 * p * abs(p),
            -2.0 * u * q,
            -2.0 * u * r - 6.15 * u * u * rudder,
        ]
    )


@pytest.mark.parametrize("current", [None, CurrentSpec(0.6, 300.0)])
def test_generalized_force_matches_mj_apply_ft(remus, current):
    m = remus.compile()
    d = mujoco.MjData(m)
    coefficients = CoefficientSet("t", 1030.0, 1.33, "t", dict(TERMS), {}, "test terms")
    buoyancy = 306.0
    field = None if current is None else CurrentField(current)
    layer = HydrodynamicLayer(m, d, coefficients, buoyancy, field)
    set_motion(m, d)
    rudder = 0.17
    d.qpos[m.jnt_qposadr[m.joint("rudder").id]] = rudder
    mujoco.mj_forward(m, d)
    without = d.qfrc_passive.copy()
    hull = m.body("hull").id
    rot = d.xmat[hull].reshape(3, 3).copy()
    # relative velocity by hand, in marine frames
    r_ned = S3 @ rot @ S3
    water = np.zeros(3) if field is None else field.velocity_ned
    nu_r = np.concatenate([r_ned.T @ (S3 @ d.qvel[0:3] - water), S3 @ d.qvel[3:6]])
    wrench_frd = by_hand(nu_r, rudder)
    with layer:
        mujoco.mj_forward(m, d)
        with_layer = d.qfrc_passive.copy()
    np.testing.assert_allclose(layer.nu_r, nu_r, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(layer.wrench, wrench_frd, rtol=1e-12, atol=1e-12)
    expected = np.zeros(m.nv)
    mujoco.mj_applyFT(
        m,
        d,
        rot @ (S3 @ wrench_frd[:3]) + [0.0, 0.0, buoyancy],
        rot @ (S3 @ wrench_frd[3:]),
        d.xpos[hull],
        hull,
        expected,
    )
    np.testing.assert_allclose(with_layer - without, expected, rtol=1e-12, atol=1e-10)
    assert np.all(np.abs(wrench_frd) > 1e-4)


@pytest.fixture(scope="module")
def turns(remus):
    return {
        name: Simulation(remus, CurrentSpec(0.5, 45.0), integrator=name).run(
            5.0, math.radians(15.0)
        )
        for name in ("rk4", "implicitfast", "implicit", "euler")
    }


@pytest.mark.parametrize("integrator", ["implicitfast", "implicit", "euler"])
def test_every_integrator_agrees_on_a_short_turn(turns, integrator):
    """The first-order integrators against RK4 after 5 s of a 15 deg turn (about 75 deg of
    heading) at dt = 0.01 s: agreement within 0.5 deg of heading and 0.1 m of position (their
    O(dt) error; Simulation's docs quote 1 deg after a minute of zig-zag)."""
    ref, other = turns["rk4"], turns[integrator]
    assert abs(ref["heading_unwrapped_deg"][-1] - ref["heading_unwrapped_deg"][0]) > 45.0
    heading_gap = abs(other["heading_unwrapped_deg"][-1] - ref["heading_unwrapped_deg"][-1])
    assert heading_gap < 0.5, heading_gap
    position_gap = math.dist(
        [other[c][-1] for c in ("x_m", "y_m", "z_m")], [ref[c][-1] for c in ("x_m", "y_m", "z_m")]
    )
    assert position_gap < 0.1, position_gap
    assert heading_gap > 0.0  # they are different integrators


def test_registering_the_same_mjdata_twice_raises(remus):
    sim = Simulation(remus)
    second = HydrodynamicLayer(sim.model, sim.data, remus.coefficients, 306.0)
    with sim.layer:
        with pytest.raises(RuntimeError, match="already"):
            second.install()
        with pytest.raises(RuntimeError, match="already"):
            sim.layer.install()
        assert DISPATCHER.active == 1
        assert passive_callback() is not None
    assert DISPATCHER.active == 0 and passive_callback() is None


def test_mujoco_fluid_model_must_be_off(remus):
    m = remus.compile()
    m.opt.density = 1000.0
    with pytest.raises(InputError, match="fluid"):
        HydrodynamicLayer(m, mujoco.MjData(m), remus.coefficients, 306.0)


def is_native(callback) -> bool:
    return isinstance(callback, ctypes._CFuncPtr)


def steps_with(vehicle, current, integrator, allow_native):
    sim = Simulation(vehicle, current, integrator=integrator)
    sim.layer.allow_native = allow_native
    with sim.layer:
        assert is_native(passive_callback()) == allow_native
        start(sim, math.radians(12.0), 0.3)
        for _ in range(STEPS):
            mujoco.mj_step(sim.model, sim.data)
        return state(sim), sim.layer.wrench.copy(), sim.layer.nu_r.copy()


@pytest.mark.parametrize("integrator", ["rk4", "implicitfast"])
@pytest.mark.parametrize("current", [None, CurrentSpec(0.5, 45.0)])
def test_compiled_and_python_callbacks_agree_to_the_bit(remus, integrator, current):
    native = steps_with(remus, current, integrator, allow_native=True)
    python = steps_with(remus, current, integrator, allow_native=False)
    for a, b in zip(native, python, strict=True):
        np.testing.assert_array_equal(a, b)
    assert np.all(native[1] != 0.0)


def test_another_models_mjdata_gets_no_water_while_a_compiled_layer_is_installed(remus):
    """An MjData of a model with no layer anywhere steps as with no callback at all; one of
    the layered model itself is refused (tests/test_no_layer_guard.py)."""
    sim = Simulation(remus, CurrentSpec(0.5, 45.0))
    runs = []
    for installed in (True, False):
        m, d = plain_copy(sim)
        if installed:
            sim.layer.install()
            assert sim.layer.native and is_native(passive_callback())
        try:
            set_motion(m, d)
            for _ in range(10):
                mujoco.mj_step(m, d)
        finally:
            sim.layer.remove()
        runs.append(d)
    np.testing.assert_array_equal(runs[0].qacc, runs[1].qacc)
    np.testing.assert_array_equal(runs[0].qpos, runs[1].qpos)


def test_inputs_evaluated_in_python_select_the_python_callback(remus):
    """A Gauss-Markov current or a disturbance is evaluated in Python every step, so its
    layer, and every layer installed beside it, goes through the Python callback; a
    scheduled current (evaluated in the kernel from mjData.time) stays compiled."""
    gm = CurrentSpec(0.5, 45.0, gauss_markov=GaussMarkov(0.1, 5.0, 60.0, seed=3))
    varying = Simulation(remus, gm)
    disturbed = Simulation(remus, disturbance=lambda t, out: None)
    constant = Simulation(remus, CurrentSpec(0.5, 45.0))
    scheduled = Simulation(remus, CurrentSpec(0.5, 45.0).windowed(10.0, 20.0))
    with scheduled.layer:
        assert scheduled.layer.native and is_native(passive_callback())
    with constant.layer:
        assert is_native(passive_callback())
        for other in (varying, disturbed):
            with other.layer:
                assert not other.layer.native
                assert passive_callback() is not None and not is_native(passive_callback())
            assert is_native(passive_callback())  # back to compiled once it is removed
    assert passive_callback() is None


def test_a_refused_second_install_leaves_the_running_layer_intact(remus):
    """install() on an installed layer must refuse before it rebinds anything: the compiled
    callback holds the addresses of the arrays bound at the first install."""
    reference = steps_with(remus, CurrentSpec(0.5, 45.0), "rk4", allow_native=True)
    sim = Simulation(remus, CurrentSpec(0.5, 45.0))
    with sim.layer:
        with pytest.raises(RuntimeError, match="already installed"):
            sim.layer.install()
        start(sim, math.radians(12.0), 0.3)
        for _ in range(STEPS):
            mujoco.mj_step(sim.model, sim.data)
        np.testing.assert_array_equal(state(sim), reference[0])


def test_inputs_cannot_change_under_an_installed_layer(remus):
    sim = Simulation(remus, CurrentSpec(0.5, 45.0))
    with sim.layer:
        with pytest.raises(RuntimeError, match="disturbance"):
            sim.layer.disturbance = lambda t, out: None
        with pytest.raises(RuntimeError, match="current"):
            sim.layer.current = None
    sim.layer.disturbance = lambda t, out: None  # fine once removed
    with sim.layer:
        assert not sim.layer.native


def test_layers_beyond_the_table_take_the_python_callback(remus):
    from auvsim.physics.layer_kernel import MAX_LAYERS

    sims = [Simulation(remus, CurrentSpec(0.5, 45.0)) for _ in range(MAX_LAYERS + 1)]
    for sim in sims:
        sim.layer.install()
    try:
        assert [sim.layer.native for sim in sims] == [True] * MAX_LAYERS + [False]
        assert not is_native(passive_callback())  # one layer needs Python, so all go through it
        for sim in (sims[0], sims[-1]):
            sim.reset()
            mujoco.mj_step(sim.model, sim.data)
            assert np.all(sim.layer.wrench != 0.0)
    finally:
        for sim in sims:
            sim.layer.remove()
    assert passive_callback() is None


def test_without_mujocos_library_every_layer_takes_the_python_callback(remus, monkeypatch):
    from auvsim.physics import native_callback

    monkeypatch.setattr(native_callback, "_compiled", [None])  # as if libmujoco were not found
    sim = Simulation(remus, CurrentSpec(0.5, 45.0))
    with sim.layer:
        assert not sim.layer.native
        assert passive_callback() is not None and not is_native(passive_callback())


@pytest.mark.parametrize("integrator", ["implicitfast", "rk4"])
def test_sampled_relative_velocity_is_the_states_own(remus, integrator):
    """Sample.nu_r is computed from the state and the current at the sample time, not taken
    from the layer's last evaluation (one step old under the first-order integrators)."""
    ramped = CurrentSpec(0.2, 45.0, changes=(CurrentChange(0.5, 0.8, 135.0),), ramp_s=2.0)
    sim = Simulation(remus, ramped, integrator=integrator)
    with sim.layer:
        start(sim, math.radians(15.0), 0.0)
        for _ in range(150):
            mujoco.mj_step(sim.model, sim.data)
        sampled = sim.sample().nu_r
        mujoco.mj_forward(sim.model, sim.data)  # the layer evaluated at this very state
        np.testing.assert_allclose(sampled, sim.layer.nu_r, rtol=0, atol=1e-12)


def test_a_disturbance_failing_at_once_leaves_no_layer_installed(remus):
    from auvsim.physics.plugin import DISPATCHER
    from auvsim.sim.simulation import Simulation

    def broken(t, wrench):
        raise ZeroDivisionError("user code")

    active = DISPATCHER.active
    with pytest.raises(ZeroDivisionError):
        Simulation(remus, disturbance=broken).run(1.0)
    assert DISPATCHER.active == active
    Simulation(remus).run(0.2)  # the process is not poisoned


def test_a_layer_needing_python_beside_another_threads_layer_is_refused(remus):
    """MuJoCo's passive callback is the process's: with a layer installed on another thread,
    one that needs the Python callback (a Gauss-Markov current, a Python disturbance) is
    refused with a clear error, and nothing of it stays installed; the same install on the
    same thread, and a compiled layer beside another thread's, are served as before."""
    import threading

    gm = CurrentSpec(0.5, 45.0, gauss_markov=GaussMarkov(0.1, 5.0, 60.0, seed=3))
    varying = Simulation(remus, gm)
    outcome: dict[str, object] = {}

    def on_a_thread(sim: Simulation, name: str) -> None:
        try:
            with sim.layer:
                outcome[name] = sim.layer.native
        except RuntimeError as exc:
            outcome[name] = exc

    constant = Simulation(remus, CurrentSpec(0.5, 45.0))
    with constant.layer:
        assert constant.layer.native
        worker = threading.Thread(target=on_a_thread, args=(varying, "varying"))
        worker.start()
        worker.join()
        compiled = threading.Thread(target=on_a_thread,
                                    args=(Simulation(remus, CurrentSpec(0.3, 10.0)), "compiled"))
        compiled.start()
        compiled.join()
        assert DISPATCHER.active == 1 and is_native(passive_callback())
        with varying.layer:  # the same thread: served through the Python callback
            assert not varying.layer.native and not is_native(passive_callback())
    assert isinstance(outcome["varying"], RuntimeError), outcome
    assert "other thread" in str(outcome["varying"]) and "Python passive callback" in str(
        outcome["varying"])  # fmt: skip
    assert outcome["compiled"] is True  # compiled layers of two threads: as before
    assert passive_callback() is None and DISPATCHER.active == 0


def test_the_layers_of_a_thread_that_has_ended_do_not_refuse_a_python_callback(remus):
    """A thread that installed a compiled layer and ended (an environment left open on a
    finished worker thread) steps nothing more: a Python-callback layer installed after it is
    served (an attacker's find: it was refused, counting the dead thread's layers)."""
    import threading

    left_open = Simulation(remus, CurrentSpec(0.5, 45.0))
    worker = threading.Thread(target=left_open.layer.install)
    worker.start()
    worker.join()
    assert not worker.is_alive() and DISPATCHER.active == 1
    gm = CurrentSpec(0.5, 45.0, gauss_markov=GaussMarkov(0.1, 5.0, 60.0, seed=3))
    varying = Simulation(remus, gm)
    try:
        with varying.layer:
            assert not varying.layer.native and not is_native(passive_callback())
            assert DISPATCHER.active == 2
    finally:
        left_open.layer.remove()
    assert passive_callback() is None and DISPATCHER.active == 0

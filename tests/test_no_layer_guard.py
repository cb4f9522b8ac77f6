"""The guard of issue #13: while a layer is installed, MuJoCo stepping an MjData of the same
model that has no layer (a fresh MjData, e.g. through mujoco.rollout, or one whose layer was
removed) is an error, not a silently sinking hull; with the compiled callback (mju_error,
raised by MuJoCo's bindings as mujoco.FatalError) and with the Python one."""

import subprocess
import sys
import textwrap

import mujoco
import mujoco.rollout
import numpy as np
import pytest

from auvsim.physics.currents import CurrentSpec
from auvsim.physics.layer_kernel import NO_LAYER_MESSAGE
from auvsim.physics.plugin import HydrodynamicLayer
from auvsim.sim.simulation import Simulation

NEEDLE = "has no hydrodynamic layer"
assert NEEDLE in NO_LAYER_MESSAGE


def full_state(sim) -> np.ndarray:
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.empty(mujoco.mj_stateSize(sim.model, spec))
    mujoco.mj_getState(sim.model, sim.data, state, spec)
    return state


@pytest.fixture(params=["compiled", "python"])
def installed(request, remus):
    """A layered Simulation, the layer served by the named callback, stepped a little."""
    sim = Simulation(remus, CurrentSpec(0.5, 45.0))
    sim.layer.allow_native = request.param == "compiled"
    with sim.layer:
        assert sim.layer.native == (request.param == "compiled")
        sim.reset(0.3, 1.5, 10.0)
        mujoco.mj_step(sim.model, sim.data, 5)
        yield sim


def test_a_plain_mj_step_of_a_fresh_mjdata_is_refused(installed):
    sim = installed
    fresh = mujoco.MjData(sim.model)
    fresh.qpos[:], fresh.qvel[:] = sim.data.qpos, sim.data.qvel
    with pytest.raises(Exception, match=NEEDLE):
        mujoco.mj_step(sim.model, fresh)
    # the layered MjData still steps, with its water
    before = sim.data.time
    mujoco.mj_step(sim.model, sim.data, 3)
    assert sim.data.time == pytest.approx(before + 3 * sim.model.opt.timestep)
    assert np.any(sim.layer.wrench != 0.0)


def test_a_rollout_of_a_fresh_mjdata_is_refused(installed):
    sim = installed
    with pytest.raises(Exception, match=NEEDLE):
        mujoco.rollout.rollout(sim.model, mujoco.MjData(sim.model), full_state(sim)[None],
                               nstep=5)  # fmt: skip


def test_a_removed_layers_mjdata_is_refused_while_another_is_installed(remus):
    """Two MjData of one model, each with its layer; the second's removed, it is refused,
    while the first still steps."""
    sim = Simulation(remus, CurrentSpec(0.5, 45.0))
    other = mujoco.MjData(sim.model)
    second = HydrodynamicLayer(sim.model, other, remus.coefficients, remus.spec.buoyancy_n,
                               sim.water)  # fmt: skip
    with sim.layer:
        with second:
            assert second.native
            mujoco.mj_step(sim.model, other, 2)
        with pytest.raises(mujoco.FatalError, match=NEEDLE):
            mujoco.mj_step(sim.model, other)
        mujoco.mj_step(sim.model, sim.data, 2)


def test_without_any_layer_mujoco_steps_bare(remus):
    """No layer installed: MuJoCo's callback is unset and nothing is refused."""
    sim = Simulation(remus)
    fresh = mujoco.MjData(sim.model)
    mujoco.mj_step(sim.model, fresh, 5)
    assert fresh.time > 0.0


def test_a_threaded_rollout_of_a_fresh_mjdata_ends_the_process_with_the_message():
    """mujoco.rollout's worker threads (one per MjData) have no Python error handler: MuJoCo's
    default one prints the message and ends the process, loud rather than silent."""
    script = textwrap.dedent("""
        import mujoco, mujoco.rollout, numpy as np
        from auvsim.physics.currents import CurrentSpec
        from auvsim.sim.simulation import Simulation
        from auvsim.vehicles.vehicle import load_vehicle
        sim = Simulation(load_vehicle("remus100"), CurrentSpec(0.5, 45.0))
        with sim.layer:
            spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
            s = np.empty(mujoco.mj_stateSize(sim.model, spec))
            mujoco.mj_getState(sim.model, sim.data, s, spec)
            data = [mujoco.MjData(sim.model) for _ in range(2)]
            mujoco.rollout.rollout(sim.model, data, np.stack([s, s]), nstep=5)
        print("stepped bare hulls")
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=300)  # fmt: skip
    assert done.returncode != 0
    assert "stepped bare hulls" not in done.stdout
    assert NEEDLE in done.stdout + done.stderr


def test_the_callback_reads_mujocos_clock_where_mujoco_keeps_it():
    """The offset found for mjData.time is where MuJoCo's own stepping advances the clock, for
    MjData of two different models (one search a process serves them all)."""
    import ctypes

    from auvsim.physics.native_callback import time_offset

    free = '<mujoco><worldbody><body><freejoint/><geom size="1"/></body></worldbody></mujoco>'
    hinged = ('<mujoco><option timestep="0.003"/><worldbody><body><joint/><geom type="capsule" '
              'size=".1" fromto="0 0 0 1 0 0"/></body></worldbody></mujoco>')  # fmt: skip
    for xml in (free, hinged):
        model = mujoco.MjModel.from_xml_string(xml)
        data = mujoco.MjData(model)
        offset = time_offset(data)
        for _ in range(7):
            mujoco.mj_step(model, data)
        clock = ctypes.c_double.from_address(data._address + offset).value
        assert clock == data.time == pytest.approx(7 * model.opt.timestep, rel=1e-12)

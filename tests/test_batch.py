"""The batch path: the vector env's episodes are the single env's to the bit (batched compiled
physics and the serial Python path alike, autoreset included), guarded rollout is a Python
mj_step loop to the bit, and an MjData without a layer is refused, never simulated."""

import mujoco
import numpy as np
import pytest

from auvsim.envs.batch import BatchStepper, NoLayerError, rollout
from auvsim.envs.gym_env import AuvEnv
from auvsim.envs.kernels import READ_SIZE, VehicleTable, control_periods
from auvsim.envs.task import DOMAIN, NOMINAL, Randomisation, Task
from auvsim.envs.vector import AuvVectorEnv
from auvsim.errors import InputError
from auvsim.sim.state_kernel import STATE_SIZE
from tests.helpers import python_water

WATER = Randomisation(current_speed_mps=(0.0, 0.3), initial_heading_deg=30.0, plant=0.2)


def compare_with_singles(vector: AuvVectorEnv, scenario, randomisation, steps: int) -> None:
    n = vector.num_envs
    singles = [AuvEnv(scenario, randomisation=randomisation, duration_s=2.0) for _ in range(n)]
    obs, info = vector.reset(seed=10)
    assert np.array_equal(obs, np.stack([e.reset(seed=10 + i)[0] for i, e in enumerate(singles)]))
    actions = np.random.default_rng(0).uniform(-1.2, 1.2, (steps, n, 1))
    ended = np.zeros(n, dtype=bool)
    for a in actions:
        obs, rewards, terminated, truncated, info = vector.step(a)
        for i, env in enumerate(singles):
            if ended[i]:  # NEXT_STEP autoreset: this step only resets
                expected, reward, done = env.reset()[0], 0.0, False
            else:
                expected, reward, term, trunc, _ = env.step(a[i])
                done = term or trunc
            assert np.array_equal(obs[i], expected) and rewards[i] == reward
            assert terminated[i] or truncated[i] if done else not (terminated[i] or truncated[i])
            ended[i] = done
        assert info["heading_rad"].shape == (n,) and info["_heading_rad"].all()
    assert ended.any() or vector.tasks[0].k > 0


@pytest.mark.parametrize(("num_envs", "nthread"), [(5, 0), (5, 2), (1, 2)])
def test_batched_vector_env_is_the_single_env_to_the_bit(num_envs, nthread):
    """Steady currents and plant errors: every layer compiled, the physics batched (one
    vehicle: on the calling thread). 2 s episodes of 20 steps, 45 steps: two autoresets."""
    vector = AuvVectorEnv(
        num_envs, "tracking", randomisation=WATER, duration_s=2.0, nthread=nthread
    )
    compare_with_singles(vector, "tracking", WATER, 45)
    assert all(t.persistent for t in vector.tasks)
    vector.close()


# still water: the compiled batch reads each vehicle's next sample itself (in moving water the
# sample needs the water's velocity there, a Python look-up, and is read after the batch)
STILL = Randomisation(initial_heading_deg=30.0, plant=0.2, reseed=True)


@pytest.mark.parametrize(("scenario", "randomisation"), [("tracking", STILL), ("lake_40", NOMINAL)])
def test_vector_env_in_still_water_reads_in_the_batch_and_is_identical(scenario, randomisation):
    """Plant errors, start headings and fresh noise seeds (tracking), the lake's wave moment
    and heading noise (lake_40): every sample read in the compiled batch, the same bits as
    single envs, over autoresets."""
    vector = AuvVectorEnv(4, scenario, randomisation=randomisation, duration_s=2.0, nthread=2)
    compare_with_singles(vector, scenario, randomisation, 40)
    assert all(t.persistent and t.sim.water_spec.is_still for t in vector.tasks)
    vector.close()


def test_the_batch_kernel_is_the_simulators_own_period_to_the_bit():
    """control_periods on three vehicles against each one's twin stepped by Simulation's own
    API (hold, advance, sample): the same MuJoCo state, controls, hold integrators and sample,
    to the bit, over several periods with the servos slewing."""
    randomisation = Randomisation(initial_heading_deg=30.0, plant=0.2)
    batch, twins = [], []
    for seed in range(3):
        for tasks in (batch, twins):
            tasks.append(Task("tracking", randomisation=randomisation))
            tasks[-1].reset(np.random.default_rng(seed))
    table = VehicleTable(3)
    for i, task in enumerate(batch):
        table.load(i, task)
    order = np.arange(3)
    actions = np.random.default_rng(0).uniform(-1.5, 1.5, (6, 3))
    try:
        for a in actions:
            for i, task in enumerate(batch):
                table.prepare(i, task, a[i])
            states, samples = np.empty((3, STATE_SIZE)), np.empty((3, READ_SIZE))
            control_periods(*table.arguments(order, 0, 3, batch[0].substeps, states, samples))
            for i, twin in enumerate(twins):
                sim = twin.sim
                command, stern = twin.begin_step(a[i])  # Simulation.hold inside
                sim.advance(command, stern, twin.substeps)
                s = sim.sample()
                b = batch[i].sim
                for name in ("qpos", "qvel", "ctrl", "qacc"):
                    assert np.array_equal(getattr(b.data, name), getattr(sim.data, name)), name
                assert b.data.time == sim.data.time
                assert np.array_equal(states[i], s.state)
                read = [s.roll_rad, s.pitch_rad, s.heading_rad, s.rudder_rad, s.stern_plane_rad]
                assert samples[i].tolist() == [*read, 1.0]
                holds = twin._holds
                assert table.integrators[i].tolist() == [holds.speed_int, holds.depth_int]
                assert table.finish(i, batch[i], states, samples) == twin.end_step()
        assert not np.array_equal(actions[0], actions[1])
        assert twins[0]._holds.speed_int != 0.0  # the speed hold integrated
    finally:
        for task in batch + twins:
            task.close()


def test_vector_env_with_waves_is_batched_and_identical():
    """The synthetic wave yaw moment is evaluated in the compiled kernel: those vehicles are
    batched too, the same bits as single envs."""
    vector = AuvVectorEnv(3, "path_tracking", randomisation=DOMAIN, duration_s=2.0)
    compare_with_singles(vector, "path_tracking", DOMAIN, 12)
    assert all(t.persistent for t in vector.tasks)
    vector.close()


def test_vector_env_with_python_water_steps_serially_and_identically():
    """A layer that needs the Python callback: those vehicles step one by one, the same bits."""
    scenario = python_water("path_tracking")
    waves_only = Randomisation(wave_fraction=(0.0, 0.15), initial_heading_deg=30.0, plant=0.2)
    vector = AuvVectorEnv(3, scenario, randomisation=waves_only, duration_s=2.0)
    compare_with_singles(vector, scenario, waves_only, 12)
    assert not any(t.persistent for t in vector.tasks)
    vector.close()


def layered_tasks(n: int) -> list[Task]:
    tasks = [Task("tracking") for _ in range(n)]
    for t in tasks:
        t.reset(np.random.default_rng(0))  # still water: the layer stays installed
    return tasks


def test_guarded_rollout_is_a_python_mj_step_loop_to_the_bit():
    tasks = layered_tasks(2)
    try:
        m, d = tasks[0].sim.model, tasks[0].sim.data
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        start = np.empty(mujoco.mj_stateSize(m, spec))
        mujoco.mj_getState(m, d, start, spec)
        d.ctrl[m.actuator("rudder_servo").id] = 0.1
        control = np.tile(d.ctrl, (3, 50, 1))
        states, _ = rollout(m, [t.sim.data for t in tasks], np.tile(start, (3, 1)), control)
        mujoco.mj_setState(m, d, start, spec)
        for _ in range(50):
            mujoco.mj_step(m, d)
        final = np.empty_like(start)
        mujoco.mj_getState(m, d, final, spec)
        assert all(np.array_equal(states[i, -1], final) for i in range(3))
        assert not np.array_equal(final, start)
    finally:
        for t in tasks:
            t.close()


def test_rollout_without_a_layer_is_refused():
    """What the guard prevents: unguarded, a bare MjData sinks (it weighs more than the water
    it displaces, which only the layer knows)."""
    task = layered_tasks(1)[0]
    m = task.sim.model
    task.sim.layer.remove()
    bare = mujoco.MjData(m)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    start = np.empty(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, task.sim.data, start, spec)
    states, _ = mujoco.rollout.rollout(m, bare, start[None], nstep=200)
    z0, z1 = start[1 + 2], states[0, -1, 1 + 2]  # time, then qpos (z up)
    assert z1 < z0 - 0.1
    with pytest.raises(NoLayerError, match=r"MjData \[0\] have no"):
        rollout(m, [bare], start[None], nstep=10)


def test_batch_stepper_refuses_unserved_data_and_a_python_callback():
    tasks = layered_tasks(2)
    sims = [t.sim for t in tasks]
    models, data = [s.model for s in sims], [s.data for s in sims]
    columns = (0, 1)
    stepper = BatchStepper(columns, nthread=0)
    schedules = np.zeros((2, 10, 2))
    try:
        stepper.step(models, data, schedules)  # served: steps
        assert data[0].time == pytest.approx(0.1)
        sims[1].layer.remove()
        with pytest.raises(NoLayerError, match=r"MjData \[1\]"):
            stepper.step(models, data, schedules)
        sims[1].layer.install()
        python = Task(python_water("tracking"))
        python.reset(np.random.default_rng(0))
        with python.sim.layer:  # a layer needing Python: the callback is no longer compiled
            with pytest.raises(NoLayerError, match="not the compiled one"):
                stepper.step(models, data, schedules)
        assert data[0].time == pytest.approx(0.1)  # refused steps did not run
    finally:
        for s in sims:
            if s.layer.installed:
                s.layer.remove()
        stepper.close()


def test_a_bad_action_in_a_batch_is_refused_before_any_physics_runs():
    vector = AuvVectorEnv(3, "tracking", duration_s=2.0, nthread=2)
    vector.reset(seed=0)
    times = [t.sim.data.time for t in vector.tasks]
    with pytest.raises(InputError, match=r"rudder action at t = 0\.00 s is nan"):
        vector.step(np.array([[0.1], [0.2], [np.nan]]))
    # a wrong shape names the one expected (a (3, 2) was read as its first column before)
    for bad in (np.zeros((3, 2)), np.zeros((2, 1)), np.zeros(4), [["a"], ["b"], ["c"]]):
        with pytest.raises(InputError, match=r"actions must be an array of shape \(3, 1\)"):
            vector.step(bad)
    assert [t.sim.data.time for t in vector.tasks] == times
    vector.step(np.zeros(3))  # (N,) is taken as (N, 1)
    assert all(t.sim.data.time > t0 for t, t0 in zip(vector.tasks, times, strict=True))
    vector.close()

"""One control period of many vehicles in one compiled call, holding no GIL.

Per vehicle, the vector env's step was the simulator's own Python around the batched physics:
the speed and depth holds, the servo schedule, the physics, then the next sample's read, each
its own small call with its own arguments. `control_periods` does all of them for a chunk of
vehicles in one numba call that a pool thread runs while the calling thread goes on: the holds
(state_kernel.hold_step), the thrust and the clipped rudder command, the period's physics with
the servos slewing (stepping.advance_compiled, the very mj_step calls of Simulation.advance,
ending the period early at the physics step of a surface or bottom stop, as there) and
the next sample (state_kernel.read_sample, as Simulation.sample reads it in still water). Each
part is the kernel the single env calls, so the same bits. What needs Python stays outside:
the desired heading (a reference profile or LOS guidance), the heading noise's generator, the
reward, and the read of a vehicle in moving water (the water's velocity at the vehicle is a
Python WaterField look-up). The observation is compiled too, for one vehicle or all at once
(auvsim.envs.observation).
"""

import numba
import numpy as np

from auvsim.envs.batch import NoLayerError
from auvsim.envs.task import Task
from auvsim.physics.layer_kernel import float_array_at
from auvsim.sim.state_kernel import hold_step, py_clip, read_sample
from auvsim.sim.stepping import advance_compiled, bind_mj_step

# addresses[i]: vehicle i's MjModel, MjData and that MjData's qpos, qvel and ctrl arrays, then
# its Simulation's stops' table (state_kernel.STOP_*) and that table's length
MODEL, DATA, QPOS, QVEL, CTRL, STOPS, NSTOPS = range(7)
# columns: the rudder servo's, the stern-plane servo's and the thrust's actuator
RUDDER, STERN, THRUST = range(3)
# samples[i]: roll, pitch, heading, rudder hinge, stern-plane hinge (rad) and 1.0 if surely
# healthy (read_sample's flag; 0.0: Task.end_step asks Simulation.check, e.g. near the surface)
READ_SIZE = 6
# hold_inputs[i]: what the holds read of the present sample (Simulation.hold's arguments)
U_REL, DEPTH, PITCH, PITCH_RATE = range(4)


@numba.njit(nogil=True, cache=True, fastmath=False)  # carray: reference counted
def control_periods(order, lo, hi, addresses, sizes, columns, joints, steps, holds,
                    integrators, hold_inputs, commands, limits, hulls, read, substeps, states,
                    samples):  # pragma: no cover (compiled)  # fmt: skip
    """Vehicles order[lo:hi], one control period each: the speed and depth holds on
    hold_inputs[i] with the constants holds[i] (integrators[i] advanced in place), the thrust
    set, the rudder command commands[i] saturated at +-limits[i], substeps physics steps with
    the servos slewing by steps[i] a step (ended early at a surface or bottom stop, whose
    sample read_sample never calls healthy), then, if read[i], the new sample into states[i]
    (state_kernel's packed state) and samples[i] (READ_SIZE). sizes = (nq, nv, nu); joints =
    the rudder's and stern plane's qpos addresses. Call it through a VehicleTable (which binds
    mj_step first) on MjData whose layers the compiled callback serves (require_layers)."""
    still = np.zeros(3)  # the water's velocity and rotation where it is still
    nq, nv, nu = sizes[0], sizes[1], sizes[2]
    for j in range(lo, hi):
        i = order[j]
        h = hold_inputs[i]
        thrust, stern_cmd, integrators[i, 0], integrators[i, 1] = hold_step(
            holds[i], integrators[i, 0], integrators[i, 1], False, 0.0, h[U_REL], h[DEPTH],
            h[PITCH], h[PITCH_RATE],
        )  # fmt: skip
        a = addresses[i]
        ctrl = numba.carray(float_array_at(a[CTRL]), nu)
        ctrl[columns[THRUST]] = thrust
        command = py_clip(commands[i], -limits[i], limits[i])
        qpos = numba.carray(float_array_at(a[QPOS]), nq)
        advance_compiled(a[MODEL], a[DATA], ctrl, columns, command, stern_cmd, steps[i],
                         substeps, qpos,
                         numba.carray(float_array_at(a[STOPS]), a[NSTOPS]))  # fmt: skip
        if read[i]:
            roll, pitch, heading, rudder, stern, healthy = read_sample(
                qpos, numba.carray(float_array_at(a[QVEL]), nv),
                still, still, joints[0], joints[1], hulls[i], states[i],
            )  # fmt: skip
            out = samples[i]
            out[0], out[1], out[2], out[3], out[4] = roll, pitch, heading, rudder, stern
            out[5] = 1.0 if healthy else 0.0


class VehicleTable:
    """control_periods' inputs for a vector env's n vehicles: what is fixed for an episode
    (addresses, servo rates, hold constants, rudder limit, hull, whether the water is still)
    is loaded when the episode starts (`load`), what changes each period (the command, the
    holds' integrators and inputs) by `prepare`."""

    def __init__(self, n: int):
        # before control_periods is first called: compiled unbound, its mj_step jumps nowhere
        if not bind_mj_step():
            raise NoLayerError("MuJoCo's shared library (mj_step) cannot be found")
        self.addresses = np.zeros((n, NSTOPS + 1), dtype=np.int64)
        self.steps = np.zeros((n, 2))
        self.holds: np.ndarray | None = None  # (n, the holds' constants), sized at first load
        self.limits = np.zeros(n)
        self.hulls = np.zeros((n, 5))  # Simulation._hull: read_sample's hull
        self.read = np.zeros(n, dtype=bool)
        self.integrators = np.zeros((n, 2))
        self.hold_inputs = np.zeros((n, 4))
        self.commands = np.zeros(n)
        self._structure: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    def load(self, i: int, task: Task) -> None:
        """Row i from task's new episode (its Simulation is new each episode)."""
        sim = task.sim
        m, d = sim.model, sim.data
        structure = (
            np.array([m.nq, m.nv, m.nu], dtype=np.int64),
            np.array([m.actuator(n).id for n in ("rudder_servo", "stern_plane_servo", "thrust")],
                     dtype=np.int64),
            np.array([m.jnt_qposadr[m.joint(n).id] for n in ("rudder", "stern_plane")],
                     dtype=np.int64),
        )  # fmt: skip
        if self._structure is None:
            self._structure = structure
        elif not all(np.array_equal(a, b) for a, b in zip(structure, self._structure, strict=True)):
            raise ValueError("every vehicle of a batch must have the same joints and actuators")
        constants = task.hold_constants()
        if self.holds is None:
            self.holds = np.zeros((len(self.limits), len(constants)))
        self.holds[i] = constants
        # the Simulation (the task's, for the episode) keeps its stops' table alive
        self.addresses[i] = (m._address, d._address, d.qpos.ctypes.data, d.qvel.ctypes.data,
                             d.ctrl.ctypes.data, sim._stops.ctypes.data,
                             len(sim._stops))  # fmt: skip
        # Simulation's own servo steps and hull (what Simulation.advance and sample use)
        self.steps[i] = sim._servo_steps
        self.hulls[i] = sim._hull
        self.limits[i] = task.limit_rad
        # moving water: the sample needs the water's velocity there (Python), read after
        self.read[i] = sim.water_spec.is_still

    def prepare(self, i: int, task: Task, action: float) -> None:
        """Vehicle i's period inputs: its action taken (Task.take_action) and its holds'
        state."""
        self.commands[i] = task.take_action(action)
        speed_int, depth_int, *inputs = task.hold_inputs()
        self.integrators[i] = speed_int, depth_int
        self.hold_inputs[i] = inputs

    def arguments(self, order: np.ndarray, lo: int, hi: int, substeps: int,
                  states: np.ndarray, samples: np.ndarray) -> tuple:  # fmt: skip
        """control_periods' arguments for vehicles order[lo:hi]."""
        sizes, columns, joints = self._structure
        return (order, lo, hi, self.addresses, sizes, columns, joints, self.steps, self.holds,
                self.integrators, self.hold_inputs, self.commands, self.limits, self.hulls,
                self.read, substeps, states, samples)  # fmt: skip

    def finish(self, i: int, task: Task, states: np.ndarray,
               samples: np.ndarray) -> tuple[float, bool, bool]:  # fmt: skip
        """After vehicle i's period ran: its holds' integrators back to its task, then the
        task's end_step on the sample read (or read now, in moving water)."""
        task.set_integrators(*self.integrators[i].tolist())
        if not self.read[i]:
            return task.end_step()
        roll, pitch, heading, rudder, stern, healthy = samples[i].tolist()
        sample = task.sim._sample(states[i], roll, pitch, heading, rudder, stern, None)
        return task.end_step(sample, healthy == 1.0)

"""MuJoCo's mj_step called from compiled code, and the servos' slewing set points.

A control period of physics steps with the servos slewing costs, from Python, a numpy row of
set points and one mj_step call per step: more than the steps themselves at this model size.
`advance_compiled` does the same in one numba call (the same set points, the same mj_step,
so the same bits), for layers served by the compiled callback only: MuJoCo errors raised in
an mj_step called from here are not turned into Python exceptions (MuJoCo's default handler
ends the process), so a Python callback, which may raise, keeps the Python path.
`control_sample` goes one further for Simulation.run: the holds, the record's row, the control
period and the next sample's read in one call a sample. (Call it only once `bind_mj_step` has
said True: compiled before the symbol is bound, its mj_step would jump nowhere.)
"""

import math
import threading

import llvmlite.binding
import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

from auvsim.physics import native_callback
from auvsim.physics.layer_kernel import KERNEL_OPTIONS, float_array_at
from auvsim.sim.state_kernel import (
    HOLD_SIZE,
    STOP_BOTTOM_GUARD,
    STOP_GUARD,
    fill_row,
    hold_step,
    hull_stopped,
    read_sample,
)
from auvsim.sim.trajectory import BASE_COLUMNS

STEP_SYMBOL = "mj_step"
_bound: list[bool] = []
_bind_lock = threading.Lock()


def bind_mj_step() -> bool:
    """Bind the compiled code's mj_step to this process's MuJoCo library (once); False if the
    library cannot be found."""
    if _bound:  # bound already: no lock on the per-sample path
        return _bound[0]
    with _bind_lock:
        if not _bound:
            address = native_callback.mujoco_function_address(STEP_SYMBOL)
            if address is not None:
                llvmlite.binding.add_symbol(STEP_SYMBOL, address)
            _bound.append(address is not None)
        return _bound[0]


@intrinsic
def mj_step_at(typingctx, m, d):
    """mj_step(m, d) on an MjModel's and an MjData's addresses (int64)."""

    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(ir.VoidType(), [cgutils.voidptr_t, cgutils.voidptr_t])
        function = cgutils.get_or_insert_function(builder.module, fnty, STEP_SYMBOL)
        builder.call(function, [builder.inttoptr(a, cgutils.voidptr_t) for a in args])
        return context.get_dummy_value()

    return types.void(types.int64, types.int64), codegen


@numba.njit(**KERNEL_OPTIONS)
def toward(value: float, target: float, max_step: float) -> float:
    """One step of a rate limiter: target itself once within reach."""
    if abs(target - value) <= max_step:
        return target
    return value + max_step if target > value else value - max_step


@numba.njit(**KERNEL_OPTIONS)
def servo_rows(rudder, stern, command, stern_cmd, rudder_step, stern_step, out):
    """out[k] = (rudder, stern plane) set points of physics step k: each slews from its
    present set point toward its command by at most its step."""
    for k in range(out.shape[0]):
        rudder = toward(rudder, command, rudder_step)
        stern = toward(stern, stern_cmd, stern_step)
        out[k, 0], out[k, 1] = rudder, stern


@numba.njit(**KERNEL_OPTIONS)
def advance_compiled(model, data, ctrl, columns, command, stern_cmd, steps, substeps, qpos,
                     stops):  # fmt: skip
    """substeps physics steps of MjModel/MjData addresses (model, data), the servo columns of
    ctrl slewing toward (command, stern_cmd) by at most steps = (rudder, stern) per step;
    after each step the surface and bottom stops (stops: the Simulation's stops' table,
    state_kernel.STOP_*; qpos: that MjData's), ending the period early at the first step
    whose hull is out of the water or at the bottom: True then, else False. The stops only
    read the state."""
    rudder, stern = ctrl[columns[0]], ctrl[columns[1]]
    guard, bottom_guard = stops[STOP_GUARD], stops[STOP_BOTTOM_GUARD]
    for _ in range(substeps):
        rudder = toward(rudder, command, steps[0])
        stern = toward(stern, stern_cmd, steps[1])
        ctrl[columns[0]], ctrl[columns[1]] = rudder, stern
        mj_step_at(model, data)
        # far from the surface and the bottom (the usual case) two comparisons a step
        if not guard <= -qpos[2] < bottom_guard and hull_stopped(qpos, data, stops):
            return True
    return False


# The fused call's run table (`run_table`), made once a run: numba's dispatch type-checks and
# unboxes every argument of every call (an array about 0.4 us, a bool 0.25 us), so the 41
# arguments control_sample took before cost about 6 us a sample, more than its work; now the
# arrays a run keeps are reached through their addresses here (as the passive callback reaches
# the layer's, auvsim.physics.native_callback), and a sample's call takes ten arguments.
# Integer fields (int64): the MjModel's and MjData's addresses, qpos, qvel, ctrl, the record's
# table, the layer's wrench, the float fields and the stops' table (state_kernel.STOP_*), each
# an address and a size, then the thrust,
# rudder and stern-plane actuators, the hinges' qpos indices, the physics steps a control
# period, whether the stern planes are commanded (open loop) and whether the holds read the
# float fields' HELD_* (another sample than the state: hold_input) instead of the state.
(RUN_MODEL, RUN_DATA, RUN_QPOS, RUN_NQ, RUN_QVEL, RUN_NV, RUN_CTRL, RUN_NU, RUN_TABLE, RUN_ROWS,
 RUN_WRENCH, RUN_FLOATS, RUN_NFLOATS, RUN_STOPS, RUN_NSTOPS, RUN_THRUST, RUN_RUDDER, RUN_STERN,
 RUN_RUDDER_Q, RUN_STERN_Q, RUN_SUBSTEPS, RUN_STERN_GIVEN, RUN_HELD_GIVEN) = range(23)  # fmt: skip
RUN_INTS = 23
# Float fields: the holds' constants (state_kernel.HOLD_*), the servos' largest steps, the hull
# (read_sample's), still water's velocity and rotation (zeros), the control period; then what
# the calls carry from one sample to the next: the holds' integrators, the record's last
# unwrapped heading (deg), and what the next call records or holds from a sample read in
# Python (the holds' inputs, the hinge angles, the current's record columns).
FLOAT_HOLD, FLOAT_STEPS, FLOAT_HULL, FLOAT_STILL = 0, HOLD_SIZE, HOLD_SIZE + 2, HOLD_SIZE + 7
(FLOAT_PERIOD, SPEED_INT, DEPTH_INT, LAST_HEADING, HELD_U, HELD_Z, HELD_PITCH, HELD_Q, RUDDER,
 STERN, CURRENT_SPEED, CURRENT_DIR) = range(HOLD_SIZE + 10, HOLD_SIZE + 22)  # fmt: skip
RUN_FLOATS_SIZE = HOLD_SIZE + 22
# what a sample's call does after the holds and the record's row (control_sample's `mode`)
RECORD_ONLY, STEP, STEP_AND_READ = 0, 1, 2


def run_table(model: int, data: int, qpos: np.ndarray, qvel: np.ndarray, ctrl: np.ndarray,
              table: np.ndarray, wrench: np.ndarray, floats: np.ndarray, stops: np.ndarray,
              actuators: tuple, hinges: tuple, substeps: int, stern_given: bool,
              held_given: bool) -> np.ndarray:  # fmt: skip
    """The fused call's integer fields (RUN_*) for one run; the caller keeps every array alive
    (and in place) while the table is used: it holds their addresses. actuators: (thrust,
    rudder, stern plane) ctrl columns; hinges: (rudder, stern plane) qpos indices."""
    ints = np.zeros(RUN_INTS, dtype=np.int64)
    ints[RUN_MODEL], ints[RUN_DATA] = model, data
    for field, array, shape in (
        (RUN_QPOS, qpos, qpos.shape), (RUN_QVEL, qvel, qvel.shape), (RUN_CTRL, ctrl, ctrl.shape),
        (RUN_TABLE, table, (len(table), len(BASE_COLUMNS))), (RUN_WRENCH, wrench, (6,)),
        (RUN_FLOATS, floats, (RUN_FLOATS_SIZE,)), (RUN_STOPS, stops, (len(stops),)),
    ):  # fmt: skip
        if array.dtype != np.float64 or array.shape != shape or not array.flags.c_contiguous:
            raise ValueError(f"run_table: expected a contiguous float64 array of {shape}")
        ints[field] = array.ctypes.data
        if field != RUN_WRENCH:
            ints[field + 1] = len(array)
    ints[RUN_THRUST], ints[RUN_RUDDER], ints[RUN_STERN] = actuators
    ints[RUN_RUDDER_Q], ints[RUN_STERN_Q] = hinges
    ints[RUN_SUBSTEPS], ints[RUN_STERN_GIVEN], ints[RUN_HELD_GIVEN] = (
        substeps, stern_given, held_given)
    return ints


@numba.njit(cache=True, fastmath=False)  # numba.carray needs reference counting
def control_sample(run, state, out, k, command, asked, pitch_sp, stern_value, mode):
    """The rest of one control sample after the rudder source, in one call (Simulation.run's
    loop with the compiled callback; each part is the kernel the Python path calls), on a run's
    table `run` (RUN_*; its floats FLOAT_* and the rest): the speed and depth holds (hold_step
    on the state's surge speed through the water, depth, pitch and pitch rate, or on HELD_*;
    pitch_sp the pitch set point, NaN for the depth loop's; the thrust set, the stern planes
    commanded stern_value if the run says so), row k of the record (fill_row: the state, the
    rudder asked, the hinge angles RUDDER and STERN of the sample, the current's columns),
    then, unless mode is RECORD_ONLY, one control period of physics toward the rudder command
    (advance_compiled, which ends it early at a surface or bottom stop) and, if mode is
    STEP_AND_READ, the next sample into out (read_sample, still water), whose roll, pitch,
    heading, hinge angles and health it returns (zeros and True if not read; a stop's sample
    is never healthy: Simulation.check raises it)."""
    f = numba.carray(float_array_at(run[RUN_FLOATS]), run[RUN_NFLOATS])
    if run[RUN_HELD_GIVEN]:
        u_rel, z, pitch, q = f[HELD_U], f[HELD_Z], f[HELD_PITCH], f[HELD_Q]
    else:  # the sample's own (Sample.nu_r[0], position_ned_m[2], pitch_rad, nu[4])
        u_rel, z, pitch, q = state[12], state[2], state[4], state[10]
    pitch_given = not math.isnan(pitch_sp)
    thrust, stern_cmd, f[SPEED_INT], f[DEPTH_INT] = hold_step(
        f[FLOAT_HOLD:FLOAT_STEPS], f[SPEED_INT], f[DEPTH_INT], pitch_given,
        pitch_sp if pitch_given else 0.0, u_rel, z, pitch, q)  # fmt: skip
    ctrl = numba.carray(float_array_at(run[RUN_CTRL]), run[RUN_NU])
    ctrl[run[RUN_THRUST]] = thrust
    if run[RUN_STERN_GIVEN]:
        stern_cmd = stern_value
    table = numba.carray(float_array_at(run[RUN_TABLE]), (run[RUN_ROWS], len(BASE_COLUMNS)))
    wrench = numba.carray(float_array_at(run[RUN_WRENCH]), 6)
    f[LAST_HEADING] = fill_row(table, k, k * f[FLOAT_PERIOD], state, f[LAST_HEADING], k == 0,
                               f[RUDDER], asked, f[STERN], thrust, f[CURRENT_SPEED],
                               f[CURRENT_DIR], wrench)  # fmt: skip
    qpos = numba.carray(float_array_at(run[RUN_QPOS]), run[RUN_NQ])
    if mode != RECORD_ONLY:
        advance_compiled(run[RUN_MODEL], run[RUN_DATA], ctrl, run[RUN_RUDDER:RUN_STERN + 1],
                         command, stern_cmd, f[FLOAT_STEPS:FLOAT_HULL], run[RUN_SUBSTEPS], qpos,
                         numba.carray(float_array_at(run[RUN_STOPS]), run[RUN_NSTOPS]))
    if mode == STEP_AND_READ:
        qvel = numba.carray(float_array_at(run[RUN_QVEL]), run[RUN_NV])
        still = f[FLOAT_STILL:FLOAT_PERIOD]
        roll, pitch, heading, f[RUDDER], f[STERN], healthy = read_sample(
            qpos, qvel, still, still, run[RUN_RUDDER_Q], run[RUN_STERN_Q],
            f[FLOAT_HULL:FLOAT_STILL], out)  # fmt: skip
        return roll, pitch, heading, f[RUDDER], f[STERN], healthy
    return 0.0, 0.0, 0.0, 0.0, 0.0, True


def servo_schedule(ctrl_rudder: float, ctrl_stern: float, command: float, stern_cmd: float,
                   rudder_step: float, stern_step: float, substeps: int) -> np.ndarray:
    """servo_rows as a new (substeps, 2) array."""  # fmt: skip
    out = np.empty((substeps, 2))
    servo_rows(ctrl_rudder, ctrl_stern, command, stern_cmd, rudder_step, stern_step, out)
    return out

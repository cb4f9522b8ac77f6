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

import threading

import llvmlite.binding
import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

from auvsim.physics import native_callback
from auvsim.sim.state_kernel import fill_row, hold_step, read_sample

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


@numba.njit(cache=True, fastmath=False)
def toward(value: float, target: float, max_step: float) -> float:
    """One step of a rate limiter: target itself once within reach."""
    if abs(target - value) <= max_step:
        return target
    return value + max_step if target > value else value - max_step


@numba.njit(cache=True, fastmath=False)
def servo_rows(rudder, stern, command, stern_cmd, rudder_step, stern_step, out):
    """out[k] = (rudder, stern plane) set points of physics step k: each slews from its
    present set point toward its command by at most its step."""
    for k in range(out.shape[0]):
        rudder = toward(rudder, command, rudder_step)
        stern = toward(stern, stern_cmd, stern_step)
        out[k, 0], out[k, 1] = rudder, stern


@numba.njit(cache=True, fastmath=False)
def advance_compiled(model, data, ctrl, columns, command, stern_cmd, steps, substeps):
    """substeps physics steps of MjModel/MjData addresses (model, data), the servo columns of
    ctrl slewing toward (command, stern_cmd) by at most steps = (rudder, stern) per step."""
    rudder, stern = ctrl[columns[0]], ctrl[columns[1]]
    for _ in range(substeps):
        rudder = toward(rudder, command, steps[0])
        stern = toward(stern, stern_cmd, steps[1])
        ctrl[columns[0]], ctrl[columns[1]] = rudder, stern
        mj_step_at(model, data)


@numba.njit(cache=True, fastmath=False)
def control_sample(model, data, qpos, qvel, ctrl, columns, steps, thrust_column, hold, speed_int,
                   depth_int, pitch_given, pitch_sp, u_rel, z, pitch, q, stern_given, stern_value,
                   command, substeps, table, k, t_s, state, last_unwrapped, first, rudder_rad,
                   asked, stern_rad, current_speed, current_dir, wrench, step, read_next, water,
                   rotation, rudder_q, stern_q, hull, out):
    """The rest of one control sample after the rudder source, in one call (Simulation.run's
    loop with the compiled callback; each part is the kernel the Python path calls): the
    speed and depth holds (hold_step on u_rel, z, pitch, q; the thrust set, the stern planes
    commanded unless stern_given), row k of the record (fill_row), then, if step, one control
    period of physics (advance_compiled) and, if read_next, the next sample into out
    (read_sample). Returns the holds' integrators, the unwrapped heading, and the next
    sample's roll, pitch, heading, hinge angles and health (zeros and True if not read)."""
    thrust, stern_cmd, speed_int, depth_int = hold_step(
        hold, speed_int, depth_int, pitch_given, pitch_sp, u_rel, z, pitch, q)
    ctrl[thrust_column] = thrust
    if stern_given:
        stern_cmd = stern_value
    unwrapped = fill_row(table, k, t_s, state, last_unwrapped, first, rudder_rad, asked,
                         stern_rad, thrust, current_speed, current_dir, wrench)
    if step:
        advance_compiled(model, data, ctrl, columns, command, stern_cmd, steps, substeps)
    if read_next:
        roll, pitch, heading, rudder, stern, healthy = read_sample(
            qpos, qvel, water, rotation, rudder_q, stern_q, hull, out)
    else:
        roll = pitch = heading = rudder = stern = 0.0
        healthy = True
    return speed_int, depth_int, unwrapped, roll, pitch, heading, rudder, stern, healthy


def servo_schedule(ctrl_rudder: float, ctrl_stern: float, command: float, stern_cmd: float,
                   rudder_step: float, stern_step: float, substeps: int) -> np.ndarray:
    """servo_rows as a new (substeps, 2) array."""  # fmt: skip
    out = np.empty((substeps, 2))
    servo_rows(ctrl_rudder, ctrl_stern, command, stern_cmd, rudder_step, stern_step, out)
    return out

"""MuJoCo's mj_step called from compiled code, and the servos' slewing set points.

A control period of physics steps with the servos slewing costs, from Python, a numpy row of
set points and one mj_step call per step: more than the steps themselves at this model size.
`advance_compiled` does the same in one numba call (the same set points, the same mj_step,
so the same bits), for layers served by the compiled callback only: MuJoCo errors raised in
an mj_step called from here are not turned into Python exceptions (MuJoCo's default handler
ends the process), so a Python callback, which may raise, keeps the Python path.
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


def servo_schedule(ctrl_rudder: float, ctrl_stern: float, command: float, stern_cmd: float,
                   rudder_step: float, stern_step: float, substeps: int) -> np.ndarray:
    """servo_rows as a new (substeps, 2) array."""  # fmt: skip
    out = np.empty((substeps, 2))
    servo_rows(ctrl_rudder, ctrl_stern, command, stern_cmd, rudder_step, stern_step, out)
    return out

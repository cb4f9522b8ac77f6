"""All of the hydrodynamic layer's compiled code, in one file.

- `fill_basis`, `wrench_kernel`: the force model of Eqs. 1-6 as a sum of coefficient * factor
  products on the velocity relative to the water (terms packed by `hydrodynamics.PackedTerms`);
- `apply_layer`: one evaluation of the water's effect on the hull, on MuJoCo's arrays, shared
  by the Python and the compiled passive callbacks (so they agree to the bit);
- `build_passive`: that compiled callback, a numba cfunc MuJoCo calls directly
  (`native_callback` keeps its table of addresses).

They share a file because numba invalidates a cached function only when its own file changes:
a caller in another file would keep running a cached copy of an edited callee.
"""

import math

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

MAX_FACTORS = 4
SCRATCH_SIZE = 48  # apply_layer's work space: 6 floats, the wrench f (6), the 6x6 block
MAX_LAYERS = 64  # rows of native_callback's table
# One table row: the MjData's address, then the kernel's arguments (array addresses and sizes).
FIELDS = (
    "data", "xmat", "qvel", "nv", "qpos", "nq", "rudder_qpos", "stern_qpos", "mass_matrix",
    "nm", "m_index", "qfrc", "axis", "nterms", "factors", "value", "basis", "nbasis", "ma_mj",
    "vc", "ac", "scalars", "extra", "nu_r", "wrench", "scratch",
)  # fmt: skip
(
    DATA, XMAT, QVEL, NV, QPOS, NQ, RUDDER_QPOS, STERN_QPOS, MASS_MATRIX, NM, M_INDEX, QFRC,
    AXIS, NTERMS, FACTORS, VALUE, BASIS, NBASIS, MA_MJ, VC, AC, SCALARS, EXTRA, NU_R, WRENCH,
    SCRATCH,
) = range(len(FIELDS))  # fmt: skip

# The compiled callback reaches the table and mj_factorM through two external symbols that
# each process binds to its own addresses (llvmlite.binding.add_symbol) before the callback is
# compiled or loaded from numba's cache: no address is baked into the cached machine code.
TABLE_SYMBOL = "auvsim_native_layer_table"
FACTOR_SYMBOL = "mj_factorM"


@numba.njit(cache=True, fastmath=False)
def fill_basis(nu_r: np.ndarray, delta_r: float, delta_s: float, basis: np.ndarray) -> None:
    """The quantities the factor tokens refer to, in `coefficients.BASIS` order."""
    u, v, w, p, q, r = nu_r[0], nu_r[1], nu_r[2], nu_r[3], nu_r[4], nu_r[5]
    basis[0] = 1.0
    basis[1] = u
    basis[2] = v
    basis[3] = w
    basis[4] = p
    basis[5] = q
    basis[6] = r
    basis[7] = abs(u)
    basis[8] = abs(v)
    basis[9] = abs(w)
    basis[10] = abs(p)
    basis[11] = abs(q)
    basis[12] = abs(r)
    basis[13] = math.sqrt(v * v + w * w)
    basis[14] = 0.0 if v == 0.0 else math.copysign(1.0, v)
    basis[15] = 0.0 if w == 0.0 else math.copysign(1.0, w)
    basis[16] = delta_r
    basis[17] = delta_s


@numba.njit(cache=True, fastmath=False)
def wrench_kernel(
    nu_r: np.ndarray,
    delta_r: float,
    delta_s: float,
    axis: np.ndarray,
    factors: np.ndarray,
    value: np.ndarray,
    basis: np.ndarray,
    out: np.ndarray,
) -> None:
    """out[:] = hydrodynamic wrench (FRD, about the body origin) for relative velocity nu_r."""
    fill_basis(nu_r, delta_r, delta_s, basis)
    for k in range(6):
        out[k] = 0.0
    for i in range(axis.shape[0]):
        term = value[i]
        for j in range(factors.shape[1]):
            term *= basis[factors[i, j]]
        out[axis[i]] += term


@numba.njit(cache=True, fastmath=False)
def apply_layer(
    xmat,
    qvel,
    qpos,
    rudder_qpos,
    stern_qpos,
    mass_matrix,
    m_index,
    qfrc,
    axis,
    factors,
    value,
    basis,
    ma_mj,
    vc_ned,
    ac_ned,
    scalars,
    extra_frd,
    nu_r,
    wrench,
    scratch,
):
    """One evaluation of the layer; writes qfrc (free-joint part) and d.M; fills nu_r, wrench.
    scalars = [displaced mass (kg), buoyancy (N)]; scratch: SCRATCH_SIZE floats of work space
    (no allocation here: the compiled callback runs it four times an RK4 step)."""
    displaced_mass, buoyancy = scalars[0], scalars[1]
    # MuJoCo world NWU / body FLU -> NED / FRD is diag(1, -1, -1) in both frames.
    r = xmat
    vb0 = r[0] * qvel[0] + r[3] * qvel[1] + r[6] * qvel[2]
    vb1 = r[1] * qvel[0] + r[4] * qvel[1] + r[7] * qvel[2]
    vb2 = r[2] * qvel[0] + r[5] * qvel[1] + r[8] * qvel[2]
    cw0, cw1, cw2 = vc_ned[0], -vc_ned[1], -vc_ned[2]  # current in the MuJoCo world
    cb0 = r[0] * cw0 + r[3] * cw1 + r[6] * cw2
    cb1 = r[1] * cw0 + r[4] * cw1 + r[7] * cw2
    cb2 = r[2] * cw0 + r[5] * cw1 + r[8] * cw2
    aw0, aw1, aw2 = ac_ned[0], -ac_ned[1], -ac_ned[2]
    ab0 = r[0] * aw0 + r[3] * aw1 + r[6] * aw2
    ab1 = r[1] * aw0 + r[4] * aw1 + r[7] * aw2
    ab2 = r[2] * aw0 + r[5] * aw1 + r[8] * aw2
    w0, w1, w2 = qvel[3], qvel[4], qvel[5]
    nu_r[0] = vb0 - cb0
    nu_r[1] = -(vb1 - cb1)
    nu_r[2] = -(vb2 - cb2)
    nu_r[3] = w0
    nu_r[4] = -w1
    nu_r[5] = -w2
    wrench_kernel(nu_r, qpos[rudder_qpos], qpos[stern_qpos], axis, factors, value, basis, wrench)
    # -M_A nudot_r in body components, with nudot = J qacc - [w x v; 0] (the body frame
    # rotates) and nudot_c = -w x nu_c + R^T a_c: the mass matrix takes -M_A J qacc, and the
    # rest is the passive force M_A [w x v_r + R^T a_c; 0].
    vr0, vr1, vr2 = vb0 - cb0, vb1 - cb1, vb2 - cb2
    scratch[0] = (w1 * vr2 - w2 * vr1) + ab0
    scratch[1] = (w2 * vr0 - w0 * vr2) + ab1
    scratch[2] = (w0 * vr1 - w1 * vr0) + ab2
    f = scratch[6:12]
    for i in range(6):
        sign = 1.0 if i == 0 or i == 3 else -1.0
        f[i] = sign * (wrench[i] + extra_frd[i])
        f[i] += ma_mj[i, 0] * scratch[0] + ma_mj[i, 1] * scratch[1] + ma_mj[i, 2] * scratch[2]
    f[0] += displaced_mass * ab0
    f[1] += displaced_mass * ab1
    f[2] += displaced_mass * ab2
    # report the full water wrench (FRD, disturbance included) for recording
    for i in range(6):
        sign = 1.0 if i == 0 or i == 3 else -1.0
        wrench[i] = sign * f[i]
    # free joint: linear dofs take the world force at the body origin, angular the body torque
    qfrc[0] += r[0] * f[0] + r[1] * f[1] + r[2] * f[2]
    qfrc[1] += r[3] * f[0] + r[4] * f[1] + r[5] * f[2]
    qfrc[2] += r[6] * f[0] + r[7] * f[1] + r[8] * f[2] + buoyancy
    qfrc[3] += f[3]
    qfrc[4] += f[4]
    qfrc[5] += f[5]
    # J^T M_A J with J = blockdiag(R^T, I): [[R A R^T, R B], [B^T R^T, D]]
    block = scratch[12:48].reshape((6, 6))
    for i in range(3):
        for j in range(3):
            ra = 0.0
            rb = 0.0
            for k in range(3):
                ra += r[3 * i + k] * ma_mj[k, j]
                rb += r[3 * i + k] * ma_mj[k, j + 3]
            scratch[3 + j] = ra
            block[i, j + 3] = rb
            block[j + 3, i] = rb
            block[i + 3, j + 3] = ma_mj[i + 3, j + 3]
        for j in range(3):
            acc = 0.0
            for k in range(3):
                acc += scratch[3 + k] * r[3 * j + k]
            block[i, j] = acc
    for i in range(6):
        for j in range(i + 1):
            mass_matrix[m_index[i, j]] += block[i, j]


# --- the compiled passive callback ---------------------------------------------------------
@intrinsic
def _float_array_at(typingctx, address):
    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], context.get_value_type(types.CPointer(types.float64)))

    return types.CPointer(types.float64)(types.int64), codegen


@intrinsic
def _int_array_at(typingctx, address):
    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], context.get_value_type(types.CPointer(types.int64)))

    return types.CPointer(types.int64)(types.int64), codegen


@intrinsic
def _address_of(typingctx, pointer):
    def codegen(context, builder, signature, args):
        return builder.ptrtoint(args[0], context.get_value_type(types.int64))

    return types.int64(types.voidptr), codegen


@intrinsic
def _table_address(typingctx):
    def codegen(context, builder, signature, args):
        table = builder.module.globals.get(TABLE_SYMBOL)
        if table is None:
            table = ir.GlobalVariable(builder.module, ir.IntType(64), name=TABLE_SYMBOL)
        return builder.ptrtoint(table, context.get_value_type(types.int64))

    return types.int64(), codegen


@intrinsic
def _mj_factor_m(typingctx, m, d):
    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(ir.VoidType(), [cgutils.voidptr_t, cgutils.voidptr_t])
        function = cgutils.get_or_insert_function(builder.module, fnty, FACTOR_SYMBOL)
        builder.call(function, args)
        return context.get_dummy_value()

    return types.void(types.voidptr, types.voidptr), codegen


def build_passive():
    """Compile (or load from numba's cache) the passive callback, a numba cfunc. Use
    `native_callback.native_callback()`, which binds the two external symbols first: unbound,
    they fail at link time."""

    @numba.cfunc(types.void(types.voidptr, types.voidptr), nopython=True, cache=True)
    def passive(m, d):
        table = numba.carray(_int_array_at(_table_address()), (MAX_LAYERS, len(FIELDS)))
        key = _address_of(d)
        for row in range(MAX_LAYERS):
            t = table[row]
            if t[DATA] != key:
                continue
            n = t[NTERMS]
            apply_layer(
                numba.carray(_float_array_at(t[XMAT]), 9),
                numba.carray(_float_array_at(t[QVEL]), t[NV]),
                numba.carray(_float_array_at(t[QPOS]), t[NQ]),
                t[RUDDER_QPOS],
                t[STERN_QPOS],
                numba.carray(_float_array_at(t[MASS_MATRIX]), t[NM]),
                numba.carray(_int_array_at(t[M_INDEX]), (6, 6)),
                numba.carray(_float_array_at(t[QFRC]), t[NV]),
                numba.carray(_int_array_at(t[AXIS]), n),
                numba.carray(_int_array_at(t[FACTORS]), (n, MAX_FACTORS)),
                numba.carray(_float_array_at(t[VALUE]), n),
                numba.carray(_float_array_at(t[BASIS]), t[NBASIS]),
                numba.carray(_float_array_at(t[MA_MJ]), (6, 6)),
                numba.carray(_float_array_at(t[VC]), 3),
                numba.carray(_float_array_at(t[AC]), 3),
                numba.carray(_float_array_at(t[SCALARS]), 2),
                numba.carray(_float_array_at(t[EXTRA]), 6),
                numba.carray(_float_array_at(t[NU_R]), 6),
                numba.carray(_float_array_at(t[WRENCH]), 6),
                numba.carray(_float_array_at(t[SCRATCH]), SCRATCH_SIZE),
            )
            _mj_factor_m(m, d)
            return

    return passive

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

# The kernels here (but `water_sample`, the Python side's) allocate nothing and see only
# arrays their caller owns, so numba's reference counting (NRT) is off for them
# (`_nrt=False`, numba's `nrt` compiler flag; the lock file pins numba), and for the other
# kernels that allocate nothing and make no numba.carray (sim.state_kernel, sim.stepping,
# sim.simulation's surface look, water.field's elevation, envs.observation). With it, each
# array argument and slice costs an NRT_incref/decref call on entry and exit (218 of the
# callback's 282 call sites), about a quarter of the still-water layer's time
# (docs/physics.md, "Reference counting"). No arithmetic changes.
KERNEL_OPTIONS = {"cache": True, "fastmath": False, "_nrt": False}
# The few kernels the strip stations call once a station, and the layer itself, are inlined
# where they are called (numba's IR inlining): as calls, the arrays' fields passed on the
# stack cost more than the arithmetic (the layer's 29 arrays, 200+ words a call; a station's
# kind sample). Inlining every kernel took the callback's first compile from 30 s to 200 s;
# these four add 5 s (docs/physics.md, "Session 8")
INLINED = {**KERNEL_OPTIONS, "inline": "always"}
MAX_FACTORS = 4
# apply_layer's work space: 6 floats, the wrench f (6), the 6x6 block (36), a water sample
# (18), a kind's sample (15), the strip wrench (6), the waves' station sums (12), the time and
# value of the last wave yaw moment (2; the time NaN until the first), then the sea on a
# coarser time grid (`waves_interpolated`: WAVE_STATE floats from WAVE_TIME, then the hull's
# velocity and angular velocity in NED (6) and a wave sample's work space (18))
YAW_TIME = 99
WAVE_TIME = 122
# the update's time, the CB (3), its velocity (3), the hull axis (3) and angular velocity (3),
# all NED, then the waves' values (v at the CB and the 21 sums) at three nodes 0, T/2, T
WAVE_VALUES = 24
WAVE_STATE = 13 + 3 * WAVE_VALUES
# A reduced rule for the strips of a water smooth on the hull's scale (`smooth_rule`): its
# node count at RULE (0: every station), the depths (NED z) between which the hull's span must
# lie for it, the reach (the farthest strip end from the CB), then its rows (x, then the
# weights rho A dx, (rho A + m_a) dx, x (rho A + m_a) dx). RULE_NODES for a grid (within a cell
# its a(x) along the hull is a polynomial of degree 5, which six nodes integrate exactly);
# SMOOTH_NODES for the analytic kinds (an eddy, a profile): their remainder, of order
# (reach / scale)^4, is below 5e-4 of the kind's own strips at the smallest eddy the rule takes
# (10 reaches; 2.1e-4 at worst, measured over places and attitudes) and about 2e-5 for the
# paper variants' 50 m core, while the 24 stations themselves are 1-2 % off the converged
# strip integral of the same strips (2400 stations; docs/physics.md)
RULE = WAVE_TIME + WAVE_STATE + 6 + 18
RULE_NODES = 6
SMOOTH_NODES = 4
RULE_ROWS = RULE + 4
# 1 once a STEADY water's sample is kept in scratch (the layer's bind sets 0)
STEADY_KEPT = RULE_ROWS + 4 * RULE_NODES
SCRATCH_SIZE = STEADY_KEPT + 1
# Smooth on the hull's scale: every varying kind is a shear (affine), an eddy whose core
# radius, or a power-law or log profile whose height above its seabed, is at least this many
# times the reach (the farthest of the strips' ends from the CB; a profile only while the
# whole hull is below the surface, where its depth is clipped), or a grid while the hull lies
# in one cell of each axis (there a(x) is a polynomial of degree 5 along the hull, which the
# rule integrates exactly)
SMOOTH_RADII = 10.0
# scalars: the displaced mass (kg), the buoyancy (N), the waves' update period T (s; 0: every
# evaluation) and how far (m) a station may stray from the predicted path before an update
SCALARS_SIZE = 4
MAX_LAYERS = 64  # rows of native_callback's table
# One table row: the MjData's address, then the kernel's arguments (array addresses and sizes).
FIELDS = (
    "data", "model", "time_offset", "xmat", "qvel", "nv", "qpos", "nq", "rudder_qpos",
    "stern_qpos", "mass_matrix", "nm", "m_index", "qfrc", "axis", "nterms", "factors", "value",
    "basis", "nbasis", "ma_mj", "kinds", "nkinds", "params", "nparams", "plan", "stations",
    "nstations", "vc", "ac", "scalars", "extra", "nu_r", "wrench", "scratch", "strip",
    "yaw", "nyaw", "wave_work", "nwave", "kind_cache",
)  # fmt: skip
(
    DATA, MODEL, TIME_OFFSET, XMAT, QVEL, NV, QPOS, NQ, RUDDER_QPOS, STERN_QPOS, MASS_MATRIX,
    NM, M_INDEX, QFRC, AXIS, NTERMS, FACTORS, VALUE, BASIS, NBASIS, MA_MJ, KINDS, NKINDS,
    PARAMS, NPARAMS, PLAN, STATIONS, NSTATIONS, VC, AC, SCALARS, EXTRA, NU_R, WRENCH, SCRATCH,
    STRIP, YAW, NYAW, WAVE_WORK, NWAVE, KIND_CACHE_,
) = range(len(FIELDS))  # fmt: skip

# The compiled callback reaches the table, mj_factorM and mju_error through external symbols
# that each process binds to its own addresses (llvmlite.binding.add_symbol) before the
# callback is compiled or loaded from numba's cache: no address is baked into the cached
# machine code.
TABLE_SYMBOL = "auvsim_native_layer_table"
FACTOR_SYMBOL = "mj_factorM"
ERROR_SYMBOL = "mju_error"
# What mju_error says (MuJoCo's Python bindings raise it as mujoco.FatalError) when the
# compiled callback is asked to step an MjData of a model that has a layer in another MjData
# but none in this one: unserved, it would be a bare hull, sinking.
NO_LAYER_MESSAGE = (
    "auvsim: this MjData has no hydrodynamic layer, but its model has one in another MjData "
    "(a fresh MjData, e.g. through mujoco.rollout, or a removed layer): stepped, it would be "
    "a bare hull sinking. Install its layer (HydrodynamicLayer.install) and step it through "
    "auvsim.envs.batch.rollout or mj_step"
)


# --- the water: velocity, gradient and time derivative of a packed sum of kinds ----------
# A water field is packed (auvsim.physics.water.field) as `kinds`, rows (kind, offset into
# `params`, offset of its tide or -1), and one float array `params`. A point's sample `out`
# (WATER_SAMPLE floats) holds v (NED, 0:3), the gradient G[i, j] = dv_i/dx_j of everything but
# the waves (3:12, row-major), dv/dt (12:15) and the velocity of everything but the waves
# (15:18). Waves are linear: their gradient enters nothing (they are irrotational, and their
# convective acceleration is second order in the wave steepness).
UNIFORM, POWER_LAW, LOG_PROFILE, TABLE, SHEAR, EDDY, GRID, WAVES = range(8)
WATER_SAMPLE = 18
KIND_SAMPLE = 15  # one kind's v, G, dv/dt before its tide factor
KIND_CACHE = 20  # water_point's per-kind numbers that depend on t only
WAVE_COLUMNS = 7  # amplitude, omega, k, cos beta, sin beta, phase, k * depth
# waves_on_hull's work rows per component: two depth terms' (amplitude at station 0, ratio)
# as real and imaginary parts (8), and each term's three complex station sums (12)
WAVE_WORK_ROWS = 20
# A layer's plan (`water_plan`), chosen once at install from its water: which parts of the
# evaluation the water needs. HAS_WAVES: the packed field has waves; FIELD_VARIES: some other
# kind varies in space (without one, every station feels the same non-wave acceleration, so
# strip theory adds nothing for it and the stations are not evaluated); FINITE_DEPTH: some
# wave component has k d < inf; AFFINE: every kind but the waves is affine in space (uniform
# currents, linear shear), so a(x) - a(CB) = x (a(CB + e) - a(CB)) along the hull axis e and
# one point stands for the stations; STEADY: the water is the same everywhere and at all times
# (still water or constant uniform currents: no schedule, no tide, nothing else), so the CB's
# sample is evaluated once, at the layer's first evaluation, and kept (scratch[STEADY_KEPT]).
PLAN_SIZE = 5
HAS_WAVES, FIELD_VARIES, FINITE_DEPTH, AFFINE, STEADY = range(PLAN_SIZE)
# everything evaluated, station by station (the tests' reference; the reduced strip rule for a
# smooth water, `smooth_rule`, is the layer's scratch's: scratch[RULE] = 0 switches it off)
FULL_PLAN = np.array([1, 1, 1, 0, 0], dtype=np.int64)


def smooth_rule(
    kinds: np.ndarray, params: np.ndarray, stations: np.ndarray
) -> tuple[np.ndarray, float, float, float]:
    """(rule, z_lo, z_hi, reach): the reduced strip rule (n rows: x, then the three weights;
    n = RULE_NODES with a grid, else SMOOTH_NODES) for a water smooth on the hull's scale
    (an empty array if it is not), to be taken while the hull's span lies in depth
    (z_lo, z_hi] (and, for a grid, in one cell of each axis: `_rule_applies`), and the reach
    (the farthest strip end from the CB). Its nodes are Gauss-Legendre's on the hull's span
    and its weights give each station sum, sum_j w_j f(x_j), exactly for every polynomial f
    of degree below n: for such a water the strip integrand a(x) - a(CB) is that polynomial
    plus a remainder of order (reach / scale)^n (docs/physics.md)."""
    none = np.zeros((0, 4)), 0.0, 0.0, 0.0
    n = len(stations)
    if n <= RULE_NODES:
        return none
    x = stations[:, 0]
    h = x[1] - x[0]
    lo, hi = x[0] - h / 2, x[-1] + h / 2  # the strips' span: the nodes and stations lie in it
    reach = max(abs(lo), abs(hi))
    varies, z_lo, z_hi, count = False, -math.inf, math.inf, SMOOTH_NODES
    for kind, offset, _ in kinds.tolist():
        if kind == EDDY:
            varies = True
            if params[offset + 1] < SMOOTH_RADII * reach:
                return none
        elif kind in (POWER_LAW, LOG_PROFILE):
            # analytic in depth below the surface (z > 0) and away from the seabed
            varies, z_lo = True, 0.0
            z_hi = min(z_hi, params[offset + 3] - SMOOTH_RADII * reach)
        elif kind == GRID:
            varies, count = True, RULE_NODES  # the cell is checked at each evaluation
        elif kind not in (UNIFORM, SHEAR, WAVES):
            return none
    if not varies:  # nothing to reduce (affine or uniform)
        return none
    g, _ = np.polynomial.legendre.leggauss(count)
    nodes = 0.5 * (lo + hi) + 0.5 * (hi - lo) * g
    # moments in the scaled variable x / reach (a well-conditioned Vandermonde system)
    powers = np.arange(count)
    v = (nodes[None, :] / reach) ** powers[:, None]
    station_powers = (x[None, :] / reach) ** powers[:, None]
    rule = np.empty((count, 4))
    rule[:, 0] = nodes
    for column, w in enumerate((stations[:, 1], stations[:, 2], x * stations[:, 2])):
        rule[:, 1 + column] = np.linalg.solve(v, station_powers @ w)
    return rule, z_lo, z_hi, reach


def water_plan(kinds: np.ndarray, params: np.ndarray) -> np.ndarray:
    """The plan (PLAN_SIZE int64 flags) of a packed field (kinds, params)."""
    plan = np.zeros(PLAN_SIZE, dtype=np.int64)
    plan[AFFINE] = plan[STEADY] = 1
    for kind, offset, tide in kinds.tolist():
        # a uniform current's params: ramp, number of schedule rows, ... (`_uniform`)
        plan[STEADY] &= int(kind == UNIFORM and params[offset + 1] == 0 and tide < 0)
        if kind == WAVES:
            plan[HAS_WAVES] = 1
            n = int(params[offset])
            kd = params[offset + 1 : offset + 1 + WAVE_COLUMNS * n][WAVE_COLUMNS - 1 ::
                                                                   WAVE_COLUMNS]  # fmt: skip
            plan[FINITE_DEPTH] |= int(bool(np.isfinite(kd).any()))
        elif kind != UNIFORM:
            plan[FIELD_VARIES] = 1
            plan[AFFINE] &= int(kind == SHEAR)
    return plan


@numba.njit(**KERNEL_OPTIONS)
def _uniform(p, o, t, k):
    """A CurrentSpec's schedule (currents.CurrentField.schedule, same arithmetic): params
    ramp, n, (U, alpha, w_up), then n rows (start, before (3), after (3))."""
    ramp, n = p[o], int(p[o + 1])
    speed, alpha, w_up = p[o + 2], p[o + 3], p[o + 4]
    ds, da, dw = 0.0, 0.0, 0.0
    for i in range(n):
        row = o + 5 + 7 * i
        start = p[row]
        if t < start:
            break
        if t < start + ramp:
            s = (t - start) / ramp
            blend, slope = s * s * (3.0 - 2.0 * s), 6.0 * s * (1.0 - s) / ramp
            speed = p[row + 1] + blend * (p[row + 4] - p[row + 1])
            alpha = p[row + 2] + blend * (p[row + 5] - p[row + 2])
            w_up = p[row + 3] + blend * (p[row + 6] - p[row + 3])
            ds = slope * (p[row + 4] - p[row + 1])
            da = slope * (p[row + 5] - p[row + 2])
            dw = slope * (p[row + 6] - p[row + 3])
            break
        speed, alpha, w_up = p[row + 4], p[row + 5], p[row + 6]
    ca, sa = math.cos(alpha), math.sin(alpha)
    k[0], k[1], k[2] = speed * ca, speed * sa, -w_up
    k[12] = ds * ca - speed * sa * da
    k[13] = ds * sa + speed * ca * da
    k[14] = -dw


@numba.njit(**KERNEL_OPTIONS)
def _along(k, speed, dspeed_dz, ca, sa):
    """A horizontal current speed * (cos a, sin a, 0) that varies with depth only."""
    k[0], k[1] = speed * ca, speed * sa
    k[3 + 2], k[3 + 5] = dspeed_dz * ca, dspeed_dz * sa


@numba.njit(**KERNEL_OPTIONS)
def _power_law(p, o, z, k):
    """params U_surface, cos a, sin a, water depth d, exponent: U ((d - z)/d)^n."""
    d, n = p[o + 3], p[o + 4]
    zc = max(z, 0.0)  # above the mean surface: the surface value
    h = d - zc
    if h <= 0.0:
        return
    speed = p[o] * (h / d) ** n
    slope = -n * speed / h if z > 0.0 else 0.0
    _along(k, speed, slope, p[o + 1], p[o + 2])


@numba.njit(**KERNEL_OPTIONS)
def _log_profile(p, o, z, k):
    """params U_ref, cos a, sin a, d, z0, ln(h_ref/z0): U_ref ln(h/z0) / ln(h_ref/z0)."""
    d, z0, norm = p[o + 3], p[o + 4], p[o + 5]
    zc = max(z, 0.0)
    h = d - zc
    if h <= z0:
        return
    speed = p[o] * math.log(h / z0) / norm
    slope = -p[o] / (norm * h) if z > 0.0 else 0.0
    _along(k, speed, slope, p[o + 1], p[o + 2])


@numba.njit(**KERNEL_OPTIONS)
def _table(p, o, z, k):
    """params n, depths (n), north (n), east (n): linear between rows, held beyond."""
    n = int(p[o])
    zs, vn, ve = o + 1, o + 1 + n, o + 1 + 2 * n
    if z <= p[zs]:
        k[0], k[1] = p[vn], p[ve]
        return
    if z >= p[zs + n - 1]:
        k[0], k[1] = p[vn + n - 1], p[ve + n - 1]
        return
    i = 0
    while p[zs + i + 1] < z:
        i += 1
    h = p[zs + i + 1] - p[zs + i]
    s = (z - p[zs + i]) / h
    dn, de = p[vn + i + 1] - p[vn + i], p[ve + i + 1] - p[ve + i]
    k[0], k[1] = p[vn + i] + s * dn, p[ve + i] + s * de
    k[3 + 2], k[3 + 5] = dn / h, de / h


@numba.njit(**KERNEL_OPTIONS)
def _shear(p, o, x, y, k):
    """params U, cos a, sin a, north0, east0, rate: U + rate n, n to starboard of the flow."""
    ca, sa, rate = p[o + 1], p[o + 2], p[o + 5]
    n = -(x - p[o + 3]) * sa + (y - p[o + 4]) * ca
    speed = p[o] + rate * n
    k[0], k[1] = speed * ca, speed * sa
    k[3 + 0], k[3 + 1] = -rate * ca * sa, rate * ca * ca
    k[3 + 3], k[3 + 4] = -rate * sa * sa, rate * sa * ca


@numba.njit(**INLINED)
def _eddy(p, o, t, x, y, k):
    """params Gamma, r_c, north0, east0, drift north, drift east (Lamb-Oseen):
    v = f(r^2) (-dy, dx), f = Gamma/(2 pi r_c^2) g(x), g(x) = (1 - exp(-x))/x, x = r^2/r_c^2."""
    gamma, c = p[o], p[o + 1] * p[o + 1]
    dn, de = p[o + 4], p[o + 5]
    dx, dy = x - (p[o + 2] + dn * t), y - (p[o + 3] + de * t)
    q = (dx * dx + dy * dy) / c
    if q < 1e-3:  # series: the closed forms cancel near the centre
        g = 1.0 - q / 2.0 + q * q / 6.0 - q * q * q / 24.0
        dg = -0.5 + q / 3.0 - q * q / 8.0 + q * q * q / 30.0
    else:
        em = math.expm1(-q)
        g = -em / q
        dg = (q * math.exp(-q) + em) / (q * q)
    scale = gamma / (2.0 * math.pi * c)
    f, df = scale * g, 2.0 * scale * dg / c  # df: d f / d(r^2) times 2
    k[0], k[1] = -f * dy, f * dx
    k[3 + 0], k[3 + 1] = -dy * df * dx, -f - dy * df * dy
    k[3 + 3], k[3 + 4] = f + dx * df * dx, dx * df * dy
    # a drifting centre: dv/dt = -G drift
    k[12] = -(k[3] * dn + k[4] * de)
    k[13] = -(k[6] * dn + k[7] * de)


@numba.njit(**KERNEL_OPTIONS)
def _cell(p, start, n, value):
    """Index i and fraction s of value in the increasing axis p[start:start+n], and 1/h for
    the derivative (0 outside the axis or for a single point: held constant)."""
    if n == 1 or value <= p[start]:
        return 0, 0.0, 0.0
    if value >= p[start + n - 1]:
        return n - 2, 1.0, 0.0
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if p[start + mid] <= value:
            lo = mid
        else:
            hi = mid
    h = p[start + lo + 1] - p[start + lo]
    return lo, (value - p[start + lo]) / h, 1.0 / h


@numba.njit(**KERNEL_OPTIONS)
def _one_cell(p, start, n, a, b):
    """Whether a and b lie in one closed cell of the increasing axis p[start:start+n], or
    both beyond the same end (where the grid is held)."""
    lo, hi = min(a, b), max(a, b)
    if n == 1 or hi <= p[start] or lo >= p[start + n - 1]:
        return True
    i, _, _ = _cell(p, start, n, lo)
    return p[start + i] <= lo and hi <= p[start + i + 1]


@numba.njit(**KERNEL_OPTIONS)
def _rule_applies(kinds, p, scratch, x0, y0, z0, ex, ey, ez):
    """Whether the reduced strip rule (`smooth_rule`, kept in scratch) holds for the hull's
    span at the CB (x0, y0, z0) along the axis e: its depth window, and one cell per axis of
    every grid."""
    reach = scratch[RULE + 3]
    if not (scratch[RULE + 1] < z0 - reach * abs(ez) and z0 + reach * abs(ez) <= scratch[RULE + 2]):
        return False
    for row in range(kinds.shape[0]):
        if kinds[row, 0] != GRID:
            continue
        o = kinds[row, 1]
        nt, nz, nn, ne = int(p[o]), int(p[o + 1]), int(p[o + 2]), int(p[o + 3])
        az, an = o + 4 + nt, o + 4 + nt + nz
        ae = an + nn
        if not (_one_cell(p, az, nz, z0 - reach * ez, z0 + reach * ez)
                and _one_cell(p, an, nn, x0 - reach * ex, x0 + reach * ex)
                and _one_cell(p, ae, ne, y0 - reach * ey, y0 + reach * ey)):  # fmt: skip
            return False
    return True


@numba.njit(**KERNEL_OPTIONS)
def _grid(p, o, it, st, ht, x, y, z, k):
    """params nt, nz, nn, ne, the axes (time, depth, north, east), then u_north and u_east
    (nt, nz, nn, ne), C order: quadrilinear interpolation, held beyond the grid; (it, st, ht)
    the time's cell (`_cell` on the time axis)."""
    nt, nz, nn, ne = int(p[o]), int(p[o + 1]), int(p[o + 2]), int(p[o + 3])
    az, an = o + 4 + nt, o + 4 + nt + nz
    ae = an + nn
    un = ae + ne
    ue = un + nt * nz * nn * ne
    iz, sz, hz = _cell(p, az, nz, z)
    i_n, sn, hn = _cell(p, an, nn, x)
    ie, se, he = _cell(p, ae, ne, y)
    for corner in range(16):
        bt, bz, bn, be = (corner >> 3) & 1, (corner >> 2) & 1, (corner >> 1) & 1, corner & 1
        if (bt and nt == 1) or (bz and nz == 1) or (bn and nn == 1) or (be and ne == 1):
            continue
        wt = st if bt else 1.0 - st
        wz = sz if bz else 1.0 - sz
        wn = sn if bn else 1.0 - sn
        we = se if be else 1.0 - se
        gt = ht if bt else -ht
        gz = hz if bz else -hz
        gn = hn if bn else -hn
        ge = he if be else -he
        index = (((it + bt) * nz + iz + bz) * nn + i_n + bn) * ne + ie + be
        vn, ve = p[un + index], p[ue + index]
        w = wt * wz * wn * we
        k[0] += w * vn
        k[1] += w * ve
        dwn, dwe, dwz = wt * wz * gn * we, wt * wz * wn * ge, wt * gz * wn * we
        k[3 + 0] += dwn * vn
        k[3 + 1] += dwe * vn
        k[3 + 2] += dwz * vn
        k[3 + 3] += dwn * ve
        k[3 + 4] += dwe * ve
        k[3 + 5] += dwz * ve
        dwt = gt * wz * wn * we
        k[12] += dwt * vn
        k[13] += dwt * ve


@numba.njit(**KERNEL_OPTIONS)
def _wave_factors(kz, kd):
    """cosh(k(d - z))/sinh(kd) and sinh(k(d - z))/sinh(kd) in a form that neither overflows
    nor needs a deep-water branch (kd = inf gives exp(-kz) for both)."""
    e1, e2 = math.exp(-kz), math.exp(kz - 2.0 * kd)
    den = 1.0 - math.exp(-2.0 * kd)
    return (e1 + e2) / den, (e1 - e2) / den


@numba.njit(**KERNEL_OPTIONS)
def _waves(p, o, t, x, y, z, out):
    """Airy components at one point: adds v to out[0:3] and dv/dt to out[12:15]."""
    n = int(p[o])
    for i in range(n):
        r = o + 1 + WAVE_COLUMNS * i
        a, w, kk, cb, sb, eps, kd = p[r], p[r + 1], p[r + 2], p[r + 3], p[r + 4], p[r + 5], p[r + 6]
        theta = kk * (x * cb + y * sb) - w * t + eps
        c, s = math.cos(theta), math.sin(theta)
        f, g = _wave_factors(kk * z, kd)
        aw, aww = a * w, a * w * w
        out[0] += aw * f * c * cb
        out[1] += aw * f * c * sb
        out[2] -= aw * g * s
        out[12] += aww * f * s * cb
        out[13] += aww * f * s * sb
        out[14] += aww * g * c


@numba.njit(**INLINED)
def _kind_sample(kind, p, o, t, x, y, z, k, c, reuse):
    """One non-wave kind's sample at (x, y, z), t (KIND_SAMPLE floats, before its tide
    factor) into k; c its row of water_point's cache (written unless reuse, read if reuse).
    Returns the array that holds the sample: a uniform current's is the cache row itself
    when reused (no copy)."""
    if kind == UNIFORM and reuse:
        return c
    for i in range(KIND_SAMPLE):
        k[i] = 0.0
    if kind == UNIFORM:
        _uniform(p, o, t, k)
        for i in range(KIND_SAMPLE):
            c[i] = k[i]
    elif kind == POWER_LAW:
        _power_law(p, o, z, k)
    elif kind == LOG_PROFILE:
        _log_profile(p, o, z, k)
    elif kind == TABLE:
        _table(p, o, z, k)
    elif kind == SHEAR:
        _shear(p, o, x, y, k)
    elif kind == EDDY:
        _eddy(p, o, t, x, y, k)
    elif kind == GRID:
        if not reuse:
            it, st, ht = _cell(p, o + 4, int(p[o]), t)
            c[17], c[18], c[19] = it, st, ht
        _grid(p, o, int(c[17]), c[18], c[19], x, y, z, k)
    return k


@numba.njit(**KERNEL_OPTIONS)
def water_point(kinds, p, t, x, y, z, with_waves, out, k, cache):
    """Fill out (WATER_SAMPLE) at NED point (x, y, z) and time t; k: KIND_SAMPLE floats of
    work space. Waves are skipped unless with_waves (the hull's stations take them along the
    hull in one sweep, `waves_on_hull`). cache (kinds, KIND_CACHE), written here: what
    depends on t only, per kind row: a uniform current's sample (0:15), the tide factor and
    its rate (15, 16), a grid's time cell (17:20), which the stations of this evaluation
    read (`station_acceleration`: they share t, so the same numbers, not computed again)."""
    for i in range(WATER_SAMPLE):
        out[i] = 0.0
    for row in range(kinds.shape[0]):
        kind, o, tide = kinds[row, 0], kinds[row, 1], kinds[row, 2]
        if kind == WAVES:
            if with_waves:
                _waves(p, o, t, x, y, z, out)
            continue
        c = cache[row]
        s = _kind_sample(kind, p, o, t, x, y, z, k, c, False)
        f, df = 1.0, 0.0
        if tide >= 0:  # params mean, amplitude, omega, phase
            arg = p[tide + 2] * t + p[tide + 3]
            f = p[tide] + p[tide + 1] * math.cos(arg)
            df = -p[tide + 1] * p[tide + 2] * math.sin(arg)
        c[15], c[16] = f, df
        for i in range(12):
            out[i] += f * s[i]
        for i in range(3):
            out[12 + i] += f * s[12 + i] + df * s[i]
            out[15 + i] += f * s[i]


@numba.njit(**INLINED)
def station_acceleration(kinds, p, t, x, y, z, k, cache, extra_v):
    """The material acceleration Dv/Dt (NED) of everything but the waves at a station
    (x, y, z) of the evaluation whose CB filled cache (`water_point` at time t): the
    arithmetic of water_point then `material_acceleration`, in the same order (the same
    bits), kept in registers rather than an 18-float sample, and a uniform current's
    sample read from the cache, not computed or copied (docs/physics.md, "Fast paths")."""
    v0 = v1 = v2 = 0.0
    g0 = g1 = g2 = g3 = g4 = g5 = g6 = g7 = g8 = 0.0
    d0 = d1 = d2 = 0.0
    for row in range(kinds.shape[0]):
        kind, o = kinds[row, 0], kinds[row, 1]
        if kind == WAVES:
            continue
        c = cache[row]
        s = _kind_sample(kind, p, o, t, x, y, z, k, c, True)
        f, df = c[15], c[16]
        v0 += f * s[0]
        v1 += f * s[1]
        v2 += f * s[2]
        g0 += f * s[3]
        g1 += f * s[4]
        g2 += f * s[5]
        g3 += f * s[6]
        g4 += f * s[7]
        g5 += f * s[8]
        g6 += f * s[9]
        g7 += f * s[10]
        g8 += f * s[11]
        d0 += f * s[12] + df * s[0]
        d1 += f * s[13] + df * s[1]
        d2 += f * s[14] + df * s[2]
    u0, u1, u2 = v0 + extra_v[0], v1 + extra_v[1], v2 + extra_v[2]
    return (d0 + g0 * u0 + g1 * u1 + g2 * u2, d1 + g3 * u0 + g4 * u1 + g5 * u2,
            d2 + g6 * u0 + g7 * u1 + g8 * u2)  # fmt: skip


@numba.njit(**KERNEL_OPTIONS)
def material_acceleration(sample, extra_v, i):
    """Component i of Dv/Dt = dv/dt + G v (G and v of everything but the waves, extra_v a
    uniform velocity added outside the packed field)."""
    acc = sample[12 + i]
    for j in range(3):
        acc += sample[3 + 3 * i + j] * (sample[15 + j] + extra_v[j])
    return acc


@numba.njit(**KERNEL_OPTIONS)
def _body_difference(a0, a1, a2, fa0, fa1, fa2, r):
    """The body FRD components of a material acceleration (a0, a1, a2; NED) less the CB's
    (fa0, fa1, fa2); r the body-to-world rotation (MuJoCo NWU/FLU)."""
    d0 = a0 - fa0
    d1 = -(a1 - fa1)
    d2 = -(a2 - fa2)
    return (r[0] * d0 + r[3] * d1 + r[6] * d2, -(r[1] * d0 + r[4] * d1 + r[7] * d2),
            -(r[2] * d0 + r[5] * d1 + r[8] * d2))  # fmt: skip


@numba.njit(**KERNEL_OPTIONS)
def waves_on_hull(kinds, p, t, x0, y0, z0, ex, ey, ez, stations, finite_depth, out, sums, work):
    """The waves at the CB (x0, y0, z0) and along the hull: adds their v to out[0:3] and their
    dv/dt to out[12:15] (as water_point's `_waves`), puts that dv/dt in sums[9:12] too, and in
    sums[0:9] the station sums sum_j w_j a(x_j) of their dv/dt (NED) with the weights
    w = rho A dx (0:3), (rho A + m_a) dx (3:6) and x (rho A + m_a) dx (6:9), and in
    sums[12:21] their velocity gradient at the CB (row-major, as water_point's out[3:12]);
    station j at
    (x0, y0, z0) + stations[j, 0] (ex, ey, ez). The stations are equally spaced, so along the
    hull a component's complex amplitude e^(-k z) e^(i theta) is multiplied by one fixed
    complex ratio per station: three sines and cosines and three exponentials per component
    (deep water), none per station. finite_depth: some component has k d < inf (its second
    depth term, e^(k z - 2 k d), is then summed too; it is zero in deep water, and without it
    the depth factor is e^(-k z) itself, as `_wave_factors` gives at k d = inf).

    In three passes over the components, with work (WAVE_WORK_ROWS, number of components) rows:
    each component's amplitudes at station 0 and its ratios; then the stations, each one
    sweeping every component (independent lanes in contiguous rows, which LLVM vectorises: a
    component's own recurrence from station to station is a chain of dependent multiplies, so
    one component at a time left the core waiting); then each component's sums weighted into
    sums. Each component's arithmetic is that of a one-component sweep, in the same order."""
    for i in range(21):
        sums[i] = 0.0
    n = stations.shape[0]
    s0 = stations[0, 0] if n > 0 else 0.0
    h = stations[1, 0] - s0 if n > 1 else 0.0
    c_ = 0  # the component's column in work
    for row in range(kinds.shape[0]):
        if kinds[row, 0] != WAVES:
            continue
        o = kinds[row, 1]
        for i in range(int(p[o])):
            r = o + 1 + WAVE_COLUMNS * i
            a, w, kk, cb, sb = p[r], p[r + 1], p[r + 2], p[r + 3], p[r + 4]
            eps, kd = p[r + 5], p[r + 6]
            aw, aww = a * w, a * w * w
            # at the CB
            theta = kk * (x0 * cb + y0 * sb) - w * t + eps
            c, s = math.cos(theta), math.sin(theta)
            if finite_depth:
                f, g = _wave_factors(kk * z0, kd)
            else:
                f = g = math.exp(-kk * z0)
            out[0] += aw * f * c * cb
            out[1] += aw * f * c * sb
            out[2] -= aw * g * s
            sums[9] += aww * f * s * cb
            sums[10] += aww * f * s * sb
            sums[11] += aww * g * c
            # their velocity gradient d v_i / d x_j (row-major): d theta/dx = k cos beta,
            # d theta/dy = k sin beta, d f/dz = -k g, d g/dz = -k f
            awk = aw * kk
            hx, hy, vz = -awk * f * s * cb, -awk * f * s * sb, -awk * g * c
            sums[12] += hx * cb
            sums[13] += hx * sb
            sums[14] += vz * cb
            sums[15] += hy * cb
            sums[16] += hy * sb
            sums[17] += vz * sb
            sums[18] += vz * cb
            sums[19] += vz * sb
            sums[20] += awk * f * s
            if n == 0:
                continue
            # along the hull: z_j = e^(-k z_j) e^(i theta_j) = z_0 rho^j (and the second depth
            # term likewise with its own ratio)
            along = kk * (ex * cb + ey * sb)
            theta0 = theta + s0 * along
            zr, zi = math.cos(theta0), math.sin(theta0)
            cd, sd = math.cos(h * along), math.sin(h * along)
            e1 = math.exp(-kk * (z0 + s0 * ez))
            r1 = math.exp(-kk * h * ez)
            work[0, c_], work[1, c_] = e1 * zr, e1 * zi  # first term at station 0
            work[2, c_], work[3, c_] = r1 * cd, r1 * sd  # its ratio
            if finite_depth:
                e2 = math.exp(kk * (z0 + s0 * ez) - 2.0 * kd)
                work[4, c_], work[5, c_] = e2 * zr, e2 * zi
                work[6, c_], work[7, c_] = cd / r1, sd / r1
            c_ += 1
    if n > 0:
        _station_sums(kinds, p, stations, finite_depth, c_, sums, work)
    for i in range(3):
        out[12 + i] += sums[9 + i]


@numba.njit(**KERNEL_OPTIONS)
def _rotated(ex, ey, ez, w0, w1, w2, tau):
    """The axis e turned by the angular velocity w (NED) for tau seconds (Rodrigues)."""
    rate = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    if rate == 0.0:
        return ex, ey, ez
    n0, n1, n2 = w0 / rate, w1 / rate, w2 / rate
    c, s = math.cos(rate * tau), math.sin(rate * tau)
    d = (n0 * ex + n1 * ey + n2 * ez) * (1.0 - c)
    return (ex * c + (n1 * ez - n2 * ey) * s + n0 * d,
            ey * c + (n2 * ex - n0 * ez) * s + n1 * d,
            ez * c + (n0 * ey - n1 * ex) * s + n2 * d)  # fmt: skip


@numba.njit(**KERNEL_OPTIONS)
def _wave_node(kinds, p, t, x0, y0, z0, ex, ey, ez, stations, finite_depth, sums, work, tmp,
               node):  # fmt: skip
    """waves_on_hull's values (v at the CB, then sums) into node (WAVE_VALUES)."""
    for i in range(18):
        tmp[i] = 0.0
    waves_on_hull(kinds, p, t, x0, y0, z0, ex, ey, ez, stations, finite_depth, tmp, sums, work)
    for i in range(3):
        node[i] = tmp[i]
    for i in range(21):
        node[3 + i] = sums[i]


@numba.njit(**KERNEL_OPTIONS)
def waves_interpolated(kinds, p, t, period, tolerance, x0, y0, z0, ex, ey, ez, v_ned, w_ned,
                       stations, finite_depth, out, sums, work, state, tmp):  # fmt: skip
    """waves_on_hull on a coarser time grid (the opt-in `update_period_s`, docs/physics.md):
    the same outputs, from a quadratic in time through three exact evaluations at 0, T/2 and
    T along the path the hull would follow at its present velocity v_ned and angular
    velocity w_ned (NED), made at an update. An update is made when t leaves [t_u, t_u + T]
    or a station has strayed more than tolerance (m) from that path (a reset, a
    manoeuvre): then the first node is this evaluation's own exact result. state
    (WAVE_STATE): the update's time (NaN: none yet), path and nodes; tmp: 18 floats."""
    n = stations.shape[0]
    reach = max(abs(stations[0, 0]), abs(stations[n - 1, 0])) if n > 0 else 0.0
    tau = t - state[0]
    fresh = not (0.0 <= tau <= period)  # also when state[0] is NaN
    if not fresh:
        px = state[1] + state[4] * tau
        py = state[2] + state[5] * tau
        pz = state[3] + state[6] * tau
        qx, qy, qz = _rotated(state[7], state[8], state[9], state[10], state[11], state[12],
                              tau)  # fmt: skip
        stray = math.sqrt((x0 - px) ** 2 + (y0 - py) ** 2 + (z0 - pz) ** 2) + reach * math.sqrt(
            (ex - qx) ** 2 + (ey - qy) ** 2 + (ez - qz) ** 2)
        fresh = stray > tolerance
    if fresh:
        tau = 0.0
        state[0], state[1], state[2], state[3] = t, x0, y0, z0
        state[4], state[5], state[6] = v_ned[0], v_ned[1], v_ned[2]
        state[7], state[8], state[9] = ex, ey, ez
        state[10], state[11], state[12] = w_ned[0], w_ned[1], w_ned[2]
        for node in range(3):
            dt = 0.5 * period * node
            qx, qy, qz = _rotated(ex, ey, ez, w_ned[0], w_ned[1], w_ned[2], dt)
            first = 13 + WAVE_VALUES * node
            _wave_node(kinds, p, t + dt, x0 + v_ned[0] * dt, y0 + v_ned[1] * dt,
                       z0 + v_ned[2] * dt, qx, qy, qz, stations, finite_depth, sums, work,
                       tmp, state[first:first + WAVE_VALUES])  # fmt: skip
    # Lagrange's quadratic through s = 0, 1/2, 1
    s = tau / period
    l0, l1, l2 = (2.0 * s - 1.0) * (s - 1.0), 4.0 * s * (1.0 - s), s * (2.0 * s - 1.0)
    a, b, c = 13, 13 + WAVE_VALUES, 13 + 2 * WAVE_VALUES
    for i in range(3):
        out[i] += l0 * state[a + i] + l1 * state[b + i] + l2 * state[c + i]
    for i in range(21):
        sums[i] = l0 * state[a + 3 + i] + l1 * state[b + 3 + i] + l2 * state[c + 3 + i]
    for i in range(3):
        out[12 + i] += sums[9 + i]


@numba.njit(**KERNEL_OPTIONS)
def _station_sums(kinds, p, stations, finite_depth, nc, sums, work):
    """waves_on_hull's second and third passes (its nc components' rows filled)."""
    n = stations.shape[0]
    terms = 2 if finite_depth else 1
    for term in range(terms):
        # one depth term's station sums: rows 8 + 6 term .. (real, imaginary) x 3 weights
        ar, ai, pr, pi = work[4 * term], work[4 * term + 1], work[4 * term + 2], work[4 * term + 3]
        q = 8 + 6 * term
        sa_r, sa_i, st_r, st_i = work[q], work[q + 1], work[q + 2], work[q + 3]
        sx_r, sx_i = work[q + 4], work[q + 5]
        for c in range(nc):
            sa_r[c] = sa_i[c] = st_r[c] = st_i[c] = sx_r[c] = sx_i[c] = 0.0
        for j in range(n):
            x, wa, wt = stations[j, 0], stations[j, 1], stations[j, 2]
            xw = x * wt
            for c in range(nc):
                zr, zi = ar[c], ai[c]
                sa_r[c] += wa * zr
                sa_i[c] += wa * zi
                st_r[c] += wt * zr
                st_i[c] += wt * zi
                sx_r[c] += xw * zr
                sx_i[c] += xw * zi
                ar[c] = zr * pr[c] - zi * pi[c]
                ai[c] = zi * pr[c] + zr * pi[c]
    c_ = 0
    for row in range(kinds.shape[0]):
        if kinds[row, 0] != WAVES:
            continue
        o = kinds[row, 1]
        for i in range(int(p[o])):
            r = o + 1 + WAVE_COLUMNS * i
            a, w, cb, sb, kd = p[r], p[r + 1], p[r + 3], p[r + 4], p[r + 6]
            aww = a * w * w
            sa_r, sa_i, st_r, st_i = work[8, c_], work[9, c_], work[10, c_], work[11, c_]
            sx_r, sx_i = work[12, c_], work[13, c_]
            if finite_depth:
                den = 1.0 - math.exp(-2.0 * kd)
                ta_r, ta_i, tt_r, tt_i = work[14, c_], work[15, c_], work[16, c_], work[17, c_]
                tx_r, tx_i = work[18, c_], work[19, c_]
                # cosh-like (e1 + e2) with sin for the horizontal, sinh-like (e1 - e2) with
                # cos for the vertical
                fa, ga = (sa_i + ta_i) / den, (sa_r - ta_r) / den
                ft, gt = (st_i + tt_i) / den, (st_r - tt_r) / den
                fx, gx = (sx_i + tx_i) / den, (sx_r - tx_r) / den
            else:
                fa, ga, ft, gt, fx, gx = sa_i, sa_r, st_i, st_r, sx_i, sx_r
            sums[0] += aww * fa * cb
            sums[1] += aww * fa * sb
            sums[2] += aww * ga
            sums[3] += aww * ft * cb
            sums[4] += aww * ft * sb
            sums[5] += aww * gt
            sums[6] += aww * fx * cb
            sums[7] += aww * fx * sb
            sums[8] += aww * gx
            c_ += 1


def wave_components(kinds: np.ndarray, params: np.ndarray) -> int:
    """How many wave components a packed field (kinds, params) has: the columns of the work
    rows `waves_on_hull` needs."""
    return sum(int(params[offset]) for kind, offset, _ in kinds.tolist() if kind == WAVES)


@numba.njit(cache=True, fastmath=False)  # allocates its work space: reference counted
def water_sample(kinds, p, t, position, extra_v, extra_a, out):
    """The water at one NED position, waves included (the Python side's evaluation):
    out[0:18] as water_point with the uniform extra added, out[18:21] Dv/Dt."""
    k = np.empty(KIND_SAMPLE)
    cache = np.empty((kinds.shape[0], KIND_CACHE))
    water_point(kinds, p, t, position[0], position[1], position[2], True, out, k, cache)
    for i in range(3):
        out[18 + i] = material_acceleration(out, extra_v, i) + extra_a[i]
        out[i] += extra_v[i]
        out[15 + i] += extra_v[i]
        out[12 + i] += extra_a[i]


@numba.njit(**KERNEL_OPTIONS)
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


@numba.njit(**KERNEL_OPTIONS)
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
        # the MAX_FACTORS (4) factors written out, multiplied in the same order (unused ones
        # index basis[0] = 1): a loop over factors.shape[1], unknown when compiled, was not
        # unrolled, and this product is most of the wrench's time
        term = (value[i] * basis[factors[i, 0]] * basis[factors[i, 1]] * basis[factors[i, 2]]
                * basis[factors[i, 3]])  # fmt: skip
        out[axis[i]] += term


@numba.njit(**INLINED)
def apply_layer(
    t,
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
    kinds,
    params,
    plan,
    stations,
    vc_ned,
    ac_ned,
    scalars,
    extra_frd,
    nu_r,
    wrench,
    scratch,
    strip_acc,
    yaw_rows,
    wave_work,
    kind_cache,
):
    """One evaluation of the layer at time t; writes qfrc (free-joint part) and d.M; fills
    nu_r, wrench. The water: the packed field (kinds, params) plus a uniform vc_ned, ac_ned
    (a Gauss-Markov current, evaluated in Python); plan (`water_plan`) says which parts the
    water needs (FULL_PLAN evaluates all, to the same result: to the bit but for an affine
    field, within rounding). scalars (SCALARS_SIZE) = [displaced mass (kg), buoyancy (N),
    the waves' update period (s; 0: exact at every evaluation), its path tolerance (m)];
    stations (n, 3): x forward of the CB, axial weight rho A dx, transverse weight
    (rho A + m_a) dx, equally spaced; scratch (SCRATCH_SIZE) and strip_acc (n, 3): work
    space (no allocation here: the compiled callback runs it four times an RK4 step);
    yaw_rows (n, 3): the synthetic wave yaw moment's components (amplitude N m, angular
    frequency rad/s, phase rad; `disturbances.WaveSampler`), sum a sin(w t + phi) written to
    extra_frd[5] (none: extra_frd is the caller's); wave_work (WAVE_WORK_ROWS, number of wave
    components): `waves_on_hull`'s work space; kind_cache (kinds, KIND_CACHE): `water_point`'s
    (filled at the CB, read at the stations)."""
    displaced_mass, buoyancy = scalars[0], scalars[1]
    if yaw_rows.shape[0] > 0:
        # a function of t alone: RK4's two midpoint evaluations share it
        if scratch[YAW_TIME] != t:
            moment = 0.0
            for i in range(yaw_rows.shape[0]):
                moment += yaw_rows[i, 0] * math.sin(yaw_rows[i, 1] * t + yaw_rows[i, 2])
            scratch[YAW_TIME], scratch[YAW_TIME + 1] = t, moment
        extra_frd[5] = scratch[YAW_TIME + 1]
    # MuJoCo world NWU / body FLU -> NED / FRD is diag(1, -1, -1) in both frames.
    r = xmat
    px, py, pz = qpos[0], -qpos[1], -qpos[2]  # the body origin (the CB), NED
    sample, work = scratch[48:66], scratch[66:81]
    waves, varies = plan[HAS_WAVES] != 0, plan[FIELD_VARIES] != 0
    if plan[STEADY] == 0 or scratch[STEADY_KEPT] == 0.0:
        water_point(kinds, params, t, px, py, pz, False, sample, work, kind_cache)
        scratch[STEADY_KEPT] = plan[STEADY]  # nothing else writes a steady water's sample
    # the material acceleration of everything but the waves, at the CB
    fa0 = material_acceleration(sample, vc_ned, 0)
    fa1 = material_acceleration(sample, vc_ned, 1)
    fa2 = material_acceleration(sample, vc_ned, 2)
    ex, ey, ez = r[0], -r[3], -r[6]  # the body's x axis in NED
    sums = scratch[101:122]
    if waves and scalars[2] > 0.0:
        # qvel: the world (NWU) velocity of the body origin and the body (FLU) angular
        # velocity; the path is predicted in NED
        v_ned = scratch[WAVE_TIME + WAVE_STATE:WAVE_TIME + WAVE_STATE + 6]
        v_ned[0], v_ned[1], v_ned[2] = qvel[0], -qvel[1], -qvel[2]
        wb0, wb1, wb2 = qvel[3], qvel[4], qvel[5]
        v_ned[3] = r[0] * wb0 + r[1] * wb1 + r[2] * wb2
        v_ned[4] = -(r[3] * wb0 + r[4] * wb1 + r[5] * wb2)
        v_ned[5] = -(r[6] * wb0 + r[7] * wb1 + r[8] * wb2)
        waves_interpolated(kinds, params, t, scalars[2], scalars[3], px, py, pz, ex, ey, ez,
                           v_ned[0:3], v_ned[3:6], stations, plan[FINITE_DEPTH] != 0, sample,
                           sums, wave_work, scratch[WAVE_TIME:WAVE_TIME + WAVE_STATE],
                           scratch[WAVE_TIME + WAVE_STATE + 6:SCRATCH_SIZE])  # fmt: skip
    elif waves:
        waves_on_hull(kinds, params, t, px, py, pz, ex, ey, ez, stations,
                      plan[FINITE_DEPTH] != 0, sample, sums, wave_work)  # fmt: skip
    vw0 = sample[0] + vc_ned[0]
    vw1 = sample[1] + vc_ned[1]
    vw2 = sample[2] + vc_ned[2]
    an0 = material_acceleration(sample, vc_ned, 0) + ac_ned[0]
    an1 = material_acceleration(sample, vc_ned, 1) + ac_ned[1]
    an2 = material_acceleration(sample, vc_ned, 2) + ac_ned[2]
    if waves:
        # the waves' part of Dv/Dt at the CB: (G_waves v + G_rest v_waves), v the whole
        # water's velocity. Left out, the hull that rides the orbit meets dv/dt along its
        # path, whose mean is the steady k (a w)^2 e^(-2 k z) downward (docs/physics.md,
        # "The waves' mean pull"); uniform along a level hull, so not in the strips.
        for i in range(3):
            c = 0.0
            for j in range(3):
                c += sums[12 + 3 * i + j] * (sample[j] + vc_ned[j])
                c += sample[3 + 3 * i + j] * (sample[j] - sample[15 + j])
            if i == 0:
                an0 += c
            elif i == 1:
                an1 += c
            else:
                an2 += c
    # half the vorticity, the water's rotation rate (NED)
    g = sample[3:12]
    o0 = 0.5 * (g[7] - g[5])
    o1 = 0.5 * (g[2] - g[6])
    o2 = 0.5 * (g[3] - g[1])
    vb0 = r[0] * qvel[0] + r[3] * qvel[1] + r[6] * qvel[2]
    vb1 = r[1] * qvel[0] + r[4] * qvel[1] + r[7] * qvel[2]
    vb2 = r[2] * qvel[0] + r[5] * qvel[1] + r[8] * qvel[2]
    cw0, cw1, cw2 = vw0, -vw1, -vw2  # water velocity in the MuJoCo world
    cb0 = r[0] * cw0 + r[3] * cw1 + r[6] * cw2
    cb1 = r[1] * cw0 + r[4] * cw1 + r[7] * cw2
    cb2 = r[2] * cw0 + r[5] * cw1 + r[8] * cw2
    aw0, aw1, aw2 = an0, -an1, -an2
    ab0 = r[0] * aw0 + r[3] * aw1 + r[6] * aw2
    ab1 = r[1] * aw0 + r[4] * aw1 + r[7] * aw2
    ab2 = r[2] * aw0 + r[5] * aw1 + r[8] * aw2
    ow0, ow1, ow2 = o0, -o1, -o2
    ob0 = r[0] * ow0 + r[3] * ow1 + r[6] * ow2
    ob1 = r[1] * ow0 + r[4] * ow1 + r[7] * ow2
    ob2 = r[2] * ow0 + r[5] * ow1 + r[8] * ow2
    w0, w1, w2 = qvel[3], qvel[4], qvel[5]
    nu_r[0] = vb0 - cb0
    nu_r[1] = -(vb1 - cb1)
    nu_r[2] = -(vb2 - cb2)
    nu_r[3] = w0 - ob0
    nu_r[4] = -(w1 - ob1)
    nu_r[5] = -(w2 - ob2)
    wrench_kernel(nu_r, qpos[rudder_qpos], qpos[stern_qpos], axis, factors, value, basis, wrench)
    # Strip theory along the hull for the part of the water's acceleration that is not
    # uniform (the uniform part is the exact M_A and displaced-mass terms below): at station
    # x the section feels rho A (axial) and rho A + m_a (across) times (a(x) - a(CB)). A
    # field without gradients has the same acceleration at every station (no term), so only
    # a varying field is evaluated station by station (an affine one at one point); the waves
    # come as station sums.
    strip = scratch[81:87]
    for i in range(6):
        strip[i] = 0.0
    ns = stations.shape[0]
    if ns > 0 and varies and plan[AFFINE] != 0:
        # v and dv/dt affine in space, G constant: a(x) - a(CB) = x (a(CB + e) - a(CB))
        a0, a1, a2 = station_acceleration(kinds, params, t, px + ex, py + ey, pz + ez, work,
                                          kind_cache, vc_ned)  # fmt: skip
        b0, b1, b2 = _body_difference(a0, a1, a2, fa0, fa1, fa2, r)
        wax = wtx = wtxx = 0.0
        for j in range(ns):
            x, wa, wt = stations[j, 0], stations[j, 1], stations[j, 2]
            wax += wa * x
            wtx += wt * x
            wtxx += x * wt * x
        strip[0] += wax * b0
        strip[1] += wtx * b1
        strip[2] += wtx * b2
        strip[4] -= wtxx * b2
        strip[5] += wtxx * b1
    elif ns > 0 and varies and scratch[RULE] > 0 and _rule_applies(
        kinds, params, scratch, px, py, pz, ex, ey, ez
    ):
        # smooth on the hull's scale: the reduced rule's nodes stand for the stations
        for j in range(int(scratch[RULE])):
            row = RULE_ROWS + 4 * j
            x = scratch[row]
            a0, a1, a2 = station_acceleration(kinds, params, t, px + x * ex, py + x * ey,
                                              pz + x * ez, work, kind_cache, vc_ned)  # fmt: skip
            b0, b1, b2 = _body_difference(a0, a1, a2, fa0, fa1, fa2, r)
            wa, wt, wx = scratch[row + 1], scratch[row + 2], scratch[row + 3]
            strip[0] += wa * b0
            strip[1] += wt * b1
            strip[2] += wt * b2
            strip[4] -= wx * b2
            strip[5] += wx * b1
    elif ns > 0 and varies:
        for j in range(ns):
            x = stations[j, 0]
            a0, a1, a2 = station_acceleration(kinds, params, t, px + x * ex, py + x * ey,
                                              pz + x * ez, work, kind_cache, vc_ned)  # fmt: skip
            strip_acc[j, 0], strip_acc[j, 1], strip_acc[j, 2] = a0, a1, a2
        for j in range(ns):
            d0 = strip_acc[j, 0] - fa0
            d1 = -(strip_acc[j, 1] - fa1)
            d2 = -(strip_acc[j, 2] - fa2)
            # body FRD components of the difference
            b0 = r[0] * d0 + r[3] * d1 + r[6] * d2
            b1 = -(r[1] * d0 + r[4] * d1 + r[7] * d2)
            b2 = -(r[2] * d0 + r[5] * d1 + r[8] * d2)
            x, wa, wt = stations[j, 0], stations[j, 1], stations[j, 2]
            strip[0] += wa * b0
            strip[1] += wt * b1
            strip[2] += wt * b2
            strip[4] -= x * wt * b2
            strip[5] += x * wt * b1
    if ns > 0 and waves:
        # sum_j w_j (a(x_j) - a(CB)) = (station sum) - a(CB) sum_j w_j, per weight
        wa_sum = wt_sum = wx_sum = 0.0
        for j in range(ns):
            wa_sum += stations[j, 1]
            wt_sum += stations[j, 2]
            wx_sum += stations[j, 0] * stations[j, 2]
        for which in range(3):
            weight = wa_sum if which == 0 else (wt_sum if which == 1 else wx_sum)
            d0 = sums[3 * which] - weight * sums[9]
            d1 = -(sums[3 * which + 1] - weight * sums[10])
            d2 = -(sums[3 * which + 2] - weight * sums[11])
            b0 = r[0] * d0 + r[3] * d1 + r[6] * d2
            b1 = -(r[1] * d0 + r[4] * d1 + r[7] * d2)
            b2 = -(r[2] * d0 + r[5] * d1 + r[8] * d2)
            if which == 0:
                strip[0] += b0
            elif which == 1:
                strip[1] += b1
                strip[2] += b2
            else:
                strip[4] -= b2
                strip[5] += b1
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
        f[i] = sign * (wrench[i] + extra_frd[i] + strip[i])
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
def float_array_at(typingctx, address):
    """A float64 pointer at an address (int64), for numba.carray in compiled code (the
    callback's, the run's and the vector env's kernels read MuJoCo's arrays this way)."""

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


@intrinsic
def _no_layer_error(typingctx):
    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(ir.VoidType(), [cgutils.voidptr_t], var_arg=True)
        function = cgutils.get_or_insert_function(builder.module, fnty, ERROR_SYMBOL)
        message = context.insert_const_string(builder.module, NO_LAYER_MESSAGE)
        builder.call(function, [builder.bitcast(message, cgutils.voidptr_t)])
        return context.get_dummy_value()

    return types.void(), codegen


def build_passive():
    """Compile (or load from numba's cache) the passive callback, a numba cfunc. Use
    `native_callback.native_callback()`, which binds the external symbols first: unbound,
    they fail at link time. An MjData without a row whose model has a row for another MjData
    is an error (mju_error, NO_LAYER_MESSAGE); any other model's MjData gets no water."""

    @numba.cfunc(types.void(types.voidptr, types.voidptr), nopython=True, cache=True)
    def passive(m, d):
        table = numba.carray(_int_array_at(_table_address()), (MAX_LAYERS, len(FIELDS)))
        key = _address_of(d)
        for row in range(MAX_LAYERS):
            t = table[row]
            if t[DATA] != key:
                continue
            n, ns = t[NTERMS], t[NSTATIONS]
            apply_layer(
                numba.carray(float_array_at(key + t[TIME_OFFSET]), 1)[0],  # mjData.time
                numba.carray(float_array_at(t[XMAT]), 9),
                numba.carray(float_array_at(t[QVEL]), t[NV]),
                numba.carray(float_array_at(t[QPOS]), t[NQ]),
                t[RUDDER_QPOS],
                t[STERN_QPOS],
                numba.carray(float_array_at(t[MASS_MATRIX]), t[NM]),
                numba.carray(_int_array_at(t[M_INDEX]), (6, 6)),
                numba.carray(float_array_at(t[QFRC]), t[NV]),
                numba.carray(_int_array_at(t[AXIS]), n),
                numba.carray(_int_array_at(t[FACTORS]), (n, MAX_FACTORS)),
                numba.carray(float_array_at(t[VALUE]), n),
                numba.carray(float_array_at(t[BASIS]), t[NBASIS]),
                numba.carray(float_array_at(t[MA_MJ]), (6, 6)),
                numba.carray(_int_array_at(t[KINDS]), (t[NKINDS], 3)),
                numba.carray(float_array_at(t[PARAMS]), t[NPARAMS]),
                numba.carray(_int_array_at(t[PLAN]), PLAN_SIZE),
                numba.carray(float_array_at(t[STATIONS]), (ns, 3)),
                numba.carray(float_array_at(t[VC]), 3),
                numba.carray(float_array_at(t[AC]), 3),
                numba.carray(float_array_at(t[SCALARS]), SCALARS_SIZE),
                numba.carray(float_array_at(t[EXTRA]), 6),
                numba.carray(float_array_at(t[NU_R]), 6),
                numba.carray(float_array_at(t[WRENCH]), 6),
                numba.carray(float_array_at(t[SCRATCH]), SCRATCH_SIZE),
                numba.carray(float_array_at(t[STRIP]), (ns, 3)),
                numba.carray(float_array_at(t[YAW]), (t[NYAW], 3)),
                numba.carray(float_array_at(t[WAVE_WORK]), (WAVE_WORK_ROWS, t[NWAVE])),
                numba.carray(float_array_at(t[KIND_CACHE_]), (t[NKINDS], KIND_CACHE)),
            )
            _mj_factor_m(m, d)
            return
        model = _address_of(m)
        for row in range(MAX_LAYERS):
            if table[row, DATA] != 0 and table[row, MODEL] == model:
                _no_layer_error()  # raises through MuJoCo: does not return to here
                return

    return passive

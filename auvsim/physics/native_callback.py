"""MuJoCo's passive callback as compiled code, called by MuJoCo with no Python in between.

Entering Python from MuJoCo's callback, finding the layer and unboxing the kernel's 20
arguments cost more than the hydrodynamics themselves (benchmarks/bench_physics.py). A layer
whose inputs do not change from Python during a step (any packed water; no disturbance
callback but the synthetic wave yaw moment, which the kernel evaluates itself) can instead be
served by a numba cfunc that MuJoCo calls directly (`layer_kernel.build_passive`): it finds the
layer's arrays in this module's process-wide table of addresses, keyed by the MjData's
address, runs the same kernel as the Python path and refactors the mass matrix with MuJoCo's
own mj_factorM. Asked to step an MjData that has no
row while its model has one (a fresh MjData of a layered model, e.g. through mujoco.rollout),
it calls MuJoCo's mju_error, which the Python bindings raise as mujoco.FatalError: a silently
sinking hull would be worse.

The table holds raw addresses, so whoever writes a row must keep the arrays alive until the
row is cleared: the dispatcher holds the layer, and the layer holds its arrays and its MjData.
"""

import ctypes
import glob
import os
import threading

import llvmlite.binding
import mujoco
import numpy as np

from auvsim.physics import layer_kernel as k

_TABLE = np.zeros((k.MAX_LAYERS, len(k.FIELDS)), dtype=np.int64)  # never reallocated
_lock = threading.Lock()
_compiled: list = []  # [(cfunc, ctypes function pointer)] once built, [None] if unavailable


def mujoco_function_address(name: str) -> int | None:
    """Address of MuJoCo's C function `name` in the shared library the Python bindings load,
    or None."""
    pattern = os.path.join(os.path.dirname(mujoco.__file__), "libmujoco*")
    for path in sorted(glob.glob(pattern)):
        try:
            return ctypes.cast(getattr(ctypes.CDLL(path), name), ctypes.c_void_p).value
        except (OSError, AttributeError):
            continue
    return None


def native_callback():
    """The compiled passive callback (a ctypes function pointer for mujoco.set_mjcb_passive),
    built on first use (compiled once, about a second, then loaded from numba's cache), or
    None where MuJoCo's shared library cannot be found."""
    with _lock:
        if not _compiled:
            factor_m = mujoco_function_address(k.FACTOR_SYMBOL)
            error = mujoco_function_address(k.ERROR_SYMBOL)
            if factor_m is None or error is None:
                _compiled.append(None)
            else:
                llvmlite.binding.add_symbol(k.FACTOR_SYMBOL, factor_m)
                llvmlite.binding.add_symbol(k.ERROR_SYMBOL, error)
                llvmlite.binding.add_symbol(k.TABLE_SYMBOL, int(_TABLE.ctypes.data))
                cfunc = k.build_passive()
                _compiled.append((cfunc, cfunc.ctypes))
        entry = _compiled[0]
    return None if entry is None else entry[1]


CHUNK_DOUBLES = 32
MAX_TIME_OFFSET = 1 << 23  # bytes; mjData.time sits about 157 kB in (MuJoCo 4.0.1)


_time_offset: list[int] = []


def time_offset(data: mujoco.MjData) -> int:
    """Byte offset of mjData.time in the C struct, found once per process: the Python bindings
    expose the struct's address but not its layout, which moves between MuJoCo versions.

    With a first probe value in `data.time`, the struct is read forward in chunks of
    CHUNK_DOUBLES doubles until a chunk holds that value; each such place is confirmed with
    two more probes. So the search reads at most a chunk (256 bytes) past the field, and mjData
    has more than that after `time` (energy, then its many array pointers): reading whole
    4 kB pages ran past the end of the struct's memory in some processes (a segfault)."""
    with _lock:
        if not _time_offset:
            saved = data.time
            first, *others = (0.123456789012345, 98765.4321, -3.25e-7)
            found = None
            try:
                data.time = first
                for start in range(0, MAX_TIME_OFFSET // 8, CHUNK_DOUBLES):
                    chunk = _doubles(data._address + 8 * start, CHUNK_DOUBLES)
                    for i in np.flatnonzero(chunk == first).tolist():
                        if _holds_time(data, 8 * (start + i), others):
                            found = 8 * (start + i)
                            break
                        data.time = first
                    if found is not None:
                        break
            finally:
                data.time = saved
            if found is None:
                raise RuntimeError("mjData.time not found in the MjData struct")
            _time_offset.append(found)
        return _time_offset[0]


def _doubles(address: int, n: int) -> np.ndarray:
    return np.frombuffer((ctypes.c_double * n).from_address(address), dtype=np.float64)


def _holds_time(data: mujoco.MjData, offset: int, probes: list[float]) -> bool:
    """Every probe written to data.time appears at `offset` (bytes into the struct)."""
    for probe in probes:
        data.time = probe
        if _doubles(data._address + offset, 1)[0] != probe:
            return False
    return True


def _address(array: np.ndarray, dtype: type, shape: tuple[int, ...]) -> int:
    if array.dtype != dtype or array.shape != shape or not array.flags.c_contiguous:
        raise ValueError(f"native callback: expected a contiguous {dtype} array of {shape}")
    return int(array.ctypes.data)


def register(data_address: int, model_address: int, time_offset: int, args: tuple) -> bool:
    """Give MjData `data_address` (of MjModel `model_address`) a row for the kernel's argument
    tuple `args` (the Python path's, same order, time excluded: the callback reads
    mjData.time at `time_offset` bytes from the MjData's address); False if the table is
    full. The key is written last, so the callback never sees half a row."""
    (xmat, qvel, qpos, rudder_qpos, stern_qpos, mass_matrix, m_index, qfrc, axis, factors,
     value, basis, ma_mj, kinds, params, plan, stations, vc, ac, scalars, extra, nu_r, wrench,
     scratch, strip, yaw, wave_work, kind_cache) = args  # fmt: skip
    n, ns = len(axis), len(stations)
    row = np.zeros(len(k.FIELDS), dtype=np.int64)
    row[k.MODEL] = model_address
    row[k.TIME_OFFSET] = time_offset
    row[k.XMAT] = _address(xmat, np.float64, (9,))
    row[k.QVEL], row[k.NV] = _address(qvel, np.float64, qvel.shape), len(qvel)
    row[k.QPOS], row[k.NQ] = _address(qpos, np.float64, qpos.shape), len(qpos)
    row[k.RUDDER_QPOS], row[k.STERN_QPOS] = rudder_qpos, stern_qpos
    row[k.MASS_MATRIX] = _address(mass_matrix, np.float64, mass_matrix.shape)
    row[k.NM] = len(mass_matrix)
    row[k.M_INDEX] = _address(m_index, np.int64, (6, 6))
    row[k.QFRC] = _address(qfrc, np.float64, qvel.shape)
    row[k.AXIS], row[k.NTERMS] = _address(axis, np.int64, (n,)), n
    row[k.FACTORS] = _address(factors, np.int64, (n, k.MAX_FACTORS))
    row[k.VALUE] = _address(value, np.float64, (n,))
    row[k.BASIS], row[k.NBASIS] = _address(basis, np.float64, basis.shape), len(basis)
    row[k.MA_MJ] = _address(ma_mj, np.float64, (6, 6))
    row[k.KINDS], row[k.NKINDS] = _address(kinds, np.int64, (len(kinds), 3)), len(kinds)
    row[k.PARAMS], row[k.NPARAMS] = _address(params, np.float64, params.shape), len(params)
    row[k.PLAN] = _address(plan, np.int64, (k.PLAN_SIZE,))
    row[k.STATIONS], row[k.NSTATIONS] = _address(stations, np.float64, (ns, 3)), ns
    row[k.VC], row[k.AC] = _address(vc, np.float64, (3,)), _address(ac, np.float64, (3,))
    row[k.SCALARS] = _address(scalars, np.float64, (k.SCALARS_SIZE,))
    row[k.EXTRA] = _address(extra, np.float64, (6,))
    row[k.NU_R] = _address(nu_r, np.float64, (6,))
    row[k.WRENCH] = _address(wrench, np.float64, (6,))
    row[k.SCRATCH] = _address(scratch, np.float64, (k.SCRATCH_SIZE,))
    row[k.STRIP] = _address(strip, np.float64, (ns, 3))
    row[k.YAW], row[k.NYAW] = _address(yaw, np.float64, (len(yaw), 3)), len(yaw)
    nwave = wave_work.shape[1]
    row[k.WAVE_WORK] = _address(wave_work, np.float64, (k.WAVE_WORK_ROWS, nwave))
    row[k.NWAVE] = nwave
    row[k.KIND_CACHE_] = _address(kind_cache, np.float64, (len(kinds), k.KIND_CACHE))
    with _lock:
        free = np.flatnonzero(_TABLE[:, k.DATA] == 0)
        if len(free) == 0:
            return False
        i = free[0]
        _TABLE[i, 1:] = row[1:]
        _TABLE[i, k.DATA] = data_address
    return True


def registered(data_addresses: np.ndarray) -> np.ndarray:
    """Whether each MjData address has a row (the compiled callback serves it)."""
    with _lock:
        return np.isin(data_addresses, _TABLE[:, k.DATA])


def unregister(data_address: int) -> None:
    """Clear MjData `data_address`'s row (the key first)."""
    with _lock:
        for i in np.flatnonzero(_TABLE[:, k.DATA] == data_address):
            _TABLE[i, k.DATA] = 0

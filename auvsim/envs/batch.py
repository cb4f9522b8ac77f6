"""Many vehicles' physics at once, in compiled code, each MjData served by the compiled
hydrodynamic callback (auvsim.physics.native_callback), and a guard that refuses any MjData it
does not serve.

Two paths:
- `step_batch`: each vehicle its own MjModel and MjData (so each its own plant, current and
  layer), one control period of servo set points each, stepped by MuJoCo's mj_step from a
  numba function that holds no GIL, the vehicles split over threads. It runs exactly the
  physics of `Simulation.advance` (same mj_step, same set points), so the same bits.
- `rollout`: mujoco.rollout with the guard. Rollout reuses one MjData a thread for every
  trajectory it is given, so every trajectory gets the layer of the MjData that runs it: it
  fits identical vehicles in identical water (the benchmark's bare physics), not a batch of
  randomised ones.
Without the guard, an MjData with no layer steps silently as a bare hull: heavier than the
water it displaces, it sinks.
"""

import itertools
from collections.abc import Callable, Sequence
from concurrent.futures import Future, ThreadPoolExecutor

import mujoco
import mujoco.rollout
import numba
import numpy as np

from auvsim.errors import AuvsimError
from auvsim.physics import native_callback
from auvsim.physics.layer_kernel import float_array_at
from auvsim.sim.stepping import bind_mj_step, mj_step_at


class NoLayerError(AuvsimError, RuntimeError):
    """A batch was asked to step an MjData that the compiled hydrodynamic callback does not
    serve: it would simulate a hull with no water around it."""


def require_layers(data: Sequence[mujoco.MjData]) -> np.ndarray:
    """Raise NoLayerError unless the compiled callback is MuJoCo's passive callback and serves
    every MjData given (its hydrodynamic layer installed and served natively); returns their
    addresses."""
    return require_served(np.array([d._address for d in data], dtype=np.int64))


def require_served(addresses: np.ndarray) -> np.ndarray:
    """require_layers on the MjData addresses (int64) themselves."""
    callback = native_callback.native_callback()
    if callback is None:
        raise NoLayerError("the compiled hydrodynamic callback is not available here")
    missing = np.flatnonzero(~native_callback.registered(addresses))
    if len(missing):
        raise NoLayerError(
            f"MjData {missing.tolist()} have no natively served hydrodynamic layer (install "
            "one: HydrodynamicLayer.install(), with still water or a constant current and no "
            "disturbance callback); stepped, they would be bare hulls sinking"
        )
    if mujoco.get_mjcb_passive() is not callback:
        raise NoLayerError(
            "MuJoCo's passive callback is not the compiled one (a layer that needs Python is "
            "installed beside these): threads cannot run it"
        )
    return addresses


def rollout(
    model: mujoco.MjModel | Sequence[mujoco.MjModel],
    data: Sequence[mujoco.MjData],
    initial_state: np.ndarray,
    control: np.ndarray | None = None,
    **kwargs: object,
) -> tuple[np.ndarray, np.ndarray]:
    """mujoco.rollout.rollout (one MjData a thread) after `require_layers(data)`."""
    require_layers(data)
    return mujoco.rollout.rollout(model, list(data), initial_state, control, **kwargs)


@numba.njit(nogil=True, cache=True)
def _step_chunk(models, datas, ctrls, nu, schedules, columns, lo, hi):  # pragma: no cover
    """Vehicles lo..hi-1: set the servo set points of each physics step, then mj_step."""
    for i in range(lo, hi):
        ctrl = numba.carray(float_array_at(ctrls[i]), nu)
        for k in range(schedules.shape[1]):
            ctrl[columns[0]] = schedules[i, k, 0]
            ctrl[columns[1]] = schedules[i, k, 1]
            mj_step_at(models[i], datas[i])


class BatchStepper:
    """Steps (MjModel, MjData) pairs one control period at a time on `nthread` threads (0: the
    calling thread), each pair's servo columns (rudder, stern plane) taking its schedule's set
    points; other controls (the thrust) stay as set."""

    def __init__(self, columns: tuple[int, int], nthread: int = 2):
        if not bind_mj_step():
            raise NoLayerError("MuJoCo's shared library (mj_step) cannot be found")
        self._columns = np.array(columns, dtype=np.int64)
        self.nthread = nthread
        self._pool = ThreadPoolExecutor(nthread) if nthread > 0 else None

    def run(
        self,
        models: Sequence[mujoco.MjModel],
        data: Sequence[mujoco.MjData],
        schedules: np.ndarray,
    ) -> None:
        """One control period of these pairs on the calling thread: schedules[i, k] =
        (rudder, stern plane) set points of physics step k of pair i. Refuses (NoLayerError)
        if any MjData has no layer served natively."""
        _step_chunk(*self._arguments(models, data, schedules))

    def submit(
        self,
        models: Sequence[mujoco.MjModel],
        data: Sequence[mujoco.MjData],
        schedules: np.ndarray,
    ) -> Future:
        """As run, on one pool thread (the calling thread if nthread is 0). The caller must
        not change MuJoCo's callback (install a layer needing Python) until it is done."""
        return self.submit_kernel(_step_chunk, self._arguments(models, data, schedules))

    def submit_kernel(self, kernel: Callable[..., None], arguments: tuple) -> Future:
        """kernel(*arguments) (a compiled function holding no GIL) on one pool thread, or at
        once on the calling thread if nthread is 0."""
        if self._pool is None:
            done: Future = Future()
            done.set_result(kernel(*arguments))
            return done
        return self._pool.submit(kernel, *arguments)

    def step(
        self,
        models: Sequence[mujoco.MjModel],
        data: Sequence[mujoco.MjData],
        schedules: np.ndarray,
    ) -> None:
        """One control period of every pair, split over the threads; returns when done."""
        bounds = np.linspace(0, len(data), max(1, min(self.nthread, len(data))) + 1)
        parts = [(int(a), int(b)) for a, b in itertools.pairwise(bounds.round())]
        if len(parts) == 1:  # one pair: handing it to a thread costs more than it gives
            self.run(models, data, schedules)
            return
        futures = [self.submit(models[a:b], data[a:b], schedules[a:b]) for a, b in parts]
        for future in futures:
            future.result()

    def _arguments(
        self,
        models: Sequence[mujoco.MjModel],
        data: Sequence[mujoco.MjData],
        schedules: np.ndarray,
    ) -> tuple:
        n = len(data)
        if len(models) != n or schedules.shape != (n, schedules.shape[1], 2):
            raise ValueError(f"one MjModel and one (substeps, 2) schedule per MjData ({n})")
        datas = require_layers(data)
        nu = int(models[0].nu)
        if any(m.nu != nu for m in models):
            raise ValueError("every model must have the same actuators")
        return (
            np.array([m._address for m in models], dtype=np.int64), datas,
            np.array([d.ctrl.ctypes.data for d in data], dtype=np.int64), nu,
            np.ascontiguousarray(schedules, dtype=np.float64), self._columns, 0, n,
        )  # fmt: skip

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None

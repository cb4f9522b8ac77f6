"""The MuJoCo layer: hydrodynamics applied every physics step through MuJoCo's callbacks.

Inside MuJoCo's passive-force callback (after the position stage, before the acceleration is
solved) it
- adds the body-frame added-mass matrix M_A, mapped to the free joint (J^T M_A J), to the joint
  inertia d.M and refactors it, so added mass is exact, not the previous step's acceleration;
- adds the hydrodynamic wrench of Eqs. 1-6 on the velocity relative to the water; the rest of
  -M_A nudot_r that the mass matrix does not carry (the body frame rotates, so the body-frame
  derivative of nu is J qacc - [omega x v; 0]) together with the current's M_A nudot_c; the
  Froude-Krylov force (displaced mass times the water's acceleration); and buoyancy at the
  centre of buoyancy (the body origin).
MuJoCo keeps the rigid-body terms (mass, Coriolis, gravity at the CG).

MuJoCo's callback is global to the process, so one dispatcher owns it and serves each MjData
registered with it; `HydrodynamicLayer` is a context manager that registers and removes itself.
"""

import sys
import threading
from collections.abc import Callable

import mujoco
import numpy as np

from auvsim import PYTHON_CALLBACK_COMPILED, kernels_cached
from auvsim.errors import InputError
from auvsim.physics import native_callback
from auvsim.physics.coefficients import BASIS, CoefficientSet
from auvsim.physics.currents import CurrentField
from auvsim.physics.disturbances import WaveSampler
from auvsim.physics.frames import S6
from auvsim.physics.hydrodynamics import PackedTerms
from auvsim.physics.layer_kernel import (
    KIND_CACHE,
    NO_LAYER_MESSAGE,
    RULE,
    RULE_ROWS,
    SCALARS_SIZE,
    SCRATCH_SIZE,
    STEADY_KEPT,
    WAVE_TIME,
    WAVE_WORK_ROWS,
    YAW_TIME,
    apply_layer,
    smooth_rule,
    water_plan,
    wave_components,
)  # fmt: skip
from auvsim.physics.water.field import WaterField, WaterSpec

SUPPORTED_INTEGRATORS = {
    mujoco.mjtIntegrator.mjINT_EULER: "euler",
    mujoco.mjtIntegrator.mjINT_IMPLICITFAST: "implicitfast",
    mujoco.mjtIntegrator.mjINT_IMPLICIT: "implicit",
    mujoco.mjtIntegrator.mjINT_RK4: "rk4",
}


# the Python callback's compile note, said once a process
_SAID: list[bool] = []

class _Dispatcher:
    """Owns MuJoCo's process-global passive callback and routes it to registered layers.

    While every registered layer can be served natively (`HydrodynamicLayer.native`), MuJoCo
    calls the compiled callback of `native_callback` directly; otherwise this Python callback,
    which serves every layer through `HydrodynamicLayer.apply`.

    The callback is the process's, not a thread's: layers of two threads at once while any of
    them needs the Python callback are not supported (the other thread's compiled run would
    switch callbacks under it), so that install is refused (docs/physics.md, "Two
    callbacks"). Layers of one thread, or compiled layers of many, are served as before."""

    def __init__(self) -> None:
        self._layers: dict[int, HydrodynamicLayer] = {}
        self._threads: dict[int, int] = {}  # layer key -> the thread that installed it
        self._lock = threading.Lock()

    def register(self, layer: "HydrodynamicLayer") -> None:
        with self._lock:
            key = id(layer.data)
            if key in self._layers:
                raise RuntimeError("this MjData already has a hydrodynamic layer")
            if layer.native and not native_callback.register(
                layer.data._address, layer.model._address,
                native_callback.time_offset(layer.data), layer._args,
            ):
                layer.native = False  # the table is full: this one takes the Python callback
            me = threading.get_ident()
            # a thread that has ended steps nothing: its layers do not count (an attacker's
            # find: a finished worker thread's environment blocked the main thread)
            alive = {t.ident for t in threading.enumerate()}
            others = {t for t in self._threads.values() if t != me and t in alive}
            python = not all(x.native for x in (layer, *self._layers.values()))
            if others and python:
                if layer.native:
                    native_callback.unregister(layer.data._address)
                held = sum(t in others for t in self._threads.values())
                raise RuntimeError(
                    f"{held} hydrodynamic layer(s) are installed by {len(others)} other running "
                    "thread(s) and one needs MuJoCo's Python passive callback (a Gauss-Markov "
                    "current, a Python disturbance, or more layers than the compiled table "
                    "holds): MuJoCo's callback is one for the whole process, so Simulations "
                    "stepped from two threads at once are supported only with compiled layers; "
                    "remove the other thread's layers first (leave its `with layer:` block, "
                    "HydrodynamicLayer.remove, or close its environment), run them one after "
                    "the other, or in separate processes (auvsim.workers)"
                )
            self._layers[key] = layer
            self._threads[key] = me
            self._choose_callback()

    def unregister(self, layer: "HydrodynamicLayer") -> None:
        with self._lock:
            if self._layers.get(id(layer.data)) is layer:
                del self._layers[id(layer.data)]
                del self._threads[id(layer.data)]
                native_callback.unregister(layer.data._address)
            self._choose_callback()

    def _choose_callback(self) -> None:
        if not self._layers:
            mujoco.set_mjcb_passive(None)
        elif all(layer.native for layer in self._layers.values()):
            mujoco.set_mjcb_passive(native_callback.native_callback())
        else:
            mujoco.set_mjcb_passive(self._callback)

    def _callback(self, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        layer = self._layers.get(id(d))
        if layer is not None:
            layer.apply(m, d)
        elif any(other.model is m for other in self._layers.values()):
            raise RuntimeError(NO_LAYER_MESSAGE)  # as the compiled callback's mju_error

    @property
    def active(self) -> int:
        """How many layers are installed."""
        return len(self._layers)


DISPATCHER = _Dispatcher()


def _mass_matrix_index(m: mujoco.MjModel, dofs: range) -> np.ndarray:
    """Index in d.M (CSR lower triangle) of each (i, j >= ... ) entry of the free-joint block."""
    index = np.full((6, 6), -1, dtype=np.int64)
    for a, i in enumerate(dofs):
        start, count = m.M_rowadr[i], m.M_rownnz[i]
        cols = list(m.M_colind[start : start + count])
        for b, j in enumerate(dofs):
            if j <= i:
                if j not in cols:
                    raise InputError(
                        "the hull's free-joint block of the mass matrix is not dense; give the "
                        "hull a centre of gravity offset from its origin"
                    )
                index[a, b] = start + cols.index(j)
    return index


def _check_stations(stations: np.ndarray | None) -> np.ndarray:
    if stations is None:
        return np.zeros((0, 3))
    stations = np.ascontiguousarray(stations, dtype=np.float64)
    if stations.ndim != 2 or stations.shape[1] != 3 or not np.all(np.isfinite(stations)):
        raise InputError(f"stations must be finite (n, 3) rows, got shape {stations.shape}")
    steps = np.diff(stations[:, 0])
    if len(steps) and (np.any(steps <= 0) or np.ptp(steps) > 1e-9 * abs(steps[0])):
        raise InputError("stations must be equally spaced, increasing in x")
    return stations


class HydrodynamicLayer:
    """Hydrodynamics of one vehicle (the body 'hull' with a free joint) in one MjData."""

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        coefficients: CoefficientSet,
        buoyancy_n: float,
        current: WaterField | CurrentField | None = None,
        disturbance: Callable[[float, np.ndarray], None] | None = None,
        hull_body: str = "hull",
        rudder_joint: str = "rudder",
        stern_joint: str = "stern_plane",
        allow_native: bool = True,
        stations: np.ndarray | None = None,
    ):
        """current: the water (a CurrentField is taken as the WaterField of its spec);
        stations: (n, 3) rows (x forward of the CB, rho A dx, (rho A + m_a) dx), equally
        spaced along the hull, for the strip-theory forces of a non-uniform water
        acceleration (None: none; the uniform part is exact without them)."""
        if model.opt.integrator not in SUPPORTED_INTEGRATORS:
            raise InputError(f"integrator {model.opt.integrator} is not supported")
        if not np.allclose(coefficients.added_mass_matrix(), coefficients.added_mass_matrix().T):
            raise InputError("added mass must be symmetric (Y_rdot = N_vdot, Z_qdot = M_wdot, ...)")
        if model.opt.density != 0.0 or model.opt.viscosity != 0.0:
            raise InputError("MuJoCo's own fluid model must be off (density = viscosity = 0)")
        self.model, self.data = model, data
        self.coefficients = coefficients
        self._current, self._disturbance = current, disturbance
        self.extra_wrench = np.zeros(6)
        body = model.body(hull_body)
        jnt = body.jntadr[0]
        if body.jntnum[0] != 1 or model.jnt_type[jnt] != mujoco.mjtJoint.mjJNT_FREE:
            raise InputError(f"body {hull_body!r} must have exactly one free joint")
        dof = model.jnt_dofadr[jnt]
        if dof != 0:
            raise InputError(f"the free joint of {hull_body!r} must be the model's first joint")
        self._xmat = data.xmat[body.id]
        self._m_index = _mass_matrix_index(model, range(dof, dof + 6))
        self._rudder_qpos = int(model.jnt_qposadr[model.joint(rudder_joint).id])
        self._stern_qpos = int(model.jnt_qposadr[model.joint(stern_joint).id])
        packed = PackedTerms(coefficients)
        self._axis, self._factors, self._value = packed.axis, packed.factors, packed.value
        self._basis = np.zeros(len(BASIS))
        self._ma_mj = S6 @ coefficients.added_mass_matrix() @ S6
        g = float(np.linalg.norm(model.opt.gravity))
        self.buoyancy_n = float(buoyancy_n)
        self._displaced_mass = self.buoyancy_n / g if g > 0 else 0.0
        self.stations = _check_stations(stations)
        self._strip = np.zeros((len(self.stations), 3))
        self.nu_r = np.zeros(6)  # last relative velocity, FRD
        self.wrench = np.zeros(6)  # last water wrench, FRD, about the CB
        self._scalars = np.zeros(SCALARS_SIZE)  # filled at install
        self._scratch = np.zeros(SCRATCH_SIZE)
        self.allow_native = allow_native
        self.native = False  # set on install: served by the compiled callback
        self.installed = False

    @property
    def current(self) -> WaterField | CurrentField | None:
        return self._current

    @property
    def water(self) -> WaterField:
        """The water the layer applies (still water if none was given)."""
        c = self._current
        if isinstance(c, WaterField):
            return c
        return WaterField(WaterSpec() if c is None else WaterSpec((c.spec,)))

    @property
    def disturbance(self) -> Callable[[float, np.ndarray], None] | None:
        """Fills an external FRD wrench at time t (called each evaluation)."""
        return self._disturbance

    @current.setter
    def current(self, value: WaterField | CurrentField | None) -> None:
        self._refuse_while_installed("current")
        self._current = value

    @disturbance.setter
    def disturbance(self, value: Callable[[float, np.ndarray], None] | None) -> None:
        self._refuse_while_installed("disturbance")
        self._disturbance = value

    def _refuse_while_installed(self, what: str) -> None:
        # install() decides the callback and binds the arrays: a later change would be ignored
        if self.installed:
            raise RuntimeError(f"remove the layer before changing its {what}")

    def _bind(self) -> None:
        """Take the array views and settings once: attribute look-ups and MjData view
        creation cost more than the kernel itself at this size (mujoco-notes)."""
        d, water = self.data, self.water
        self._water = water  # keeps the packed arrays alive for the native table
        period, tolerance = water.wave_update
        self._scalars[:] = self._displaced_mass, self.buoyancy_n, period, tolerance
        self._plan = water_plan(water.kinds, water.params)  # what this water needs evaluated
        self._update = water.update if water.needs_python else None
        # the synthetic wave yaw moment is evaluated in the kernel; any other disturbance is
        # Python, called before each evaluation
        compiled = isinstance(self.disturbance, WaveSampler)
        self._yaw = self.disturbance.rows if compiled else np.zeros((0, 3))
        self._scratch[YAW_TIME] = np.nan  # no moment computed yet
        self._scratch[WAVE_TIME] = np.nan  # no wave update made yet
        self._scratch[STEADY_KEPT] = 0.0  # a steady water's sample not kept yet
        rule, z_lo, z_hi, reach = smooth_rule(water.kinds, water.params, self.stations)
        self._scratch[RULE : RULE_ROWS] = len(rule), z_lo, z_hi, reach  # count 0: every station
        self._scratch[RULE_ROWS : RULE_ROWS + rule.size] = rule.ravel()
        self._python_disturbance = None if compiled else self.disturbance
        self._args = (
            self._xmat, d.qvel, d.qpos, self._rudder_qpos, self._stern_qpos, d.M,
            self._m_index, d.qfrc_passive, self._axis, self._factors, self._value, self._basis,
            self._ma_mj, water.kinds, water.params, self._plan,
            self.stations, water.extra_velocity,
            water.extra_acceleration, self._scalars, self.extra_wrench, self.nu_r, self.wrench,
            self._scratch, self._strip, self._yaw,
            np.zeros((WAVE_WORK_ROWS, wave_components(water.kinds, water.params))),
            np.zeros((len(water.kinds), KIND_CACHE)),
        )  # fmt: skip
        # Nothing to evaluate in Python between steps: MuJoCo can call compiled code directly.
        self.native = (
            self.allow_native
            and self._update is None
            and self._python_disturbance is None
            and native_callback.native_callback() is not None
        )
        self._say_if_compiling()

    def _say_if_compiling(self) -> None:
        """The Python callback's kernel compiles apart from the compiled callback, the first
        time a run needs it (about 30 s): said, not silent (an attacker's find)."""
        if not self.native and not apply_layer.signatures and not _SAID:
            if not kernels_cached(PYTHON_CALLBACK_COMPILED):
                _SAID.append(True)
                print("auvsim: compiling the layer's kernel for MuJoCo's Python callback (a "
                      "Gauss-Markov current or a Python disturbance needs it; once after an "
                      "install: about 30 s, longer on a busy machine)", file=sys.stderr)

    def apply(self, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        if self._update is not None:
            self._update(d.time)
        if self._python_disturbance is not None:
            self._python_disturbance(d.time, self.extra_wrench)
        apply_layer(d.time, *self._args)
        mujoco.mj_factorM(m, d)

    def install(self) -> "HydrodynamicLayer":
        if self.installed:
            raise RuntimeError("this hydrodynamic layer is already installed")
        self._bind()
        DISPATCHER.register(self)
        self.installed = True
        try:
            mujoco.mj_forward(self.model, self.data)  # position-stage quantities include the layer
        except BaseException:  # e.g. a disturbance that fails at once: leave nothing installed
            self.remove()
            raise
        return self

    def remove(self) -> None:
        DISPATCHER.unregister(self)
        self.installed = False

    def __enter__(self) -> "HydrodynamicLayer":
        return self.install()

    def __exit__(self, *exc: object) -> None:
        self.remove()

"""Run a vehicle in MuJoCo: physics at dt, control at h (zero-order hold), recorded arrays.

One control sample: read the sensors, ask the rudder source for a command, run the speed and
depth autopilots, then step the physics h/dt times. The rudder and stern-plane servos slew
their set points at the stated rate each physics step, and a position servo drives each hinge;
the hydrodynamic forces use the actual hinge angle.
"""

import math
import numbers
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import mujoco
import numpy as np

from auvsim.errors import InputError, SimulationDiverged, require_finite, require_range
from auvsim.physics import native_callback
from auvsim.physics.currents import CurrentSpec
from auvsim.physics.frames import (
    mujoco_quat_from_euler,
)
from auvsim.physics.plugin import HydrodynamicLayer
from auvsim.physics.water.field import (
    WaterField,
    WaterSpec,
    bottoms,
    check_hull_above,
)
from auvsim.physics.water.waves import AMPLITUDE, K
from auvsim.sim.depth_pitch import DepthPitchDesign, DepthPitchGains, scheduled_gains
from auvsim.sim.sample import Sample
from auvsim.sim.state_kernel import (
    FINITE,
    MAX_RATE_RAD_S,
    MAX_SPEED_MPS,
    NU,
    NU_R,
    POSITION,
    RATE,
    SPEED,
    STATE_SIZE,
    STOP_BOTTOM_GUARD,
    STOP_GUARD,
    highest_above_surface,
    hold_step,
    hull_stopped,
    lowest_hull_depth,
    read_sample,
    stop_table,
)
from auvsim.sim.stepping import (
    CURRENT_DIR,
    CURRENT_SPEED,
    FLOAT_HOLD,
    FLOAT_HULL,
    FLOAT_PERIOD,
    FLOAT_STEPS,
    FLOAT_STILL,
    HELD_PITCH,
    HELD_Q,
    HELD_U,
    HELD_Z,
    RECORD_ONLY,
    RUDDER,
    RUN_FLOATS_SIZE,
    STEP,
    STEP_AND_READ,
    STERN,
    advance_compiled,
    bind_mj_step,
    control_sample,
    run_table,
    servo_schedule,
)
from auvsim.sim.trajectory import Recorder, Trajectory, water_columns
from auvsim.vehicles.vehicle import Vehicle

# RK4 is the default: against an independent solve_ivp integration of 60 s of REMUS zig-zag in
# a current it is within 0.001 deg at dt = 0.01 s, where the first-order implicitfast and Euler
# are 1.1 deg off (0.56 deg at 0.005 s); see docs/physics.md.
INTEGRATORS = {
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
}
# The record is preallocated: 5e6 samples of ~30 columns is 1.2 GB.
MAX_SAMPLES = 5_000_000
# No free surface is modelled (a hull that leaves the water stops the run: the surface stop),
# so a start must be well below it (1 m is three Sailfish diameters); the lower end is the
# deepest ocean.
MIN_DEPTH_M, MAX_DEPTH_M = 1.0, 11_000.0
# The surface stop (`Simulation.above_surface`): under waves the hull's highest point above
# the free surface is found to 1 cm along its top line (32 points on the Sailfish in the lake
# seas), from at most 200 points: the cost stays bounded in the steepest seas allowed, where
# the bound is then looser (docs/physics.md). 5 coarse points decide first whether to look.
SURFACE_TOLERANCE_M = 0.01
MAX_TOP_LINE_POINTS = 200
COARSE_POINTS = 5
# Physics steps from 0.1 ms (finer buys nothing at these speeds and sizes) to 0.1 s.
MIN_DT_S, MAX_DT_S = 1e-4, 0.1
_STILL = np.zeros(3)  # the water's velocity where there is no current
_new_tuple = tuple.__new__
_NATIVE: list = []  # the compiled passive callback once looked up (None: not available)


RudderCommand = float | Callable[[Sample], float] | tuple[Sequence[float], Sequence[float]]


@dataclass(frozen=True)
class Autopilots:
    """Speed hold (PI on the surge speed through the water, plus drag feed-forward) and depth
    hold (PI on depth giving a pitch set point, PD on pitch to the stern planes).

    The depth and pitch gains are designed for the vehicle on its sampled linear heave-pitch
    model and scheduled with the run's speed (auvsim/sim/depth_pitch.py); depth_pitch_gains, if
    given, are used as they are instead, at every speed."""

    speed_kp_n_per_mps: float = 20.0
    speed_ki_n_per_m: float = 4.0
    max_pitch_rad: float = math.radians(20.0)
    depth_pitch: DepthPitchDesign = field(default_factory=DepthPitchDesign)
    depth_pitch_gains: DepthPitchGains | None = None


@dataclass
class Holds:
    """The speed and depth holds of one run: set points, drag feed-forward, gains and
    integrators."""

    control_period_s: float
    speed_mps: float
    depth_m: float
    thrust_n: float | None  # a constant thrust instead of the speed hold
    ff: float  # drag feed-forward at the held speed (N)
    gains: DepthPitchGains
    speed_int: float = 0.0
    depth_int: float = 0.0
    pitch_rad: float | None = None  # a pitch set point given in place of the depth loop's


def _held(hs: Sample, time_s: float) -> Sample:
    """What a hold_input gave, refused where the holds would read a non-finite value (they
    would drive the planes or the thrust to a limit and the run would go on)."""
    values = (hs.nu_r[0], hs.position_ned_m[2], hs.pitch_rad, hs.nu[4])
    if not all(math.isfinite(v) for v in values):
        raise InputError(
            f"hold_input at t = {time_s:.2f} s gave a non-finite speed, depth, pitch or pitch "
            f"rate (the holds' inputs): {', '.join(f'{float(v):g}' for v in values)}"
        )
    return hs


def control_substeps(control_period_s: float, dt_s: float) -> int:
    """Physics steps per control sample: the control period must be a whole multiple (1, 2,
    3, ...) of the physics step, since the run holds each command for whole steps."""
    substeps = round(control_period_s / dt_s)
    if substeps < 1 or abs(substeps * dt_s - control_period_s) > 1e-9 * control_period_s:
        raise InputError(
            f"control_period_s ({control_period_s} s) must be a whole multiple (1, 2, 3, ...) "
            f"of dt_s ({dt_s} s)"
        )
    return substeps


class Simulation:
    """One vehicle in one MjData with its hydrodynamic layer."""

    def __init__(
        self,
        vehicle: Vehicle,
        current: CurrentSpec | WaterSpec | None = None,
        dt_s: float = 0.01,
        integrator: str = "rk4",
        autopilots: Autopilots | None = None,
        disturbance: Callable[[float, np.ndarray], None] | None = None,
        seabed_depth_m: float | None = None,
    ):
        """seabed_depth_m: a flat seabed (m) beyond the water's own stated depths (a scenario's
        sensors seabed_depth_m): the hull must stay above it too."""
        if not isinstance(vehicle, Vehicle):
            raise TypeError(f"vehicle must be a Vehicle (load_vehicle(name)), got {vehicle!r}")
        if not isinstance(current, CurrentSpec | WaterSpec | None):
            raise TypeError(f"current must be a CurrentSpec, a WaterSpec or None, got {current!r}")
        require_range("dt_s", dt_s, MIN_DT_S, MAX_DT_S, unit="s")
        if not isinstance(autopilots, Autopilots | None):
            raise TypeError(f"autopilots must be an Autopilots or None, got {autopilots!r}")
        if not isinstance(integrator, str) or integrator not in INTEGRATORS:
            raise InputError(
                f"integrator must be one of {', '.join(INTEGRATORS)}, got {integrator!r}"
            )
        self.vehicle = vehicle
        self.model = vehicle.compile()
        self.model.opt.timestep = dt_s
        self.model.opt.integrator = INTEGRATORS[integrator]
        self.integrator = integrator
        # A diverging run must stop with its state, not be silently reset by MuJoCo.
        self.model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_AUTORESET
        self.model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
        self.data = mujoco.MjData(self.model)
        self.water_spec = current if isinstance(current, WaterSpec) else WaterSpec.of(current)
        self.water = WaterField(self.water_spec)
        # the stations only matter where the water's acceleration can vary along the hull: a
        # steady eddy's centripetal acceleration does too (the kernel's plan skips the rest)
        stations = None if self.water.is_uniform else vehicle.stations()
        self.layer = HydrodynamicLayer(
            self.model, self.data, vehicle.coefficients, vehicle.spec.buoyancy_n,
            None if self.water_spec.is_still else self.water, disturbance, stations=stations,
        )  # fmt: skip
        # the water ends at its shallowest stated depth (a profile's or a finite wave's): the
        # hull must stay above it (refused at the start, a stop during a run)
        self._hull_radius_m = vehicle.hull_radius_m
        self._seabeds = bottoms(self.water_spec, seabed_depth_m)
        bottom = min([d for _, d in self._seabeds], default=math.inf)
        self._surface_plan(vehicle.hull_envelope_m)
        # [bottom, nose x, tail x, radius, surface guard]: read_sample flags a hull that
        # reaches the bottom and a CB above the guard (where check looks at the surface)
        self._hull = np.array([bottom, *vehicle.hull_envelope_m, self._surface_guard_m])
        # what the physics steps look at after each step (state_kernel.stop_table)
        self._stops = stop_table(
            self._hull, self._reach_m, float(np.sum(self.water.wave_rows[:, AMPLITUDE])),
            self._coarse_bound_m, native_callback.time_offset(self.data), self._top_line_coarse,
            self._top_line_fine, self.water.wave_arrays,
        )  # fmt: skip
        # the depths between which neither stop is possible (the look's two comparisons)
        self._far_from = (float(self._stops[STOP_GUARD]), float(self._stops[STOP_BOTTOM_GUARD]))
        self.autopilots = autopilots or Autopilots()
        m = self.model
        # MjData's arrays, bound once: each attribute access builds a new numpy view
        self._qpos, self._qvel, self._ctrl = self.data.qpos, self.data.qvel, self.data.ctrl
        self._rudder_q = int(m.jnt_qposadr[m.joint("rudder").id])
        self._stern_q = int(m.jnt_qposadr[m.joint("stern_plane").id])
        self._act = {n: m.actuator(n).id for n in ("rudder_servo", "stern_plane_servo", "thrust")}
        self._thrust = self._act["thrust"]
        self._servo_columns = np.array(
            [self._act["rudder_servo"], self._act["stern_plane_servo"]], dtype=np.int64
        )
        self._servo_steps = np.array(
            [vehicle.spec.rudder.rate_rad_s * dt_s, vehicle.spec.stern_plane.rate_rad_s * dt_s]
        )
        self._model_address, self._data_address = m._address, self.data._address
        self._moving_water = not self.water_spec.is_still
        self._max_thrust = vehicle.spec.max_thrust_n
        self._stern_limit = vehicle.spec.stern_plane.limit_rad

    # -- state -------------------------------------------------------------------------------
    def reset(
        self, heading_rad: float = 0.0, speed_mps: float | None = None, depth_m: float = 10.0
    ) -> None:
        """Straight and level at the given heading and depth, moving at speed through the
        water (the current's velocity added over ground)."""
        speed = self.vehicle.spec.nominal_speed_mps if speed_mps is None else speed_mps
        check_hull_above(depth_m, self._hull_radius_m, self._seabeds, MIN_DEPTH_M)
        d = self.data
        mujoco.mj_resetData(self.model, d)
        d.qpos[0:3] = [0.0, 0.0, -depth_m]
        d.qpos[3:7] = mujoco_quat_from_euler(0.0, 0.0, heading_rad)
        water = self.water.velocity(np.array([0.0, 0.0, depth_m]), 0.0)
        ground_ned = np.array([math.cos(heading_rad), math.sin(heading_rad), 0.0]) * speed + water
        d.qvel[0:3] = ground_ned * [1.0, -1.0, -1.0]
        mujoco.mj_forward(self.model, d)
        if (above := self._surface_reached(self.sample())) is not None:  # a trough at t = 0
            raise InputError(
                f"depth_m {depth_m:g} m puts the hull out of the water at the start: its top "
                f"stands {above[0]:.3g} m above the waves' elevation ({above[2]:.3g} m) at "
                f"body x = {above[1]:.3g} m; depth_m must be more than "
                # the start is level: deeper by that height, the same points just touch
                f"{math.ceil((depth_m + above[0]) * 100.0) / 100.0:g} m for this start"
            )

    def _surface_plan(self, envelope: tuple[float, float, float]) -> None:
        """The surface stop's constants (`above_surface`). No point of the hull envelope
        lies farther than its reach from the CB, nor a trough lower than the waves'
        amplitudes summed, so a CB deeper than the guard needs no look. Along the envelope's
        top line the height above the surface f(x) has |f''| <= sum a k^2 (the waves' along
        any line; 0 in still water, where the line's ends suffice), so a highest sample of
        points h apart is within h^2/8 sum a k^2 of the true highest point: the fine points
        are spaced for SURFACE_TOLERANCE_M (at most MAX_TOP_LINE_POINTS), and COARSE_POINTS
        with their own bound decide first, cheaply, whether the fine look is needed."""
        nose, tail, radius = envelope
        rows = self.water.wave_rows
        self._reach_m = math.hypot(max(abs(nose), abs(tail)), radius)
        self._surface_guard_m = self._reach_m + float(np.sum(rows[:, AMPLITUDE]))
        self._surface_curvature = float(np.sum(rows[:, AMPLITUDE] * rows[:, K] ** 2))
        fine = 2
        if self._surface_curvature > 0.0:
            spacing = math.sqrt(8.0 * SURFACE_TOLERANCE_M / self._surface_curvature)
            fine = min(math.ceil((nose - tail) / spacing) + 1, MAX_TOP_LINE_POINTS)
        self._top_line_fine = np.linspace(tail, nose, max(fine, 2))
        self._top_line_coarse = np.linspace(tail, nose, min(COARSE_POINTS, fine))
        coarse_spacing = (nose - tail) / (len(self._top_line_coarse) - 1)
        self._coarse_bound_m = coarse_spacing**2 / 8.0 * self._surface_curvature

    def above_surface(self, s: Sample, points: np.ndarray | None = None) -> tuple[float, float,
                                                                                  float]:
        """(height m, body x m, elevation m) of the point of the hull envelope's top line
        that stands highest above the local free surface at the sample's time, among the
        top line's points at body x = points (by default spaced for SURFACE_TOLERANCE_M):
        height > 0 is a hull out of the water (docs/physics.md "The surface stop"). The
        envelope is the bottom stop's cylinder (nose x, tail x, radius about the CB); the
        top of its section at body x lies x sin(pitch) + radius |cos(pitch)| above the CB and
        x cos(pitch) - radius sin(pitch) sign(cos(pitch)) ahead of it along the heading (roll
        does not move a body of revolution's envelope)."""
        p = s.position_ned_m
        return highest_above_surface(
            self._top_line_fine if points is None else points, self._hull[3], float(p[0]),
            float(p[1]), float(p[2]), s.pitch_rad, s.heading_rad, s.time_s,
            *self.water.wave_arrays,
        )  # fmt: skip

    def _surface_reached(self, s: Sample) -> tuple[float, float, float] | None:
        """above_surface where the hull may be out of the water (see _surface_plan), else
        None: the guard depth, then the coarse points and their bound."""
        if s.position_ned_m[2] >= self._surface_guard_m:
            return None
        if self.above_surface(s, self._top_line_coarse)[0] + self._coarse_bound_m <= 0.0:
            return None
        above = self.above_surface(s)
        return above if above[0] > 0.0 else None

    @property
    def seabeds(self) -> list[tuple[str, float]]:
        """(field, depth m) of every stated bottom of the water: the hull must stay above."""
        return list(self._seabeds)

    def sample(self) -> Sample:
        return self._read()[0]

    def _read(self) -> tuple[Sample, bool]:
        """The sample now and whether its state is healthy (else `check` says why)."""
        # relative to the water now (the layer's nu_r is from its last evaluation, which the
        # first-order integrators make one step old); the attitude from qpos, not d.xmat, for
        # the same reason
        qpos = self._qpos
        water, velocity, rotation = None, _STILL, _STILL
        if self._moving_water:
            w = self.water.sample(np.array([qpos[0], -qpos[1], -qpos[2]]), self.data.time)
            water = velocity = w.velocity
            rotation = w.rotation_rate
        state = np.empty(STATE_SIZE)
        roll, pitch, heading, rudder, stern, healthy = read_sample(
            qpos, self._qvel, velocity, rotation, self._rudder_q, self._stern_q,
            self._hull, state,
        )  # fmt: skip
        return self._sample(state, roll, pitch, heading, rudder, stern, water), healthy

    def _sample(self, state: np.ndarray, roll: float, pitch: float, heading: float,
                rudder: float, stern: float, water: np.ndarray | None) -> Sample:
        """The Sample now of a packed state read_sample filled and what it returned."""
        # tuple.__new__ itself: the named tuple's own __new__ is a Python call more a sample
        return _new_tuple(Sample, (self.data.time, state[POSITION], roll, pitch, heading,
                                   state[NU], state[NU_R], rudder, stern, state, water))

    # -- running -----------------------------------------------------------------------------
    def run(
        self,
        duration_s: float,
        rudder: RudderCommand = 0.0,
        control_period_s: float = 0.1,
        speed_mps: float | None = None,
        depth_m: float = 10.0,
        heading_rad: float = 0.0,
        thrust_n: float | None = None,
        stern_plane: RudderCommand | None = None,
        extra_signals: Callable[[], dict[str, float]] | None = None,
        progress: Callable[[float], None] | None = None,
        hold_input: Callable[[Sample], Sample] | None = None,
        pitch_command: Callable[[Sample], float] | None = None,
    ) -> Trajectory:
        """Reset, then run for duration_s; returns the recorded trajectory (one row a sample).

        speed_mps is the speed held through the water (the vehicle's nominal speed if None);
        with thrust_n given the propeller gives that constant thrust instead of holding speed.
        stern_plane, if given, commands the stern planes like rudder does the rudder, in place
        of the depth hold (open loop, e.g. to check the linear pitch model).
        hold_input, if given, is what the speed and depth holds read, made from each sample
        after the rudder source has seen it (e.g. navigation sensors); by default the truth.
        pitch_command, if given, is asked for the pitch set point (rad, nose up) each control
        sample, after the rudder source, in place of the depth loop (3-D guidance); depth_m
        is then the start depth only.
        Each sample asks, in this order, rudder, pitch_command, hold_input, stern_plane and
        extra_signals (its values recorded in columns of their names), then runs the holds
        and the physics (one compiled call with the compiled callback).
        """
        require_range("duration_s", duration_s, 0.0, 1e6, low_open=True, unit="s")
        h = require_range("control_period_s", control_period_s, 0.0, 10.0, low_open=True, unit="s")
        dt = self.model.opt.timestep
        substeps = control_substeps(h, dt)
        speed = self.vehicle.spec.nominal_speed_mps if speed_mps is None else speed_mps
        if thrust_n is None:  # held: no faster than the full thrust can hold
            self.vehicle.check_speed(speed)
        else:  # a start speed the given thrust may not hold (a coast-down, say)
            require_range("speed_mps", speed, 0.0, 20.0, low_open=True, unit="m/s")
        rudder_spec, stern_spec = self.vehicle.spec.rudder, self.vehicle.spec.stern_plane
        rudder_fn = self._surface_source(rudder, rudder_spec.limit_rad, "rudder")
        stern_fn = (
            None
            if stern_plane is None
            else self._surface_source(stern_plane, stern_spec.limit_rad, "stern-plane")
        )
        max_thrust = self.vehicle.spec.max_thrust_n
        if thrust_n is not None:
            require_range("thrust_n", thrust_n, 0.0, max_thrust, unit="N")
        require_range("depth_m", depth_m, MIN_DEPTH_M, MAX_DEPTH_M, unit="m")
        require_finite("heading_rad", heading_rad)
        n = math.floor(duration_s / h + 1e-9) + 1
        if n > MAX_SAMPLES:
            raise InputError(
                f"duration_s / control_period_s = {n - 1} samples; at most {MAX_SAMPLES} are "
                "recorded (about 1.2 GB): shorten duration_s or lengthen control_period_s"
            )
        record = Recorder(n, self.record_meta(h))
        limit = self.vehicle.spec.rudder.limit_rad
        thrust_index = self._act["thrust"]
        # before the layer goes in: designing the gains may compile the vehicle's model, which a
        # Python passive callback would be called for
        holds = self.holds(h, speed, depth_m, thrust_n)
        # bound once: attribute look-ups cost a few us a sample
        read, check, hold, advance, store = (self._read, self.check, self.hold, self.advance,
                                             record.store)  # fmt: skip
        ctrl, layer, make_sample = self._ctrl, self.layer, self._sample
        fused_sample = control_sample
        # the compiled call reads the next sample, unless it needs the water at the next
        # position (Python) or progress may change the state before the read
        read_next = not self._moving_water and progress is None
        with layer:
            self.reset(heading_rad, speed, depth_m)
            # the holds, the record's row, the physics and the next read in one compiled call a
            # sample (the same kernels as the Python path, so the same bits)
            fused = self._steps_compiled()
            if fused:
                floats, run = self._fused_run(holds, record.table, substeps,
                                              stern_fn is not None, hold_input is not None)
                mode = STEP_AND_READ if read_next else STEP
            s, healthy = read()
            for k in range(n):
                # the kernel's flag (a CB above the surface guard, a stop's step included)
                if not healthy:
                    check(s)  # raises, saying why
                if fused and not (read_next and k):  # a sample read in Python: what it records
                    floats[RUDDER], floats[STERN] = s.rudder_rad, s.stern_plane_rad
                    floats[CURRENT_SPEED], floats[CURRENT_DIR] = water_columns(s.water_ned)
                asked = rudder_fn(s)
                # type() first: an isinstance against the numbers ABC costs a few us a sample
                real = type(asked) is float or isinstance(asked, numbers.Real)
                if not (real and math.isfinite(asked)):
                    raise InputError(
                        f"rudder command at t = {s.time_s:.2f} s must be a finite number (rad), "
                        f"got {asked!r}"
                    )
                # the servo saturates; the record keeps what was asked
                command = min(max(asked, -limit), limit)
                if pitch_command is not None:
                    holds.pitch_rad = require_finite("pitch command (rad)", pitch_command(s))
                hs = s if hold_input is None else _held(hold_input(s), s.time_s)
                # open loop instead of the depth hold
                stern_open = None
                if stern_fn is not None:
                    stern_open = stern_fn(s)
                    # the message is made only for a bad value: not a string format a sample
                    if not (type(stern_open) is float and math.isfinite(stern_open)):
                        stern_open = require_finite(
                            f"stern-plane command at t = {s.time_s:.2f} s (rad)", stern_open
                        )
                extras = extra_signals() if extra_signals is not None else None
                last = k == n - 1
                if fused:
                    if hold_input is not None:
                        floats[HELD_U], floats[HELD_Z] = hs.nu_r[0], hs.position_ned_m[2]
                        floats[HELD_PITCH], floats[HELD_Q] = hs.pitch_rad, hs.nu[4]
                    pitch_sp, out = holds.pitch_rad, np.empty(STATE_SIZE)
                    roll, pitch, heading, rudder, stern, healthy = fused_sample(
                        run, s.state, out, k, command, asked,
                        math.nan if pitch_sp is None else pitch_sp,
                        0.0 if stern_open is None else stern_open, RECORD_ONLY if last else mode,
                    )  # fmt: skip
                    if extras:
                        record.store_extras(k, extras)
                else:
                    stern_cmd = hold(hs, holds)
                    if stern_open is not None:
                        stern_cmd = stern_open
                    store(k, k * h, s, asked, float(ctrl[thrust_index]), layer, extras)
                if last:
                    break
                if not fused:
                    advance(command, stern_cmd, substeps)
                if progress is not None:
                    progress(self.data.time)
                if fused and read_next:
                    s = make_sample(out, roll, pitch, heading, rudder, stern, None)
                else:
                    s, healthy = read()
        return record.trajectory

    # -- one control period at a time (run's loop, also used by auvsim.envs) ----------------
    def holds(
        self, control_period_s: float, speed_mps: float, depth_m: float, thrust_n: float | None
    ) -> "Holds":
        """The speed and depth holds of a run that starts now (integrators at zero), the depth
        and pitch gains designed for this speed and control period (auvsim.sim.depth_pitch)."""
        ap = self.autopilots
        gains = ap.depth_pitch_gains or scheduled_gains(
            self.vehicle, speed_mps, control_period_s, ap.depth_pitch, held=thrust_n is None
        )
        ff = -self.vehicle.coefficients.get("X_u|u|") * speed_mps * speed_mps
        return Holds(control_period_s, speed_mps, depth_m, thrust_n, ff, gains)

    def hold(self, s: Sample, holds: "Holds") -> float:
        """One control sample of the speed and depth holds: sets the thrust, advances their
        integrators and returns the stern-plane command (state_kernel.hold_step)."""
        pitch_sp = holds.pitch_rad
        thrust, stern_cmd, holds.speed_int, holds.depth_int = hold_step(
            self._hold_params(holds), holds.speed_int, holds.depth_int, pitch_sp is not None,
            0.0 if pitch_sp is None else pitch_sp, float(s.nu_r[0]),
            float(s.position_ned_m[2]), s.pitch_rad, float(s.nu[4]),
        )  # fmt: skip
        self._ctrl[self._thrust] = thrust
        return stern_cmd

    def _hold_params(self, holds: "Holds") -> np.ndarray:
        """The holds' constants packed for hold_step (state_kernel.HOLD_*)."""
        ap, gains = self.autopilots, holds.gains
        return np.array([
            holds.control_period_s, holds.speed_mps, holds.depth_m,
            math.nan if holds.thrust_n is None else holds.thrust_n, holds.ff,
            ap.speed_kp_n_per_mps, ap.speed_ki_n_per_m, ap.max_pitch_rad,
            gains.depth_kp_rad_per_m, gains.depth_ki_rad_per_ms, gains.pitch_kp,
            gains.pitch_kd_s, self._stern_limit, self._max_thrust,
        ], dtype=float)  # fmt: skip

    def _fused_run(self, holds: "Holds", table: np.ndarray, substeps: int, stern_given: bool,
                   held_given: bool) -> tuple[np.ndarray, np.ndarray]:
        """A run's float and integer fields for the fused call (stepping.run_table): the
        record's table and this simulation's arrays stay alive and in place for the run."""
        floats = np.zeros(RUN_FLOATS_SIZE)
        floats[FLOAT_HOLD:FLOAT_STEPS] = self._hold_params(holds)
        floats[FLOAT_STEPS:FLOAT_HULL] = self._servo_steps
        floats[FLOAT_HULL:FLOAT_STILL] = self._hull
        floats[FLOAT_PERIOD] = holds.control_period_s
        run = run_table(self._model_address, self._data_address, self._qpos, self._qvel,
                        self._ctrl, table, self.layer.wrench, floats, self._stops,
                        (self._thrust, *self._servo_columns), (self._rudder_q, self._stern_q),
                        substeps, stern_given, held_given)  # fmt: skip
        return floats, run

    def servo_schedule(self, command: float, stern_cmd: float, substeps: int) -> np.ndarray:
        """The rudder and stern-plane servo set points (rad) for each physics step of one
        control period, shape (substeps, 2): each slews toward its command at its rate."""
        ctrl, (ir, isp) = self._ctrl, self._servo_columns
        return servo_schedule(float(ctrl[ir]), float(ctrl[isp]), command, stern_cmd,
                              *self._servo_steps, substeps)  # fmt: skip

    def advance(self, command: float, stern_cmd: float, substeps: int) -> bool:
        """Step the physics through one control period with the servos slewing toward the
        rudder and stern-plane commands (the thrust as set by `hold`), ending it early at the
        first physics step whose hull is out of the water or at the bottom (the surface and
        bottom stops, looked at after every step; `check` then says which): True if so."""
        if self._steps_compiled():
            return advance_compiled(self._model_address, self._data_address, self._ctrl,
                                    self._servo_columns, command, stern_cmd, self._servo_steps,
                                    substeps, self._qpos, self._stops)  # fmt: skip
        schedule = self.servo_schedule(command, stern_cmd, substeps)
        ctrl, (ir, isp) = self._ctrl, self._servo_columns
        m, d, stop_reached = self.model, self.data, self.stop_reached
        for i in range(substeps):
            ctrl[ir], ctrl[isp] = schedule[i]
            mujoco.mj_step(m, d)  # one step a call: mj_step(m, d, n) could not stop between
            if stop_reached():
                return True
        return False

    def stop_reached(self) -> bool:
        """Whether the hull is out of the water or at the bottom now: advance_compiled's look
        after each physics step, for a loop that steps from Python (`check` says which)."""
        return not self._far_from[0] <= -self._qpos[2] < self._far_from[1] and hull_stopped(
            self._qpos, self._data_address, self._stops)  # fmt: skip

    def _steps_compiled(self) -> bool:
        """The physics steps run from compiled code (see `_compiled_stepping`)."""
        return self.layer.native and self.layer.installed and self._compiled_stepping()

    @staticmethod
    def _compiled_stepping() -> bool:
        """MuJoCo calls the compiled callback (no Python that could raise inside mj_step) and
        the compiled code can call mj_step."""
        if not _NATIVE:
            _NATIVE.append(native_callback.native_callback() if bind_mj_step() else None)
        return _NATIVE[0] is not None and mujoco.get_mjcb_passive() is _NATIVE[0]

    def record_meta(self, control_period_s: float) -> dict:
        """What a trajectory of this simulation says about how it was made."""
        return {
            "vehicle": self.vehicle.name,
            # where it was loaded from (absolute: a plot made from another folder finds it): a
            # user's own folder may bear a shipped vehicle's name
            "vehicle_folder": str(self.vehicle.folder.resolve()),
            "dt_s": self.model.opt.timestep,
            "control_period_s": control_period_s,
            "integrator": self.integrator,
            "frames": "earth NED (x north, y east, z down), body FRD; heading clockwise from north",
            # every part of the water the hull moved in (a scenario's, a --water file's), so two
            # result folders can be told apart
            "water": self.water_spec.description(),
        }

    @staticmethod
    def _surface_source(
        command: RudderCommand, limit: float, what: str
    ) -> Callable[[Sample], float]:
        if callable(command):
            return command
        if isinstance(command, tuple):
            times, values = (np.asarray(a, dtype=float) for a in command)
            if times.ndim != 1 or times.shape != values.shape or len(times) < 1:
                raise InputError(f"{what} profile must be two equal-length 1-D sequences")
            finite = np.all(np.isfinite(times)) and np.all(np.isfinite(values))
            if not finite or np.any(np.diff(times) <= 0):
                raise InputError(f"{what} profile times must increase and values be finite")
            if np.any(np.abs(values) > limit):
                raise InputError(
                    f"{what} profile leaves the {what} range +-{math.degrees(limit):g} deg"
                )
            return lambda s: float(np.interp(s.time_s, times, values))
        value = require_range(f"{what} command (rad)", command, -limit, limit, unit="rad")
        return lambda s: value

    def check(self, s: Sample) -> None:
        """Raise SimulationDiverged if the state is non-finite or physically absurd, or
        (stopped) if the hull is at the bottom or out of the water: the looks `advance` makes
        after every physics step (state_kernel.hull_stopped), so a period it ended early at a
        stop ends here, with that step's time and state."""
        speed, rate, finite = s.state[SPEED], s.state[RATE], s.state[FINITE] == 1.0
        depth = s.position_ned_m[2]
        bottom, nose, tail, radius = self._hull[:4]
        lowest = lowest_hull_depth(depth, s.pitch_rad, nose, tail, radius)
        above = self._surface_reached(s)
        if (finite and speed <= MAX_SPEED_MPS and rate <= MAX_RATE_RAD_S and lowest < bottom
                and above is None):
            return
        physical = False  # a stop at the water's bottom or surface, not a divergence
        if not finite:
            reason = "non-finite state"
        elif speed > MAX_SPEED_MPS:
            reason = f"speed {speed:.3g} m/s > {MAX_SPEED_MPS}"
        elif rate > MAX_RATE_RAD_S:
            reason = f"angular rate {rate:.3g} rad/s > {MAX_RATE_RAD_S}"
        elif lowest >= bottom:
            physical = True
            field, seabed = min(self._seabeds, key=lambda fd: fd[1])
            reason = (f"the hull (its lowest point at {lowest:.4g} m: CB depth {depth:.4g} m, "
                      f"pitch {math.degrees(s.pitch_rad):.3g} deg) reached the bottom of the "
                      f"water, {field} = {seabed:g} m")  # fmt: skip
        else:
            physical = True
            height, x, eta = above
            reason = (f"the hull left the water: its top at body x = {x:.3g} m stood "
                      f"{height:.3g} m above the free surface (elevation {eta:.3g} m there; CB "
                      f"depth {depth:.4g} m, pitch {math.degrees(s.pitch_rad):.3g} deg); the "
                      "hydrodynamic model holds only for a hull under water")  # fmt: skip
        state = {
            "x_m": s.position_ned_m[0],
            "y_m": s.position_ned_m[1],
            "z_m": s.position_ned_m[2],
            "roll_deg": math.degrees(s.roll_rad),
            "pitch_deg": math.degrees(s.pitch_rad),
            "heading_deg": math.degrees(s.heading_rad),
            "u_mps": s.nu[0],
            "v_mps": s.nu[1],
            "w_mps": s.nu[2],
            "p_rad_s": s.nu[3],
            "q_rad_s": s.nu[4],
            "r_rad_s": s.nu[5],
        }
        raise SimulationDiverged(s.time_s, reason, state, stopped=physical)



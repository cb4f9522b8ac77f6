"""Scenarios as data: the paper's experiments (and users' own) in TOML files.

A scenario names the run (duration, speed, rates, initial heading), the desired heading (a step
schedule, a sine, or line-of-sight guidance along waypoints), the current, the moving water
(`water_tables`: depth profiles, shear, eddies, grids, seas), the disturbances (wave yaw
moment, heading-sensor noise) and what to analyse. Every field is validated and a bad
one is reported by name. The shipped scenarios live in auvsim/data/scenarios/.
"""

import inspect
import itertools
import math
import tomllib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from auvsim.errors import InputError
from auvsim.experiments import schema as sc
from auvsim.experiments.catalog import scenario_folder, shipped_scenarios
from auvsim.experiments.guidance import SineProfile, StepProfile
from auvsim.experiments.guidance3d import MAX_GLIDE_DEG, check_waypoints_ned
from auvsim.experiments.sensor_tables import SENSOR_TABLES, SENSORS, read_sensors
from auvsim.experiments.water_tables import WATER_SCHEMA, read_water
from auvsim.navigation.specs import SensorSuite
from auvsim.physics import currents as cu
from auvsim.physics.currents import CurrentChange, CurrentSpec, GaussMarkov
from auvsim.physics.disturbances import COMPONENTS_RANGE, PEAK_PERIOD_RANGE_S, WaveYawMoment
from auvsim.physics.water.field import WaterSpec
from auvsim.sim.simulation import (
    MAX_DEPTH_M,
    MAX_DT_S,
    MAX_SAMPLES,
    MIN_DEPTH_M,
    MIN_DT_S,
    control_substeps,
)
from auvsim.vehicles.vehicle import DEFAULT_VEHICLE, available_vehicles

MAX_RANGE_M = 1e7  # waypoints within 10 000 km of the start: beyond, float precision suffers


@dataclass(frozen=True)
class Guidance:
    waypoints_ne_m: tuple[tuple[float, float], ...]  # of a 3-D path: its horizontal projection
    lookahead_m: float
    acceptance_m: float
    integral_gain_mps: float = 0.0  # > 0: integral LOS (auvsim.experiments.guidance.LineOfSight)
    # A 3-D path (auvsim.experiments.guidance3d.LineOfSight3D): waypoints with depth, the
    # vertical lookahead and the vertical integral gain
    waypoints_ned_m: tuple[tuple[float, float, float], ...] | None = None
    vertical_lookahead_m: float | None = None
    vertical_integral_gain_mps: float = 0.0


@dataclass(frozen=True)
class WaveSpec:
    """The wave yaw moment of a scenario, sized against the vehicle: its standard deviation is
    rudder_moment_fraction times the yaw moment of the rudder at full deflection and the
    scenario's speed, so one scenario means the same sea for any vehicle."""

    rudder_moment_fraction: float
    peak_period_s: float
    components: int = 30
    seed: int = 0

    def for_vehicle(self, vehicle, speed_mps: float) -> WaveYawMoment:
        full_rudder = abs(vehicle.coefficients.get("N_uudr")) * speed_mps**2
        std = self.rudder_moment_fraction * full_rudder * vehicle.spec.rudder.limit_rad
        return WaveYawMoment(std, self.peak_period_s, self.components, self.seed)


@dataclass(frozen=True)
class Analysis:
    kind: str
    window_s: tuple[float, float]
    step_time_s: float = 0.0
    start_deg: float = 0.0
    target_deg: float = 0.0
    final_window_s: float = 5.0
    band_deg: float | None = None
    steady_window_s: tuple[float, float] | None = None
    reach_radius_m: float | None = None  # kind "mission": a waypoint within it is reached


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    paper: str
    duration_s: float
    control_period_s: float
    dt_s: float
    speed_mps: float | None
    depth_m: float
    initial_heading_deg: float
    reference: StepProfile | SineProfile | None
    guidance: Guidance | None
    current: CurrentSpec
    waves: WaveSpec | None
    heading_noise_deg: float
    noise_seed: int
    analysis: Analysis
    vehicle: str | None = None
    tuning_profile: str = "simulation"
    tags: tuple[str, ...] = field(default_factory=tuple)
    sensors: SensorSuite | None = None  # navigation sensors; None: [sensor]'s noisy heading
    water: WaterSpec = field(default_factory=WaterSpec)  # moving water beyond `current`


# -- the schema: every key of a scenario file, once (docs/scenarios.md is printed from it) ---

TUNING_PROFILES = ("simulation", "lake")
# The analysis window, a step's part of it and a steady window must each hold this many
# control samples: the metrics are means, crossings and settling times over the samples, and
# fewer make them artefacts of the sampling (a 5 s run at control_period_s = 8 s had one
# sample, and every metric came out 0.0).
MIN_ANALYSIS_SAMPLES = 10
SEED_DOC = (
    "seed of the random numbers: the same seed, the same run (the range is what every common "
    "generator accepts)"
)


def _seed(doc: str) -> sc.Integer:
    return sc.Integer(key="seed", doc=doc, default=0, low=cu.SEED_RANGE[0], high=cu.SEED_RANGE[1])


def _heading(key: str, doc: str, default: object = 0.0) -> sc.Number:
    return sc.Number(key=key, doc=f"{doc} (any angle: 370 is 10)", default=default, unit="deg")


@dataclass(frozen=True, kw_only=True)
class VehicleName(sc.Text):
    """A shipped vehicle's name or the folder of a vehicle (as auvsim.vehicles.load_vehicle)."""

    def read(self, name: str, value: object) -> str:
        if not (isinstance(value, str) and value and _is_vehicle(value)):
            raise self._refuse(name, value)
        return value

    def allowed(self) -> str:
        return (
            f"one of {', '.join(available_vehicles())}, or the folder of a vehicle "
            "(holding a vehicle.toml)"
        )


def _is_vehicle(name: str) -> bool:
    return name in available_vehicles() or (Path(name) / "vehicle.toml").is_file()


TOP = sc.Table(
    "",
    "What the run is: its name, length, time steps, speed, depth and start heading.",
    (
        sc.FileStem(key="name", doc="the scenario's name; output files are named after it"),
        sc.Text(key="description", doc="one line saying what the scenario is", default=""),
        sc.Text(key="paper", doc="where in the paper it comes from", default=""),
        sc.Texts(key="tags", doc="labels for grouping scenarios", default=()),
        VehicleName(
            key="vehicle",
            doc="the vehicle to run (the command line's --vehicle overrides it)",
            default=None,
            default_text=f"the command line's --vehicle, else {DEFAULT_VEHICLE}",
        ),
        sc.Choice(
            key="tuning_profile",
            doc="which tuned controller parameters to use (simulation runs or lake trials)",
            default="simulation",
            choices=TUNING_PROFILES,
        ),
        sc.Number(
            key="duration_s", doc="length of the run", unit="s", low=0, high=1e5, low_open=True
        ),
        sc.Number(
            key="dt_s",
            doc="physics time step (RK4)",
            default=0.01,
            unit="s",
            low=MIN_DT_S,
            high=MAX_DT_S,
        ),
        sc.Number(
            key="control_period_s",
            doc="control period: the heading is measured and the rudder commanded this often",
            default=0.1,
            unit="s",
            low=0,
            high=10,
            low_open=True,
        ),
        sc.Number(
            key="speed_mps",
            doc=("surge speed held through the water; the run also refuses (naming speed_mps) a "
                 "speed above its vehicle's top speed, where full thrust equals the axial drag "
                 "(Vehicle.top_speed_mps: Sailfish 2.851 m/s, REMUS 100 2.485 m/s; "
                 "docs/physics.md): the vehicle is only known when the scenario is run"),
            default=None,
            default_text="the vehicle's nominal speed",
            unit="m/s",
            low=0,
            high=20,
            low_open=True,
        ),
        sc.Number(
            key="depth_m",
            doc="depth held (no free surface is modelled: keep well below it)",
            default=10.0,
            unit="m",
            low=MIN_DEPTH_M,
            high=MAX_DEPTH_M,
        ),
        _heading("initial_heading_deg", "heading at t = 0, clockwise from north"),
        sc.Subtable(
            key="reference",
            doc="a desired-heading profile (this or [guidance])",
            default=None,
            default_text="none",
            table="reference",
        ),
        sc.Subtable(
            key="guidance",
            doc="line-of-sight path following (this or [reference])",
            default=None,
            default_text="none",
            table="guidance",
        ),
        sc.Subtable(
            key="current",
            doc="the ocean current",
            default=None,
            default_text="still water",
            table="current",
        ),
        sc.Subtable(
            key="water",
            doc="moving water beyond [current]: depth profiles, shears, eddies, a grid, a sea",
            default=None,
            default_text="none",
            table="water",
        ),
        sc.Subtable(
            key="waves",
            doc="a wave yaw moment",
            default=None,
            default_text="no waves",
            table="waves",
        ),
        sc.Subtable(
            key="sensor",
            doc="heading-sensor noise",
            default=None,
            default_text="exact heading",
            table="sensor",
        ),
        sc.Subtable(
            key="sensors",
            doc="navigation sensors and dead reckoning (instead of [sensor])",
            default=None,
            default_text="none",
            table="sensors",
        ),
        sc.Subtable(key="analysis", doc="what to measure", table="analysis"),
    ),
)

REFERENCE = sc.Variants(
    "the shape of the desired heading",
    (
        sc.Table(
            "reference",
            "A piecewise-constant desired heading: from each row's time on, its heading.",
            (
                sc.Rows(
                    key="steps",
                    doc="the schedule, one [time_s, heading_deg] row per step",
                    columns=(
                        sc.Number(key="time_s", doc="", unit="s", low=0),
                        _heading("heading_deg", ""),
                    ),
                ),
            ),
            variant="steps",
        ),
        sc.Table(
            "reference",
            "psi_d(t) = offset + amplitude sin(2 pi (t - start) / period) from start_s on, "
            "offset before.",
            (
                sc.Number(key="amplitude_deg", doc="amplitude", unit="deg", low=0, high=180),
                sc.Number(key="period_s", doc="period", unit="s", low=0.1, high=1e6),
                _heading("offset_deg", "mean heading"),
                sc.Number(key="start_s", doc="when the sine starts", default=0.0, unit="s", low=0),
            ),
            variant="sine",
        ),
    ),
)

_NORTH = sc.Number(key="north_m", doc="", unit="m", low=-MAX_RANGE_M, high=MAX_RANGE_M)
_EAST = sc.Number(key="east_m", doc="", unit="m", low=-MAX_RANGE_M, high=MAX_RANGE_M)
GUIDANCE = sc.Table(
    "guidance",
    "Line-of-sight guidance along straight legs between waypoints (Fossen 2011, ch. 10); "
    "integral LOS with integral_gain_mps > 0. With waypoints_ned_m the path is 3-D: Fossen's "
    "3-D LOS (2021, ch. 12) gives the desired heading and the desired pitch, which replaces "
    "the depth hold's depth loop (docs/missions.md).",
    (
        sc.Rows(
            key="waypoints_ne_m",
            doc="the path, one [north_m, east_m] row per waypoint (from the start position)",
            default=None,
            default_text="none (give this or waypoints_ned_m)",
            columns=(_NORTH, _EAST),
        ),
        sc.Rows(
            key="waypoints_ned_m",
            doc="a 3-D path, one [north_m, east_m, depth_m] row per waypoint",
            default=None,
            default_text="none (give this or waypoints_ne_m)",
            columns=(
                _NORTH,
                _EAST,
                sc.Number(key="depth_m", doc="", unit="m", low=MIN_DEPTH_M, high=MAX_DEPTH_M),
            ),
        ),
        sc.Number(
            key="lookahead_m",
            doc="(horizontal) lookahead distance",
            unit="m",
            low=0,
            low_open=True,
        ),
        sc.Number(
            key="vertical_lookahead_m",
            doc="vertical lookahead distance of a 3-D path",
            default=None,
            default_text="none (required with waypoints_ned_m)",
            unit="m",
            low=0,
            low_open=True,
        ),
        sc.Number(
            key="acceptance_m",
            doc="switch legs this far before a leg's end",
            default=5.0,
            unit="m",
            low=0,
        ),
        sc.Number(
            key="integral_gain_mps",
            doc="integral LOS gain sigma (0: plain LOS)",
            default=0.0,
            unit="m/s",
            low=0,
            high=10,
        ),
        sc.Number(
            key="vertical_integral_gain_mps",
            doc="integral LOS gain of the vertical law of a 3-D path (0: plain LOS)",
            default=0.0,
            unit="m/s",
            low=0,
            high=10,
        ),
    ),
)

_SPEED = {"unit": "m/s", "low": cu.SPEED_RANGE_MPS[0], "high": cu.SPEED_RANGE_MPS[1]}
CURRENT = sc.Table(
    "current",
    "A current: where the water flows toward, clockwise from north like a heading; "
    "scheduled changes ramp over ramp_s (smoothstep). The speed is bounded by real currents: "
    "about 2.5 m/s in the Gulf Stream's core, up to about 5 m/s in the strongest tidal "
    "streams where vehicles are deployed; vertical currents are mm/s to cm/s, internal waves "
    "a few tenths of a m/s.",
    (
        sc.Number(key="speed_mps", doc="speed at t = 0", default=0.0, **_SPEED),
        _heading("direction_deg", "direction at t = 0, where the water flows toward"),
        sc.Number(
            key="vertical_up_mps",
            doc="upward water speed",
            default=0.0,
            unit="m/s",
            low=cu.VERTICAL_RANGE_MPS[0],
            high=cu.VERTICAL_RANGE_MPS[1],
        ),
        sc.Rows(
            key="changes",
            doc="scheduled changes: from time_s on, ramp to the row's speed and direction",
            default=(),
            columns=(
                sc.Number(key="time_s", doc="", unit="s", low=0),
                sc.Number(key="speed_mps", doc="", **_SPEED),
                _heading("direction_deg", ""),
            ),
        ),
        sc.Number(
            key="ramp_s",
            doc="ramp time of every change",
            default=2.0,
            unit="s",
            low=0,
            low_open=True,
        ),
        sc.Pair(
            key="window_s",
            doc="the current flows only from start to end (ramped)",
            default=None,
            default_text="always",
            unit="s",
        ),
        sc.Subtable(
            key="gauss_markov",
            doc="random variation of speed and direction",
            default=None,
            default_text="none",
            table="current.gauss_markov",
        ),
    ),
)

GAUSS_MARKOV = sc.Table(
    "current.gauss_markov",
    "First-order Gauss-Markov variation of the current's speed and direction, "
    "dx = -x / tau dt + sigma sqrt(2 / tau) dW, added to the scheduled values. A speed std "
    "of 1 m/s swings the current by 3 m/s at 3 sigma, and a direction std of 60 deg spans "
    "every direction; tau from 1 s (faster is turbulence, which this model is not) to 1e6 s "
    "(slower is a constant offset over the longest run).",
    (
        sc.Number(
            key="speed_sigma_mps",
            doc="std of the speed variation",
            default=0.0,
            unit="m/s",
            low=cu.SPEED_SIGMA_RANGE_MPS[0],
            high=cu.SPEED_SIGMA_RANGE_MPS[1],
        ),
        sc.Number(
            key="direction_sigma_deg",
            doc="std of the direction variation",
            default=0.0,
            unit="deg",
            low=cu.DIRECTION_SIGMA_RANGE_DEG[0],
            high=cu.DIRECTION_SIGMA_RANGE_DEG[1],
        ),
        sc.Number(
            key="tau_s",
            doc="correlation time",
            default=60.0,
            unit="s",
            low=cu.TAU_RANGE_S[0],
            high=cu.TAU_RANGE_S[1],
        ),
        _seed(SEED_DOC),
    ),
)

WAVES = sc.Table(
    "waves",
    "A wave yaw moment (sum of sinusoids, Pierson-Moskowitz shape), sized against the vehicle "
    "so one scenario means the same sea for any vehicle.",
    (
        sc.Number(
            key="rudder_moment_fraction",
            doc="its std as a fraction of the rudder's yaw moment at full deflection and "
            "the scenario's speed",
            low=0,
            high=10,
        ),
        sc.Number(
            key="peak_period_s",
            doc="peak period of the spectrum",
            unit="s",
            low=PEAK_PERIOD_RANGE_S[0],
            high=PEAK_PERIOD_RANGE_S[1],
        ),
        sc.Integer(
            key="components",
            doc="number of sinusoids",
            default=30,
            low=COMPONENTS_RANGE[0],
            high=COMPONENTS_RANGE[1],
        ),
        _seed("seed of the random phases (the same seed, the same sea)"),
    ),
)

SENSOR = sc.Table(
    "sensor",
    "The heading sensor: white Gaussian noise on the measured heading.",
    (
        sc.Number(
            key="heading_noise_deg", doc="std of the noise", default=0.0, unit="deg", low=0, high=30
        ),
        _seed(SEED_DOC),
    ),
)

_WINDOW = sc.Pair(
    key="window_s",
    doc="the samples the metrics are computed over",
    default=None,
    default_text="[0, duration_s]",
    unit="s",
)
_FINAL_WINDOW = sc.Number(
    key="final_window_s",
    doc="steady-state error: mean |error| over this last part of the window",
    default=5.0,
    unit="s",
    low=0,
    low_open=True,
)
_STEADY = sc.Pair(
    key="steady_window_s",
    doc="samples for steady-state metrics",
    default=None,
    default_text="none",
    unit="s",
)
ANALYSIS = sc.Variants(
    "which metrics (docs/experiments.md defines them)",
    (
        sc.Table(
            "analysis",
            "A step response: overshoot, rising time, adjusting time, steady-state error; with "
            "steady_window_s also the error, RMS and RMSE over that window.",
            (
                _WINDOW,
                sc.Number(
                    key="step_time_s",
                    doc="when the step is commanded",
                    default=0.0,
                    unit="s",
                    low=0,
                ),
                _heading("start_deg", "heading before the step"),
                _heading("target_deg", "heading the step goes to", default=sc.REQUIRED),
                _FINAL_WINDOW,
                sc.Number(
                    key="band_deg",
                    doc="settling band for the adjusting time",
                    default=None,
                    default_text="2 % of the step size",
                    unit="deg",
                    low=0,
                    low_open=True,
                ),
                _STEADY,
            ),
            variant="step",
        ),
        sc.Table(
            "analysis",
            "Heading tracking: RMS, RMSE and MAE over the window.",
            (_WINDOW,),
            variant="tracking",
        ),
        sc.Table(
            "analysis",
            "Path following: the heading RMS gap to the desired RMS, RMSE, MAE and cross-track RMS "
            "and maximum; with "
            "steady_window_s also the mean cross-track error over that window.",
            (_WINDOW, _STEADY),
            variant="path",
        ),
        sc.Table(
            "analysis",
            "A 3-D mission (guidance.waypoints_ned_m): cross-track and vertical-track error "
            "(RMS, max) and depth RMSE against the nearest point of the path, and which "
            "waypoints were reached, in order, and when (docs/missions.md).",
            (
                _WINDOW,
                sc.Number(
                    key="reach_radius_m",
                    doc="a waypoint is reached when the vehicle comes this close to it",
                    default=5.0,
                    unit="m",
                    low=0,
                    low_open=True,
                ),
            ),
            variant="mission",
        ),
    ),
)

SCHEMA: tuple[sc.Table | sc.Variants, ...] = (
    TOP,
    REFERENCE,
    GUIDANCE,
    CURRENT,
    GAUSS_MARKOV,
    *WATER_SCHEMA,
    WAVES,
    SENSOR,
    SENSORS,
    *SENSOR_TABLES,
    ANALYSIS,
)

# -- rules across fields -------------------------------------------------------------------

RULES: list[tuple[str, str]] = []  # (table path, the rule in words), for the docs


def rule(table: str, **values: object) -> Callable[[Callable], Callable]:
    """Register a check across fields: its docstring, with {name} replaced by values[name], is
    the rule as docs/scenarios.md states it."""

    def register(check: Callable) -> Callable:
        RULES.append((table, inspect.cleandoc(check.__doc__ or "").format(**values)))
        return check

    return register


@rule("")
def _check_heading_source(source: str, top: dict) -> None:
    """Exactly one of [reference] and [guidance]."""
    if (top["reference"] is None) == (top["guidance"] is None):
        raise InputError(f"{source}: give exactly one of [reference] and [guidance]")


@rule("")
def _check_time_steps(source: str, dt_s: float, control_period_s: float) -> None:
    """control_period_s is a whole multiple (1, 2, 3, ...) of dt_s, to 1e-9 relative: the run
    holds each rudder command for whole physics steps (so dt_s <= control_period_s)."""
    try:
        control_substeps(control_period_s, dt_s)
    except InputError as exc:
        raise InputError(f"{source}: {exc}") from None


@rule("")
def _check_samples(source: str, duration_s: float, control_period_s: float) -> None:
    """duration_s / control_period_s is at most MAX_SAMPLES (the record is kept in memory)."""
    n = math.floor(duration_s / control_period_s + 1e-9)
    if n > MAX_SAMPLES:
        raise InputError(
            f"{source}: duration_s / control_period_s = {n} samples; at most {MAX_SAMPLES} are "
            "recorded: shorten duration_s or lengthen control_period_s"
        )


@rule("reference")
def _check_steps(source: str, steps: tuple[tuple[float, float], ...], duration_s: float) -> None:
    """steps: at least one row; the times increase and lie within [0, duration_s]."""
    times = [t for t, _ in steps]
    if not times or any(b <= a for a, b in itertools.pairwise(times)) or times[-1] > duration_s:
        raise InputError(
            f"{source}: reference.steps times must increase and lie within [0, duration_s = "
            f"{duration_s:g}] s (at least one step), got {times}"
        )


@rule("")
def _check_sensor_tables(source: str, top: dict) -> None:
    """At most one of [sensor] and [sensors]: the AHRS takes the place of the noisy heading."""
    if top["sensor"] is not None and top["sensors"] is not None:
        raise InputError(f"{source}: give at most one of [sensor] and [sensors]")


@rule("guidance")
def _check_waypoints(source: str, waypoints: tuple[tuple[float, float], ...]) -> None:
    """waypoints_ne_m: at least two; consecutive waypoints differ."""
    if len(waypoints) < 2 or any(a == b for a, b in itertools.pairwise(waypoints)):
        raise InputError(
            f"{source}: guidance.waypoints_ne_m must be at least two waypoints, consecutive "
            f"ones different, got {list(waypoints)}"
        )


@rule("guidance", glide=MAX_GLIDE_DEG)
def _check_3d_path(source: str, v: dict) -> None:
    """Exactly one of waypoints_ne_m and waypoints_ned_m. waypoints_ned_m: at least two;
    consecutive waypoints apart horizontally; no leg climbs or dives steeper than {glide} deg;
    vertical_lookahead_m given with it and only with it, vertical_integral_gain_mps only with
    it."""
    three_d = v["waypoints_ned_m"] is not None
    if (v["waypoints_ne_m"] is None) != three_d:
        raise InputError(
            f"{source}: give exactly one of guidance.waypoints_ne_m and guidance.waypoints_ned_m"
        )
    if three_d != (v["vertical_lookahead_m"] is not None):
        raise InputError(
            f"{source}: guidance.vertical_lookahead_m is required with waypoints_ned_m and "
            "only allowed with it"
        )
    if not three_d and v["vertical_integral_gain_mps"] != 0.0:
        raise InputError(
            f"{source}: guidance.vertical_integral_gain_mps is only allowed with waypoints_ned_m"
        )
    if three_d:
        try:
            check_waypoints_ned(v["waypoints_ned_m"], "guidance.waypoints_ned_m")
        except InputError as exc:
            raise InputError(f"{source}: {exc}") from None


@rule("analysis")
def _check_mission(source: str, kind: str, guidance: Guidance | None) -> None:
    """kind = "mission" needs a 3-D path (guidance.waypoints_ned_m)."""
    if kind == "mission" and (guidance is None or guidance.waypoints_ned_m is None):
        raise InputError(
            f'{source}: analysis.kind = "mission" needs [guidance] with waypoints_ned_m'
        )


@rule("current")
def _check_current_times(source: str, values: dict) -> None:
    """changes: each time at least ramp_s after the previous one (a ramp ends before the next
    begins). window_s: start >= 0 and end - start >= ramp_s; not combined with changes."""
    ramp, changes, window = values["ramp_s"], values["changes"], values["window_s"]
    crowded = cu.first_crowded_change([c[0] for c in changes], ramp)
    if crowded is not None:
        raise InputError(
            f"{source}: current.changes[{crowded}] time_s = {changes[crowded][0]:g} must be at "
            f"least current.ramp_s = {ramp:g} s after the previous change"
        )
    if window is None:
        return
    if changes:
        raise InputError(f"{source}: current.window_s and current.changes cannot be combined")
    if window[0] < 0 or cu.first_crowded_change(window, ramp) is not None:
        raise InputError(
            f"{source}: current.window_s must start at >= 0 s and last at least current.ramp_s "
            f"= {ramp:g} s, got {list(window)}"
        )


@dataclass(frozen=True)
class _Timing:
    source: str
    duration_s: float
    control_period_s: float

    def samples(self, start_s: float, end_s: float) -> int:
        """Control samples (at k control_period_s, k = 0, 1, ... up to duration_s) within
        [start_s, end_s], with the 1e-9 s tolerance of the metrics."""
        h = self.control_period_s
        last = math.floor(self.duration_s / h + 1e-9)
        first_k = max(0, math.ceil((start_s - 1e-9) / h))
        last_k = min(last, math.floor((end_s + 1e-9) / h))
        return max(0, last_k - first_k + 1)

    def check_window(self, key: str, window: tuple[float, float]) -> None:
        if not (0 <= window[0] and window[1] <= self.duration_s):
            raise InputError(
                f"{self.source}: analysis.{key} must lie within [0, duration_s = "
                f"{self.duration_s:g}] s, got {list(window)}"
            )
        self.check_samples(f"analysis.{key} = {list(window)}", window)

    def check_samples(self, what: str, window: tuple[float, float]) -> None:
        n = self.samples(*window)
        if n < MIN_ANALYSIS_SAMPLES:
            raise InputError(
                f"{self.source}: {what} holds {n} control sample(s) at control_period_s = "
                f"{self.control_period_s:g} s; its metrics need at least "
                f"{MIN_ANALYSIS_SAMPLES} (shorten control_period_s or widen the window)"
            )


@rule("analysis", min_samples=MIN_ANALYSIS_SAMPLES)
def _check_windows(timing: _Timing, values: dict) -> None:
    """window_s and steady_window_s lie within [0, duration_s], and each holds at least
    {min_samples} control samples (one every control_period_s from t = 0)."""
    timing.check_window("window_s", values["window_s"])
    if values.get("steady_window_s") is not None:
        timing.check_window("steady_window_s", values["steady_window_s"])


@rule("analysis", min_samples=MIN_ANALYSIS_SAMPLES)
def _check_step(timing: _Timing, values: dict) -> None:
    """kind = "step": step_time_s lies within window_s, with at least {min_samples}
    control samples from it to the window's end; final_window_s is at most that stretch;
    target_deg differs from start_deg (modulo 360)."""
    source, (start, end), step = timing.source, values["window_s"], values["step_time_s"]
    if not start <= step < end:
        raise InputError(
            f"{source}: analysis.step_time_s = {step:g} must lie within analysis.window_s = "
            f"[{start:g}, {end:g}] s"
        )
    timing.check_samples(f"analysis from step_time_s = {step:g} s to the window's end", (step, end))
    if values["final_window_s"] > end - step:
        raise InputError(
            f"{source}: analysis.final_window_s = {values['final_window_s']:g} must be at most "
            f"the {end - step:g} s from step_time_s to the end of analysis.window_s (its "
            f"default is {_FINAL_WINDOW.default:g} s)"
        )
    if math.remainder(values["target_deg"] - values["start_deg"], 360.0) == 0.0:
        raise InputError(
            f"{source}: analysis.target_deg must differ from start_deg (modulo 360) for a step, "
            f"got {values['start_deg']:g} and {values['target_deg']:g}"
        )


# -- reading -------------------------------------------------------------------------------


def _reference(source: str, data: dict, duration_s: float) -> StepProfile | SineProfile:
    kind, v = REFERENCE.read(source, data)
    if kind == "steps":
        _check_steps(source, v["steps"], duration_s)
        return StepProfile(v["steps"])
    return SineProfile(v["amplitude_deg"], v["period_s"], v["offset_deg"], v["start_s"])


def _guidance(source: str, data: dict) -> Guidance:
    v = GUIDANCE.read(source, data)
    _check_3d_path(source, v)
    if v["waypoints_ned_m"] is not None:
        horizontal = tuple((n, e) for n, e, _ in v["waypoints_ned_m"])
    else:
        horizontal = v["waypoints_ne_m"]
        _check_waypoints(source, horizontal)
    return Guidance(
        horizontal,
        v["lookahead_m"],
        v["acceptance_m"],
        v["integral_gain_mps"],
        v["waypoints_ned_m"],
        v["vertical_lookahead_m"],
        v["vertical_integral_gain_mps"],
    )


def _current(source: str, data: dict | None) -> CurrentSpec:
    if data is None:
        return CurrentSpec()
    v = CURRENT.read(source, data)
    _check_current_times(source, v)
    gm = None
    if v["gauss_markov"] is not None:
        g = GAUSS_MARKOV.read(source, v["gauss_markov"])
        gm = GaussMarkov(g["speed_sigma_mps"], g["direction_sigma_deg"], g["tau_s"], g["seed"])
    spec = CurrentSpec(
        v["speed_mps"],
        v["direction_deg"],
        v["vertical_up_mps"],
        tuple(CurrentChange(*c) for c in v["changes"]),
        v["ramp_s"],
        gm,
    )
    return spec.windowed(*v["window_s"]) if v["window_s"] is not None else spec


def _waves(source: str, data: dict | None) -> WaveSpec | None:
    if data is None:
        return None
    v = WAVES.read(source, data)
    return WaveSpec(v["rudder_moment_fraction"], v["peak_period_s"], v["components"], v["seed"])


def _analysis(timing: _Timing, data: dict) -> Analysis:
    kind, v = ANALYSIS.read(timing.source, data)
    if v["window_s"] is None:
        v["window_s"] = (0.0, timing.duration_s)
    _check_windows(timing, v)
    if kind == "step":
        _check_step(timing, v)
    return Analysis(kind=kind, **v)


def parse_scenario(data: object, source: str, folder: Path | None = None) -> Scenario:
    """A scenario from the contents of a TOML file (source names the file in errors; folder
    is the file's, where a water grid's relative path starts: the working folder if None).
    Every field and every rule across fields is checked here, before anything runs: a bad one
    is an InputError naming the file, table and key and stating what is allowed."""
    top = TOP.read(source, data)
    duration, period = top["duration_s"], top["control_period_s"]
    _check_time_steps(source, top["dt_s"], period)
    _check_heading_source(source, top)
    reference = guidance = None
    if top["reference"] is not None:
        reference = _reference(source, top["reference"], duration)
    else:
        guidance = _guidance(source, top["guidance"])
    _check_sensor_tables(source, top)
    analysis = _analysis(_Timing(source, duration, period), top["analysis"])
    _check_mission(source, analysis.kind, guidance)
    sensor = SENSOR.read(source, top["sensor"] if top["sensor"] is not None else {})
    sensors = read_sensors(source, top["sensors"]) if top["sensors"] is not None else None
    water = WaterSpec()
    if top["water"] is not None:
        water = read_water(source, top["water"], Path.cwd() if folder is None else folder)
    return Scenario(
        name=top["name"],
        description=top["description"],
        paper=top["paper"],
        duration_s=duration,
        control_period_s=period,
        dt_s=top["dt_s"],
        speed_mps=top["speed_mps"],
        depth_m=top["depth_m"],
        initial_heading_deg=top["initial_heading_deg"],
        reference=reference,
        guidance=guidance,
        current=_current(source, top["current"]),
        waves=_waves(source, top["waves"]),
        heading_noise_deg=sensor["heading_noise_deg"],
        noise_seed=sensor["seed"],
        analysis=analysis,
        vehicle=top["vehicle"],
        tuning_profile=top["tuning_profile"],
        tags=top["tags"],
        sensors=sensors,
        water=water,
    )


def load_scenario(path_or_name: str | Path) -> Scenario:
    """A TOML file by path, or a shipped scenario by name (one of shipped_scenarios())."""
    path = Path(path_or_name)
    if path.is_file():
        source = str(path_or_name)  # errors name the file as the user wrote it
    elif str(path_or_name) in shipped_scenarios():  # by name only: no path into the package
        path = scenario_folder() / f"{path_or_name}.toml"
        source = path.name
    else:
        raise InputError(
            f"no scenario file or shipped scenario {str(path_or_name)!r}; shipped: "
            f"{', '.join(shipped_scenarios())}"
        )
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise InputError(f"scenario file {source} is unreadable: {exc}") from None
    return parse_scenario(data, source, path.parent)



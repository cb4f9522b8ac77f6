"""Scenarios as data: the paper's experiments (and users' own) in TOML files.

A scenario names the run (duration, speed, rates, initial heading), the desired heading (a step
schedule, a sine, or line-of-sight guidance along waypoints), the current, the disturbances
(wave yaw moment, heading-sensor noise) and what to analyse. Every field is validated and a bad
one is reported by name. The shipped scenarios live in auvsim/data/scenarios/.
"""

import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from auvsim.errors import InputError, require_range
from auvsim.experiments.guidance import SineProfile, StepProfile
from auvsim.physics.currents import CurrentChange, CurrentSpec, GaussMarkov
from auvsim.physics.disturbances import WaveYawMoment

ANALYSES = ("step", "tracking", "path")


@dataclass(frozen=True)
class Guidance:
    waypoints_ne_m: tuple[tuple[float, float], ...]
    lookahead_m: float
    acceptance_m: float
    integral_gain_mps: float = 0.0  # > 0: integral LOS (auvsim.experiments.guidance.LineOfSight)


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


class _Reader:
    """Reads fields of one table, naming the file, table and key in every error."""

    def __init__(self, source: str, table: dict, where: str):
        self.source, self.table, self.where = source, table, where
        if not isinstance(table, dict):
            raise InputError(f"{source}: [{where}] must be a table")
        self.used: set[str] = set()

    def _name(self, key: str) -> str:
        return f"{self.source}: {self.where}.{key}" if self.where else f"{self.source}: {key}"

    def get(self, key: str, default=None, required: bool = False):
        self.used.add(key)
        if key not in self.table:
            if required:
                raise InputError(f"{self._name(key)} is required")
            return default
        return self.table[key]

    def number(self, key: str, default=None, low=None, high=None, required=False, **kw):
        value = self.get(key, default, required)
        if value is None:
            return None
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise InputError(f"{self._name(key)} must be a number, got {value!r}")
        return require_range(self._name(key), value, low, high, **kw)

    def pair(self, key: str, default=None, required=False) -> tuple[float, float] | None:
        value = self.get(key, default, required)
        if value is None:
            return None
        if not (
            isinstance(value, list | tuple)
            and len(value) == 2
            and all(isinstance(v, int | float) for v in value)
        ):
            raise InputError(f"{self._name(key)} must be a pair of numbers, got {value!r}")
        return float(value[0]), float(value[1])

    def pairs(self, key: str, required=False) -> tuple[tuple[float, float], ...]:
        value = self.get(key, [], required)
        if not isinstance(value, list):
            raise InputError(f"{self._name(key)} must be a list of pairs")
        out = []
        for i, item in enumerate(value):
            if not (
                isinstance(item, list)
                and len(item) in (2, 3)
                and all(isinstance(v, int | float) for v in item)
            ):
                raise InputError(f"{self._name(key)}[{i}] must be a list of numbers, got {item!r}")
            out.append(tuple(float(v) for v in item))
        return tuple(out)

    def done(self) -> None:
        unknown = sorted(set(self.table) - self.used)
        if unknown:
            where = f"[{self.where}]" if self.where else "the top level"
            raise InputError(f"{self.source}: unknown field(s) in {where}: {unknown}")


def _reference(source: str, table: dict | None):
    if table is None:
        return None
    r = _Reader(source, table, "reference")
    kind = r.get("kind", required=True)
    if kind == "steps":
        steps = r.pairs("steps", required=True)
        if any(len(s) != 2 for s in steps):
            raise InputError(f"{source}: reference.steps items are (time_s, heading_deg)")
        ref = StepProfile(steps)
    elif kind == "sine":
        ref = SineProfile(
            r.number("amplitude_deg", required=True, low=0, high=180),
            r.number("period_s", required=True, low=0, low_open=True),
            r.number("offset_deg", 0.0),
            r.number("start_s", 0.0, low=0),
        )
    else:
        raise InputError(f"{source}: reference.kind must be 'steps' or 'sine', got {kind!r}")
    r.done()
    return ref


def _current(source: str, table: dict | None) -> CurrentSpec:
    if table is None:
        return CurrentSpec()
    r = _Reader(source, table, "current")
    changes = r.pairs("changes")
    if any(len(c) != 3 for c in changes):
        raise InputError(f"{source}: current.changes items are (time_s, speed_mps, direction_deg)")
    gm = None
    if r.get("gauss_markov") is not None:
        g = _Reader(source, r.get("gauss_markov"), "current.gauss_markov")
        gm = GaussMarkov(
            g.number("speed_sigma_mps", 0.0),
            g.number("direction_sigma_deg", 0.0),
            g.number("tau_s", 60.0),
            int(g.number("seed", 0)),
        )
        g.done()
    spec = CurrentSpec(
        r.number("speed_mps", 0.0),
        r.number("direction_deg", 0.0),
        r.number("vertical_up_mps", 0.0),
        tuple(CurrentChange(*c) for c in changes),
        r.number("ramp_s", 2.0),
        gm,
    )
    window = r.pair("window_s")
    r.done()
    return spec.windowed(*window) if window is not None else spec


def _analysis(source: str, table: dict | None, duration: float) -> Analysis:
    r = _Reader(source, table or {}, "analysis")
    kind = r.get("kind", required=True)
    if kind not in ANALYSES:
        raise InputError(f"{source}: analysis.kind must be one of {ANALYSES}, got {kind!r}")
    window = r.pair("window_s", [0.0, duration])
    if not (0 <= window[0] < window[1] <= duration + 1e-9):
        raise InputError(f"{source}: analysis.window_s must lie within [0, duration_s]")
    a = Analysis(
        kind=kind,
        window_s=window,
        step_time_s=r.number("step_time_s", 0.0, low=0),
        start_deg=r.number("start_deg", 0.0),
        target_deg=r.number("target_deg", 0.0),
        final_window_s=r.number("final_window_s", 5.0, low=0, low_open=True),
        band_deg=r.number("band_deg", None, low=0, low_open=True),
        steady_window_s=r.pair("steady_window_s"),
    )
    if kind == "step" and a.start_deg == a.target_deg:
        raise InputError(f"{source}: analysis of a step needs start_deg != target_deg")
    r.done()
    return a


TUNING_PROFILES = ("simulation", "lake")


def _profile(source: str, value: object) -> str:
    if value not in TUNING_PROFILES:
        raise InputError(
            f"{source}: tuning_profile must be one of {TUNING_PROFILES}, got {value!r}"
        )
    return str(value)


def parse_scenario(data: dict, source: str) -> Scenario:
    r = _Reader(source, data, "")
    duration = r.number("duration_s", required=True, low=0, high=1e5, low_open=True)
    reference = _reference(source, r.get("reference"))
    guidance = None
    if r.get("guidance") is not None:
        g = _Reader(source, r.get("guidance"), "guidance")
        guidance = Guidance(
            g.pairs("waypoints_ne_m", required=True),
            g.number("lookahead_m", required=True, low=0, low_open=True),
            g.number("acceptance_m", 5.0, low=0),
            g.number("integral_gain_mps", 0.0, low=0, high=10),
        )
        g.done()
    if (reference is None) == (guidance is None):
        raise InputError(f"{source}: give exactly one of [reference] and [guidance]")
    waves = None
    if r.get("waves") is not None:
        w = _Reader(source, r.get("waves"), "waves")
        waves = WaveSpec(
            w.number("rudder_moment_fraction", required=True, low=0, high=10),
            w.number("peak_period_s", required=True, low=0.5, high=60),
            int(w.number("components", 30, low=1, high=1000)),
            int(w.number("seed", 0)),
        )
        w.done()
    sensor = _Reader(source, r.get("sensor", {}), "sensor")
    scenario = Scenario(
        name=str(r.get("name", required=True)),
        description=str(r.get("description", "")),
        paper=str(r.get("paper", "")),
        duration_s=duration,
        control_period_s=r.number("control_period_s", 0.1, low=0, high=10, low_open=True),
        dt_s=r.number("dt_s", 0.01, low=0, high=0.1, low_open=True),
        speed_mps=r.number("speed_mps", None, low=0, high=20, low_open=True),
        depth_m=r.number("depth_m", 10.0, low=0, high=10000),
        initial_heading_deg=r.number("initial_heading_deg", 0.0),
        reference=reference,
        guidance=guidance,
        current=_current(source, r.get("current")),
        waves=waves,
        heading_noise_deg=sensor.number("heading_noise_deg", 0.0, low=0, high=30),
        noise_seed=int(sensor.number("seed", 0)),
        analysis=_analysis(source, r.get("analysis"), duration),
        vehicle=r.get("vehicle"),
        tuning_profile=_profile(source, r.get("tuning_profile", "simulation")),
        tags=tuple(r.get("tags", [])),
    )
    sensor.done()
    r.done()
    return scenario


def load_scenario(path_or_name: str | Path) -> Scenario:
    """A shipped scenario by name, or a TOML file by path."""
    path = Path(path_or_name)
    if not path.is_file():
        shipped = scenario_folder() / f"{path_or_name}.toml"
        if not shipped.is_file():
            raise InputError(
                f"no scenario file or shipped scenario {path_or_name!r}; shipped: "
                f"{', '.join(shipped_scenarios())}"
            )
        path = shipped
    try:
        data = tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise InputError(f"scenario file {path} is unreadable: {exc}") from None
    return parse_scenario(data, path.name)


def scenario_folder() -> Path:
    return Path(str(resources.files("auvsim"))) / "data" / "scenarios"


def shipped_scenarios() -> list[str]:
    return sorted(p.stem for p in scenario_folder().glob("*.toml"))

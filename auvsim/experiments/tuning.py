"""Fair tuning: every controller tuned by the same optimiser, cost, budget and scenario.

Procedure (docs/experiments.md):
- scenario: `tuning` (30 deg heading change, then a current switched on), at the vehicle's
  nominal speed;
- stability screen, for every controller alike: the spectral radius of the controller in
  closed loop with the vehicle's linear sway-yaw model at the scenario's speed and control
  period (stability.py); a loop with radius >= 1 is not simulated and costs
  UNSTABLE_COST + radius;
- cost J = ITAE / T^2 + overshoot + 0.01 * rudder travel per second + 10 * the share of the
  run's second half with the rudder within 0.5 deg of its limit (a limit cycle pays for the
  time it spends there; holding a heading in the waves does not go there), with ITAE the
  integral of t |psi_d - psi| dt in deg s^2 over the run of length T, overshoot in deg, rudder
  travel in deg; a run that diverges or fails costs 1e6; the simulation profile adds a
  tracking part from one period of the `tracking` scenario's sine: heading RMSE (deg) +
  1.0 * rudder travel per second + 10 * the share of the run at the rudder limit (the step
  cannot see a rudder that chatters on a slowly moving reference: the reverted session-4
  retune did); the lake profile weighs its step's rudder travel 0.05 per deg/s (its step has
  waves and heading noise: the travel is the noise the loop passes to the rudder) and adds
  its clean step (the step without waves and noise): 2 * the rudder std over its last
  quarter (deg) + 10 * its second half's share at the rudder limit (a cycle the noisy step
  hides pays here);
- search space: each controller's own tuning ranges (controllers.tuning_ranges), except b0:
  the vehicle's own rudder gain g = |K1/B2| of its linear yaw model at the scenario's speed,
  from g / B0_FACTOR to g * B0_FACTOR; log-scaled where a range spans a decade or more and
  starts above zero, cubic where it starts at zero;
- one tuning per vehicle and profile: "simulation" (scenario `tuning`, 1.5 m/s, h = 0.1 s)
  and "lake" (scenario `tuning_lake`, 0.5 m/s, h = 0.25 s, sea-state stand-in); a scenario
  names the profile whose parameters it uses;
- optimiser: a scrambled Sobol sample of `initial` points (seeded), then CMA-ES (the `cma`
  package, seeded) from the best of them until the budget of evaluations is spent; the same
  budget of simulated runs for every controller; screened-out points are not simulated and do
  not count, up to SCREENED_CAP times the budget of points in all.
- the result is checked on a clean step (the tuning scenario without waves and heading noise):
  its share of the second half at the rudder limit and its rudder standard deviation over the
  last quarter are reported with the cost.
"""

import json
import math
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import cma
import numpy as np
from scipy.stats import qmc

import controllers
from auvsim.errors import AuvsimError, InputError
from auvsim.experiments.autopilot import rudder_sign
from auvsim.experiments.guidance import SineProfile
from auvsim.experiments.runner import RunResult, run_scenario, unwrapped_desired_deg
from auvsim.experiments.scenarios import Scenario, load_scenario
from auvsim.experiments.stability import LinearPlant, closed_loop_radius, rudder_gain, yaw_plant
from auvsim.experiments.tuned import PROFILE_SCENARIOS
from auvsim.outputs import atomic_write
from auvsim.vehicles.vehicle import Vehicle, load_vehicle
from auvsim.workers import Task, run_batch

FAILED_COST = 1e6
UNSTABLE_COST = 1e3  # plus the radius: worse than any run, better than a failed one
RUDDER_WEIGHT_PER_DEG_S = 0.01
LIMIT_WEIGHT = 10.0  # per unit share of the second half at the rudder limit
LIMIT_MARGIN_DEG = 0.5  # "at the limit": within this of it (as the run metric)
B0_FACTOR = 10.0  # b0 searched over the vehicle's rudder gain / and * this
CMA_SIGMA0 = 0.25  # initial step of CMA-ES in the unit cube
# The budget counts simulated runs; a screened-out point costs no simulation (milliseconds), so
# it does not count, up to this many times the budget in all (points asked for).
SCREENED_CAP = 20
# The simulation profile's cost adds a short run of the `tracking` sine (the step cannot see a
# rudder that chatters while following a slowly moving reference; docs/experiments.md gives
# how the weights were chosen): heading RMSE in deg, rudder travel in deg/s, time at the limit.
TRACKING_SCENARIOS = {"simulation": "tracking"}
TRACKING_PERIODS = 1
TRACKING_RMSE_WEIGHT = 1.0  # per deg
TRACKING_RUDDER_WEIGHT_PER_DEG_S = 1.0  # per deg/s
# The lake profile's cost (docs/experiments.md gives why and how the weights were chosen): its
# step runs in waves with heading noise, so the step's rudder travel is mostly noise passed to
# the rudder and weighs more; and the same step without waves and noise (the clean step) pays
# for a cycle the noise hides, by its rudder spread over the last quarter and time at the limit.
STEP_RUDDER_WEIGHTS_PER_DEG_S = {"lake": 0.05}  # others: RUDDER_WEIGHT_PER_DEG_S
CLEAN_STEP_PROFILES = ("lake",)
CLEAN_STD_WEIGHT = 2.0  # per deg of rudder std over the clean step's last quarter


# A controller that extends another is tuned over what it adds, on top of its base's tuned
# parameters: the fuzzy tuner adds five parameters to MFAC-ADRC (and k_a -> 0 gives MFAC-ADRC
# back), so this measures what the fuzzy layer brings; the same optimiser, cost and budget.
EXTENDS = {"fuzzy-adrc-mfac": "adrc-mfac"}


@dataclass(frozen=True)
class TuningSetup:
    vehicle: str  # a vehicle name or folder (the workers load it; results are keyed by name)
    profile: str = "simulation"
    budget: int = 160
    initial: int = 64
    seed: int = 0
    scenario: str | None = None  # default: the profile's tuning scenario

    def __post_init__(self) -> None:
        # checked when the setup is made, before anything starts (auvsim tune prints a start
        # line only after)
        for name in ("budget", "initial"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int):
                raise InputError(f"tuning: {name} must be a whole number, got {value!r}")
        if self.budget < 3:  # at least two screened starts and one step of the search
            raise InputError(f"tuning: budget (--budget) must be at least 3, got {self.budget}")
        if self.initial >= self.budget or self.initial < 2:
            raise InputError(
                f"tuning: initial ({self.initial}) must be in [2, budget = {self.budget}) "
                "(--initial, --budget)"
            )

    @property
    def scenario_name(self) -> str:
        if self.scenario is not None:
            return self.scenario
        if self.profile not in PROFILE_SCENARIOS:
            raise InputError(
                f"tuning profile must be one of {', '.join(PROFILE_SCENARIOS)}, "
                f"got {self.profile!r}"
            )
        return PROFILE_SCENARIOS[self.profile]


class SearchSpace:
    """Maps the unit cube to a controller's parameters: log scale where a range starts above
    zero and spans a decade or more, cubic (high x^3) where it starts at zero, so that small
    gains such as an integral gain are sampled as finely as large ones; linear otherwise."""

    def __init__(self, ranges: dict[str, tuple[float, float]]):
        self.names = sorted(ranges)
        self.low = np.array([ranges[n][0] for n in self.names], dtype=float)
        self.high = np.array([ranges[n][1] for n in self.names], dtype=float)
        positive = self.low > 0
        self.log = positive & (self.high >= 10 * np.where(positive, self.low, 1.0))
        self.cubic = self.low == 0

    def params(self, x: np.ndarray) -> dict[str, float]:
        x = np.clip(x, 0.0, 1.0)
        values = self.low + x * (self.high - self.low)
        safe_low = np.where(self.log, self.low, 1.0)
        values = np.where(self.log, safe_low * (self.high / safe_low) ** x, values)
        values = np.where(self.cubic, self.high * x**3, values)
        return {n: float(v) for n, v in zip(self.names, values, strict=True)}


def b0_range(vehicle: Vehicle, scenario: Scenario) -> tuple[float, float]:
    """The ESO's b0 searched around the vehicle's own rudder gain at the scenario's speed: a
    b0 many times the true gain makes the ADRC family's loop unstable (docs/experiments.md)."""
    speed = scenario.speed_mps or vehicle.spec.nominal_speed_mps
    g = rudder_gain(vehicle.yaw_model(speed))
    return g / B0_FACTOR, g * B0_FACTOR


def screen_plant(vehicle: Vehicle, scenario: Scenario) -> LinearPlant:
    speed = scenario.speed_mps or vehicle.spec.nominal_speed_mps
    return yaw_plant(vehicle.yaw_model(speed), scenario.control_period_s)


def spectral_radius(
    plant: LinearPlant, vehicle: Vehicle, scenario: Scenario, name: str, params: dict[str, float]
) -> float:
    controller = controllers.make(
        name,
        sample_time_s=scenario.control_period_s,
        rudder_limit_rad=vehicle.spec.rudder.limit_rad,
        rudder_sign=rudder_sign(vehicle),
        **params,
    )
    return closed_loop_radius(controller, plant)


def second_half_at_limit(result: RunResult, vehicle: Vehicle) -> float:
    """Share of the run's second half (the turn is over) with the rudder at its limit."""
    traj = result.trajectory
    t, rudder = traj["t_s"], np.abs(traj["rudder_deg"])
    late = t >= 0.5 * (t[0] + t[-1])
    limit = math.degrees(vehicle.spec.rudder.limit_rad) - LIMIT_MARGIN_DEG
    return float(np.mean(rudder[late] >= limit))


def rudder_travel_per_s(result: RunResult) -> float:
    """Total rudder travel over the run per second of run, deg/s."""
    t, rudder = result.trajectory["t_s"], result.trajectory["rudder_deg"]
    return float(np.sum(np.abs(np.diff(rudder)))) / (t[-1] - t[0])


def step_cost_parts(
    result: RunResult, vehicle: Vehicle, rudder_weight: float = RUDDER_WEIGHT_PER_DEG_S
) -> dict[str, float]:
    """The step run's weighted parts of J (each already multiplied by its weight; the rudder
    travel's weight is the profile's, per deg/s)."""
    traj = result.trajectory
    t = traj["t_s"]
    error = np.abs(unwrapped_desired_deg(traj) - traj["heading_unwrapped_deg"])
    duration = t[-1] - t[0]
    return {
        "itae": float(np.trapezoid(t * error, t)) / duration**2,
        "overshoot": float(result.metrics["overshoot_deg"]),
        "rudder_travel": rudder_weight * rudder_travel_per_s(result),
        "at_limit": LIMIT_WEIGHT * second_half_at_limit(result, vehicle),
    }


def tracking_cost_parts(result: RunResult, vehicle: Vehicle) -> dict[str, float]:
    """The tracking run's weighted parts of J: heading RMSE, rudder travel per second (a
    chattering rudder pays here, where the step's error cannot see it) and the share of the
    whole run at the rudder limit (following a slow sine never needs the limit)."""
    traj = result.trajectory
    error = unwrapped_desired_deg(traj) - traj["heading_unwrapped_deg"]
    limit = math.degrees(vehicle.spec.rudder.limit_rad) - LIMIT_MARGIN_DEG
    return {
        "tracking_rmse": TRACKING_RMSE_WEIGHT * float(np.sqrt(np.mean(error**2))),
        "tracking_rudder_travel": TRACKING_RUDDER_WEIGHT_PER_DEG_S * rudder_travel_per_s(result),
        "tracking_at_limit": LIMIT_WEIGHT * float(np.mean(np.abs(traj["rudder_deg"]) >= limit)),
    }


def tracking_scenario(profile: str) -> Scenario | None:
    """The profile's short tracking run (TRACKING_PERIODS periods of its sine), or None."""
    if profile not in TRACKING_SCENARIOS:
        return None
    base = load_scenario(TRACKING_SCENARIOS[profile])
    if not isinstance(base.reference, SineProfile):
        raise InputError(f"tuning: scenario {base.name!r} must have a sine reference")
    duration = base.reference.start_s + TRACKING_PERIODS * base.reference.period_s
    analysis = replace(base.analysis, window_s=(0.0, duration))
    return replace(base, duration_s=duration, analysis=analysis)


def profile_terms(profile: str, scenario: Scenario) -> dict:
    """The profile's cost beyond its step (keyword arguments of tuning_cost): the simulation
    profile's tracking run, the lake profile's clean step and step rudder weight."""
    return {
        "tracking": tracking_scenario(profile),
        "clean": clean_scenario(scenario) if profile in CLEAN_STEP_PROFILES else None,
        "rudder_weight": STEP_RUDDER_WEIGHTS_PER_DEG_S.get(profile, RUDDER_WEIGHT_PER_DEG_S),
    }


def tuning_cost_parts(
    scenario: Scenario,
    vehicle: Vehicle,
    name: str,
    params: dict[str, float],
    plant: LinearPlant | None = None,
    tracking: Scenario | None = None,
    clean: Scenario | None = None,
    rudder_weight: float = RUDDER_WEIGHT_PER_DEG_S,
) -> dict[str, float]:
    """J's weighted parts of one parameter set (J is their sum); with a plant, screened first
    (radius >= 1: not simulated, one part `unstable`); with a tracking scenario, its parts too;
    with a clean step scenario, its parts too; `rudder_weight`: the step's rudder travel
    weight; a failed or non-finite run has the one part `failed`."""
    try:
        if plant is not None:
            radius = spectral_radius(plant, vehicle, scenario, name, params)
            if not radius < 1.0:
                return {"unstable": UNSTABLE_COST + min(radius, 1e3)}
        step = run_scenario(scenario, name, vehicle, params)
        parts = step_cost_parts(step, vehicle, rudder_weight)
        if tracking is not None:
            result = run_scenario(tracking, name, vehicle, params)
            parts.update(tracking_cost_parts(result, vehicle))
        if clean is not None:
            parts.update(clean_cost_parts(run_scenario(clean, name, vehicle, params), vehicle))
    except (AuvsimError, ValueError, FloatingPointError):
        return {"failed": FAILED_COST}
    if not all(math.isfinite(v) for v in parts.values()):
        return {"failed": FAILED_COST}
    return parts


def tuning_cost(
    scenario: Scenario,
    vehicle: Vehicle,
    name: str,
    params: dict[str, float],
    plant: LinearPlant | None = None,
    tracking: Scenario | None = None,
    clean: Scenario | None = None,
    rudder_weight: float = RUDDER_WEIGHT_PER_DEG_S,
) -> float:
    """J of one parameter set: the sum of its parts (tuning_cost_parts)."""
    parts = tuning_cost_parts(scenario, vehicle, name, params, plant, tracking, clean,
                              rudder_weight)  # fmt: skip
    return float(sum(parts.values()))


def clean_scenario(scenario: Scenario) -> Scenario:
    """The tuning scenario without waves and heading noise (its clean step)."""
    return replace(scenario, waves=None, heading_noise_deg=0.0)


def settling(result: RunResult, vehicle: Vehicle) -> dict[str, float]:
    """How a step run ends: a cycle shows as time at the rudder limit in the second half and
    as rudder spread over the last quarter."""
    t, rudder = result.trajectory["t_s"], result.trajectory["rudder_deg"]
    last = t >= t[0] + 0.75 * (t[-1] - t[0])
    return {
        "at_limit_second_half": second_half_at_limit(result, vehicle),
        "rudder_std_last_quarter_deg": float(np.std(rudder[last])),
    }


def clean_cost_parts(result: RunResult, vehicle: Vehicle) -> dict[str, float]:
    """The clean step's weighted parts of J: its rudder spread over the last quarter and its
    second half's share at the rudder limit (a settled step holds its rudder still)."""
    measures = settling(result, vehicle)
    return {
        "clean_rudder_std": CLEAN_STD_WEIGHT * measures["rudder_std_last_quarter_deg"],
        "clean_at_limit": LIMIT_WEIGHT * measures["at_limit_second_half"],
    }


def clean_step_check(
    scenario: Scenario, vehicle: Vehicle, name: str, params: dict[str, float]
) -> dict[str, float]:
    """The tuned set's clean step, unweighted (settling)."""
    return settling(run_scenario(clean_scenario(scenario), name, vehicle, params), vehicle)


# a settled clean step holds its rudder still (the shipped sets: 1e-5 to 3e-4 deg of spread)
CYCLING_RUDDER_STD_DEG = 0.5


def cycling_warning(result: dict) -> str | None:
    """A warning when a tuned set's clean step does not settle (time at the rudder limit in
    its second half, or rudder spread over its last quarter above CYCLING_RUDDER_STD_DEG):
    a small budget can end on such a set, and its cost alone does not say so."""
    step = result["clean_step"]
    at_limit, spread = step["at_limit_second_half"], step["rudder_std_last_quarter_deg"]
    if at_limit > 0.0 or spread > CYCLING_RUDDER_STD_DEG:
        return (f"warning: {result['controller']}'s tuned set does not settle on the clean "
                f"step ({at_limit:.1%} of its second half at the rudder limit, rudder spread "
                f"{spread:.3g} deg over its last quarter): do not install it; a larger "
                "--budget may find a settled one")  # fmt: skip
    return None


def tracking_check(
    tracking: Scenario, vehicle: Vehicle, name: str, params: dict[str, float]
) -> dict[str, float]:
    """The tracking part's run, reported unweighted: heading RMSE and rudder travel per second."""
    result = run_scenario(tracking, name, vehicle, params)
    return {
        "rmse_deg": result.metrics["rmse_deg"],
        "rudder_travel_deg_s": rudder_travel_per_s(result),
    }


def tune_controller(
    setup: TuningSetup,
    name: str,
    progress: Callable[[str, int, float], None] | None = None,
    base_parameters: dict[str, float] | None = None,
) -> dict:
    vehicle = load_vehicle(setup.vehicle)
    scenario = load_scenario(setup.scenario_name)
    plant = screen_plant(vehicle, scenario)
    # the profile's own tuning scenario gets the profile's parts; a scenario named on the
    # command line is tuned on its own step cost
    terms = profile_terms(setup.profile, scenario) if setup.scenario is None else {}
    tracking = terms.get("tracking")
    ranges = dict(controllers.tuning_ranges(name))
    if "b0" in ranges:
        ranges["b0"] = b0_range(vehicle, scenario)
    fixed = dict(base_parameters or {})
    space = SearchSpace({k: v for k, v in ranges.items() if k not in fixed})
    history: list[float] = []
    simulated: list[float] = []
    best: dict = {"cost": math.inf, "x": None}

    def spent() -> bool:
        return len(simulated) >= setup.budget or len(history) >= SCREENED_CAP * setup.budget

    def cost(x: np.ndarray) -> float:
        x = np.clip(x, 0.0, 1.0)
        params = {**fixed, **space.params(x)}
        value = tuning_cost(scenario, vehicle, name, params, plant, **terms)
        history.append(value)
        if not UNSTABLE_COST <= value < FAILED_COST:
            simulated.append(value)
            if progress is not None:
                progress(name, len(simulated), min(best["cost"], value))
        if value < best["cost"]:
            best.update(cost=value, x=x)
        return value

    start = time.perf_counter()
    sobol = qmc.Sobol(len(space.names), scramble=True, seed=setup.seed)
    for x in sobol.random(setup.initial):
        cost(x)  # `initial` points, whether simulated or screened out
    es = cma.CMAEvolutionStrategy(
        best["x"],
        CMA_SIGMA0,
        {
            "bounds": [0.0, 1.0],
            "seed": setup.seed + 1,  # cma takes seed 0 as "random"
            "verbose": -9,
        },
    )
    while not spent():
        # the last generation may be cut short by the budget; what it evaluated still counts
        values: list[float] = []
        xs = es.ask()
        for x in xs:
            values.append(cost(np.asarray(x)))
            if spent():
                break
        if len(values) == es.popsize:
            es.tell(xs, values)
    parameters = {**fixed, **space.params(best["x"])}
    checks = (
        {}
        if tracking is None
        else {"tracking": tracking_check(tracking, vehicle, name, parameters)}
    )
    return {
        **checks,
        "controller": name,
        "parameters": parameters,
        "tuned_over": space.names,
        "cost": float(best["cost"]),
        "evaluations": len(simulated),
        "screened_out": len(history) - len(simulated),
        "seconds": time.perf_counter() - start,
        "radius": spectral_radius(plant, vehicle, scenario, name, parameters),
        "clean_step": clean_step_check(scenario, vehicle, name, parameters),
    }


def print_progress(name: str, done: int, best: float) -> None:
    """Progress of a tuning worker on stderr, every 20 evaluations."""
    if done % 20 == 0:
        print(f"  {name}: {done} evaluations, best cost {best:.4g}", file=sys.stderr, flush=True)


def _tune_one(args: tuple[TuningSetup, str, dict | None], folder: Path) -> dict:
    setup, name, base = args
    return tune_controller(setup, name, progress=print_progress, base_parameters=base)


def tune_all(
    setup: TuningSetup,
    names: list[str],
    workers: int | None = None,
    scheduler: str | None = None,
) -> list[dict]:
    """Tune the named controllers through the batch engine (one controller per task); those
    that extend another (EXTENDS) after it, on top of its result (or of its shipped tuning)."""
    from auvsim.experiments.tuned import tuned_parameters

    first = [n for n in names if n not in EXTENDS]
    later = [n for n in names if n in EXTENDS]
    with tempfile.TemporaryDirectory(prefix="auvsim-tune-") as tmp:  # tuning writes no files
        results = _tune_batch(setup, [(n, None) for n in first], Path(tmp), workers, scheduler)
        done = {r["controller"]: r["parameters"] for r in results}
        bases = []
        for n in later:
            base = done.get(EXTENDS[n]) or tuned_parameters(
                load_vehicle(setup.vehicle).name, EXTENDS[n], setup.profile
            )
            if not base:
                raise InputError(f"tune {EXTENDS[n]} before {n}, which extends it")
            bases.append((n, base))
        if bases:
            results += _tune_batch(setup, bases, Path(tmp), workers, scheduler)
    return results


def _tune_batch(
    setup: TuningSetup, jobs: list, folder: Path, workers: int | None, scheduler: str | None
) -> list[dict]:
    tasks = [
        Task({"command": "tune", "setup": repr(setup), "controller": n, "base": b},
             _tune_one, (setup, n, b))
        for n, b in jobs
    ]  # fmt: skip
    return run_batch(tasks, folder, "auvsim tune", workers, scheduler, unit="controllers")


def q(text: str) -> str:
    """A TOML basic string: JSON's string escapes are TOML's, so any name reads back."""
    return json.dumps(str(text))


TUNED_HEADER = (
    "# Tuned heading-controller parameters, written by `auvsim tune`. Do not edit by hand:"
)


def write_tuned(path: Path, setup: TuningSetup, results: list[dict], existing: dict) -> Path:
    """Merge results for setup.vehicle and setup.profile into the tuned-parameters file (TOML),
    atomically."""
    vehicle_name = load_vehicle(setup.vehicle).name
    data = {k: v for k, v in existing.items() if k != "meta"}
    profile = data.setdefault(vehicle_name, {}).setdefault(setup.profile, {})
    for r in results:
        profile[r["controller"]] = r["parameters"]
    meta = {v: dict(m) for v, m in existing.get("meta", {}).items()}
    old = meta.setdefault(vehicle_name, {}).get(setup.profile, {})
    meta[vehicle_name][setup.profile] = {
        "scenario": setup.scenario_name,
        "budget": setup.budget,
        "initial": setup.initial,
        "seed": setup.seed,
        "cost": {**old.get("cost", {}), **{r["controller"]: r["cost"] for r in results}},
        "radius": {**old.get("radius", {}), **{r["controller"]: r["radius"] for r in results}},
        "clean_step_at_limit": {
            **old.get("clean_step_at_limit", {}),
            **{r["controller"]: r["clean_step"]["at_limit_second_half"] for r in results},
        },
        "clean_step_rudder_std_deg": {
            **old.get("clean_step_rudder_std_deg", {}),
            **{r["controller"]: r["clean_step"]["rudder_std_last_quarter_deg"] for r in results},
        },
    }
    for key, part in (
        ("tracking_rmse_deg", "rmse_deg"),
        ("tracking_rudder_travel_deg_s", "rudder_travel_deg_s"),
    ):
        tracked = {r["controller"]: r["tracking"][part] for r in results if "tracking" in r}
        if tracked or key in old:
            meta[vehicle_name][setup.profile][key] = {**old.get(key, {}), **tracked}
    lines = [
        TUNED_HEADER,
        "# rerun the tuner (its procedure: auvsim/experiments/tuning.py, docs/experiments.md).",
    ]
    for vehicle, profiles in meta.items():
        for name, m in profiles.items():
            lines += ["", f"[meta.{q(vehicle)}.{q(name)}]"]
            lines += [
                f"scenario = {q(m['scenario'])}",
                f"budget = {m['budget']}",
                f"initial = {m['initial']}",
                f"seed = {m['seed']}",
            ]
            for key in (
                "cost",
                "radius",
                "clean_step_at_limit",
                "clean_step_rudder_std_deg",
                "tracking_rmse_deg",
                "tracking_rudder_travel_deg_s",
            ):
                if key in m:
                    cells = ", ".join(f"{q(c)} = {float(v)!r}" for c, v in m[key].items())
                    lines.append(f"{key} = {{ {cells} }}")
    for vehicle, profiles in data.items():
        for name, per_controller in profiles.items():
            for controller, params in per_controller.items():
                lines += ["", f"[{q(vehicle)}.{q(name)}.{q(controller)}]"]
                lines += [f"{q(k)} = {float(v)!r}" for k, v in sorted(params.items())]
    text = "\n".join(lines) + "\n"
    return atomic_write(path, lambda f: f.write(text))

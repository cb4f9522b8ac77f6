"""Fair tuning: every controller tuned by the same optimiser, cost, budget and scenario.

Procedure (docs/experiments.md):
- scenario: `tuning` (30 deg heading change, then a current switched on), at the vehicle's
  nominal speed;
- cost J = ITAE / T^2 + overshoot + 0.01 * rudder travel per second, with ITAE the integral of
  t |psi_d - psi| dt in deg s^2 over the run of length T, overshoot in deg, rudder travel in
  deg; a run that diverges or fails costs 1e6;
- search space: each controller's own tuning ranges (controllers.tuning_ranges), log-scaled
  where a range spans a decade or more and starts above zero, cubic where it starts at zero;
- one tuning per vehicle and profile: "simulation" (scenario `tuning`, 1.5 m/s, h = 0.1 s)
  and "lake" (scenario `tuning_lake`, 0.5 m/s, h = 0.25 s, sea-state stand-in); a scenario
  names the profile whose parameters it uses;
- optimiser: a scrambled Sobol sample of `initial` points (seeded), then bounded Nelder-Mead
  from the best point until the budget of evaluations is spent; the same budget for every
  controller.
"""

import json
import math
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import minimize
from scipy.stats import qmc

import controllers
from auvsim.errors import AuvsimError, InputError
from auvsim.experiments.runner import run_scenario, unwrapped_desired_deg
from auvsim.experiments.scenarios import load_scenario
from auvsim.outputs import atomic_write
from auvsim.vehicles.vehicle import load_vehicle
from auvsim.workers import process_pool

FAILED_COST = 1e6
RUDDER_WEIGHT_PER_DEG_S = 0.01


PROFILE_SCENARIOS = {"simulation": "tuning", "lake": "tuning_lake"}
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


def tuning_cost(scenario, vehicle, name: str, params: dict[str, float]) -> float:
    try:
        result = run_scenario(scenario, name, vehicle, params)
    except (AuvsimError, ValueError, FloatingPointError):
        return FAILED_COST
    traj = result.trajectory
    t = traj["t_s"]
    error = np.abs(unwrapped_desired_deg(traj) - traj["heading_unwrapped_deg"])
    duration = t[-1] - t[0]
    itae = float(np.trapezoid(t * error, t)) / duration**2
    travel = result.metrics["rudder_travel_deg"] / duration
    cost = itae + result.metrics["overshoot_deg"] + RUDDER_WEIGHT_PER_DEG_S * travel
    return cost if math.isfinite(cost) else FAILED_COST


def tune_controller(
    setup: TuningSetup,
    name: str,
    progress: Callable[[str, int, float], None] | None = None,
    base_parameters: dict[str, float] | None = None,
) -> dict:
    if setup.initial >= setup.budget or setup.initial < 2:
        raise InputError(
            f"tuning: initial ({setup.initial}) must be in [2, budget = {setup.budget})"
        )
    vehicle = load_vehicle(setup.vehicle)
    scenario = load_scenario(setup.scenario_name)
    ranges = controllers.tuning_ranges(name)
    fixed = dict(base_parameters or {})
    space = SearchSpace({k: v for k, v in ranges.items() if k not in fixed})
    history: list[float] = []

    def cost(x: np.ndarray) -> float:
        if len(history) >= setup.budget:
            return FAILED_COST  # Nelder-Mead may ask once more than maxfev
        value = tuning_cost(scenario, vehicle, name, {**fixed, **space.params(x)})
        history.append(value)
        if progress is not None:
            progress(name, len(history), min(history))
        return value

    start = time.perf_counter()
    sobol = qmc.Sobol(len(space.names), scramble=True, seed=setup.seed)
    points = sobol.random(setup.initial)
    costs = [cost(x) for x in points]
    best = points[int(np.argmin(costs))]
    polish = minimize(
        cost,
        best,
        method="Nelder-Mead",
        bounds=[(0.0, 1.0)] * len(space.names),
        options={"maxfev": setup.budget - setup.initial, "xatol": 1e-4, "fatol": 1e-6},
    )
    x_best = polish.x if polish.fun <= min(costs) else best
    return {
        "controller": name,
        "parameters": {**fixed, **space.params(x_best)},
        "tuned_over": space.names,
        "cost": float(min(min(costs), polish.fun)),
        "evaluations": len(history),
        "seconds": time.perf_counter() - start,
    }


def print_progress(name: str, done: int, best: float) -> None:
    """Progress of a tuning worker on stderr, every 20 evaluations."""
    if done % 20 == 0:
        print(f"  {name}: {done} evaluations, best cost {best:.4g}", file=sys.stderr, flush=True)


def _tune_one(args: tuple[TuningSetup, str, dict | None]) -> dict:
    setup, name, base = args
    return tune_controller(setup, name, progress=print_progress, base_parameters=base)


def tune_all(setup: TuningSetup, names: list[str], workers: int = 2) -> list[dict]:
    """Tune the named controllers in parallel processes (one controller per task); those that
    extend another (EXTENDS) after it, on top of its result (or of its shipped tuning)."""
    from auvsim.experiments.tuned import tuned_parameters

    first = [n for n in names if n not in EXTENDS]
    later = [n for n in names if n in EXTENDS]
    with process_pool(workers) as pool:
        results = list(pool.map(_tune_one, [(setup, n, None) for n in first]))
        done = {r["controller"]: r["parameters"] for r in results}
        bases = []
        for n in later:
            base = done.get(EXTENDS[n]) or tuned_parameters(
                load_vehicle(setup.vehicle).name, EXTENDS[n], setup.profile
            )
            if not base:
                raise InputError(f"tune {EXTENDS[n]} before {n}, which extends it")
            bases.append(base)
        jobs = [(setup, n, b) for n, b in zip(later, bases, strict=True)]
        results += list(pool.map(_tune_one, jobs))
    return results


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
    }
    lines = [
        TUNED_HEADER,
        "# rerun the tuner (its procedure: auvsim/experiments/tuning.py, docs/experiments.md).",
    ]
    for vehicle, profiles in meta.items():
        for name, m in profiles.items():
            costs = ", ".join(f"{q(c)} = {v!r}" for c, v in m["cost"].items())
            lines += ["", f"[meta.{q(vehicle)}.{q(name)}]"]
            lines += [
                f"scenario = {q(m['scenario'])}",
                f"budget = {m['budget']}",
                f"initial = {m['initial']}",
                f"seed = {m['seed']}",
                f"cost = {{ {costs} }}",
            ]
    for vehicle, profiles in data.items():
        for name, per_controller in profiles.items():
            for controller, params in per_controller.items():
                lines += ["", f"[{q(vehicle)}.{q(name)}.{q(controller)}]"]
                lines += [f"{q(k)} = {float(v)!r}" for k, v in sorted(params.items())]
    text = "\n".join(lines) + "\n"
    return atomic_write(path, lambda f: f.write(text))

"""Monte Carlo comparison (`auvsim compare`): each scenario over N seeds of its random parts
and optionally M plants from a Latin hypercube over the coefficient errors, the mean and a 95 %
bootstrap interval per metric, and the paper's orderings decided by a paired test.

Seeds: seed 0 is the scenario as written (the one run of the paper's tables); seed k > 0 gives
each random part (wave phases, heading noise, Gauss-Markov current) the seed
SeedSequence([its seed, k]), so the parts stay independent of each other and of k. A scenario
without random parts is the same run for every seed: it runs once per plant. Every controller
meets the same seeds and plants, so its samples pair with every other's (Wilcoxon signed-rank).

A run that stops (the hull broke the surface or reached the bottom: SimulationDiverged with
stopped) is a result, not a failure: its summary says when and why, with no metrics (a
truncated run's IAE is not a whole run's). Aggregates are over the runs that finished, each
cell counting its stopped runs; an ordering pairs the seeds both controllers finished. A
divergence (a non-finite or absurd state) still fails the batch.
"""

import csv
import functools
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from auvsim import __version__, jsonio
from auvsim.errors import InputError
from auvsim.experiments import plant_box, robustness
from auvsim.experiments.paper_plan import quick_version
from auvsim.experiments.runner import check_start, run_or_stop, tuning_mismatch
from auvsim.experiments.scenarios import Scenario, load_scenario
from auvsim.experiments.tuned import tuned_parameters
from auvsim.outputs import atomic_write, keep_for_resume, previous_staging, result_set
from auvsim.physics.water.waves import IrregularSea
from auvsim.vehicles.vehicle import DEFAULT_VEHICLE, load_vehicle
from auvsim.workers import DONE_SUFFIX, Task, forget_done, run_batch, spec_digest

CONFIDENCE = 0.95
ALPHA = 0.05  # an ordering is decided when the one-sided p-value is below this
BOOTSTRAP_RESAMPLES = 9999
BOOTSTRAP_SEED = 0  # the interval is a function of the sample only: reruns give the same one
PLANT_SEED = 0
# The Latin hypercube spans the box of the robustness corners (docs/experiments.md).
PLANT_BOX = (plant_box.RUDDER_FACTORS, plant_box.YAW_DAMPING_FACTORS, plant_box.MUNK_FACTORS)


def random_parts(s: Scenario) -> tuple[str, ...]:
    """The parts of a scenario that a seed changes."""
    parts = []
    if s.waves is not None:
        parts.append("waves")
    if any(isinstance(p, IrregularSea) for p in s.water.parts):
        parts.append("irregular sea")
    if s.heading_noise_deg > 0.0:
        parts.append("heading noise")
    if s.sensors is not None:
        parts.append("navigation sensors")
    if s.current.gauss_markov is not None:
        parts.append("current variation")
    return tuple(parts)


def derived_seed(base: int, k: int) -> int:
    """Seed k of a random part whose scenario seed is `base` (k = 0: `base` itself)."""
    if k == 0:
        return base
    return int(np.random.SeedSequence([base, k]).generate_state(1, np.uint32)[0])


def seeded(s: Scenario, k: int) -> Scenario:
    """The scenario with seed k of every random part."""
    waves = replace(s.waves, seed=derived_seed(s.waves.seed, k)) if s.waves else None
    gm = s.current.gauss_markov
    current = s.current
    if gm is not None:
        current = replace(current, gauss_markov=replace(gm, seed=derived_seed(gm.seed, k)))
    water = replace(s.water, parts=tuple(
        replace(p, seed=derived_seed(p.seed, k)) if isinstance(p, IrregularSea) else p
        for p in s.water.parts
    ))  # fmt: skip
    sensors = s.sensors and replace(s.sensors, seed=derived_seed(s.sensors.seed, k))
    return replace(s, waves=waves, current=current, water=water, sensors=sensors,
                   noise_seed=derived_seed(s.noise_seed, k))  # fmt: skip


def latin_plants(m: int, seed: int = PLANT_SEED) -> list[robustness.PlantError]:
    """M plants, a Latin hypercube over the box of coefficient factors."""
    from scipy.stats import qmc  # here and below: scipy.stats is about a second of import,
    # which the workers (runs only) need not pay

    unit = qmc.LatinHypercube(d=len(PLANT_BOX), seed=seed).random(m)
    lows, highs = zip(*PLANT_BOX, strict=True)
    return [robustness.PlantError(*map(float, row)) for row in qmc.scale(unit, lows, highs)]


def mean_interval(values: np.ndarray, confidence: float = CONFIDENCE) -> tuple[float, float, float]:
    """The mean and its bootstrap interval (BCa, scipy.stats.bootstrap). A sample with no
    spread (one value, or a scenario without random parts) has the point as interval."""
    from scipy import stats

    v = np.asarray(values, dtype=float)
    mean = float(np.mean(v))
    if len(v) < 2 or np.ptp(v) == 0.0 or not np.all(np.isfinite(v)):
        return mean, mean, mean
    res = stats.bootstrap(
        (v,), np.mean, confidence_level=confidence, n_resamples=BOOTSTRAP_RESAMPLES,
        method="BCa", rng=np.random.default_rng(BOOTSTRAP_SEED),
    )  # fmt: skip
    low, high = res.confidence_interval
    if not (math.isfinite(low) and math.isfinite(high)):  # BCa degenerate: percentile instead
        res = stats.bootstrap(
            (v,), np.mean, confidence_level=confidence, n_resamples=BOOTSTRAP_RESAMPLES,
            method="percentile", rng=np.random.default_rng(BOOTSTRAP_SEED),
        )  # fmt: skip
        low, high = res.confidence_interval
    return mean, float(low), float(high)


def lower_p_value(a: np.ndarray, b: np.ndarray) -> float:
    """One-sided p-value of the Wilcoxon signed-rank test that `a` is lower than `b`, paired
    sample by sample; 1.0 when every pair is equal (nothing says a is lower), 0.0 for a single
    pair with a lower (one deterministic run: the ordering is exact)."""
    from scipy import stats

    d = np.asarray(a, float) - np.asarray(b, float)
    if np.all(d == 0.0):
        return 1.0
    if len(d) == 1:
        return 0.0 if d[0] < 0 else 1.0
    return float(stats.wilcoxon(a, b, alternative="less").pvalue)


# -- the runs ------------------------------------------------------------------------------
@dataclass(frozen=True)
class Case:
    """One run of the comparison: a scenario's seed on a plant, with a controller."""

    scenario: str  # a shipped name or a TOML path
    controller: str
    vehicle: str  # name or folder
    seed: int
    plant: robustness.PlantError | None  # None: the nominal vehicle
    quick: bool = False


@functools.cache
def scenario_of(name: str) -> Scenario:
    """load_scenario, once a process: a batch plans hundreds of runs of a few scenarios."""
    return load_scenario(name)


@functools.cache
def vehicle_name_of(vehicle: str) -> str:
    """The name of a vehicle given by name or folder, loaded once a process."""
    return load_vehicle(vehicle).name


def _scenario(case: Case) -> Scenario:
    s = seeded(scenario_of(case.scenario), case.seed)
    return quick_version(s) if case.quick else s


def spec(case: Case) -> dict:
    """What a run is (for resume): its names and what it reads, so an edit runs it again."""
    s = _scenario(case)
    tuned = tuned_parameters(vehicle_name_of(case.vehicle), case.controller, s.tuning_profile)
    return {
        "command": "compare",
        "version": __version__,
        "scenario": case.scenario,
        "controller": case.controller,
        "vehicle": case.vehicle,
        "seed": case.seed,
        "plant": None if case.plant is None else case.plant.slug,
        "quick": case.quick,
        "inputs": spec_digest({"scenario": repr(s), "tuned": tuned}),
    }


def run_case(case: Case, folder: Path) -> dict:
    """On a worker: one run; its summary (metrics included) written as <digest>.json."""
    vehicle = load_vehicle(case.vehicle)
    plant = case.plant.plant(vehicle) if case.plant is not None else None
    label = case.plant.label if case.plant is not None else "nominal"
    # a stop is this run's result (no metrics, its "stopped"); a divergence fails the batch
    result = run_or_stop(_scenario(case), case.controller, vehicle, plant, label)
    summary = {**spec(case), "metrics": with_closeness(result.metrics)}
    if result.stopped is not None:
        summary["stopped"] = result.stopped
    atomic_write(folder / f"{spec_digest(spec(case))}.json",
                 lambda f: f.write(jsonio.dumps(summary, indent=2)))  # fmt: skip
    return summary


def with_closeness(metrics: dict[str, float]) -> dict[str, float]:
    """The metrics and, where RMS is there, its distance to the desired RMS (how the paper
    ranks an RMS column)."""
    out = dict(metrics)
    if "rms_deg" in out and "desired_rms_deg" in out:
        out["rms_closeness_deg"] = abs(out["rms_deg"] - out["desired_rms_deg"])
    return out


def cases(
    scenarios: list[str],
    controllers_: list[str],
    vehicle: str | None,
    seeds: int,
    plants: int,
    quick: bool = False,
) -> list[Case]:
    """Every controller on every scenario's seeds (one if it has no random part) and plants
    (the nominal vehicle if `plants` is 0), on `vehicle`, else (None) each scenario's own
    vehicle (as `auvsim run`: the scenario's `vehicle`, else the default)."""
    chosen = latin_plants(plants) if plants else [None]
    out = []
    for name in scenarios:
        scenario = scenario_of(name)
        n = seeds if random_parts(scenario) else 1
        plant = load_vehicle(vehicle or scenario.vehicle or DEFAULT_VEHICLE)
        try:  # refused before any run, as `auvsim run` refuses it
            check_start(scenario, plant)
        except InputError as exc:
            raise InputError(f"{name}: {exc}") from None
        if (note := tuning_mismatch(scenario, plant)) is not None:
            print(note, file=sys.stderr)
        # by folder, so that workers started elsewhere find a vehicle given by a relative path
        v = vehicle or str(plant.folder)
        out += [
            Case(name, c, v, k, p, quick)
            for p in chosen
            for k in range(n)
            for c in controllers_
        ]
    return out


def run_cases(
    all_cases: list[Case], folder: Path, workers: int | None, scheduler: str | None,
    label: str = "auvsim compare", previous: Path | None = None,
) -> list[dict]:  # fmt: skip
    tasks = [Task(spec(c), run_case, c) for c in all_cases]
    return run_batch(tasks, folder, label, workers, scheduler, previous=previous)


# -- the statistics --------------------------------------------------------------------------
class Sample(dict):
    """A (scenario, controller) cell: metric -> values over its finished runs, ordered by
    (plant, seed); `runs` holds those runs' (plant, seed), which pair one controller's values
    with another's, and `stops` the stopped runs (seed, plant, time_s, reason)."""

    def __init__(self, metrics: dict[str, np.ndarray], runs: list[tuple[str, int]],
                 stops: list[dict]):  # fmt: skip
        super().__init__(metrics)
        self.runs = runs
        self.stops = stops

    @property
    def total(self) -> int:
        """The cell's runs, finished or stopped."""
        return len(self.runs) + len(self.stops)


def samples(summaries: list[dict]) -> dict[tuple[str, str], Sample]:
    """(scenario, controller) -> its Sample, the runs ordered by (plant, seed) so that every
    controller's i-th run comes from the same water and plant."""
    rows: dict[tuple[str, str], list[dict]] = {}
    for s in summaries:
        rows.setdefault((s["scenario"], s["controller"]), []).append(s)
    out = {}
    for key, runs in rows.items():
        runs.sort(key=lambda r: (str(r["plant"]), r["seed"]))
        done = [r for r in runs if not r.get("stopped")]
        names = done[0]["metrics"].keys() if done else ()
        out[key] = Sample(
            {m: np.array([r["metrics"][m] for r in done], dtype=float) for m in names},
            [(str(r["plant"]), r["seed"]) for r in done],
            [{"seed": r["seed"], "plant": r["plant"], **r["stopped"]} for r in runs
             if r.get("stopped")],
        )  # fmt: skip
    return out


def stops_list(by_key: dict[tuple[str, str], Sample]) -> list[dict]:
    """Every stopped run: scenario, controller, seed, plant, time_s, reason."""
    return [{"scenario": scenario, "controller": controller, **stop,
             "plant": stop["plant"] or "nominal"}
            for (scenario, controller), cell in sorted(by_key.items()) for stop in cell.stops]


def summary_table(by_key: dict[tuple[str, str], Sample]) -> list[dict]:
    """Per scenario, controller and metric: n (finished runs), n_stopped, the mean and its
    95 % interval over the finished runs. A cell whose every run stopped has n = 0 and NaN
    statistics in each metric its scenario's other cells have ("-" if none has any)."""
    names: dict[str, dict[str, None]] = {}
    common = common_runs(by_key)
    for (scenario, _), cell in by_key.items():
        names.setdefault(scenario, {}).update(dict.fromkeys(cell))
    rows = []
    for (scenario, controller), cell in sorted(by_key.items()):
        shared = [i for i, run in enumerate(cell.runs) if run in common[scenario]]
        for metric in names[scenario] or ["-"]:
            values = cell.get(metric, np.array([]))
            mean, low, high = mean_interval(values) if len(values) else (math.nan,) * 3
            on_common = values[shared] if len(values) else values
            rows.append({
                "scenario": scenario, "controller": controller, "metric": metric,
                "n": len(values), "n_stopped": len(cell.stops), "mean": mean, "ci_low": low,
                "ci_high": high, "n_common": len(on_common),
                "mean_common": float(np.mean(on_common)) if len(on_common) else math.nan,
            })  # fmt: skip
    return rows


def common_runs(by_key: dict[tuple[str, str], Sample]) -> dict[str, set[tuple[str, int]]]:
    """Per scenario, the runs (plant, seed) every one of its controllers finished: where
    stops differ between controllers, their cells' means are over different water, and only
    these compare like with like (a newcomer's find: a controller that stopped on a hard
    seed looked better than one that finished it)."""
    out: dict[str, set[tuple[str, int]]] = {}
    for (scenario, _), cell in by_key.items():
        runs = set(cell.runs)
        out[scenario] = out[scenario] & runs if scenario in out else runs
    return out


def paired(a: Sample, b: Sample, metric: str) -> tuple[np.ndarray, np.ndarray] | None:
    """Two cells' values of `metric` on the runs (plant, seed) both finished, in the same
    order; None if either has no such metric or no run is common."""
    if metric not in a or metric not in b:
        return None
    where = {run: i for i, run in enumerate(b.runs)}
    both = [(i, where[run]) for i, run in enumerate(a.runs) if run in where]
    if not both:
        return None
    i, j = (list(k) for k in zip(*both, strict=True))
    return a[metric][i], b[metric][j]


def paper_orderings(by_key: dict, tables: dict) -> list[dict]:
    """Each pair the paper ranks strictly in a column of a table whose scenario ran: does the
    paper's better method have the lower metric on the seeds both finished (one-sided
    Wilcoxon)?"""
    out = []
    for key, t in tables.items():
        if not key.startswith("table"):
            continue
        for i, column in enumerate(t["columns"]):
            metric = "rms_closeness_deg" if column == "rms_deg" and "desired_rms" in t else column
            paper = {c: float(t[c][i]) for c in t if isinstance(t[c], list) and c != "columns"}
            if column == "rms_deg" and "desired_rms" in t:
                paper = {c: abs(v - t["desired_rms"]) for c, v in paper.items()}
            names = [c for c in paper if (t["scenario"], c) in by_key]
            for j, a in enumerate(names):
                for b in names[j + 1 :]:
                    if paper[a] == paper[b]:
                        continue
                    better, worse = (a, b) if paper[a] < paper[b] else (b, a)
                    pair = paired(by_key[(t["scenario"], better)],
                                  by_key[(t["scenario"], worse)], metric)  # fmt: skip
                    if pair is None:
                        continue
                    x, y = pair
                    if not np.all(np.isfinite(np.r_[x, y])):
                        continue
                    runs = max(by_key[(t["scenario"], c)].total for c in (better, worse))
                    if runs == 1:  # one run of a scenario with no random part: exact
                        p = reverse = None
                        holds, reversed_ = bool(x[0] < y[0]), bool(x[0] > y[0])
                    elif len(x) < 2:  # stops left one common run of many: no test can tell
                        p = reverse = math.nan
                        holds = reversed_ = False
                    else:
                        p, reverse = lower_p_value(x, y), lower_p_value(y, x)
                        holds, reversed_ = p < ALPHA, reverse < ALPHA
                    out.append({
                        "table": key, "scenario": t["scenario"], "metric": metric,
                        "better": better, "worse": worse, "n": len(x), "p_value": p,
                        "holds": holds, "reverse_p_value": reverse, "reversed": reversed_,
                    })  # fmt: skip
    return out


# -- the result set --------------------------------------------------------------------------
def run_compare(
    out: Path,
    scenarios: list[str],
    controllers_: list[str],
    vehicle: str | None,
    seeds: int,
    plants: int = 0,
    workers: int | None = None,
    scheduler: str | None = None,
    force: bool = False,
    resume: bool = False,
) -> Path:
    """The comparison as one result set: runs/<digest>.json (one a run, written by its
    worker), samples.csv, summary.csv, orderings.csv, comparison.json, report.md and a box
    plot per scenario and metric in figures/."""
    from auvsim.experiments.paper_report import paper_tables

    command = f"compare {' '.join(scenarios)} --seeds {seeds} --plant-uncertainty {plants}"
    with result_set(out, command, force, resume=resume) as staging:
        keep_for_resume(staging, f"runs/*{DONE_SUFFIX}")
        runs = staging / "runs"
        runs.mkdir(exist_ok=True)
        previous = previous_staging(staging)
        todo = cases(scenarios, controllers_, vehicle, seeds, plants)
        vehicles = {c.scenario: vehicle_name_of(c.vehicle) for c in todo}
        summaries = run_cases(
            todo, runs, workers, scheduler, previous=previous and previous / "runs"
        )
        by_key = samples(summaries)
        table = summary_table(by_key)
        orderings = paper_orderings(by_key, paper_tables())
        stops = stops_list(by_key)
        _write_csv(staging / "samples.csv", _sample_rows(summaries))
        _write_csv(staging / "summary.csv", table)
        _write_csv(staging / "orderings.csv", orderings, ORDERING_COLUMNS)
        doc = {"seeds": seeds, "plants": plants, "confidence": CONFIDENCE, "alpha": ALPHA,
               "summary": table, "orderings": orderings, "stopped_runs": len(stops),
               "stops": stops}  # fmt: skip
        (staging / "comparison.json").write_text(jsonio.dumps(doc, indent=2))
        (staging / "report.md").write_text(report_markdown(scenarios, vehicles, seeds, plants,
                                                           table, orderings, stops))  # fmt: skip
        box_figures(staging / "figures", by_key, controllers_)
        forget_done(runs)  # last: a failure before this can still be resumed
    return Path(out)


def _sample_rows(summaries: list[dict]) -> list[dict]:
    """A row a run; a stopped run's has its time and reason and no metric (empty cells)."""
    return [
        {"scenario": s["scenario"], "controller": s["controller"], "seed": s["seed"],
         "plant": s["plant"] or "nominal",
         "stopped_at_s": s["stopped"]["time_s"] if "stopped" in s else "",
         "stop_reason": s["stopped"]["reason"] if "stopped" in s else "", **s["metrics"]}
        for s in summaries
    ]  # fmt: skip


# orderings.csv's columns, written even when no ordering was made (a file with a header)
ORDERING_COLUMNS = ("table", "scenario", "metric", "better", "worse", "n", "p_value", "holds",
                    "reverse_p_value", "reversed")  # fmt: skip


def _write_csv(path: Path, rows: list[dict], columns: Sequence[str] = ()) -> None:
    names = list(dict.fromkeys(k for r in rows for k in r)) or list(columns)

    def write(f) -> None:
        w = csv.DictWriter(f, names)
        w.writeheader()
        # + 0.0: a negative zero is written 0.0
        w.writerows({k: v + 0.0 if isinstance(v, float) else v for k, v in r.items()} for r in rows)

    atomic_write(path, write)


def cell_text(row: dict) -> str:
    """A summary row's cell: its interval text, or that every run of the cell stopped."""
    if row["n"] == 0:
        return f"all {row['n_stopped']} stopped"
    return interval_text(row["mean"], row["ci_low"], row["ci_high"])


def interval_text(mean: float, low: float, high: float) -> str:
    """A cell: mean [95 % interval]; n/a where a run has no value (a step never settled)."""
    if not math.isfinite(mean):
        return "n/a"
    if low == high:
        return f"{mean:.4g}"
    return f"{mean:.4g} [{low:.4g}, {high:.4g}]"


def number_text(value: float) -> str:
    """A mean over common runs: n/a where there is none."""
    return f"{value:.4g}" if math.isfinite(value) else "n/a"


def shared_stops(stops: Sequence[dict], controllers: int) -> set[tuple[str, int]]:
    """The runs (plant, seed) that stopped for every one of a scenario's controllers."""
    count: dict[tuple[str, int], int] = {}
    for s in stops:
        key = (str(s["plant"] or "nominal"), s["seed"])
        count[key] = count.get(key, 0) + 1
    return {key for key, n in count.items() if n == controllers}


def count_text(row: dict) -> str:
    """A cell's stopped runs: "k of N"."""
    return f"{row['n_stopped']} of {row['n'] + row['n_stopped']}"


def report_markdown(
    scenarios: list[str], vehicles: dict[str, str], seeds: int, plants: int, table: list[dict],
    orderings: list[dict], stops: Sequence[dict] = (),
) -> str:  # fmt: skip
    """vehicles: each scenario's vehicle name; stops: stops_list's."""
    lines = [
        "# Monte Carlo comparison", "",
        f"Each scenario over N = {seeds} seeds of its random parts (one run if it has none)"
        + (f", on {plants} plants from a Latin hypercube over the coefficient factors"
           if plants else ", on the nominal plant")
        + f". Cells: mean [{CONFIDENCE:.0%} BCa bootstrap interval] over the runs that "
        "finished; a run that stopped (its hull broke the surface or reached the bottom) is "
        "counted in the row `stopped runs` and listed with its time and reason, and has no "
        "metric. Orderings: one-sided Wilcoxon signed-rank on the paired samples (the seeds "
        f"both controllers finished), held when p < {ALPHA}.", "",
    ]  # fmt: skip
    if 0.5**seeds >= ALPHA:  # exact Wilcoxon on N pairs: p >= 1/2^N
        lines += [f"With N = {seeds} seeds the smallest possible p is 1/2^{seeds} = "
                  f"{0.5**seeds:.3g}, not below {ALPHA}: no ordering of a scenario with "
                  f"random parts can hold or be reversed here; use --seeds "
                  f"{math.floor(math.log2(1 / ALPHA)) + 1} or more.", ""]  # fmt: skip
    for name in scenarios:
        parts = random_parts(load_scenario(name))
        lines += [f"## {name}", "", f"Vehicle: {vehicles[name]}. "
                  f"Random parts: {', '.join(parts) or 'none'}.", ""]  # fmt: skip
        rows = [r for r in table if r["scenario"] == name]
        metrics = list(dict.fromkeys(r["metric"] for r in rows))
        ctrls = list(dict.fromkeys(r["controller"] for r in rows))
        cell = {(r["controller"], r["metric"]): r for r in rows}
        lines += ["| metric | " + " | ".join(ctrls) + " |", "|---" * (len(ctrls) + 1) + "|"]
        for m in metrics:
            cells = [cell_text(cell[c, m]) for c in ctrls]
            lines.append(f"| {m} | " + " | ".join(cells) + " |")
        mine_stops = [s for s in stops if s["scenario"] == name]
        if mine_stops:
            first = {c: cell[c, metrics[0]] for c in ctrls}
            lines.append("| stopped runs | " + " | ".join(count_text(first[c]) for c in ctrls)
                         + " |")  # fmt: skip
            if any(cell[c, m]["n"] != cell[c, m]["n_common"] for c in ctrls for m in metrics):
                k = first[ctrls[0]]["n_common"]
                lines += ["", f"The controllers stopped on different runs, so the cells above "
                          f"are means over different water. Over the {k} run(s) every "
                          "controller finished (compare these):", "",
                          "| metric | " + " | ".join(ctrls) + " |",
                          "|---" * (len(ctrls) + 1) + "|"]  # fmt: skip
                for m in metrics:
                    lines.append(f"| {m} | " + " | ".join(
                        number_text(cell[c, m]["mean_common"]) for c in ctrls) + " |")
            shared = shared_stops(mine_stops, len(ctrls))
            lines += ["", "Stopped runs (no metric computed over a partial run):", ""]
            if shared:
                lines += [f"{len(shared)} run(s) stopped for every controller ("
                          + ", ".join(f"seed {seed}" for _, seed in sorted(shared)) + "): there "
                          "the sea and the depth/pitch hold every controller shares, not the "
                          "heading law, decided it.", ""]  # fmt: skip
            lines += [f"- {s['controller']}, seed {s['seed']}, plant {s['plant'] or 'nominal'}: "
                      f"at {s['time_s']:.2f} s, {s['reason']}" for s in mine_stops]  # fmt: skip
        mine = [o for o in orderings if o["scenario"] == name]
        if mine:
            lines += ["", "The paper's orderings:", ""]
            lines += [ordering_line(o) for o in mine]
        lines.append("")
    return "\n".join(lines)


def ordering_line(o: dict) -> str:
    """The paper's `better < worse`: held, reversed (the opposite shown), or neither."""
    word = "holds" if o["holds"] else "reversed" if o["reversed"] else "not shown"
    if o["p_value"] is None:
        why = "one deterministic run, exact"
    elif not math.isfinite(o["p_value"]):
        why = f"too few runs finished by both to test: n = {o['n']}"
    else:
        why = f"p = {o['p_value']:.3g}, reverse p = {o['reverse_p_value']:.3g}, n = {o['n']}"
        if 0.5 ** o["n"] >= ALPHA:  # the exact test on n pairs: p >= 1/2^n
            why += f": with {o['n']} pairs no p below {0.5 ** o['n']:.3g} is possible"
    return f"- {o['table']} {o['metric']}: {o['better']} < {o['worse']} {word} ({why})"


def box_figures(folder: Path, by_key: dict, controllers_: list[str]) -> None:
    """A box plot per scenario and metric: each controller's sample (its finite values). None
    where no controller's sample spreads (a deterministic run, a constant metric): its box
    would be a line, and the report's table gives the value."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(exist_ok=True)
    scenarios = sorted({s for s, _ in by_key})
    for scenario in scenarios:
        ctrls = [c for c in controllers_ if (scenario, c) in by_key]
        # every cell's metrics: a cell whose every run stopped has none
        metrics = dict.fromkeys(m for c in ctrls for m in by_key[(scenario, c)])
        for metric in metrics:
            values = [np.asarray(by_key[(scenario, c)].get(metric, []), dtype=float)
                      for c in ctrls]  # fmt: skip
            values = [v[np.isfinite(v)] for v in values]
            if all(v.size < 2 or np.ptp(v) == 0.0 for v in values):
                continue
            fig, ax = plt.subplots(figsize=(6, 3.5))
            # each box's runs and stops on its label: a box of 2 runs, or an empty column
            # where every run stopped, is not mistaken for the whole sample
            cells = [by_key[(scenario, c)] for c in ctrls]
            ax.boxplot(values, tick_labels=[box_label(c, v.size, len(cell.stops))
                                            for c, v, cell in zip(ctrls, values, cells,
                                                                  strict=True)])  # fmt: skip
            ax.set_title(f"{scenario}: {metric}")
            ax.set_ylabel(metric)
            ax.tick_params(axis="x", labelrotation=20)
            fig.tight_layout()
            fig.savefig(folder / f"{Path(scenario).stem}__{metric}.png", dpi=80)
            plt.close(fig)


def box_label(controller: str, runs: int, stopped: int) -> str:
    """A box's tick label: the controller, its runs and, if any, its stopped runs."""
    return f"{controller}\nn = {runs}" + (f", {stopped} stopped" if stopped else "")


def paper_section(by_key: dict, tables: dict, orderings: list[dict], seeds: int) -> str:
    """The report's Monte Carlo section: every table's cells as mean [95 % interval] over the
    seeds, and every ordering the paper states strictly with its p-value."""
    labels = tables["controllers"]["labels"]
    lines = [
        "## Monte Carlo: every table over seeds", "",
        f"Each table's scenario over N = {seeds} seeds of its random parts (seed 0 is the run "
        "of the tables above; a scenario without random parts is the same run for every seed, "
        "so its interval is the point and its orderings are exact). Cells: mean "
        f"[{CONFIDENCE:.0%} BCa bootstrap interval]. An ordering the paper states holds when "
        f"the one-sided Wilcoxon signed-rank test on the paired seeds gives p < {ALPHA}; RMS "
        "is ranked by its distance to the desired RMS. With N seeds the smallest possible p "
        f"is 1/2^N = {0.5**seeds:.3g}.", "",
    ]  # fmt: skip
    for key, t in tables.items():
        if not key.startswith("table"):
            continue
        ctrls = [c for c in labels if (t["scenario"], c) in by_key]
        if not ctrls:
            continue
        parts = random_parts(load_scenario(t["scenario"]))
        cells_of = {c: by_key[(t["scenario"], c)] for c in ctrls}
        stops = [(c, stop) for c in ctrls for stop in cells_of[c].stops]
        columns = t["columns"] + (["stopped runs"] if stops else [])
        lines += [f"### {t['title']}", "",
                  f"`{t['scenario']}`: {cells_of[ctrls[0]].total} run(s) per method; random "
                  f"parts: {', '.join(parts) or 'none'}.", ""]  # fmt: skip
        lines += ["| method | " + " | ".join(columns) + " |",
                  "|---" * (1 + len(columns)) + "|"]  # fmt: skip
        for c in ctrls:
            cell = cells_of[c]
            cells = []
            for column in t["columns"]:
                values = cell.get(column)
                if not cell.runs:
                    cells.append(f"all {len(cell.stops)} stopped")
                else:
                    cells.append("-" if values is None else interval_text(*mean_interval(values)))
            if stops:
                cells.append(f"{len(cell.stops)} of {cell.total}")
            lines.append(f"| {labels.get(c, c)} | " + " | ".join(cells) + " |")
        if stops:
            lines += ["", "Cells over the runs that finished; the stopped runs (no metric "
                      "computed over a partial run):", ""]  # fmt: skip
            lines += [f"- {labels.get(c, c)}, seed {stop['seed']}: at {stop['time_s']:.2f} s, "
                      f"{stop['reason']}" for c, stop in stops]  # fmt: skip
        mine = [o for o in orderings if o["table"] == key]
        held = sum(o["holds"] for o in mine)
        flipped = sum(o["reversed"] for o in mine)
        lines += ["", f"The paper's strict orderings: {held} of {len(mine)} hold, {flipped} "
                  "reversed.", ""]  # fmt: skip
        lines += [ordering_line(o) for o in mine]
        lines.append("")
    return "\n".join(lines)

"""`auvsim paper`: every paper scenario for every controller, tables beside the paper's.

Writes into the output folder (renders/paper by default): report.md, metrics.json, figures/*.png,
runs/<scenario>__<controller>.{csv,npz,json} and, unless disabled, a comparison video. Runs go
in parallel across processes; the folder is filled in a temporary sibling and moved into
place at the end, so a failed run leaves no half-written report. Runs go through the Dask
engine of auvsim.workers, which writes each run's files on its worker as it finishes. What
runs is in paper_plan, the report's text in paper_report, the figures in paper_figures.
"""

import os
import re
import time
from pathlib import Path

from auvsim import __version__, jsonio
from auvsim.experiments import montecarlo as mc
from auvsim.experiments import robustness
from auvsim.experiments.paper_figures import figure_tasks
from auvsim.experiments.paper_plan import (
    BEYOND_SCENARIOS,
    CONTROLLERS,
    PAPER_SCENARIOS,
    PHYSICAL_SCENARIOS,
    quick_version,
)
from auvsim.experiments.paper_report import paper_tables, write_report
from auvsim.experiments.runner import RunResult, run_or_stop, run_scenario
from auvsim.experiments.scenarios import load_scenario
from auvsim.experiments.tuned import tuned_parameters
from auvsim.outputs import atomic_write, keep_for_resume, previous_staging, result_set
from auvsim.sim.trajectory import load_npz
from auvsim.vehicles.vehicle import load_vehicle
from auvsim.workers import (
    DONE_SUFFIX,
    Task,
    default_workers,
    forget_done,
    run_batch,
    spec_digest,
)

# Monte Carlo seeds per table with random parts (the lake tables and the path): N = 10 adds
# 135 short runs to the 90 of one seed (about 2 min of CPU on 2 workers); --quick's N = 3 gives
# p-values that cannot fall below 1/8 (reported, never decided)
SEEDS = 10
QUICK_SEEDS = 3


def _job(args: tuple[str, str, str, bool, robustness.PlantError | None], folder: Path):
    """On a worker: one run, its files written into `folder` there; the result goes back
    without its trajectory (the figures read theirs from the files). A robustness run that
    stops is a result of the study (its stop in <stem>.stopped.json); a table's own run that
    stops fails the batch, as before: the tables, figures and video need it whole."""
    scenario_name, controller, vehicle_name, quick, error = args
    vehicle = load_vehicle(vehicle_name)
    if error is not None:  # robustness: designed for the vehicle, run on a perturbed plant
        plant = error.plant(vehicle)
        result = run_or_stop(robustness.robustness_scenario(), controller, vehicle, plant,
                             error.label)  # fmt: skip
        if result.stopped is not None:
            atomic_write(folder / f"{run_stem(result)}.stopped.json",
                         lambda f: f.write(jsonio.dumps(result.stopped, indent=2)))  # fmt: skip
            return result
    else:
        scenario = load_scenario(scenario_name)
        if quick:
            scenario = quick_version(scenario)
        result = run_scenario(scenario, controller, vehicle)
    result.trajectory.write_files(folder, run_stem(result))
    result.trajectory = None
    return result


def run_all(
    vehicle_name: str,
    quick: bool,
    folder: Path,
    workers: int | None = None,
    scheduler: str | None = None,
    seeds: int = 1,
    previous: Path | None = None,
) -> tuple[list[RunResult], list[dict]]:
    """Every scenario for every controller on the nominal vehicle, then the robustness runs
    (RunResult.plant says which), each run's files written into `folder` as it finishes, then
    the figures drawn from those on the workers (moved to `folder`/../figures); and the Monte
    Carlo seeds 1 .. seeds-1 of every table's scenario that has random parts (their
    summaries; seed 0 is the run above). `previous`: a stopped batch's runs folder, whose
    checked runs are adopted."""
    scenarios = PAPER_SCENARIOS + BEYOND_SCENARIOS + PHYSICAL_SCENARIOS
    duration = {s: load_scenario(s).duration_s for s in scenarios}
    jobs = [(s, c, vehicle_name, quick, None) for s in scenarios for c in CONTROLLERS]
    jobs += [
        (robustness.SCENARIO, c, vehicle_name, quick, e)
        for e in robustness.plant_errors()
        for c in CONTROLLERS
    ]
    tasks = [Task(_spec(j), _job, j, _restore) for j in jobs]
    extra = [c for c in mc.cases(table_scenarios(), list(CONTROLLERS), vehicle_name, seeds, 0,
                                 quick) if c.seed > 0]  # fmt: skip
    tasks += [Task(mc.spec(c), mc.run_case, c) for c in extra]
    lengths = [duration[j[0]] if j[4] is None else robustness.DURATION_S for j in jobs]
    lengths += [duration[c.scenario] for c in extra]
    # the long runs first, so the workers finish together
    order = sorted(range(len(tasks)), key=lambda i: -lengths[i])
    ordered = [tasks[i] for i in order]
    drawn: list[Task] = []

    def figures(done: list) -> list[Task]:  # drawn on the workers once the runs are in
        keys = {run_stem(r): t.key for t, r in zip(ordered, done, strict=True)
                if isinstance(r, RunResult)}  # fmt: skip
        nominal = [r for r in done if isinstance(r, RunResult) and r.plant == "nominal"]
        drawn.extend(figure_tasks(nominal, run_stem, keys, folder, vehicle_name))
        return drawn

    done = run_batch(ordered, folder, "auvsim paper", workers, scheduler, previous=previous,
                     then=figures)  # fmt: skip
    _publish_figures(folder, drawn)
    every = [None] * len(tasks)
    for i, summary in zip(order, done[: len(tasks)], strict=True):
        every[i] = summary
    return every[: len(jobs)], every[len(jobs) :]


def _publish_figures(folder: Path, drawn: list[Task]) -> None:
    """The figures the workers drew into `folder`/figures, moved beside it (the result set's
    figures/); their done marks go with them (a resume draws them again: a few seconds)."""
    (folder / "figures").mkdir(exist_ok=True)
    os.replace(folder / "figures", folder.parent / "figures")
    for t in drawn:
        (folder / f"{t.key}{DONE_SUFFIX}").unlink(missing_ok=True)


def _restore(summary: dict) -> RunResult:
    """A run's summary from its done mark's JSON (the trajectory stays in its files)."""
    return RunResult(**summary)


def table_scenarios() -> list[str]:
    """The scenarios of the paper's tables, each once."""
    tables = paper_tables()
    return list(dict.fromkeys(t["scenario"] for k, t in tables.items() if k.startswith("table")))


def monte_carlo(results: list[RunResult], seeded: list[dict]) -> dict:
    """(scenario, controller) -> metric -> the sample over seeds 0 .. N-1 of the tables'
    scenarios (seed 0: the paper run)."""
    tables = set(table_scenarios())  # once: each call parses paper_tables.toml
    zero = [
        {"scenario": r.scenario, "controller": r.controller, "seed": 0, "plant": None,
         "metrics": mc.with_closeness(r.metrics)}
        for r in results
        if r.plant == "nominal" and r.scenario in tables
    ]  # fmt: skip
    return mc.samples(zero + seeded)


def _spec(job: tuple[str, str, str, bool, robustness.PlantError | None]) -> dict:
    """What a run is, for resume: its names, and what it reads (the scenario's contents, the
    controller's tuned parameters), so an edited scenario or a retune is run again."""
    scenario, controller, vehicle, quick, error = job
    s = robustness.robustness_scenario() if error is not None else mc.scenario_of(scenario)
    s = quick_version(s) if quick and error is None else s
    return {
        "command": "paper",
        "version": __version__,
        "scenario": scenario,
        "controller": controller,
        "vehicle": vehicle,
        "quick": quick,
        "plant": None if error is None else error.slug,
        "inputs": spec_digest(
            {"scenario": repr(s), "tuned": tuned_parameters(
                mc.vehicle_name_of(vehicle), controller, s.tuning_profile)}
        ),
    }  # fmt: skip


def run_stem(r: RunResult) -> str:
    if r.plant == "nominal":
        return f"{r.scenario}__{r.controller}"
    return f"robustness__{r.controller}__" + re.sub(r"[^A-Za-z0-9.]+", "_", r.plant).strip("_")


def run_paper(
    out: Path,
    vehicle_name: str,
    quick: bool,
    workers: int | None,
    video: bool,
    force: bool = False,
    scheduler: str | None = None,
    resume: bool = False,
    seeds: int | None = None,
) -> Path:
    """Every run, the figures, the report and metrics.json, written into `out` as one result
    set (auvsim.outputs): all of it or nothing, except that the runs finished before a failure
    or Ctrl-C are kept for a re-run with `resume` (auvsim.workers)."""
    start = time.perf_counter()
    vehicle = load_vehicle(vehicle_name)
    command = "paper --quick" if quick else "paper"
    with result_set(out, command, force, resume=resume) as staging:
        keep_for_resume(staging, f"runs/*{DONE_SUFFIX}")
        runs = staging / "runs"
        runs.mkdir(exist_ok=True)
        previous = previous_staging(staging)
        # by folder, so a vehicle copied outside the package runs too
        n = seeds if seeds is not None else (QUICK_SEEDS if quick else SEEDS)
        every_run, seeded = run_all(str(vehicle.folder), quick, runs, workers, scheduler, n,
                                    previous and previous / "runs")  # fmt: skip
        results = [r for r in every_run if r.plant == "nominal"]
        robust = [r for r in every_run if r.plant != "nominal"]
        if video:
            _comparison_video(staging, vehicle, results)
        seconds = time.perf_counter() - start
        shown = workers or default_workers()
        by_key = monte_carlo(every_run, seeded)
        orderings = mc.paper_orderings(by_key, paper_tables())
        verdicts = write_report(
            staging, vehicle.name, results, robust, quick, seconds, shown,
            mc.paper_section(by_key, paper_tables(), orderings, n),
        )  # fmt: skip
        metrics = {
            "vehicle": vehicle.name,
            "quick": quick,
            "seconds": seconds,
            "ordering_holds": verdicts,
            "montecarlo": {
                "seeds": n,
                "summary": mc.summary_table(by_key),
                "orderings": orderings,
            },
            "runs": [
                {
                    "scenario": r.scenario,
                    "controller": r.controller,
                    "metrics": r.metrics,
                    "parameters": r.parameters,
                    "plant": r.plant,
                    "stopped": r.stopped,  # a robustness run's stop: no metrics
                }
                for r in every_run
            ],
        }
        (staging / "metrics.json").write_text(jsonio.dumps(metrics, indent=2))
        forget_done(runs)  # last: a failure before this can still be resumed
    return Path(out)


def _comparison_video(out: Path, vehicle, results: list[RunResult]) -> None:
    from auvsim.video.render import render_comparison_video

    runs = {
        r.controller: load_npz(out / "runs" / f"{run_stem(r)}.npz")
        for r in results
        if r.scenario == "heading_change" and r.controller != "adrc"
    }
    # 200 s of manoeuvres played at 4x: a 50 s clip
    render_comparison_video(vehicle, runs, out / "heading_change_comparison.mp4", speed=4.0)

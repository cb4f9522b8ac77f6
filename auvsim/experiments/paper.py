"""`auvsim paper`: every paper scenario for every controller, tables beside the paper's.

Writes into the output folder (renders/paper by default): report.md, metrics.json, figures/*.png,
runs/<scenario>__<controller>.{csv,npz,json} and, unless disabled, a comparison video. Runs go
in parallel across processes; the folder is filled in a temporary sibling and moved into
place at the end, so a failed run leaves no half-written report. What runs is in paper_plan,
the report's text in paper_report, the figures in paper_figures.
"""

import re
import time
from pathlib import Path

from auvsim import jsonio
from auvsim.experiments import robustness
from auvsim.experiments.paper_figures import make_figures
from auvsim.experiments.paper_plan import (
    BEYOND_SCENARIOS,
    CONTROLLERS,
    PAPER_SCENARIOS,
    PHYSICAL_SCENARIOS,
    quick_version,
)
from auvsim.experiments.paper_report import write_report
from auvsim.experiments.runner import RunResult, run_scenario
from auvsim.experiments.scenarios import load_scenario
from auvsim.outputs import result_set
from auvsim.progress import Progress
from auvsim.vehicles.vehicle import load_vehicle
from auvsim.workers import process_pool


def _job(args: tuple[str, str, str, bool, robustness.PlantError | None]) -> RunResult:
    scenario_name, controller, vehicle_name, quick, error = args
    vehicle = load_vehicle(vehicle_name)
    if error is not None:  # robustness: designed for the vehicle, run on a perturbed plant
        plant = error.plant(vehicle)
        return run_scenario(
            robustness.robustness_scenario(), controller, vehicle, None, plant, error.label
        )
    scenario = load_scenario(scenario_name)
    if quick:
        scenario = quick_version(scenario)
    return run_scenario(scenario, controller, vehicle)


def run_all(vehicle_name: str, quick: bool, workers: int) -> list[RunResult]:
    """Every scenario for every controller on the nominal vehicle, then the robustness runs
    (RunResult.plant says which)."""
    scenarios = PAPER_SCENARIOS + BEYOND_SCENARIOS + PHYSICAL_SCENARIOS
    duration = {s: load_scenario(s).duration_s for s in scenarios}
    jobs = [(s, c, vehicle_name, quick, None) for s in scenarios for c in CONTROLLERS]
    jobs += [
        (robustness.SCENARIO, c, vehicle_name, quick, e)
        for e in robustness.plant_errors()
        for c in CONTROLLERS
    ]
    # the long runs first, so the two workers finish together
    jobs.sort(key=lambda j: -(duration[j[0]] if j[4] is None else robustness.DURATION_S))
    results = []
    with Progress(len(jobs), "auvsim paper", "runs") as bar, process_pool(workers) as pool:
        for result in pool.map(_job, jobs):
            results.append(result)
            bar.advance()
    return results


def run_stem(r: RunResult) -> str:
    if r.plant == "nominal":
        return f"{r.scenario}__{r.controller}"
    return f"robustness__{r.controller}__" + re.sub(r"[^A-Za-z0-9.]+", "_", r.plant).strip("_")


def run_paper(
    out: Path, vehicle_name: str, quick: bool, workers: int, video: bool, force: bool = False
) -> Path:
    """Every run, the figures, the report and metrics.json, written into `out` as one result
    set (auvsim.outputs): all of it or, on any failure or Ctrl-C, nothing."""
    start = time.perf_counter()
    vehicle = load_vehicle(vehicle_name)
    command = "paper --quick" if quick else "paper"
    with result_set(out, command, force) as staging:
        # by folder, so a vehicle copied outside the package runs too
        every_run = run_all(str(vehicle.folder), quick, workers)
        results = [r for r in every_run if r.plant == "nominal"]
        robust = [r for r in every_run if r.plant != "nominal"]
        runs = staging / "runs"
        runs.mkdir()
        for r in every_run:
            r.trajectory.write_files(runs, run_stem(r))
        make_figures(staging, str(vehicle.folder), results)
        if video:
            _comparison_video(staging, vehicle, results)
        seconds = time.perf_counter() - start
        verdicts = write_report(staging, vehicle.name, results, robust, quick, seconds, workers)
        metrics = {
            "vehicle": vehicle.name,
            "quick": quick,
            "seconds": seconds,
            "ordering_holds": verdicts,
            "runs": [
                {
                    "scenario": r.scenario,
                    "controller": r.controller,
                    "metrics": r.metrics,
                    "parameters": r.parameters,
                    "plant": r.plant,
                }
                for r in every_run
            ],
        }
        (staging / "metrics.json").write_text(jsonio.dumps(metrics, indent=2))
    return Path(out)


def _comparison_video(out: Path, vehicle, results: list[RunResult]) -> None:
    from auvsim.video.render import render_comparison_video

    runs = {
        r.controller: r.trajectory
        for r in results
        if r.scenario == "heading_change" and r.controller != "adrc"
    }
    # 200 s of manoeuvres played at 4x: a 50 s clip
    render_comparison_video(vehicle, runs, out / "heading_change_comparison.mp4", speed=4.0)

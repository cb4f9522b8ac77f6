"""The figures of `auvsim paper` (the paper's Figs. 6-7, 12-18, 21-38 and ours beyond it).

In groups, each drawn from its own runs only, so that `auvsim paper` draws every group as a task
on its workers (figure_task) once the runs are in, instead of one after another in the command
itself (matplotlib was most of its serial part: issue #14)."""

import io
from collections.abc import Callable
from pathlib import Path

import numpy as np

from auvsim import __version__
from auvsim.experiments.autopilot import rudder_sign
from auvsim.experiments.paper_plan import BEYOND_SCENARIOS, CONTROLLERS
from auvsim.experiments.paper_report import predicted_los_offset_m
from auvsim.experiments.runner import RunResult
from auvsim.experiments.scenarios import load_scenario
from auvsim.sim.trajectory import Trajectory, load_npz
from auvsim.vehicles.vehicle import load_vehicle
from auvsim.workers import Task

# scenario -> (file stem, title, zoomed window in s or None): every controller's heading
HEADING = {
    "heading_change": ("fig12_13", "heading changes, no current (Figs. 12-13)", 40),
    "heading_change_current": ("fig14_15", "heading changes with current (Figs. 14-15)", 40),
    "tracking": ("fig16", "heading tracking, no current (Fig. 16)", None),
    "tracking_current": ("fig17", "heading tracking, current 250-280 s (Fig. 17)", None),
    "tracking_current_change": ("fig18", "tracking, 0.4 -> 0.7 m/s current (Fig. 18)", None),
    "lake_40": ("fig33", "lake conditions, 20 -> 60 deg (Figs. 21-33)", None),
    "lake_15": ("fig34", "lake conditions, 30 -> 45 deg (Figs. 23-34)", None),
    "path_tracking": ("fig37_38", "path tracking: heading (Figs. 37-38)", None),
}
GUIDANCE_LAWS = ("los", "ilos")  # the beyond-the-paper scenarios, in BEYOND_SCENARIOS' order


def figure_groups(results: list[RunResult]) -> list[tuple[str, dict[str, RunResult]]]:
    """(group, label -> run) for every figure group that has runs: a HEADING scenario (its
    controllers), "td", "eso", "paths" (PID and the fuzzy method) and "beyond" (LOS, ILOS)."""
    by = {(r.scenario, r.controller): r for r in results}

    def runs(scenario: str, names) -> dict[str, RunResult]:
        return {c: by[(scenario, c)] for c in names if (scenario, c) in by}

    groups = [(s, runs(s, CONTROLLERS)) for s in HEADING]  # plain ADRC too (the paper: four)
    groups += [
        ("td", runs("heading_change", ["adrc-mfac"])),
        ("eso", runs("heading_change_current", ["adrc-mfac"])),
        ("paths", runs("path_tracking", ["pid", "fuzzy-adrc-mfac"])),
        ("beyond", {law: by[(s, "fuzzy-adrc-mfac")]
                    for law, s in zip(GUIDANCE_LAWS, BEYOND_SCENARIOS, strict=True)
                    if (s, "fuzzy-adrc-mfac") in by}),
    ]  # fmt: skip
    return [(g, r) for g, r in groups if r]


def draw_group(group: str, runs: dict[str, Trajectory], parameters: dict[str, dict],
               vehicle_name: str, figures: Path) -> None:  # fmt: skip
    """One figure group's PNGs into `figures` (runs and parameters by figure_groups' label)."""
    # imported here, on the worker that draws: the command itself then never imports
    # matplotlib (most of a second of its serial start-up)
    from auvsim.experiments import plots

    sign = rudder_sign(load_vehicle(vehicle_name))  # the rudder panels' "+ turns to ..."
    if group in HEADING:
        stem, title, zoom = HEADING[group]
        tracking = group.startswith("tracking") or group == "path_tracking"
        plots.heading_figure(runs, figures / f"{stem}_{group}.png", title, None, tracking, sign)
        if zoom:
            plots.heading_figure(runs, figures / f"{stem}_{group}_0-{zoom}s.png",
                                 title + f", 0-{zoom} s", (0, zoom), rudder_sign=sign)  # fmt: skip
    elif group == "td":
        plots.td_figure(runs["adrc-mfac"], figures / "fig06_td.png")
    elif group == "eso":
        plots.eso_figure(runs["adrc-mfac"], parameters["adrc-mfac"]["b0"], sign,
                         figures / "fig07_eso.png")  # fmt: skip
    elif group == "paths":
        wp = np.array(load_scenario("path_tracking").guidance.waypoints_ne_m)
        plots.path_figure(runs, wp, figures / "fig35_36_paths.png")
    elif group == "beyond":
        scenario = load_scenario(BEYOND_SCENARIOS[0])
        c = scenario.current
        title = f"{c.speed_mps:g} m/s current toward {c.direction_deg:g} deg, Fuzzy+ADRC+MFAC"
        labels = {"los": "LOS", "ilos": "integral LOS"}
        colors = {"los": "tab:blue", "ilos": "tab:pink"}
        wp = np.array(scenario.guidance.waypoints_ne_m)
        plots.path_figure(runs, wp, figures / "beyond_path_in_current.png",
                          f"Path in a {title}", labels, colors)  # fmt: skip
        plots.cross_track_figure(runs, labels, colors, predicted_los_offset_m(scenario),
                                 figures / "beyond_cross_track_in_current.png",
                                 f"Cross-track error in a {title}")  # fmt: skip
    else:
        raise ValueError(f"unknown figure group {group!r}")


def figure_tasks(
    results: list[RunResult],
    stem: Callable[[RunResult], str],
    keys: dict[str, str],
    runs_folder: Path,
    vehicle_name: str,
) -> list[Task]:
    """A batch task per figure group, drawn on a worker into figures/ of its folder. The
    runs travel as their .npz files' bytes (read, not parsed, here), so a worker that does
    not see `runs_folder` draws them too; the spec names the runs' task keys (`keys`, by
    run stem), so a run that changes redraws its figures."""
    tasks = []
    for group, runs in figure_groups(results):
        names = {label: stem(r) for label, r in runs.items()}
        spec = {"command": "paper-figure", "version": __version__, "group": group,
                "vehicle": vehicle_name,
                "runs": {label: keys[n] for label, n in names.items()}}  # fmt: skip
        data = {label: (runs_folder / f"{n}.npz").read_bytes() for label, n in names.items()}
        parameters = {label: r.parameters for label, r in runs.items()}
        tasks.append(Task(spec, draw_task, (group, data, parameters, vehicle_name)))
    return tasks


def draw_task(args: tuple[str, dict[str, bytes], dict[str, dict], str], folder: Path) -> str:
    """On a worker: one figure group from its runs' .npz bytes into folder/figures."""
    group, data, parameters, vehicle_name = args
    runs = {label: load_npz(io.BytesIO(b)) for label, b in data.items()}
    (folder / "figures").mkdir()
    draw_group(group, runs, parameters, vehicle_name, folder / "figures")
    return group

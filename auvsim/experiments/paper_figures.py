"""The figures of `auvsim paper` (the paper's Figs. 6-7, 12-18, 21-38 and ours beyond it)."""

from pathlib import Path

import numpy as np

from auvsim.experiments import plots
from auvsim.experiments.autopilot import rudder_sign
from auvsim.experiments.paper_plan import BEYOND_SCENARIOS, CONTROLLERS
from auvsim.experiments.paper_report import predicted_los_offset_m
from auvsim.experiments.runner import RunResult
from auvsim.experiments.scenarios import load_scenario
from auvsim.vehicles.vehicle import load_vehicle


def make_figures(out: Path, vehicle_name: str, results: list[RunResult]) -> None:
    figures = out / "figures"
    figures.mkdir()
    by_scenario: dict[str, dict] = {}
    for r in results:
        by_scenario.setdefault(r.scenario, {})[r.controller] = r.trajectory
    names = {
        "heading_change": ("fig12_13", "heading changes, no current (Figs. 12-13)", 40),
        "heading_change_current": ("fig14_15", "heading changes with current (Figs. 14-15)", 40),
        "tracking": ("fig16", "heading tracking, no current (Fig. 16)", None),
        "tracking_current": ("fig17", "heading tracking, current 250-280 s (Fig. 17)", None),
        "tracking_current_change": ("fig18", "tracking, 0.4 -> 0.7 m/s current (Fig. 18)", None),
        "lake_40": ("fig33", "lake conditions, 20 -> 60 deg (Figs. 21-33)", None),
        "lake_15": ("fig34", "lake conditions, 30 -> 45 deg (Figs. 23-34)", None),
        "path_tracking": ("fig37_38", "path tracking: heading (Figs. 37-38)", None),
    }
    for scenario, (stem, title, zoom) in names.items():
        # every controller, plain ADRC too (the paper shows four)
        runs = {
            c: by_scenario[scenario][c] for c in CONTROLLERS if c in by_scenario.get(scenario, {})
        }
        if not runs:
            continue
        tracking = scenario.startswith("tracking") or scenario == "path_tracking"
        plots.heading_figure(runs, figures / f"{stem}_{scenario}.png", title, None, tracking)
        if zoom:
            plots.heading_figure(
                runs,
                figures / f"{stem}_{scenario}_0-{zoom}s.png",
                title + f", 0-{zoom} s",
                (0, zoom),
            )
    vehicle = load_vehicle(vehicle_name)
    if "adrc-mfac" in by_scenario.get("heading_change", {}):
        plots.td_figure(by_scenario["heading_change"]["adrc-mfac"], figures / "fig06_td.png")
    current_run = next(
        (
            r
            for r in results
            if r.scenario == "heading_change_current" and r.controller == "adrc-mfac"
        ),
        None,
    )
    if current_run is not None:
        plots.eso_figure(
            current_run.trajectory,
            current_run.parameters["b0"],
            rudder_sign(vehicle),
            figures / "fig07_eso.png",
        )
    path_runs = by_scenario.get("path_tracking", {})
    if path_runs:
        wp = np.array(load_scenario("path_tracking").guidance.waypoints_ne_m)
        chosen = {c: path_runs[c] for c in ("pid", "fuzzy-adrc-mfac") if c in path_runs}
        plots.path_figure(chosen, wp, figures / "fig35_36_paths.png")
    guided = {
        law: by_scenario[name]["fuzzy-adrc-mfac"]
        for law, name in zip(("los", "ilos"), BEYOND_SCENARIOS, strict=True)
        if "fuzzy-adrc-mfac" in by_scenario.get(name, {})
    }
    if guided:
        scenario = load_scenario(BEYOND_SCENARIOS[0])
        c = scenario.current
        title = f"{c.speed_mps:g} m/s current toward {c.direction_deg:g} deg, Fuzzy+ADRC+MFAC"
        labels = {"los": "LOS", "ilos": "integral LOS"}
        colors = {"los": "tab:blue", "ilos": "tab:pink"}
        plots.path_figure(
            guided,
            np.array(scenario.guidance.waypoints_ne_m),
            figures / "beyond_path_in_current.png",
            f"Path in a {title}",
            labels,
            colors,
        )
        plots.cross_track_figure(
            guided,
            labels,
            colors,
            predicted_los_offset_m(scenario),
            figures / "beyond_cross_track_in_current.png",
            f"Cross-track error in a {title}",
        )

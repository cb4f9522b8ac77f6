"""`auvsim view SCENARIO`: the command line of the interactive viewer."""

import argparse

from auvsim import jsonio
from auvsim.vehicles.catalog import DEFAULT_VEHICLE

# The parser is built for every auvsim command; MuJoCo and the scenario load only in cmd_view.


def add_view_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register `auvsim view SCENARIO [--controller NAME] [--vehicle NAME] [--speed X]`."""
    help = "run a scenario live in MuJoCo's viewer (keys change desired heading and depth)"
    p = subparsers.add_parser(
        "view", help=help, description=help, formatter_class=argparse.ArgumentDefaultsHelpFormatter
    )
    p.add_argument("scenario", help="a shipped scenario's name (auvsim list) or a TOML file")
    p.add_argument("--controller", default="fuzzy-adrc-mfac", help="heading controller")
    p.add_argument("--vehicle", default=None,
                   help=f"vehicle name or folder (None: the scenario's, else {DEFAULT_VEHICLE})")
    p.add_argument("--speed", type=float, default=1.0,
                   help="simulated seconds per wall-clock second (1: real time), 0.01 to 100")
    p.add_argument("--duration-s", type=float, default=None,
                   help="stop after this much simulated time (None: when the window is closed)")
    p.set_defaults(func=cmd_view)
    return p


def cmd_view(a: argparse.Namespace) -> int:
    from dataclasses import asdict

    from auvsim.experiments.scenarios import load_scenario
    from auvsim.vehicles.vehicle import load_vehicle
    from auvsim.viewer.live import LiveRun
    from auvsim.viewer.window import Viewer, check_display, check_options

    # before the scenario and MuJoCo load: a missing display or a bad number costs nothing
    check_display()
    check_options(a.speed, a.duration_s)
    scenario = load_scenario(a.scenario)
    vehicle = load_vehicle(a.vehicle or scenario.vehicle or DEFAULT_VEHICLE)
    viewer = Viewer(LiveRun(scenario, a.controller, vehicle), a.speed, a.duration_s)
    summary = viewer.run()
    print(jsonio.dumps({"scenario": scenario.name, "controller": a.controller,
                        "vehicle": vehicle.name, **asdict(summary)}))  # fmt: skip
    return 0

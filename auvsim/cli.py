"""The auvsim command line. Every user error ends with a message naming the field and exit 2."""

import argparse
import math
import os
import shlex
import signal
import sys
import threading
import warnings
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

from auvsim import __version__, jsonio, kernels_cached
from auvsim.errors import AuvsimError, InputError, require_range
from auvsim.experiments.plant_box import box_text
from auvsim.outputs import (
    add_to_result,
    check_destination,
    check_new_file,
    check_writable,
    result_set,
    single_writer,
)
from auvsim.progress import Progress
from auvsim.vehicles.catalog import DEFAULT_VEHICLE, available_vehicles
from auvsim.video.backend import check_mujoco_gl
from auvsim.video.command import add_render_parser
from auvsim.video.defaults import DEFAULT_FPS, DEFAULT_HEIGHT_PX, DEFAULT_WIDTH_PX
from auvsim.viewer.command import add_view_parser
from auvsim.workers import (
    MAX_WORKERS,
    NO_WORKER_ENV,
    NO_WORKER_TIMEOUT_S,
    SCHEDULER_ENV,
    require_workers,
    scheduler_address,
)

if TYPE_CHECKING:
    import numpy as np

    from auvsim.physics.currents import CurrentSpec
    from auvsim.vehicles.vehicle import Vehicle

# Each command imports the heavy parts (numpy, MuJoCo, numba) it needs when it runs, so that
# `auvsim --version`, `list` and `--help` start in a fraction of the time (benchmarks/).


def load_vehicle(name_or_folder: str | Path) -> "Vehicle":
    from auvsim.vehicles.vehicle import load_vehicle as load

    return load(name_or_folder)

DEFAULT_RUN_FOLDER = Path("renders/run")
DEFAULT_TUNED_OUT = Path("renders/tune/tuned_parameters.toml")


def add_vehicle_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--vehicle",
        default=DEFAULT_VEHICLE,
        help=f"vehicle name ({', '.join(available_vehicles())}) or folder",
    )


def add_water_argument(p: argparse.ArgumentParser, added_to: str) -> None:
    p.add_argument(
        "--water",
        type=Path,
        default=None,
        metavar="FILE.toml",
        help=f"a TOML file holding a [water] table (depth profiles, shears, eddies, a NetCDF "
        f"grid, a sea; docs/scenarios.md), added to {added_to}",
    )


def add_current_arguments(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("current (direction: where the water flows toward, like heading)")
    g.add_argument("--current-speed-mps", type=float, default=0.0, help="current speed")
    g.add_argument(
        "--current-dir-deg", type=float, default=0.0, help="direction the water flows toward"
    )
    g.add_argument(
        "--current-vertical-up-mps", type=float, default=0.0, help="vertical current, up"
    )
    g.add_argument(
        "--current-window-s",
        type=float,
        nargs=2,
        metavar=("START", "END"),
        help="current on only between these times",
    )
    g.add_argument(
        "--current-change",
        type=float,
        nargs=3,
        action="append",
        default=[],
        metavar=("TIME_S", "SPEED_MPS", "DIR_DEG"),
        help="from TIME_S ramp to a new speed and direction (repeatable)",
    )
    g.add_argument("--current-ramp-s", type=float, default=2.0, help="ramp time of changes")
    g.add_argument(
        "--current-gm-speed-sigma-mps",
        type=float,
        default=0.0,
        help="Gauss-Markov speed variation (std)",
    )
    g.add_argument(
        "--current-gm-dir-sigma-deg",
        type=float,
        default=0.0,
        help="Gauss-Markov direction variation (std)",
    )
    g.add_argument(
        "--current-gm-tau-s", type=float, default=60.0, help="Gauss-Markov correlation time"
    )
    g.add_argument(
        "--seed",
        type=int,
        default=0,
        help="seed of the random current variation, in [0, 2**32 - 1]",
    )


def current_from_args(a: argparse.Namespace) -> "CurrentSpec":
    from auvsim.physics.currents import CurrentChange, CurrentSpec, GaussMarkov, check_seed

    check_seed("--seed", a.seed)
    gm = None
    if a.current_gm_speed_sigma_mps or a.current_gm_dir_sigma_deg:
        try:
            gm = GaussMarkov(
                a.current_gm_speed_sigma_mps, a.current_gm_dir_sigma_deg, a.current_gm_tau_s, a.seed
            )
        except InputError as exc:
            raise InputError(f"--current-gm-*: {exc}") from None
    changes = tuple(CurrentChange(t, s, d) for t, s, d in a.current_change)
    spec = CurrentSpec(
        a.current_speed_mps,
        a.current_dir_deg,
        a.current_vertical_up_mps,
        changes,
        a.current_ramp_s,
        gm,
    )
    if a.current_window_s:
        if changes:
            raise InputError("--current-window-s and --current-change cannot be combined")
        spec = spec.windowed(*a.current_window_s)
    return spec


def _read_profile(path: Path) -> "tuple[np.ndarray, np.ndarray]":
    import numpy as np

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # numpy only warns of an empty file
            data = np.genfromtxt(path, delimiter=",", names=True)
    except (OSError, UserWarning, ValueError) as exc:
        raise InputError(f"--rudder-profile: cannot read {path}: {exc}") from None
    names = data.dtype.names or ()
    if "t_s" not in names or "rudder_deg" not in names:
        raise InputError(f"--rudder-profile {path}: needs columns t_s and rudder_deg")
    if data.size == 0:
        raise InputError(f"--rudder-profile {path}: has no rows")
    return np.atleast_1d(data["t_s"]), np.radians(np.atleast_1d(data["rudder_deg"]))


def cmd_simulate(a: argparse.Namespace) -> int:
    from auvsim.experiments.water_tables import load_water
    from auvsim.physics.water.field import WaterSpec
    from auvsim.sim.simulation import Simulation

    check_destination(a.out, a.force)
    vehicle = load_vehicle(a.vehicle)
    limit = math.degrees(vehicle.spec.rudder.limit_rad)
    if a.rudder_profile is not None:
        rudder = _read_profile(a.rudder_profile)
    else:
        # the limit in degrees, as the user wrote it (radians and back lose the last bit)
        if not (math.isfinite(a.rudder_deg) and abs(a.rudder_deg) <= round(limit, 9)):
            raise InputError(f"--rudder-deg must be in [-{limit:g}, {limit:g}], got {a.rudder_deg}")
        rudder = math.copysign(min(math.radians(abs(a.rudder_deg)), math.radians(limit)),
                               a.rudder_deg)  # fmt: skip
    current = current_from_args(a)
    if a.water is not None:
        current = WaterSpec.of(current) + load_water(a.water)
    check_video_arguments(a, a.duration_s)
    sim = Simulation(vehicle, current, dt_s=a.dt_s, integrator=a.integrator)
    with result_set(a.out, "simulate", a.force) as staging:
        with Progress(round(a.duration_s, 3), "simulate", "sim s") as bar:
            traj = sim.run(
                a.duration_s,
                rudder,
                control_period_s=a.control_period_s,
                speed_mps=a.speed_mps,
                depth_m=a.depth_m,
                heading_rad=math.radians(a.heading_deg),
                progress=bar.update,
            )
        kept = traj["t_s"][-1]  # whole control periods (said after the run checked its inputs)
        if kept < a.duration_s * (1 - 1e-9):
            print(f"auvsim: note: --duration-s {a.duration_s:g} is not a whole number of "
                  f"control periods ({a.control_period_s:g} s): the run recorded {kept:g} s",
                  file=sys.stderr)  # fmt: skip
        names = [p.name for p in traj.write_files(staging, "trajectory")]
        if a.video:
            names.append(render_video(a, vehicle, traj, staging / "trajectory.mp4").name)
    paths = [a.out / n for n in names]
    summary = traj.summary()
    print(
        jsonio.dumps(
            {
                k: summary[k]
                for k in (
                    "vehicle",
                    "duration_s",
                    "final_position_ned_m",
                    "final_heading_deg",
                    "mean_speed_mps",
                )
            }
        )
    )
    for p in paths:
        print(f"wrote {p}")
    return 0


def cmd_vehicle(a: argparse.Namespace) -> int:
    import numpy as np

    vehicle = load_vehicle(a.name)
    mass, cg, inertia = vehicle.mass_properties()
    report = {
        "vehicle": vehicle.name,
        "description": vehicle.spec.description,
        "mass_kg": mass,
        "cg_from_cb_m_frd": cg.round(6).tolist(),
        "inertia_about_cg_kg_m2": np.diag(inertia).round(6).tolist(),
        "buoyancy_N": vehicle.spec.buoyancy_n,
        "weight_N": mass * 9.81,
        "rudder_limit_deg": math.degrees(vehicle.spec.rudder.limit_rad),
        "rudder_rate_deg_s": math.degrees(vehicle.spec.rudder.rate_rad_s),
        "nominal_speed_mps": vehicle.spec.nominal_speed_mps,
        "max_thrust_N": vehicle.spec.max_thrust_n,
        "top_speed_mps": vehicle.top_speed_mps(),  # the highest speed_mps a run may hold
        "coefficient_convention": vehicle.coefficients.convention,
        "yaw_models": [],
    }
    speeds = a.speed_mps or [1.5, 0.5]  # the paper's simulation and lake-trial speeds
    for u in speeds:
        require_range("--speed-mps", u, 0.0, 20.0, low_open=True, unit="m/s")
    for u in speeds:
        ym = vehicle.yaw_model(u)
        poles = ym.poles
        report["yaw_models"].append(
            {
                "speed_mps": u,
                "B2": ym.b2,
                "B1": ym.b1,
                "B0": ym.b0,
                "K1": ym.k1,
                "K0": ym.k0,
                "poles_1_per_s": [
                    complex(p).real if abs(complex(p).imag) < 1e-12 else str(p) for p in poles
                ],
                # K0/B0 is a steady turn only where the model settles: an unstable one
                # (B0 < 0, say) never reaches it, so there it is null and only the DC gain
                "dc_gain_dps_per_deg": ym.steady_turn_rate_per_rudder,
                "steady_turn_rate_dps_per_deg": (
                    ym.steady_turn_rate_per_rudder if ym.straight_line_stable else None
                ),
                "straight_line_stable": ym.straight_line_stable,
            }
        )
    if a.primed:
        report["primed_coefficients"] = vehicle.coefficients.primed()
    if a.json:
        print(jsonio.dumps(report, indent=2))
        return 0
    print(f"{vehicle.name}: {vehicle.spec.description}")
    buoyancy = vehicle.spec.buoyancy_n
    print(f"  mass {mass:.3f} kg, weight {mass * 9.81:.1f} N, buoyancy {buoyancy:.1f} N")
    print(f"  CG from CB (FRD) {report['cg_from_cb_m_frd']} m")
    print(f"  inertia about CG {report['inertia_about_cg_kg_m2']} kg m^2")
    print(f"  rudder +-{report['rudder_limit_deg']:g} deg at {report['rudder_rate_deg_s']:g} deg/s")
    print(f"  speed: nominal {report['nominal_speed_mps']:g} m/s, top "
          f"{report['top_speed_mps']:.4g} m/s (full thrust {report['max_thrust_N']:g} N = axial "
          "drag; a run holds at most this speed_mps)")  # fmt: skip
    print("  linear yaw model r/delta = (K1 s + K0) / (B2 s^2 + B1 s + B0):")
    for y in report["yaw_models"]:
        if y["straight_line_stable"]:
            turn = (f"steady turn {y['steady_turn_rate_dps_per_deg']:.4g} deg/s per deg; "
                    "straight-line stable")  # fmt: skip
        else:
            turn = (f"straight-line UNSTABLE: no steady turn (the DC gain K0/B0 "
                    f"{y['dc_gain_dps_per_deg']:.4g} deg/s per deg is never reached)")  # fmt: skip
        poles = ", ".join(p if isinstance(p, str) else f"{p:.4g}" for p in y["poles_1_per_s"])
        print(
            f"   U = {y['speed_mps']:g} m/s: B2 {y['B2']:.4g}, B1 {y['B1']:.4g}, B0 {y['B0']:.4g}, "
            f"K1 {y['K1']:.4g}, K0 {y['K0']:.4g}; poles {poles} 1/s; {turn}"
        )
    if a.primed:
        print(primed_form(vehicle.coefficients))
    return 0


def cmd_paper(a: argparse.Namespace) -> int:
    from auvsim.experiments.paper import run_paper

    check_destination(a.out, a.force)
    vehicle = load_vehicle(a.vehicle)
    require_workers(a.workers)
    scheduler = scheduler_address(a.scheduler)
    if a.seeds is not None and not 1 <= a.seeds <= MAX_SEEDS:
        raise InputError(f"--seeds must be in [1, {MAX_SEEDS}], got {a.seeds}")
    out = run_paper(
        a.out, str(vehicle.folder), a.quick, a.workers, not a.no_video, a.force, scheduler,
        a.resume, a.seeds,
    )  # fmt: skip
    print(f"wrote {out / 'report.md'}")
    return 0


def add_batch_arguments(p: argparse.ArgumentParser, resume: bool = False) -> None:
    """Where a batch runs (auvsim.workers): an embedded Dask cluster or an existing one."""
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        help=f"worker processes of the embedded Dask cluster, 1-{MAX_WORKERS} (None: one a core)",
    )
    p.add_argument(
        "--scheduler",
        default=None,
        help=f"address of an existing Dask scheduler (None: ${SCHEDULER_ENV}, else embedded); "
        f"a batch stops if the cluster has no worker for ${NO_WORKER_ENV} seconds "
        f"({NO_WORKER_TIMEOUT_S:g} if unset)",
    )
    if resume:
        p.add_argument(
            "--resume",
            action="store_true",
            help="keep the runs a stopped batch of the same --out finished (each checked "
            "against its done mark's sizes and SHA-256; any other is run again); run only the "
            "rest",
        )


def add_video_arguments(p: argparse.ArgumentParser, file: str) -> None:
    p.add_argument("--video", action="store_true", help=f"also render {file} (offscreen)")
    p.add_argument(
        "--video-camera",
        default="chase",
        help="chase, top (north up) or mission (oblique, framing a 3-D path)",
    )
    p.add_argument("--video-speed", type=float, default=1.0, help="playback speed (1: real time)")


def check_video_arguments(a: argparse.Namespace, duration_s: float) -> None:
    """Before the run: a bad video option must not cost a simulation, nor leave its files."""
    if a.video:
        from auvsim.video import render

        try:
            render.check_video_settings(
                a.video_camera, DEFAULT_WIDTH_PX, DEFAULT_HEIGHT_PX, DEFAULT_FPS, a.video_speed,
                duration_s,
            )  # fmt: skip
        except InputError as exc:
            raise InputError(f"--video-camera / --video-speed: {exc}") from None


def render_video(a: argparse.Namespace, vehicle, trajectory, path: Path, desired_path=None) -> Path:
    from auvsim.video.render import render_trajectory_video

    return render_trajectory_video(
        vehicle, trajectory, path, camera=a.video_camera, speed=a.video_speed,
        desired_path=desired_path,
    )  # fmt: skip


MAX_SEEDS = 1000
MAX_PLANTS = 1000


def cmd_compare(a: argparse.Namespace) -> int:
    import controllers
    from auvsim.experiments.montecarlo import run_compare
    from auvsim.experiments.scenarios import load_scenario

    names = a.controllers or list(controllers.REGISTRY)
    for n in names:
        if n not in controllers.REGISTRY:
            raise InputError(f"--controllers must be among {', '.join(controllers.REGISTRY)}")
    if not 1 <= a.seeds <= MAX_SEEDS:
        raise InputError(f"--seeds must be in [1, {MAX_SEEDS}], got {a.seeds}")
    if not 0 <= a.plant_uncertainty <= MAX_PLANTS:
        raise InputError(f"--plant-uncertainty must be in [0, {MAX_PLANTS}], got "
                         f"{a.plant_uncertainty}")  # fmt: skip
    a.scenario = list(dict.fromkeys(a.scenario))  # a scenario named twice runs once
    for name in a.scenario:
        load_scenario(name)  # a bad one stops before any work
    require_workers(a.workers)
    check_destination(a.out, a.force)
    vehicle = str(load_vehicle(a.vehicle).folder) if a.vehicle else None
    out = run_compare(
        a.out, a.scenario, list(dict.fromkeys(names)), vehicle, a.seeds,
        a.plant_uncertainty, a.workers, scheduler_address(a.scheduler), a.force, a.resume,
    )  # fmt: skip
    print(f"wrote {out / 'report.md'}")
    return 0


def cmd_run(a: argparse.Namespace) -> int:
    import controllers
    from auvsim.experiments.runner import check_start, run_scenario, tuning_mismatch
    from auvsim.experiments.scenarios import load_scenario
    from auvsim.experiments.water_tables import load_water

    if a.controller not in controllers.REGISTRY:
        raise InputError(f"--controller must be one of {', '.join(controllers.REGISTRY)}")
    scenario = load_scenario(a.scenario)
    if a.water is not None:
        scenario = replace(scenario, water=scenario.water + load_water(a.water))
    stem = f"{scenario.name}__{a.controller}"
    out = a.out if a.out is not None else DEFAULT_RUN_FOLDER / stem
    check_destination(out, a.force)
    vehicle = load_vehicle(a.vehicle or scenario.vehicle or DEFAULT_VEHICLE)
    check_video_arguments(a, scenario.duration_s)
    check_start(scenario, vehicle)  # a refused start says so before any note
    if (note := tuning_mismatch(scenario, vehicle)) is not None:
        print(note, file=sys.stderr)
    with result_set(out, "run", a.force) as staging:
        with Progress(round(scenario.duration_s, 3), f"run {stem}", "sim s") as bar:
            result = run_scenario(scenario, a.controller, vehicle, progress=bar.update)
        names = [p.name for p in result.trajectory.write_files(staging, stem)]
        g = scenario.guidance
        if g is not None and g.waypoints_ned_m is not None:  # a 3-D mission: its figure
            from auvsim.experiments.plots import mission_figure

            figure = mission_figure(
                result.trajectory, g.waypoints_ned_m, scenario.analysis.reach_radius_m,
                staging / f"{stem}_3d.png", stem,
            )  # fmt: skip
            names.append(figure.name)
        if a.video:
            path = result.trajectory.meta.get("desired_path_m")
            video = render_video(a, vehicle, result.trajectory, staging / f"{stem}.mp4", path)
            names.append(video.name)
    paths = [out / n for n in names]
    print(
        jsonio.dumps(
            {
                "scenario": scenario.name,
                "controller": a.controller,
                "vehicle": vehicle.name,
                "metrics": result.metrics,
            }
        )
    )
    for p in paths:
        print(f"wrote {p}")
    return 0


def load_tuned_output(path: Path) -> dict:
    """What a tuned-parameters file to be updated already holds; refuse one auvsim did not
    write (it would be replaced)."""
    from auvsim.experiments.tuned import load_tuned
    from auvsim.experiments.tuning import TUNED_HEADER

    check_writable(path)
    if path.exists():
        if not path.is_file():
            raise InputError(f"--out {path} is a folder; give a .toml file")
        try:
            first = path.read_text().splitlines()[:1]
        except (OSError, UnicodeDecodeError) as exc:
            raise InputError(f"--out {path} is unreadable: {exc}") from None
        if first != [TUNED_HEADER]:
            raise InputError(
                f"--out {path} was not written by `auvsim tune`; give a new file name"
            )
    try:
        return load_tuned(path) if path.is_file() else {}
    except ValueError as exc:
        raise InputError(f"--out {path}: {exc}") from None


def cmd_tune(a: argparse.Namespace) -> int:
    import controllers
    from auvsim.experiments.runner import check_start
    from auvsim.experiments.scenarios import load_scenario
    from auvsim.experiments.tuned import tuned_file
    from auvsim.experiments.tuning import (
        TuningSetup,
        cycling_warning,
        tracking_scenario,
        tune_all,
        write_tuned,
    )

    names = a.controller or list(controllers.REGISTRY)
    for n in names:
        if n not in controllers.REGISTRY:
            raise InputError(f"--controller must be one of {', '.join(controllers.REGISTRY)}")
    from auvsim.physics.currents import check_seed

    check_seed("--seed", a.seed)
    vehicle = load_vehicle(a.vehicle)
    require_workers(a.workers)
    # the workers load the vehicle from its folder: a user's folder, not the shipped namesake
    setup = TuningSetup(str(vehicle.folder), a.profile, a.budget, a.initial, a.seed, a.scenario)
    # a bad --scenario, or one its vehicle cannot start (too fast, a period the depth hold
    # cannot take), stops here, not in the workers (an attacker's find)
    scenario = load_scenario(setup.scenario_name)
    check_start(scenario, vehicle)
    if (tracking := tracking_scenario(a.profile)) is not None:  # the cost's tracking part
        check_start(tracking, vehicle)
    out = tuned_file() if a.install else a.out
    load_tuned_output(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with single_writer(out):  # a second tune of the same file would lose one's results
        print(
            f"tuning {', '.join(names)} on {vehicle.name}: {a.budget} evaluations each, "
            f"{a.workers or 'one a core'} worker(s)",
            file=sys.stderr,
        )
        results = tune_all(setup, names, a.workers, scheduler_address(a.scheduler))
        write_tuned(out, setup, results, load_tuned_output(out))
    for r in results:
        keys = ("controller", "cost", "evaluations", "screened_out", "seconds", "radius")
        keys += ("clean_step",)
        print(jsonio.dumps({k: r[k] for k in keys}))
        if (warning := cycling_warning(r)) is not None:
            print(f"auvsim: {warning}", file=sys.stderr)
    print(f"wrote {out}")
    if not a.install:
        print(f"to run with it: AUVSIM_TUNED_FILE={shlex.quote(str(out))} auvsim run ... "
              "(local workers inherit it; --install makes it the package's)")  # fmt: skip
    return 0


def primed_form(coefficients) -> str:
    """The coefficients in the paper's Eq. 1-6 layout: per axis, 1/2 rho L^k [sum of terms]."""
    from auvsim.physics.coefficients import FORCE_AXES, parse_name

    primed = coefficients.primed()
    lines = [
        f"  primed coefficients (rho {coefficients.rho:g} kg/m^3, L {coefficients.length:g} m):"
    ]
    for axis, letter in enumerate(FORCE_AXES):
        groups: dict[int, list[str]] = {}
        for name, value in sorted(primed.items()):
            term = parse_name(name)
            if term.axis == axis:
                factors = " ".join(term.factors)
                groups.setdefault(term.length_power, []).append(f"{value:+.5g} {factors}")
        parts = [f"1/2 rho L^{k} [{', '.join(v)}]" for k, v in sorted(groups.items(), reverse=True)]
        lines.append(f"   {letter}' : " + " + ".join(parts))
    return "\n".join(lines)


def cmd_list(a: argparse.Namespace) -> int:
    import controllers
    from auvsim.experiments.catalog import shipped_scenarios

    listing = {
        "vehicles": available_vehicles(),
        "controllers": list(controllers.REGISTRY),
        "scenarios": shipped_scenarios(),
    }
    if a.json:
        print(jsonio.dumps(listing, indent=2))
    else:
        for kind, names in listing.items():
            print(f"{kind}: {', '.join(names)}")
    return 0


def cmd_plot(a: argparse.Namespace) -> int:
    from auvsim.experiments.plots import (
        PLOT_FORMATS,
        RUN_FIGURE_COLUMNS,
        recorded_rudder_sign,
        run_figure,
    )
    from auvsim.sim.trajectory import load_npz
    from auvsim.video.command import recorded_path

    run = a.run
    if run.is_dir():
        found = sorted(run.glob("*.npz"))
        if not found and (below := sorted(run.glob("*/*.npz"))):  # e.g. a paper's runs/
            raise InputError(
                f"{run} holds no .npz run; its subfolders hold {len(below)} (e.g. "
                f"{below[0]}): name one of them"
            )
        if not found:
            raise InputError(f"{run} holds no .npz run: name a run's .npz (`auvsim run` and "
                             "`simulate` write one; a `compare` result keeps none)")  # fmt: skip
        if len(found) != 1:
            raise InputError(f"{run} holds {len(found)} .npz runs; name one of them")
        run = found[0]
    if run.suffix != ".npz" or not run.is_file():
        raise InputError(f"RUN must be a run's .npz file or its folder, got {a.run}")
    out = a.out if a.out is not None else run.with_suffix(".png")
    if out.suffix.lower() not in PLOT_FORMATS:
        raise InputError(f"--out must end in one of {', '.join(PLOT_FORMATS)}, got {out}")
    check_new_file(out, a.force)
    trajectory = load_npz(run, RUN_FIGURE_COLUMNS)
    path = recorded_path(run)  # a path run's, drawn on its track
    sign = recorded_rudder_sign(run)  # the rudder panel's "+ turns to ..."
    out.parent.mkdir(parents=True, exist_ok=True)
    with single_writer(out):
        check_new_file(out, a.force)
        run_figure(trajectory, out, run.stem, path, sign)
    add_to_result(out)
    print(f"wrote {out}")
    return 0


class _Formatter(argparse.ArgumentDefaultsHelpFormatter):
    """Help that shows every flag's default."""


def _command(sub: argparse._SubParsersAction, name: str, help: str) -> argparse.ArgumentParser:
    return sub.add_parser(name, help=help, description=help, formatter_class=_Formatter)


def add_force_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--force",
        action="store_true",
        help="replace an earlier auvsim result in --out (a folder holding other files is "
        "never replaced)",
    )


def build_parser() -> argparse.ArgumentParser:
    import controllers
    from auvsim.experiments.catalog import shipped_scenarios

    parser = argparse.ArgumentParser(
        prog="auvsim", description="Torpedo AUV simulator (MuJoCo)", formatter_class=_Formatter
    )
    parser.add_argument("--version", action="version", version=f"auvsim {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    p = _command(sub, "simulate", "run a vehicle with a rudder command; writes CSV/NPZ/JSON")
    add_vehicle_argument(p)
    r = p.add_mutually_exclusive_group()
    r.add_argument(
        "--rudder-deg",
        type=float,
        default=0.0,
        help="constant rudder angle (positive: trailing edge to port, turns the bow to port)",
    )
    r.add_argument(
        "--rudder-profile",
        type=Path,
        help="CSV with columns t_s, rudder_deg (linear interpolation)",
    )
    p.add_argument("--duration-s", type=float, default=60.0, help="simulated time")
    p.add_argument("--dt-s", type=float, default=0.01, help="physics step")
    p.add_argument("--control-period-s", type=float, default=0.1, help="control period h")
    p.add_argument(
        "--integrator",
        default="rk4",
        choices=["rk4", "implicitfast", "euler", "implicit"],
        help="MuJoCo integrator",
    )
    p.add_argument(
        "--speed-mps",
        type=float,
        default=None,
        help="speed held through the water (None: the vehicle's nominal speed)",
    )
    p.add_argument("--depth-m", type=float, default=10.0, help="depth held by the stern planes")
    p.add_argument("--heading-deg", type=float, default=0.0, help="initial heading")
    add_current_arguments(p)
    add_water_argument(p, "the --current-* current")
    p.add_argument("--out", type=Path, default=Path("renders/simulate"), help="result folder")
    add_force_argument(p)
    add_video_arguments(p, "trajectory.mp4")
    p.set_defaults(func=cmd_simulate)

    p = _command(sub, "paper", "every paper scenario for every controller: report + figures")
    add_vehicle_argument(p)
    p.add_argument("--out", type=Path, default=Path("renders/paper"), help="result folder")
    add_force_argument(p)
    p.add_argument("--quick", action="store_true", help="scenarios cut to 60 s (for CI)")
    add_batch_arguments(p, resume=True)
    p.add_argument(
        "--seeds",
        type=int,
        default=None,
        help=f"Monte Carlo seeds of every table with random parts, 1-{MAX_SEEDS} "
        "(None: 10, or 3 with --quick)",
    )
    p.add_argument("--no-video", action="store_true", help="skip the comparison video")
    p.set_defaults(func=cmd_paper)

    p = _command(sub, "compare", "Monte Carlo: scenarios over seeds and plants, CIs and tests")
    p.add_argument("scenario", nargs="+", help="TOML files or shipped scenario names")
    p.add_argument(
        "--controllers", nargs="+", default=None, help="which (None: all registered)"
    )
    p.add_argument(
        "--vehicle", default=None,
        help=f"vehicle name ({', '.join(available_vehicles())}) or folder, for every scenario "
        f"(None: each scenario's own vehicle, else {DEFAULT_VEHICLE}, as `auvsim run`)",
    )  # fmt: skip
    p.add_argument("--seeds", type=int, default=10, help=f"seeds per scenario, 1-{MAX_SEEDS}")
    p.add_argument(
        "--plant-uncertainty",
        type=int,
        default=0,
        help=f"M plants, 0-{MAX_PLANTS} (0: the nominal vehicle only), each with every "
        "controller and seed: a Latin hypercube (seed 0) of factors on the plant's "
        f"coefficients, each uniform over its range: {box_text()}",
    )
    p.add_argument("--out", type=Path, default=Path("renders/compare"), help="result folder")
    add_force_argument(p)
    add_batch_arguments(p, resume=True)
    p.set_defaults(func=cmd_compare)

    p = _command(sub, "run", "one scenario (shipped name or TOML file) with one controller")
    p.add_argument("scenario", help=f"a TOML file, or one of: {', '.join(shipped_scenarios())}")
    p.add_argument(
        "--controller",
        default="fuzzy-adrc-mfac",
        help=f"one of {', '.join(controllers.REGISTRY)}",
    )
    p.add_argument(
        "--vehicle", default=None, help="vehicle (None: the scenario's, else the default)"
    )
    p.add_argument(
        "--out",
        type=Path,
        default=None,
        help=f"result folder (None: {DEFAULT_RUN_FOLDER}/<scenario>__<controller>)",
    )
    add_force_argument(p)
    add_water_argument(p, "the scenario's own current and water")
    add_video_arguments(p, "<scenario>__<controller>.mp4")
    p.set_defaults(func=cmd_run)

    p = _command(sub, "tune", "tune every controller by the same procedure (fair tuning)")
    add_vehicle_argument(p)
    p.add_argument("--controller", action="append", help="only these (repeatable; None: all)")
    p.add_argument(
        "--profile",
        default="simulation",
        choices=["simulation", "lake"],
        help="which parameter set: simulation (1.5 m/s, 10 Hz) or lake (0.5 m/s, 4 Hz)",
    )
    p.add_argument(
        "--scenario",
        default=None,
        help="tuning scenario name or TOML file (None: the profile's)",
    )
    p.add_argument("--budget", type=int, default=160, help="evaluations per controller")
    p.add_argument("--initial", type=int, default=64, help="of which Sobol samples")
    p.add_argument("--seed", type=int, default=0, help="seed of the search")
    add_batch_arguments(p)
    where = p.add_mutually_exclusive_group()
    where.add_argument(
        "--out",
        type=Path,
        default=DEFAULT_TUNED_OUT,
        help="tuned-parameters file to write or update (a file auvsim tune wrote, or new)",
    )
    where.add_argument(
        "--install",
        action="store_true",
        help="update the package's own tuned parameters instead (what every run uses)",
    )
    p.set_defaults(func=cmd_tune)

    p = _command(sub, "vehicle", "mass properties and the linear yaw model of a vehicle")
    p.add_argument("name", nargs="?", default=DEFAULT_VEHICLE, help="vehicle name or folder")
    p.add_argument(
        "--speed-mps",
        type=float,
        action="append",
        help="speed(s) for the yaw model (repeatable; None: 1.5 and 0.5)",
    )
    p.add_argument("--primed", action="store_true", help="print the primed coefficients")
    p.add_argument("--json", action="store_true", help="as JSON")
    p.set_defaults(func=cmd_vehicle)

    p = _command(sub, "list", "the vehicles, controllers and shipped scenarios")
    p.add_argument("--json", action="store_true", help="as JSON")
    p.set_defaults(func=cmd_list)

    p = _command(sub, "plot", "one run at a glance: heading, rudder, track, depth (PNG/SVG/PDF)")
    p.add_argument("run", type=Path, help="a run's .npz file, or the folder holding it")
    p.add_argument(
        "--out", type=Path, default=None, help="figure file (None: the run's name with .png)"
    )
    p.add_argument("--force", action="store_true", help="replace an existing figure file")
    p.set_defaults(func=cmd_plot)

    add_render_parser(sub)
    add_view_parser(sub)
    return parser


class Terminated(KeyboardInterrupt):
    """SIGTERM (`timeout`, a CI cancel, `docker stop`): stops the work as Ctrl-C does."""


def _terminate(signum: int, frame: object) -> None:
    raise Terminated


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if threading.current_thread() is not threading.main_thread():  # signals reach only it
        return _run(args, argv)
    before = signal.signal(signal.SIGTERM, _terminate)
    try:
        return _run(args, argv)
    finally:
        signal.signal(signal.SIGTERM, before)  # main() called from Python: as it was


# the commands that step the physics, so compile numba's kernels on a fresh cache
SIMULATING = {"simulate", "paper", "compare", "run", "tune", "view"}


def _run(args: argparse.Namespace, argv: list[str] | None) -> int:
    try:
        check_mujoco_gl()  # before anything imports MuJoCo, which raises on a bad value
        if args.command in SIMULATING and not kernels_cached():
            print("auvsim: compiling the simulator's kernels with numba (once after an install "
                  "or a change to them: about a minute, longer on a busy machine, and each "
                  "batch worker compiles its own at the same time: several minutes)",
                  file=sys.stderr)  # fmt: skip
        return args.func(args)
    except AuvsimError as exc:
        print(f"auvsim: error: {exc}", file=sys.stderr)
        _say_what_was_kept(exc, args, argv)
        return 2
    except KeyboardInterrupt as exc:
        print("auvsim: interrupted; nothing was published", file=sys.stderr)
        _say_what_was_kept(exc, args, argv)
        return 143 if isinstance(exc, Terminated) else 130
    except BrokenPipeError:  # `auvsim vehicle | head`: the reader left; say nothing more
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141


def _say_what_was_kept(exc: BaseException, args: argparse.Namespace, argv: list[str] | None
                       ) -> None:  # fmt: skip
    """After a batch stopped short: where its finished runs wait and the exact command that
    goes on from them; or that nothing was left."""
    if not hasattr(args, "resume"):
        return
    kept = getattr(exc, "resumable_staging", None)
    if kept is None:
        if getattr(exc, "batch_started", False):  # not when refused before any run
            print("auvsim: no run had finished, so nothing was kept", file=sys.stderr)
        return
    words = list(sys.argv[1:] if argv is None else argv)
    if "--resume" not in words:
        words.append("--resume")
    print(f"auvsim: the runs finished so far are kept for a re-run with --resume (in "
          f"{kept}); to go on from them, run:\n"
          f"  auvsim {shlex.join(words)}", file=sys.stderr)  # fmt: skip
    if getattr(exc, "failures", None):  # a BatchError: its runs are deterministic
        print("auvsim: the runs that failed run the same again on --resume (the same inputs, "
              "the same physics): change what they say first", file=sys.stderr)


if __name__ == "__main__":
    sys.exit(main())

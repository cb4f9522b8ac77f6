"""The auvsim command line. Every user error ends with a message naming the field and exit 2."""

import argparse
import math
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

from auvsim import jsonio
from auvsim.errors import AuvsimError, InputError
from auvsim.physics.currents import CurrentChange, CurrentSpec, GaussMarkov
from auvsim.vehicles.vehicle import DEFAULT_VEHICLE, available_vehicles, load_vehicle


def add_vehicle_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--vehicle",
        default=DEFAULT_VEHICLE,
        help=f"vehicle name ({', '.join(available_vehicles())}) or folder; "
        f"default {DEFAULT_VEHICLE}",
    )


def add_current_arguments(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("current (direction: where the water flows toward, like heading)")
    g.add_argument("--current-speed-mps", type=float, default=0.0)
    g.add_argument("--current-dir-deg", type=float, default=0.0)
    g.add_argument("--current-vertical-up-mps", type=float, default=0.0)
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
    g.add_argument("--current-gm-dir-sigma-deg", type=float, default=0.0)
    g.add_argument("--current-gm-tau-s", type=float, default=60.0)
    g.add_argument("--seed", type=int, default=0, help="seed of the random current variation")


def current_from_args(a: argparse.Namespace) -> CurrentSpec:
    gm = None
    if a.current_gm_speed_sigma_mps or a.current_gm_dir_sigma_deg:
        gm = GaussMarkov(
            a.current_gm_speed_sigma_mps, a.current_gm_dir_sigma_deg, a.current_gm_tau_s, a.seed
        )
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


def _read_profile(path: Path) -> tuple[np.ndarray, np.ndarray]:
    try:
        data = np.genfromtxt(path, delimiter=",", names=True)
    except OSError as exc:
        raise InputError(f"--rudder-profile: cannot read {path}: {exc}") from None
    names = data.dtype.names or ()
    if "t_s" not in names or "rudder_deg" not in names:
        raise InputError(f"--rudder-profile {path}: needs columns t_s and rudder_deg")
    return np.atleast_1d(data["t_s"]), np.radians(np.atleast_1d(data["rudder_deg"]))


def _progress(total_s: float, label: str) -> tuple[Callable[[float], None], Callable[[], None]]:
    from tqdm import tqdm

    bar = tqdm(
        total=round(total_s, 3),
        unit="sim s",
        desc=label,
        leave=False,
        disable=not sys.stderr.isatty(),
    )

    def update(t: float) -> None:
        bar.n = round(t, 3)
        bar.refresh() if bar.n % 5 < 0.1 else None

    return update, bar.close


def cmd_simulate(a: argparse.Namespace) -> int:
    from auvsim.sim.simulation import Simulation

    vehicle = load_vehicle(a.vehicle)
    limit = math.degrees(vehicle.spec.rudder.limit_rad)
    if a.rudder_profile is not None:
        rudder = _read_profile(a.rudder_profile)
    else:
        if not (math.isfinite(a.rudder_deg) and abs(a.rudder_deg) <= limit):
            raise InputError(f"--rudder-deg must be in [-{limit:g}, {limit:g}], got {a.rudder_deg}")
        rudder = math.radians(a.rudder_deg)
    current = current_from_args(a)
    check_video_arguments(a, a.duration_s)
    sim = Simulation(vehicle, current, dt_s=a.dt_s, integrator=a.integrator)
    update, close = _progress(a.duration_s, "simulate")
    try:
        traj = sim.run(
            a.duration_s,
            rudder,
            control_period_s=a.control_period_s,
            speed_mps=a.speed_mps,
            depth_m=a.depth_m,
            heading_rad=math.radians(a.heading_deg),
            progress=update,
        )
    finally:
        close()
    paths = traj.save(a.out)
    if a.video:
        paths.append(render_video(a, vehicle, traj, a.out / "trajectory.mp4"))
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
        "coefficient_convention": vehicle.coefficients.convention,
        "yaw_models": [],
    }
    speeds = a.speed_mps or [1.5, 0.5]  # the paper's simulation and lake-trial speeds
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
                "steady_turn_rate_dps_per_deg": ym.steady_turn_rate_per_rudder,
                "straight_line_stable": ym.straight_line_stable,
            }
        )
    if a.primed:
        report["primed_coefficients"] = vehicle.coefficients.primed()
    if a.json:
        print(jsonio.dumps(report, indent=2))
        return 0
    if a.primed:
        print(primed_form(vehicle.coefficients))
    print(f"{vehicle.name}: {vehicle.spec.description}")
    buoyancy = vehicle.spec.buoyancy_n
    print(f"  mass {mass:.3f} kg, weight {mass * 9.81:.1f} N, buoyancy {buoyancy:.1f} N")
    print(f"  CG from CB (FRD) {report['cg_from_cb_m_frd']} m")
    print(f"  inertia about CG {report['inertia_about_cg_kg_m2']} kg m^2")
    print(f"  rudder +-{report['rudder_limit_deg']:g} deg at {report['rudder_rate_deg_s']:g} deg/s")
    print("  linear yaw model r/delta = (K1 s + K0) / (B2 s^2 + B1 s + B0):")
    for y in report["yaw_models"]:
        stable = "straight-line stable" if y["straight_line_stable"] else "straight-line UNSTABLE"
        print(
            f"   U = {y['speed_mps']:g} m/s: B2 {y['B2']:.4g}, B1 {y['B1']:.4g}, B0 {y['B0']:.4g}, "
            f"K1 {y['K1']:.4g}, K0 {y['K0']:.4g}; poles {y['poles_1_per_s']} 1/s; "
            f"steady turn {y['steady_turn_rate_dps_per_deg']:.4g} deg/s per deg; {stable}"
        )
    return 0


def cmd_paper(a: argparse.Namespace) -> int:
    from auvsim.experiments.paper import run_paper

    vehicle = load_vehicle(a.vehicle)
    require_workers(a.workers)
    out = run_paper(a.out, vehicle.name, a.quick, a.workers, video=not a.no_video)
    print(f"wrote {out / 'report.md'}")
    return 0


def add_video_arguments(p: argparse.ArgumentParser, file: str) -> None:
    p.add_argument("--video", action="store_true", help=f"also render {file} (offscreen)")
    p.add_argument("--video-camera", default="chase", help="chase or top (north up); default chase")
    p.add_argument(
        "--video-speed", type=float, default=1.0, help="playback speed; default 1 (real time)"
    )


def check_video_arguments(a: argparse.Namespace, duration_s: float) -> None:
    """Before the run: a bad video option must not cost a simulation, nor leave its files."""
    if a.video:
        from auvsim.video import render

        try:
            render.check_video_settings(
                a.video_camera, render.DEFAULT_WIDTH_PX, render.DEFAULT_HEIGHT_PX,
                render.DEFAULT_FPS, a.video_speed, duration_s,
            )  # fmt: skip
        except InputError as exc:
            raise InputError(f"--video-camera / --video-speed: {exc}") from None


def render_video(a: argparse.Namespace, vehicle, trajectory, path: Path, desired_path=None) -> Path:
    from auvsim.video.render import render_trajectory_video

    return render_trajectory_video(
        vehicle, trajectory, path, camera=a.video_camera, speed=a.video_speed,
        desired_path=desired_path,
    )  # fmt: skip


def cmd_run(a: argparse.Namespace) -> int:
    from auvsim.experiments.runner import run_scenario
    from auvsim.experiments.scenarios import load_scenario

    scenario = load_scenario(a.scenario)
    vehicle = load_vehicle(a.vehicle or scenario.vehicle or DEFAULT_VEHICLE)
    check_video_arguments(a, scenario.duration_s)
    result = run_scenario(scenario, a.controller, vehicle)
    stem = f"{scenario.name}__{a.controller}"
    paths = result.trajectory.save(a.out, stem=stem)
    if a.video:
        path = scenario.guidance.waypoints_ne_m if scenario.guidance is not None else None
        paths.append(render_video(a, vehicle, result.trajectory, a.out / f"{stem}.mp4", path))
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


def require_workers(workers: int) -> None:
    if not 1 <= workers <= 64:
        raise InputError(f"--workers must be in [1, 64], got {workers}")


def cmd_tune(a: argparse.Namespace) -> int:
    import controllers
    from auvsim.experiments.tuned import load_tuned, tuned_file
    from auvsim.experiments.tuning import TuningSetup, tune_all, write_tuned

    names = a.controller or list(controllers.REGISTRY)
    for n in names:
        if n not in controllers.REGISTRY:
            raise InputError(f"--controller must be one of {', '.join(controllers.REGISTRY)}")
    vehicle = load_vehicle(a.vehicle)
    require_workers(a.workers)
    setup = TuningSetup(vehicle.name, a.profile, a.budget, a.initial, a.seed, a.scenario)
    print(
        f"tuning {', '.join(names)} on {vehicle.name}: {a.budget} evaluations each, "
        f"{a.workers} worker(s)",
        file=sys.stderr,
    )
    results = tune_all(setup, names, a.workers)
    out = a.out or tuned_file()
    write_tuned(out, setup, results, load_tuned(out) if out.is_file() else {})
    for r in results:
        print(jsonio.dumps({k: r[k] for k in ("controller", "cost", "evaluations", "seconds")}))
    print(f"wrote {out}")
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


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="auvsim", description="Torpedo AUV simulator (MuJoCo)")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("simulate", help="run a vehicle with a rudder command; writes CSV/NPZ/JSON")
    add_vehicle_argument(p)
    r = p.add_mutually_exclusive_group()
    r.add_argument("--rudder-deg", type=float, default=0.0, help="constant rudder angle")
    r.add_argument(
        "--rudder-profile",
        type=Path,
        help="CSV with columns t_s, rudder_deg (linear interpolation)",
    )
    p.add_argument("--duration-s", type=float, default=60.0)
    p.add_argument("--dt-s", type=float, default=0.01, help="physics step")
    p.add_argument("--control-period-s", type=float, default=0.1, help="control period h")
    p.add_argument(
        "--integrator", default="rk4", choices=["rk4", "implicitfast", "euler", "implicit"]
    )
    p.add_argument("--speed-mps", type=float, default=None, help="speed held through the water")
    p.add_argument("--depth-m", type=float, default=10.0, help="depth held by the stern planes")
    p.add_argument("--heading-deg", type=float, default=0.0, help="initial heading")
    add_current_arguments(p)
    p.add_argument("--out", type=Path, default=Path("renders/simulate"))
    add_video_arguments(p, "trajectory.mp4")
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("paper", help="every paper scenario for every controller: report + figures")
    add_vehicle_argument(p)
    p.add_argument("--out", type=Path, default=Path("renders/paper"))
    p.add_argument("--quick", action="store_true", help="scenarios cut to 60 s (for CI)")
    p.add_argument("--workers", type=int, default=2, help="parallel processes")
    p.add_argument("--no-video", action="store_true", help="skip the comparison video")
    p.set_defaults(func=cmd_paper)

    p = sub.add_parser("run", help="one scenario (shipped name or TOML file) with one controller")
    import controllers
    from auvsim.experiments.scenarios import shipped_scenarios

    p.add_argument(
        "scenario", help=f"a TOML file, or one of: {', '.join(shipped_scenarios())}"
    )
    p.add_argument(
        "--controller",
        default="fuzzy-adrc-mfac",
        help=f"one of {', '.join(controllers.REGISTRY)}; default fuzzy-adrc-mfac",
    )
    p.add_argument("--vehicle", default=None, help="default: the scenario's, else the default")
    p.add_argument("--out", type=Path, default=Path("renders/run"), help="default renders/run")
    add_video_arguments(p, "<scenario>__<controller>.mp4")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("tune", help="tune every controller by the same procedure (fair tuning)")
    add_vehicle_argument(p)
    p.add_argument("--controller", action="append", help="only these (repeatable)")
    p.add_argument(
        "--profile",
        default="simulation",
        choices=["simulation", "lake"],
        help="which parameter set: simulation (1.5 m/s, 10 Hz) or lake (0.5 m/s, 4 Hz)",
    )
    p.add_argument(
        "--scenario",
        default=None,
        help="tuning scenario name or TOML file (default: the profile's)",
    )
    p.add_argument("--budget", type=int, default=160, help="evaluations per controller")
    p.add_argument("--initial", type=int, default=64, help="of which Sobol samples")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument(
        "--out",
        type=Path,
        default=None,
        help="tuned-parameters file (default: the package's, used by default)",
    )
    p.set_defaults(func=cmd_tune)

    p = sub.add_parser("vehicle", help="mass properties and the linear yaw model of a vehicle")
    p.add_argument("name", nargs="?", default=DEFAULT_VEHICLE)
    p.add_argument(
        "--speed-mps", type=float, action="append", help="speed(s) for the yaw model (1.5, 0.5)"
    )
    p.add_argument("--primed", action="store_true", help="print the primed coefficients")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_vehicle)

    from auvsim.video.render import add_render_parser

    add_render_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except AuvsimError as exc:
        print(f"auvsim: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())

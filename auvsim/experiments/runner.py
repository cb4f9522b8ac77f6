"""Run one scenario with one controller on one vehicle and compute its metrics."""

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

import controllers
from auvsim.errors import InputError, SimulationDiverged
from auvsim.experiments.autopilot import HeadingAutopilot, rudder_sign
from auvsim.experiments.guidance import LineOfSight
from auvsim.experiments.guidance3d import LineOfSight3D
from auvsim.experiments.metrics import (
    mae,
    mean,
    path_errors,
    rms,
    rmse,
    step_metrics,
    waypoint_arrivals,
)
from auvsim.experiments.scenarios import Scenario, load_scenario
from auvsim.experiments.tuned import PROFILE_SCENARIOS, tuned_parameters
from auvsim.navigation.dead_reckoning import drift_metrics
from auvsim.navigation.suite import Navigation
from auvsim.physics.water.field import WaterSpec, bottoms, check_hull_above
from auvsim.physics.water.waves import ENCOUNTER_SPEED_M_S
from auvsim.sim.depth_pitch import scheduled_gains
from auvsim.sim.sample import Sample
from auvsim.sim.simulation import MIN_DEPTH_M, Autopilots, Simulation
from auvsim.sim.trajectory import Trajectory
from auvsim.vehicles.vehicle import DEFAULT_VEHICLE, Vehicle, load_vehicle


@dataclass
class RunResult:
    scenario: str
    controller: str
    vehicle: str
    parameters: dict[str, float]
    trajectory: Trajectory
    metrics: dict[str, float]
    plant: str = "nominal"  # or how the simulated plant differs from the design vehicle
    # a run that stopped (run_or_stop): {"time_s", "reason"}; it has no trajectory or metrics
    stopped: dict | None = None


def make_controller(
    name: str,
    vehicle: Vehicle,
    control_period_s: float,
    params: dict[str, float] | None = None,
    profile: str = "simulation",
) -> controllers.HeadingController:
    """The named controller for this vehicle: its tuned parameters unless params are given."""
    if name not in controllers.REGISTRY:
        raise InputError(f"unknown controller {name!r}; known: {', '.join(controllers.REGISTRY)}")
    chosen = tuned_parameters(vehicle.name, name, profile) if params is None else params
    try:
        return controllers.make(
            name,
            sample_time_s=control_period_s,
            rudder_limit_rad=vehicle.spec.rudder.limit_rad,
            rudder_sign=rudder_sign(vehicle),
            **chosen,
        )
    except ValueError as exc:
        raise InputError(f"controller {name}: {exc}") from None


# A heading law as a plain function: (desired, heading, yaw_rate, applied_rudder) -> rudder,
# in rad and rad/s, marine convention; see docs/controllers.md for the rudder's sign.
HeadingLaw = Callable[[float, float, float, float], float]


class FunctionController:
    """A plain function with the controller protocol (no inner signals, nothing to reset)."""

    def __init__(self, law: HeadingLaw, sample_time_s: float, name: str | None = None):
        self.law = law
        self.sample_time_s = sample_time_s
        self.name = name or getattr(law, "__name__", "function")

    def reset(self) -> None:
        pass

    def step(self, desired: float, heading: float, yaw_rate: float, applied: float) -> float:
        return float(self.law(desired, heading, yaw_rate, applied))

    @property
    def signals(self) -> dict[str, float]:
        return {}


def run_scenario(
    scenario: Scenario,
    controller: "str | controllers.HeadingController | HeadingLaw",
    vehicle: Vehicle | None = None,
    params: dict[str, float] | None = None,
    plant: Vehicle | None = None,
    plant_label: str = "nominal",
    progress: Callable[[float], None] | None = None,
) -> RunResult:
    """Run a scenario with a controller and compute its metrics.

    controller: a registered name (made with its tuned parameters for `vehicle`, or `params`),
    any object with the controller protocol (controllers.HeadingController: reset, step,
    signals, name; it is reset first and should use the scenario's control_period_s), or a
    plain HeadingLaw function. Commands beyond the rudder's range are saturated by the servo
    (the recorded rudder_cmd_deg keeps what was asked). The simulation runs `plant`, by default
    the design vehicle.
    """
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario must be a Scenario (load_scenario), got {scenario!r}")
    for name, value in (("vehicle", vehicle), ("plant", plant)):
        if not isinstance(value, Vehicle | None):
            raise TypeError(f"{name} must be a Vehicle (load_vehicle(name)) or None, got {value!r}")
    if not isinstance(params, dict | None):
        raise TypeError(f"params must be a dict of parameter values or None, got {params!r}")
    vehicle = vehicle or load_vehicle(scenario.vehicle or DEFAULT_VEHICLE)
    plant = plant or vehicle
    ctrl = _controller(controller, vehicle, scenario, params)
    controller_name = getattr(ctrl, "name", type(ctrl).__name__)
    guidance, desired = desired_heading(scenario)
    navigation = Navigation(scenario.sensors) if scenario.sensors is not None else None
    measure = heading_sensor(scenario, navigation)
    autopilot = HeadingAutopilot(ctrl, desired, measure)
    path_3d = isinstance(guidance, LineOfSight3D)  # asked once, not every sample

    def signals() -> dict[str, float]:
        out = autopilot.signals()
        if navigation is not None:
            out.update(navigation.signals())
        if guidance is not None:
            out["cross_track_m"] = guidance.cross_track_m
            out["los_integral_s"] = guidance.integral_s
        if path_3d:
            out["vertical_track_m"] = guidance.vertical_track_m
            out["los_vertical_integral_s"] = guidance.vertical_integral_s
            out["desired_pitch_deg"] = math.degrees(guidance.pitch_rad)
        return out

    sim = scenario_simulation(scenario, plant)
    traj = sim.run(
        scenario.duration_s,
        autopilot,
        control_period_s=scenario.control_period_s,
        speed_mps=scenario.speed_mps,
        depth_m=scenario.depth_m,
        heading_rad=math.radians(scenario.initial_heading_deg),
        extra_signals=signals,
        progress=progress,
        hold_input=navigation.hold_sample if navigation is not None else None,
        pitch_command=desired_pitch(guidance),
    )
    metrics = compute_metrics(scenario, traj, math.degrees(plant.spec.rudder.limit_rad))
    # in the run's JSON summary too, so the files hold what the terminal showed
    traj.meta.update(
        scenario=scenario.name, controller=controller_name, plant=plant_label, metrics=metrics
    )
    g = scenario.guidance
    if g is not None:  # so that `auvsim render` of the run draws the path too
        path = g.waypoints_ned_m or g.waypoints_ne_m
        traj.meta["desired_path_m"] = [list(w) for w in path]
    used = {k: v for k, v in vars(ctrl.params).items()} if hasattr(ctrl, "params") else {}
    return RunResult(
        scenario.name, controller_name, vehicle.name, used, traj, metrics, plant_label
    )


def run_or_stop(
    scenario: Scenario,
    controller: str,
    vehicle: Vehicle | None = None,
    plant: Vehicle | None = None,
    plant_label: str = "nominal",
) -> RunResult:
    """run_scenario of a registered controller, or, for a run that stops (its hull broke the
    surface or reached the bottom: a batch's result, not its failure), the stop: `stopped`
    holds when (s) and why, with no trajectory and no metrics (a partial run's IAE or
    overshoot is not a whole run's). A divergence (a non-finite or absurd state) is raised."""
    try:
        return run_scenario(scenario, controller, vehicle, None, plant, plant_label)
    except SimulationDiverged as exc:
        if not exc.stopped:
            raise
        name = (vehicle or load_vehicle(scenario.vehicle or DEFAULT_VEHICLE)).name
        return RunResult(scenario.name, controller, name, {}, None, {}, plant_label,
                         {"time_s": round(exc.time_s, 9), "reason": exc.reason})  # fmt: skip


def _controller(
    controller: "str | controllers.HeadingController | HeadingLaw",
    vehicle: Vehicle,
    scenario: Scenario,
    params: dict[str, float] | None,
) -> controllers.HeadingController:
    if isinstance(controller, str):
        return make_controller(
            controller, vehicle, scenario.control_period_s, params, scenario.tuning_profile
        )
    if params is not None:
        raise InputError("params apply to a named controller only")
    if all(hasattr(controller, a) for a in ("step", "reset", "signals")):
        controller.reset()
        return controller
    if callable(controller):
        return FunctionController(controller, scenario.control_period_s)
    raise TypeError(
        "controller must be a registered name, an object with the controller protocol "
        f"(reset, step, signals) or a function, got {controller!r}"
    )


def scenario_simulation(scenario: Scenario, plant: Vehicle) -> Simulation:
    """The scenario's water (current, moving water, wave yaw moment) around the plant, at its
    time step."""
    speed = scenario.speed_mps or plant.spec.nominal_speed_mps
    waves = scenario.waves.for_vehicle(plant, speed) if scenario.waves is not None else None
    disturbance = waves.sampler() if waves is not None else None
    water = scenario.current
    if not scenario.water.is_still:
        water = WaterSpec.of(scenario.current) + scenario.water
    seabed = scenario.sensors.seabed_depth_m if scenario.sensors is not None else None
    check_start(scenario, plant)
    return Simulation(plant, water, dt_s=scenario.dt_s, disturbance=disturbance,
                      seabed_depth_m=seabed)  # fmt: skip


def tuning_mismatch(scenario: Scenario, vehicle: Vehicle) -> str | None:
    """A note where a scenario runs its profile's tuned parameters at another speed or control
    period than they were tuned at (they may not suit it: a newcomer's 1 m/s path with the
    0.5 m/s lake sets limit-cycled), else None."""
    tuned = load_scenario(PROFILE_SCENARIOS[scenario.tuning_profile])
    nominal = vehicle.spec.nominal_speed_mps
    speed, tuned_speed = scenario.speed_mps or nominal, tuned.speed_mps or nominal
    h, tuned_h = scenario.control_period_s, tuned.control_period_s
    if math.isclose(speed, tuned_speed) and math.isclose(h, tuned_h):
        return None
    return (f"note: {scenario.name} runs at {speed:g} m/s, control period {h:g} s, with the "
            f"'{scenario.tuning_profile}' profile's tuned parameters, tuned at {tuned_speed:g} "
            f"m/s, {tuned_h:g} s: they may not suit it (`auvsim tune --scenario` tunes on it)")


def check_start(scenario: Scenario, plant: Vehicle) -> None:
    """Refuse what the run would refuse at its start, without building it (a batch asks
    before it sends any run out): a sea on a coarser time grid (update_period_s) at a speed
    beyond its error bound's; a start depth, or a 3-D path's deepest waypoint, that puts the
    hull at or below the water's bottom. A path below the bottom cannot be flown: said before
    the run, not when the hull reaches the bottom minutes in (an attacker's find); a speed
    the plant's full thrust cannot hold (an attacker's 12 m/s ran with the thrust saturated);
    a control period at which the depth and pitch hold is unstable at the scenario's speed."""
    speed = scenario.speed_mps or plant.spec.nominal_speed_mps
    plant.check_speed(speed, f"scenario {scenario.name}: speed_mps")
    try:  # the depth and pitch hold the run designs (Simulation.holds), at its period and speed
        scheduled_gains(plant, speed, scenario.control_period_s, Autopilots().depth_pitch)
    except InputError as exc:
        raise InputError(f"scenario {scenario.name}: {exc}") from None
    for part in scenario.water.parts:  # the coarser sea's bound assumes a slower hull
        if getattr(part, "update_period_s", 0.0) > 0.0 and speed > ENCOUNTER_SPEED_M_S:
            raise InputError(
                f"speed_mps {speed:g} m/s with a sea's update_period_s > 0: its error bound "
                f"holds up to {ENCOUNTER_SPEED_M_S:g} m/s; set update_period_s = 0 (exact)"
            )
    seabed = scenario.sensors.seabed_depth_m if scenario.sensors is not None else None
    found = bottoms(WaterSpec.of(scenario.current) + scenario.water, seabed)
    check_hull_above(scenario.depth_m, plant.hull_radius_m, found, MIN_DEPTH_M)
    g = scenario.guidance
    if g is not None and g.waypoints_ned_m is not None:
        deepest = max(w[2] for w in g.waypoints_ned_m)
        check_hull_above(deepest, plant.hull_radius_m, found, MIN_DEPTH_M,
                         "the deepest waypoint's depth")  # fmt: skip


def desired_heading(
    scenario: Scenario,
) -> tuple[LineOfSight | LineOfSight3D | None, Callable[[Sample], float]]:
    """The scenario's desired-heading source, called once a control sample: its LOS guidance
    (returned too, for the cross-track error and a 3-D path's pitch) or its reference
    profile."""
    g = scenario.guidance
    if g is not None and g.waypoints_ned_m is not None:
        los3 = LineOfSight3D(
            np.array(g.waypoints_ned_m), g.lookahead_m, g.vertical_lookahead_m, g.acceptance_m,
            g.integral_gain_mps, g.vertical_integral_gain_mps,
        )  # fmt: skip

        def heading(s: Sample) -> float:
            p = s.position_ned_m
            return los3.update(float(p[0]), float(p[1]), float(p[2]), s.time_s)[0]

        return los3, heading
    if g is not None:
        los = LineOfSight(
            np.array(g.waypoints_ne_m), g.lookahead_m, g.acceptance_m, g.integral_gain_mps
        )
        return los, lambda s: los.heading_rad(s.position_ned_m[0], s.position_ned_m[1], s.time_s)
    ref = scenario.reference
    return None, lambda s: math.radians(ref.heading_deg(s.time_s))


def desired_pitch(
    guidance: LineOfSight | LineOfSight3D | None,
) -> Callable[[Sample], float] | None:
    """A 3-D path's desired pitch as the run's pitch command (None: the depth hold): asked
    after the heading source, it returns the pitch that source's update computed."""
    if not isinstance(guidance, LineOfSight3D):
        return None
    return lambda s: guidance.pitch_rad


def heading_sensor(
    scenario: Scenario, navigation: Navigation | None = None
) -> Callable[[Sample], tuple[float, float]] | None:
    """What the heading controller reads, (sample) -> (heading, yaw rate), rad and rad/s; None
    for the truth. With the scenario's [sensors]: the AHRS heading and the gyro's yaw rate
    (of `navigation`, made here if not given). Else the true heading with [sensor]'s white
    Gaussian noise (seeded) and the true yaw rate."""
    if scenario.sensors is not None:
        return (navigation or Navigation(scenario.sensors)).measure
    if scenario.heading_noise_deg == 0.0:
        return None
    rng = np.random.default_rng(scenario.noise_seed)
    sigma = math.radians(scenario.heading_noise_deg)

    def measure(s: Sample) -> tuple[float, float]:
        return s.heading_rad + sigma * float(rng.standard_normal()), float(s.nu[5])

    return measure


def unwrapped_desired_deg(traj: Trajectory) -> np.ndarray:
    """Desired heading, continuous and on the same turn as the recorded unwrapped heading."""
    actual = traj["heading_unwrapped_deg"]
    wrapped_error = (traj["desired_heading_deg"] - actual + 180.0) % 360.0 - 180.0
    return actual + wrapped_error


def compute_metrics(
    scenario: Scenario, traj: Trajectory, rudder_limit_deg: float
) -> dict[str, float]:
    a = scenario.analysis
    t = traj["t_s"]
    window = (t >= a.window_s[0] - 1e-9) & (t <= a.window_s[1] + 1e-9)
    actual = traj["heading_unwrapped_deg"]
    desired = unwrapped_desired_deg(traj)
    out: dict[str, float] = {}
    if a.kind == "step":
        out.update(
            step_metrics(
                t[window],
                actual[window],
                a.start_deg,
                a.target_deg,
                a.step_time_s,
                a.final_window_s,
                band_deg=a.band_deg,
            )
        )
        if a.steady_window_s is not None:
            steady = (t >= a.steady_window_s[0] - 1e-9) & (t <= a.steady_window_s[1] + 1e-9)
            out["sse_deg"] = mae(desired[steady], actual[steady])
            out["rms_deg"] = rms(actual[steady])
            out["desired_rms_deg"] = rms(desired[steady])
            out["rmse_deg"] = rmse(desired[steady], actual[steady])
    elif a.kind == "tracking":
        out["rms_deg"] = rms(actual[window])
        out["desired_rms_deg"] = rms(desired[window])
        out["rmse_deg"] = rmse(desired[window], actual[window])
        out["mae_deg"] = mae(desired[window], actual[window])
    elif a.kind == "mission":
        out.update(mission_metrics(scenario, traj, window))
    else:  # path
        out["rms_gap_to_desired_deg"] = abs(rms(actual[window]) - rms(desired[window]))
        out["rmse_deg"] = rmse(desired[window], actual[window])
        out["mae_deg"] = mae(desired[window], actual[window])
        out["cross_track_rms_m"] = rms(traj["cross_track_m"][window])
        out["cross_track_max_m"] = float(np.max(np.abs(traj["cross_track_m"][window])))
        if a.steady_window_s is not None:
            steady = (t >= a.steady_window_s[0] - 1e-9) & (t <= a.steady_window_s[1] + 1e-9)
            out["cross_track_steady_mean_m"] = mean(traj["cross_track_m"][steady])
    out["rudder_travel_deg"] = float(np.sum(np.abs(np.diff(traj["rudder_deg"][window]))))
    out["max_abs_rudder_cmd_deg"] = float(np.max(np.abs(traj["rudder_cmd_deg"][window])))
    # share of the window with the rudder within 0.5 deg of its limit: bang-bang shows here
    at_limit = np.abs(traj["rudder_deg"][window]) >= rudder_limit_deg - 0.5
    out["rudder_at_limit_fraction"] = float(np.mean(at_limit))
    if "dr_north_m" in traj.columns:  # the whole run's dead-reckoning drift
        out.update(drift_metrics(traj["x_m"], traj["y_m"], traj["dr_north_m"], traj["dr_east_m"]))
    return out


def mission_metrics(scenario: Scenario, traj: Trajectory, window: np.ndarray) -> dict[str, float]:
    """The waypoints reached in order over the whole run, and the track errors against the
    nearest point of the 3-D path over the window up to the last waypoint's arrival (after it
    the vehicle runs on past the path's end) (auvsim.experiments.metrics)."""
    waypoints = np.array(scenario.guidance.waypoints_ned_m)
    t = traj["t_s"]
    positions = np.column_stack([traj["x_m"], traj["y_m"], traj["z_m"]])
    times, closest = waypoint_arrivals(t, positions, waypoints, scenario.analysis.reach_radius_m)
    reached = int(np.count_nonzero(np.isfinite(times)))
    if reached == len(times):
        window = window & (t <= times[-1] + 1e-9)
    cross, vertical, depth = path_errors(positions[window], waypoints)
    return {
        "cross_track_rms_m": rms(cross),
        "cross_track_max_m": float(np.max(np.abs(cross))),
        "vertical_track_rms_m": rms(vertical),
        "vertical_track_max_m": float(np.max(np.abs(vertical))),
        "depth_rmse_m": rms(depth),
        "waypoints_reached": reached,
        "waypoints_to_reach": len(times),
        # when the last waypoint was reached, the others before it in order; NaN if not
        "mission_time_s": float(times[-1]) if reached == len(times) else math.nan,
        "waypoint_closest_max_m": float(np.max(closest)),
    }

"""3-D path following, closed loop on the simulation: the integral 3-D LOS against the offsets
plain LOS keeps in theory, and each shipped mission reaching its waypoints within the stated
tolerances (docs/missions.md) on Sailfish and REMUS 100."""

import dataclasses
import json
import math
import re
from pathlib import Path

import matplotlib.image
import numpy as np
import pytest

from auvsim.errors import InputError
from auvsim.experiments.metrics import path_errors, waypoint_arrivals
from auvsim.experiments.runner import run_scenario
from auvsim.experiments.scenarios import load_scenario, parse_scenario
from auvsim.sim.trajectory import load_npz
from auvsim.vehicles.vehicle import load_vehicle

SPEED_MPS, CROSS_MPS, DH, DV = 1.5, 0.3, 15.0, 20.0
GLIDE = math.radians(5.0)
STEADY = (250.0, 300.0)


def diving_leg(gain_mps: float) -> dict:
    """One long leg north diving at 5 deg, a current toward east across it; the same integral
    gain in both planes (sigma = U / 4: critically damped)."""
    end = [3000.0, 0.0, 10.0 + 3000.0 * math.tan(GLIDE)]
    return {
        "name": "diving_leg_in_cross_current",
        "duration_s": STEADY[1],
        "speed_mps": SPEED_MPS,
        "depth_m": 10.0,
        "current": {"speed_mps": CROSS_MPS, "direction_deg": 90.0},
        "guidance": {
            "waypoints_ned_m": [[0.0, 0.0, 10.0], end],
            "lookahead_m": DH,
            "vertical_lookahead_m": DV,
            "acceptance_m": 5.0,
            "integral_gain_mps": gain_mps,
            "vertical_integral_gain_mps": gain_mps,
        },
        "analysis": {"kind": "path", "steady_window_s": list(STEADY)},
    }


@pytest.fixture(scope="module")
def runs():
    return {
        gain: run_scenario(parse_scenario(diving_leg(gain), "test"), "pid")
        for gain in (0.0, SPEED_MPS / 4.0)
    }


def steady_mean(result, column: str) -> float:
    traj = result.trajectory
    return float(np.mean(traj[column][traj["t_s"] >= STEADY[0] - 1e-9]))


def test_plain_los_keeps_the_analytic_cross_track_offset_on_a_diving_leg(runs):
    """Holding the leg needs the crab angle asin(V / U_h), U_h = U cos(glide) the speed
    through the water in the horizontal; plain LOS makes it out of the error."""
    crab = math.asin(CROSS_MPS / (SPEED_MPS * math.cos(GLIDE)))
    steady = runs[0.0].metrics["cross_track_steady_mean_m"]
    assert steady == pytest.approx(DH * math.tan(crab), rel=0.01)  # 3.07 m to starboard


def test_integral_los_removes_both_offsets_and_its_states_carry_the_angles(runs):
    plain, integral = runs[0.0], runs[SPEED_MPS / 4.0]
    sigma = SPEED_MPS / 4.0
    assert abs(integral.metrics["cross_track_steady_mean_m"]) < 0.01
    assert abs(steady_mean(integral, "vertical_track_m")) < 0.01
    # with y_e = 0: psi - pi_h = -atan(sigma y_i / Dh) = -(the crab angle)
    crab = math.atan(sigma * integral.trajectory["los_integral_s"][-1] / DH)
    assert crab == pytest.approx(math.asin(CROSS_MPS / (SPEED_MPS * math.cos(GLIDE))), rel=0.01)
    # Vertically the angle the pitch must differ from the glide by (the angle of attack and
    # what the pitch loop leaves) is the vehicle's own at this speed and glide, whatever the
    # guidance: integral LOS carries it as atan(sigma z_i / Dv), plain LOS as atan(z_e / Dv),
    # so plain LOS keeps the offset z_e = sigma z_i that the integral run measured.
    z_i = steady_mean(integral, "los_vertical_integral_s")
    assert abs(sigma * z_i) > 0.1  # there is an offset to remove
    assert steady_mean(plain, "vertical_track_m") == pytest.approx(sigma * z_i, rel=0.02)


def test_the_vehicle_follows_the_glide_whatever_the_offset(runs):
    for result in runs.values():
        traj = result.trajectory
        late = traj["t_s"] >= STEADY[0] - 1e-9
        rate = np.diff(traj["z_m"][late]) / np.diff(traj["x_m"][late])
        assert np.mean(rate) == pytest.approx(math.tan(GLIDE), rel=0.01)


# -- the shipped missions ------------------------------------------------------------------

MISSIONS = ("depth_changes", "lawnmower", "helix_descent", "path_tracking_3d")
# The stated tolerances (docs/missions.md): every waypoint reached, in order, within the
# scenario's reach radius; the RMS track errors up to the last waypoint within these (m).
CROSS_TRACK_RMS_M = 2.0
VERTICAL_TRACK_RMS_M = 1.0


def mission(name: str, vehicle: str):
    scenario = load_scenario(name)
    if name == "path_tracking_3d" and vehicle == "remus100":
        # 7 N buoyant, REMUS needs 18.7 deg nose down only to stay level at 0.5 m/s (of a
        # 20 deg limit): it cannot dive there (docs/missions.md). At 1 m/s, sigma = U / 4.
        g = dataclasses.replace(scenario.guidance, vertical_integral_gain_mps=0.25)
        scenario = dataclasses.replace(scenario, speed_mps=1.0, guidance=g)
    return scenario


@pytest.mark.parametrize("vehicle", ["sailfish", "remus100"])
@pytest.mark.parametrize("name", MISSIONS)
def test_each_mission_reaches_its_waypoints(name, vehicle):
    scenario = mission(name, vehicle)
    m = run_scenario(scenario, "pid", load_vehicle(vehicle)).metrics
    assert m["waypoints_reached"] == m["waypoints_to_reach"] == len(
        scenario.guidance.waypoints_ned_m
    ) - 1
    assert m["waypoint_closest_max_m"] <= scenario.analysis.reach_radius_m
    assert m["cross_track_rms_m"] < CROSS_TRACK_RMS_M
    assert m["vertical_track_rms_m"] < VERTICAL_TRACK_RMS_M
    assert m["depth_rmse_m"] < VERTICAL_TRACK_RMS_M


# -- the scenario files ----------------------------------------------------------------------


def test_the_helix_waypoints_lie_on_the_stated_helix():
    """helix_descent.toml: radius 40 m round (0, 40), 10 m deeper a turn, 12 points a turn."""
    w = np.array(load_scenario("helix_descent").guidance.waypoints_ned_m)
    assert len(w) == 37
    np.testing.assert_allclose(np.hypot(w[:, 0], w[:, 1] - 40.0), 40.0, atol=2e-3)
    turned = np.unwrap(np.arctan2(w[:, 0], 40.0 - w[:, 1]))  # angle round the centre
    np.testing.assert_allclose(np.diff(turned), 2 * np.pi / 12, atol=1e-4)
    np.testing.assert_allclose(w[:, 2], 10.0 + 10.0 * (turned - turned[0]) / (2 * np.pi),
                               atol=2e-3)  # fmt: skip


def path_scenario(**guidance) -> dict:
    return {
        "name": "t",
        "duration_s": 60.0,
        "guidance": {"lookahead_m": 8.0, "acceptance_m": 5.0, **guidance},
        "analysis": {"kind": "mission"},
    }


NED = {"waypoints_ned_m": [[0.0, 0.0, 5.0], [60.0, 0.0, 8.0]], "vertical_lookahead_m": 8.0}


@pytest.mark.parametrize(
    ("guidance", "message"),
    [
        (
            {**NED, "waypoints_ne_m": [[0.0, 0.0], [60.0, 0.0]]},
            "exactly one of guidance.waypoints_ne_m and guidance.waypoints_ned_m",
        ),
        (
            {"waypoints_ned_m": NED["waypoints_ned_m"]},
            "guidance.vertical_lookahead_m is required with waypoints_ned_m",
        ),
        (
            {"waypoints_ne_m": [[0.0, 0.0], [60.0, 0.0]], "vertical_integral_gain_mps": 0.1},
            "vertical_integral_gain_mps is only allowed with waypoints_ned_m",
        ),
        (
            {**NED, "waypoints_ned_m": [[0.0, 0.0, 5.0], [20.0, 0.0, 15.0]]},
            "guidance.waypoints_ned_m: the leg from [0] to [1] climbs or dives at 26.6 deg",
        ),
        (
            {**NED, "waypoints_ned_m": [[0.0, 0.0, 5.0], [20.0, 0.0, 0.5]]},
            "guidance.waypoints_ned_m[1].depth_m must be a number in [1, 11000] m",
        ),
        (
            {**NED, "vertical_lookahead_m": 0.0},
            "guidance.vertical_lookahead_m must be a number in (0, inf) m",
        ),
    ],
)
def test_a_bad_3d_path_is_refused_by_name(guidance, message):
    with pytest.raises(InputError, match=re.escape(message)):
        parse_scenario(path_scenario(**guidance), "t.toml")


def test_a_mission_analysis_needs_a_3d_path():
    data = path_scenario(waypoints_ne_m=[[0.0, 0.0], [60.0, 0.0]])
    with pytest.raises(InputError, match=re.escape('analysis.kind = "mission" needs')):
        parse_scenario(data, "t.toml")


def test_auvsim_run_writes_the_mission_metrics_and_its_3d_figure(tmp_path, capsys, monkeypatch):
    from auvsim.cli import main

    scenario = tmp_path / "short_dive.toml"
    scenario.write_text(
        'name = "short_dive"\nduration_s = 40.0\nspeed_mps = 1.5\ndepth_m = 10.0\n'
        "[guidance]\nwaypoints_ned_m = [[0.0, 0.0, 10.0], [30.0, 0.0, 13.0]]\n"
        "lookahead_m = 15.0\nvertical_lookahead_m = 20.0\n"
        '[analysis]\nkind = "mission"\nreach_radius_m = 3.0\n'
    )
    out = tmp_path / "run"
    assert main(["run", str(scenario), "--controller", "pid", "--out", str(out)]) == 0
    capsys.readouterr()
    summary = json.loads((out / "short_dive__pid.json").read_text())
    metrics = summary["metrics"]
    assert metrics["waypoints_to_reach"] == 1
    # the same numbers as the metrics computed from the run's own record
    traj = load_npz(out / "short_dive__pid.npz")
    track = np.column_stack([traj["x_m"], traj["y_m"], traj["z_m"]])
    arrived, _ = waypoint_arrivals(traj["t_s"], track, np.array([[0, 0, 10.0], [30, 0, 13]]), 3.0)
    assert metrics["mission_time_s"] == pytest.approx(arrived[0])
    _, vertical, _ = path_errors(track[traj["t_s"] <= arrived[0] + 1e-9], [[0, 0, 10], [30, 0, 13]])
    assert metrics["vertical_track_max_m"] == pytest.approx(np.max(np.abs(vertical)))
    image = matplotlib.image.imread(out / "short_dive__pid_3d.png")
    assert image.ndim == 3 and np.std(image[..., :3]) > 0.05
    # the JSON keeps the path, so that `auvsim render` of the run draws it (renderer stubbed)
    assert summary["desired_path_m"] == [[0.0, 0.0, 10.0], [30.0, 0.0, 13.0]]
    drawn = {}

    def render(vehicle, trajectory, path, **kwargs):
        drawn.update(kwargs, vehicle=vehicle.name)
        Path(path).write_bytes(b"")

    monkeypatch.setattr("auvsim.video.replay.render_trajectory_video", render)
    video = tmp_path / "dive.mp4"
    assert main(["render", str(out / "short_dive__pid.npz"), "--out", str(video)]) == 0
    assert drawn["desired_path"] == summary["desired_path_m"]
    assert drawn["vehicle"] == summary["vehicle"]
    # and `auvsim plot` draws it on the track; a path edited into nonsense is refused by name
    import matplotlib.pyplot as plt

    closed = []
    monkeypatch.setattr(plt, "close", closed.append)  # keeps the figure to look into
    figure = tmp_path / "dive.png"
    assert main(["plot", str(out / "short_dive__pid.npz"), "--out", str(figure)]) == 0
    lines = [ln for ax in closed[0].axes for ln in ax.get_lines()]
    path_line = next(ln for ln in lines if ln.get_label() == "desired path")
    assert list(path_line.get_xdata()) == [0.0, 0.0]  # east
    assert list(path_line.get_ydata()) == [0.0, 30.0]  # north
    monkeypatch.undo()
    json_file = out / "short_dive__pid.json"
    json_file.write_text(json.dumps({**summary, "desired_path_m": [[0.0, "x"]]}))
    capsys.readouterr()
    assert main(["plot", str(out / "short_dive__pid.npz"), "--out", str(tmp_path / "b.png")]) == 2
    assert "desired_path_m in " in capsys.readouterr().err


def test_the_learning_task_refuses_a_3d_path_instead_of_holding_a_constant_depth():
    from auvsim.envs.task import Task

    with pytest.raises(InputError, match=r"a 3-D path .* is not supported as a learning task"):
        Task("helix_descent")


# -- the pitch command of Simulation.run -------------------------------------------------------


def test_a_pitch_command_that_is_the_depth_loop_gives_the_depth_holds_run():
    """Given as pitch_command, the depth hold's own outer law (PI on depth with conditional
    integration, auvsim.sim.simulation.Simulation.hold) must give the same run to rounding:
    the command is the pitch set point of the same sample, limited as the hold's."""
    from auvsim.sim.depth_pitch import DepthPitchDesign, scheduled_gains
    from auvsim.sim.simulation import Autopilots, Simulation

    vehicle, h, depth = load_vehicle("remus100"), 0.1, 10.0
    gains = scheduled_gains(vehicle, 1.5, h, DepthPitchDesign())
    limit = Autopilots.max_pitch_rad

    def depth_loop(target_m: float):
        integral = [0.0]

        def pitch(s) -> float:
            error = float(s.position_ned_m[2]) - target_m
            sp = gains.depth_kp_rad_per_m * error + gains.depth_ki_rad_per_ms * integral[0]
            if abs(sp) < limit:
                integral[0] += error * h
            return sp

        return pitch

    turn = math.radians(15.0)  # a turn disturbs depth and pitch, so the loop has work to do
    held = Simulation(vehicle).run(40.0, turn, control_period_s=h, depth_m=depth)
    commanded = Simulation(vehicle).run(
        40.0, turn, control_period_s=h, depth_m=depth, pitch_command=depth_loop(depth)
    )
    assert np.ptp(held["z_m"]) > 0.01
    for column in ("z_m", "pitch_deg", "stern_plane_deg", "heading_deg"):
        np.testing.assert_allclose(commanded[column], held[column], rtol=0, atol=1e-9)
    # and the command is what steers: aimed 2 m deeper than depth_m, the run goes there
    deeper = Simulation(vehicle).run(
        120.0, 0.0, control_period_s=h, depth_m=depth, pitch_command=depth_loop(depth + 2.0)
    )
    assert deeper["z_m"][-1] == pytest.approx(depth + 2.0, abs=0.02)


def test_a_non_finite_pitch_command_is_refused_by_name():
    from auvsim.sim.simulation import Simulation

    with pytest.raises(InputError, match="pitch command"):
        Simulation(load_vehicle("sailfish")).run(1.0, 0.0, pitch_command=lambda s: math.nan)

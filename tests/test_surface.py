"""The surface stop: a run whose hull rises out of the water (its envelope above the local
free surface: the mean level in still water, the waves' elevation in a sea) stops like one
that reaches the bottom, with its time and state named; a run that stays under does not.

The known answers here share no code with the stop: the hull's ends and radius are read from
the vehicle's geometry file, its highest point found by brute force over the whole cylinder
(side and ends, turned by scipy's rotations), the waves' elevation written out from Airy
theory (eta = a cos(k (x cos b + y sin b) - w t + e), deep water k = w^2 / g) and, for the
sea's accessor, the kinematic surface condition d eta/dt = the kernel's upward water velocity
at the mean level."""

import dataclasses
import math
import tomllib

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from auvsim.errors import InputError, SimulationDiverged
from auvsim.experiments.runner import run_scenario
from auvsim.experiments.scenarios import load_scenario
from auvsim.physics.water import waves as ww
from auvsim.physics.water.field import WaterField, WaterSpec
from auvsim.sim.sample import Sample
from auvsim.sim.simulation import SURFACE_TOLERANCE_M, Simulation

G = 9.80665
# a regular wave of moderate steepness (a k = 0.22): its slope across the hull's section
# moves the section's highest point off its top line by r (sqrt(1 + (a k)^2) - 1) = 4 mm
WAVE = ww.RegularWave(height_m=1.0, period_s=3.0, direction_deg=60.0, phase_deg=40.0)


@pytest.fixture(scope="module")
def hull(sailfish) -> tuple[float, float, float]:
    """(nose x, tail x, radius) about the CB, from the geometry file."""
    with open(sailfish.folder / "geometry.toml", "rb") as f:
        h = tomllib.load(f)["hull"]
    length = h["a_m"] - h["a_offset_m"] + h["b_m"] + h["c_m"] - h["c_offset_m"]
    return h["cb_from_nose_m"], h["cb_from_nose_m"] - length, h["diameter_m"] / 2.0


def airy_elevation(north: np.ndarray, east: np.ndarray, t: float) -> np.ndarray:
    """WAVE's elevation (m, up), deep water."""
    w = 2 * math.pi / WAVE.period_s
    k, b = w * w / G, math.radians(WAVE.direction_deg)
    phase = k * (north * math.cos(b) + east * math.sin(b)) - w * t + math.radians(WAVE.phase_deg)
    return WAVE.height_m / 2 * np.cos(phase)


def brute_height(hull, position, roll, pitch, heading, t, elevation) -> float:
    """The highest any point of the cylinder (400 x 720 points on its side, its end discs'
    rims included) stands above the free surface: -z - eta at that point's (north, east)."""
    nose, tail, r = hull
    x, a = np.meshgrid(np.linspace(tail, nose, 400), np.linspace(0, 2 * np.pi, 720))
    body = np.stack([x.ravel(), r * np.cos(a.ravel()), r * np.sin(a.ravel())], axis=1)  # FRD
    ned = Rotation.from_euler("ZYX", [heading, pitch, roll]).apply(body) + position
    return float(np.max(-ned[:, 2] - elevation(ned[:, 0], ned[:, 1], t)))


def pose(t, position, roll, pitch, heading) -> Sample:
    z = np.zeros(6)
    return Sample(t, np.asarray(position, float), roll, pitch, heading, z, z, 0.0, 0.0)


POSES = [  # time, position (NED), roll, pitch, heading (deg)
    (0.0, (0.0, 0.0, 1.2), 0.0, 0.0, 0.0),
    (3.7, (12.0, -4.0, 0.9), 25.0, 20.0, 130.0),
    (11.2, (-30.0, 8.0, 2.0), -40.0, -35.0, -75.0),
    (1.4, (5.0, 5.0, 1.5), 10.0, 80.0, 10.0),
    (7.9, (0.5, 40.0, 1.1), 0.0, -5.0, 200.0),
]


@pytest.mark.parametrize("water", ["still", "wave"])
@pytest.mark.parametrize(("t", "position", "roll", "pitch", "heading"), POSES)
def test_the_height_above_the_surface_is_the_highest_point_of_the_hull(
        sailfish, hull, water, t, position, roll, pitch, heading):  # fmt: skip
    """above_surface's top line against brute force over the whole cylinder, still water
    (the mean level) and a regular wave (its elevation at each point), rolled too."""
    sim = Simulation(sailfish, WaterSpec((WAVE,)) if water == "wave" else None)
    elevation = airy_elevation if water == "wave" else (lambda n, e, t: np.zeros_like(n))
    angles = [math.radians(v) for v in (roll, pitch, heading)]
    got, _, _ = sim.above_surface(pose(t, position, *angles))
    brute = brute_height(hull, np.array(position), *angles, t, elevation)
    # still water: the top line holds the highest point exactly (the grid's 0.5 deg on r);
    # the wave: the fine points' SURFACE_TOLERANCE_M and the 4 mm across the section
    tolerance = 1e-4 if water == "still" else SURFACE_TOLERANCE_M + 5e-3
    assert got == pytest.approx(brute, abs=tolerance)


def test_the_seas_elevation_rises_with_the_kernels_vertical_velocity(sailfish):
    """The kinematic surface condition of linear theory: d eta/dt at a point is the upward
    water velocity there at the mean level, which the compiled kernel evaluates (a central
    difference of the accessor against the kernel, in a short-crested sea)."""
    sea = ww.IrregularSea(hs_m=1.2, tp_s=5.0, direction_deg=30.0, spreading_s=5.0,
                          components=60, seed=4)  # fmt: skip
    field = WaterField(WaterSpec((sea,)))
    rng = np.random.default_rng(1)
    north, east, t = rng.uniform(-50, 50, 8), rng.uniform(-50, 50, 8), rng.uniform(0, 100, 8)
    dt = 1e-4
    rate = np.array([(field.elevation(north[i], east[i], t[i] + dt)
                      - field.elevation(north[i], east[i], t[i] - dt)) / (2 * dt)
                     for i in range(8)])  # fmt: skip
    up = [-field.sample(np.array([north[i], east[i], 0.0]), t[i]).velocity[2] for i in range(8)]
    np.testing.assert_allclose(rate, up, rtol=1e-6, atol=1e-9)
    assert np.ptp(rate) > 0.1  # the points differ: not one value compared eight times
    # and its variance is the sea's: Hs = 4 sqrt(m0), m0 = sum a^2 / 2
    assert 4 * math.sqrt(np.sum(field.wave_rows[:, ww.AMPLITUDE] ** 2) / 2) == pytest.approx(
        1.2, rel=0.05)  # fmt: skip


def stop_of(sim: Simulation, **run) -> SimulationDiverged:
    with pytest.raises(SimulationDiverged, match="the hull left the water") as caught:
        sim.run(**run)
    return caught.value


def reported_height(e: SimulationDiverged) -> float:
    """The height above the surface the message gives (m)."""
    return float(str(e).split(" stood ")[1].split(" m above")[0])


def state_pose(e: SimulationDiverged) -> tuple[np.ndarray, float, float, float]:
    s = e.state
    return (np.array([s["x_m"], s["y_m"], s["z_m"]]),
            *(math.radians(s[k]) for k in ("roll_deg", "pitch_deg", "heading_deg")))  # fmt: skip


# stern planes held at -10 deg (nose up) from 3 m: the Sailfish climbs to the surface
CLIMB = dict(duration_s=120.0, rudder=0.0, speed_mps=1.5, depth_m=3.0,
             stern_plane=math.radians(-10.0))  # fmt: skip


def test_a_climbing_hull_stops_where_it_leaves_still_water(sailfish, hull):
    """It stops at the first control sample whose hull (brute force) is above the mean
    level, with the time, the CB's depth and the pitch named; one sample earlier it ran."""
    e = stop_of(Simulation(sailfish), **CLIMB)
    position, roll, pitch, heading = state_pose(e)
    height = brute_height(hull, position, roll, pitch, heading, e.time_s,
                          lambda n, e_, t: np.zeros_like(n))  # fmt: skip
    assert 0.0 < height < 0.1  # out, by at most a sample's climb (1.5 m/s sin 37 deg x 0.1 s)
    message = str(e)
    assert f"t = {e.time_s:.3f} s" in message
    assert f"CB depth {position[2]:.4g} m" in message
    assert f"pitch {math.degrees(pitch):.3g} deg" in message
    assert reported_height(e) == pytest.approx(height, abs=1e-3)  # its 3 digits
    assert e.stopped and message.startswith("simulation stopped") and e.reason in message
    # the sample before: the same run, ended there, completes with its hull under water
    before = Simulation(sailfish).run(**{**CLIMB, "duration_s": e.time_s - 0.1})
    last = {k: before[k][-1] for k in ("x_m", "y_m", "z_m", "roll_deg", "pitch_deg",
                                       "heading_deg")}  # fmt: skip
    below = brute_height(hull, np.array([last["x_m"], last["y_m"], last["z_m"]]),
                         *(math.radians(last[k]) for k in ("roll_deg", "pitch_deg",
                                                           "heading_deg")),
                         before["t_s"][-1], lambda n, e_, t: np.zeros_like(n))  # fmt: skip
    assert below <= 0.0


def test_a_hull_at_the_shallowest_depth_allowed_stays_in(sailfish, hull):
    """Held level at 1 m (its top 0.84 m under the mean level, closer than its half length:
    a criterion on the CB's reach, not the hull's top, would stop it) it runs to the end."""
    traj = Simulation(sailfish).run(60.0, 0.0, depth_m=1.0)
    assert traj["t_s"][-1] == pytest.approx(60.0)
    nose, tail, r = hull
    pitch = np.radians(traj["pitch_deg"])
    top = np.maximum(nose * np.sin(pitch), tail * np.sin(pitch)) + r * np.cos(pitch) - traj["z_m"]
    assert -0.9 < top.max() < 0.0


def test_in_a_sea_the_stop_is_at_the_local_elevation(sailfish, hull):
    """The same climb in a regular wave stops where the hull (brute force) stands above the
    wave's own elevation (written out here), not the mean level: at another time than in
    still water, and no sample earlier."""
    still = stop_of(Simulation(sailfish), **CLIMB)
    e = stop_of(Simulation(sailfish, WaterSpec((WAVE,))), **CLIMB)
    assert e.time_s != pytest.approx(still.time_s, abs=0.05)
    height = brute_height(hull, *state_pose(e), e.time_s, airy_elevation)
    assert height > 0.0
    assert reported_height(e) == pytest.approx(height, abs=SURFACE_TOLERANCE_M + 5e-3)
    before = Simulation(sailfish, WaterSpec((WAVE,))).run(**{**CLIMB,
                                                             "duration_s": e.time_s - 0.1})
    cols = [before[k][-1] for k in ("x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "heading_deg")]
    below = brute_height(hull, np.array(cols[:3]), *np.radians(cols[3:]), before["t_s"][-1],
                         airy_elevation)  # fmt: skip
    # the fine points may miss the highest by SURFACE_TOLERANCE_M (and 5 mm across the section)
    assert below <= SURFACE_TOLERANCE_M + 5e-3


def test_a_shipped_sea_scenario_runs_under_the_surface():
    """lake_15_sea (Hs 0.875 m, at 3 m) runs whole: the stop looks at every sample there
    (its CB above the guard depth) and finds the hull in the water."""
    scenario = load_scenario("lake_15_sea")
    result = run_scenario(scenario, "pid")
    assert result.trajectory["t_s"][-1] == pytest.approx(scenario.duration_s)
    # teeth: the same sea and run 2 m higher (its top 0.84 m under the mean level, where the
    # sea's troughs reach) stops on the surface
    shallow = dataclasses.replace(scenario, depth_m=1.0)
    with pytest.raises(SimulationDiverged, match="the hull left the water"):
        run_scenario(shallow, "pid")


def test_a_start_in_a_trough_is_refused(sailfish, hull):
    """At 1 m (the shallowest start) under a 3 m wave whose trough is on the CB at t = 0
    (phase 180 deg at the origin: eta = -1.5 m there), the start is refused naming depth_m:
    the level hull's top over the CB stands 1.5 - 1 + r above the surface; under its crest
    (phase 0) it starts. The stop finds the highest point to SURFACE_TOLERANCE_M."""
    trough = ww.RegularWave(height_m=3.0, period_s=8.0, phase_deg=180.0)
    with pytest.raises(InputError, match=r"depth_m 1 m puts the hull out of the water at the "
                                         r"start: its top stands [\d.]+ m above") as e:  # fmt: skip
        Simulation(sailfish, WaterSpec((trough,))).run(1.0, depth_m=1.0)
    stood = float(str(e.value).split(" stands ")[1].split(" m above")[0])
    assert stood == pytest.approx(1.5 - 1.0 + hull[2], abs=SURFACE_TOLERANCE_M)
    # the allowed start (a newcomer asked for it): deeper than 1 m + that height, and it is
    deepest = float(str(e.value).split("depth_m must be more than ")[1].split(" m")[0])
    assert deepest == pytest.approx(1.0 + stood, abs=0.011)
    Simulation(sailfish, WaterSpec((trough,))).run(0.1, depth_m=deepest + 0.01)
    crest = dataclasses.replace(trough, phase_deg=0.0)
    Simulation(sailfish, WaterSpec((crest,))).run(0.1, depth_m=1.0)


def test_the_surface_stop_is_called_a_stop_not_a_divergence(sailfish):
    """A newcomer's find: "simulation diverged ... the hull left the water", and "y_m=-0"."""
    from auvsim.errors import SimulationDiverged

    trough = ww.RegularWave(height_m=3.0, period_s=8.0, phase_deg=180.0)
    sim = Simulation(sailfish, WaterSpec((trough,)))
    with pytest.raises(SimulationDiverged) as stop:
        sim.run(60.0, 0.0, depth_m=2.2, stern_plane=math.radians(-20.0))  # planes: climb
    message = str(stop.value)
    assert message.startswith("simulation stopped at t = ") and "left the water" in message
    assert "=-0," not in message and "=-0)" not in message

"""The surface and bottom stops are looked at after every physics step, not only at the
control samples: a run stops at the first physics step whose hull is out of the water or at
the bottom, with that step's time and (finite) state, on the compiled path (the fused loop,
advance_compiled) and the Python stepping path alike, to the bit.

The known answers share no code with the stops: every physics step's qpos is recorded from
mujoco.mj_step itself (the Python stepping path), its attitude turned by
scipy's rotations, the hull's ends and radius read from the geometry file, the hull's highest
point above the sea found by brute force over the whole cylinder (test_surface.brute_height),
the sea's elevation written out from its components (sum of a cos(k (n cos b + e sin b) - w t
+ eps)), and the hull's lowest point found by brute force over the same cylinder."""

import contextlib
import dataclasses
import math
from collections.abc import Callable

import mujoco
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from auvsim.envs.gym_env import AuvEnv
from auvsim.errors import SimulationDiverged
from auvsim.experiments.runner import run_scenario
from auvsim.experiments.scenarios import load_scenario
from auvsim.physics.water import kinds as wk
from auvsim.physics.water import waves as ww
from auvsim.physics.water.field import WaterField, WaterSpec
from auvsim.sim.simulation import Simulation
from tests import test_env_surface, test_surface
from tests.batch_tasks import BROACH_SCENARIO

hull = test_surface.hull  # the fixture: (nose x, tail x, radius) from the geometry file
buoyant = test_env_surface.buoyant  # the fixture: a Sailfish 100 N buoyant, which rises
S = np.diag([1.0, -1.0, -1.0])  # MuJoCo's world NWU / body FLU to NED / FRD
# The colleague's find: the broach scenario in a steeper sea (Hs 2.5 m) threw the hull out
# between two samples; at 4 Hz its state went non-finite within the period (a divergence at
# 3.25 s), at 10 Hz it stopped at the 3.2 s sample
STEEP = BROACH_SCENARIO.replace("hs_m = 1.25", "hs_m = 2.5")
RUN_SUBSTEPS = 10  # Simulation.run's default control period (0.1 s) at its dt (0.01 s)


@pytest.fixture(scope="module")
def steep(tmp_path_factory):
    path = tmp_path_factory.mktemp("broach") / "broach.toml"
    path.write_text(STEEP)
    return load_scenario(str(path))


def pose(qpos: np.ndarray) -> tuple[np.ndarray, float, float, float]:
    """(NED position, roll, pitch, heading) of a free joint's qpos, by scipy's rotations."""
    w, x, y, z = qpos[3:7]
    ned = S @ Rotation.from_quat([x, y, z, w]).as_matrix() @ S
    heading, pitch, roll = Rotation.from_matrix(ned).as_euler("ZYX")
    return S @ qpos[:3], roll, pitch, heading


def sea_elevation(water: WaterSpec) -> Callable:
    """eta(north, east, t) of the water's waves, written out from their components."""
    rows = WaterField(water).wave_rows
    a, w, k, cb, sb, eps = (rows[:, c][:, None] for c in (
        ww.AMPLITUDE, ww.OMEGA, ww.K, ww.COS_BETA, ww.SIN_BETA, ww.PHASE))  # fmt: skip

    def eta(north, east, t):
        theta = k * (np.ravel(north)[None] * cb + np.ravel(east)[None] * sb) - w * t + eps
        return np.sum(a * np.cos(theta), axis=0).reshape(np.shape(north))

    return eta


def lowest_point(hull, qpos: np.ndarray) -> float:
    """The deepest any point of the cylinder (400 x 720 points, the end discs' rims
    included) reaches (m, NED down)."""
    nose, tail, r = hull
    x, a = np.meshgrid(np.linspace(tail, nose, 400), np.linspace(0, 2 * np.pi, 720))
    body = np.stack([x.ravel(), r * np.cos(a.ravel()), r * np.sin(a.ravel())], axis=1)
    position, roll, pitch, heading = pose(qpos)
    ned = Rotation.from_euler("ZYX", [heading, pitch, roll]).apply(body) + position
    return float(np.max(ned[:, 2]))


def stop(run: Callable[[], object]) -> SimulationDiverged:
    with pytest.raises(SimulationDiverged) as caught:
        run()
    return caught.value


@contextlib.contextmanager
def recorded_steps(monkeypatch):
    """The Python stepping path, recording (MjData, time, qpos) after every physics step (from
    mujoco.mj_step) into the list it yields."""
    steps = []
    step = mujoco.mj_step

    def recorded(m, d, nstep=1):
        for _ in range(nstep):  # mj_step(m, d, n) is n steps: each one seen
            step(m, d)
            steps.append((d, d.time, d.qpos.copy()))

    with monkeypatch.context() as patch:
        patch.setattr(Simulation, "_steps_compiled", lambda self: False)
        patch.setattr(mujoco, "mj_step", recorded)
        yield steps


def of_last(steps: list) -> list:
    """(time, qpos) of the steps of the MjData stepped last."""
    last = steps[-1][0]
    return [(t, q) for d, t, q in steps if d is last]


def stepped_stop(monkeypatch, run: Callable[[], object]) -> tuple[SimulationDiverged, list]:
    """run's stop on the Python stepping path, with (time, qpos) after every physics step of
    the MjData that stopped."""
    with recorded_steps(monkeypatch) as steps:
        e = stop(run)
    return e, of_last(steps)


def assert_stopped_at_the_last_step(e: SimulationDiverged, steps: list, what: str) -> None:
    """A stop (not a divergence) at the last physics step run, with its time and state."""
    assert e.stopped and what in str(e), str(e)
    t, q = steps[-1]
    assert e.time_s == t
    assert (e.state["x_m"], e.state["y_m"], e.state["z_m"]) == (q[0], -q[1], -q[2])
    assert all(math.isfinite(v) for v in e.state.values())


def period_steps(steps: list, substeps: int) -> list:
    """The physics steps from the last control sample before the stop (included: the run's
    start is step 0) to the stop."""
    return steps[-((len(steps) - 1) % substeps + 2):]


@pytest.mark.parametrize("control_period_s", [0.25, 0.1])
def test_a_hull_thrown_out_of_a_steep_sea_stops_at_that_physics_step(
        monkeypatch, steep, hull, control_period_s):  # fmt: skip
    """The broach at 4 Hz and 10 Hz: a stop (no divergence), at the first physics step whose
    hull (brute force) stands above the sea, the steps before it in its period (and the
    sample before) under; the compiled path stops at the same step with the same state."""
    scenario = dataclasses.replace(steep, control_period_s=control_period_s)
    compiled = stop(lambda: run_scenario(scenario, "pid"))
    e, steps = stepped_stop(monkeypatch, lambda: run_scenario(scenario, "pid"))
    assert_stopped_at_the_last_step(e, steps, "the hull left the water")
    assert (compiled.time_s, compiled.state, compiled.reason) == (e.time_s, e.state, e.reason)
    eta = sea_elevation(scenario.water)
    substeps = round(control_period_s / scenario.dt_s)
    heights = [test_surface.brute_height(hull, *pose(q), t, eta)
               for t, q in period_steps(steps, substeps)]  # fmt: skip
    assert heights[-1] > 0.0 and max(heights[:-1]) <= 0.0, heights
    # not at a control sample: the old per-sample check would have looked later
    assert round(e.time_s / control_period_s, 6) % 1 != 0


def test_a_climb_out_of_still_water_stops_at_that_physics_step(monkeypatch, sailfish, hull):
    """test_surface's climb on the stern planes (still water: the fused loop reads the next
    sample in compiled code) stops at the first physics step whose hull (brute force) is
    above the mean level, by at most that step's rise, on both paths."""
    def run():
        return Simulation(sailfish).run(**test_surface.CLIMB)

    compiled = stop(run)
    e, steps = stepped_stop(monkeypatch, run)
    assert_stopped_at_the_last_step(e, steps, "the hull left the water")
    assert (compiled.time_s, compiled.state) == (e.time_s, e.state)

    def mean_level(north, east, t):
        return np.zeros_like(north)

    heights = [test_surface.brute_height(hull, *pose(q), t, mean_level)
               for t, q in period_steps(steps, RUN_SUBSTEPS)]  # fmt: skip
    assert 0.0 < heights[-1] < 1.5 * 0.01  # out by at most one step's climb at 1.5 m/s
    assert max(heights[:-1]) <= 0.0


@pytest.mark.parametrize("bottom", ["profile", "seabed"])
def test_a_dive_into_the_bottom_stops_at_the_physics_step_it_reaches_it(
        monkeypatch, sailfish, hull, bottom):  # fmt: skip
    """Nose down from 20 m toward a bottom at 30 m (a power-law profile's water_depth_m, the
    water moving; or a still water's DVL seabed): the run stops at the first physics step
    whose hull's lowest point (brute force over the pitched cylinder) is at or below 30 m,
    the steps before above it, on both paths to the bit."""
    def run():
        sim = (Simulation(sailfish, WaterSpec((wk.PowerLawProfile(0.5, 45.0, 30.0),)))
               if bottom == "profile" else Simulation(sailfish, seabed_depth_m=30.0))  # fmt: skip
        return sim.run(300.0, depth_m=20.0, pitch_command=lambda s: math.radians(-30.0))

    compiled = stop(run)
    e, steps = stepped_stop(monkeypatch, run)
    assert_stopped_at_the_last_step(e, steps, "reached the bottom of the water")
    assert (compiled.time_s, compiled.state) == (e.time_s, e.state)
    lowest = [lowest_point(hull, q) for _, q in period_steps(steps, RUN_SUBSTEPS)]
    # the grid's 0.5 deg on the radius leaves the rim at most r (1 - cos 0.25 deg) = 2e-6 m high
    assert 30.0 - 2e-6 <= lowest[-1] < 30.0 + 0.01  # at most a step's descent past it
    assert max(lowest[:-1]) < 30.0


def test_an_episode_ends_at_the_physics_step_the_hull_leaves_the_water(monkeypatch, hull,
                                                                       buoyant):
    """test_env_surface's buoyant Sailfish rising from 1 m: the Gymnasium env's episode ends
    at the first physics step whose hull (brute force) is above the mean level, the steps
    before it under; its last sample is that step's, the same with the compiled period."""
    def episode():
        env = AuvEnv(test_env_surface.SHALLOW, vehicle=buoyant,
                     duration_s=test_env_surface.DURATION_S)
        env.reset(seed=0)
        for a in test_env_surface.actions(env.task.steps_per_episode):
            obs, _, terminated, truncated, info = env.step(a)
            if terminated or truncated:
                break
        env.close()
        return obs, terminated, info

    obs, terminated, info = episode()
    with recorded_steps(monkeypatch) as recorded:
        stepped = episode()
    steps = of_last(recorded)
    assert terminated and "the hull left the water" in info["stop_reason"]
    assert np.array_equal(stepped[0], obs) and stepped[2] == info
    assert info["time_s"] == steps[-1][0]

    def mean_level(north, east, t):
        return np.zeros_like(north)

    substeps = round(test_env_surface.SHALLOW.control_period_s / test_env_surface.SHALLOW.dt_s)
    heights = [test_surface.brute_height(hull, *pose(q), t, mean_level)
               for t, q in period_steps(steps, substeps)]  # fmt: skip
    assert heights[-1] > 0.0 and max(heights[:-1]) <= 0.0


@pytest.mark.parametrize("water", ["still", "wave"])
def test_the_step_look_finds_what_brute_force_finds_at_random_poses(sailfish, hull, water):
    """Simulation.stop_reached (the look after each physics step) on 120 random poses near
    the surface and a DVL seabed at 6 m (CB 0.3 m above the mean level to 6.2 m down, pitched
    up to 60 deg, rolled, any heading and time): stopped exactly where brute force over the
    cylinder has the hull above the surface (still water, test_surface's regular wave) or at
    the bed, the poses within the looks' tolerance of either excepted."""
    spec = WaterSpec((test_surface.WAVE,)) if water == "wave" else None
    sim = Simulation(sailfish, spec, seabed_depth_m=6.0)
    eta = test_surface.airy_elevation if water == "wave" else (
        lambda north, east, t: np.zeros_like(north))  # fmt: skip
    tolerance = 1e-4 if water == "still" else test_surface.SURFACE_TOLERANCE_M + 5e-3
    rng = np.random.default_rng(11)
    decided = {True: 0, False: 0}
    for _ in range(120):
        position = np.array([rng.uniform(-20, 20), rng.uniform(-20, 20), rng.uniform(-0.3, 6.2)])
        roll, pitch, heading = np.radians([rng.uniform(-90, 90), rng.uniform(-60, 60),
                                           rng.uniform(-180, 180)])  # fmt: skip
        t = rng.uniform(0.0, 30.0)
        x, y, z, w = Rotation.from_matrix(
            S @ Rotation.from_euler("ZYX", [heading, pitch, roll]).as_matrix() @ S).as_quat()
        qpos = np.zeros(7)
        qpos[:3], qpos[3:] = S @ position, (w, x, y, z)
        sim.data.qpos[:7], sim.data.time = qpos, t
        height = test_surface.brute_height(hull, position, roll, pitch, heading, t, eta)
        depth = lowest_point(hull, qpos)
        if abs(height) < tolerance or abs(depth - 6.0) < 1e-5:
            continue
        stopped = height > 0.0 or depth >= 6.0
        assert sim.stop_reached() == stopped, (position, roll, pitch, heading, t, height, depth)
        decided[stopped] += 1
    assert min(decided.values()) >= 20, decided  # both answers, many times

"""The MuJoCo coupling and the compiled layer against an independent solve_ivp integration
of the same equations (tests/reference_6dof.py: its own wrench, water and rigid body), in
still water, uniform currents (steady and changing), a linear shear and a regular wave."""

import math

import numpy as np
import pytest

from auvsim.physics.currents import CurrentChange, CurrentSpec
from auvsim.physics.water.field import WaterSpec
from auvsim.physics.water.kinds import LinearShear
from auvsim.physics.water.waves import RegularWave
from auvsim.sim.depth_pitch import DepthPitchGains
from auvsim.sim.simulation import Autopilots, Simulation
from tests.helpers import heading_error_deg
from tests.reference_6dof import AiryWave, Reference, Shear, Uniform, Water, quat_to_rot

THRUST_N = 3.86  # Prestero's thrust at 1.5 m/s, held constant so both sides see the same input
# Each water twice: as the simulator's spec and as the reference's own description.
STILL = (None, Water())
CURRENT = (CurrentSpec(0.5, 45.0), Water(Uniform(0.5, 45.0)))
# time-varying: its acceleration enters through the added mass and the Froude-Krylov force
RAMPED = (
    CurrentSpec(
        0.3,
        45.0,
        changes=(CurrentChange(8.0, 0.7, 120.0, 0.1), CurrentChange(20.0, 0.2, 300.0)),
        ramp_s=4.0,
    ),
    Water(Uniform(0.3, 45.0, 0.0, ((8.0, 0.7, 120.0, 0.1), (20.0, 0.2, 300.0, 0.0)), 4.0)),
)
# 0.3 m/s toward east growing 0.05 1/s to the south: the water turns at 0.025 rad/s
SHEAR = (
    WaterSpec((LinearShear(0.3, 90.0, 0.05, 5.0, 0.0),)),
    Water(Shear(0.3, 90.0, 0.05, 5.0, 0.0)),
)
# a 1.5 m, 4 s wave (25 m long, 16 hull lengths) from abeam of the first leg, over 30 m of
# water: orbital speed 0.12 m/s and acceleration 0.18 m/s^2 at the hull's 10 m
WAVE = (
    WaterSpec((RegularWave(1.5, 4.0, 90.0, 30.0, 30.0),)),
    Water(AiryWave(1.5, 4.0, 90.0, 30.0, 30.0)),
)


def zigzag(sample) -> float:
    """+-15 deg rudder, switched every 10 s."""
    return math.radians(15.0) * (1.0 if (sample.time_s // 10.0) % 2 == 0 else -1.0)


def mujoco_and_reference(
    vehicle, duration_s, dt_s, integrator, every=10, water=CURRENT, autopilots=None
):
    spec, reference_water = water
    sim = Simulation(vehicle, spec, dt_s=dt_s, integrator=integrator, autopilots=autopilots)
    traj = sim.run(duration_s, zigzag, control_period_s=dt_s, thrust_n=THRUST_N)
    t = traj["t_s"]
    rudder = np.radians(traj["rudder_deg"])
    stern = np.radians(traj["stern_plane_deg"])
    x0 = np.zeros(13)
    x0[2] = traj["z_m"][0]
    x0[3] = 1.0
    x0[7:10] = [traj["u_mps"][0], traj["v_mps"][0], traj["w_mps"][0]]
    ref = Reference(vehicle, reference_water)
    sol = ref.integrate(
        t[::every],
        x0,
        lambda tt: np.interp(tt, t, rudder),
        lambda tt: np.interp(tt, t, stern),
        lambda tt: THRUST_N,
        rtol=1e-9,
        atol=1e-9,
        max_step=0.05,
    )
    assert sol.status == 0
    heading_ref = np.degrees(
        [math.atan2(r[1, 0], r[0, 0]) for r in (quat_to_rot(q) for q in sol.y[3:7].T)]
    )
    heading_err = heading_error_deg(traj["heading_deg"][::every], heading_ref)
    pos_err = np.linalg.norm(
        np.vstack([traj[c][::every] for c in ("x_m", "y_m", "z_m")]) - sol.y[0:3], axis=0
    )
    return traj, np.max(np.abs(heading_err)), np.max(pos_err)


def test_rk4_matches_independent_integration_over_a_minute_of_zigzag(remus):
    traj, heading_err, pos_err = mujoco_and_reference(remus, 60.0, 0.01, "rk4")
    # the run really manoeuvres: several turns, and it travels in the current
    assert np.ptp(traj["heading_unwrapped_deg"]) > 90.0
    path = np.sum(np.hypot(np.diff(traj["x_m"]), np.diff(traj["y_m"])))
    assert path > 40.0, path
    assert heading_err < 0.05, heading_err
    assert pos_err < 0.05, pos_err


def test_rk4_matches_independent_integration_in_a_changing_current(remus):
    """Ramps of speed, direction and a vertical component: the current's acceleration enters
    through the added mass and the Froude-Krylov force."""
    traj, heading_err, pos_err = mujoco_and_reference(remus, 30.0, 0.01, "rk4", water=RAMPED)
    assert np.ptp(traj["current_dir_deg"]) > 60.0  # the current really turned
    assert heading_err < 0.05, heading_err
    assert pos_err < 0.05, pos_err


def test_rk4_matches_independent_integration_in_still_water(remus):
    traj, heading_err, pos_err = mujoco_and_reference(remus, 20.0, 0.01, "rk4", water=STILL)
    assert np.ptp(traj["heading_unwrapped_deg"]) > 30.0
    assert heading_err < 0.05, heading_err
    assert pos_err < 0.05, pos_err


def test_rk4_matches_independent_integration_in_a_shear_current(remus):
    """The water's rotation in nu_r (half the curl) and the current's change across the track."""
    traj, heading_err, pos_err = mujoco_and_reference(remus, 30.0, 0.01, "rk4", water=SHEAR)
    drift = traj["y_m"][-1] - traj["y_m"][0]
    assert np.ptp(traj["current_speed_mps"]) > 0.1  # the hull crossed the shear
    assert drift > 5.0, drift
    assert heading_err < 0.05, heading_err
    assert pos_err < 0.05, pos_err


def test_rk4_matches_independent_integration_in_a_regular_wave(remus):
    """The wave's acceleration on the hull: added mass and Froude-Krylov at the CB, strip
    theory along it."""
    traj, heading_err, pos_err = mujoco_and_reference(remus, 20.0, 0.01, "rk4", water=WAVE)
    assert np.ptp(traj["roll_deg"]) > 0.5  # the wave rolls and sways the hull
    assert heading_err < 0.05, heading_err
    assert pos_err < 0.05, pos_err


@pytest.mark.parametrize(
    ("integrator", "dt", "order"), [("implicitfast", 0.01, 1), ("rk4", 0.02, 4)]
)
def test_halving_the_time_step_shows_the_integrators_order(remus, integrator, dt, order):
    # The stern planes' motion is part of the excitation, and the measured order depends on
    # it: this test keeps the fixed depth/pitch gains it was written with (since issue #15 the
    # default gains are designed per control period; with them RK4 measures 4.63 here).
    fixed = Autopilots(depth_pitch_gains=DepthPitchGains(0.3, 0.02, 2.0, 1.0))
    errors = [
        mujoco_and_reference(remus, 20.0, h, integrator, every=round(0.2 / h), autopilots=fixed)[2]
        for h in (dt, dt / 2)
    ]
    observed = math.log2(errors[0] / errors[1])
    assert abs(observed - order) < 0.6, (errors, observed)

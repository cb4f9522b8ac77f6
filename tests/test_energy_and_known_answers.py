"""Energy, frames and signs: answers known without any simulator."""

import math

import numpy as np
import pytest

from auvsim.physics.currents import CurrentChange, CurrentSpec
from auvsim.sim.simulation import Simulation
from tests.helpers import vehicle_variant


@pytest.fixture(scope="module")
def neutral(tmp_path_factory):
    """REMUS made neutrally buoyant (B = W)."""
    return vehicle_variant(
        tmp_path_factory.mktemp("neutral"), vehicle_changes={"mass": {"buoyancy_N": 30.51 * 9.81}}
    )


def kinetic_energy(vehicle, traj) -> np.ndarray:
    mass, cg, inertia = vehicle.mass_properties()
    s = np.array([[0, -cg[2], cg[1]], [cg[2], 0, -cg[0]], [-cg[1], cg[0], 0]])
    m_rb = np.block([[mass * np.eye(3), -mass * s], [mass * s, inertia - mass * s @ s]])
    total = m_rb + vehicle.coefficients.added_mass_matrix()
    nu = np.column_stack(
        [traj[c] for c in ("u_mps", "v_mps", "w_mps")]
        + [np.radians(traj[c]) for c in ("p_dps", "q_dps", "r_dps")]
    )
    return 0.5 * np.einsum("ki,ij,kj->k", nu, total, nu)


def test_kinetic_energy_never_rises_without_thrust_rudder_or_current(remus):
    """Gravity and buoyancy off (no potential energy to trade), an initial turn and sideslip:
    every water force must take energy out (or, for the Munk/added-mass parts, none)."""
    sim = Simulation(remus)
    sim.model.opt.gravity[:] = 0.0
    sim.layer.buoyancy_n = 0.0
    sim.layer._displaced_mass = 0.0
    d = sim.data

    def kick(sample):
        return 0.0

    # start: reset happens inside run(); give it sideslip and rates through the heading rate
    original_reset = sim.reset

    def reset_with_motion(*args, **kwargs):
        original_reset(*args, **kwargs)
        d.qvel[1] = 0.3  # sway (world y = -east, body port at heading 0)
        d.qvel[3:6] = [0.2, -0.1, 0.4]

    sim.reset = reset_with_motion
    traj = sim.run(30.0, kick, control_period_s=0.01, thrust_n=0.0, depth_m=10.0)
    energy = kinetic_energy(remus, traj)
    assert energy[0] > 30.0 and energy[-1] < 0.5 * energy[0]
    rises = np.diff(energy)
    assert np.max(rises) <= 1e-9 * energy[0], np.max(rises)


def test_neutral_body_at_rest_drifts_with_the_current(neutral):
    """At rest in a current toward 45 deg that ramps up to 0.5 m/s from t = 1 s to 3 s: a
    neutrally buoyant body ends up moving with the water. (During the ramp it swings a little:
    the water pushes at the CB, its inertia sits at the CG below.)"""
    sim = Simulation(neutral, CurrentSpec(0.0, 45.0, changes=(CurrentChange(1.0, 0.5, 45.0),)))
    traj = sim.run(40.0, 0.0, thrust_n=0.0, speed_mps=1e-9)
    steady = traj["t_s"] >= 10.0
    north, east = (traj[c][steady][-1] - traj[c][steady][0] for c in ("x_m", "y_m"))
    assert math.degrees(math.atan2(east, north)) == pytest.approx(45.0, abs=0.01)
    assert math.hypot(east, north) == pytest.approx(0.5 * 30.0, rel=1e-4)
    # the CB still sways (below 1 mm/s) as the lightly damped roll swing dies out
    np.testing.assert_allclose(
        np.hypot(traj["u_rel_mps"], traj["v_rel_mps"])[steady], 0.0, atol=1e-3
    )


def test_positive_yaw_rate_increases_heading(remus):
    sim = Simulation(remus)
    traj = sim.run(3.0, math.radians(-10.0))  # negative rudder: nose to starboard
    r = traj["r_dps"][5:]
    assert np.all(r > 0)
    assert np.all(np.diff(traj["heading_unwrapped_deg"][5:]) > 0)


def test_positive_rudder_turns_the_nose_to_port(remus):
    """Prestero's convention, stated in docs/physics.md: delta_r > 0 gives Y > 0, N < 0."""
    traj = Simulation(remus).run(5.0, math.radians(10.0))
    assert traj["water_Y_N"][3] > 0 and traj["water_N_Nm"][3] < 0
    assert traj["heading_unwrapped_deg"][-1] < -10.0
    assert remus.coefficients.get("Y_uudr") > 0 and remus.coefficients.get("N_uudr") < 0


def test_stern_plane_holds_depth_and_speed_hold_holds_speed(remus):
    traj = Simulation(remus).run(60.0, 0.0, depth_m=15.0)
    assert abs(traj["z_m"][-1] - 15.0) < 0.2
    np.testing.assert_allclose(traj["u_rel_mps"][-100:], 1.5, atol=0.02)

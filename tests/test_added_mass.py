"""Added mass through the mass matrix: a constant body-frame force gives F / (m + A)."""

import mujoco
import numpy as np
import pytest

from auvsim.physics.frames import S3, mujoco_quat_from_euler
from auvsim.sim.simulation import Simulation
from tests.helpers import diagonal_added_mass_only, vehicle_variant

TILT = (0.3, -0.4, 2.0)  # roll, pitch, heading (rad)


@pytest.fixture(scope="module")
def point_vehicle(tmp_path_factory, remus):
    """REMUS with its CG at the CB, near-massless fins, diagonal added mass and no weight or
    buoyancy: then each axis decouples and a = F / (m + A) exactly."""
    return vehicle_variant(
        tmp_path_factory.mktemp("am"),
        vehicle_changes={
            "mass": {"cg_from_cb_m": [0.0, 0.0, 0.0], "buoyancy_N": 0.0},
            "rudder": {"moving_mass_kg": 1e-9},
            "stern_plane": {"moving_mass_kg": 1e-9},
        },
        coefficients=diagonal_added_mass_only(remus),
    )


def body_acceleration(sim: Simulation, wrench_frd: np.ndarray) -> np.ndarray:
    """Body-frame (FRD) acceleration at rest under a body-frame wrench applied at the CB."""
    m, d = sim.model, sim.data
    with sim.layer:
        mujoco.mj_resetData(m, d)
        d.qpos[2] = -10.0
        d.qpos[3:7] = mujoco_quat_from_euler(*TILT)
        mujoco.mj_forward(m, d)  # mj_applyFT needs the position stage (cdof)
        rot = d.xmat[1].reshape(3, 3)
        force_world = rot @ (S3 @ wrench_frd[:3])
        torque_world = rot @ (S3 @ wrench_frd[3:])
        mujoco.mj_applyFT(m, d, force_world, torque_world, d.xpos[1], 1, d.qfrc_applied)
        mujoco.mj_forward(m, d)
        lin = rot.T @ d.qacc[0:3]
        ang = d.qacc[3:6].copy()
    return np.concatenate([S3 @ lin, S3 @ ang])


@pytest.mark.parametrize("axis", range(6))
def test_constant_force_gives_f_over_m_plus_a(point_vehicle, axis):
    sim = Simulation(point_vehicle)
    sim.model.opt.gravity[:] = 0.0
    mass, _, inertia = point_vehicle.mass_properties()
    rigid = [mass, mass, mass, inertia[0, 0], inertia[1, 1], inertia[2, 2]]
    added = np.diag(point_vehicle.coefficients.added_mass_matrix())
    wrench = np.zeros(6)
    wrench[axis] = 7.0
    acc = body_acceleration(sim, wrench)
    expected = np.zeros(6)
    expected[axis] = 7.0 / (rigid[axis] + added[axis])
    assert added[axis] > 0.0
    np.testing.assert_allclose(acc, expected, rtol=1e-9, atol=1e-9 * abs(expected[axis]))


def test_full_coupled_added_mass_matches_fossen_mass_matrix(remus):
    """With REMUS's CG offset and off-diagonal added mass, the acceleration is
    (M_RB + M_A)^-1 tau (Fossen's M_RB about the CB), for every axis at once."""
    sim = Simulation(remus)
    sim.model.opt.gravity[:] = 0.0
    sim.layer.buoyancy_n = 0.0
    mass, cg, inertia = remus.mass_properties()
    s = np.array([[0, -cg[2], cg[1]], [cg[2], 0, -cg[0]], [-cg[1], cg[0], 0]])
    m_rb = np.block([[mass * np.eye(3), -mass * s], [mass * s, inertia - mass * s @ s]])
    total = m_rb + remus.coefficients.added_mass_matrix()
    rng = np.random.default_rng(3)
    for _ in range(3):
        wrench = rng.normal(0.0, 5.0, 6)
        # at rest the water wrench is zero except the (here disabled) restoring terms
        acc = body_acceleration(sim, wrench)
        # the moving fins' own hinge inertia is not carried by the hull: 1e-5 relative
        np.testing.assert_allclose(acc, np.linalg.solve(total, wrench), rtol=2e-4, atol=1e-6)

"""The compiled sample kernel against MuJoCo's own quaternion-to-matrix and numpy algebra."""

import math

import mujoco
import numpy as np
import pytest

from auvsim.physics.frames import euler_from_rotation, ned_rotation_from_mujoco
from auvsim.sim.state_kernel import (
    ATTITUDE,
    FINITE,
    NU,
    NU_R,
    POSITION,
    RATE,
    SPEED,
    STATE_SIZE,
    sample_state,
)

S = np.array([1.0, -1.0, -1.0])


def oracle(qpos, qvel, water, rotation):
    xmat = np.empty(9)
    mujoco.mju_quat2Mat(xmat, qpos[3:7])
    r = ned_rotation_from_mujoco(xmat)
    nu = np.concatenate([r.T @ (qvel[0:3] * S), qvel[3:6] * S])
    nu_r = nu.copy()
    nu_r[0:3] -= r.T @ water
    nu_r[3:6] -= r.T @ rotation
    return qpos[0:3] * S, np.array(euler_from_rotation(r)), nu, nu_r


@pytest.mark.parametrize("seed", range(20))
def test_state_matches_mujoco_and_numpy(seed):
    rng = np.random.default_rng(seed)
    quat = rng.normal(size=4)
    qpos = np.concatenate([rng.normal(size=3) * 50, quat / np.linalg.norm(quat), [0.1, -0.2]])
    qvel = np.concatenate([rng.normal(size=6), [0.3, 0.4]])
    water, rotation = rng.normal(size=3) * 0.5, rng.normal(size=3) * 0.01
    out = np.empty(STATE_SIZE)
    sample_state(qpos, qvel, water, rotation, out)
    position, attitude, nu, nu_r = oracle(qpos, qvel, water, rotation)
    np.testing.assert_allclose(out[POSITION], position, rtol=0, atol=1e-12)
    np.testing.assert_allclose(out[ATTITUDE], attitude, rtol=0, atol=1e-12)
    np.testing.assert_allclose(out[NU], nu, rtol=0, atol=1e-12)
    np.testing.assert_allclose(out[NU_R], nu_r, rtol=0, atol=1e-12)
    assert out[SPEED] == pytest.approx(np.linalg.norm(nu[0:3]), rel=1e-14)
    assert out[RATE] == pytest.approx(np.linalg.norm(nu[3:6]), rel=1e-14)
    assert out[FINITE] == 1.0


@pytest.mark.parametrize("bad", [math.nan, math.inf])
@pytest.mark.parametrize("where", ["qpos", "qvel"])
def test_a_non_finite_entry_anywhere_is_flagged(bad, where):
    qpos = np.array([0, 0, -10, 1, 0, 0, 0, 0, 0], dtype=float)
    qvel = np.zeros(8)
    (qpos if where == "qpos" else qvel)[-1] = bad  # the last entry: a hinge, not the body
    out = np.empty(STATE_SIZE)
    sample_state(qpos, qvel, np.zeros(3), np.zeros(3), out)
    assert out[FINITE] == 0.0


def test_a_recorded_row_holds_the_sample_in_the_columns_units(sailfish):
    """The compiled row writer against the same numbers converted one by one in Python."""
    from auvsim.sim.simulation import Simulation
    from auvsim.sim.trajectory import BASE_COLUMNS

    sim = Simulation(sailfish)
    traj = sim.run(3.0, math.radians(8.0), control_period_s=0.5, thrust_n=20.0)
    s = sim.sample()  # the state after the run: the last recorded row
    row = {name: traj[name][-1] for name in BASE_COLUMNS}
    deg = math.degrees
    expected = {
        "t_s": 3.0, "x_m": s.position_ned_m[0], "y_m": s.position_ned_m[1],
        "z_m": s.position_ned_m[2], "roll_deg": deg(s.roll_rad), "pitch_deg": deg(s.pitch_rad),
        "heading_deg": deg(s.heading_rad) % 360.0, "u_mps": s.nu[0], "v_mps": s.nu[1],
        "w_mps": s.nu[2], "p_dps": deg(s.nu[3]), "q_dps": deg(s.nu[4]), "r_dps": deg(s.nu[5]),
        "u_rel_mps": s.nu_r[0], "v_rel_mps": s.nu_r[1], "w_rel_mps": s.nu_r[2],
        "rudder_deg": deg(s.rudder_rad), "rudder_cmd_deg": 8.0,
        "stern_plane_deg": deg(s.stern_plane_rad), "thrust_N": 20.0,
        "current_speed_mps": 0.0, "current_dir_deg": 0.0,
    }  # fmt: skip
    for name, value in expected.items():
        assert row[name] == pytest.approx(value, rel=1e-12, abs=1e-12), name
    assert np.all(
        np.isfinite([row[f"water_{a}"] for a in ("X_N", "Y_N", "Z_N", "K_Nm", "M_Nm", "N_Nm")])
    )


NO_BOTTOM = np.array([math.inf, 1.0, -1.0, 0.1, -math.inf])  # no bottom, no surface guard


@pytest.mark.parametrize("seed", range(10))
def test_read_sample_returns_the_state_and_flags_what_check_refuses(seed):
    """The floats read_sample returns are the packed state's and qpos' own entries; its health
    flag is numpy's norms against the divergence limits (the numbers check() uses)."""
    from auvsim.sim.state_kernel import MAX_RATE_RAD_S, MAX_SPEED_MPS, read_sample

    rng = np.random.default_rng(seed)
    quat = rng.normal(size=4)
    qpos = np.concatenate([rng.normal(size=3) * 50, quat / np.linalg.norm(quat), [0.1, -0.2]])
    # some draws beyond the speed or rate limit, some within
    qvel = np.concatenate([rng.normal(size=3) * 40, rng.normal(size=3) * 15, [0.3, 0.4]])
    out = np.empty(STATE_SIZE)
    roll, pitch, heading, rudder, stern, healthy = read_sample(
        qpos, qvel, np.zeros(3), np.zeros(3), 7, 8, NO_BOTTOM, out
    )
    assert (roll, pitch, heading) == tuple(out[ATTITUDE])
    assert (rudder, stern) == (qpos[7], qpos[8])
    _, _, nu, _ = oracle(qpos, qvel, np.zeros(3), np.zeros(3))
    speed, rate = np.linalg.norm(nu[0:3]), np.linalg.norm(nu[3:6])
    expected = speed <= MAX_SPEED_MPS and rate <= MAX_RATE_RAD_S
    assert healthy == expected


def test_read_sample_flags_a_non_finite_state():
    from auvsim.sim.state_kernel import read_sample

    qpos = np.array([0, 0, -10, 1, 0, 0, 0, 0, math.nan], dtype=float)
    out = np.empty(STATE_SIZE)
    flags = read_sample(qpos, np.zeros(8), np.zeros(3), np.zeros(3), 7, 8, NO_BOTTOM, out)
    assert flags[5] is False


def test_read_sample_flags_a_hull_at_or_below_the_bottom():
    """qpos z is up, the bottom is NED depth: a level hull of radius 0.2 m with its CB 10 m
    down is healthy above a 10.5 m bottom, not at 10.2 m or above."""
    from auvsim.sim.state_kernel import read_sample

    qpos = np.array([0, 0, -10, 1, 0, 0, 0, 0, 0], dtype=float)
    out = np.empty(STATE_SIZE)
    flags = [read_sample(qpos, np.zeros(8), np.zeros(3), np.zeros(3), 7, 8,
                         np.array([bottom, 1.5, -2.0, 0.2, -math.inf]), out)[5]
             for bottom in (10.5, 10.2, 9.5)]  # fmt: skip
    assert flags == [True, False, False]


def test_read_sample_flags_a_cb_shallower_than_the_surface_guard():
    """The CB 10 m down (qpos z up) is surely healthy for a guard at or above 10 m; for a
    deeper guard the caller's exact surface look is asked for (not healthy here)."""
    from auvsim.sim.state_kernel import read_sample

    qpos = np.array([0, 0, -10, 1, 0, 0, 0, 0, 0], dtype=float)
    out = np.empty(STATE_SIZE)
    flags = [read_sample(qpos, np.zeros(8), np.zeros(3), np.zeros(3), 7, 8,
                         np.array([math.inf, 1.5, -2.0, 0.2, guard]), out)[5]
             for guard in (9.0, 10.0, 10.5)]  # fmt: skip
    assert flags == [True, True, False]


@pytest.mark.parametrize("pitch_deg", [0.0, 5.0, -12.0, 30.0, -75.0, 90.0])
def test_the_lowest_hull_point_is_the_lowest_of_the_cylinders_surface(pitch_deg):
    """Against brute force: 200 x 720 points on the cylinder's ends and side, pitched by a
    rotation matrix (scipy), the deepest one's depth."""
    from scipy.spatial.transform import Rotation

    from auvsim.sim.state_kernel import lowest_hull_depth

    nose, tail, r, cb = 1.655, -1.945, 0.162, 20.0
    x, a = np.meshgrid(np.linspace(tail, nose, 200), np.linspace(0, 2 * np.pi, 720))
    body = np.stack([x.ravel(), r * np.cos(a.ravel()), r * np.sin(a.ravel())], axis=1)  # FRD
    # nose up positive: FRD pitch about y; a body point's NED offset is R(pitch) @ p
    ned = Rotation.from_euler("y", pitch_deg, degrees=True).apply(body)
    brute = cb + ned[:, 2].max()
    got = lowest_hull_depth(cb, math.radians(pitch_deg), nose, tail, r)
    assert got == pytest.approx(brute, abs=1e-4)  # the grid's angular step, 0.5 deg, on r


def test_the_recorded_unwrapped_heading_is_numpys_unwrap(sailfish):
    """Circles with a full rudder: the row kernel's unwrapped heading against numpy.unwrap of
    the wrapped heading column (the same turn, continuous through 0/360)."""
    from auvsim.sim.simulation import Simulation

    sim = Simulation(sailfish)
    traj = sim.run(120.0, math.radians(20.0), control_period_s=0.5, thrust_n=20.0)
    unwrapped = traj["heading_unwrapped_deg"]
    assert abs(unwrapped[-1] - unwrapped[0]) > 720.0  # two turns at least: it did wrap
    expected = np.unwrap(traj["heading_deg"], period=360.0)
    expected += unwrapped[0] - expected[0]  # numpy starts in [0, 360), the record at (-180, 180]
    np.testing.assert_allclose(unwrapped, expected, rtol=0, atol=1e-9)

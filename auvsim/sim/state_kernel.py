"""One control sample's state from MuJoCo's qpos/qvel in one compiled call.

Assembled with numpy, the sample (attitude matrix, Euler angles, body velocities over ground and
through the water, divergence measures) cost about 30 us of small-array calls a sample, a fifth
of a closed-loop run; this kernel does the same arithmetic in about 1 us. The layout of the
packed state (STATE_*) is what Sample's arrays are views of. The record's row (fill_row) and
the speed and depth holds (hold_step) are here too, so that the run loop can do a sample's work
after the rudder source in one compiled call (auvsim.sim.stepping.control_sample).
"""

import math

import numba
import numpy as np

from auvsim.physics.layer_kernel import KERNEL_OPTIONS

# out[0:3] position NED (m); out[3:6] roll, pitch, heading (rad); out[6:12] nu over ground
# (FRD, m/s and rad/s); out[12:18] nu relative to the water; out[18] |v| (m/s); out[19] |omega|
# (rad/s); out[20] 1.0 if every qpos and qvel entry is finite, else 0.0.
STATE_SIZE = 21
POSITION, ATTITUDE, NU, NU_R = slice(0, 3), slice(3, 6), slice(6, 12), slice(12, 18)
SPEED, RATE, FINITE = 18, 19, 20
MAX_SPEED_MPS = 50.0  # beyond this the state is taken as diverged
MAX_RATE_RAD_S = 20.0
# what math.degrees multiplies by (CPython's radToDeg): the same constant, so the same bits
RAD_TO_DEG = 180.0 / math.pi


@numba.njit(**KERNEL_OPTIONS)
def sample_state(
    qpos: np.ndarray,
    qvel: np.ndarray,
    water_ned: np.ndarray,
    water_rotation_ned: np.ndarray,
    out: np.ndarray,
):
    """Fill out (STATE_SIZE) from a free joint first in qpos/qvel (MuJoCo: world NWU, body
    FLU), the water's NED velocity at the vehicle and its rotation rate (half its curl)."""
    w, x, y, z = qpos[3], qpos[4], qpos[5], qpos[6]
    # mju_quat2Mat's products, then the NED/FRD sign flip S R S with S = diag(1, -1, -1)
    q00, q01, q02, q03 = w * w, w * x, w * y, w * z
    q11, q12, q13 = x * x, x * y, x * z
    q22, q23, q33 = y * y, y * z, z * z
    r00 = q00 + q11 - q22 - q33
    r11 = q00 - q11 + q22 - q33
    r22 = q00 - q11 - q22 + q33
    r01 = -2.0 * (q12 - q03)
    r02 = -2.0 * (q13 + q02)
    r10 = -2.0 * (q12 + q03)
    r12 = 2.0 * (q23 - q01)
    r20 = -2.0 * (q13 - q02)
    r21 = 2.0 * (q23 + q01)
    out[0], out[1], out[2] = qpos[0], -qpos[1], -qpos[2]
    out[3] = math.atan2(r21, r22)
    out[4] = -math.asin(max(-1.0, min(1.0, r20)))
    out[5] = math.atan2(r10, r00)
    vn, ve, vd = qvel[0], -qvel[1], -qvel[2]
    # body velocity = R^T v_ned
    out[6] = r00 * vn + r10 * ve + r20 * vd
    out[7] = r01 * vn + r11 * ve + r21 * vd
    out[8] = r02 * vn + r12 * ve + r22 * vd
    out[9], out[10], out[11] = qvel[3], -qvel[4], -qvel[5]
    cn, ce, cd = water_ned[0], water_ned[1], water_ned[2]
    out[12] = out[6] - (r00 * cn + r10 * ce + r20 * cd)
    out[13] = out[7] - (r01 * cn + r11 * ce + r21 * cd)
    out[14] = out[8] - (r02 * cn + r12 * ce + r22 * cd)
    cn, ce, cd = water_rotation_ned[0], water_rotation_ned[1], water_rotation_ned[2]
    out[15] = out[9] - (r00 * cn + r10 * ce + r20 * cd)
    out[16] = out[10] - (r01 * cn + r11 * ce + r21 * cd)
    out[17] = out[11] - (r02 * cn + r12 * ce + r22 * cd)
    out[18] = math.sqrt(out[6] * out[6] + out[7] * out[7] + out[8] * out[8])
    out[19] = math.sqrt(out[9] * out[9] + out[10] * out[10] + out[11] * out[11])
    # a sum is finite exactly when every term is (short of overflow near 1e308)
    total = 0.0
    for v in qpos:
        total += v
    for v in qvel:
        total += v
    out[20] = 1.0 if math.isfinite(total) else 0.0


@numba.njit(**KERNEL_OPTIONS)
def lowest_hull_depth(
    cb_depth_m: float, pitch_rad: float, nose_x_m: float, tail_x_m: float, radius_m: float
) -> float:
    """Depth (m, NED down) of the lowest point of a cylinder of radius_m from nose_x_m to
    tail_x_m (body x about the CB) pitched by pitch_rad (nose up positive; roll does not move
    a body of revolution's envelope): an end's centre lies x sin(pitch) above the CB, its rim
    radius cos(pitch) below that."""
    s, c = math.sin(pitch_rad), math.cos(pitch_rad)
    return cb_depth_m + max(-nose_x_m * s, -tail_x_m * s) + radius_m * abs(c)


@numba.njit(**KERNEL_OPTIONS)
def read_sample(
    qpos: np.ndarray,
    qvel: np.ndarray,
    water_ned: np.ndarray,
    water_rotation_ned: np.ndarray,
    rudder_q: int,
    stern_q: int,
    hull: np.ndarray,
    out: np.ndarray,
) -> tuple[float, float, float, float, float, bool]:
    """sample_state, returning what a Sample holds as floats (roll, pitch, heading, the rudder
    and stern-plane hinge angles at qpos[rudder_q], qpos[stern_q]) and whether the state is
    surely healthy (finite, speed and rate within MAX_*, the hull's lowest point above the
    bottom, the CB at or below the surface guard depth: hull = [bottom depth, nose x, tail x,
    radius, guard depth], as lowest_hull_depth and Simulation's surface stop): one call a
    sample instead of several numpy look-ups. A CB shallower than the guard may have the hull
    out of the water: not healthy here, the caller's Simulation.check makes the exact look."""
    sample_state(qpos, qvel, water_ned, water_rotation_ned, out)
    low = lowest_hull_depth(out[2], out[4], hull[1], hull[2], hull[3])
    healthy = (out[FINITE] == 1.0 and out[SPEED] <= MAX_SPEED_MPS and out[RATE] <= MAX_RATE_RAD_S
               and low < hull[0] and out[2] >= hull[4])  # fmt: skip
    return out[3], out[4], out[5], qpos[rudder_q], qpos[stern_q], healthy


@numba.njit(**KERNEL_OPTIONS)
def fill_row(
    table: np.ndarray,
    k: int,
    t_s: float,
    state: np.ndarray,
    last_unwrapped_deg: float,
    first: bool,
    rudder_rad: float,
    rudder_cmd_rad: float,
    stern_plane_rad: float,
    thrust_n: float,
    current_speed_mps: float,
    current_dir_deg: float,
    wrench: np.ndarray,
):
    """Row k of the trajectory's base columns (auvsim.sim.trajectory.BASE_COLUMNS), in their
    order and units; returns the unwrapped heading (deg): the heading itself at the first
    row, else the last one plus the wrapped change."""
    heading = state[5] * RAD_TO_DEG
    if first:
        unwrapped = heading
    else:
        unwrapped = last_unwrapped_deg + (heading - last_unwrapped_deg + 180.0) % 360.0 - 180.0
    # the columns divide by pi/180, as they always have (math.degrees multiplies by 180/pi:
    # the two differ in the last bit for about one value in nine; the unwrapped heading above
    # is math.degrees', as Recorder computed it in Python)
    rad = math.pi / 180.0
    row = table[k]
    row[0] = t_s
    row[1], row[2], row[3] = state[0], state[1], state[2]
    row[4], row[5] = state[3] / rad, state[4] / rad
    heading_deg = (state[5] / rad) % 360.0
    # a heading a hair below 0 (-1e-16 rad) wraps to 360.0 in floating point: it is 0
    row[6] = 0.0 if heading_deg == 360.0 else heading_deg
    row[7] = unwrapped
    row[8], row[9], row[10] = state[6], state[7], state[8]
    row[11], row[12], row[13] = state[9] / rad, state[10] / rad, state[11] / rad
    row[14], row[15], row[16] = state[12], state[13], state[14]
    row[17] = rudder_rad / rad
    row[18] = rudder_cmd_rad / rad
    row[19] = stern_plane_rad / rad
    row[20] = thrust_n
    row[21] = current_speed_mps
    row[22] = current_dir_deg
    for i in range(6):
        row[23 + i] = wrench[i]
    return unwrapped


# The speed and depth holds' constants (auvsim.sim.simulation.Holds and Autopilots), packed in
# this order for hold_step; HOLD_THRUST is NaN for the speed hold, else the constant thrust (N).
HOLD_SIZE = 14
(HOLD_PERIOD, HOLD_SPEED, HOLD_DEPTH, HOLD_THRUST, HOLD_FF, HOLD_SPEED_KP, HOLD_SPEED_KI,
 HOLD_MAX_PITCH, HOLD_DEPTH_KP, HOLD_DEPTH_KI, HOLD_PITCH_KP, HOLD_PITCH_KD, HOLD_STERN_LIMIT,
 HOLD_MAX_THRUST) = range(HOLD_SIZE)  # fmt: skip


@numba.njit(**KERNEL_OPTIONS)
def py_clip(value: float, low: float, high: float) -> float:
    """Python's min(max(value, low), high), ties and NaN included (max keeps its first argument
    unless the second is greater; min unless the second is smaller), so the bits match the
    Python expression it replaced."""
    if low > value:
        value = low
    if high < value:
        value = high
    return value


@numba.njit(**KERNEL_OPTIONS)
def hold_step(
    p: np.ndarray,
    speed_int: float,
    depth_int: float,
    pitch_given: bool,
    pitch_sp_given: float,
    u_rel: float,
    z: float,
    pitch: float,
    q: float,
) -> tuple[float, float, float, float]:
    """One control sample of the speed and depth holds (constants p, HOLD_*): from the surge
    speed through the water u_rel, the depth z, the pitch and the pitch rate q, returns the
    thrust (N), the stern-plane command (rad) and the two integrators advanced. The speed hold
    is PI plus drag feed-forward, the depth hold PI to a pitch set point (pitch_sp_given
    instead if pitch_given), PD on pitch to the stern planes; both integrate only off their
    limits (no windup). The operations are in the order the Python holds did them."""
    h = p[HOLD_PERIOD]
    if math.isnan(p[HOLD_THRUST]):  # speed hold
        err_u = p[HOLD_SPEED] - u_rel
        thrust = p[HOLD_FF] + p[HOLD_SPEED_KP] * err_u + p[HOLD_SPEED_KI] * speed_int
        if 0.0 < thrust < p[HOLD_MAX_THRUST]:
            speed_int += err_u * h
        thrust = py_clip(thrust, 0.0, p[HOLD_MAX_THRUST])
    else:
        thrust = p[HOLD_THRUST]
    max_pitch = p[HOLD_MAX_PITCH]
    if pitch_given:
        pitch_sp = pitch_sp_given
    else:  # depth hold
        err_z = z - p[HOLD_DEPTH]
        pitch_sp = p[HOLD_DEPTH_KP] * err_z + p[HOLD_DEPTH_KI] * depth_int
        if abs(pitch_sp) < max_pitch:
            depth_int += err_z * h
    pitch_sp = py_clip(pitch_sp, -max_pitch, max_pitch)
    stern_cmd = p[HOLD_PITCH_KP] * (pitch - pitch_sp) + p[HOLD_PITCH_KD] * q
    limit = p[HOLD_STERN_LIMIT]
    return thrust, py_clip(stern_cmd, -limit, limit), speed_int, depth_int

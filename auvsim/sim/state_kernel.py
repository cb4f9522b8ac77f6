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

from auvsim.physics.layer_kernel import KERNEL_OPTIONS, float_array_at
from auvsim.physics.water.field import elevation_at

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
def attitude_matrix(qpos: np.ndarray) -> tuple[float, float, float, float, float, float, float,
                                                float, float]:  # fmt: skip
    """The body-to-NED attitude matrix (FRD body; row-major r00 .. r22) of a free joint first
    in qpos (MuJoCo: world NWU, body FLU): mju_quat2Mat's products, then the NED/FRD sign
    flip S R S with S = diag(1, -1, -1)."""
    w, x, y, z = qpos[3], qpos[4], qpos[5], qpos[6]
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
    return r00, r01, r02, r10, r11, r12, r20, r21, r22


@numba.njit(**KERNEL_OPTIONS)
def pitch_of(r20: float) -> float:
    """The pitch (rad, nose up) of an attitude matrix's r20 (clipped: rounding may put it a
    hair past 1)."""
    return -math.asin(max(-1.0, min(1.0, r20)))


@numba.njit(**KERNEL_OPTIONS)
def heading_of(r00: float, r10: float) -> float:
    """The heading (rad, clockwise from north) of an attitude matrix's r00 and r10."""
    return math.atan2(r10, r00)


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
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = attitude_matrix(qpos)
    out[0], out[1], out[2] = qpos[0], -qpos[1], -qpos[2]
    out[3] = math.atan2(r21, r22)
    out[4] = pitch_of(r20)
    out[5] = heading_of(r00, r10)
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
def highest_above_surface(x: np.ndarray, radius: float, north: float, east: float, depth: float,
                          pitch: float, heading: float, t: float, wave_k: np.ndarray,
                          omega: np.ndarray, phase: np.ndarray,
                          amplitude: np.ndarray) -> tuple[float, float, float]:  # fmt: skip
    """Simulation.above_surface's (height m, body x m, elevation m) for the top line's
    points at body x of a CB at (north, east, depth) NED: compiled, since a sea's surface
    stop looks at every physics step near the surface (waves: field.elevation_at's arrays,
    empty in still water)."""
    sp, cp = math.sin(pitch), math.cos(pitch)
    ch, sh = math.cos(heading), math.sin(heading)
    best, best_x, best_eta = -math.inf, 0.0, 0.0
    for xi in x:
        along = xi * cp - radius * sp * math.copysign(1.0, cp)
        eta = elevation_at(wave_k, omega, phase, amplitude, north + along * ch,
                           east + along * sh, t)  # fmt: skip
        height = xi * sp + radius * abs(cp) - depth - eta  # above the surface (m, up)
        if height > best:
            best, best_x, best_eta = height, xi, eta
    return best, best_x, best_eta


# The stops' table (`stop_table`, one a Simulation): first read_sample's hull (the bottom's
# depth, nose x, tail x, radius, the surface guard depth), then the depth from which the
# bottom needs a look (the bottom less the hull's reach), the waves' amplitudes summed (the
# lowest trough), the coarse points' bound, mjData.time's byte offset and the numbers of
# coarse points, fine points and wave components; then the coarse and the fine points' body
# x and the waves' arrays (field.elevation_at's: the wavenumbers' north row, their east row,
# w, eps, a).
(STOP_BOTTOM, STOP_NOSE, STOP_TAIL, STOP_RADIUS, STOP_GUARD, STOP_BOTTOM_GUARD,
 STOP_TROUGH, STOP_COARSE_BOUND, STOP_TIME_OFFSET, STOP_NCOARSE, STOP_NFINE,
 STOP_NWAVES) = range(12)  # fmt: skip
STOP_HEAD = 12
# the pre-looks' margin (m): their bounds are exact, their arithmetic rounds differently
# from the looks' (sums in another order), so they pass on what lies within a nanometre
STOP_MARGIN_M = 1e-9


def stop_table(hull: np.ndarray, reach_m: float, trough_m: float, coarse_bound_m: float,
               time_offset: int, coarse: np.ndarray, fine: np.ndarray,
               wave_arrays: tuple[np.ndarray, ...]) -> np.ndarray:  # fmt: skip
    """The stops' table (STOP_*) of a hull (read_sample's 5 floats), its reach about the CB
    and the surface look's points and waves (Simulation._surface_plan)."""
    wave_k, omega, phase, amplitude = wave_arrays
    head = np.array([*hull, hull[STOP_BOTTOM] - reach_m - STOP_MARGIN_M,
                     trough_m + STOP_MARGIN_M, coarse_bound_m, time_offset, len(coarse),
                     len(fine), len(amplitude)], dtype=float)  # fmt: skip
    return np.concatenate([head, coarse, fine, wave_k[0], wave_k[1], omega, phase, amplitude])


@numba.njit(**KERNEL_OPTIONS)
def hull_stopped(qpos: np.ndarray, data: int, stops: np.ndarray) -> bool:
    """Whether the hull of a free joint first in qpos, of the MjData at address `data`, has
    reached the bottom or left the water now (stops: the stops' table, STOP_*): the looks
    Simulation.check makes, on the same numbers (read_sample's pitch, heading and position,
    mjData.time), so they find what check finds. Called where the CB's depth alone cannot
    rule both out (above STOP_GUARD or below STOP_BOTTOM_GUARD); a cheap bound, the pitched
    top line's highest point against the lowest trough, skips the surface look where the CB
    is within the guard depth but the hull is not near the waves (the lake seas' at 3 m)."""
    r00, _, _, r10, _, _, r20, _, _ = attitude_matrix(qpos)
    pitch = pitch_of(r20)
    depth = -qpos[2]
    nose, tail, radius = stops[STOP_NOSE], stops[STOP_TAIL], stops[STOP_RADIUS]
    if lowest_hull_depth(depth, pitch, nose, tail, radius) >= stops[STOP_BOTTOM]:
        return True
    if depth >= stops[STOP_GUARD]:
        return False
    sp = math.sin(pitch)
    top = max(nose * sp, tail * sp) + radius * abs(math.cos(pitch)) - depth  # above z = 0
    if top + stops[STOP_TROUGH] < 0.0:
        return False
    nc, nf, n = int(stops[STOP_NCOARSE]), int(stops[STOP_NFINE]), int(stops[STOP_NWAVES])
    coarse = stops[STOP_HEAD:STOP_HEAD + nc]
    fine = stops[STOP_HEAD + nc:STOP_HEAD + nc + nf]
    w = STOP_HEAD + nc + nf
    wave_k = stops[w:w + 2 * n].reshape((2, n))
    omega, phase = stops[w + 2 * n:w + 3 * n], stops[w + 3 * n:w + 4 * n]
    amplitude = stops[w + 4 * n:w + 5 * n]
    t = float_array_at(data + int(stops[STOP_TIME_OFFSET]))[0]
    heading = heading_of(r00, r10)
    # Simulation._surface_reached's two looks, in its order
    north, east = qpos[0], -qpos[1]
    if highest_above_surface(coarse, radius, north, east, depth, pitch, heading, t, wave_k,
                             omega, phase, amplitude)[0] + stops[STOP_COARSE_BOUND] <= 0.0:
        return False
    return highest_above_surface(fine, radius, north, east, depth, pitch, heading, t, wave_k,
                                 omega, phase, amplitude)[0] > 0.0  # fmt: skip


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

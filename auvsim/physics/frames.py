"""The one place that knows how MuJoCo's frames map to the marine ones.

MuJoCo world = North-West-Up, MuJoCo body = Forward-Left-Up. The marine frames are
earth NED (x north, y east, z down) and body FRD (x forward, y starboard, z down), so in
both cases marine = S @ mujoco with S = diag(1, -1, -1). Heading psi is clockwise from
north; a positive FRD yaw rate r increases psi.
"""

import math

import mujoco
import numpy as np

S3 = np.diag([1.0, -1.0, -1.0])
S6 = np.diag([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])
_S3_OUTER = np.outer(np.diag(S3), np.diag(S3))  # (S R S)_ij = s_i s_j R_ij


def wrap_pi(angle_rad: float) -> float:
    """Wrap an angle to (-pi, pi]."""
    a = math.fmod(angle_rad + math.pi, 2.0 * math.pi)
    if a <= 0.0:
        a += 2.0 * math.pi
    return a - math.pi


def ned_rotation_from_mujoco(xmat: np.ndarray) -> np.ndarray:
    """Body(FRD)-to-earth(NED) rotation from MuJoCo's body(FLU)-to-world(NWU) matrix."""
    return np.asarray(xmat, dtype=float).reshape(3, 3) * _S3_OUTER  # = S3 @ R @ S3


def euler_from_rotation(r_ned: np.ndarray) -> tuple[float, float, float]:
    """Roll, pitch, heading (rad, ZYX convention) of a body(FRD)-to-NED rotation matrix."""
    roll = math.atan2(r_ned[2, 1], r_ned[2, 2])
    pitch = -math.asin(max(-1.0, min(1.0, r_ned[2, 0])))
    heading = math.atan2(r_ned[1, 0], r_ned[0, 0])
    return roll, pitch, heading


def rotation_from_euler(roll: float, pitch: float, heading: float) -> np.ndarray:
    """Body(FRD)-to-NED rotation for ZYX Euler angles (rad)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(heading), math.sin(heading)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def mujoco_quat_from_euler(roll: float, pitch: float, heading: float) -> np.ndarray:
    """MuJoCo free-joint quaternion (w, x, y, z) for a marine attitude."""
    r_mj = S3 @ rotation_from_euler(roll, pitch, heading) @ S3
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, r_mj.reshape(-1))
    return quat

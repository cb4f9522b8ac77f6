"""3-D line-of-sight guidance: straight legs between waypoints with depth, giving the desired
heading (to the heading controller) and the desired pitch (to the pitch loop of the depth and
pitch autopilot, in place of its depth loop). docs/missions.md states the laws and sources.

Fossen (2021), Handbook of Marine Craft Hydrodynamics and Motion Control, 2nd ed., ch. 12:
each leg from p_k to p_k+1 has an azimuth pi_h = atan2(east, north) and an elevation
pi_v = -atan2(down, horizontal length) (positive climbing, like the pitch angle). The
position's offset from p_k, rotated into the leg's path-tangential frame,

    [x_e, y_e, z_e] = R_y(pi_v)^T R_z(pi_h)^T (p - p_k),

gives the along-track distance x_e, the cross-track error y_e (horizontal, positive to
starboard of the leg) and the vertical-track error z_e (positive below the leg). With a
horizontal lookahead Delta_h and a vertical one Delta_v,

    psi_d   = pi_h - atan((y_e + sigma_h y_i) / Delta_h)
    theta_d = pi_v + atan((z_e + sigma_v z_i) / Delta_v)

where y_i and z_i are integral LOS states (Borhaug, Pavlov and Pettersen 2008; Fossen 2021,
ch. 12, ILOS), dy_i/dt = Delta_h y_e / (Delta_h^2 + (y_e + sigma_h y_i)^2) and likewise z_i:
they carry the crab angle a cross current needs and the angle of attack (or vertical current)
that makes the pitch differ from the flight-path angle, which plain LOS (sigma = 0) can only
make out of a steady error. y_i restarts at zero on each leg, as in 2-D (the crab angle
depends on the leg's direction against the current); z_i carries on to a leg of the same glide
angle (to SAME_GLIDE_DEG) and restarts at zero otherwise: the angle of attack depends on the
speed and the glide angle, not on the direction, so on the 36 legs of a helix it is the same
(a restart every leg would never let it settle), while carried from a dive into a level leg
it makes an overshoot. theta_d is
limited to the autopilot's pitch range, and z_i is not integrated while it is at a limit
(conditional integration, as the depth hold does): a dive the vehicle cannot make must not wind
the integral up.
"""

import math

import numpy as np

from auvsim.errors import InputError
from auvsim.experiments.guidance import active_leg, integral_los_step
from auvsim.physics.frames import wrap_pi
from auvsim.sim.simulation import MAX_DEPTH_M, MIN_DEPTH_M, Autopilots

# The steepest leg: the depth hold's pitch limit is 20 deg (Autopilots.max_pitch_rad), and the
# pitch must also cover the angle of attack and the LOS correction on top of the glide angle.
MAX_GLIDE_DEG = 15.0
# Legs whose glide angles differ by less than this count as one glide for the vertical
# integral (waypoints written to the millimetre differ in the fourth decimal of a degree).
SAME_GLIDE_DEG = 0.5
SAME_GLIDE_RAD = math.radians(SAME_GLIDE_DEG)


def leg_angles(waypoints_ned_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Azimuth pi_h and elevation pi_v (rad, positive climbing) of each leg."""
    d = np.diff(waypoints_ned_m, axis=0)
    return np.arctan2(d[:, 1], d[:, 0]), -np.arctan2(d[:, 2], np.hypot(d[:, 0], d[:, 1]))


def check_waypoints_ned(waypoints_ned_m: object, name: str = "waypoints_ned_m") -> np.ndarray:
    """At least two (north_m, east_m, depth_m) rows, depths within the simulated range,
    consecutive ones apart horizontally, no leg steeper than MAX_GLIDE_DEG."""
    w = np.asarray(waypoints_ned_m, dtype=float)
    if w.ndim != 2 or w.shape[1] != 3 or len(w) < 2 or not np.all(np.isfinite(w)):
        raise InputError(f"{name} must be at least two finite (north_m, east_m, depth_m) rows")
    outside = np.nonzero((w[:, 2] < MIN_DEPTH_M) | (w[:, 2] > MAX_DEPTH_M))[0]
    if len(outside):
        i = int(outside[0])
        raise InputError(
            f"{name}[{i}].depth_m must be in [{MIN_DEPTH_M:g}, {MAX_DEPTH_M:g}] m, got {w[i, 2]:g}"
        )
    horizontal = np.hypot(*np.diff(w[:, :2], axis=0).T)
    flat = np.nonzero(horizontal == 0)[0]
    if len(flat):
        raise InputError(
            f"{name}[{int(flat[0])}] and [{int(flat[0]) + 1}] must differ horizontally: a "
            "torpedo-shaped vehicle cannot climb or dive on the spot"
        )
    glide = np.degrees(np.abs(leg_angles(w)[1]))
    steep = np.nonzero(glide > MAX_GLIDE_DEG)[0]
    if len(steep):
        i = int(steep[0])
        raise InputError(
            f"{name}: the leg from [{i}] to [{i + 1}] climbs or dives at {glide[i]:.3g} deg; at "
            f"most {MAX_GLIDE_DEG:g} deg (the pitch limit is 20 deg)"
        )
    return w


class LineOfSight3D:
    """Fossen's 3-D LOS (module docstring), integral with sigma_h, sigma_v > 0. The leg
    switches, as in 2-D, when the along-track distance on the leg's horizontal projection
    passes its end minus acceptance_m. `update` is called once a control sample (the heading
    and the pitch source both ask; the second call of a sample returns the first's answer)."""

    def __init__(
        self,
        waypoints_ned_m: np.ndarray,
        lookahead_m: float,
        vertical_lookahead_m: float,
        acceptance_m: float,
        integral_gain_mps: float = 0.0,
        vertical_integral_gain_mps: float = 0.0,
        max_pitch_rad: float = Autopilots.max_pitch_rad,
    ):
        self.waypoints = check_waypoints_ned(waypoints_ned_m, "guidance waypoints")
        for name, value in (
            ("lookahead_m", lookahead_m),
            ("vertical_lookahead_m", vertical_lookahead_m),
            ("max_pitch_rad", max_pitch_rad),
        ):
            if not value > 0:
                raise InputError(f"guidance {name} must be > 0, got {value}")
        for name, value in (
            ("acceptance_m", acceptance_m),
            ("integral_gain_mps", integral_gain_mps),
            ("vertical_integral_gain_mps", vertical_integral_gain_mps),
        ):
            if not value >= 0:
                raise InputError(f"guidance {name} must be >= 0, got {value}")
        self.lookahead_m, self.vertical_lookahead_m = lookahead_m, vertical_lookahead_m
        self.acceptance_m = acceptance_m
        self.integral_gain_mps = integral_gain_mps
        self.vertical_integral_gain_mps = vertical_integral_gain_mps
        self.max_pitch_rad = max_pitch_rad
        self.azimuth_rad, self.elevation_rad = leg_angles(self.waypoints)
        self.reset()

    def reset(self) -> None:
        self.leg = 0
        self.cross_track_m = 0.0  # y_e
        self.vertical_track_m = 0.0  # z_e
        self.integral_s = 0.0  # y_i
        self.vertical_integral_s = 0.0  # z_i
        self.heading_rad = 0.0
        self.pitch_rad = 0.0
        self._last_time_s: float | None = None

    def update(
        self, north_m: float, east_m: float, down_m: float, time_s: float
    ) -> tuple[float, float]:
        """Desired heading and pitch (rad) at this position."""
        if time_s == self._last_time_s:
            return self.heading_rad, self.pitch_rad
        leg = self.leg
        self.leg = active_leg(self.waypoints, leg, north_m, east_m, self.acceptance_m)
        if self.leg != leg:
            self.integral_s = 0.0
            turn = abs(self.elevation_rad[self.leg] - self.elevation_rad[leg])
            if turn > SAME_GLIDE_RAD:
                self.vertical_integral_s = 0.0
        pi_h, pi_v = float(self.azimuth_rad[self.leg]), float(self.elevation_rad[self.leg])
        p = self.waypoints[self.leg]
        dn, de, dd = north_m - p[0], east_m - p[1], down_m - p[2]
        ch, sh, cv, sv = math.cos(pi_h), math.sin(pi_h), math.cos(pi_v), math.sin(pi_v)
        along = ch * dn + sh * de  # R_z(pi_h)^T, then R_y(pi_v)^T below
        y_e = -sh * dn + ch * de
        z_e = sv * along + cv * dd
        self.cross_track_m, self.vertical_track_m = y_e, z_e
        dh, dv = self.lookahead_m, self.vertical_lookahead_m
        sigma_h, sigma_v = self.integral_gain_mps, self.vertical_integral_gain_mps
        if self._last_time_s is not None:
            dt = time_s - self._last_time_s
            if sigma_h > 0.0:
                self.integral_s = integral_los_step(y_e, self.integral_s, dh, sigma_h, dt)
            if sigma_v > 0.0 and abs(self.pitch_rad) < self.max_pitch_rad:
                self.vertical_integral_s = integral_los_step(
                    z_e, self.vertical_integral_s, dv, sigma_v, dt
                )
        self._last_time_s = time_s
        self.heading_rad = wrap_pi(pi_h + math.atan2(-(y_e + sigma_h * self.integral_s), dh))
        pitch = pi_v + math.atan2(z_e + sigma_v * self.vertical_integral_s, dv)
        self.pitch_rad = min(max(pitch, -self.max_pitch_rad), self.max_pitch_rad)
        return self.heading_rad, self.pitch_rad

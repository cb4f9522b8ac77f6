"""The geoms of a video that change every frame: the growing end of each trail, the desired
heading, the top view's vehicle markers and the current arrow."""

import math

import mujoco
import numpy as np

from auvsim.physics.frames import S3
from auvsim.video.colors import lighter, with_alpha
from auvsim.video.job import RenderJob
from auvsim.video.overlay import Connector
from auvsim.video.trails import Trails
from auvsim.video.views import View

CURRENT_RGBA = (0.75, 0.92, 1.0, 0.8)
MAX_PER_VEHICLE = 3  # trail end, desired heading, marker; plus one current arrow in all


def frame_geoms(
    job: RenderJob, view: View, trails: Trails, k: int, line_px: float
) -> list[Connector]:
    """The geoms of frame k (at most MAX_PER_VEHICLE per vehicle plus one)."""
    t = job.times_s[k]
    geoms = []
    up = np.array([0.0, 0.0, view.lift_m])
    for track, points, times in zip(job.tracks, trails.points_nwu, trails.times_s, strict=True):
        here = track.position_ned_m[k] @ S3
        last = max(int(np.searchsorted(times, t, side="right")) - 1, 0)
        geoms.append(Connector(mujoco.mjtGeom.mjGEOM_LINE, points[last], here,
                               np.array(with_alpha(track.rgba, 0.9)), line_px))  # fmt: skip
        if track.desired_heading_rad is not None and np.isfinite(track.desired_heading_rad[k]):
            ahead = _horizontal(track.desired_heading_rad[k], view.desired_m)
            geoms.append(Connector(mujoco.mjtGeom.mjGEOM_LINE, here, here + ahead,
                                   np.array(lighter(track.rgba, 0.5)), line_px))  # fmt: skip
        if view.marker_m > 0:
            half = _horizontal(track.euler_rad[k, 2], view.marker_m / 2)
            above = here + up
            geoms.append(Connector(mujoco.mjtGeom.mjGEOM_ARROW, above - half, above + half,
                                   np.array(track.rgba), 0.3 * view.marker_m))  # fmt: skip
    if job.current_ne_mps is not None:
        vc = job.current_ne_mps[k]
        if np.hypot(*vc) > 0.005:
            center = np.mean([tr.position_ned_m[k] for tr in job.tracks], axis=0)
            if view.current_ne_m is not None:
                center[:2] = view.current_ne_m
            anchor = center @ S3 + up
            # The length shows the direction only; the text gives the speed.
            half = _horizontal(math.atan2(vc[1], vc[0]), view.arrow_m / 2)
            geoms.append(Connector(mujoco.mjtGeom.mjGEOM_ARROW, anchor - half, anchor + half,
                                   np.array(CURRENT_RGBA), 0.04 * view.arrow_m))  # fmt: skip
    return geoms


def _horizontal(heading_rad: float, length_m: float) -> np.ndarray:
    """A horizontal vector (MuJoCo world) of this length pointing along a heading."""
    return S3 @ (length_m * math.cos(heading_rad), length_m * math.sin(heading_rad), 0.0)

"""The cameras of a video at every frame (chase, top and mission), and the seabed they look at.

A View holds the free camera per frame and what is sized with it: fog, clipping, how closely
trails are simplified, the lengths of the overlay's lines and arrows, and in the top view the
scale of the image.
"""

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from auvsim.physics.frames import S3
from auvsim.video.job import RenderJob
from auvsim.video.scene import FOVY_DEG, SEABED_BELOW_M, Fog, Seabed

CHASE_DISTANCE_LENGTHS = 2.4  # camera to vehicle centre, in vehicle lengths
CHASE_ELEVATION_DEG = -14.0  # looking down a little
CHASE_SMOOTHING_S = 1.0  # time constant of the camera following the heading (sim seconds)
TOP_MARGIN = 1.15  # the top view frames the whole path with this much room
TOP_MIN_SIZE_M = 12.0
# The mission camera: fixed, from the south-west and above (MuJoCo's azimuth is counter-
# clockwise from north, so -45 deg looks north-east), far enough back that the sphere round
# every track and the desired path fits the narrower field of view with this margin.
MISSION_AZIMUTH_DEG = -45.0
MISSION_ELEVATION_DEG = -30.0
MISSION_MARGIN = 1.1
# MuJoCo draws the skybox at about 0.7 of the far plane from the camera and hides whatever lies
# beyond it (measured: a seabed straight below disappears once it is farther than 0.70 zfar;
# tests/test_render.py). Nothing beyond the fog's end shows anyway, so the far plane is set at
# twice that: a fixed margin (100 m beyond the top camera's height) hid the seabed of any view
# from higher than about 220 m, a track of some 130 m and more.
FAR_PLANE_PER_FOG_END = 2.0


@dataclass(frozen=True)
class View:
    """The camera at each frame and what goes with it: fog, clipping and overlay sizes."""

    lookat_nwu: np.ndarray  # (n, 3)
    distance_m: np.ndarray  # (n,)
    azimuth_deg: np.ndarray  # (n,)
    elevation_deg: float
    fog: Fog
    zfar_m: float
    tolerance_m: float  # how far a simplified trail may leave the recorded one
    desired_m: float  # length of the desired-heading lines
    arrow_m: float  # length of the current arrow
    marker_m: float  # length of the arrow marking each vehicle; 0: none
    current_ne_m: tuple[float, float] | None  # where the current arrow is; None: above the group
    lift_m: float  # how far above the vehicles the current arrow or the markers are
    note: str
    # Metres per pixel at the vehicles' mean depth; None where no single scale holds (chase).
    metres_per_px: float | None

    def apply(self, camera: mujoco.MjvCamera, k: int) -> None:
        camera.lookat[:] = self.lookat_nwu[k]
        camera.distance = self.distance_m[k]
        camera.azimuth = self.azimuth_deg[k]
        camera.elevation = self.elevation_deg


def view_for(job: RenderJob, text_top: float, bar_bottom: float) -> View:
    """The job's camera. text_top and bar_bottom are the fractions of the image height that the
    text box (at the top) and the scale bar (at the bottom of the top view) cover."""
    if job.camera == "top":
        return _top_view(job, text_top, bar_bottom)
    return _mission_view(job) if job.camera == "mission" else _chase_view(job)


def _chase_view(job: RenderJob) -> View:
    """Behind and above the group of vehicles, turning with their mean heading, smoothly."""
    positions = np.stack([t.position_ned_m for t in job.tracks])  # (vehicles, n, 3)
    headings = np.stack([t.euler_rad[:, 2] for t in job.tracks])
    center = positions.mean(axis=0)
    spread = np.max(np.linalg.norm((positions - center)[..., :2], axis=2), axis=0)
    mean_heading = np.unwrap(np.arctan2(np.sin(headings).mean(0), np.cos(headings).mean(0)))
    alpha = 1.0 - math.exp(-(job.speed / job.fps) / CHASE_SMOOTHING_S)
    heading = _smooth(mean_heading, alpha)
    length = job.vehicle_length_m
    # Farther back as the group spreads out, so that all of it stays in view.
    distance = _smooth(CHASE_DISTANCE_LENGTHS * length + 1.6 * spread, alpha)
    far = float(distance.max())
    return View(
        lookat_nwu=center @ S3, distance_m=distance,
        # MuJoCo's free camera looks along its azimuth, counter-clockwise from north about
        # up; a heading is clockwise from north.
        azimuth_deg=-np.degrees(heading), elevation_deg=CHASE_ELEVATION_DEG,
        fog=Fog(float(distance.min()), far + 27.0),
        zfar_m=FAR_PLANE_PER_FOG_END * (far + 27.0), tolerance_m=0.02,
        desired_m=3.0 * length, arrow_m=0.6 * length, marker_m=0.0, current_ne_m=None,
        lift_m=0.45 * length, note="", metres_per_px=None,
    )  # fmt: skip


def _top_view(job: RenderJob, text_top: float, bar_bottom: float) -> View:
    """Straight down from a fixed height, north up and east right, framing every path between
    the text box and the scale bar."""
    points = np.vstack(
        [t.sample_ned_m[:, :2] for t in job.tracks]
        + ([job.desired_path_ne_m] if job.desired_path_ne_m is not None else [])
    )
    low, high = points.min(axis=0), points.max(axis=0)
    center = (low + high) / 2
    size = np.maximum((high - low) * TOP_MARGIN, TOP_MIN_SIZE_M)  # north, east
    half_fov = math.tan(math.radians(FOVY_DEG) / 2)
    mean_depth = float(np.mean([t.sample_ned_m[:, 2].mean() for t in job.tracks]))
    aspect = job.width / job.height
    free = 1.0 - text_top - bar_bottom  # the fraction of the height left for the paths
    height = max(size[0] / free / 2 / half_fov, size[1] / 2 / (half_fov * aspect))
    seen = 2 * height * half_fov * np.array([1.0, aspect])  # north and east extent in view
    # The camera shifted north so that the paths are centred between text box and scale bar.
    eye = (center[0] + (text_top - bar_bottom) * seen[0] / 2, center[1])
    # The current arrow in the corner farthest from every path: lower left, lower right or
    # upper right below the note.
    low_n, top_n = eye[0] - (0.4 - bar_bottom) * seen[0], eye[0] + (0.4 - text_top) * seen[0]
    corners = [(low_n, eye[1] - 0.4 * seen[1]), (low_n, eye[1] + 0.4 * seen[1]),
               (top_n, eye[1] + 0.4 * seen[1])]  # fmt: skip
    corner = max(corners, key=lambda c: np.min(np.linalg.norm(points - c, axis=1)))
    n = len(job.times_s)
    return View(
        lookat_nwu=np.tile(S3 @ (*eye, mean_depth), (n, 1)),
        distance_m=np.full(n, height),
        # Looking straight down with azimuth 0, the image's up is north and its right east.
        azimuth_deg=np.zeros(n), elevation_deg=-90.0,
        fog=Fog(height, height + 20.0), zfar_m=FAR_PLANE_PER_FOG_END * (height + 20.0),
        tolerance_m=seen[0] / 2000, desired_m=seen[0] / 8, arrow_m=seen[0] / 6,
        # From high above the hull is tiny: an arrow marks each vehicle.
        marker_m=seen[0] / 14, current_ne_m=corner,
        lift_m=0.3, note="N ↑",
        # The look-at point is at the mean depth, `height` below the camera.
        metres_per_px=float(seen[0] / job.height),
    )  # fmt: skip


def _mission_view(job: RenderJob) -> View:
    """Oblique and fixed, framing every track and the desired path (at its depths, if 3-D)
    whole: the view that shows the depth changes of a mission, a survey's lines and the
    turns of a helix."""
    points = [t.sample_ned_m for t in job.tracks]
    if job.desired_path_ne_m is not None:
        depth = job.desired_depth_m
        if depth is None:
            depth = np.full(len(job.desired_path_ne_m), points[0][0, 2])
        points.append(np.column_stack([job.desired_path_ne_m, depth]))
    every = np.vstack(points)
    low, high = every.min(axis=0), every.max(axis=0)
    radius = max(float(np.linalg.norm(high - low)) / 2, TOP_MIN_SIZE_M / 2)
    half_fov = math.radians(FOVY_DEG) / 2
    aspect = job.width / job.height
    if aspect < 1.0:  # a portrait image: the horizontal field of view is the narrower
        half_fov = math.atan(math.tan(half_fov) * aspect)
    distance = MISSION_MARGIN * radius / math.sin(half_fov)
    n = len(job.times_s)
    return View(
        lookat_nwu=np.tile(S3 @ ((low + high) / 2), (n, 1)), distance_m=np.full(n, distance),
        azimuth_deg=np.full(n, MISSION_AZIMUTH_DEG), elevation_deg=MISSION_ELEVATION_DEG,
        # clear to the middle of the scene, half faded at its far side
        fog=Fog(distance, distance + 2 * radius + 30.0),
        zfar_m=FAR_PLANE_PER_FOG_END * (distance + 2 * radius + 30.0),
        tolerance_m=radius / 1000, desired_m=radius / 4, arrow_m=radius / 4,
        # far away the hull is small: an arrow marks each vehicle
        marker_m=radius / 7, current_ne_m=None, lift_m=0.3, note="",
        metres_per_px=None,
    )  # fmt: skip


def _smooth(x: np.ndarray, alpha: float) -> np.ndarray:
    """First-order low-pass filter over frames, starting at the first value."""
    y = np.empty_like(x)
    y[0] = x[0]
    for k in range(1, len(x)):
        y[k] = y[k - 1] + alpha * (x[k] - y[k - 1])
    return y


def seabed_for(job: RenderJob) -> Seabed:
    """A seabed SEABED_BELOW_M below the deepest point, reaching 200 m beyond every path."""
    points = np.vstack([t.sample_ned_m for t in job.tracks])
    low, high = points.min(axis=0), points.max(axis=0)
    center = (low[:2] + high[:2]) / 2
    # Far enough beyond the path that its edge is lost in the fog or outside the top view.
    half = float(np.max(high[:2] - low[:2])) + 200.0
    return Seabed((float(center[0]), float(center[1])), float(high[2]) + SEABED_BELOW_M, half)

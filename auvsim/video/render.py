"""Off-screen MP4 videos of recorded trajectories (GitHub issue 6).

A video replays a record: at each video frame the state of the scene is SET from the
trajectory columns (position, attitude, rudder and stern-plane angles), interpolated to the
frame's time; nothing is simulated again. Several records of one scenario (one per
controller) share one scene in `render_comparison_video`. The scene is auvsim.video.scene, the
drawing on top of it auvsim.video.overlay, the GL backend and its fallback
auvsim.video.backend; docs/rendering.md describes the result.
"""

import argparse
import json
import math
import os
import sys
import tempfile
import time
import zipfile
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from tqdm import tqdm

from auvsim.errors import AuvsimError, InputError, require_range
from auvsim.outputs import publish
from auvsim.physics.frames import S3
from auvsim.sim.trajectory import Trajectory, load_npz
from auvsim.vehicles.vehicle import DEFAULT_VEHICLE, HULL_BODY, Vehicle, load_vehicle
from auvsim.video.backend import GLUnavailable, run_with_fallback
from auvsim.video.overlay import Connector, GeomLayer, Segments, TextOverlay
from auvsim.video.scene import FOVY_DEG, SEABED_BELOW_M, Fog, Scene, Seabed

CAMERAS = ("chase", "top")
REQUIRED_COLUMNS = (
    "t_s", "x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "heading_deg",
    "rudder_deg", "stern_plane_deg",
)  # fmt: skip
RGBA = tuple[float, float, float, float]
CONTROLLER_COLORS: dict[str, RGBA] = {
    "pid": (0.15, 0.45, 1.0, 1.0),  # blue
    "mfac": (0.95, 0.2, 0.15, 1.0),  # red
    "adrc-mfac": (0.2, 0.85, 0.3, 1.0),  # green
    "fuzzy-adrc-mfac": (1.0, 0.45, 0.8, 1.0),  # pink
}
# Further runs whose names have no colour of their own, in this order.
SPARE_COLORS: tuple[RGBA, ...] = (
    (1.0, 0.6, 0.1, 1.0), (0.2, 0.9, 0.95, 1.0), (0.65, 0.4, 1.0, 1.0), (0.92, 0.92, 0.92, 1.0),
)  # fmt: skip
MAX_SIZE_PX = 4096
MAX_FRAMES = 1_000_000  # 9 hours at 30 fps

CHASE_DISTANCE_LENGTHS = 2.4  # camera to vehicle centre, in vehicle lengths
CHASE_ELEVATION_DEG = -14.0  # looking down a little
CHASE_SMOOTHING_S = 1.0  # time constant of the camera following the heading (sim seconds)
TOP_MARGIN = 1.15  # the top view frames the whole path with this much room
TOP_MIN_SIZE_M = 12.0


@dataclass(frozen=True)
class Track:
    """One vehicle's record: its samples, and its state at each video frame."""

    label: str
    rgba: RGBA
    sample_t_s: np.ndarray  # (m,) the record's own times
    sample_ned_m: np.ndarray  # (m, 3) positions at those times (for the trail)
    position_ned_m: np.ndarray  # (n, 3) at the frame times
    euler_rad: np.ndarray  # (n, 3) roll, pitch, heading (unwrapped)
    rudder_rad: np.ndarray  # (n,)
    stern_plane_rad: np.ndarray  # (n,)
    desired_heading_rad: np.ndarray | None  # (n,), NaN where the record has none


@dataclass(frozen=True)
class RenderJob:
    """Everything a video needs, checked: the tracks sampled at the frame times and options."""

    mjcf_path: Path
    vehicle_length_m: float
    path: Path
    camera: str
    width: int
    height: int
    fps: float
    speed: float
    times_s: np.ndarray  # (n,) simulation time of each frame
    tracks: list[Track]
    current_ne_mps: np.ndarray | None  # (n, 2) water velocity north and east
    desired_path_ne_m: np.ndarray | None  # (k, 2)
    show_progress: bool


@dataclass
class RenderStats:
    """Where the time of a video went (for benchmarks/bench_render.py)."""

    frames: int = 0
    setup_s: float = 0.0  # scene, renderer and ffmpeg start-up
    render_s: float = 0.0  # state, scene update, user geoms, GL rendering and text
    encode_s: float = 0.0  # handing frames to ffmpeg and waiting for it to finish


DEFAULT_WIDTH_PX, DEFAULT_HEIGHT_PX, DEFAULT_FPS = 640, 480, 30.0


def render_trajectory_video(
    vehicle: Vehicle,
    trajectory: Trajectory,
    path: str | Path,
    *,
    camera: str = "chase",
    width: int = DEFAULT_WIDTH_PX,
    height: int = DEFAULT_HEIGHT_PX,
    fps: float = DEFAULT_FPS,
    speed: float = 1.0,
    desired_path: np.ndarray | Sequence[Sequence[float]] | None = None,
    show_progress: bool = True,
) -> Path:
    """Render one recorded run as an MP4 at path; returns the path.

    camera "chase" follows behind and above the vehicle, "top" looks straight down with north
    up and east to the right, framing the whole path. speed > 1 plays the run faster.
    desired_path is a sequence of (north, east) points in metres. show_progress shows a
    progress bar when stderr is a terminal.
    """
    colors = {vehicle.name: tuple(vehicle.spec.rgba)}
    job = prepare_job(
        vehicle, {vehicle.name: trajectory}, path, colors=colors, camera=camera, width=width,
        height=height, fps=fps, speed=speed, desired_path=desired_path,
        show_progress=show_progress,
    )  # fmt: skip
    return run_with_fallback(render_job, job)


def render_comparison_video(
    vehicle: Vehicle,
    trajectories: Mapping[str, Trajectory],
    path: str | Path,
    *,
    colors: Mapping[str, Sequence[float]] | None = None,
    camera: str = "chase",
    width: int = DEFAULT_WIDTH_PX,
    height: int = DEFAULT_HEIGHT_PX,
    fps: float = DEFAULT_FPS,
    speed: float = 1.0,
    desired_path: np.ndarray | Sequence[Sequence[float]] | None = None,
    show_progress: bool = True,
) -> Path:
    """Render several runs of one scenario (e.g. one per controller) in one scene.

    Every run is a vehicle in its own colour (colors, else CONTROLLER_COLORS by name, else
    SPARE_COLORS) leaving its own trail. The chase camera follows the group; the top view
    frames all paths. Other arguments as in render_trajectory_video.
    """
    chosen = _colors(list(trajectories), colors or {})
    job = prepare_job(
        vehicle, trajectories, path, colors=chosen, camera=camera, width=width, height=height,
        fps=fps, speed=speed, desired_path=desired_path, show_progress=show_progress,
    )  # fmt: skip
    return run_with_fallback(render_job, job)


def _colors(names: list[str], given: Mapping[str, Sequence[float]]) -> dict[str, RGBA]:
    spare = iter(SPARE_COLORS * (1 + len(names) // len(SPARE_COLORS)))
    out = {}
    for name in names:
        if name in given:
            out[name] = _rgba(f"colors[{name!r}]", given[name])
        else:
            out[name] = CONTROLLER_COLORS.get(name) or next(spare)
    return out


def _rgba(name: str, value: Sequence[float]) -> RGBA:
    try:
        v = [float(c) for c in value]
    except (TypeError, ValueError):
        raise InputError(f"{name} must be 3 or 4 numbers in [0, 1], got {value!r}") from None
    if len(v) not in (3, 4) or not all(0.0 <= c <= 1.0 for c in v):
        raise InputError(f"{name} must be 3 or 4 numbers in [0, 1], got {value!r}")
    return (v[0], v[1], v[2], v[3] if len(v) == 4 else 1.0)


def check_video_settings(
    camera: str, width: int, height: int, fps: float, speed: float, duration_s: float
) -> tuple[int, int, float, float, int]:
    """Check the video options for a run of duration_s (InputError names the field); returns
    width, height, fps, speed and the number of frames."""
    if camera not in CAMERAS:
        raise InputError(f"camera must be one of {', '.join(CAMERAS)}, got {camera!r}")
    width, height = _size("width", width), _size("height", height)
    fps = require_range("fps", fps, 0.0, 240.0, low_open=True, unit="frames/s")
    speed = require_range("speed", speed, 0.0, 1000.0, low_open=True)
    n = math.floor(duration_s * fps / speed + 1e-9) + 1  # the last sample shown when exact
    if n > MAX_FRAMES:
        raise InputError(f"the video would have {n} frames (more than {MAX_FRAMES}): "
                         "raise speed or lower fps")  # fmt: skip
    return width, height, fps, speed, n


def prepare_job(
    vehicle: Vehicle,
    trajectories: Mapping[str, Trajectory],
    path: str | Path,
    *,
    colors: Mapping[str, RGBA],
    camera: str,
    width: int,
    height: int,
    fps: float,
    speed: float,
    desired_path: np.ndarray | Sequence[Sequence[float]] | None,
    show_progress: bool,
) -> RenderJob:
    """Check every input (InputError names the field) and sample the runs at the frame times."""
    out = Path(path)
    if out.suffix.lower() != ".mp4":
        raise InputError(f"video path must end in .mp4, got {str(out)!r}")
    desired = _desired_path(desired_path)
    if not trajectories:
        raise InputError("trajectories: give at least one trajectory")
    columns = {label: _checked_columns(label, t) for label, t in trajectories.items()}
    start = min(c["t_s"][0] for c in columns.values())
    end = max(c["t_s"][-1] for c in columns.values())
    width, height, fps, speed, n = check_video_settings(camera, width, height, fps, speed,
                                                        end - start)  # fmt: skip
    times = start + np.arange(n) * (speed / fps)
    tracks = [_track(label, colors[label], c, times) for label, c in columns.items()]
    out.parent.mkdir(parents=True, exist_ok=True)
    return RenderJob(
        mjcf_path=vehicle.mjcf_path, vehicle_length_m=_length(vehicle), path=out, camera=camera,
        width=width, height=height, fps=fps, speed=speed, times_s=times, tracks=tracks,
        current_ne_mps=_current(columns.values(), times), desired_path_ne_m=desired,
        show_progress=show_progress,
    )  # fmt: skip


def _length(vehicle: Vehicle) -> float:
    """The longest side of the hull geoms' bounding boxes."""
    m = vehicle.model
    body = m.body(HULL_BODY)
    first, count = int(body.geomadr[0]), int(body.geomnum[0])
    return float(2.0 * m.geom_aabb[first : first + count, 3:].max())


def _size(name: str, value: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise InputError(f"{name} must be a whole number of pixels, got {value!r}")
    if not 16 <= value <= MAX_SIZE_PX or value % 2:
        # H.264 in yuv420p, the format every player reads, needs even sizes.
        raise InputError(f"{name} must be an even number in [16, {MAX_SIZE_PX}], got {value}")
    return int(value)


def _checked_columns(label: str, trajectory: Trajectory) -> dict[str, np.ndarray]:
    cols = trajectory.columns
    t = np.asarray(cols.get("t_s", ()), dtype=float)
    if t.ndim != 1 or len(t) < 2:
        raise InputError(f"trajectory {label!r}: column t_s needs at least 2 samples")
    out = {}
    for name in REQUIRED_COLUMNS:
        if name not in cols:
            raise InputError(f"trajectory {label!r}: column {name} is missing")
        v = np.asarray(cols[name], dtype=float)
        if v.shape != t.shape:
            raise InputError(f"trajectory {label!r}: column {name} has shape {v.shape}, "
                             f"t_s has {t.shape}")  # fmt: skip
        bad = np.flatnonzero(~np.isfinite(v))
        if len(bad):
            raise InputError(f"trajectory {label!r}: column {name} is not finite at row {bad[0]}")
        out[name] = v
    if not np.all(np.diff(t) > 0):
        raise InputError(f"trajectory {label!r}: t_s must increase")
    for name in ("desired_heading_deg", "current_speed_mps", "current_dir_deg"):
        if name in cols and np.shape(cols[name]) == t.shape:
            out[name] = np.asarray(cols[name], dtype=float)
    return out


def _track(label: str, rgba: RGBA, c: dict[str, np.ndarray], times: np.ndarray) -> Track:
    t = c["t_s"]

    def lerp(v: np.ndarray) -> np.ndarray:
        return np.interp(times, t, v)

    ned = np.column_stack([c["x_m"], c["y_m"], c["z_m"]])
    # Unwrapped so that 359 -> 1 deg interpolates through 0, not back through 180.
    euler = [lerp(np.unwrap(np.radians(c[k]))) for k in ("roll_deg", "pitch_deg", "heading_deg")]
    desired = None
    if "desired_heading_deg" in c:
        # A set point: held from its sample to the next, never interpolated.
        held = np.clip(np.searchsorted(t, times, side="right") - 1, 0, len(t) - 1)
        desired = np.radians(c["desired_heading_deg"][held])
    return Track(
        label=label, rgba=rgba, sample_t_s=t, sample_ned_m=ned,
        position_ned_m=np.column_stack([lerp(ned[:, i]) for i in range(3)]),
        euler_rad=np.column_stack(euler),
        rudder_rad=lerp(np.radians(c["rudder_deg"])),
        stern_plane_rad=lerp(np.radians(c["stern_plane_deg"])),
        desired_heading_rad=desired,
    )  # fmt: skip


def _current(columns: Iterable[dict[str, np.ndarray]], times: np.ndarray) -> np.ndarray | None:
    """The water velocity (north, east) of the first record that has one."""
    for c in columns:
        if "current_speed_mps" in c and "current_dir_deg" in c:
            speed = np.nan_to_num(c["current_speed_mps"])
            direction = np.radians(np.nan_to_num(c["current_dir_deg"]))
            # Interpolated as a vector: a direction would wrap.
            return np.column_stack([
                np.interp(times, c["t_s"], speed * np.cos(direction)),
                np.interp(times, c["t_s"], speed * np.sin(direction)),
            ])  # fmt: skip
    return None


def _desired_path(points: np.ndarray | Sequence[Sequence[float]] | None) -> np.ndarray | None:
    if points is None:
        return None
    try:
        p = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        p = np.zeros((0,))
    if p.ndim != 2 or p.shape[0] < 2 or p.shape[1] != 2 or not np.all(np.isfinite(p)):
        raise InputError("desired_path must be (north, east) points in metres: "
                         "an array of shape (n, 2) with n >= 2, all finite")  # fmt: skip
    return p


# ------------------------------------------------------------------------------------ views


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

    def apply(self, camera: mujoco.MjvCamera, k: int) -> None:
        camera.lookat[:] = self.lookat_nwu[k]
        camera.distance = self.distance_m[k]
        camera.azimuth = self.azimuth_deg[k]
        camera.elevation = self.elevation_deg


def _view(job: RenderJob, text_top: float) -> View:
    """The job's camera; text_top is the fraction of the image height the text box covers."""
    return _top_view(job, text_top) if job.camera == "top" else _chase_view(job)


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
        fog=Fog(float(distance.min()), far + 27.0), zfar_m=far + 60.0, tolerance_m=0.02,
        desired_m=3.0 * length, arrow_m=0.6 * length, marker_m=0.0, current_ne_m=None,
        lift_m=0.45 * length, note="",
    )  # fmt: skip


def _top_view(job: RenderJob, text_top: float) -> View:
    """Straight down from a fixed height, north up and east right, framing every path below
    the text box."""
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
    height = max(size[0] / (1 - text_top) / 2 / half_fov, size[1] / 2 / (half_fov * aspect))
    seen = 2 * height * half_fov * np.array([1.0, aspect])  # north and east extent in view
    # The camera north of the centre by half the box, so the path is centred below it.
    eye = (center[0] + text_top * seen[0] / 2, center[1])
    # The current arrow in the corner farthest from every path: lower left, lower right or
    # upper right below the note.
    low_n, top_n = eye[0] - 0.4 * seen[0], eye[0] + (0.4 - text_top) * seen[0]
    corners = [(low_n, eye[1] - 0.4 * seen[1]), (low_n, eye[1] + 0.4 * seen[1]),
               (top_n, eye[1] + 0.4 * seen[1])]  # fmt: skip
    corner = max(corners, key=lambda c: np.min(np.linalg.norm(points - c, axis=1)))
    n = len(job.times_s)
    return View(
        lookat_nwu=np.tile(S3 @ (*eye, mean_depth), (n, 1)),
        distance_m=np.full(n, height),
        # Looking straight down with azimuth 0, the image's up is north and its right east.
        azimuth_deg=np.zeros(n), elevation_deg=-90.0,
        fog=Fog(height, height + 20.0), zfar_m=height + 100.0,
        tolerance_m=seen[0] / 2000, desired_m=seen[0] / 8, arrow_m=seen[0] / 6,
        # From high above the hull is tiny: an arrow marks each vehicle.
        marker_m=seen[0] / 14, current_ne_m=corner,
        lift_m=0.3, note="N ↑",
    )  # fmt: skip


def _smooth(x: np.ndarray, alpha: float) -> np.ndarray:
    """First-order low-pass filter over frames, starting at the first value."""
    y = np.empty_like(x)
    y[0] = x[0]
    for k in range(1, len(x)):
        y[k] = y[k - 1] + alpha * (x[k] - y[k - 1])
    return y


# -------------------------------------------------------------------------------- overlays


def _simplify(points: np.ndarray, tolerance: float) -> np.ndarray:
    """Indices of a Ramer-Douglas-Peucker simplification of a polyline (ends kept)."""
    keep = np.zeros(len(points), dtype=bool)
    keep[[0, -1]] = True
    stack = [(0, len(points) - 1)]
    while stack:
        i, j = stack.pop()
        if j - i < 2:
            continue
        a, chord = points[i], points[j] - points[i]
        rel = points[i + 1 : j] - a
        length2 = float(chord @ chord)
        along = np.clip(rel @ chord / length2, 0.0, 1.0) if length2 > 0 else np.zeros(len(rel))
        distance = np.linalg.norm(rel - along[:, None] * chord, axis=1)
        m = int(np.argmax(distance))
        if distance[m] > tolerance:
            keep[i + 1 + m] = True
            stack += [(i, i + 1 + m), (i + 1 + m, j)]
    return np.flatnonzero(keep)


@dataclass(frozen=True)
class Trails:
    """Simplified trails: their kept points per track, and all complete pieces as Segments."""

    points_nwu: list[np.ndarray]
    times_s: list[np.ndarray]
    static: Segments  # the desired path, then trail pieces in the order they complete
    static_done_s: np.ndarray  # when each static segment is complete (-inf: from the start)


def _trails(job: RenderJob, view: View, width_px: float) -> Trails:
    points, times, pieces = [], [], []
    for track in job.tracks:
        kept = _simplify(track.sample_ned_m, view.tolerance_m)
        p, t = track.sample_ned_m[kept] @ S3, track.sample_t_s[kept]
        points.append(p)
        times.append(t)
        pieces.append((p[:-1], p[1:], np.tile(_alpha(track.rgba, 0.9), (len(p) - 1, 1)), t[1:]))
    if job.desired_path_ne_m is not None:
        depth = float(np.mean([t.sample_ned_m[0, 2] for t in job.tracks]))
        d = np.column_stack([job.desired_path_ne_m, np.full(len(job.desired_path_ne_m), depth)])
        d = d @ S3
        rgba = np.tile((1.0, 1.0, 1.0, 0.55), (len(d) - 1, 1))
        pieces.append((d[:-1], d[1:], rgba, np.full(len(d) - 1, -np.inf)))
    start, end, rgba, done = (np.concatenate(parts) for parts in zip(*pieces, strict=True))
    order = np.argsort(done, kind="stable")
    return Trails(points, times, Segments(start[order], end[order], rgba[order], width_px),
                  done[order])  # fmt: skip


def _alpha(rgba: RGBA, alpha: float) -> tuple[float, float, float, float]:
    return (*rgba[:3], alpha)


def _light(rgba: RGBA, amount: float) -> tuple[float, float, float, float]:
    """The colour mixed with white."""
    return (*(c + (1.0 - c) * amount for c in rgba[:3]), 1.0)


def _dynamic(job: RenderJob, view: View, trails: Trails, k: int, line_px: float) -> list[Connector]:
    """Geoms that change every frame: trail ends, desired headings, markers, the current."""
    t = job.times_s[k]
    geoms = []
    up = np.array([0.0, 0.0, view.lift_m])
    for track, points, times in zip(job.tracks, trails.points_nwu, trails.times_s, strict=True):
        here = track.position_ned_m[k] @ S3
        last = max(int(np.searchsorted(times, t, side="right")) - 1, 0)
        geoms.append(Connector(mujoco.mjtGeom.mjGEOM_LINE, points[last], here,
                               np.array(_alpha(track.rgba, 0.9)), line_px))  # fmt: skip
        if track.desired_heading_rad is not None and np.isfinite(track.desired_heading_rad[k]):
            ahead = _horizontal(track.desired_heading_rad[k], view.desired_m)
            geoms.append(Connector(mujoco.mjtGeom.mjGEOM_LINE, here, here + ahead,
                                   np.array(_light(track.rgba, 0.5)), line_px))  # fmt: skip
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
            geoms.append(
                Connector(
                    mujoco.mjtGeom.mjGEOM_ARROW,
                    anchor - half,
                    anchor + half,
                    np.array((0.75, 0.92, 1.0, 0.8)),
                    0.04 * view.arrow_m,
                )
            )
    return geoms


def _horizontal(heading_rad: float, length_m: float) -> np.ndarray:
    """A horizontal vector (MuJoCo world) of this length pointing along a heading."""
    return S3 @ (length_m * math.cos(heading_rad), length_m * math.sin(heading_rad), 0.0)


def _text_lines(job: RenderJob, k: int) -> list[tuple[str, tuple]]:
    header = f"t {job.times_s[k]:6.1f} s"
    if job.speed != 1.0:
        header += f"  x{job.speed:g}"
    if job.current_ne_mps is not None:
        n, e = job.current_ne_mps[k]
        speed = math.hypot(n, e)
        if speed > 0.005:
            header += f"  current {speed:.2f} m/s to {math.degrees(math.atan2(e, n)) % 360:05.1f}°"
    lines = [(header, (0.95, 0.95, 0.95))]
    width = max(len(t.label) for t in job.tracks)
    for track in job.tracks:
        heading = math.degrees(track.euler_rad[k, 2]) % 360.0
        desired = "  --- "
        if track.desired_heading_rad is not None and np.isfinite(track.desired_heading_rad[k]):
            desired = f"{math.degrees(track.desired_heading_rad[k]) % 360.0:05.1f}°"
        rudder = math.degrees(track.rudder_rad[k])
        lines.append((f"{track.label:<{width}}  heading {heading:05.1f}°  desired {desired}  "
                      f"rudder {rudder:+5.1f}°", _light(track.rgba, 0.35)))  # fmt: skip
    return lines


# ------------------------------------------------------------------------------- rendering


def render_job(job: RenderJob, stats: RenderStats | None = None) -> Path:
    """Render a prepared job with this process's GL backend (GLUnavailable if it has none)."""
    stats = stats if stats is not None else RenderStats()
    t0 = time.perf_counter()
    _use_imageio_ffmpeg()
    text = TextOverlay(job.width, job.height)
    view = _view(job, text.box_height(1 + len(job.tracks)) / job.height)
    scale = job.height / 480
    trails = _trails(job, view, width_px=max(1.0, 2.5 * scale))
    scene = Scene(
        job.mjcf_path,
        [t.rgba for t in job.tracks],
        width=job.width,
        height=job.height,
        seabed=_seabed(job),
        fog=view.fog,
        zfar_m=view.zfar_m,
    )
    # The model's geoms, the static trail and at most 4 dynamic geoms per vehicle, plus one.
    max_geom = scene.model.ngeom + len(trails.static) + 4 * len(job.tracks) + 1
    renderer = _open_renderer(scene.model, job.width, job.height, max_geom)
    try:
        renderer.scene.flags[mujoco.mjtRndFlag.mjRND_FOG] = True
        option = mujoco.MjvOption()
        option.sitegroup[:] = 0  # the vehicles' IMU, CG and propeller sites
        camera = mujoco.MjvCamera()
        camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        layer = GeomLayer(renderer.scene, trails.static)
        frame = np.empty((job.height, job.width, 3), dtype=np.uint8)
        done = np.searchsorted(trails.static_done_s, job.times_s, side="right")
        with _atomic_video(job.path, (job.height, job.width), job.fps) as add_frame, \
                _progress(len(job.times_s), job.show_progress) as bar:  # fmt: skip
            stats.setup_s += time.perf_counter() - t0
            for k in range(len(job.times_s)):
                t1 = time.perf_counter()
                for i, track in enumerate(job.tracks):
                    scene.set_vehicle(
                        i,
                        track.position_ned_m[k],
                        track.euler_rad[k],
                        track.rudder_rad[k],
                        track.stern_plane_rad[k],
                    )
                scene.forward()
                view.apply(camera, k)
                renderer.update_scene(scene.data, camera, option)
                layer.draw(int(done[k]), _dynamic(job, view, trails, k, max(1.0, 2.0 * scale)))
                renderer.render(out=frame)
                text.draw(frame, _text_lines(job, k), view.note)
                t2 = time.perf_counter()
                add_frame(frame)
                stats.render_s += t2 - t1
                stats.encode_s += time.perf_counter() - t2
                bar.update()
            t3 = time.perf_counter()
        stats.encode_s += time.perf_counter() - t3  # ffmpeg finishing the file
        stats.frames += len(job.times_s)
    finally:
        renderer.close()
    return job.path


def _seabed(job: RenderJob) -> Seabed:
    points = np.vstack([t.sample_ned_m for t in job.tracks])
    low, high = points.min(axis=0), points.max(axis=0)
    center = (low[:2] + high[:2]) / 2
    # Far enough beyond the path that its edge is lost in the fog or outside the top view.
    half = float(np.max(high[:2] - low[:2])) + 200.0
    return Seabed((float(center[0]), float(center[1])), float(high[2]) + SEABED_BELOW_M, half)


def _open_renderer(
    model: mujoco.MjModel, width: int, height: int, max_geom: int
) -> mujoco.Renderer:
    try:
        return mujoco.Renderer(model, height=height, width=width, max_geom=max_geom)
    except Exception as exc:  # the GL stack raises ImportError, RuntimeError, FatalError, ...
        raise GLUnavailable(f"{type(exc).__name__}: {exc}") from exc


def _use_imageio_ffmpeg() -> None:
    """Point mediapy at the ffmpeg of the imageio-ffmpeg package: no system ffmpeg needed."""
    import imageio_ffmpeg
    import mediapy  # imported when needed: it imports IPython and matplotlib

    try:
        mediapy.set_ffmpeg(imageio_ffmpeg.get_ffmpeg_exe())
    except RuntimeError as exc:
        raise AuvsimError(f"no ffmpeg executable: {exc} (reinstall imageio-ffmpeg)") from None


@contextmanager
def _atomic_video(path: Path, shape: tuple[int, int], fps: float) -> Iterator[Callable]:
    """add(frame) into a temporary file beside path, renamed to path once complete."""
    import mediapy  # imported when needed: it imports IPython and matplotlib

    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".mp4")
    os.close(fd)
    try:
        with _ffmpeg_failure(path):
            writer = mediapy.VideoWriter(tmp, shape, fps=fps, codec="h264",
                                         ffmpeg_args=["-preset", "veryfast"])  # fmt: skip
            writer.__enter__()

        def add(frame: np.ndarray) -> None:
            with _ffmpeg_failure(path):
                writer.add_image(frame)

        try:
            yield add
        finally:
            with _ffmpeg_failure(path):
                writer.close()
        publish(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


@contextmanager
def _ffmpeg_failure(path: Path) -> Iterator[None]:
    """mediapy reports ffmpeg's failures as RuntimeError: make them an AuvsimError."""
    try:
        yield
    except RuntimeError as exc:
        raise AuvsimError(f"writing {path} failed: {exc}") from None


def _progress(total: int, show: bool) -> tqdm:
    return tqdm(total=total, unit="frame", desc="render", leave=False,
                disable=not (show and sys.stderr.isatty()))  # fmt: skip


# ------------------------------------------------------------------------------ command line


def add_render_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register `auvsim render TRAJECTORY.npz --out video.mp4 ...`."""
    p = subparsers.add_parser("render", help="MP4 video of a recorded trajectory (off-screen)")
    p.add_argument("trajectory", type=Path, help="trajectory.npz written by `auvsim simulate`")
    p.add_argument(
        "--out",
        type=Path,
        default=None,
        help="video file (.mp4); default: the trajectory's name with .mp4",
    )
    p.add_argument(
        "--camera",
        default="chase",
        help="chase (behind the vehicle) or top (north up); default chase",
    )
    p.add_argument("--width", type=int, default=DEFAULT_WIDTH_PX,
                   help=f"pixels, even; default {DEFAULT_WIDTH_PX}")
    p.add_argument("--height", type=int, default=DEFAULT_HEIGHT_PX,
                   help=f"pixels, even; default {DEFAULT_HEIGHT_PX}")  # fmt: skip
    p.add_argument("--fps", type=float, default=DEFAULT_FPS,
                   help=f"frames per second; default {DEFAULT_FPS:g}")  # fmt: skip
    p.add_argument("--speed", type=float, default=1.0, help="playback speed; default 1 (real time)")
    p.add_argument("--vehicle", default=None,
                   help="vehicle name or folder; default: the one named in the trajectory's "
                        f"JSON summary beside it, else {DEFAULT_VEHICLE}")  # fmt: skip
    p.set_defaults(func=cmd_render)
    return p


def cmd_render(a: argparse.Namespace) -> int:
    if not a.trajectory.is_file():
        raise InputError(f"trajectory file not found: {a.trajectory}")
    try:
        trajectory = load_npz(a.trajectory)
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise InputError(f"trajectory file {a.trajectory} is unreadable: {exc}") from None
    vehicle = load_vehicle(a.vehicle or _recorded_vehicle(a.trajectory))
    out = a.out if a.out is not None else a.trajectory.with_suffix(".mp4")
    path = render_trajectory_video(vehicle, trajectory, out, camera=a.camera, width=a.width,
                                   height=a.height, fps=a.fps, speed=a.speed)  # fmt: skip
    print(f"wrote {path}")
    return 0


def _recorded_vehicle(npz: Path) -> str:
    """The vehicle named in the summary that Trajectory.save writes beside the NPZ."""
    try:
        return str(json.loads(npz.with_suffix(".json").read_text())["vehicle"])
    except (OSError, ValueError, KeyError, TypeError):
        return DEFAULT_VEHICLE

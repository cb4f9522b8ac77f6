"""A render job: every input of a video checked (InputError names the field) and the records
sampled at the frame times, ready for auvsim.video.replay (and picklable, for the backend's
subprocess)."""

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from auvsim.errors import InputError, require_range
from auvsim.sim.trajectory import Trajectory
from auvsim.vehicles.vehicle import HULL_BODY, Vehicle
from auvsim.video.colors import RGBA
from auvsim.video.tracks import (
    Track,
    checked_columns,
    lateral_offsets,
    sample_current,
    sample_track,
)

CAMERAS = ("chase", "top", "mission")
MAX_SIZE_PX = 4096
MAX_FRAMES = 1_000_000  # 9 hours at 30 fps
# Runs of one comparison are drawn this many hull lengths apart, side by side across their
# starting heading, so that identical starts do not hide one another (docs/rendering.md).
SPACING_LENGTHS = 1.5


MAX_PATH_POINTS = 10_000  # a desired path drawn in a video or figure
MAX_PATH_EXTENT_M = 1e6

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
    spacing_m: float  # how far apart the runs are drawn sideways (0: one run)
    current_ne_mps: np.ndarray | None  # (n, 2) water velocity north and east
    desired_path_ne_m: np.ndarray | None  # (k, 2)
    show_progress: bool
    desired_depth_m: np.ndarray | None = None  # (k,) the depths of a 3-D desired path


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
    """Check every input (InputError names the field) and sample the runs at the frame times;
    several runs are drawn SPACING_LENGTHS hull lengths apart sideways."""
    out = Path(path)
    if out.suffix.lower() != ".mp4":
        raise InputError(f"video path must end in .mp4, got {str(out)!r}")
    desired, desired_depth = desired_path_points(desired_path)
    if not trajectories:
        raise InputError("trajectories: give at least one trajectory")
    columns = {label: checked_columns(label, t) for label, t in trajectories.items()}
    start = min(c["t_s"][0] for c in columns.values())
    end = max(c["t_s"][-1] for c in columns.values())
    width, height, fps, speed, n = check_video_settings(camera, width, height, fps, speed,
                                                        end - start)  # fmt: skip
    times = start + np.arange(n) * (speed / fps)
    length = hull_length_m(vehicle)
    spacing = SPACING_LENGTHS * length if len(columns) > 1 else 0.0
    offsets = lateral_offsets(list(columns.values()), spacing)
    tracks = [sample_track(label, colors[label], c, times, offset)
              for (label, c), offset in zip(columns.items(), offsets, strict=True)]  # fmt: skip
    out.parent.mkdir(parents=True, exist_ok=True)
    return RenderJob(
        mjcf_path=vehicle.mjcf_path, vehicle_length_m=length, path=out, camera=camera,
        width=width, height=height, fps=fps, speed=speed, times_s=times, tracks=tracks,
        spacing_m=spacing, current_ne_mps=sample_current(columns.values(), times),
        desired_path_ne_m=desired, show_progress=show_progress, desired_depth_m=desired_depth,
    )  # fmt: skip


def hull_length_m(vehicle: Vehicle) -> float:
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


def desired_path_points(
    points: np.ndarray | Sequence[Sequence[float]] | None, name: str = "desired_path"
) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The (north, east) points and, for a 3-D path, their depths; `name` is what an error
    calls them. At most MAX_PATH_POINTS points within MAX_PATH_EXTENT_M of the origin (a path
    read from an edited file could be anything: 1e308 overflowed the views, 300 000 points
    took 9 s a frame)."""
    if points is None:
        return None, None
    try:
        p = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        p = np.zeros((0,))
    if (p.ndim != 2 or not 2 <= p.shape[0] <= MAX_PATH_POINTS or p.shape[1] not in (2, 3)
            or not np.all(np.abs(p) <= MAX_PATH_EXTENT_M)):  # fmt: skip
        raise InputError(
            f"{name} must be (north, east) or (north, east, depth) points in metres: an array "
            f"of shape (n, 2) or (n, 3) with 2 <= n <= {MAX_PATH_POINTS}, all finite and within "
            f"{MAX_PATH_EXTENT_M:g} m"
        )
    return p[:, :2], (p[:, 2] if p.shape[1] == 3 else None)

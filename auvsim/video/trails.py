"""The trails of a video: each recorded path simplified, cut into pieces that stay drawn once
complete, plus the desired path (see GeomLayer in auvsim.video.overlay)."""

from dataclasses import dataclass

import numpy as np

from auvsim.physics.frames import S3
from auvsim.video.colors import with_alpha
from auvsim.video.job import RenderJob
from auvsim.video.overlay import Segments
from auvsim.video.views import View

DESIRED_PATH_RGBA = (1.0, 1.0, 1.0, 0.55)


@dataclass(frozen=True)
class Trails:
    """Simplified trails: their kept points per track, and all complete pieces as Segments."""

    points_nwu: list[np.ndarray]
    times_s: list[np.ndarray]
    static: Segments  # the desired path, then trail pieces in the order they complete
    static_done_s: np.ndarray  # when each static segment is complete (-inf: from the start)


def simplify(points: np.ndarray, tolerance: float) -> np.ndarray:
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


def build_trails(job: RenderJob, view: View, width_px: float) -> Trails:
    """Every track's trail within view.tolerance_m of its drawn path, and the desired path at
    its own depths (a 3-D path) or the mean starting depth."""
    points, times, pieces = [], [], []
    for track in job.tracks:
        kept = simplify(track.sample_ned_m, view.tolerance_m)
        p, t = track.sample_ned_m[kept] @ S3, track.sample_t_s[kept]
        points.append(p)
        times.append(t)
        rgba = np.tile(with_alpha(track.rgba, 0.9), (len(p) - 1, 1))
        pieces.append((p[:-1], p[1:], rgba, t[1:]))
    if job.desired_path_ne_m is not None:
        depth = job.desired_depth_m
        if depth is None:  # a 2-D path: at the mean starting depth
            depth = np.full(len(job.desired_path_ne_m),
                            np.mean([t.sample_ned_m[0, 2] for t in job.tracks]))  # fmt: skip
        d = np.column_stack([job.desired_path_ne_m, depth])
        d = d @ S3
        rgba = np.tile(DESIRED_PATH_RGBA, (len(d) - 1, 1))
        pieces.append((d[:-1], d[1:], rgba, np.full(len(d) - 1, -np.inf)))
    start, end, rgba, done = (np.concatenate(parts) for parts in zip(*pieces, strict=True))
    order = np.argsort(done, kind="stable")
    return Trails(points, times, Segments(start[order], end[order], rgba[order], width_px),
                  done[order])  # fmt: skip

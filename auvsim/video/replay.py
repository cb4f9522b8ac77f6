"""The render loop, and the two ways in: one recorded run, or several runs of one scenario in
one scene.

A video replays a record: at each video frame the state of the scene is SET from the
trajectory columns, interpolated to the frame's time (auvsim.video.job); nothing is simulated
again. docs/rendering.md describes the result.
"""

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from auvsim.sim.trajectory import Trajectory
from auvsim.vehicles.vehicle import Vehicle
from auvsim.video.backend import GLUnavailable, run_with_fallback
from auvsim.video.colors import run_colors
from auvsim.video.defaults import DEFAULT_FPS, DEFAULT_HEIGHT_PX, DEFAULT_WIDTH_PX
from auvsim.video.encode import atomic_video, progress, use_imageio_ffmpeg
from auvsim.video.hud import SCALE_BAR_MAX_FRACTION, scale_bar, text_lines
from auvsim.video.job import (
    RenderJob,
    prepare_job,
)
from auvsim.video.markers import MAX_PER_VEHICLE, frame_geoms
from auvsim.video.overlay import GeomLayer, TextOverlay
from auvsim.video.scene import Scene
from auvsim.video.trails import build_trails
from auvsim.video.views import seabed_for, view_for


@dataclass
class RenderStats:
    """Where the time of a video went (for benchmarks/bench_render.py)."""

    frames: int = 0
    setup_s: float = 0.0  # scene, renderer and ffmpeg start-up
    render_s: float = 0.0  # state, scene update, user geoms, GL rendering and text
    encode_s: float = 0.0  # handing frames to ffmpeg and waiting for it to finish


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
    up and east to the right, framing the whole path, "mission" looks from the south-west and
    above, fixed, framing the whole path in 3-D. speed > 1 plays the run faster. desired_path
    is a sequence of (north, east) points in metres, or (north, east, depth) ones for a 3-D
    path. show_progress reports the frames on stderr (a bar on a terminal, else a line every
    AUVSIM_PROGRESS_EVERY_S).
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
    SPARE_COLORS) leaving its own trail, drawn side by side (job.SPACING_LENGTHS hull lengths
    apart across the starting heading; the records are not changed). The chase camera follows
    the group; the top view frames all paths. Other arguments as in render_trajectory_video.
    """
    chosen = run_colors(list(trajectories), colors or {})
    job = prepare_job(
        vehicle, trajectories, path, colors=chosen, camera=camera, width=width, height=height,
        fps=fps, speed=speed, desired_path=desired_path, show_progress=show_progress,
    )  # fmt: skip
    return run_with_fallback(render_job, job)


def render_job(job: RenderJob, stats: RenderStats | None = None) -> Path:
    """Render a prepared job with this process's GL backend (GLUnavailable if it has none)."""
    stats = stats if stats is not None else RenderStats()
    t0 = time.perf_counter()
    use_imageio_ffmpeg()
    text = TextOverlay(job.width, job.height)
    text_top = text.box_height(len(text_lines(job, 0))) / job.height
    view = view_for(job, text_top, bar_bottom=text.box_height(1) / job.height)
    bar = None  # only where the image has one scale: the top view
    if view.metres_per_px is not None:
        bar = scale_bar(view.metres_per_px, SCALE_BAR_MAX_FRACTION * job.width)
    scale = job.height / 480
    trails = build_trails(job, view, width_px=max(1.0, 2.5 * scale))
    scene = Scene(
        job.mjcf_path,
        [t.rgba for t in job.tracks],
        width=job.width,
        height=job.height,
        seabed=seabed_for(job),
        fog=view.fog,
        zfar_m=view.zfar_m,
    )
    max_geom = scene.model.ngeom + len(trails.static) + MAX_PER_VEHICLE * len(job.tracks) + 1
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
        with atomic_video(job.path, (job.height, job.width), job.fps) as add_frame, \
                progress(len(job.times_s), job.show_progress) as frame_done:  # fmt: skip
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
                layer.draw(int(done[k]), frame_geoms(job, view, trails, k, max(1.0, 2.0 * scale)))
                renderer.render(out=frame)
                text.draw(frame, text_lines(job, k), view.note)
                if bar is not None:
                    text.draw_scale_bar(frame, bar.length_px, bar.label)
                t2 = time.perf_counter()
                add_frame(frame)
                stats.render_s += t2 - t1
                stats.encode_s += time.perf_counter() - t2
                frame_done()
            t3 = time.perf_counter()
        stats.encode_s += time.perf_counter() - t3  # ffmpeg finishing the file
        stats.frames += len(job.times_s)
    finally:
        renderer.close()
    return job.path


def _open_renderer(
    model: mujoco.MjModel, width: int, height: int, max_geom: int
) -> mujoco.Renderer:
    try:
        return mujoco.Renderer(model, height=height, width=width, max_geom=max_geom)
    except Exception as exc:  # the GL stack raises ImportError, RuntimeError, FatalError, ...
        raise GLUnavailable(f"{type(exc).__name__}: {exc}") from exc

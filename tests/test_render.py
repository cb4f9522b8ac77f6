"""Replay videos (auvsim.video.render): frames, orientation of the top view, inputs, backends.

Clips are short and small so that the CPU renderer (Mesa llvmpipe) keeps the module quick.
Tests that render skip, with the reason, only when no GL backend can create a context.
"""

import argparse
import ctypes.util
import itertools
import math

import mediapy
import mujoco
import numpy as np
import pytest

import auvsim.video.render as render
from auvsim.errors import InputError
from auvsim.sim.trajectory import Trajectory
from auvsim.video import markers, replay, trails, views
from auvsim.video.backend import GLUnavailable, NoGLBackend
from auvsim.video.overlay import GeomLayer, TextOverlay
from auvsim.video.render import (
    add_render_parser,
    prepare_job,
    render_comparison_video,
    render_trajectory_video,
)
from auvsim.video.scene import Fog, Scene


def north_then_east(duration_s: float = 8.0, speed_mps: float = 3.0, east_m: float = 0.0):
    """A synthetic record: north for half the time, then east, rudder swinging, in a current."""
    t = np.arange(0.0, duration_s + 1e-9, 0.1)
    half = duration_s / 2
    north = speed_mps * np.minimum(t, half)
    east = east_m + speed_mps * np.maximum(t - half, 0.0)
    heading = np.where(t < half, 0.0, 90.0)
    zeros = np.zeros_like(t)
    columns = {
        "t_s": t, "x_m": north, "y_m": east, "z_m": zeros + 10.0,
        "roll_deg": zeros, "pitch_deg": zeros, "heading_deg": heading,
        "rudder_deg": 20.0 * np.sin(2.0 * t), "rudder_cmd_deg": zeros, "stern_plane_deg": zeros,
        "current_speed_mps": zeros + 0.3, "current_dir_deg": zeros + 45.0,
        "desired_heading_deg": heading,
    }  # fmt: skip
    return Trajectory(columns, {"source": "synthetic"})


@pytest.fixture(scope="module")
def gl(remus, tmp_path_factory):
    """Skip when no GL backend can render at all (the error says which packages to install)."""
    path = tmp_path_factory.mktemp("gl") / "probe.mp4"
    try:
        render_trajectory_video(remus, north_then_east(0.2), path, width=32, height=24, fps=10)
    except NoGLBackend as exc:
        pytest.skip(f"no OpenGL backend: {exc}")


def test_two_second_clip_frames_resolution_and_content(remus, gl, tmp_path):
    path = render_trajectory_video(remus, north_then_east(2.0), tmp_path / "clip.mp4",
                                   width=160, height=120, fps=30, show_progress=False)  # fmt: skip
    assert path == tmp_path / "clip.mp4"
    video = mediapy.read_video(path)
    assert video.shape == (61, 120, 160, 3)  # frames at 0, 1/30, ..., 2 s
    assert video.metadata.fps == pytest.approx(30)
    change = np.abs(np.diff(video.astype(np.int16), axis=0)).mean(axis=(1, 2, 3))
    assert np.all(change > 0.05), "consecutive frames should differ: the scene moves"
    assert np.abs(video[-1].astype(np.int16) - video[0]).mean() > 2.0
    assert list(tmp_path.iterdir()) == [path]  # the temporary file was renamed, none left


def test_top_view_moves_like_the_trajectory(remus, gl, tmp_path):
    """Top view: north is up in the image, east is to the right (docs/rendering.md)."""
    width, height, fps = 320, 240, 5
    path = render_trajectory_video(remus, north_then_east(8.0), tmp_path / "top.mp4",
                                   camera="top", width=width, height=height, fps=fps)  # fmt: skip
    video = mediapy.read_video(path).astype(np.int16)
    below_text = TextOverlay(width, height).box_height(2)  # the text changes every frame

    def moved(k: int) -> np.ndarray:
        """Mean (row, column) of the pixels that change between frames k and k + 2."""
        diff = np.abs(video[k + 2] - video[k]).sum(axis=2)[below_text:]
        rows, cols = np.nonzero(diff > 60)
        assert len(rows) > 10, f"the vehicle should move between frames {k} and {k + 2}"
        return np.array([rows.mean() + below_text, cols.mean()])

    turn = 4 * fps  # the record turns east at 4 s
    start, before_turn, end = moved(2), moved(turn - 4), moved(2 * turn - 3)
    north_leg, east_leg = before_turn - start, end - before_turn
    assert north_leg[0] < -20 and abs(north_leg[1]) < 0.3 * abs(north_leg[0])  # going up
    assert east_leg[1] > 20  # then to the right
    assert east_leg[1] > 2 * abs(end[0] - moved(turn + 2)[0])  # and not up or down


def test_comparison_video_of_four_controllers(remus, gl, tmp_path):
    runs = {name: north_then_east(1.0, east_m=3.0 * i)
            for i, name in enumerate(render.CONTROLLER_COLORS)}  # fmt: skip
    path = render_comparison_video(remus, runs, tmp_path / "four.mp4", camera="top",
                                   width=160, height=120, fps=10)  # fmt: skip
    assert mediapy.read_video(path).shape == (11, 120, 160, 3)


def test_failed_render_leaves_no_file_and_keeps_the_old_video(remus, gl, tmp_path, monkeypatch):
    old = tmp_path / "clip.mp4"
    old.write_bytes(b"old video")
    calls = {"n": 0}
    text_lines = replay.text_lines

    def fail_on_fifth_frame(job, k):
        calls["n"] += 1
        if calls["n"] == 5:
            raise RuntimeError("interrupted")
        return text_lines(job, k)

    monkeypatch.setattr(replay, "text_lines", fail_on_fifth_frame)
    with pytest.raises(RuntimeError, match="interrupted"):
        render_trajectory_video(remus, north_then_east(1.0), old, width=64, height=48, fps=10)
    assert old.read_bytes() == b"old video"
    assert list(tmp_path.iterdir()) == [old]


def test_fallback_runs_another_backend_in_a_subprocess(remus, gl, tmp_path, monkeypatch):
    """This process's backend failing: the job is retried with OSMesa in a subprocess."""

    def no_context(*args):
        raise GLUnavailable("simulated: cannot create a context")

    monkeypatch.setattr(replay, "_open_renderer", no_context)
    path = tmp_path / "fallback.mp4"
    if ctypes.util.find_library("OSMesa") is None:
        with pytest.raises(NoGLBackend) as error:
            render_trajectory_video(remus, north_then_east(0.3), path, width=32, height=24)
        for package in ("libegl1", "libopengl0", "libgl1-mesa-dri", "libosmesa6"):
            assert package in str(error.value)
        assert "simulated" in str(error.value) and "osmesa" in str(error.value)
        assert not path.exists()
    else:
        render_trajectory_video(remus, north_then_east(0.3), path, width=32, height=24)
        assert mediapy.read_video(path).shape[1:] == (24, 32, 3)


@pytest.mark.parametrize(
    ("options", "field"),
    [
        ({"camera": "side"}, "camera"),
        ({"width": 0}, "width"),
        ({"width": 161}, "width"),
        ({"height": -120}, "height"),
        ({"fps": 0}, "fps"),
        ({"fps": float("nan")}, "fps"),
        ({"speed": -1.0}, "speed"),
        ({"desired_path": [(0.0, 0.0)]}, "desired_path"),
    ],
)
def test_bad_options_name_the_field(remus, tmp_path, options, field):
    with pytest.raises(InputError, match=field):
        render_trajectory_video(remus, north_then_east(1.0), tmp_path / "x.mp4", **options)
    assert list(tmp_path.iterdir()) == []


def test_bad_trajectories_and_paths_are_refused(remus, tmp_path):
    trajectory = north_then_east(1.0)
    with pytest.raises(InputError, match=r"\.mp4"):
        render_trajectory_video(remus, trajectory, tmp_path / "x.avi")
    del trajectory.columns["heading_deg"]
    with pytest.raises(InputError, match="heading_deg is missing"):
        render_trajectory_video(remus, trajectory, tmp_path / "x.mp4")
    broken = north_then_east(1.0)
    broken.columns["x_m"][3] = np.nan
    with pytest.raises(InputError, match="x_m is not finite at row 3"):
        render_trajectory_video(remus, broken, tmp_path / "x.mp4")
    with pytest.raises(InputError, match="colors"):
        render_comparison_video(remus, {"pid": north_then_east(1.0)}, tmp_path / "x.mp4",
                                colors={"pid": (0.0, 2.0, 0.0)})  # fmt: skip


def _save_npz(folder):
    """What `auvsim simulate` writes, as far as rendering reads it."""
    np.savez(folder / "trajectory.npz", **north_then_east(1.0).columns)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="auvsim")
    add_render_parser(parser.add_subparsers(dest="command", required=True))
    return parser


def test_cli_renders_a_saved_trajectory(gl, tmp_path):
    _save_npz(tmp_path)
    out = tmp_path / "video.mp4"
    args = _parser().parse_args(["render", str(tmp_path / "trajectory.npz"), "--out", str(out),
                                 "--camera", "top", "--width", "64", "--height", "48",
                                 "--fps", "10", "--vehicle", "remus100"])  # fmt: skip
    assert args.func(args) == 0
    assert mediapy.read_video(out).shape == (11, 48, 64, 3)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["missing.npz"], "not found"),
        (["trajectory.npz", "--camera", "side"], "camera"),
        (["trajectory.npz", "--width", "0"], "width"),
        (["trajectory.npz", "--fps", "-5"], "fps"),
    ],
)
def test_cli_bad_input_raises_input_error(tmp_path, monkeypatch, argv, message):
    _save_npz(tmp_path)
    monkeypatch.chdir(tmp_path)
    args = _parser().parse_args(["render", *argv, "--vehicle", "remus100"])
    with pytest.raises(InputError, match=message):
        args.func(args)


def test_frame_state_is_interpolated_from_the_record(remus, tmp_path):
    trajectory = north_then_east(1.0)
    trajectory.columns["heading_deg"] = np.linspace(350.0, 370.0, len(trajectory)) % 360.0
    job = prepare_job(remus, {"a": trajectory}, tmp_path / "x.mp4", colors={"a": (1, 1, 1, 1)},
                      camera="chase", width=64, height=48, fps=4, speed=1.0, desired_path=None,
                      show_progress=False)  # fmt: skip
    track = job.tracks[0]
    np.testing.assert_allclose(job.times_s, [0.0, 0.25, 0.5, 0.75, 1.0])
    # Through north (0 deg), not back round through 180 deg.
    np.testing.assert_allclose(np.degrees(track.euler_rad[:, 2]) % 360.0,
                               [350.0, 355.0, 0.0, 5.0, 10.0], atol=1e-9)  # fmt: skip
    np.testing.assert_allclose(track.rudder_rad, np.radians(20.0 * np.sin(2.0 * job.times_s)),
                               atol=0.002)  # fmt: skip
    assert not (tmp_path / "x.mp4").exists()


def test_simplified_trail_stays_within_tolerance():
    angle = np.linspace(0.0, 3 * math.pi, 2000)
    points = np.column_stack([10 * np.cos(angle), 10 * np.sin(angle), 0.1 * angle])
    kept = trails.simplify(points, 0.02)
    assert kept[0] == 0 and kept[-1] == len(points) - 1 and len(kept) < 200
    for i, j in itertools.pairwise(kept):  # every dropped point lies near its chord
        a, b = points[i], points[j]
        s = np.clip((points[i:j] - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
        gap = np.linalg.norm(points[i:j] - a - s[:, None] * (b - a), axis=1)
        assert gap.max() <= 0.02 + 1e-12


def test_cached_trail_geoms_equal_freshly_written_ones(remus, tmp_path):
    """GeomLayer keeps complete trail pieces between frames; no GL context is needed here."""
    job = prepare_job(remus, {"a": north_then_east(4.0)}, tmp_path / "x.mp4",
                      colors={"a": (1, 0, 0, 1)}, camera="top", width=64, height=48, fps=5,
                      speed=1.0, desired_path=[(0, 0), (6, 6)], show_progress=False)  # fmt: skip
    view = views.view_for(job, 0.2, 0.1)
    built = trails.build_trails(job, view, 2.0)
    scene = Scene(job.mjcf_path, [(1, 0, 0, 1)], width=64, height=48,
                  seabed=views.seabed_for(job), fog=Fog(1, 2), zfar_m=50)  # fmt: skip
    done = np.searchsorted(built.static_done_s, job.times_s, side="right")
    option, camera = mujoco.MjvOption(), mujoco.MjvCamera()

    def scene_at(k: int, layer: GeomLayer | None, mjv: mujoco.MjvScene):
        track = job.tracks[0]
        scene.set_vehicle(0, track.position_ned_m[k], track.euler_rad[k], 0.0, 0.0)
        scene.forward()
        mujoco.mjv_updateScene(scene.model, scene.data, option, None, camera,
                               int(mujoco.mjtCatBit.mjCAT_ALL), mjv)  # fmt: skip
        (layer or GeomLayer(mjv, built.static)).draw(
            int(done[k]), markers.frame_geoms(job, view, built, k, 2.0)
        )
        return np.array([np.concatenate([[g.type], g.pos, g.size, np.ravel(g.mat), g.rgba])
                         for g in mjv.geoms[: mjv.ngeom]])  # fmt: skip

    kept = mujoco.MjvScene(scene.model, maxgeom=500)
    layer = GeomLayer(kept, built.static)
    last = len(job.times_s) - 1
    for k in range(last):
        scene_at(k, layer, kept)
    assert done[last] > done[last // 2] > 0
    fresh = scene_at(last, None, mujoco.MjvScene(scene.model, 500))
    np.testing.assert_array_equal(scene_at(last, layer, kept), fresh)


def test_simulate_video_takes_the_camera_and_playback_speed(gl, tmp_path):
    from auvsim.cli import main

    out = tmp_path / "sim"
    assert main(["simulate", "--vehicle", "remus100", "--duration-s", "2", "--rudder-deg", "10",
                 "--out", str(out), "--video", "--video-camera", "top",
                 "--video-speed", "4"]) == 0  # fmt: skip
    video = mediapy.read_video(out / "trajectory.mp4")
    assert video.shape[0] == 16  # 2 s at 4x and 30 frames/s: 0, 4/30, ..., 2 s
    assert (out / "trajectory.csv").is_file()

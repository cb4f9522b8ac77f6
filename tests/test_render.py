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
from auvsim.video import hud, markers, replay, trails, views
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


# ------------------------------------------------------------- video polish (issue 10)


@pytest.mark.parametrize(
    ("deg", "text"),
    [
        (-0.04, "0.0"),  # was "360.0"
        (359.96, "0.0"),  # rounds up to 360, which is north
        (359.94, "359.9"),
        (0.0, "0.0"),
        (-1e-20, "0.0"),  # -1e-20 % 360 is exactly 360.0 in floating point
        (360.0, "0.0"),
        (-90.0, "270.0"),
        (45.06, "45.1"),
        (725.0, "5.0"),
    ],
)
def test_angle_text_is_in_0_to_360_after_rounding(deg, text):
    assert hud.angle_text(deg) == text


def test_angle_text_other_decimals():
    assert hud.angle_text(359.6, decimals=0) == "0"
    assert hud.angle_text(359.4, decimals=0) == "359"
    assert hud.angle_text(-0.004, decimals=2) == "0.00"


def hull_length_m(vehicle) -> float:
    """The hull mesh's longest extent, from its vertices."""
    m = vehicle.model
    mesh = m.mesh("hull").id
    first, count = m.mesh_vertadr[mesh], m.mesh_vertnum[mesh]
    vertices = m.mesh_vert[first : first + count]
    return float(np.max(vertices.max(axis=0) - vertices.min(axis=0)))


def constant_run(heading_deg: float, desired_deg: float, rudder_deg: float) -> Trajectory:
    t = np.linspace(0.0, 1.0, 11)
    zeros = np.zeros_like(t)
    return Trajectory({
        "t_s": t, "x_m": zeros, "y_m": zeros, "z_m": zeros + 5.0, "roll_deg": zeros,
        "pitch_deg": zeros, "heading_deg": zeros + heading_deg, "rudder_deg": zeros + rudder_deg,
        "stern_plane_deg": zeros, "desired_heading_deg": zeros + desired_deg,
        "current_speed_mps": zeros + 0.3, "current_dir_deg": zeros - 315.0,
    }, {})  # fmt: skip


def test_hud_lines_by_hand(remus, tmp_path):
    runs = {"a": constant_run(-0.04, 359.96, -2.26), "bb": constant_run(359.94, -0.04, 7.0)}
    job = prepare_job(remus, runs, tmp_path / "x.mp4", colors={"a": (1, 1, 1), "bb": (1, 1, 1)},
                      camera="top", width=64, height=48, fps=10, speed=2.0, desired_path=None,
                      show_progress=False)  # fmt: skip
    spacing = 1.5 * hull_length_m(remus)  # 1.5 x 1.3327 m
    assert [text for text, _ in hud.text_lines(job, 0)] == [
        "t    0.0 s  x2  current 0.30 m/s to  45.0°",
        "a   heading   0.0°  desired   0.0°  rudder  -2.3°",
        "bb  heading 359.9°  desired   0.0°  rudder  +7.0°",
        f"runs drawn {spacing:.1f} m apart sideways",
    ]
    assert f"{spacing:.1f}" == "2.0"
    one = prepare_job(remus, {"a": runs["a"]}, tmp_path / "x.mp4", colors={"a": (1, 1, 1)},
                      camera="top", width=64, height=48, fps=10, speed=1.0, desired_path=None,
                      show_progress=False)  # fmt: skip
    assert [text for text, _ in hud.text_lines(one, 0)] == [
        "t    0.0 s  current 0.30 m/s to  45.0°",
        "a  heading   0.0°  desired   0.0°  rudder  -2.3°",
    ]  # one run: drawn where it was, so no spacing line


@pytest.mark.parametrize(
    ("heading_deg", "starboard_ne"),
    [(0.0, (0.0, 1.0)), (90.0, (-1.0, 0.0)), (225.0, (0.5**0.5, -(0.5**0.5)))],
)
def test_comparison_runs_are_drawn_side_by_side_not_moved_in_the_record(
    remus, tmp_path, heading_deg, starboard_ne
):
    runs = {name: constant_run(heading_deg, heading_deg, 0.0) for name in "abcd"}
    recorded = {name: {k: v.copy() for k, v in r.columns.items()} for name, r in runs.items()}
    job = prepare_job(remus, runs, tmp_path / "x.mp4", colors=dict.fromkeys(runs, (1, 1, 1)),
                      camera="chase", width=64, height=48, fps=10, speed=1.0, desired_path=None,
                      show_progress=False)  # fmt: skip
    spacing = 1.5 * hull_length_m(remus)
    assert job.spacing_m == pytest.approx(spacing)
    # All four start at (0, 0): drawn at -1.5, -0.5, 0.5 and 1.5 spacings to starboard, in order.
    for track, lane in zip(job.tracks, (-1.5, -0.5, 0.5, 1.5), strict=True):
        expected = np.array([lane * spacing * starboard_ne[0], lane * spacing * starboard_ne[1],
                             5.0])  # fmt: skip
        np.testing.assert_allclose(track.position_ned_m, np.tile(expected, (11, 1)), atol=1e-12)
        np.testing.assert_allclose(track.sample_ned_m, np.tile(expected, (11, 1)), atol=1e-12)
    for name, r in runs.items():  # the records are untouched
        for k, v in recorded[name].items():
            np.testing.assert_array_equal(r.columns[k], v)
    one = prepare_job(remus, {"a": runs["a"]}, tmp_path / "x.mp4", colors={"a": (1, 1, 1)},
                      camera="chase", width=64, height=48, fps=10, speed=1.0, desired_path=None,
                      show_progress=False)  # fmt: skip
    assert one.spacing_m == 0.0
    np.testing.assert_allclose(one.tracks[0].position_ned_m[:, :2], 0.0, atol=0.0)


@pytest.mark.parametrize(
    ("metres_per_px", "max_px", "length_m", "length_px", "label"),
    [
        (0.1, 128, 10.0, 100, "10 m"),  # at most 12.8 m
        (0.05, 128, 5.0, 100, "5 m"),  # at most 6.4 m
        (0.2, 100, 20.0, 100, "20 m"),  # exactly 20 m fits
        (0.013, 100, 1.0, 77, "1 m"),  # at most 1.3 m; 1 / 0.013 = 76.9 px
        (0.004, 128, 0.5, 125, "0.5 m"),  # at most 0.512 m
        (2.9, 100, 200.0, 69, "200 m"),  # at most 290 m; 200 / 2.9 = 68.97 px
    ],
)
def test_scale_bar_takes_the_longest_round_length(metres_per_px, max_px, length_m, length_px,
                                                  label):  # fmt: skip
    bar = hud.scale_bar(metres_per_px, max_px)
    assert (bar.length_m, bar.length_px, bar.label) == (pytest.approx(length_m), length_px, label)


def bright_runs(values: np.ndarray, threshold: float) -> list[tuple[int, int]]:
    """(first, last) index of each run of values above threshold."""
    above = np.concatenate([[False], values > threshold, [False]])
    edges = np.flatnonzero(np.diff(above.astype(int)))
    return [(int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2], strict=True)]


def test_top_view_scale_bar_and_seabed_grid_match_the_image(remus, gl, tmp_path):
    """Measured against a line of known length in the same frame: 30 m of desired path
    east-west at the vehicle's depth gives the image's pixels per metre there, and with it the
    camera's height (45 deg field of view) and the scale at the seabed, 4 m deeper."""
    width, height = 640, 480
    record = north_then_east(1.0)
    for name in ("current_speed_mps", "current_dir_deg", "desired_heading_deg"):
        del record.columns[name]  # nothing else bright in the picture
    path = render_trajectory_video(remus, record, tmp_path / "top.mp4", camera="top",
                                   width=width, height=height, fps=2,
                                   desired_path=[(2.0, -15.0), (2.0, 15.0)])  # fmt: skip
    frame = mediapy.read_video(path)[0].astype(float).mean(axis=2)
    text = TextOverlay(width, height)
    band = frame[text.box_height(2) : height - text.box_height(1)]
    row = int(np.argmax((band > 140).sum(axis=1)))  # the desired path, a horizontal line
    first, last = bright_runs(band[row], 140)[0][0], bright_runs(band[row], 140)[-1][1]
    px_per_m = (last - first + 1) / 30.0

    longest_m = 0.2 * width / px_per_m  # the bar is at most a fifth of the width
    nice = max(s * 10.0**p for s in (1, 2, 5) for p in range(-2, 4) if s * 10.0**p <= longest_m)
    assert 1.2 < longest_m / nice < 1.8, "the geometry should keep the choice unambiguous"
    bar_row = height - text.box_height(1) + text.box_height(1) // 2
    bar_first, bar_last = bright_runs(frame[bar_row], 140)[0]  # the bar, left of its label
    assert bar_first < 20
    assert bar_last - bar_first + 1 == pytest.approx(nice * px_per_m, abs=2.0)

    half_fov = math.tan(math.radians(22.5))
    camera_height_m = height / (2 * half_fov * px_per_m)
    seabed_px_per_m = height / (2 * half_fov * (camera_height_m + 4.0))
    seabed = np.convolve(band[20], np.ones(5) / 5, mode="valid")  # far from line and vehicle
    light = seabed > (seabed.min() + seabed.max()) / 2
    runs = np.diff(np.flatnonzero(np.diff(light.astype(int))))  # squares between two edges
    assert np.median(runs) == pytest.approx(2.0 * seabed_px_per_m, rel=0.1)  # 2 m squares


def test_top_view_frames_the_paths_between_text_box_and_scale_bar(remus, tmp_path):
    """Pinhole projection of every recorded point (camera straight down, 45 deg vertical field
    of view, north up): all fall between the text box and the scale bar's strip."""
    width, height = 640, 480
    job = prepare_job(remus, {"a": north_then_east(8.0)}, tmp_path / "x.mp4",
                      colors={"a": (1, 0, 0, 1)}, camera="top", width=width, height=height,
                      fps=5, speed=1.0, desired_path=None, show_progress=False)  # fmt: skip
    text = TextOverlay(width, height)
    top_px, bottom_px = text.box_height(2), text.box_height(1)  # two lines; one for the bar
    view = views.view_for(job, top_px / height, bottom_px / height)
    north, west, _ = view.lookat_nwu[0]
    px_per_m = height / (2 * view.distance_m[0] * math.tan(math.radians(22.5)))
    assert view.metres_per_px == pytest.approx(1 / px_per_m)
    points = job.tracks[0].sample_ned_m  # at 10 m, the look-at depth
    rows = height / 2 - (points[:, 0] - north) * px_per_m
    cols = width / 2 + (points[:, 1] + west) * px_per_m
    assert rows.min() > top_px and rows.max() < height - bottom_px
    assert cols.min() > 0 and cols.max() < width
    # The north-south extent (12 m) sets the height: 15 % margin shared above and below.
    margin = (height - top_px - bottom_px) - (rows.max() - rows.min())
    assert margin == pytest.approx(0.15 * (rows.max() - rows.min()), rel=1e-6)
    assert rows.min() - top_px == pytest.approx(height - bottom_px - rows.max(), abs=1e-6)


def test_top_view_of_a_large_run_shows_the_seabed(remus, gl, tmp_path):
    """A 186 m x 186 m track puts the top camera about 300 m up. MuJoCo hides what lies beyond
    about 0.7 of the far plane behind the skybox, so a far plane a fixed 100 m beyond the
    camera's height showed only water. The seabed's red is that of its texture (about 0.3 x 255
    lit), the water's deep colour has almost none (WATER_DEEP_RGB)."""
    record = north_then_east(4.0, speed_mps=93.0)
    path = render_trajectory_video(remus, record, tmp_path / "top.mp4", camera="top", width=160,
                                   height=120, fps=1, show_progress=False)  # fmt: skip
    middle = mediapy.read_video(path)[:, 40:80, 40:120].astype(float)
    assert np.all(middle[..., 0].mean(axis=(1, 2)) > 30.0)  # water: about 1


def test_render_off_a_terminal_prints_progress_lines(gl, tmp_path):
    """Off a terminal (a log, CI) `auvsim render` says how far it is, a line every
    AUVSIM_PROGRESS_EVERY_S, as the other long commands do, and a last line at the end."""
    import os
    import subprocess
    import sys

    npz = tmp_path / "trajectory.npz"
    np.savez(npz, **north_then_east(1.0).columns)
    proc = subprocess.run(
        [sys.executable, "-m", "auvsim.cli", "render", str(npz), "--out", str(tmp_path / "v.mp4"),
         "--width", "32", "--height", "24", "--fps", "10", "--vehicle", "remus100"],
        capture_output=True, text=True, env={**os.environ, "AUVSIM_PROGRESS_EVERY_S": "0"},
        timeout=300,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) >= 2 and all(x.startswith("render: ") for x in lines), proc.stderr
    assert lines[-1].startswith("render: 11/11 frames (100 %)")  # 1 s at 10 fps: 11 frames

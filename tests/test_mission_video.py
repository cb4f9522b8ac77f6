"""The 3-D mission figure and the video's mission camera: a 3-D desired path is drawn at its
depths, and the camera frames every track point and path point, with MuJoCo's own camera
geometry (mjv_updateScene) as the oracle."""

import math

import matplotlib.image
import mujoco
import numpy as np
import pytest

from auvsim.errors import InputError
from auvsim.experiments.plots import mission_figure
from auvsim.physics.frames import S3
from auvsim.sim.trajectory import Trajectory
from auvsim.video import trails, views
from auvsim.video.render import prepare_job
from auvsim.video.scene import Scene

RADIUS_M = 20.0


def descending_circle(duration_s: float = 60.0) -> Trajectory:
    """A synthetic record: one clockwise turn of radius 20 m round (0, 20), 10 m deeper."""
    t = np.arange(0.0, duration_s + 1e-9, 0.5)
    phi = 2 * np.pi * t / duration_s
    zeros = np.zeros_like(t)
    columns = {
        "t_s": t, "x_m": RADIUS_M * np.sin(phi), "y_m": RADIUS_M * (1 - np.cos(phi)),
        "z_m": 10.0 + 10.0 * t / duration_s, "roll_deg": zeros, "pitch_deg": zeros - 5.0,
        "heading_deg": np.degrees(phi) % 360.0, "rudder_deg": zeros, "rudder_cmd_deg": zeros,
        "stern_plane_deg": zeros, "desired_heading_deg": np.degrees(phi) % 360.0,
    }  # fmt: skip
    return Trajectory(columns, {"source": "synthetic"})


def waypoints() -> np.ndarray:
    phi = np.linspace(0.0, 2 * np.pi, 9)
    return np.column_stack(
        [RADIUS_M * np.sin(phi), RADIUS_M * (1 - np.cos(phi)), 10.0 + 10.0 * phi / (2 * np.pi)]
    )


def job_for(vehicle, path, width=640, height=480, desired=None):
    return prepare_job(
        vehicle, {"a": descending_circle()}, path, colors={"a": (1, 0, 0, 1)}, camera="mission",
        width=width, height=height, fps=2, speed=1.0,
        desired_path=waypoints() if desired is None else desired, show_progress=False,
    )  # fmt: skip


def test_a_3d_desired_path_is_drawn_at_its_depths(remus, tmp_path):
    job = job_for(remus, tmp_path / "x.mp4")
    np.testing.assert_array_equal(job.desired_depth_m, waypoints()[:, 2])
    built = trails.build_trails(job, views.view_for(job, 0.1, 0.05), 2.0)
    desired = built.static_done_s == -np.inf  # the desired path's pieces come first
    np.testing.assert_allclose(built.static.start[desired], waypoints()[:-1] @ S3)
    np.testing.assert_allclose(built.static.end[desired], waypoints()[1:] @ S3)


def test_a_desired_path_of_four_columns_is_refused(remus, tmp_path):
    with pytest.raises(InputError, match=r"shape \(n, 2\) or \(n, 3\)"):
        job_for(remus, tmp_path / "x.mp4", desired=np.zeros((3, 4)))


@pytest.mark.parametrize(("width", "height"), [(640, 480), (320, 480)])
def test_the_mission_camera_frames_every_point(remus, tmp_path, width, height):
    """Each track and path point projected with the camera MuJoCo builds from the view (its
    position, axes and frustum) falls inside the image, in landscape and in portrait."""
    job = job_for(remus, tmp_path / "x.mp4", width, height)
    view = views.view_for(job, 0.1, 0.05)
    scene = Scene(job.mjcf_path, [(1, 0, 0, 1)], width=width, height=height,
                  seabed=views.seabed_for(job), fog=view.fog, zfar_m=view.zfar_m)  # fmt: skip
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    mjv = mujoco.MjvScene(scene.model, maxgeom=100)
    points = np.vstack([job.tracks[0].sample_ned_m, waypoints()]) @ S3
    for k in (0, len(job.times_s) - 1):  # a fixed camera: the same at the first and last frame
        view.apply(camera, k)
        scene.forward()
        mujoco.mjv_updateScene(scene.model, scene.data, mujoco.MjvOption(), None, camera,
                               int(mujoco.mjtCatBit.mjCAT_ALL), mjv)  # fmt: skip
        eye = mjv.camera[0]
        forward, up = np.array(eye.forward), np.array(eye.up)
        right = np.cross(forward, up)
        v = points - np.array(eye.pos)
        depth = v @ forward
        assert np.all(depth > eye.frustum_near)
        # at the near plane: within [bottom, top] vertically, +- half the width horizontally
        y, x = (v @ up) / depth * eye.frustum_near, (v @ right) / depth * eye.frustum_near
        half_width = (eye.frustum_top - eye.frustum_bottom) / 2 * width / height
        assert y.min() > eye.frustum_bottom and y.max() < eye.frustum_top
        assert np.abs(x - eye.frustum_center).max() < half_width
        # looking down from above, 30 deg
        assert math.degrees(math.asin(-forward[2])) == pytest.approx(30.0, abs=1e-4)


def test_the_mission_figure_is_a_png_of_its_size(tmp_path):
    out = mission_figure(descending_circle(), waypoints(), 3.0, tmp_path / "m.png", "circle")
    image = matplotlib.image.imread(out)
    assert image.shape[:2] == (round(5.5 * 110), 12 * 110)  # figsize x dpi
    assert np.std(image[..., :3]) > 0.05  # not blank

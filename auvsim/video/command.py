"""`auvsim render TRAJECTORY.npz --out video.mp4 ...`: the command line of the replay videos."""

import argparse
import json
from pathlib import Path

from auvsim.errors import InputError
from auvsim.outputs import add_to_result, check_new_file, single_writer
from auvsim.vehicles.catalog import DEFAULT_VEHICLE
from auvsim.video.defaults import DEFAULT_FPS, DEFAULT_HEIGHT_PX, DEFAULT_WIDTH_PX

# The parser is built for every auvsim command; MuJoCo and the renderer load only in cmd_render.


def add_render_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register `auvsim render TRAJECTORY.npz --out video.mp4 ...`."""
    what = "MP4 video of a recorded trajectory (off-screen)"
    p = subparsers.add_parser("render", help=what, description=what)
    p.add_argument("trajectory", type=Path,
                   help="a run's .npz (written by `auvsim simulate` or `auvsim run`)")  # fmt: skip
    p.add_argument(
        "--out",
        type=Path,
        default=None,
        help="video file (.mp4); default: the trajectory's name with .mp4",
    )
    p.add_argument(
        "--camera",
        default="chase",
        help="chase (behind the vehicle), top (north up) or mission (oblique, framing a 3-D "
        "path); default chase",
    )
    p.add_argument("--width", type=int, default=DEFAULT_WIDTH_PX,
                   help=f"pixels, even; default {DEFAULT_WIDTH_PX}")  # fmt: skip
    p.add_argument("--height", type=int, default=DEFAULT_HEIGHT_PX,
                   help=f"pixels, even; default {DEFAULT_HEIGHT_PX}")  # fmt: skip
    p.add_argument("--fps", type=float, default=DEFAULT_FPS,
                   help=f"frames per second; default {DEFAULT_FPS:g}")  # fmt: skip
    p.add_argument("--speed", type=float, default=1.0, help="playback speed; default 1 (real time)")
    p.add_argument("--vehicle", default=None,
                   help="vehicle name or folder; default: the one named in the trajectory's "
                        f"JSON summary beside it, else {DEFAULT_VEHICLE}")  # fmt: skip
    p.add_argument("--force", action="store_true", help="replace an existing video file")
    p.set_defaults(func=cmd_render)
    return p


def cmd_render(a: argparse.Namespace) -> int:
    from auvsim.sim.trajectory import load_npz
    from auvsim.vehicles.vehicle import load_vehicle
    from auvsim.video.replay import render_trajectory_video

    if not a.trajectory.is_file():
        raise InputError(f"trajectory file not found: {a.trajectory}")
    out = a.out if a.out is not None else a.trajectory.with_suffix(".mp4")
    check_new_file(out, a.force)
    trajectory = load_npz(a.trajectory)
    summary = summary_beside(a.trajectory)
    vehicle = load_vehicle(a.vehicle or str(summary.get("vehicle", DEFAULT_VEHICLE)))
    desired_path = recorded_path(a.trajectory)
    with single_writer(out):
        check_new_file(out, a.force)
        render_trajectory_video(vehicle, trajectory, out, camera=a.camera, width=a.width,
                                height=a.height, fps=a.fps, speed=a.speed,
                                desired_path=desired_path)  # fmt: skip
    add_to_result(out)
    print(f"wrote {out}")
    return 0


def summary_beside(npz: Path) -> dict:
    """The JSON summary that a run writes beside its NPZ (its vehicle, a mission's desired
    path), or {} where there is none."""
    try:
        summary = json.loads(npz.with_suffix(".json").read_text())
    except (OSError, ValueError):
        return {}
    return summary if isinstance(summary, dict) else {}


def recorded_path(npz: Path) -> list | None:
    """A path run's desired path from the JSON summary beside its NPZ (None if it has none),
    refused by name where the file's `desired_path_m` is not a path (an edited file)."""
    from auvsim.video.job import desired_path_points

    path = summary_beside(npz).get("desired_path_m")
    desired_path_points(path, f"desired_path_m in {npz.with_suffix('.json')}")
    return path

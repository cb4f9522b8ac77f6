"""Frames per second of the replay videos at 640x480, and where the time goes.

Run: .venv/bin/python benchmarks/bench_render.py [--duration-s 60] [--camera chase top]
     [--vehicle NAME] [--no-comparison]
Not a test: the numbers depend on the machine and on what else runs on it. The runs are
simulated with a proportional heading controller stepping its desired heading every 20 s,
in a 0.3 m/s current; "comparison" puts four such runs (four gains) in one scene. Quality
settings: auvsim.video.scene (no shadows, no multisampling). The target is 30 fps or more, i.e. a
60 s clip at 30 fps rendered in at most 60 s.
"""

import argparse
import math
import resource
import tempfile
import time
from pathlib import Path

import auvsim  # noqa: F401  (sets MUJOCO_GL before MuJoCo is imported)
from auvsim.physics.currents import CurrentSpec
from auvsim.physics.frames import wrap_pi
from auvsim.sim.simulation import Simulation
from auvsim.sim.trajectory import Trajectory
from auvsim.vehicles.vehicle import DEFAULT_VEHICLE, load_vehicle
from auvsim.video.backend import loaded_backend
from auvsim.video.render import CONTROLLER_COLORS, RenderStats, prepare_job, render_job
from auvsim.video.scene import OFFSAMPLES, SHADOWSIZE

WIDTH, HEIGHT, FPS = 640, 480, 30


def run(vehicle, duration_s: float, gain: float) -> Trajectory:
    """A heading-keeping run: desired heading 0, 60, -30, ... deg, a new one every 20 s."""
    desired = {"rad": 0.0}

    def rudder(s) -> float:
        desired["rad"] = math.radians((0, 60, -30)[int(s.time_s // 20) % 3])
        limit = vehicle.spec.rudder.limit_rad
        return max(-limit, min(limit, -gain * wrap_pi(desired["rad"] - s.heading_rad)))

    sim = Simulation(vehicle, CurrentSpec(speed_mps=0.3, direction_deg=60.0))
    return sim.run(
        duration_s,
        rudder,
        extra_signals=lambda: {"desired_heading_deg": math.degrees(desired["rad"])},
    )


def bench(vehicle, runs: dict[str, Trajectory], camera: str, folder: Path) -> None:
    job = prepare_job(
        vehicle, runs, folder / f"{camera}.mp4", colors=CONTROLLER_COLORS, camera=camera,
        width=WIDTH, height=HEIGHT, fps=FPS, speed=1.0, desired_path=None, show_progress=False,
    )  # fmt: skip
    stats = RenderStats()
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    render_job(job, stats)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    ffmpeg_cpu = (after.ru_utime + after.ru_stime) - (children.ru_utime + children.ru_stime)
    clip_s = stats.frames / FPS
    print(f"{camera:6s} {len(runs)} vehicle(s): {stats.frames} frames ({clip_s:.0f} s clip) in "
          f"{wall:.1f} s = {stats.frames / wall:.1f} fps; setup {stats.setup_s:.2f} s, "
          f"render {stats.render_s:.1f} s ({stats.render_s / wall:.0%}), "
          f"encode wait {stats.encode_s:.1f} s ({stats.encode_s / wall:.0%}); "
          f"ffmpeg CPU {ffmpeg_cpu:.1f} s (in parallel)")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration-s", type=float, default=60.0)
    parser.add_argument("--camera", nargs="+", default=["chase", "top"])
    parser.add_argument("--no-comparison", action="store_true", help="skip the 4-vehicle run")
    parser.add_argument("--vehicle", default=DEFAULT_VEHICLE)
    a = parser.parse_args()
    vehicle = load_vehicle(a.vehicle)
    print(f"{vehicle.name}, {WIDTH}x{HEIGHT} at {FPS} fps, GL backend {loaded_backend()}, "
          f"offsamples {OFFSAMPLES}, shadowsize {SHADOWSIZE} (no shadows)")  # fmt: skip
    single = {"pid": run(vehicle, a.duration_s, 1.0)}
    with tempfile.TemporaryDirectory() as folder:
        for camera in a.camera:
            bench(vehicle, single, camera, Path(folder))
        if not a.no_comparison:
            gains = dict(zip(CONTROLLER_COLORS, (0.5, 1.0, 2.0, 4.0), strict=True))
            runs = {name: run(vehicle, a.duration_s, gain) for name, gain in gains.items()}
            for camera in a.camera:
                bench(vehicle, runs, camera, Path(folder))


if __name__ == "__main__":
    main()

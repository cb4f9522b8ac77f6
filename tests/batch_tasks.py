"""Small tasks and a short random scenario for the batch engine's tests (module-level, so
Dask workers import them by name)."""

import os
from pathlib import Path

# lake_15 cut to 12 s: waves and heading noise (the random parts a seed changes), 4 Hz
SHORT_SCENARIO = """
name = "short_lake"
description = "lake_15 cut to 12 s, for the batch tests"
paper = "-"
duration_s = 12.0
speed_mps = 0.5
control_period_s = 0.25
initial_heading_deg = 30.0
tuning_profile = "lake"

[reference]
kind = "steps"
steps = [[0.0, 45.0]]

[waves]
rudder_moment_fraction = 0.12
peak_period_s = 5.0
components = 30
seed = 3

[sensor]
heading_noise_deg = 0.3
seed = 7

[analysis]
kind = "step"
window_s = [0.0, 12.0]
step_time_s = 0.0
start_deg = 30.0
target_deg = 45.0
steady_window_s = [6.0, 12.0]
"""


def short_scenario(folder: Path) -> Path:
    path = folder / "short_lake.toml"
    path.write_text(SHORT_SCENARIO)
    return path


def square(x: int, folder: Path) -> int:
    """Writes one file and notes each call in calls.log beside its folder: the batch's
    folder, as the engine runs each task in a folder of its own (a resumed batch must not call
    it again)."""
    (folder / f"square_{x}.txt").write_text(str(x * x))
    with open(folder.parent / "calls.log", "a") as f:
        f.write(f"{x} {os.getpid()}\n")
    return x * x


def square_or_fail(x: int, folder: Path) -> int:
    if x == 3:
        raise ValueError("three is refused")
    return square(x, folder)


def refuse_input(x: int, folder: Path) -> int:
    """A task stopped by its input, as a scenario refused at its start is."""
    from auvsim.errors import require_range

    return require_range("speed_mps", -x, 0.0, 20.0, low_open=True, unit="m/s")


def square_noted(arg: tuple[int, str], folder: Path) -> int:
    """square, noting each call in the log file given (outside the batch's folder)."""
    x, log = arg
    (folder / f"square_{x}.txt").write_text(str(x * x))
    with open(log, "a") as f:
        f.write(f"{x} {os.getpid()}\n")
    return x * x


def sleep_then_square(x: int, folder: Path) -> int:
    import time

    time.sleep(1.0)
    return x * x


def total(values: list[int], folder: Path) -> int:
    """The sum of a first stage's summaries, noted in calls.log as `total <pid>`."""
    (folder / "total.txt").write_text(str(sum(values)))
    with open(folder.parent / "calls.log", "a") as f:
        f.write(f"total {os.getpid()}\n")
    return sum(values)


# An irregular sea over a hull 1 m down: its top (0.84 m down) breaks the surface under the
# crests of some seeds' waves and not under others' (which do is found by running each alone)
BROACH_SCENARIO = """
name = "broach"
description = "a 6 s heading change 1 m down in a sea whose crests reach the hull on some seeds"
paper = "-"
duration_s = 6.0
speed_mps = 0.5
control_period_s = 0.25
initial_heading_deg = 30.0
depth_m = 1.0
tuning_profile = "lake"

[reference]
kind = "steps"
steps = [[0.0, 45.0]]

[water.sea]
kind = "irregular"
hs_m = 1.25
tp_s = 3.9
gamma = 3.3
direction_deg = 150.0
spreading_s = 10.0
components = 40
seed = 3

[analysis]
kind = "step"
window_s = [0.0, 6.0]
step_time_s = 0.0
start_deg = 30.0
target_deg = 45.0
"""


def broach_scenario(folder: Path) -> Path:
    path = folder / "broach.toml"
    path.write_text(BROACH_SCENARIO)
    return path

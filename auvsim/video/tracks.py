"""The records of a video, checked and sampled at the frame times, as the vehicles are drawn.

A record's columns are checked (InputError names the run and the column), then interpolated at
each video frame. In a comparison the runs usually start from one state, so each is drawn
shifted sideways by a constant offset (lateral_offsets): the shift is applied to the positions
drawn here, never to the record.
"""

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from auvsim.errors import InputError
from auvsim.sim.trajectory import Trajectory
from auvsim.video.colors import RGBA

REQUIRED_COLUMNS = (
    "t_s", "x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "heading_deg",
    "rudder_deg", "stern_plane_deg",
)  # fmt: skip
OPTIONAL_COLUMNS = ("desired_heading_deg", "current_speed_mps", "current_dir_deg")


@dataclass(frozen=True)
class Track:
    """One vehicle's record: its samples, and its state at each video frame, as drawn."""

    label: str
    rgba: RGBA
    offset_ned_m: np.ndarray  # (3,) the drawn positions are the recorded ones plus this
    sample_t_s: np.ndarray  # (m,) the record's own times
    sample_ned_m: np.ndarray  # (m, 3) drawn positions at those times (for the trail)
    position_ned_m: np.ndarray  # (n, 3) drawn positions at the frame times
    euler_rad: np.ndarray  # (n, 3) roll, pitch, heading (unwrapped)
    rudder_rad: np.ndarray  # (n,)
    stern_plane_rad: np.ndarray  # (n,)
    desired_heading_rad: np.ndarray | None  # (n,), NaN where the record has none


def checked_columns(label: str, trajectory: Trajectory) -> dict[str, np.ndarray]:
    """The columns a video reads, as float arrays; InputError names the run and the column."""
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
    for name in OPTIONAL_COLUMNS:
        if name in cols and np.shape(cols[name]) == t.shape:
            out[name] = np.asarray(cols[name], dtype=float)
    return out


def lateral_offsets(columns: list[dict[str, np.ndarray]], spacing_m: float) -> list[np.ndarray]:
    """Where each run is drawn relative to its record: side by side, spacing_m apart, across
    the runs' mean starting heading, in the given order from port to starboard, centred on
    the record (offsets sum to zero). One run: no offset."""
    first = np.radians([c["heading_deg"][0] for c in columns])
    heading = math.atan2(np.sin(first).mean(), np.cos(first).mean())
    starboard = np.array([-math.sin(heading), math.cos(heading), 0.0])  # (north, east, down)
    middle = (len(columns) - 1) / 2
    return [(i - middle) * spacing_m * starboard for i in range(len(columns))]


def sample_track(
    label: str, rgba: RGBA, c: dict[str, np.ndarray], times: np.ndarray, offset_ned_m: np.ndarray
) -> Track:
    """The record c (checked_columns) at the frame times, drawn offset_ned_m from where it was."""
    t = c["t_s"]

    def lerp(v: np.ndarray) -> np.ndarray:
        return np.interp(times, t, v)

    ned = np.column_stack([c["x_m"], c["y_m"], c["z_m"]]) + offset_ned_m  # a new array
    # Unwrapped so that 359 -> 1 deg interpolates through 0, not back through 180.
    euler = [lerp(np.unwrap(np.radians(c[k]))) for k in ("roll_deg", "pitch_deg", "heading_deg")]
    desired = None
    if "desired_heading_deg" in c:
        # A set point: held from its sample to the next, never interpolated.
        held = np.clip(np.searchsorted(t, times, side="right") - 1, 0, len(t) - 1)
        desired = np.radians(c["desired_heading_deg"][held])
    return Track(
        label=label, rgba=rgba, offset_ned_m=np.array(offset_ned_m, dtype=float),
        sample_t_s=t, sample_ned_m=ned,
        position_ned_m=np.column_stack([lerp(ned[:, i]) for i in range(3)]),
        euler_rad=np.column_stack(euler),
        rudder_rad=lerp(np.radians(c["rudder_deg"])),
        stern_plane_rad=lerp(np.radians(c["stern_plane_deg"])),
        desired_heading_rad=desired,
    )  # fmt: skip


def sample_current(
    columns: Iterable[dict[str, np.ndarray]], times: np.ndarray
) -> np.ndarray | None:
    """The water velocity (north, east) at the frame times, from the first record with one."""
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

"""Figures equivalent to the paper's, and of one run (matplotlib, Agg backend)."""

import os
import tempfile
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from auvsim.errors import AuvsimError
from auvsim.experiments.autopilot import rudder_sign, turn_side
from auvsim.experiments.metrics import path_errors, waypoint_arrivals
from auvsim.experiments.paper_plan import LABELS
from auvsim.experiments.runner import unwrapped_desired_deg
from auvsim.outputs import AUTHOR_MARK, publish
from auvsim.sim.trajectory import Trajectory
from auvsim.vehicles.catalog import available_vehicles
from auvsim.vehicles.vehicle import load_vehicle
from auvsim.video.command import summary_beside
from auvsim.video.job import desired_path_points

# The paper's colours: blue PID, red MFAC, green ADRC+MFAC, pink fuzzy (and grey for ADRC).
COLORS = {
    "pid": "tab:blue",
    "mfac": "tab:red",
    "adrc": "tab:gray",
    "adrc-mfac": "tab:green",
    "fuzzy-adrc-mfac": "tab:pink",
}
# Line styles (and a marker) as well as colours, so the curves stay apart in grey print and
# where they overlap.
STYLES = {
    "pid": {"ls": "-"},
    "mfac": {"ls": "--"},
    "adrc": {"ls": ":"},
    "adrc-mfac": {"ls": "-."},
    "fuzzy-adrc-mfac": {"ls": "-", "marker": "o", "markevery": 0.05, "ms": 3},
}


def rudder_label(rudder_sign: int | None) -> str:
    """The rudder axis' label, with the side a positive angle turns the bow to from the
    vehicle's rudder_sign (auvsim.experiments.autopilot; None: the vehicle is not known)."""
    if rudder_sign is None:
        return "rudder (deg)"
    return f"rudder (deg; + turns to {turn_side(rudder_sign)})"


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _window_limits(series: list[tuple[np.ndarray, np.ndarray]], window_s) -> tuple[float, float]:
    """y-limits of the samples in the time window [start, end), padded by 5 % (at least 0.5):
    a window ending at the next step does not take that step in."""
    inside = [y[(t >= window_s[0]) & (t < window_s[1])] for t, y in series]
    values = np.concatenate([v for v in inside if len(v)] or [np.zeros(1)])
    low, high = float(np.min(values)), float(np.max(values))
    pad = max(0.05 * (high - low), 0.5)
    return low - pad, high + pad


def heading_axes(
    runs: dict[str, Trajectory],
    title: str,
    window_s: tuple[float, float] | None = None,
    error_panel: bool = False,
    rudder_sign: int | None = None,
):
    """Heading against time per controller with the desired heading, the tracking error (if
    asked) and the rudder below, labelled with the side a positive angle turns to where the
    vehicle's rudder_sign is given; a window scales the heading axis to what it shows."""
    ratios = [3, 1.4, 1.4] if error_panel else [3, 1.4]
    fig, axes = plt.subplots(
        len(ratios), 1, figsize=(8, 2.2 * len(ratios) + 1.6), sharex=True,
        gridspec_kw={"height_ratios": ratios},
    )
    ax, axr = axes[0], axes[-1]
    first = next(iter(runs.values()))
    t = first["t_s"]
    desired = unwrapped_desired_deg(first)
    ax.plot(t, desired, "k--", lw=1.2, label="desired")
    series = [(t, desired)]
    for name, traj in runs.items():
        style = {"color": COLORS[name], **STYLES[name]}
        heading = traj["heading_unwrapped_deg"]
        ax.plot(traj["t_s"], heading, lw=1.2, label=LABELS[name], **style)
        series.append((traj["t_s"], heading))
        if error_panel:
            error = unwrapped_desired_deg(traj) - heading
            axes[1].plot(traj["t_s"], error, lw=0.9, **style)
        axr.plot(traj["t_s"], traj["rudder_deg"], lw=0.9, **style)
    if window_s is not None:
        ax.set_xlim(*window_s)
        ax.set_ylim(*_window_limits(series, window_s))
    ax.set_ylabel("heading (deg)")
    if error_panel:
        axes[1].set_ylabel("error (deg)")
        axes[1].axhline(0.0, color="k", lw=0.5)
    axr.set_ylabel(rudder_label(rudder_sign))
    axr.set_xlabel("time (s)")
    ax.set_title(title)
    ax.legend(fontsize=8, ncol=3)
    for a in axes:
        a.grid(alpha=0.3)
    return fig


def heading_figure(
    runs: dict[str, Trajectory],
    path: Path,
    title: str,
    window_s: tuple[float, float] | None = None,
    error_panel: bool = False,
    rudder_sign: int | None = None,
) -> Path:
    """heading_axes saved as a PNG."""
    return _save(heading_axes(runs, title, window_s, error_panel, rudder_sign), path)


def td_figure(traj: Trajectory, path: Path) -> Path:
    """The paper's Fig. 6: the desired heading tracked by the TD (v1)."""
    fig, ax = plt.subplots(figsize=(7, 4))
    t = traj["t_s"]
    ax.plot(t, traj["desired_heading_deg"], "k--", label="desired heading")
    ax.plot(t, np.degrees(traj["ctrl_v1_rad"]), color="tab:green", label="TD output v1")
    ax.set_xlim(0, 40)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("heading (deg)")
    ax.set_title("Desired heading tracked by the TD (cf. paper Fig. 6)")
    ax.legend()
    ax.grid(alpha=0.3)
    return _save(fig, path)


def eso_figure(traj: Trajectory, b0: float, rudder_sign: int, path: Path) -> Path:
    """The paper's Fig. 7: the ESO's estimate z3 of the total disturbance against the true one,
    f = psi_ddot - b0 u with u = rudder_sign * applied rudder (psi_ddot from the recorded r)."""
    t = traj["t_s"]
    r = np.radians(traj["r_dps"])
    f_true = np.gradient(r, t) - b0 * rudder_sign * np.radians(traj["rudder_deg"])
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(t, np.degrees(f_true), color="k", lw=1, label="true total disturbance")
    z3 = np.degrees(traj["ctrl_z3_rad_s2"])
    ax.plot(t, z3, color="tab:green", lw=1.2, label="ESO estimate z3")
    ax.set_xlim(0, 60)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("disturbance (deg/s^2)")
    ax.set_title("Disturbance estimated by the ESO (cf. paper Fig. 7)")
    ax.legend()
    ax.grid(alpha=0.3)
    return _save(fig, path)


def path_figure(
    runs: dict[str, Trajectory],
    waypoints: np.ndarray,
    path: Path,
    title: str = "Right-angle path tracking (cf. paper Figs. 35-36)",
    labels: dict[str, str] = LABELS,
    colors: dict[str, str] = COLORS,
) -> Path:
    """x-y paths against the desired one (east right, north up); runs keyed as labels and
    colors are (by default the controllers, as the paper's Figs. 35-36)."""
    fig, ax = plt.subplots(figsize=(6, 6))
    ax.plot(waypoints[:, 1], waypoints[:, 0], "k--", lw=1.2, label="desired path")
    for name, traj in runs.items():
        ax.plot(traj["y_m"], traj["x_m"], color=colors[name], lw=1.2, label=labels[name])
    ax.set_aspect("equal")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_title(title)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def cross_track_figure(
    runs: dict[str, Trajectory],
    labels: dict[str, str],
    colors: dict[str, str],
    predicted_offset_m: float,
    path: Path,
    title: str,
) -> Path:
    """Cross-track error against time, with the steady offset plain LOS is predicted to keep."""
    fig, ax = plt.subplots(figsize=(8, 3.5))
    for name, traj in runs.items():
        ax.plot(traj["t_s"], traj["cross_track_m"], color=colors[name], lw=1.0, label=labels[name])
    ax.axhline(predicted_offset_m, color="k", ls="--", lw=1.0, label="LOS offset, theory")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("cross-track error (m, + starboard)")
    ax.set_title(title)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, path)


# A 3-D view with depth to the same scale as the horizontal makes most missions look flat
# (20 m of depth change over a 300 m survey): the depth axis is stretched to at least this
# fraction of the horizontal extent, and the axis label says by how much.
MIN_DEPTH_ASPECT = 0.25


def mission_figure(
    traj: Trajectory, waypoints_ned_m: "np.ndarray | Sequence[Sequence[float]]",
    reach_radius_m: float, path: Path,
    title: str = "",
) -> Path:
    """A 3-D mission: the track against the path in 3-D (north, east, depth down), and the
    cross-track and vertical-track errors against the nearest point of the path over time
    (auvsim.experiments.metrics.path_errors, as the run's metrics), both up to the arrival at
    the last waypoint if it was reached (after it the vehicle runs on past the path's end)."""
    w = np.asarray(waypoints_ned_m, dtype=float)
    t = traj["t_s"]
    track = np.column_stack([traj["x_m"], traj["y_m"], traj["z_m"]])
    arrivals, _ = waypoint_arrivals(t, track, w, reach_radius_m)
    done = bool(np.isfinite(arrivals[-1]))
    if done:
        shown = t <= arrivals[-1] + 1e-9
        t, track = t[shown], track[shown]
    fig = plt.figure(figsize=(12, 5.5))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    ax.plot(w[:, 1], w[:, 0], w[:, 2], "k--", lw=1.0, label="path")
    ax.scatter(w[:, 1], w[:, 0], w[:, 2], color="k", s=8, label="waypoints")
    ax.plot(track[:, 1], track[:, 0], track[:, 2], color="tab:blue", lw=1.2, label="vehicle")
    ax.scatter(*track[0, [1, 0, 2]], color="tab:green", s=20, label="start")
    both = np.vstack([w, track])
    extent = np.maximum(np.ptp(both, axis=0), 1.0)  # north, east, depth
    horizontal = max(extent[0], extent[1])
    stretch = max(1.0, MIN_DEPTH_ASPECT * horizontal / extent[2])
    ax.set_box_aspect((extent[1], extent[0], extent[2] * stretch))
    depth_label = "depth (m)" if stretch == 1.0 else f"depth (m, stretched x{stretch:.3g})"
    ax.set(xlabel="east (m)", ylabel="north (m)", zlabel=depth_label)
    ax.invert_zaxis()  # down is down
    ax.legend(fontsize=8, loc="upper left")
    errors = fig.add_subplot(1, 2, 2)
    cross, vertical, _ = path_errors(track, w)
    errors.plot(t, cross, lw=1.0, label="cross-track (m, + starboard)")
    errors.plot(t, vertical, lw=1.0, label="vertical-track (m, + below)")
    errors.axhline(0.0, color="k", lw=0.5)
    errors.set(xlabel="time (s)", ylabel="error from the nearest point of the path (m)")
    reached = np.count_nonzero(np.isfinite(arrivals))
    errors.set_title(
        f"last waypoint reached at {arrivals[-1]:.1f} s" if done
        else f"{reached} of {len(arrivals)} waypoints reached", fontsize=9,
    )  # fmt: skip
    errors.grid(alpha=0.3)
    errors.legend(fontsize=8)
    fig.suptitle(title)
    return _save(fig, path)


PLOT_FORMATS = (".png", ".svg", ".pdf")
COMMAND_COLOR = "tab:red"  # the commanded rudder of `auvsim plot`
RUN_FIGURE_COLUMNS = (
    "t_s", "heading_unwrapped_deg", "rudder_deg", "rudder_cmd_deg", "x_m", "y_m", "z_m",
    "pitch_deg",
)  # fmt: skip


def recorded_rudder_sign(npz: Path) -> int | None:
    """The rudder_sign of the vehicle the run was made with, per the JSON summary beside its
    NPZ: loaded from the folder the run recorded (a user's own folder may bear a shipped
    vehicle's name and another rudder sign); by name only for a run that recorded no folder
    (written before it was recorded) and names a shipped vehicle. None where there is no
    summary, the recorded folder is gone, or the name is no shipped vehicle's."""
    summary = summary_beside(npz)
    folder, name = summary.get("vehicle_folder"), summary.get("vehicle")
    if folder is not None:
        if not (isinstance(folder, str) and Path(folder).is_dir()):
            return None
        try:
            return rudder_sign(load_vehicle(folder))
        except AuvsimError:  # no longer a vehicle folder (edited since the run)
            return None
    if not isinstance(name, str) or name not in available_vehicles():
        return None
    return rudder_sign(load_vehicle(name))


def run_figure(
    traj: Trajectory,
    path: Path,
    title: str = "",
    desired_path: Sequence | None = None,
    rudder_sign: int | None = None,
) -> Path:
    """One run at a glance: heading (and the desired heading if recorded), rudder (labelled
    with the side a positive angle turns to, if the vehicle's rudder_sign is given), the track
    north-up (and a path run's desired path, (north, east[, depth]) points), depth and pitch.
    The format follows the file's suffix (PNG, SVG or PDF); the file appears whole or not at
    all."""
    # The track has a column of its own beside the three time series, and keeps its equal
    # scale by widening its limits, not by shrinking its box: in a quarter of the figure a
    # long straight run was drawn in a sliver a few pixels wide.
    fig, axes = plt.subplot_mosaic(
        [["heading", "track"], ["rudder", "track"], ["depth", "track"]],
        figsize=(13, 8), width_ratios=(1.2, 1.0),
    )  # fmt: skip
    ah, ar, ad, at = (axes[k] for k in ("heading", "rudder", "depth", "track"))
    t = traj["t_s"]
    ah.plot(t, traj["heading_unwrapped_deg"], lw=1.2, label="heading")
    if "desired_heading_deg" in traj.columns:
        ah.plot(t, unwrapped_desired_deg(traj), "k--", lw=1.0, label="desired")
    ah.set(ylabel="heading, unwrapped (deg)", xlabel="time (s)")
    # the command dashed, in a colour of its own and on top: where the servo keeps up the two
    # coincide, and a command drawn under (or dotted like) the applied rudder vanished
    ar.plot(t, traj["rudder_deg"], lw=1.8, color="tab:blue", alpha=0.7, label="applied rudder")
    ar.plot(t, traj["rudder_cmd_deg"], lw=1.1, ls="--", color=COMMAND_COLOR, zorder=3,
            label="commanded")  # fmt: skip
    ar.set(ylabel=rudder_label(rudder_sign), xlabel="time (s)")
    at.plot(traj["y_m"], traj["x_m"], lw=1.2, label="track")
    if desired_path is not None:  # a path run's waypoints (north, east[, depth]) from its JSON
        north_east, _ = desired_path_points(desired_path)
        at.plot(north_east[:, 1], north_east[:, 0], "k--o", lw=1.0, ms=4, label="desired path")
    at.plot(traj["y_m"][:1], traj["x_m"][:1], "go", label="start")
    at.plot(traj["y_m"][-1:], traj["x_m"][-1:], "rs", label="end")
    at.set(xlabel="east (m)", ylabel="north (m)")
    at.set_aspect("equal", adjustable="datalim")
    ad.plot(t, traj["z_m"], lw=1.2, color="tab:brown", label="depth")
    ad.invert_yaxis()
    ad.set(ylabel="depth (m)", xlabel="time (s)")
    ap = ad.twinx()
    ap.plot(t, traj["pitch_deg"], lw=0.8, color="tab:purple", label="pitch")
    ap.set_ylabel("pitch (deg)")
    # a depth held to a few mm would read as an offset ("+1e1") over ticks of 0.001 m
    ad.ticklabel_format(axis="y", useOffset=False)
    ap.ticklabel_format(axis="y", useOffset=False)
    for ax in (ah, at, ar):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    ad.grid(alpha=0.3)
    lines = ad.get_lines() + ap.get_lines()  # depth and pitch share one legend
    ad.legend(lines, [x.get_label() for x in lines], fontsize=8, loc="best")
    fig.suptitle(title)
    fig.tight_layout()
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=110, metadata={"Creator": AUTHOR_MARK})  # --force may replace it
        publish(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    finally:
        plt.close(fig)
    return path

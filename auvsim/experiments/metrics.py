"""Performance indices: the paper's RMS, RMSE, MAE (Eqs. 56-58) and step-response metrics.

The paper does not define overshoot, rising time, adjusting time or steady-state error; these
definitions are used for every controller alike (docs/experiments.md):
- overshoot: the largest excursion beyond the target in the direction of the step (deg, >= 0);
- rising time: from the first crossing of 10 % to the first crossing of 90 % of the step (s);
- adjusting time: from the step to the last entry into the band target +- 2 % of the step
  size, or +- band_deg if given (s);
- steady-state error: mean |error| over a final window (deg).
Headings are angles: the step is the short way round (wrap(target - start), so 350 -> 10 deg is
a 20 deg step) and every error is wrapped to (-180, 180] deg, so a heading recorded wrapped or
unwrapped gives the same metrics.
"""

import math

import numpy as np


def mean(x: np.ndarray) -> float:
    """The mean; NaN for no samples (a window the run does not reach, e.g. a scenario cut
    shorter than its analysis windows), stated here rather than by numpy's RuntimeWarning."""
    x = np.asarray(x, dtype=float)
    return float(np.mean(x)) if x.size else math.nan


def wrap_deg(x: "np.ndarray | float") -> "np.ndarray | float":
    """Angle(s) in deg wrapped to [-180, 180)."""
    return (np.asarray(x, dtype=float) + 180.0) % 360.0 - 180.0


def rms(y: np.ndarray) -> float:
    """Eq. 56: sqrt(mean(y^2))."""
    y = np.asarray(y, dtype=float)
    return math.sqrt(mean(y**2))


def rmse(desired: np.ndarray, actual: np.ndarray) -> float:
    """Eq. 57."""
    return rms(np.asarray(desired) - np.asarray(actual))


def mae(desired: np.ndarray, actual: np.ndarray) -> float:
    """Eq. 58."""
    return mean(np.abs(np.asarray(desired) - np.asarray(actual)))


def step_metrics(
    t: np.ndarray,
    y: np.ndarray,
    start_value: float,
    target: float,
    step_time_s: float,
    final_window_s: float = 5.0,
    band_fraction: float = 0.02,
    band_deg: float | None = None,
) -> dict[str, float]:
    """Overshoot, rising time, adjusting time and steady-state error of one step response."""
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    size = float(wrap_deg(target - start_value))
    if size == 0:
        raise ValueError("step_metrics: the step has zero size")
    after = t >= step_time_s
    error = wrap_deg(target - y)  # short-way error to the target, deg
    ta, progress = t[after] - step_time_s, 1.0 - error[after] / size
    overshoot = max(0.0, float(np.max(progress)) - 1.0) * abs(size)

    def first_crossing(level: float) -> float:
        idx = np.nonzero(progress >= level)[0]
        if len(idx) == 0:
            return float("nan")
        i = idx[0]
        if i == 0:
            return float(ta[0])
        # linear interpolation between the samples around the crossing
        f = (level - progress[i - 1]) / (progress[i] - progress[i - 1])
        return float(ta[i - 1] + f * (ta[i] - ta[i - 1]))

    rising = first_crossing(0.9) - first_crossing(0.1)
    band = band_deg if band_deg is not None else band_fraction * abs(size)
    outside = np.nonzero(np.abs(error[after]) > band)[0]
    if len(outside) == 0:
        adjusting = 0.0
    elif outside[-1] == len(ta) - 1:
        adjusting = float("nan")  # never settles within the record
    else:
        adjusting = float(ta[outside[-1] + 1])
    final = t >= t[-1] - final_window_s
    sse = float(np.mean(np.abs(error[final])))
    return {
        "overshoot_deg": overshoot,
        "rising_time_s": rising,
        "adjusting_time_s": adjusting,
        "sse_deg": sse,
    }


def path_errors(
    positions_ned_m: np.ndarray, waypoints_ned_m: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each position's offset from the nearest point of the 3-D polyline through the waypoints,
    as the cross-track error (horizontal, + to starboard of that leg), the vertical-track error
    (in the leg's vertical plane, perpendicular to it, + below) and the depth error (+ deeper);
    all in m. The nearest point is found in 3-D, so the turns of a helix, which share one
    horizontal circle, are told apart by their depth."""
    p = np.asarray(positions_ned_m, dtype=float)[:, None, :]  # (n, 1, 3)
    w = np.asarray(waypoints_ned_m, dtype=float)
    a, d = w[:-1], np.diff(w, axis=0)  # (legs, 3)
    along = np.clip(np.sum((p - a) * d, axis=2) / np.sum(d * d, axis=1), 0.0, 1.0)
    offsets = p - (a + along[..., None] * d)  # (n, legs, 3)
    nearest = np.argmin(np.sum(offsets**2, axis=2), axis=1)
    r = offsets[np.arange(len(nearest)), nearest]
    pi_h = np.arctan2(d[:, 1], d[:, 0])[nearest]
    pi_v = -np.arctan2(d[:, 2], np.hypot(d[:, 0], d[:, 1]))[nearest]
    cross = -np.sin(pi_h) * r[:, 0] + np.cos(pi_h) * r[:, 1]
    vertical = np.sin(pi_v) * (np.cos(pi_h) * r[:, 0] + np.sin(pi_h) * r[:, 1])
    vertical += np.cos(pi_v) * r[:, 2]
    return cross, vertical, r[:, 2]


def waypoint_arrivals(
    t: np.ndarray, positions_ned_m: np.ndarray, waypoints_ned_m: np.ndarray, radius_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """For waypoints 1, 2, ... (0 is the start): when each was first reached, in order (within
    radius_m of it after the previous one was reached; NaN if not), and the closest the
    vehicle came to it (m)."""
    p, w = np.asarray(positions_ned_m, dtype=float), np.asarray(waypoints_ned_m, dtype=float)
    times, closest = np.full(len(w) - 1, np.nan), np.empty(len(w) - 1)
    start: int | None = 0  # the sample the previous waypoint was reached at; None: never
    for k, target in enumerate(w[1:]):
        distance = np.linalg.norm(p - target, axis=1)
        closest[k] = distance.min()
        if start is None:
            continue
        inside = np.nonzero(distance[start:] <= radius_m)[0]
        start = start + int(inside[0]) if len(inside) else None
        if start is not None:
            times[k] = t[start]
    return times, closest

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

import numpy as np


def wrap_deg(x: "np.ndarray | float") -> "np.ndarray | float":
    """Angle(s) in deg wrapped to [-180, 180)."""
    return (np.asarray(x, dtype=float) + 180.0) % 360.0 - 180.0


def rms(y: np.ndarray) -> float:
    """Eq. 56: sqrt(mean(y^2))."""
    y = np.asarray(y, dtype=float)
    return float(np.sqrt(np.mean(y**2)))


def rmse(desired: np.ndarray, actual: np.ndarray) -> float:
    """Eq. 57."""
    return rms(np.asarray(desired) - np.asarray(actual))


def mae(desired: np.ndarray, actual: np.ndarray) -> float:
    """Eq. 58."""
    return float(np.mean(np.abs(np.asarray(desired) - np.asarray(actual))))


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

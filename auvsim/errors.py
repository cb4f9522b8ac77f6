"""Errors that the command line turns into a clear message and a non-zero exit."""

import math
import numbers


class AuvsimError(Exception):
    """Base class of every error auvsim reports to a user."""


class InputError(AuvsimError, ValueError):
    """A user-supplied value is missing, malformed or outside its allowed range."""


class SimulationDiverged(AuvsimError, RuntimeError):
    """The simulation state became non-finite or physically absurd, or (stopped) the hull
    left the water the model holds for: through its bottom or its surface. `stopped` tells
    the two apart (a batch records a stop as a result, a divergence as a failure); `reason`
    is why, without the state."""

    def __init__(self, time_s: float, reason: str, state: dict[str, float],
                 stopped: bool = False):  # fmt: skip
        self.time_s = time_s
        self.reason = reason
        self.state = state
        self.stopped = stopped
        shown = ", ".join(f"{k}={v + 0.0:.4g}" for k, v in state.items())  # + 0.0: no "-0"
        what = "stopped" if stopped else "diverged"
        super().__init__(f"simulation {what} at t = {time_s:.3f} s: {reason} (state: {shown})")


def require_finite(name: str, value: float) -> float:
    """Return value as float, or raise naming the field if it is not a finite number (a
    string or a bool is not one: "0.5" is refused, not parsed)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InputError(f"{name} must be a finite number, got {value!r}")
    try:
        x = float(value)
    except OverflowError:  # an int beyond float
        raise InputError(f"{name} must be a finite number, got {value!r}") from None
    if not math.isfinite(x):
        raise InputError(f"{name} must be a finite number, got {value!r}")
    return x


def require_range(
    name: str,
    value: float,
    low: float | None = None,
    high: float | None = None,
    *,
    low_open: bool = False,
    high_open: bool = False,
    unit: str = "",
) -> float:
    """Check low <= value <= high (open ends where asked); the error states the range."""
    x = require_finite(name, value)
    too_low = low is not None and (x <= low if low_open else x < low)
    too_high = high is not None and (x >= high if high_open else x > high)
    if too_low or too_high:
        left = "(" if low_open else "["
        right = ")" if high_open else "]"
        lo = "-inf" if low is None else f"{low:g}"
        hi = "inf" if high is None else f"{high:g}"
        suffix = f" {unit}" if unit else ""
        raise InputError(f"{name} must be in {left}{lo}, {hi}{right}{suffix}, got {value!r}")
    return x

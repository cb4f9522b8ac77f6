"""Desired headings: step schedules, the tracking profile, and line-of-sight path guidance."""

import itertools
import math
from dataclasses import dataclass

import numpy as np

from auvsim.errors import InputError
from auvsim.physics.frames import wrap_pi


@dataclass(frozen=True)
class StepProfile:
    """Piecewise-constant desired heading: steps[i] = (time_s, heading_deg), times increasing."""

    steps: tuple[tuple[float, float], ...]

    def __post_init__(self) -> None:
        if not self.steps:
            raise InputError("reference steps must not be empty")
        times = [t for t, _ in self.steps]
        if any(b <= a for a, b in itertools.pairwise(times)):
            raise InputError(f"reference steps: times must increase, got {times}")

    def heading_deg(self, t: float) -> float:
        value = self.steps[0][1]
        for time_s, heading in self.steps:
            if t >= time_s:
                value = heading
        return value


@dataclass(frozen=True)
class SineProfile:
    """psi_d(t) = offset + amplitude sin(2 pi (t - start) / period) after start, offset before.

    The paper's tracking runs (Tables 4-6) give only the RMS of the desired heading, 6.2204 deg;
    a sine of amplitude 6.2204 * sqrt(2) = 8.7969 deg has that RMS over whole periods.
    """

    amplitude_deg: float
    period_s: float
    offset_deg: float = 0.0
    start_s: float = 0.0

    def __post_init__(self) -> None:
        if not self.period_s > 0:
            raise InputError(f"reference period_s must be > 0, got {self.period_s}")

    def heading_deg(self, t: float) -> float:
        if t < self.start_s:
            return self.offset_deg
        return self.offset_deg + self.amplitude_deg * math.sin(
            2.0 * math.pi * (t - self.start_s) / self.period_s
        )


def los_steady_offset_m(lookahead_m: float, cross_current_mps: float, speed_mps: float) -> float:
    """The cross-track error plain LOS settles at on a straight leg with a current component
    cross_current_mps across it (positive toward starboard): lookahead tan(asin(V / U))."""
    ratio = cross_current_mps / speed_mps
    if not abs(ratio) < 1.0:
        raise InputError(
            f"a cross current of {cross_current_mps} m/s cannot be held at {speed_mps} m/s"
        )
    return lookahead_m * math.tan(math.asin(ratio))


def active_leg(
    waypoints: np.ndarray, leg: int, north_m: float, east_m: float, acceptance_m: float
) -> int:
    """The leg to follow from `leg` on: the next one once the along-track distance, measured
    on the horizontal projection of the leg, passes the leg's end minus acceptance_m (the
    last leg is never left)."""
    while leg < len(waypoints) - 2:
        a, b = waypoints[leg], waypoints[leg + 1]
        dn, de = float(b[0] - a[0]), float(b[1] - a[1])
        length = math.hypot(dn, de)
        along = ((north_m - a[0]) * dn + (east_m - a[1]) * de) / length
        if along < length - acceptance_m:
            break
        leg += 1
    return leg


def integral_los_step(
    error_m: float, integral_s: float, lookahead_m: float, gain_mps: float, dt_s: float
) -> float:
    """One explicit step of integral LOS's state y, dy/dt = lookahead e / (lookahead^2 +
    (e + sigma y)^2) (Borhaug, Pavlov and Pettersen 2008), with this sample's error."""
    shifted = error_m + gain_mps * integral_s
    return integral_s + dt_s * lookahead_m * error_m / (lookahead_m**2 + shifted**2)


class LineOfSight:
    """Lookahead-based line-of-sight guidance along straight legs between waypoints (Fossen
    2011, ch. 10): psi_d = leg direction + atan(-e / lookahead), e the cross-track error
    (positive to starboard of the leg). The leg switches when the along-track distance
    passes the leg's end minus the acceptance distance.

    A current across the leg leaves plain LOS a steady offset: holding the leg needs a crab
    angle asin(V_cross / U), which LOS only makes from the error itself, so
    e_ss = lookahead tan(asin(V_cross / U)). With integral_gain_mps = sigma > 0 it is integral
    LOS (Borhaug, Pavlov and Pettersen, "Integral LOS control for path following of
    underactuated marine surface vessels in the presence of constant ocean currents", IEEE CDC
    2008): psi_d = leg direction - atan((e + sigma y) / lookahead) with
    dy/dt = lookahead e / (lookahead^2 + (e + sigma y)^2), so the integral state carries the
    crab angle and e goes to zero. Linearised with perfect heading control, the cross-track
    loop is s^2 + (U/lookahead) s + U sigma / lookahead^2: critically damped at
    sigma = U / 4. The integral restarts at zero on each leg (the cross current of one leg is
    not that of the next); it is stepped once a call (a control sample) with that sample's
    error: y_k = y_(k-1) + h dy/dt(e_k, y_(k-1))."""

    def __init__(
        self,
        waypoints_ne_m: np.ndarray,
        lookahead_m: float,
        acceptance_m: float,
        integral_gain_mps: float = 0.0,
    ):
        self.waypoints = np.asarray(waypoints_ne_m, dtype=float)
        if self.waypoints.ndim != 2 or self.waypoints.shape[1] != 2 or len(self.waypoints) < 2:
            raise InputError("guidance waypoints must be at least two (north_m, east_m) pairs")
        if np.any(np.linalg.norm(np.diff(self.waypoints, axis=0), axis=1) == 0):
            raise InputError("guidance waypoints: consecutive points must differ")
        if not lookahead_m > 0:
            raise InputError(f"guidance lookahead_m must be > 0, got {lookahead_m}")
        if not acceptance_m >= 0:
            raise InputError(f"guidance acceptance_m must be >= 0, got {acceptance_m}")
        if not integral_gain_mps >= 0:
            raise InputError(f"guidance integral_gain_mps must be >= 0, got {integral_gain_mps}")
        self.lookahead_m = lookahead_m
        self.acceptance_m = acceptance_m
        self.integral_gain_mps = integral_gain_mps
        self.reset()

    def reset(self) -> None:
        self.leg = 0
        self.cross_track_m = 0.0
        self.integral_s = 0.0  # y of integral LOS
        self._last_time_s: float | None = None

    def heading_rad(self, north_m: float, east_m: float, time_s: float) -> float:
        leg = self.leg
        self.leg = active_leg(self.waypoints, self.leg, north_m, east_m, self.acceptance_m)
        if self.leg != leg:
            self.integral_s = 0.0
        a, b = self.waypoints[self.leg], self.waypoints[self.leg + 1]
        d = b - a
        length = float(np.hypot(*d))
        direction = math.atan2(d[1], d[0])
        e = (-(north_m - a[0]) * d[1] + (east_m - a[1]) * d[0]) / length
        self.cross_track_m = e
        lookahead, sigma = self.lookahead_m, self.integral_gain_mps
        if sigma > 0.0 and self._last_time_s is not None:
            self.integral_s = integral_los_step(
                e, self.integral_s, lookahead, sigma, time_s - self._last_time_s
            )
        self._last_time_s = time_s
        return wrap_pi(direction + math.atan2(-(e + sigma * self.integral_s), lookahead))

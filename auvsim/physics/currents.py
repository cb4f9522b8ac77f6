"""Ocean currents: earth-frame (NED) water velocity and its time derivative.

Direction alpha is where the water flows toward, measured like heading (clockwise from north),
so the current is v_c = [U cos(alpha), U sin(alpha), -w_up] in NED (the paper's Eqs. 7-9 are
this vector seen from the body). Changes of speed or direction follow a smoothstep ramp
(3 s^2 - 2 s^3 over the stated ramp time), so dv_c/dt is finite and continuous: it enters the
added-mass and Froude-Krylov terms, and a jump in it would cost a fixed-step integrator its
order (a linear ramp left a 1e-3 m/s velocity error at dt = 0.01 s). Optional first-order
Gauss-Markov variations of speed and direction are generated from a seed, block by block, so a
run is reproducible whatever the query pattern, and interpolated with C1 cubic (Catmull-Rom)
splines for the same reason.
"""

import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from auvsim.errors import InputError, require_range

# Allowed ranges, shared with the scenario validator (auvsim/experiments/scenarios.py) so that a
# scenario file and the Python API refuse the same values.
# Ocean currents are a few m/s at most: about 2.5 m/s in the Gulf Stream's core, up to about
# 5 m/s in the strongest tidal streams where vehicles are deployed (e.g. the Pentland Firth). A
# torpedo AUV (REMUS 100: about 2.5 m/s top speed) cannot make way in more.
SPEED_RANGE_MPS = (0.0, 5.0)
# Vertical currents are mm/s to cm/s (upwelling, convection); internal waves reach a few
# tenths of a m/s.
VERTICAL_RANGE_MPS = (-1.0, 1.0)
# Gauss-Markov variation: a 1 m/s std swings the speed by +-3 m/s at 3 sigma, the whole range
# of real currents; a 60 deg std spans every direction at 3 sigma.
SPEED_SIGMA_RANGE_MPS = (0.0, 1.0)
DIRECTION_SIGMA_RANGE_DEG = (0.0, 60.0)
# Correlation time: from 1 s (faster variation is turbulence, which this model is not) to 1e6 s
# (about 12 days: slower is a constant offset over the longest run, 1e5 s).
TAU_RANGE_S = (1.0, 1e6)
# Seeds: the integers every common generator accepts (NumPy's legacy RandomState, MATLAB's rng).
SEED_RANGE = (0, 2**32 - 1)


def _real(name: str, value: object, low=None, high=None, **kw) -> float:
    """A real number (not a bool, not a string) in its range; TypeError names a wrong type."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {value!r} ({type(value).__name__})")
    return require_range(name, value, low, high, **kw)


def check_seed(name: str, value: object) -> int:
    """An integer seed in SEED_RANGE: 1.7 is refused, not truncated."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an integer, got {value!r} ({type(value).__name__})")
    low, high = SEED_RANGE
    if not low <= value <= high:
        raise InputError(f"{name} must be an integer in [{low}, {high}], got {value!r}")
    return int(value)


def first_crowded_change(times: Sequence[float], ramp_s: float) -> int | None:
    """Index of the first change that starts less than ramp_s after the previous one (so
    before the previous ramp has ended), or None if every change has its whole ramp."""
    for i in range(1, len(times)):
        if times[i] < times[i - 1] + ramp_s:
            return i
    return None


@dataclass(frozen=True)
class CurrentChange:
    """From time_s on, ramp to these values over the current's ramp time."""

    time_s: float
    speed_mps: float
    direction_deg: float
    vertical_up_mps: float = 0.0

    def __post_init__(self) -> None:
        _real("current change time_s", self.time_s, 0.0, None, unit="s")
        _check_values("current change", self.speed_mps, self.direction_deg, self.vertical_up_mps)


@dataclass(frozen=True)
class GaussMarkov:
    """First-order Gauss-Markov variation: dx = -x/tau dt + sigma sqrt(2/tau) dW."""

    speed_sigma_mps: float
    direction_sigma_deg: float
    tau_s: float
    seed: int = 0

    def __post_init__(self) -> None:
        _real(
            "gauss_markov speed_sigma_mps", self.speed_sigma_mps, *SPEED_SIGMA_RANGE_MPS, unit="m/s"
        )
        _real(
            "gauss_markov direction_sigma_deg",
            self.direction_sigma_deg,
            *DIRECTION_SIGMA_RANGE_DEG,
            unit="deg",
        )
        _real("gauss_markov tau_s", self.tau_s, *TAU_RANGE_S, unit="s")
        check_seed("gauss_markov seed", self.seed)


@dataclass(frozen=True)
class CurrentSpec:
    """A current: initial values, scheduled changes with a ramp, optional random variation."""

    speed_mps: float = 0.0
    direction_deg: float = 0.0
    vertical_up_mps: float = 0.0
    changes: tuple[CurrentChange, ...] = field(default_factory=tuple)
    ramp_s: float = 2.0
    gauss_markov: GaussMarkov | None = None

    def __post_init__(self) -> None:
        _check_values("current", self.speed_mps, self.direction_deg, self.vertical_up_mps)
        _real("current ramp_s", self.ramp_s, 0.0, None, low_open=True, unit="s")
        if not isinstance(self.changes, tuple) or not all(
            isinstance(c, CurrentChange) for c in self.changes
        ):
            raise TypeError(
                f"current changes must be a tuple of CurrentChange, got {self.changes!r}"
            )
        crowded = first_crowded_change([c.time_s for c in self.changes], self.ramp_s)
        if crowded is not None:
            raise InputError(
                f"current change {crowded} time_s = {self.changes[crowded].time_s} must be at "
                f"least ramp_s = {self.ramp_s} s after the previous change"
            )
        if not isinstance(self.gauss_markov, GaussMarkov | None):
            raise TypeError(
                f"current gauss_markov must be a GaussMarkov or None, got {self.gauss_markov!r}"
            )

    @property
    def is_still(self) -> bool:
        """No water motion at any time."""
        speeds = [self.speed_mps, *(c.speed_mps for c in self.changes)]
        verticals = [self.vertical_up_mps, *(c.vertical_up_mps for c in self.changes)]
        gm = self.gauss_markov
        return not any(speeds) and not any(verticals) and (gm is None or gm.speed_sigma_mps == 0)

    @property
    def is_constant(self) -> bool:
        """The same water velocity at all times."""
        return not self.changes and self.gauss_markov is None

    def windowed(self, start_s: float, end_s: float) -> "CurrentSpec":
        """This current switched on only from start_s to end_s (the paper's Table 5)."""
        _real("current window start_s", start_s, 0.0, None, unit="s")
        _real("current window end_s", end_s, unit="s")
        if not end_s > start_s:
            raise InputError(f"current window end_s ({end_s}) must be after start_s ({start_s})")
        on = CurrentChange(start_s, self.speed_mps, self.direction_deg, self.vertical_up_mps)
        off = CurrentChange(end_s, 0.0, self.direction_deg, 0.0)
        return CurrentSpec(0.0, self.direction_deg, 0.0, (on, off), self.ramp_s, self.gauss_markov)


def _check_values(what: str, speed: object, direction: object, vertical: object) -> None:
    _real(f"{what} speed_mps", speed, *SPEED_RANGE_MPS, unit="m/s")
    _real(f"{what} direction_deg", direction, unit="deg")
    _real(f"{what} vertical_up_mps", vertical, *VERTICAL_RANGE_MPS, unit="m/s")


class CurrentField:
    """Evaluates a CurrentSpec: `update(t)` fills `velocity_ned` and `acceleration_ned`."""

    _BLOCK = 4096

    def __init__(self, spec: CurrentSpec):
        self.spec = spec
        self.velocity_ned = np.zeros(3)
        self.acceleration_ned = np.zeros(3)
        # schedule as (start time, values before, values after), values = (U, alpha, w_up)
        values = (spec.speed_mps, math.radians(spec.direction_deg), spec.vertical_up_mps)
        self._segments = []
        for c in spec.changes:
            new = (
                c.speed_mps,
                _nearest_angle(values[1], math.radians(c.direction_deg)),
                c.vertical_up_mps,
            )
            self._segments.append((c.time_s, values, new))
            values = new
        self._initial = (spec.speed_mps, math.radians(spec.direction_deg), spec.vertical_up_mps)
        gm = spec.gauss_markov
        if gm is not None:
            self._gm_dt = gm.tau_s / 20.0
            self._gm_rng = np.random.default_rng(gm.seed)
            self._gm = np.zeros((2, 2))  # samples of (speed, direction rad) variation
        self.update(0.0)

    @property
    def initial(self) -> tuple[float, float, float]:
        """(U, alpha rad, w_up) before the first change."""
        return self._initial

    @property
    def segments(self) -> tuple:
        """The changes as (start time, values before, values after), values (U, alpha rad,
        w_up), directions unwrapped so that each ramp turns the short way."""
        return tuple(self._segments)

    def schedule(self, t: float) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """Scheduled (U, alpha, w_up) at t and their time derivatives."""
        current, rate = self._initial, (0.0, 0.0, 0.0)
        ramp = self.spec.ramp_s
        for start, before, after in self._segments:
            if t < start:
                break
            if t < start + ramp:
                s = (t - start) / ramp
                blend, slope = s * s * (3.0 - 2.0 * s), 6.0 * s * (1.0 - s) / ramp
                current = tuple(b + blend * (a - b) for b, a in zip(before, after, strict=True))
                rate = tuple(slope * (a - b) for b, a in zip(before, after, strict=True))
                break
            current, rate = after, (0.0, 0.0, 0.0)
        return current, rate

    def _gauss_markov(self, t: float) -> tuple[float, float, float, float]:
        """Variation (dU, dalpha) at t and their rates: Catmull-Rom spline through samples."""
        gm = self.spec.gauss_markov
        k = t / self._gm_dt + 1.0  # sample 0 is a copy of sample 1, the spline's lead-in
        while k + 2 >= len(self._gm):
            self._extend_gm(gm)
        i = int(k)
        s = k - i
        p0, p1, p2, p3 = self._gm[i - 1], self._gm[i], self._gm[i + 1], self._gm[i + 2]
        c1, c2, c3 = (
            0.5 * (p2 - p0),
            p0 - 2.5 * p1 + 2.0 * p2 - 0.5 * p3,
            0.5 * (p3 - p0) + 1.5 * (p1 - p2),
        )
        value = p1 + s * (c1 + s * (c2 + s * c3))
        rate = (c1 + s * (2.0 * c2 + 3.0 * s * c3)) / self._gm_dt
        return value[0], value[1], rate[0], rate[1]

    def _extend_gm(self, gm: GaussMarkov) -> None:
        phi = math.exp(-self._gm_dt / gm.tau_s)
        sigmas = np.array([gm.speed_sigma_mps, math.radians(gm.direction_sigma_deg)])
        noise = self._gm_rng.standard_normal((self._BLOCK, 2)) * sigmas * math.sqrt(1 - phi**2)
        block = np.empty((self._BLOCK, 2))
        x = self._gm[-1]
        for j in range(self._BLOCK):
            x = phi * x + noise[j]
            block[j] = x
        self._gm = np.vstack([self._gm, block])

    def update(self, t: float) -> None:
        (speed, alpha, w_up), (dspeed, dalpha, dw_up) = self.schedule(t)
        if self.spec.gauss_markov is not None:
            ds, da, dds, dda = self._gauss_markov(max(t, 0.0))
            # No clamp at zero speed: a negative speed is flow toward alpha + 180 deg, so the
            # velocity passes smoothly through zero. A clamp would kink it and cost RK4 its
            # order (seen: 0.07 deg of heading error against the reference integration).
            speed, alpha, dspeed, dalpha = speed + ds, alpha + da, dspeed + dds, dalpha + dda
        ca, sa = math.cos(alpha), math.sin(alpha)
        v, a = self.velocity_ned, self.acceleration_ned
        v[0], v[1], v[2] = speed * ca, speed * sa, -w_up
        a[0] = dspeed * ca - speed * sa * dalpha
        a[1] = dspeed * sa + speed * ca * dalpha
        a[2] = -dw_up


def _nearest_angle(previous: float, target: float) -> float:
    """target shifted by whole turns to lie within pi of previous: ramps turn the short way."""
    return previous + math.remainder(target - previous, 2.0 * math.pi)

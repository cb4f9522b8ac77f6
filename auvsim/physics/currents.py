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
from dataclasses import dataclass, field

import numpy as np

from auvsim.errors import InputError, require_finite, require_range


@dataclass(frozen=True)
class CurrentChange:
    """From time_s on, ramp to these values over the current's ramp time."""

    time_s: float
    speed_mps: float
    direction_deg: float
    vertical_up_mps: float = 0.0


@dataclass(frozen=True)
class GaussMarkov:
    """First-order Gauss-Markov variation: dx = -x/tau dt + sigma sqrt(2/tau) dW."""

    speed_sigma_mps: float
    direction_sigma_deg: float
    tau_s: float
    seed: int = 0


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
        validate_values("current", self.speed_mps, self.direction_deg, self.vertical_up_mps)
        require_range("current ramp_s", self.ramp_s, 0.0, None, low_open=True, unit="s")
        last = -math.inf
        for i, c in enumerate(self.changes):
            require_range(f"current change {i} time_s", c.time_s, 0.0, None, unit="s")
            if c.time_s < last + self.ramp_s:
                raise InputError(
                    f"current change {i} time_s = {c.time_s} must be at least ramp_s = "
                    f"{self.ramp_s} s after the previous change"
                )
            last = c.time_s
            validate_values(f"current change {i}", c.speed_mps, c.direction_deg, c.vertical_up_mps)
        gm = self.gauss_markov
        if gm is not None:
            require_range("gauss_markov speed_sigma_mps", gm.speed_sigma_mps, 0.0, None)
            require_range("gauss_markov direction_sigma_deg", gm.direction_sigma_deg, 0.0, None)
            require_range("gauss_markov tau_s", gm.tau_s, 0.0, None, low_open=True, unit="s")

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
        if not end_s > start_s:
            raise InputError(f"current window end_s ({end_s}) must be after start_s ({start_s})")
        on = CurrentChange(start_s, self.speed_mps, self.direction_deg, self.vertical_up_mps)
        off = CurrentChange(end_s, 0.0, self.direction_deg, 0.0)
        return CurrentSpec(0.0, self.direction_deg, 0.0, (on, off), self.ramp_s, self.gauss_markov)


def validate_values(what: str, speed: float, direction: float, vertical: float) -> None:
    require_range(f"{what} speed_mps", speed, 0.0, 10.0, unit="m/s")
    require_finite(f"{what} direction_deg", direction)
    require_range(f"{what} vertical_up_mps", vertical, -5.0, 5.0, unit="m/s")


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

"""PID heading controller: derivative on the measured yaw rate, anti-windup by conditional
integration on the applied rudder."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from controllers.base import (
    NON_NEGATIVE,
    POSITIVE,
    ControllerParams,
    HeadingControllerBase,
    Interval,
    clip,
)


@dataclass(frozen=True)
class PIDParams(ControllerParams):
    """PID gains (heading-positive units: rad of rudder per rad of heading).

    kp: proportional gain, > 0. ki: integral gain in 1/s, >= 0. kd: derivative gain in s, >= 0.
    rate_filter_s: time constant T_f of a first-order low-pass on the measured yaw rate in s,
    >= 0 (0 = no filter).
    """

    kp: float = 3.0
    ki: float = 0.03
    kd: float = 5.0
    rate_filter_s: float = 0.0

    BOUNDS: ClassVar[dict[str, Interval]] = {
        "kp": POSITIVE,
        "ki": NON_NEGATIVE,
        "kd": NON_NEGATIVE,
        "rate_filter_s": NON_NEGATIVE,
    }
    TUNING_RANGES: ClassVar[dict[str, tuple[float, float]]] = {
        "kp": (0.1, 10.0),
        "ki": (0.0, 1.0),
        "kd": (0.0, 20.0),
        "rate_filter_s": (0.0, 1.0),
    }


class PIDController(HeadingControllerBase):
    """Positional PID on the wrapped heading error, derivative on the measured yaw rate.

        e(k)  = wrap(psi_d(k) - psi(k))                            in (-pi, pi]
        rf(k) = rf(k-1) + (1 - exp(-h / T_f)) (r(k) - rf(k-1)),   rf(0) = r(0)
        I(k)  = sat(I(k-1) + ki h e(k-1))   unless (v(k-1) - u_a(k)) e(k-1) > 0, else I(k-1)
        v(k)  = kp e(k) + I(k) - kd rf(k),   u(k) = sat(v(k))

    Anti-windup by conditional integration on the rudder actually applied: u_a(k) is the rudder
    applied over the last period (saturated, rate-limited); when it fell short of the command
    v(k-1) in the direction the error pushes, the integral is frozen. This covers saturation and
    the rate limit alike. (Back-calculation on the applied rudder was rejected: during a
    rate-limited rudder swing it loads the integral with a large opposite bias that only the slow
    integral action removes.) The integral alone is also limited to the rudder limit. All in
    heading-positive units. Derivative on the yaw rate gives no kick on reference steps.
    """

    name = "pid"
    params_type = PIDParams

    def _reset_state(self) -> None:
        p = self.params
        self._rate_alpha = (
            1.0 if p.rate_filter_s == 0.0 else -math.expm1(-p.sample_time_s / p.rate_filter_s)
        )
        self._integral = 0.0
        self._rate = 0.0
        self._previous: tuple[float, float] | None = None  # (v(k-1), e(k-1))

    def _control(
        self, desired: float, heading: float, error: float, yaw_rate: float, applied: float
    ) -> float:
        p = self.params
        if self._previous is None:
            self._rate = yaw_rate
        else:
            self._rate += self._rate_alpha * (yaw_rate - self._rate)
            command_prev, error_prev = self._previous
            if (command_prev - applied) * error_prev <= 0.0:
                integral = self._integral + p.ki * p.sample_time_s * error_prev
                self._integral = clip(integral, p.rudder_limit_rad)
        proportional = p.kp * error
        derivative = -p.kd * self._rate
        command = proportional + self._integral + derivative
        self._previous = (command, error)
        self._signals = {"e": error, "p": proportional, "i": self._integral, "d": derivative}
        return command

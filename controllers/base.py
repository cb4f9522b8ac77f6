"""The heading-controller interface, validated parameters and the shared input/output stage."""

from __future__ import annotations

import math
import numbers
from abc import ABC, abstractmethod
from dataclasses import dataclass, fields
from typing import ClassVar, Protocol, runtime_checkable

from controllers.angles import HeadingUnwrapper, angle_difference

# Readings beyond a MEMS gyro's largest common full scale (2000 deg/s) are clipped to it: no real
# vehicle turns faster, and the clip keeps every internal state finite for any finite input.
YAW_RATE_FULL_SCALE_RAD_S = math.radians(2000.0)


@runtime_checkable
class HeadingController(Protocol):
    """What a simulation or a vehicle computer needs from a heading controller."""

    name: str
    sample_time_s: float

    def reset(self) -> None: ...

    def step(
        self,
        desired_heading_rad: float,
        heading_rad: float,
        yaw_rate_rad_s: float,
        applied_rudder_rad: float,
    ) -> float: ...

    @property
    def signals(self) -> dict[str, float]:
        """Inner signals of the last step, a mapping {name: number} (a run records each as a
        column ctrl_<name>_<unit>; anything but a mapping is refused, naming the controller)."""
        ...


@dataclass(frozen=True)
class Interval:
    """A real interval used to validate one parameter, printed in the usual notation."""

    low: float
    high: float = math.inf
    low_closed: bool = False
    high_closed: bool = False

    def __contains__(self, value: float) -> bool:
        above = value >= self.low if self.low_closed else value > self.low
        below = value <= self.high if self.high_closed else value < self.high
        return above and below

    def __str__(self) -> str:
        left = "[" if self.low_closed else "("
        right = "]" if self.high_closed else ")"
        return f"{left}{self.low:g}, {self.high:g}{right}"


POSITIVE = Interval(0.0)
NON_NEGATIVE = Interval(0.0, low_closed=True)
UNIT = Interval(0.0, 1.0, high_closed=True)  # (0, 1], the paper's range for rho and eta


def require(condition: bool, message: str) -> None:
    """Raise ValueError(message) unless condition holds (for checks across parameters)."""
    if not condition:
        raise ValueError(message)


@dataclass(frozen=True)
class ControllerParams:
    """Parameters every heading controller has.

    sample_time_s: control period h in s, > 0.
    rudder_limit_rad: symmetric rudder limit in rad, (0, pi/2].
    rudder_sign: +1 or -1, the sign of the heading rate a positive rudder produces. REMUS 100
        (N_delta < 0, the project's default vehicle) has -1. Controllers work internally with the
        "heading-positive" input u = rudder_sign * delta, so all their gains are positive.

    Subclasses list the allowed interval of each of their fields in BOUNDS (the union over the
    class hierarchy is checked) and the range a tuner should search in TUNING_RANGES.
    """

    sample_time_s: float = 0.1
    rudder_limit_rad: float = math.radians(30.0)
    rudder_sign: int = -1

    BOUNDS: ClassVar[dict[str, Interval]] = {
        "sample_time_s": POSITIVE,
        "rudder_limit_rad": Interval(0.0, math.pi / 2, high_closed=True),
    }
    TUNING_RANGES: ClassVar[dict[str, tuple[float, float]]] = {}

    def __post_init__(self) -> None:
        bounds = self.all_bounds()
        for field in fields(self):
            value = getattr(self, field.name)
            if not isinstance(value, numbers.Real) or isinstance(value, bool):
                raise ValueError(f"{field.name} must be a real number, got {value!r}")
            if not math.isfinite(value):
                raise ValueError(f"{field.name} must be finite, got {value!r}")
            if field.name == "rudder_sign":
                require(value in (1, -1), f"rudder_sign must be +1 or -1, got {value!r}")
            elif value not in bounds[field.name]:
                raise ValueError(f"{field.name} must be in {bounds[field.name]}, got {value!r}")
        self.check_relations()

    @classmethod
    def all_bounds(cls) -> dict[str, Interval]:
        """Allowed interval of every numeric field, merged over the class hierarchy."""
        merged: dict[str, Interval] = {}
        for klass in reversed(cls.__mro__):
            merged.update(vars(klass).get("BOUNDS", {}))
        return merged

    @classmethod
    def all_tuning_ranges(cls) -> dict[str, tuple[float, float]]:
        """Search range of every tunable field, merged over the class hierarchy."""
        merged: dict[str, tuple[float, float]] = {}
        for klass in reversed(cls.__mro__):
            merged.update(vars(klass).get("TUNING_RANGES", {}))
        return merged

    def check_relations(self) -> None:
        """Checks that involve several fields; subclasses extend this cooperatively."""


def _finite(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return value


def sign(x: float) -> float:
    """sign(x) with sign(0) = 0."""
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


def clip(value: float, limit: float) -> float:
    """Clip value to [-limit, limit]."""
    return max(-limit, min(limit, value))


class HeadingControllerBase(ABC):
    """Shared input/output stage of all heading controllers.

    `step` validates the inputs, wraps the heading error, unwraps the measured heading into the
    controller's continuous internal frame (see `HeadingUnwrapper`), places the desired heading
    at measured + wrapped error in that frame (so it is always the short way round), converts the
    applied rudder to heading-positive units, calls the controller law `_control`, saturates and
    converts back to a rudder angle. The applied rudder is clipped to the limits (a reading
    beyond them is treated as the limit).
    """

    name: ClassVar[str]
    params_type: ClassVar[type[ControllerParams]]

    def __init__(self, params: ControllerParams | None = None) -> None:
        if params is None:
            params = self.params_type()
        if not isinstance(params, self.params_type):
            raise TypeError(f"{self.name} needs {self.params_type.__name__}, got {params!r}")
        self.params = params
        self._unwrapper = HeadingUnwrapper()
        self._signals: dict[str, float] = {}
        self.reset()

    @property
    def sample_time_s(self) -> float:
        """Control period h in s."""
        return self.params.sample_time_s

    @property
    def signals(self) -> dict[str, float]:
        """Inner signals of the last step (internal frame, heading-positive units)."""
        return dict(self._signals)

    def reset(self) -> None:
        """Return to the state before the first sample."""
        self._unwrapper.reset()
        self._signals = {}
        self._reset_state()

    def step(
        self,
        desired_heading_rad: float,
        heading_rad: float,
        yaw_rate_rad_s: float,
        applied_rudder_rad: float,
    ) -> float:
        """One control period: measurements and applied rudder in, rudder command (rad) out."""
        # plain floats: numpy scalars would turn the scalar arithmetic below slow
        try:
            desired = float(desired_heading_rad)
            heading_rad = float(heading_rad)
            yaw_rate_rad_s = float(yaw_rate_rad_s)
            applied_rudder_rad = float(applied_rudder_rad)
            finite = (
                math.isfinite(desired)
                and math.isfinite(heading_rad)
                and math.isfinite(yaw_rate_rad_s)
                and math.isfinite(applied_rudder_rad)
            )
        except (TypeError, ValueError):
            finite = False
        if not finite:  # name the first bad input, in the order of the arguments
            _finite("desired_heading_rad", desired_heading_rad)
            _finite("heading_rad", heading_rad)
            _finite("yaw_rate_rad_s", yaw_rate_rad_s)
            _finite("applied_rudder_rad", applied_rudder_rad)
        params = self.params
        limit = params.rudder_limit_rad
        sign = params.rudder_sign
        error = angle_difference(desired, heading_rad)
        heading = self._unwrapper.update(heading_rad)
        # clip() inlined: this stage runs every sample of every run
        yaw_rate = max(-YAW_RATE_FULL_SCALE_RAD_S, min(YAW_RATE_FULL_SCALE_RAD_S, yaw_rate_rad_s))
        applied = sign * max(-limit, min(limit, applied_rudder_rad))
        command = self._control(heading + error, heading, error, yaw_rate, applied)
        command = max(-limit, min(limit, command))
        self._signals["u"] = command
        return float(sign * command)

    @abstractmethod
    def _reset_state(self) -> None:
        """Reset the law's own state."""

    @abstractmethod
    def _control(
        self, desired: float, heading: float, error: float, yaw_rate: float, applied: float
    ) -> float:
        """The control law in the internal frame, heading-positive units; unsaturated output.

        desired and heading are continuous internal headings (rad), error = desired - heading
        in (-pi, pi], yaw_rate in rad/s, applied = heading-positive rudder applied over the last
        period (rad). Set self._signals here.
        """

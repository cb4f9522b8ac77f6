"""Angle helpers: wrapping to (-pi, pi] and unwrapping a sampled heading."""

from __future__ import annotations

import math

TAU = 2.0 * math.pi


def wrap_angle(angle_rad: float) -> float:
    """Wrap an angle to (-pi, pi], the short way round.

    `math.remainder` is exact for any finite input (no loss for large angles); it returns values
    in [-pi, pi], and -pi is mapped to +pi so that the interval is half-open as stated.
    """
    wrapped = math.remainder(angle_rad, TAU)
    return math.pi if wrapped <= -math.pi else wrapped


def angle_difference(a_rad: float, b_rad: float) -> float:
    """Wrapped difference a - b in (-pi, pi].

    Both angles are wrapped first, so the subtraction cannot overflow for any finite inputs.
    (wrap_angle three times, inlined: this runs twice a control sample.)
    """
    a = math.remainder(a_rad, TAU)
    b = math.remainder(b_rad, TAU)
    d = math.remainder((math.pi if a <= -math.pi else a) - (math.pi if b <= -math.pi else b), TAU)
    return math.pi if d <= -math.pi else d


class HeadingUnwrapper:
    """Turns a wrapped or continuous heading sequence into a continuous internal heading.

    The internal frame starts at wrap(psi(0)) and then adds the wrapped increment between
    consecutive samples, so it is the same whether the caller reports headings wrapped to
    (-pi, pi], to [0, 2 pi) or continuous (it may differ from a continuous caller heading by a
    constant multiple of 2 pi). This assumes the heading moves less than pi per sample.
    """

    def __init__(self) -> None:
        self._previous_rad: float | None = None
        self._unwrapped_rad = 0.0

    def reset(self) -> None:
        """Forget the previous sample."""
        self._previous_rad = None
        self._unwrapped_rad = 0.0

    def update(self, heading_rad: float) -> float:
        """Return the continuous internal heading for this sample."""
        if self._previous_rad is None:
            self._unwrapped_rad = wrap_angle(heading_rad)
        else:
            self._unwrapped_rad += angle_difference(heading_rad, self._previous_rad)
        self._previous_rad = heading_rad
        return self._unwrapped_rad

"""Closing the yaw loop: a heading controller and a desired-heading source as a rudder source."""

import math
from collections.abc import Callable

from auvsim.sim.sample import Sample
from auvsim.vehicles.vehicle import Vehicle
from controllers import HeadingController


def rudder_sign(vehicle: Vehicle) -> int:
    """+1 if a positive rudder turns the heading up (N_delta > 0), -1 otherwise (REMUS)."""
    return 1 if vehicle.coefficients.get("N_uudr") > 0 else -1


class HeadingAutopilot:
    """Calls the controller once per control sample with what the sensors report.

    desired_heading_rad: (sample) -> desired heading, from a time profile or a guidance law.
    measure: optional sensor model, (sample) -> (heading_rad, yaw_rate_rad_s), e.g. with noise;
    by default the true heading and yaw rate.
    """

    def __init__(
        self,
        controller: HeadingController,
        desired_heading_rad: Callable[[Sample], float],
        measure: Callable[[Sample], tuple[float, float]] | None = None,
    ):
        self.controller = controller
        self.desired_heading_rad = desired_heading_rad
        self.measure = measure
        self._last = {"desired_heading_deg": math.nan, "measured_heading_deg": math.nan}
        self._names: dict[str, str] = {}  # inner signal -> its column, made once

    def __call__(self, s: Sample) -> float:
        desired = self.desired_heading_rad(s)
        # a Python float: numpy scalars make every operation of the controller slower
        heading, rate = (s.heading_rad, float(s.nu[5])) if self.measure is None else self.measure(s)
        command = self.controller.step(desired, heading, rate, s.rudder_rad)
        self._last["desired_heading_deg"] = math.degrees(desired)
        self._last["measured_heading_deg"] = math.degrees(heading)
        return command

    def signals(self) -> dict[str, float]:
        """Desired heading and the controller's inner signals, for the trajectory record."""
        out = dict(self._last)
        for k, v in self.controller.signals.items():
            name = self._names.get(k) or self._names.setdefault(k, f"ctrl_{k}")
            out[name] = v
        return out

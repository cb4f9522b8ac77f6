"""Closing the yaw loop: a heading controller and a desired-heading source as a rudder source."""

import math
from collections.abc import Callable

from auvsim.errors import InputError
from auvsim.sim.sample import Sample
from auvsim.vehicles.vehicle import Vehicle
from controllers import HeadingController

# The units of the registered controllers' inner signals (controllers/*.py; docs/controllers.md),
# in their internal frame (heading-positive: a positive rudder turns the heading up). A signal
# is recorded as the column ctrl_<name>_<unit>. The ESO's z3 estimates the total disturbance f
# of psi_ddot = f + b0 u, so it and u0 (which z3 is subtracted from) are accelerations; phi is
# MFAC's pseudo-partial derivative, heading per rudder; a is the fuzzy factor of rho.
SIGNAL_UNITS = {
    "e": "rad", "u": "rad", "p": "rad", "i": "rad", "d": "rad",  # error, command, PID terms
    "v1": "rad", "v2": "rad_s",  # tracking differentiator
    "z1": "rad", "z2": "rad_s", "z3": "rad_s2", "u0": "rad_s2",  # ESO and ADRC's law
    "phi": "rad_per_rad", "y": "rad", "y_ref": "rad", "u_mfac": "rad",  # MFAC
    "a": "nondim", "delta_a": "nondim",  # the fuzzy factor and its last change
}  # fmt: skip


def signal_column(name: str, controller: object) -> str:
    """The record's column of a controller's inner signal: its unit from the controller's own
    `signal_units` mapping if it has one, else SIGNAL_UNITS; refused without a unit."""
    unit = getattr(controller, "signal_units", {}).get(name) or SIGNAL_UNITS.get(name)
    if unit is None:
        raise InputError(
            f"controller signal {name!r} has no unit: give the controller a `signal_units` "
            f"dict {{signal: unit}} (e.g. {{{name!r}: 'rad'}}); known: {', '.join(SIGNAL_UNITS)}"
        )
    return f"ctrl_{name}_{unit}"


def rudder_sign(vehicle: Vehicle) -> int:
    """+1 if a positive rudder turns the heading up (N_delta > 0), -1 otherwise (REMUS)."""
    return 1 if vehicle.coefficients.get("N_uudr") > 0 else -1


def turn_side(sign: int) -> str:
    """The side a positive rudder turns the bow to for a vehicle of this rudder_sign: the
    heading is clockwise from north, so up (+1) is "starboard" and down (-1) "port"."""
    if sign not in (1, -1):
        raise ValueError(f"rudder_sign must be +1 or -1, got {sign!r}")
    return "starboard" if sign == 1 else "port"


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
        self._last = (math.nan, math.nan)  # (desired, measured) heading (rad), last sample
        self._names: dict[str, str] = {}  # inner signal -> its column, made once

    def __call__(self, s: Sample) -> float:
        desired = self.desired_heading_rad(s)
        # a Python float: numpy scalars make every operation of the controller slower
        heading, rate = (s.heading_rad, float(s.nu[5])) if self.measure is None else self.measure(s)
        command = self.controller.step(desired, heading, rate, s.rudder_rad)
        self._last = (desired, heading)  # in degrees when the record asks (signals)
        return command

    def signals(self) -> dict[str, float]:
        """Desired heading and the controller's inner signals, for the trajectory record."""
        desired, heading = self._last
        out = {
            "desired_heading_deg": math.degrees(desired),
            "measured_heading_deg": math.degrees(heading),
        }
        signals = self.controller.signals
        try:
            items = signals.items()
        except AttributeError:  # named here: the record's own message cannot name the controller
            c = self.controller
            raise InputError(
                f"controller {getattr(c, 'name', '?')!r} ({type(c).__name__}): its `signals` "
                f"must be a mapping {{signal name: number}} (dict[str, float], the controller "
                f"protocol, controllers.HeadingController), got a {type(signals).__name__}: "
                f"{signals!r:.80}; they are recorded through Simulation.run's extra_signals"
            ) from None
        for k, v in items:
            name = self._names.get(k)
            if name is None:  # made once a signal
                name = self._names[k] = signal_column(k, self.controller)
            out[name] = v
        return out

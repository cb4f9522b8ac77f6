"""Robustness to model error (beyond the paper): each controller, tuned for the nominal
vehicle, steers plants whose yaw coefficients are off by stated factors.

The paper argues that MFAC needs no model and that ADRC rejects what the model misses, but
tests every controller on the model it was designed for. Here the plant differs: the rudder's
effectiveness (Y_uudr and N_uudr together), the yaw damping N_ur and the sway-yaw moment N_uv
(Munk moment included) are scaled, each to both ends of a stated range, giving the corners of
that box. Semi-empirical estimates such as the Sailfish's are uncertain by about that much
(docs/estimation.md: the REMUS rebuild from geometry differs from Prestero's published fin terms
by 11 % and N_ur by 18 %).
"""

import itertools
from dataclasses import dataclass, replace

from auvsim.experiments.plant_box import (
    MUNK_FACTORS,
    RUDDER_FACTORS,
    YAW_DAMPING_FACTORS,
)
from auvsim.experiments.scenarios import Scenario, load_scenario
from auvsim.vehicles.vehicle import Vehicle

SCENARIO = "heading_change"
DURATION_S = 40.0  # the first step, 0 -> 30 deg, the one Table 2 analyses


@dataclass(frozen=True)
class PlantError:
    """Factors on the plant's coefficients relative to the design vehicle's."""

    rudder: float
    yaw_damping: float
    sway_yaw: float

    @property
    def label(self) -> str:
        return f"rudder x{self.rudder:g}, N_ur x{self.yaw_damping:g}, N_uv x{self.sway_yaw:g}"

    @property
    def slug(self) -> str:
        return f"rudder{self.rudder:g}_nur{self.yaw_damping:g}_nuv{self.sway_yaw:g}"

    def plant(self, vehicle: Vehicle) -> Vehicle:
        c = vehicle.coefficients
        scaled = {
            "Y_uudr": self.rudder * c.get("Y_uudr"),
            "N_uudr": self.rudder * c.get("N_uudr"),
            "N_ur": self.yaw_damping * c.get("N_ur"),
            "N_uv": self.sway_yaw * c.get("N_uv"),
        }
        return vehicle.with_coefficients(c.with_values(scaled))


def plant_errors() -> list[PlantError]:
    """The corners of the box of factors."""
    return [
        PlantError(*f) for f in itertools.product(RUDDER_FACTORS, YAW_DAMPING_FACTORS, MUNK_FACTORS)
    ]


def robustness_scenario() -> Scenario:
    s = load_scenario(SCENARIO)
    return replace(s, duration_s=DURATION_S)

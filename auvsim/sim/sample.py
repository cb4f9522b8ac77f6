"""What the sensors report at one control sample: the record a rudder source reads."""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Sample:
    """What the sensors report at one control sample (marine frames, SI)."""

    time_s: float
    position_ned_m: np.ndarray
    roll_rad: float
    pitch_rad: float
    heading_rad: float  # wrapped to (-pi, pi]
    nu: np.ndarray  # [u, v, w, p, q, r], FRD, over ground
    nu_r: np.ndarray  # relative to the water
    rudder_rad: float  # actual hinge angle
    stern_plane_rad: float
    water_ned: np.ndarray | None = None  # the water's velocity at the CB, NED (None: still)

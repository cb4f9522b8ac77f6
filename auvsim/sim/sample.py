"""What the sensors report at one control sample: the record a rudder source reads."""

from typing import NamedTuple

import numpy as np


class Sample(NamedTuple):
    """What the sensors report at one control sample (marine frames, SI). A named tuple: made
    once a sample, it must cost next to nothing to build."""

    time_s: float
    position_ned_m: np.ndarray
    roll_rad: float
    pitch_rad: float
    heading_rad: float  # wrapped to (-pi, pi]
    nu: np.ndarray  # [u, v, w, p, q, r], FRD, over ground
    nu_r: np.ndarray  # relative to the water
    rudder_rad: float  # actual hinge angle
    stern_plane_rad: float
    # the packed state (auvsim.sim.state_kernel) that position_ned_m, nu and nu_r are views of
    state: np.ndarray | None = None
    water_ned: np.ndarray | None = None  # the water's velocity at the CB, NED (None: still)

"""The observation vector (docs/envs.md, "Observation") in compiled code: for one task, or for
all of a vector env's vehicles in one call: the Python it replaced (a clip per value, a list,
an array) was the largest per-vehicle Python of a vector step, about 10 us on this machine.
"""

import math

import numba

from auvsim.physics.layer_kernel import KERNEL_OPTIONS
from auvsim.sim.state_kernel import py_clip


@numba.njit(**KERNEL_OPTIONS, error_model="numpy")
def observation_row(e, rate, rudder, limit, last, speed, cross, lookahead, bounds,
                    out):  # pragma: no cover (compiled)  # fmt: skip
    """Task.observation_vector into out (len(bounds) entries: 6, 7 with the cross-track part):
    sin and cos of the heading error e (wrapped; numba has no math.fmod for frames.wrap_pi),
    the yaw rate, the rudder over its limit, the last action, the speed through the water and
    cross / lookahead, each clipped to its bound as Python's min(max(v, -b), b) (py_clip), 0
    where not finite."""
    values = (math.sin(e), math.cos(e), rate, rudder / limit, last, speed, cross / lookahead)
    for k in range(out.shape[0]):
        v = values[k]
        out[k] = py_clip(v, -bounds[k], bounds[k]) if math.isfinite(v) else 0.0


@numba.njit(**KERNEL_OPTIONS)
def observation_rows(inputs, bounds, out):  # pragma: no cover (compiled)
    """observation_row for every row: inputs[i] = its first eight arguments, out[i] its out."""
    for i in range(out.shape[0]):
        r = inputs[i]
        observation_row(r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], bounds, out[i])

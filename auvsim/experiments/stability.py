"""Stability screen for tuning: the spectral radius of a controller in closed loop with a linear
sampled plant, estimated from the loop's free response.

The plant is the vehicle's linear sway-yaw model (Vehicle.yaw_model) plus the heading
integrator, discretised exactly for a zero-order hold at the control period. The response
starts from a heading error small enough (1e-6 rad) that nothing saturates and every
nonlinearity of the controllers sits at its linearisation: the TD's fhan in its linear zone, the
MFAC's PPD estimate held at phi(1) (|du| <= eps resets it every sample: "phi frozen"), the fuzzy
factor at a_init. The loop is then linear, its free response decays (or grows) as radius^k for
its slowest (fastest-growing) mode, and the radius is read off the energies of the last two
quarters of the response.
The same screen applies to every controller: no controller's internals are needed.
"""

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

import controllers
from auvsim.vehicles.vehicle import YawModel

SCREEN_AMPLITUDE_RAD = 1e-6
SCREEN_HORIZON_S = 200.0
GROWTH_STOP = 1e4  # a response this much larger than its start is unstable: stop there


@dataclass(frozen=True)
class LinearPlant:
    """x(k+1) = a x(k) + b delta(k); heading = heading_row @ x, yaw rate = rate_row @ x."""

    a: np.ndarray
    b: np.ndarray
    heading_row: np.ndarray
    rate_row: np.ndarray


def yaw_plant(model: YawModel, sample_time_s: float) -> LinearPlant:
    """ZOH discretisation of r/delta = (K1 s + K0)/(B2 s^2 + B1 s + B0) and psi_dot = r, in the
    controllable canonical form x = (z1, z2, psi): z1' = z2, z2' = -a0 z1 - a1 z2 + delta,
    r = c0 z1 + c1 z2 (a, c = the coefficients over B2)."""
    a0, a1 = model.b0 / model.b2, model.b1 / model.b2
    c0, c1 = model.k0 / model.b2, model.k1 / model.b2
    a_c = np.array([[0.0, 1.0, 0.0], [-a0, -a1, 0.0], [c0, c1, 0.0]])
    b_c = np.array([0.0, 1.0, 0.0])
    # exact ZOH: expm of the augmented matrix [[A, B], [0, 0]] h
    aug = np.zeros((4, 4))
    aug[:3, :3], aug[:3, 3] = a_c, b_c
    phi = expm(aug * sample_time_s)
    return LinearPlant(
        phi[:3, :3], phi[:3, 3], np.array([0.0, 0.0, 1.0]), np.array([c0, c1, 0.0])
    )


def rudder_gain(model: YawModel) -> float:
    """The rudder's yaw acceleration per rad at the instant it moves, |K1/B2| in 1/s^2: what
    the ESO's b0 stands for (docs/controllers.md section 4)."""
    return abs(model.k1 / model.b2)


def closed_loop_radius(
    controller: controllers.HeadingController,
    plant: LinearPlant,
    horizon_s: float = SCREEN_HORIZON_S,
) -> float:
    """Spectral radius of the sampled closed loop, from its free response to a small heading
    error (desired 0): the envelope ratio of the last two quarters, per sample."""
    h = controller.sample_time_s
    samples = max(8, math.ceil(horizon_s / h))
    x = SCREEN_AMPLITUDE_RAD * plant.heading_row / float(plant.heading_row @ plant.heading_row)
    controller.reset()
    delta = 0.0
    size: list[float] = []
    for _ in range(samples):
        # the rudder applied over the last period is the last command: nothing saturates
        delta = controller.step(0.0, float(plant.heading_row @ x), float(plant.rate_row @ x), delta)
        x = plant.a @ x + plant.b * delta
        size.append(math.hypot(float(np.linalg.norm(x)), delta))
        if not math.isfinite(size[-1]):
            return math.inf
        if size[-1] > GROWTH_STOP * SCREEN_AMPLITUDE_RAD:
            break  # growing: stop long before the rudder limit would bound it into a cycle
        if size[-1] < SCREEN_AMPLITUDE_RAD / GROWTH_STOP**2:
            break  # decayed: stop before the envelope underflows
    quarter = len(size) // 4
    if quarter == 0:
        return math.inf
    # energies of two windows a quarter apart: an oscillating mode's phase averages out
    energy = np.cumsum(np.square(size[len(size) - 2 * quarter :]))
    early, late = energy[quarter - 1], energy[-1] - energy[quarter - 1]
    return float((late / early) ** (0.5 / quarter))

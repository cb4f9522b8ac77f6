"""The stability screen against closed loops whose spectral radius is known by hand."""

import math

import numpy as np
import pytest

import controllers
from auvsim.experiments.stability import LinearPlant, closed_loop_radius, rudder_gain, yaw_plant
from auvsim.vehicles.vehicle import YawModel


def pd(kp: float, kd: float, h: float = 0.1) -> controllers.HeadingController:
    return controllers.make("pid", kp=kp, ki=0.0, kd=kd, rudder_sign=1, sample_time_s=h)


@pytest.mark.parametrize("kp, radius", [(5.0, 0.5), (3.0, 0.7), (23.0, 1.3)])
def test_p_control_of_a_sampled_integrator(kp: float, radius: float):
    """psi(k+1) = psi(k) + g delta(k), delta = -kp psi: psi(k+1) = (1 - g kp) psi(k)."""
    plant = LinearPlant(np.eye(1), np.array([0.1]), np.array([1.0]), np.array([0.0]))
    assert closed_loop_radius(pd(kp, 0.0), plant) == pytest.approx(radius, rel=1e-6)


@pytest.mark.parametrize("kp, kd", [(5.0, 2.0), (20.0, 0.5)])
def test_pd_control_of_a_sampled_double_integrator(kp: float, kd: float):
    """psi(k+1) = psi + h r, r(k+1) = r + g delta, delta = -(kp psi + kd r): the closed loop
    [[1, h], [-g kp, 1 - g kd]] has complex poles (here) of modulus sqrt(1 - g kd + g kp h):
    0.922 (stable) and 1.072 (unstable)."""
    g, h = 0.1, 0.1
    plant = LinearPlant(
        np.array([[1.0, h], [0.0, 1.0]]), np.array([0.0, g]), np.array([1.0, 0.0]),
        np.array([0.0, 1.0]),
    )
    expected = math.sqrt(1.0 - g * kd + g * kp * h)
    # an estimate from the energies of two windows: not exact for an oscillating mode
    assert closed_loop_radius(pd(kp, kd, h), plant) == pytest.approx(expected, rel=5e-3)


def test_yaw_plant_is_the_exact_zoh_of_the_yaw_model():
    """(s + 1)/(s^2 + 1.5 s + 0.5) = 2/(2 s + 1): K = 2, T = 2. One period of a held unit
    rudder from rest: r = K (1 - e^(-h/T)), psi = K (h - T (1 - e^(-h/T)))."""
    model = YawModel(speed_mps=1.0, b2=1.0, b1=1.5, b0=0.5, k1=1.0, k0=1.0)
    h = 0.25
    plant = yaw_plant(model, h)
    x = plant.b * 1.0
    decay = 1.0 - math.exp(-h / 2.0)
    assert plant.rate_row @ x == pytest.approx(2.0 * decay, rel=1e-9)
    assert plant.heading_row @ x == pytest.approx(2.0 * (h - 2.0 * decay), rel=1e-9)
    assert rudder_gain(model) == 1.0

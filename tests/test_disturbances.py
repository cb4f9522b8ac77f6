"""The lake-condition stand-ins: the wave yaw moment (its size, spectrum, seeding, and that the
layer applies it) and the heading-sensor noise."""

import math

import numpy as np
import pytest

from auvsim.errors import InputError
from auvsim.experiments.runner import run_scenario
from auvsim.experiments.scenarios import load_scenario
from auvsim.physics.disturbances import WaveYawMoment
from auvsim.sim.simulation import Simulation


def test_wave_moment_has_the_stated_standard_deviation():
    sampler = WaveYawMoment(std_nm=40.0, peak_period_s=5.0, components=30, seed=3).sampler()
    # the variance of a sum of sinusoids of distinct frequencies is sum a^2 / 2 ...
    assert math.sqrt(np.sum(sampler.amplitudes**2) / 2.0) == pytest.approx(40.0, rel=1e-12)
    # ... and a long record shows it
    t = np.arange(0.0, 20000.0, 0.37)
    samples = np.array([sampler.yaw_moment(x) for x in t])
    assert np.std(samples) == pytest.approx(40.0, rel=0.03)
    assert abs(np.mean(samples)) < 1.0


def test_wave_spectrum_peaks_at_the_peak_period_and_is_seeded():
    a = WaveYawMoment(10.0, 5.0, components=51, seed=1).sampler()
    peak = a.frequencies[np.argmax(a.amplitudes)]
    assert peak == pytest.approx(2.0 * math.pi / 5.0, rel=0.03)  # PM peaks at w_p exactly
    b = WaveYawMoment(10.0, 5.0, components=51, seed=1).sampler()
    c = WaveYawMoment(10.0, 5.0, components=51, seed=2).sampler()
    assert a.yaw_moment(12.3) == b.yaw_moment(12.3)
    assert a.yaw_moment(12.3) != c.yaw_moment(12.3)


def test_bad_wave_input_is_named():
    with pytest.raises(InputError, match="peak_period_s"):
        WaveYawMoment(10.0, 0.1)
    with pytest.raises(InputError, match="std_nm"):
        WaveYawMoment(-1.0, 5.0)


def test_the_layer_applies_the_wave_moment(sailfish):
    """At the same state and time, the layer's yaw moment with the waves minus without them is
    the wave moment at that time."""
    import mujoco

    sampler = WaveYawMoment(std_nm=25.0, peak_period_s=4.0, seed=5).sampler()
    wrenches = []
    for disturbance in (sampler, None):
        sim = Simulation(sailfish, disturbance=disturbance)
        with sim.layer:
            sim.reset(0.3, 1.5)
            sim.data.time = 7.25
            mujoco.mj_forward(sim.model, sim.data)
            wrenches.append(sim.layer.wrench.copy())
    difference = wrenches[0] - wrenches[1]
    assert difference[5] == pytest.approx(sampler.yaw_moment(7.25), rel=1e-12)
    np.testing.assert_array_equal(difference[:5], 0.0)
    assert abs(difference[5]) > 1.0


def test_scenario_wave_size_and_heading_noise(sailfish):
    scenario = load_scenario("lake_40")
    waves = scenario.waves.for_vehicle(sailfish, 0.5)
    full_rudder = abs(sailfish.coefficients.get("N_uudr")) * 0.25 * sailfish.spec.rudder.limit_rad
    assert waves.std_nm == pytest.approx(0.12 * full_rudder, rel=1e-12)
    result = run_scenario(scenario, "pid", sailfish)
    t = result.trajectory
    noise = t["measured_heading_deg"] - t["heading_deg"]  # both at the same sample
    noise = (noise + 180.0) % 360.0 - 180.0
    assert np.std(noise) == pytest.approx(0.3, rel=0.15)

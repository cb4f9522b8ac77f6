"""The lake-condition stand-ins: the wave yaw moment (its size, spectrum, seeding, and that the
layer applies it) and the heading-sensor noise."""

import dataclasses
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


def test_the_compiled_callback_evaluates_the_wave_moment(sailfish):
    """A WaveSampler no longer needs the Python callback: the kernel's sum (compiled, in
    component order) equals numpy's np.dot of np.sin to 1e-12 of sum |a_i| (the two differ
    only in the order of the sum and the last bit of each sine), at many times."""
    import mujoco

    sampler = WaveYawMoment(std_nm=25.0, peak_period_s=4.0, components=200, seed=5).sampler()
    scale = float(np.sum(np.abs(sampler.amplitudes)))
    sim = Simulation(sailfish, disturbance=sampler)
    with sim.layer:
        assert sim.layer.native
        sim.reset(0.3, 1.5)
        for t in np.linspace(0.0, 3600.0, 97):
            sim.data.time = t
            mujoco.mj_forward(sim.model, sim.data)
            assert abs(sim.layer.extra_wrench[5] - sampler.yaw_moment(t)) <= 1e-12 * scale, t


def test_lake_40_runs_alike_through_the_compiled_and_the_numpy_moment(monkeypatch):
    """60 s of lake_40 with PID: the compiled wave moment against the former path (the same
    sampler called from Python, numpy's sum written into the layer's extra wrench). The
    moments differ in the last bits only, so every recorded column agrees to 1e-9 (relative
    or absolute)."""
    from auvsim.physics.disturbances import WaveSampler

    scenario = dataclasses.replace(load_scenario("lake_40"), duration_s=60.0)
    compiled = run_scenario(scenario, "pid").trajectory

    def numpy_sampler(self: WaveYawMoment):  # a plain callable: the layer calls it in Python
        inner = WaveSampler(self)
        return lambda t, wrench: inner(t, wrench)

    monkeypatch.setattr(WaveYawMoment, "sampler", numpy_sampler)
    numpy_path = run_scenario(scenario, "pid").trajectory
    assert len(numpy_path) == len(compiled) == round(60.0 / scenario.control_period_s) + 1
    for column in compiled.columns:
        np.testing.assert_allclose(
            compiled[column], numpy_path[column], rtol=1e-9, atol=1e-9, err_msg=column
        )
    # teeth: the waves do act (without them the heading differs by far more)
    calm = run_scenario(dataclasses.replace(scenario, waves=None), "pid").trajectory
    assert np.max(np.abs(calm["heading_deg"] - compiled["heading_deg"])) > 1e-3

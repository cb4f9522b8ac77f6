"""The water model against known answers: Airy theory, the spectra's moments, Lamb-Oseen,
the profiles' formulas, finite differences of the field itself for its gradient and time
derivative, the CurrentField for the uniform kind."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.signal import welch

from auvsim.errors import InputError
from auvsim.physics.currents import CurrentChange, CurrentField, CurrentSpec
from auvsim.physics.water import kinds as wk
from auvsim.physics.water import waves as ww
from auvsim.physics.water.field import WaterField, WaterSpec

G = ww.G


def field(*parts):
    return WaterField(WaterSpec(parts))


def numeric_gradient(f: WaterField, p: np.ndarray, t: float, h: float) -> np.ndarray:
    grad = np.empty((3, 3))
    for j in range(3):
        e = np.zeros(3)
        e[j] = h
        grad[:, j] = (f.velocity(p + e, t) - f.velocity(p - e, t)) / (2 * h)
    return grad


def numeric_rate(f: WaterField, p: np.ndarray, t: float, h: float) -> np.ndarray:
    return (f.velocity(p, t + h) - f.velocity(p, t - h)) / (2 * h)


# --- Airy waves ----------------------------------------------------------------------------
@pytest.mark.parametrize("period_s, depth_m", [(2.0, math.inf), (6.0, 100.0), (10.0, 20.0),
                                               (12.0, 5.0)])  # fmt: skip
def test_dispersion_relation_against_a_bracketing_root_finder(period_s, depth_m):
    w = 2 * math.pi / period_s
    k = ww.wavenumber(w, depth_m)
    if math.isinf(depth_m):
        assert k == pytest.approx(w * w / G, rel=1e-15)
    else:
        oracle = brentq(lambda k: G * k * math.tanh(k * depth_m) - w * w, 1e-9, 100.0,
                        xtol=1e-15, rtol=1e-15)  # fmt: skip
        assert k == pytest.approx(oracle, rel=1e-12)


def test_shallow_water_waves_travel_at_sqrt_gd():
    d = 2.0
    w = 2 * math.pi / 60.0  # k d = 0.05
    c = w / ww.wavenumber(w, d)
    assert c == pytest.approx(math.sqrt(G * d), rel=1e-3)  # c^2 = g d (1 - (kd)^2/3 ...)


@pytest.mark.parametrize("depth_m", [math.inf, 15.0])
def test_orbital_velocity_decays_with_depth_as_airy_theory_says(depth_m):
    wave = ww.RegularWave(1.0, 5.0, direction_deg=30.0, water_depth_m=depth_m)
    f = field(wave)
    k = ww.wavenumber(2 * math.pi / 5.0, depth_m)
    times = np.linspace(0.0, 5.0, 401)
    for z in (0.0, 2.0, 6.0):
        u = np.array([f.velocity(np.array([3.0, -2.0, z]), t) for t in times])
        horizontal = np.max(np.hypot(u[:, 0], u[:, 1]))
        vertical = np.max(np.abs(u[:, 2]))
        aw = 0.5 * 2 * math.pi / 5.0
        if math.isinf(depth_m):
            expect_h = expect_v = aw * math.exp(-k * z)
        else:
            expect_h = aw * math.cosh(k * (depth_m - z)) / math.sinh(k * depth_m)
            expect_v = aw * math.sinh(k * (depth_m - z)) / math.sinh(k * depth_m)
        assert horizontal == pytest.approx(expect_h, rel=1e-4)  # the time grid's resolution
        assert vertical == pytest.approx(expect_v, rel=1e-4)
        # the horizontal velocity is along the direction of travel
        i = np.argmax(np.hypot(u[:, 0], u[:, 1]))
        assert math.degrees(math.atan2(u[i, 1], u[i, 0])) % 180 == pytest.approx(30.0, abs=1e-9)


def test_surface_moves_with_the_water_and_the_flow_is_irrotational_and_divergence_free():
    wave = ww.RegularWave(0.8, 4.0, direction_deg=-60.0, phase_deg=20.0, water_depth_m=12.0)
    f = field(wave)
    (a, w, k, cb, sb, eps, _), = wave.components_array()

    def eta(x, y, t):
        return a * math.cos(k * (x * cb + y * sb) - w * t + eps)

    for x, y, t in ((0.0, 0.0, 0.3), (4.0, -7.0, 2.1)):
        deta_dt = (eta(x, y, t + 1e-5) - eta(x, y, t - 1e-5)) / 2e-5
        w_up = -f.velocity(np.array([x, y, 0.0]), t)[2]
        assert w_up == pytest.approx(deta_dt, rel=1e-8)  # the kinematic surface condition
        p = np.array([x, y, 3.0])
        g = numeric_gradient(f, p, t, 1e-4)
        assert abs(np.trace(g)) < 1e-8
        np.testing.assert_allclose(g - g.T, 0.0, atol=1e-8)
        np.testing.assert_allclose(f.sample(p, t).time_derivative, numeric_rate(f, p, t, 1e-5),
                                   rtol=1e-7, atol=1e-10)  # fmt: skip


@pytest.mark.parametrize("gamma, spreading", [(1.0, None), (3.3, None), (3.3, 10.0)])
def test_generated_sea_has_its_hs_and_its_peak_at_tp(gamma, spreading):
    """Hs = 4 sqrt(m0) of the elevation record at a point within 3 %, and the record's
    spectrum (Welch) peaks at Tp within one frequency bin of the estimate."""
    sea = ww.IrregularSea(hs_m=2.0, tp_s=8.0, gamma=gamma, spreading_s=spreading,
                          components=200, seed=4)  # fmt: skip
    rows = sea.components_array()
    dt, n = 0.25, 2**16  # 4.5 h
    t = np.arange(n) * dt
    x, y = 30.0, -12.0
    theta = (rows[:, 2] * (x * rows[:, 3] + y * rows[:, 4]))[:, None] - rows[:, 1][:, None] * t
    eta = (rows[:, 0][:, None] * np.cos(theta + rows[:, 5][:, None])).sum(axis=0)
    assert 4 * np.std(eta) == pytest.approx(2.0, rel=0.03)
    freq, psd = welch(eta, fs=1 / dt, nperseg=512)  # bins of 6 % of the peak frequency
    peak = freq[np.argmax(psd)]
    assert abs(peak - 1 / 8.0) <= freq[1]
    if spreading is None:
        np.testing.assert_allclose(rows[:, 3], 1.0)
    else:  # cos-2s: mean resultant length of the directions = s / (s + 1)
        r = abs(np.mean(rows[:, 3] + 1j * rows[:, 4]))
        assert r == pytest.approx(10.0 / 11.0, abs=0.02)


def test_spectrum_integrates_to_hs_squared_over_16():
    for gamma in (1.0, 2.0, 3.3, 5.0):
        sea = ww.IrregularSea(1.5, 7.0, gamma=gamma)
        w = np.linspace(0.05, 20.0, 400_001)
        m0 = np.trapezoid(sea.spectrum(w), w)
        assert 4 * math.sqrt(m0) == pytest.approx(1.5, rel=0.01)  # DNV's A_gamma: within 1 %


def test_same_seed_same_sea_other_seed_other_sea():
    a = ww.IrregularSea(1.0, 6.0, spreading_s=5.0, seed=1).components_array()
    b = ww.IrregularSea(1.0, 6.0, spreading_s=5.0, seed=1).components_array()
    c = ww.IrregularSea(1.0, 6.0, spreading_s=5.0, seed=2).components_array()
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)


def test_wmo_sea_states_map_to_the_middle_of_their_band():
    sea = ww.wmo_sea(3, direction_deg=45.0, seed=7)
    assert sea.hs_m == pytest.approx(0.875)
    # fully developed Pierson-Moskowitz: Hs = 0.21 U^2/g and Tp = 2 pi U / (0.877 g)
    u = math.sqrt(0.875 * G / 0.21)
    assert sea.tp_s == pytest.approx(2 * math.pi * u / (0.877 * G), rel=1e-12)
    with pytest.raises(InputError, match="WMO sea state"):
        ww.wmo_sea(10)


# --- currents with gradients ---------------------------------------------------------------
def test_lamb_oseen_eddy_velocity_vorticity_and_centripetal_acceleration():
    gamma, rc = 2000.0, 150.0
    eddy = wk.LambOseenEddy(gamma, rc, north_m=100.0, east_m=-50.0)
    f = field(eddy)
    for r in (1e-3, 30.0, 150.0, 168.1, 600.0):
        p = np.array([100.0 + r * math.cos(0.7), -50.0 + r * math.sin(0.7), 40.0])
        s = f.sample(p, 0.0)
        v_theta = gamma / (2 * math.pi * r) * -math.expm1(-((r / rc) ** 2))
        e_theta = np.array([-math.sin(0.7), math.cos(0.7), 0.0])  # clockwise from above
        np.testing.assert_allclose(s.velocity, v_theta * e_theta, rtol=1e-12, atol=1e-15)
        vorticity = gamma / (math.pi * rc**2) * math.exp(-(r / rc) ** 2)
        assert 2 * s.rotation_rate[2] == pytest.approx(vorticity, rel=1e-9)
        e_r = np.array([math.cos(0.7), math.sin(0.7), 0.0])
        np.testing.assert_allclose(s.acceleration, -v_theta**2 / r * e_r, rtol=1e-9,
                                   atol=1e-18)  # fmt: skip
        np.testing.assert_allclose(s.gradient, numeric_gradient(f, p, 0.0, 1e-3),
                                   rtol=1e-6, atol=1e-12)  # fmt: skip
    assert eddy.peak_speed_mps == pytest.approx(
        max(gamma / (2 * math.pi * r) * (1 - math.exp(-(r / rc) ** 2))
            for r in np.linspace(1, 500, 200_001)), rel=1e-9)  # fmt: skip


def test_a_drifting_eddy_moves_its_pattern_and_dv_dt_says_so():
    eddy = wk.LambOseenEddy(500.0, 40.0, drift_north_mps=0.3, drift_east_mps=-0.2)
    f = field(eddy)
    p = np.array([25.0, 10.0, 3.0])
    np.testing.assert_allclose(f.velocity(p + np.array([3.0, -2.0, 0.0]), 10.0), f.velocity(p, 0.0),
                               rtol=1e-12)  # fmt: skip
    np.testing.assert_allclose(f.sample(p, 4.0).time_derivative, numeric_rate(f, p, 4.0, 1e-3),
                               rtol=1e-6)  # fmt: skip


def test_linear_shear_has_vorticity_minus_its_rate():
    f = field(wk.LinearShear(0.4, 30.0, 0.02, north_m=5.0, east_m=5.0))
    s = f.sample(np.array([5.0, 5.0, 10.0]), 0.0)
    np.testing.assert_allclose(s.velocity, 0.4 * np.array([math.cos(math.pi / 6),
                                                          math.sin(math.pi / 6), 0.0]))  # fmt: skip
    assert 2 * s.rotation_rate[2] == pytest.approx(-0.02, rel=1e-12)
    # 10 m to starboard of the flow the water is 0.2 m/s faster
    side = np.array([5.0 - 10 * math.sin(math.pi / 6), 5.0 + 10 * math.cos(math.pi / 6), 0.0])
    assert np.linalg.norm(f.velocity(side, 0.0)) == pytest.approx(0.6, rel=1e-12)
    np.testing.assert_allclose(s.acceleration, 0.0, atol=1e-17)  # steady, along its streamlines


def test_depth_profiles_follow_their_formulas_and_gradients():
    power = wk.PowerLawProfile(1.2, 0.0, 40.0)
    log = wk.LogProfile(0.8, 90.0, 30.0, reference_height_m=2.0, roughness_m=0.01)
    table = wk.TabulatedProfile(((0.0, 1.0, 0.0), (10.0, 0.6, 90.0), (50.0, 0.2, 90.0)))
    for z in (0.5, 12.0, 39.0):
        assert field(power).velocity(np.array([0, 0, z]), 0)[0] == pytest.approx(
            1.2 * ((40 - z) / 40) ** (1 / 7), rel=1e-13)
    for z in (1.0, 20.0, 29.5):
        assert field(log).velocity(np.array([0, 0, z]), 0)[1] == pytest.approx(
            0.8 * math.log((30 - z) / 0.01) / math.log(2.0 / 0.01), rel=1e-13)
    np.testing.assert_allclose(field(table).velocity(np.array([0, 0, 5.0]), 0),
                               [0.5, 0.3, 0.0], atol=1e-15)  # fmt: skip
    np.testing.assert_allclose(field(table).velocity(np.array([0, 0, 80.0]), 0),
                               [0.0, 0.2, 0.0], atol=1e-15)  # fmt: skip
    for part, z in ((power, 7.0), (log, 11.0), (table, 30.0)):
        f, p = field(part), np.array([1.0, 2.0, z])
        np.testing.assert_allclose(f.sample(p, 0.0).gradient, numeric_gradient(f, p, 0.0, 1e-4),
                                   rtol=1e-6, atol=1e-12)  # fmt: skip


def test_tide_modulates_a_kind_and_its_time_derivative():
    tide = wk.Tide(period_s=3600.0, amplitude=0.8, phase_deg=30.0, mean=0.2)
    f = field(wk.LinearShear(0.5, 45.0, 0.01, tide=tide))
    p = np.array([3.0, 4.0, 5.0])
    for t in (0.0, 700.0, 2500.0):
        factor = 0.2 + 0.8 * math.cos(2 * math.pi * t / 3600.0 + math.radians(30.0))
        steady = field(wk.LinearShear(0.5, 45.0, 0.01)).velocity(p, t)
        np.testing.assert_allclose(f.velocity(p, t), factor * steady, rtol=1e-13)
        np.testing.assert_allclose(f.sample(p, t).time_derivative, numeric_rate(f, p, t, 1e-2),
                                   rtol=1e-7)  # fmt: skip


def test_the_kernels_uniform_current_is_the_current_field():
    changes = (CurrentChange(5.0, 0.7, 20.0, -0.02), CurrentChange(9.0, 0.0, 20.0))
    spec = CurrentSpec(0.3, 350.0, 0.05, changes=changes, ramp_s=3.0)
    f, reference = field(spec), CurrentField(spec)
    for t in np.linspace(0.0, 14.0, 141):
        reference.update(t)
        s = f.sample(np.array([10.0, 3.0, 7.0]), t)
        np.testing.assert_allclose(s.velocity, reference.velocity_ned, rtol=1e-14, atol=1e-16)
        np.testing.assert_allclose(s.time_derivative, reference.acceleration_ned,
                                   rtol=1e-13, atol=1e-15)  # fmt: skip


def test_sum_of_parts_is_the_sum_of_their_fields():
    parts = (wk.LinearShear(0.2, 10.0, 0.005), wk.LambOseenEddy(300.0, 50.0, 20.0, 0.0),
             ww.RegularWave(0.5, 6.0, 80.0), CurrentSpec(0.1, 200.0))  # fmt: skip
    p, t = np.array([12.0, -3.0, 4.0]), 3.7
    total = field(*parts).sample(p, t)
    np.testing.assert_allclose(total.velocity, sum(field(q).velocity(p, t) for q in parts),
                               rtol=1e-13)  # fmt: skip
    # the material derivative is of the sum, not the sum of the parts' own (cross terms)
    steady = [q for q in parts if not isinstance(q, ww.RegularWave)]
    g = sum(field(q).sample(p, t).gradient for q in steady)
    v = sum(field(q).velocity(p, t) for q in steady)
    dvdt = sum(field(q).sample(p, t).time_derivative for q in parts)
    np.testing.assert_allclose(total.acceleration, dvdt + g @ v, rtol=1e-12, atol=1e-16)


@pytest.mark.parametrize("make, name", [
    (lambda: wk.LambOseenEddy(100.0, 0.5), "eddy core_radius_m"),
    (lambda: wk.LinearShear(0.5, 0.0, 0.5), "shear rate_per_s"),
    (lambda: wk.PowerLawProfile(0.5, 0.0, 0.5), "power_law water_depth_m"),
    (lambda: wk.LogProfile(0.5, 0.0, 20.0, reference_height_m=0.0001), "reference_height_m"),
    (lambda: wk.TabulatedProfile(((5.0, 1.0, 0.0), (5.0, 1.0, 0.0))), r"rows\[1\].depth_m"),
    (lambda: wk.Tide(period_s=10.0), "tide period_s"),
    (lambda: ww.IrregularSea(30.0, 8.0), "sea hs_m"),
    (lambda: ww.IrregularSea(1.0, 8.0, gamma=0.5), "sea gamma"),
    (lambda: ww.IrregularSea(1.0, 8.0, components=0), "sea components"),
    (lambda: ww.RegularWave(1.0, 100.0), "regular wave period_s"),
])  # fmt: skip
def test_bad_values_are_refused_naming_the_field(make, name):
    with pytest.raises(InputError, match=name):
        make()

"""The water's effect on a hull, against known answers: strip theory on a spheroid against
an independent quadrature of the slender-body integral and its long-wave limit, a body of the
water's density carried along by an accelerating current, an eddy and a wave, and the yaw
moment the vorticity of a shear current gives a hull held still."""

import math

import mujoco
import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

from auvsim.physics.coefficients import CoefficientSet
from auvsim.physics.currents import CurrentChange, CurrentSpec
from auvsim.physics.plugin import HydrodynamicLayer
from auvsim.physics.water import kinds as wk
from auvsim.physics.water import waves as ww
from auvsim.physics.water.field import WaterField, WaterSpec
from auvsim.sim.simulation import Simulation

RHO = 1025.0
A, B = 0.8, 0.095  # the spheroid's semi-axes (a REMUS-sized body)
VOLUME = 4.0 / 3.0 * math.pi * A * B * B
DEPTH = 5.0
MODEL = """
<mujoco>
  <option timestep="{dt}" integrator="RK4" gravity="0 0 -9.81" density="0" viscosity="0"/>
  <worldbody>
    <body name="hull" pos="0 0 -{depth}">
      <freejoint/>
      <inertial pos="1e-6 0 0" mass="{mass}" diaginertia="0.3 6 6"/>
      <body><joint name="rudder" type="hinge" axis="0 0 1"/>
        <inertial pos="0 0 0" mass="1e-6" diaginertia="1e-9 1e-9 1e-9"/></body>
      <body><joint name="stern_plane" type="hinge" axis="0 1 0"/>
        <inertial pos="0 0 0" mass="1e-6" diaginertia="1e-9 1e-9 1e-9"/></body>
    </body>
  </worldbody>
</mujoco>
"""


def radius(x):
    return B * math.sqrt(max(0.0, 1.0 - (x / A) ** 2))


def spheroid_added_mass() -> dict[str, float]:
    """Strip theory's added masses of the spheroid (m_a = rho pi R^2, a circle's), so that
    the layer's uniform part and the strips are one slender-body model."""
    m_a = RHO * math.pi * B * B
    sway = quad(lambda x: m_a * (1 - (x / A) ** 2), -A, A)[0]
    yaw = quad(lambda x: x * x * m_a * (1 - (x / A) ** 2), -A, A)[0]
    return {"X_udot": -0.05 * RHO * VOLUME, "Y_vdot": -sway, "Z_wdot": -sway,
            "K_pdot": -0.01, "M_qdot": -yaw, "N_rdot": -yaw}  # fmt: skip


def spheroid_stations(n: int) -> np.ndarray:
    h = 2 * A / n
    x = -A + h * (np.arange(n) + 0.5)
    area = np.pi * B * B * np.clip(1 - (x / A) ** 2, 0, None)
    return np.column_stack([x, RHO * area * h, 2 * RHO * area * h])


def spheroid_layer(water: WaterSpec, stations: int, dt: float = 0.005):
    mass = RHO * VOLUME
    m = mujoco.MjModel.from_xml_string(MODEL.format(dt=dt, depth=DEPTH, mass=mass))
    d = mujoco.MjData(m)
    coefficients = CoefficientSet("spheroid", RHO, 2 * A, "test", spheroid_added_mass(), {},
                                  "spheroid test")  # fmt: skip
    total_mass = float(m.body_subtreemass[m.body("hull").id])
    buoyancy = total_mass * 9.81  # the water's density: neutrally buoyant
    layer = HydrodynamicLayer(m, d, coefficients, buoyancy, WaterField(water),
                              stations=spheroid_stations(stations) if stations else None)
    return m, d, layer


def airy_acceleration(x: float, t: float, height: float, omega: float, beta: float):
    """dv/dt (NED) of a deep-water Airy wave at (x, 0, DEPTH): written out here, not taken
    from the code (theta = k x cos(beta) - w t)."""
    k = omega * omega / ww.G
    a = 0.5 * height
    theta = k * x * math.cos(beta) - omega * t
    decay = a * omega * omega * math.exp(-k * DEPTH)
    horizontal = decay * math.sin(theta)
    return np.array([horizontal * math.cos(beta), horizontal * math.sin(beta),
                     decay * math.cos(theta)])  # fmt: skip


@pytest.mark.parametrize("wavelength_over_length", [0.75, 1.5, 3.0, 10.0, 40.0])
@pytest.mark.parametrize("beta_deg", [45.0, 90.0, 150.0])
def test_strip_theory_on_a_spheroid_is_the_slender_body_integral(wavelength_over_length,
                                                                  beta_deg):  # fmt: skip
    """Sway and heave force, yaw and pitch moment on a spheroid held still (heading north)
    in a regular wave: the slender-body integral int (rho A + m_a) a(x) dx (and x times it),
    by adaptive quadrature of the Airy acceleration, to 0.1 % of the long-wave force scale;
    heave plus the waves' steady convective acceleration at the CB, (v . grad) v =
    -k (a w e^(-k z))^2 (NED, up) on the whole int (rho A + m_a) dx (docs/physics.md, "The
    waves' mean pull"): uniform, so no moment."""
    wavelength = wavelength_over_length * 2 * A
    omega = math.sqrt(ww.G * 2 * math.pi / wavelength)
    wave = ww.RegularWave(0.3, 2 * math.pi / omega, direction_deg=beta_deg)
    m, d, layer = spheroid_layer(WaterSpec((wave,)), stations=400)
    t = 1.3
    d.time = t
    with layer:
        mujoco.mj_forward(m, d)
    beta = math.radians(beta_deg)

    def integral(axis, weight):
        section = lambda x: 2 * RHO * math.pi * radius(x) ** 2  # noqa: E731
        f = lambda x: weight(x) * section(x) * airy_acceleration(x, t, 0.3, omega, beta)[axis]  # noqa: E731
        return quad(f, -A, A, limit=400, epsabs=1e-12)[0]

    sway, heave = integral(1, lambda x: 1.0), integral(2, lambda x: 1.0)
    k = omega * omega / ww.G
    convective = -k * (0.15 * omega * math.exp(-k * DEPTH)) ** 2
    heave += 2 * RHO * VOLUME * convective  # int 2 rho pi r^2 dx = 2 rho V
    yaw, pitch = integral(1, lambda x: x), integral(2, lambda x: -x)
    scale = 2 * RHO * VOLUME * 0.5 * 0.3 * omega * omega * math.exp(-(omega**2) / ww.G * DEPTH)
    wrench = layer.wrench
    assert wrench[1] == pytest.approx(sway, abs=1e-3 * scale)
    assert wrench[2] == pytest.approx(heave, abs=1e-3 * scale)
    assert wrench[5] == pytest.approx(yaw, abs=1e-3 * scale * A)
    assert wrench[4] == pytest.approx(pitch, abs=1e-3 * scale * A)
    if wavelength_over_length >= 40:  # the long-wave limit: (rho V + m_a) a at the centre
        a0 = airy_acceleration(0.0, t, 0.3, omega, beta)
        assert wrench[1] == pytest.approx(2 * RHO * VOLUME * a0[1], abs=3e-3 * scale)
        assert wrench[2] == pytest.approx(2 * RHO * VOLUME * (a0[2] + convective),
                                          abs=3e-3 * scale)  # fmt: skip
    if beta_deg == 90.0:  # a beam sea on a symmetric hull: no yaw moment
        assert abs(wrench[5]) < 1e-9 * scale


def test_without_stations_a_short_wave_acts_only_through_the_centre():
    """The strips are what gives a short wave its yaw moment: without them the layer sees
    only the uniform part at the CB (and the spheroid's symmetric M_A gives no moment)."""
    wavelength = 2.4  # 1.5 body lengths
    omega = math.sqrt(ww.G * 2 * math.pi / wavelength)
    wave = ww.RegularWave(0.3, 2 * math.pi / omega, direction_deg=45.0)
    scale = 2 * RHO * VOLUME * 0.15 * omega**2 * math.exp(-(omega**2) / ww.G * DEPTH) * A
    moments = []
    for stations in (0, 200):
        m, d, layer = spheroid_layer(WaterSpec((wave,)), stations)
        d.time = 0.4
        with layer:
            mujoco.mj_forward(m, d)
        moments.append(abs(layer.wrench[5]))
    assert moments[0] < 1e-12 * scale
    assert moments[1] > 0.05 * scale


def follow(water: WaterSpec, duration: float, start: np.ndarray, stations: int = 50):
    """Run the neutrally buoyant spheroid (no forces but the water's inertia) from the
    water's velocity at `start` (NED); returns its path (NED positions) and the times."""
    m, d, layer = spheroid_layer(water, stations)
    field = WaterField(water)
    d.qpos[0:3] = start * [1, -1, -1]
    d.qvel[0:3] = field.velocity(start, 0.0) * [1, -1, -1]
    path, times = [], []
    with layer:
        mujoco.mj_forward(m, d)
        while d.time < duration - 1e-9:
            mujoco.mj_step(m, d)
            path.append(d.qpos[0:3] * [1, -1, -1])
            times.append(d.time)
    return np.array(path), np.array(times), field


def particle_path(field: WaterField, start: np.ndarray, times: np.ndarray) -> np.ndarray:
    sol = solve_ivp(lambda t, p: field.velocity(p, t), (0.0, times[-1]), start,
                    t_eval=times, rtol=1e-11, atol=1e-12)  # fmt: skip
    return sol.y.T


def test_a_body_of_the_waters_density_is_carried_by_an_accelerating_current():
    ramp = CurrentSpec(0.0, 30.0, changes=(CurrentChange(1.0, 0.5, 30.0),), ramp_s=2.0)
    start = np.array([0.0, 0.0, DEPTH])
    path, times, field = follow(WaterSpec((ramp,)), 5.0, start)
    expect = particle_path(field, start, times)
    np.testing.assert_allclose(path, expect, atol=1e-6)  # m, after 1.9 m of travel
    assert np.linalg.norm(path[-1] - start) > 1.5


def test_a_body_of_the_waters_density_circles_with_an_eddy():
    """Its only force is (rho V + M_A) Dv/Dt: the centripetal acceleration of the eddy's
    water keeps it on the water's circle (40 m radius, 0.65 m/s, 200 s: half a turn)."""
    eddy = wk.LambOseenEddy(300.0, 50.0)
    start = np.array([40.0, 0.0, DEPTH])
    path, times, field = follow(WaterSpec((eddy,)), 200.0, start, stations=20)
    expect = particle_path(field, start, times)
    radius_drift = np.abs(np.hypot(path[:, 0], path[:, 1]) - 40.0).max()
    assert radius_drift < 0.01  # m: 0.025 % of the radius
    assert np.abs(path - expect).max() < 0.05


def test_a_body_of_the_waters_density_follows_a_long_waves_orbit():
    """A 40 m wave (25 body lengths), one period. Horizontally the body stays within 1 % of
    the orbit radius r of the water particle's path. Vertically linear theory drives it with
    dv/dt, not Dv/Dt: the convective k (a w)^2 exp(-2 k z) it omits (second order in the
    steepness, upward on average) lets the body sink against the particle by at most
    t^2/2 times it (docs/physics.md)."""
    length = 40.0
    k = 2 * math.pi / length
    wave = ww.RegularWave(0.5, math.sqrt(2 * math.pi * length / ww.G), direction_deg=20.0)
    start = np.array([0.0, 0.0, DEPTH])
    path, times, field = follow(WaterSpec((wave,)), wave.period_s, start)
    expect = particle_path(field, start, times)
    orbit = 0.25 * math.exp(-k * DEPTH)
    assert np.abs(path[:, :2] - expect[:, :2]).max() < 0.01 * orbit
    convective = k * (orbit * 2 * math.pi / wave.period_s) ** 2
    sink = path[:, 2] - expect[:, 2]
    assert np.all(sink <= 0.5 * convective * times**2 + 1e-4 * orbit)
    assert np.ptp(expect[:, 2]) == pytest.approx(2 * orbit, rel=0.02)  # it did orbit


def test_a_hull_held_still_in_a_shear_current_yaws_as_linear_theory_predicts(remus):
    """A current of U toward the south whose speed grows at s per metre to the west of it
    (to starboard of the flow) rotates at -s/2 about the down axis; a hull heading north
    held in it sees u_r = U and r_r = s/2, so N = N_ur U s/2 and Y = Y_ur U s/2 (to first
    order in s; the quadratic N_r|r| term is 5e-5 of it at this s)."""
    u, s = 1.0, 2e-6
    sim = Simulation(remus, WaterSpec((wk.LinearShear(u, 180.0, s),)))
    sim.reset(0.0, 0.0, 10.0)
    sim.data.qvel[:] = 0.0
    with sim.layer:
        mujoco.mj_forward(sim.model, sim.data)
    np.testing.assert_allclose(sim.layer.nu_r, [u, 0, 0, 0, 0, s / 2], atol=1e-15)
    c = remus.coefficients
    assert sim.layer.wrench[5] == pytest.approx(c.get("N_ur") * u * s / 2, rel=2e-4)
    # the sway force also carries M_A's part of the (steady) water: none, so Y_ur alone
    assert sim.layer.wrench[1] == pytest.approx(c.get("Y_ur") * u * s / 2, rel=2e-4)



def test_a_body_of_the_waters_density_does_not_sink_under_waves():
    """Issue #13's sinking sea runs (docs/physics.md, "The waves' mean pull"): a body riding
    the orbit must feel the particle's Dv/Dt = dv/dt + (v . grad) v. With dv/dt alone it
    sinks against the particle as c t^2 / 2, c = k (a w exp(-k z))^2 (in deep water
    (v . grad) v = grad |v|^2 / 2 is that steady upward c): 0.16 m in two periods of this
    0.5 m wave, 1.4 orbit radii. With Dv/Dt it stays on the particle's path to 2 % of the
    radius, vertically as horizontally, at both heights."""
    length = 40.0
    k = 2 * math.pi / length
    start = np.array([0.0, 0.0, DEPTH])
    for height in (0.5, 0.25):
        wave = ww.RegularWave(height, math.sqrt(2 * math.pi * length / ww.G), direction_deg=20.0)
        path, times, field = follow(WaterSpec((wave,)), 2 * wave.period_s, start)
        expect = particle_path(field, start, times)
        orbit = height / 2 * math.exp(-k * DEPTH)
        omitted = 0.5 * k * (orbit * 2 * math.pi / wave.period_s) ** 2 * times[-1] ** 2
        assert omitted > 0.5 * orbit  # dv/dt alone: 25 times the bound below, or more
        assert np.abs(path - expect).max() < 0.02 * orbit

"""Navigation sensors and dead reckoning against known answers: noise statistics within
chi-square and normal confidence bounds of the configured sigmas, a bias random walk's
variance growing as sigma^2 t, a step in the truth appearing at the stated latency and held
between samples, DVL bottom lock and GNSS fixes where their rules say, dead reckoning with
perfect sensors matching the true track within the trapezoidal rule's error bound, and a
heading bias b rotating the dead-reckoned track by b (error 2 sin(b/2) d, cross-track sin(b) d).
"""

import dataclasses
import math

import numpy as np
import pytest
from scipy import stats

from auvsim.errors import InputError
from auvsim.experiments.runner import run_scenario
from auvsim.experiments.scenarios import load_scenario, parse_scenario
from auvsim.navigation.dead_reckoning import drift_metrics
from auvsim.navigation.sensors import Ahrs, DepthSensor, Dvl, Gnss, Gyro, SampleClock
from auvsim.navigation.specs import (
    AhrsSpec,
    DepthSensorSpec,
    DvlSpec,
    GnssSpec,
    GyroSpec,
    SensorSuite,
)
from auvsim.navigation.suite import COLUMNS, Navigation
from auvsim.physics.frames import rotation_from_euler
from auvsim.sim.sample import Sample
from auvsim.sim.simulation import Simulation
from auvsim.vehicles.vehicle import load_vehicle

CONFIDENCE = 1e-4  # two-sided: a correct model fails one such check in 10 000 seeds


def sample(t=0.0, heading=0.0, roll=0.0, pitch=0.0, pos=(0.0, 0.0, 10.0), nu=None, nu_r=None):
    nu = np.zeros(6) if nu is None else np.asarray(nu, float)
    nu_r = nu.copy() if nu_r is None else np.asarray(nu_r, float)
    return Sample(t, np.asarray(pos, float), roll, pitch, heading, nu, nu_r, 0.0, 0.0)


def check_std(errors: np.ndarray, sigma: float) -> None:
    """The sample std of zero-mean errors within the chi-square interval of sigma."""
    n = len(errors)
    lo, hi = stats.chi2.ppf([CONFIDENCE / 2, 1 - CONFIDENCE / 2], n - 1)
    s2 = np.var(errors, ddof=1)
    assert sigma**2 * lo / (n - 1) <= s2 <= sigma**2 * hi / (n - 1), (math.sqrt(s2), sigma)


def check_mean(errors: np.ndarray, mean: float, sigma: float) -> None:
    z = stats.norm.ppf(1 - CONFIDENCE / 2)
    assert abs(np.mean(errors) - mean) <= z * sigma / math.sqrt(len(errors))


def perfect_suite(**changes) -> SensorSuite:
    """Every sensor exact, at 10 Hz (the control rate of the heading runs), no latency."""
    exact = {"rate_hz": 10.0, "latency_s": 0.0}
    suite = SensorSuite(
        seabed_depth_m=50.0,
        ahrs=AhrsSpec(heading_noise_deg=0, heading_bias_deg=0, attitude_noise_deg=0,
                      attitude_bias_deg=0, **exact),
        gyro=GyroSpec(noise_dps=0, bias_dps=0, bias_walk_dps_rts=0, **exact),
        depth=DepthSensorSpec(noise_m=0, **exact),
        dvl=DvlSpec(noise_fraction=0, noise_mps=0, **exact),
        gnss=GnssSpec(noise_m=0, **exact),
    )
    return dataclasses.replace(suite, **changes)


# -- noise statistics ----------------------------------------------------------------------


def test_ahrs_noise_and_bias_have_the_configured_statistics():
    spec = AhrsSpec(heading_noise_deg=0.8, heading_bias_deg=1.5, attitude_noise_deg=0.2,
                    attitude_bias_deg=-0.3, rate_hz=10.0, latency_s=0.0)
    ahrs = Ahrs(spec, np.random.default_rng(1))
    out = []
    for k in range(5000):
        ahrs.update(sample(k * 0.1, heading=math.radians(178.0), roll=0.02, pitch=-0.01))
        out.append((ahrs.roll_rad - 0.02, ahrs.pitch_rad + 0.01, ahrs.heading_rad))
    roll, pitch, heading = np.degrees(np.array(out)).T
    # the heading wraps across 180 deg: its error is taken on the circle
    heading_err = (heading - 178.0 + 180.0) % 360.0 - 180.0
    assert np.any(heading < 0)  # some measurements did cross +-180
    for err, bias, sigma in ((roll, -0.3, 0.2), (pitch, -0.3, 0.2), (heading_err, 1.5, 0.8)):
        check_mean(err, bias, sigma)
        check_std(err - bias, sigma)


def test_depth_dvl_and_gnss_noise_have_the_configured_statistics():
    rng = np.random.default_rng
    depth = DepthSensor(DepthSensorSpec(noise_m=0.05, rate_hz=10.0), rng(2))
    dvl = Dvl(DvlSpec(noise_fraction=0.01, noise_mps=0.004, rate_hz=10.0), 60.0, rng(3))
    gnss = Gnss(GnssSpec(noise_m=2.0, surface_depth_m=1.0, rate_hz=10.0), rng(4))
    nu = np.array([1.2, -0.3, 0.4, 0, 0, 0])
    d, v, g = [], [], []
    for k in range(4000):
        s = sample(k * 0.1, pos=(30.0, -20.0, 0.5), nu=nu)
        depth.update(s), dvl.update(s), gnss.update(s)
        d.append(depth.depth_m - 0.5)
        v.append(dvl.velocity_mps - nu[:3])
        g.append(gnss.position_ne_m - [30.0, -20.0])
    sigma_v = 0.01 * np.linalg.norm(nu[:3]) + 0.004
    for err, sigma in ((np.array(d), 0.05), *((e, sigma_v) for e in np.array(v).T),
                       *((e, 2.0) for e in np.array(g).T)):
        check_mean(err, 0.0, sigma)
        check_std(err, sigma)


@pytest.mark.parametrize(("rate_hz", "read_every_s"), [(10.0, 0.1), (100.0, 1.0)])
def test_gyro_bias_walk_variance_grows_as_sigma_squared_t(rate_hz, read_every_s):
    """Across seeds, the bias at time t has variance walk^2 t, whether every instant is read
    or a 100 Hz gyro is read once a second (its walk steps over the unread instants)."""
    walk_dps = 0.01
    spec = GyroSpec(noise_dps=0.0, bias_dps=0.2, bias_walk_dps_rts=walk_dps, rate_hz=rate_hz)
    checks = {5.0: [], 20.0: []}
    for seed in range(300):
        gyro = Gyro(spec, np.random.default_rng(seed))
        for t in np.arange(0, round(20.0 / read_every_s) + 1) * read_every_s:
            gyro.update(sample(t, nu=[0, 0, 0, 0.1, 0.0, -0.05]))
            if round(t, 6) in checks:
                checks[round(t, 6)].append(np.degrees(gyro.rates_rad_s - [0.1, 0.0, -0.05]))
    for t, values in checks.items():
        errors = np.array(values).ravel()  # three independent axes
        check_mean(errors, 0.2, walk_dps * math.sqrt(t))
        check_std(errors - 0.2, walk_dps * math.sqrt(t))


def test_gyro_white_noise_has_its_std():
    gyro = Gyro(GyroSpec(noise_dps=0.05, bias_walk_dps_rts=0.0, rate_hz=10.0),
                np.random.default_rng(5))
    err = []
    for k in range(3000):
        gyro.update(sample(k * 0.1, nu=[0, 0, 0, 0, 0, 0.2]))
        err.append(np.degrees(gyro.rates_rad_s[2] - 0.2))
    check_mean(np.array(err), 0.0, 0.05)
    check_std(np.array(err), 0.05)


# -- rate, latency and hold ----------------------------------------------------------------


def test_a_step_appears_after_the_latency_and_is_held_between_samples():
    spec = AhrsSpec(heading_noise_deg=0, heading_bias_deg=0, attitude_noise_deg=0,
                    attitude_bias_deg=0, rate_hz=10.0, latency_s=0.25)
    ahrs = Ahrs(spec, np.random.default_rng(0))
    t = np.arange(0, 301) * 0.01  # truth fed every 10 ms
    out = []
    for ti in t:
        ahrs.update(sample(ti, heading=0.3 if ti >= 1.0 - 1e-12 else 0.0))
        out.append(ahrs.heading_rad)
    out = np.array(out)
    first = t[np.argmax(out > 0.15)]
    assert first == pytest.approx(1.25)  # the step at the 1.0 s instant, out 0.25 s later
    np.testing.assert_allclose(out[t < 1.25 - 1e-9], 0.0, atol=1e-15)
    np.testing.assert_allclose(out[t >= 1.25 - 1e-9], 0.3, rtol=1e-15)


def test_a_ramp_is_sampled_at_the_instants_and_held():
    """Read at 100 Hz, a 4 Hz sensor with 0.1 s latency gives, at time t, the truth at the
    instant floor((t - 0.1) / 0.25) * 0.25 (the truth before t = 0 is the initial one); fed
    only every 0.1 s, the truth between feeds is interpolated (exact for a ramp)."""
    for feed_dt in (0.01, 0.1):
        depth = DepthSensor(DepthSensorSpec(noise_m=0.0, rate_hz=4.0, latency_s=0.1),
                            np.random.default_rng(0))
        for k in range(round(5.0 / feed_dt) + 1):
            t = k * feed_dt
            depth.update(sample(t, pos=(0, 0, 10.0 + 2.0 * t)))
            instant = max(math.floor((t - 0.1) / 0.25 + 1e-9) * 0.25, 0.0)
            assert depth.depth_m == pytest.approx(10.0 + 2.0 * instant, abs=1e-9), (feed_dt, t)


def test_sample_clock_gives_only_new_instants():
    clock = SampleClock(rate_hz=2.0, latency_s=0.0)
    got = [clock.feed(k * 0.1, np.array([k * 0.1])) for k in range(12)]
    instants = [round(g[0], 9) for g in got if g is not None]
    assert instants == [0.0, 0.5, 1.0]


# -- DVL bottom lock, GNSS at the surface --------------------------------------------------


@pytest.mark.parametrize(
    ("mode", "seabed", "depth", "locked"),
    [
        ("bottom", 100.0, 20.0, True),  # 80 m altitude, within 90 m
        ("bottom", 100.0, 5.0, False),  # 95 m: beyond the range
        ("bottom", 100.0, 10.0, True),  # 90 m: at the range
        ("bottom", None, 20.0, False),  # no seabed within reach
        ("water", 100.0, 20.0, False),  # water track by choice
    ],
)
def test_dvl_tracks_the_bottom_within_its_range_else_the_water(mode, seabed, depth, locked):
    dvl = Dvl(DvlSpec(mode=mode, noise_fraction=0, noise_mps=0, bottom_range_m=90.0),
              seabed, np.random.default_rng(0))
    over_ground, through_water = [1.5, 0.1, 0.0, 0, 0, 0], [1.2, -0.2, 0.05, 0, 0, 0]
    dvl.update(sample(0.0, pos=(0, 0, depth), nu=over_ground, nu_r=through_water))
    assert dvl.bottom_lock is locked
    expected = over_ground[:3] if locked else through_water[:3]
    np.testing.assert_array_equal(dvl.velocity_mps, expected)


def test_gnss_fixes_only_at_the_surface():
    gnss = Gnss(GnssSpec(noise_m=0.0, surface_depth_m=0.5, rate_hz=1.0), np.random.default_rng(0))
    gnss.update(sample(0.0, pos=(1.0, 2.0, 3.0)))
    assert not gnss.fix and np.all(np.isnan(gnss.position_ne_m))  # submerged: no fix yet
    gnss.update(sample(1.0, pos=(4.0, 5.0, 0.4)))
    assert gnss.fix and list(gnss.position_ne_m) == [4.0, 5.0]
    gnss.update(sample(2.0, pos=(7.0, 8.0, 0.6)))
    assert not gnss.fix and list(gnss.position_ne_m) == [4.0, 5.0]  # the last fix is kept


def test_a_gnss_fix_resets_the_dead_reckoning():
    exact = perfect_suite()
    nav = Navigation(perfect_suite(gnss=GnssSpec(noise_m=0.0, surface_depth_m=2.0, rate_hz=1.0),
                                   ahrs=dataclasses.replace(exact.ahrs, heading_bias_deg=10.0)))
    for k in range(101):  # 10 s north at 1 m/s, at 5 m depth: no fix, the bias drifts it
        t = k * 0.1
        nav.update(sample(t, pos=(t, 0.0, 5.0), nu=[1, 0, 0, 0, 0, 0]))
    assert nav.signals()["dr_error_m"] == pytest.approx(2 * math.sin(math.radians(5)) * 10, 1e-6)
    nav.update(sample(10.1, pos=(10.1, 0.0, 1.0), nu=[1, 0, 0, 0, 0, 0]))  # not yet a 1 s instant
    nav.update(sample(11.0, pos=(11.0, 0.0, 1.0), nu=[1, 0, 0, 0, 0, 0]))  # surfaced: a fix
    row = nav.signals()
    assert row["gnss_fix"] == 1.0 and row["dr_error_m"] == pytest.approx(0.0, abs=1e-9)


# -- dead reckoning ------------------------------------------------------------------------


def test_drift_metrics_by_hand():
    north, east = np.array([0.0, 3.0, 3.0]), np.array([0.0, 0.0, 4.0])
    dr_north, dr_east = north + np.array([0, 0.1, 0.6]), east + np.array([0, 0, 0.8])
    m = drift_metrics(north, east, dr_north, dr_east)
    assert m == pytest.approx({"dr_final_error_m": 1.0, "dr_max_error_m": 1.0,
                               "dr_distance_m": 7.0, "dr_drift_percent": 100 / 7})


def ned_velocity(traj) -> np.ndarray:
    """The true velocity over ground in NED from the recorded body velocity and attitude."""
    out = []
    for i in range(len(traj)):
        angles = [traj[c][i] for c in ("roll_deg", "pitch_deg", "heading_deg")]
        r = rotation_from_euler(*np.radians(angles))
        out.append(r @ [traj["u_mps"][i], traj["v_mps"][i], traj["w_mps"][i]])
    return np.array(out)


def test_dead_reckoning_with_perfect_sensors_follows_the_true_track():
    """Two heading changes with the controller in the loop: the trapezoidal rule's global error
    is at most T h^2 / 12 max|v''| (v the NED velocity over ground, h the DVL period)."""
    base = load_scenario("heading_change")
    scenario = dataclasses.replace(base, duration_s=60.0, sensors=perfect_suite())
    result = run_scenario(scenario, "pid")
    traj = result.trajectory
    v = ned_velocity(traj)[:, :2]
    h = 0.1
    accel2 = np.abs(np.diff(v, 2, axis=0)) / h**2
    bound = 60.0 * h**2 / 12.0 * float(np.max(accel2)) * 2.0  # 2: finite differences of v''
    err = np.hypot(traj["dr_north_m"] - traj["x_m"], traj["dr_east_m"] - traj["y_m"])
    assert traj["x_m"][-1] > 50.0 and traj["y_m"][-1] > 20.0  # it did turn
    assert np.max(err) <= bound, (np.max(err), bound)
    assert result.metrics["dr_max_error_m"] == pytest.approx(float(np.max(err)))
    np.testing.assert_allclose(traj["dr_depth_m"], traj["z_m"], atol=1e-12)
    # the controller read the AHRS: exact here, so the true heading
    np.testing.assert_allclose(traj["meas_heading_deg"], traj["heading_deg"], atol=1e-9)


@pytest.mark.parametrize("bias_deg", [2.0, -5.0])
def test_a_heading_bias_rotates_the_dead_reckoned_track(bias_deg):
    """With the AHRS heading off by b and all else exact, every NED velocity is turned by b
    (Rz(psi + b) = Rz(b) Rz(psi)), so on a straight run of length d the error is 2 sin(b/2) d,
    sin(b) d of it across the track."""
    nav = Navigation(perfect_suite(ahrs=AhrsSpec(heading_bias_deg=bias_deg, heading_noise_deg=0,
                                                 attitude_noise_deg=0, attitude_bias_deg=0,
                                                 rate_hz=10.0, latency_s=0.0)))
    sim = Simulation(load_vehicle("sailfish"))

    def rudder(s):
        nav.update(s)
        return 0.0

    traj = sim.run(100.0, rudder, 0.1, speed_mps=1.5, heading_rad=math.radians(30.0),
                   extra_signals=nav.signals)
    track = np.array([traj["x_m"][-1] - traj["x_m"][0], traj["y_m"][-1] - traj["y_m"][0]])
    d = float(np.linalg.norm(track))
    err = np.array([traj["dr_north_m"][-1] - traj["x_m"][-1],
                    traj["dr_east_m"][-1] - traj["y_m"][-1]])
    b = math.radians(bias_deg)
    across = (track[0] * err[1] - track[1] * err[0]) / d  # positive to starboard
    assert d > 140.0
    tol = 1e-4 * d  # the trapezoidal rule on a straight run (the speed settles, no turn)
    assert np.linalg.norm(err) == pytest.approx(2 * abs(math.sin(b / 2)) * d, abs=tol)
    assert across == pytest.approx(math.sin(b) * d, abs=tol)
    m = drift_metrics(traj["x_m"], traj["y_m"], traj["dr_north_m"], traj["dr_east_m"])
    assert m["dr_drift_percent"] == pytest.approx(200 * abs(math.sin(b / 2)), rel=1e-3)


# -- seeds, specs and scenario files -------------------------------------------------------


def run_suite(seed: int) -> np.ndarray:
    nav = Navigation(SensorSuite(seed=seed, seabed_depth_m=40.0))
    rows = []
    for k in range(50):
        nav.update(sample(k * 0.1, heading=0.1, pos=(k * 0.1, 0, 10), nu=[1, 0, 0, 0, 0, 0.01]))
        rows.append([nav.signals()[c] for c in COLUMNS])
    return np.array(rows)


def test_the_same_seed_gives_the_same_measurements():
    a, b, c = run_suite(3), run_suite(3), run_suite(4)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(np.nan_to_num(a), np.nan_to_num(c))


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: AhrsSpec(heading_noise_deg=-1), r"AhrsSpec.heading_noise_deg must be in \[0, 30"),
        (lambda: DvlSpec(mode="sideways"), "DvlSpec.mode must be one of"),
        (lambda: GyroSpec(rate_hz=0.0), r"GyroSpec.rate_hz must be in \(0, 1000\] Hz"),
        (lambda: SensorSuite(seed=1.5), "SensorSuite.seed must be an integer"),
        (lambda: SensorSuite(seabed_depth_m=-3.0), "SensorSuite.seabed_depth_m must be in"),
    ],
)
def test_bad_settings_are_refused_by_name(make, message):
    with pytest.raises(InputError, match=message):
        make()


def scenario_data(**sensors_tables) -> dict:
    return {
        "name": "s",
        "duration_s": 10.0,
        "reference": {"kind": "steps", "steps": [[0.0, 10.0]]},
        "analysis": {"kind": "tracking"},
        **sensors_tables,
    }


def test_a_sensors_table_is_read_with_defaults_for_the_rest():
    data = scenario_data(sensors={"seed": 5, "seabed_depth_m": 25,
                                  "dvl": {"mode": "water", "rate_hz": 2},
                                  "ahrs": {"heading_bias_deg": -1.0}})
    s = parse_scenario(data, "f.toml").sensors
    assert s == SensorSuite(seed=5, seabed_depth_m=25.0, dvl=DvlSpec(mode="water", rate_hz=2.0),
                            ahrs=AhrsSpec(heading_bias_deg=-1.0))
    assert parse_scenario(scenario_data(), "f.toml").sensors is None


@pytest.mark.parametrize(
    ("tables", "message"),
    [
        ({"sensors": {"ahrs": {"heading_noise_deg": 45}}},
         r"f.toml: sensors.ahrs.heading_noise_deg must be a number in \[0, 30\] deg"),
        ({"sensors": {"dvl": {"range_m": 3}}}, r"unknown field\(s\) in \[sensors.dvl\]"),
        ({"sensors": {"gnss": {"rate_hz": 0}}}, r"sensors.gnss.rate_hz must be a number in \(0"),
        ({"sensors": {"seed": 2.5}}, "sensors.seed must be an integer"),
        ({"sensors": {}, "sensor": {"heading_noise_deg": 1.0}}, "at most one of"),
    ],
)
def test_bad_sensors_tables_are_refused_by_name(tables, message):
    with pytest.raises(InputError, match=message):
        parse_scenario(scenario_data(**tables), "f.toml")


def test_the_shipped_sensor_scenario_records_truth_measurement_and_drift():
    result = run_scenario(load_scenario("path_tracking_sensors"), "pid")
    traj, m = result.trajectory, result.metrics
    assert set(COLUMNS) <= set(traj.columns)
    # the controller read the AHRS, and the AHRS is the truth plus its bias and noise
    np.testing.assert_array_equal(traj["measured_heading_deg"] % 360.0, traj["meas_heading_deg"])
    err = (traj["meas_heading_deg"] - traj["heading_deg"] + 180.0) % 360.0 - 180.0
    assert abs(np.mean(err) - 0.5) < 0.1 and 0.2 < np.std(err) < 0.45
    assert np.all(traj["dvl_bottom_lock"] == 1.0) and np.all(traj["gnss_fix"] == 0.0)
    assert 0.0 < m["dr_drift_percent"] < 5.0 and m["dr_distance_m"] > 100.0
    assert m["cross_track_rms_m"] < 5.0


# -- the depth and pitch hold on the sensors -----------------------------------------------


def test_perfect_sensors_reproduce_the_run_on_the_truth():
    """Exact sensors at the control rate: the heading controller and the depth hold read what
    they read without sensors, so the run is the same (to rounding: the AHRS wraps its
    heading once more)."""
    base = dataclasses.replace(load_scenario("heading_change"), duration_s=40.0)
    truth = run_scenario(base, "pid").trajectory
    sensed = run_scenario(dataclasses.replace(base, sensors=perfect_suite()), "pid").trajectory
    for column in truth.columns:
        np.testing.assert_allclose(sensed[column], truth[column], rtol=1e-9, atol=1e-9,
                                   err_msg=column)


def test_the_depth_hold_reads_the_depth_sensor():
    """A depth sensor reading beta too deep makes the hold (integral action on depth) settle
    the vehicle beta shallower than its set point."""
    beta = 0.3
    nav = Navigation(perfect_suite(depth=DepthSensorSpec(noise_m=0.0, bias_m=beta,
                                                         rate_hz=10.0)))

    def rudder(s):
        nav.update(s)
        return 0.0

    traj = Simulation(load_vehicle("sailfish")).run(
        300.0, rudder, 0.1, speed_mps=1.5, depth_m=10.0, extra_signals=nav.signals,
        hold_input=nav.hold_sample,
    )
    late = traj["t_s"] >= 250.0
    assert np.mean(traj["z_m"][late]) == pytest.approx(10.0 - beta, abs=2e-3)
    assert np.mean(traj["meas_depth_m"][late]) == pytest.approx(10.0, abs=2e-3)

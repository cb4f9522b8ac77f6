"""The depth and pitch autopilot (issue #15): the linear heave-pitch model against the 6-DOF
simulation (scipy.signal.lsim as the oracle), the sampled closed-loop model against the 6-DOF
closed loop, the stability margins against two independent computations (closed-loop poles,
python-control) and the stated minima, and the 6-DOF closed loop through a heading change at
every speed on both vehicles."""

import math
import re

import control
import numpy as np
import pytest
from scipy import signal

from auvsim.errors import InputError
from auvsim.physics.frames import mujoco_quat_from_euler
from auvsim.sim.depth_pitch import (
    DepthPitchDesign,
    DepthPitchGains,
    closed_loop_poles,
    design,
    margins,
    pendulum_frequency,
    sampled_loop,
    scheduled_gains,
)
from auvsim.sim.simulation import Autopilots, Simulation
from auvsim.vehicles.vehicle import load_vehicle

SPEEDS_MPS = (0.5, 1.0, 1.5, 2.0)
PERIODS_S = (0.1, 0.25)  # the simulation and the lake profiles
VEHICLES = ("sailfish", "remus100")
# The autopilot before issue #15: the same gains for every vehicle and speed.
OLD_GAINS = DepthPitchGains(
    depth_kp_rad_per_m=0.3, depth_ki_rad_per_ms=0.02, pitch_kp=2.0, pitch_kd_s=1.0
)
# Stated minima (docs/physics.md): the classic 6 dB both ways and 30 deg.
MIN_GAIN_DB, MIN_PHASE_DEG = 6.0, 30.0


@pytest.fixture(scope="module")
def vehicles():
    return {name: load_vehicle(name) for name in VEHICLES}


# -- the linear model against the 6-DOF simulation ---------------------------------------------
def stern_step(
    vehicle, speed: float, deg: float, duration: float = 8.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Heave, pitch rate, pitch, depth (SI) and the stern-plane angle of a stern-plane step,
    minus the same run at zero stern plane."""
    runs = [
        Simulation(vehicle).run(duration, 0.0, speed_mps=speed, stern_plane=math.radians(d))
        for d in (deg, 0.0)
    ]
    cols = ("w_rel_mps", "q_dps", "pitch_deg", "z_m")
    x = np.column_stack([runs[0][c] - runs[1][c] for c in cols])
    x[:, 1:3] = np.radians(x[:, 1:3])
    delta = np.radians(runs[0]["stern_plane_deg"] - runs[1]["stern_plane_deg"])
    return runs[0]["t_s"], x, delta


def linear_gap(vehicle, speed: float, deg: float) -> np.ndarray:
    """Per state, max |6-DOF - linear| / max |6-DOF|, the linear model driven by the recorded
    stern-plane angle."""
    t, x, delta = stern_step(vehicle, speed, deg)
    pm = vehicle.pitch_model(speed)
    _, y, _ = signal.lsim((pm.a, pm.b[:, None], np.eye(4), np.zeros((4, 1))), delta, t)
    return np.max(np.abs(x - y), axis=0) / np.max(np.abs(x), axis=0)


@pytest.mark.parametrize("speed", SPEEDS_MPS)
def test_small_stern_plane_step_follows_the_linear_pitch_model(vehicles, speed):
    # the same fin moment at every speed: 0.1 deg at 1.5 m/s
    gap = linear_gap(vehicles["sailfish"], speed, 0.1 * (1.5 / speed) ** 2)
    assert np.all(gap < 0.03), gap  # w, q, theta, z within 3 % over 8 s


def test_the_gap_is_nonlinearity_it_grows_with_the_step(vehicles):
    small = linear_gap(vehicles["sailfish"], 1.5, 0.1)
    large = linear_gap(vehicles["sailfish"], 1.5, 0.5)
    assert np.all(large > 2.0 * small), (small, large)


# -- the sampled closed-loop model against the 6-DOF closed loop -------------------------------
class _PitchedStart(Simulation):
    """Starts 0.01 deg nose up: a small kick for the depth and pitch loop."""

    def reset(self, heading_rad=0.0, speed_mps=None, depth_m=10.0):
        super().reset(heading_rad, speed_mps, depth_m)
        self.data.qpos[3:7] = mujoco_quat_from_euler(0.0, math.radians(0.01), heading_rad)


def growth_and_period(t: np.ndarray, x: np.ndarray) -> tuple[float, float]:
    """Exponential rate of the positive peaks (1/s) and their mean spacing (s)."""
    x = x - np.mean(x)
    peaks = np.nonzero((x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:]) & (x[1:-1] > 0.0))[0] + 1
    rate = np.polyfit(t[peaks], np.log(x[peaks]), 1)[0]
    return float(rate), float(np.mean(np.diff(t[peaks])))


def test_sampled_model_predicts_the_old_autopilots_growing_oscillation(vehicles):
    """The cause of issue #15: the old gains make the Sailfish's depth and pitch loop a growing
    8 s oscillation at 1.5 m/s; the sampled linear model (servo, ZOH) predicts its rate and
    period."""
    sailfish, h = vehicles["sailfish"], 0.1
    poles = closed_loop_poles(sailfish, 1.5, h, OLD_GAINS)
    unstable = poles[np.argmax(poles.real)]
    assert unstable.real > 0.0
    run = _PitchedStart(sailfish, autopilots=Autopilots(depth_pitch_gains=OLD_GAINS)).run(
        100.0, 0.0, control_period_s=h, speed_mps=1.5
    )
    late = run["t_s"] >= 10.0  # past the first swing; still small (under 0.1 deg)
    rate, period = growth_and_period(run["t_s"][late], run["pitch_deg"][late])
    assert rate == pytest.approx(unstable.real, rel=0.1)
    assert period == pytest.approx(2.0 * math.pi / unstable.imag, rel=0.02)


# -- the design and its margins ---------------------------------------------------------------
@pytest.mark.parametrize("name", VEHICLES)
@pytest.mark.parametrize("h", PERIODS_S)
def test_design_places_the_target_poles_at_the_nominal_speed(vehicles, name, h):
    vehicle, targets = vehicles[name], DepthPitchDesign()
    poles = closed_loop_poles(
        vehicle, vehicle.spec.nominal_speed_mps, h, design(vehicle, h, targets)
    )
    w = targets.pitch_to_pendulum * pendulum_frequency(vehicle)
    for omega, zeta in (
        (w, targets.pitch_zeta),
        (w / targets.depth_separation, targets.depth_zeta),
    ):
        target = complex(-zeta * omega, omega * math.sqrt(1.0 - zeta * zeta))
        assert np.min(np.abs(poles - target)) < 1e-9 * omega


def loop_cases() -> list[tuple[str, float, float]]:
    return [(n, u, h) for n in VEHICLES for h in PERIODS_S for u in SPEEDS_MPS]


@pytest.mark.parametrize(("name", "speed", "h"), loop_cases())
def test_margins_meet_the_stated_minima(vehicles, name, speed, h):
    vehicle = vehicles[name]
    m = margins(vehicle, speed, h, scheduled_gains(vehicle, speed, h, DepthPitchDesign()))
    assert m.gain_up_db >= MIN_GAIN_DB
    assert m.gain_down_db <= -MIN_GAIN_DB
    assert m.phase_deg >= MIN_PHASE_DEG


def _stable(phi, gamma, k) -> bool:
    return bool(np.max(np.abs(np.linalg.eigvals(phi + np.outer(gamma, k)))) < 1.0)


@pytest.mark.parametrize(("name", "speed", "h"), [("sailfish", 2.0, 0.1), ("remus100", 2.0, 0.25)])
def test_gain_margins_are_where_closed_loop_poles_leave_the_unit_circle(vehicles, name, speed, h):
    vehicle = vehicles[name]
    gains = scheduled_gains(vehicle, speed, h, DepthPitchDesign())
    m = margins(vehicle, speed, h, gains)
    phi, gamma = sampled_loop(vehicle, speed, h)
    k = gains.feedback_row()
    for db in (m.gain_up_db, m.gain_down_db):
        factor = 10.0 ** (db / 20.0)
        assert _stable(phi, gamma, k * factor * (1.0 - 1e-3 * np.sign(db)))
        assert not _stable(phi, gamma, k * factor * (1.0 + 1e-3 * np.sign(db)))


@pytest.mark.parametrize(("name", "speed", "h"), [("sailfish", 1.5, 0.1), ("remus100", 2.0, 0.25)])
def test_phase_and_disk_margins_agree_with_python_control(vehicles, name, speed, h):
    vehicle = vehicles[name]
    gains = scheduled_gains(vehicle, speed, h, DepthPitchDesign())
    m = margins(vehicle, speed, h, gains)
    phi, gamma = sampled_loop(vehicle, speed, h)
    loop = control.ss(phi, gamma[:, None], -gains.feedback_row()[None, :], 0.0, h)
    omega = np.geomspace(1e-4, 0.9999 * math.pi / h, 2000)
    _, pm, sm, _, wgc, _ = control.stability_margins(control.frd(loop, omega), returnall=True)
    i = np.argmin(np.abs(pm))
    assert abs(pm[i]) == pytest.approx(m.phase_deg, abs=1e-3)
    assert wgc[i] == pytest.approx(m.phase_crossover_rad_s, rel=1e-5)
    assert np.min(sm) == pytest.approx(m.disk, rel=1e-4)


# -- the 6-DOF closed loop through a heading change --------------------------------------------
TURN_S, BACK_S, END_S = 60.0, 120.0, 220.0
# Stated bounds: a 30 deg heading change and back moves the depth by less than one hull
# diameter and the pitch by less than 3 deg from its trim, and the pitch oscillation after it
# decays to a tenth within 100 s.
HULL_DIAMETER_M = {"sailfish": 0.324, "remus100": 0.191}
MAX_PITCH_DEG = 3.0


def heading_change(vehicle, speed: float, h: float, autopilots: Autopilots | None = None):
    """Hold 0 deg, turn to 30 deg at 60 s, back to 0 at 120 s: a heading PD scaled with the
    rudder's effectiveness (not part of what is tested; any stable heading loop would do)."""
    sign = 1.0 if vehicle.coefficients.get("N_uudr") > 0 else -1.0
    limit, gain = vehicle.spec.rudder.limit_rad, 1.5 / speed

    def rudder(s) -> float:
        wanted = math.radians(30.0) if TURN_S <= s.time_s < BACK_S else 0.0
        error = (wanted - s.heading_rad + math.pi) % (2.0 * math.pi) - math.pi
        return float(np.clip(sign * gain * (error - 2.0 * s.nu[5]), -limit, limit))

    sim = Simulation(vehicle, autopilots=autopilots)
    return sim.run(END_S, rudder, control_period_s=h, speed_mps=speed)


def heading_cases() -> list[tuple[str, float, float]]:
    return [(n, u, 0.1) for n in VEHICLES for u in SPEEDS_MPS] + [(n, 0.5, 0.25) for n in VEHICLES]


@pytest.mark.parametrize(("name", "speed", "h"), heading_cases())
def test_heading_change_keeps_pitch_and_depth_within_bounds_and_decaying(vehicles, name, speed, h):
    run = heading_change(vehicles[name], speed, h)
    t, pitch, depth = run["t_s"], run["pitch_deg"], run["z_m"]
    manoeuvre = t >= TURN_S
    trim = pitch[np.searchsorted(t, TURN_S)]  # REMUS flies nose down (it is 7 N buoyant)
    assert np.max(np.abs(pitch[manoeuvre] - trim)) < MAX_PITCH_DEG
    assert np.max(np.abs(depth[manoeuvre] - 10.0)) < HULL_DIAMETER_M[name]
    after, last = (t >= BACK_S) & (t < BACK_S + 30.0), t >= END_S - 30.0
    assert np.ptp(pitch[last]) < 0.1 * np.ptp(pitch[after])
    assert np.ptp(depth[last]) < 0.5 * np.ptp(depth[after])


def test_the_old_autopilot_fails_the_heading_change_test(vehicles):
    """The test above can fail: the pre-#15 gains grow on the Sailfish at 1.5 m/s."""
    run = heading_change(vehicles["sailfish"], 1.5, 0.1, Autopilots(depth_pitch_gains=OLD_GAINS))
    t, pitch = run["t_s"], run["pitch_deg"]
    after, last = (t >= BACK_S) & (t < BACK_S + 30.0), t >= END_S - 30.0
    assert np.ptp(pitch[last]) > np.ptp(pitch[after])


# -- a control period the design cannot take ---------------------------------------------------
def _python_control_stable(vehicle, h: float, gains: DepthPitchGains,
                           speed_mps: float | None = None) -> bool:  # fmt: skip
    """The closed loop at the nominal speed (or speed_mps) sampled by python-control's c2d
    (zero-order hold), not by sampled_loop's matrix exponential; the depth integral summed as
    the autopilot does."""
    pm = vehicle.pitch_model(speed_mps or vehicle.spec.nominal_speed_mps)
    ws = vehicle.spec.stern_plane.servo_bandwidth_rad_s
    a = np.zeros((6, 6))
    a[0:4, 0:4], a[0:4, 4], a[4, 5] = pm.a, pm.b, 1.0
    a[5, 4], a[5, 5] = -ws * ws, -2.0 * ws
    b = np.zeros((6, 1))
    b[5, 0] = ws * ws
    d = control.c2d(control.ss(a, b, np.eye(6), 0.0), h, method="zoh")
    phi = np.eye(7)
    phi[0:6, 0:6], phi[6, 3] = d.A, h
    gamma = np.concatenate([np.asarray(d.B)[:, 0], [0.0]])
    return _stable(phi, gamma, gains.feedback_row())


@pytest.mark.parametrize("name", VEHICLES)
def test_a_period_the_design_cannot_take_is_refused_naming_control_period_s_and_its_range(
    vehicles, name
):
    vehicle, targets = vehicles[name], DepthPitchDesign()
    with pytest.raises(InputError) as refused:
        Simulation(vehicle).run(20.0, 0.0, control_period_s=5.0)
    message = str(refused.value)
    assert message.startswith("control_period_s = 5 s: ")
    stated = re.search(r"control_period_s must be in \(0, ([0-9.]+)\] s", message)
    assert stated is not None, message
    limit = float(stated.group(1))
    # every period of the stated range designs a loop that python-control finds stable, and
    # the range is not short by more than its last digit: a little beyond it is refused
    for h in (*np.geomspace(1e-3, limit, 12), limit):
        assert _python_control_stable(vehicle, h, design(vehicle, float(h), targets)), h
    with pytest.raises(InputError, match="control_period_s"):
        design(vehicle, limit * 1.01 + 0.01, targets)


def test_a_period_unstable_at_the_runs_speed_is_refused_with_the_range_at_that_speed(vehicles):
    """A newcomer's find: the Sailfish's design at its nominal 1.5 m/s takes 3.5 s, but its
    gains scheduled to 2.5 m/s left the depth swinging 3 m and growing; now refused."""
    vehicle, targets, speed = vehicles["sailfish"], DepthPitchDesign(), 2.5
    assert _python_control_stable(vehicle, 3.5, design(vehicle, 3.5, targets))  # at 1.5 m/s
    with pytest.raises(InputError) as refused:
        Simulation(vehicle).run(20.0, 0.0, control_period_s=3.5, speed_mps=speed)
    message = str(refused.value)
    assert message.startswith("control_period_s = 3.5 s: ") and "speed_mps = 2.5 m/s" in message
    stated = re.search(r"control_period_s must be in \(0, ([0-9.]+)\] s for this vehicle at "
                       r"2.5 m/s", message)  # fmt: skip
    assert stated is not None, message
    limit = float(stated.group(1))
    assert limit < 3.5
    nominal = vehicle.spec.nominal_speed_mps
    for h in (*np.geomspace(1e-3, limit, 12), limit):
        gains = scheduled_gains(vehicle, speed, float(h), targets)
        assert _python_control_stable(vehicle, h, gains, speed), h
        assert gains == design(vehicle, float(h), targets).scheduled(nominal, speed)
    with pytest.raises(InputError, match=r"speed_mps = 2\.5 m/s"):
        scheduled_gains(vehicle, speed, limit * 1.01 + 0.01, targets)


def test_a_scenario_at_such_a_period_is_refused_by_name_before_it_runs(vehicles):
    from dataclasses import replace

    from auvsim.experiments.runner import check_start
    from auvsim.experiments.scenarios import load_scenario

    scenario = replace(load_scenario("tracking"), speed_mps=2.5, control_period_s=3.5)
    with pytest.raises(InputError, match=r"^scenario tracking: control_period_s = 3\.5 s: "):
        check_start(scenario, vehicles["sailfish"])
    check_start(replace(scenario, speed_mps=1.5), vehicles["sailfish"])  # stable at 1.5 m/s


@pytest.mark.parametrize("name", VEHICLES)
def test_a_speed_too_slow_for_the_scheduled_hold_is_refused_naming_speed_mps(vehicles, name):
    """An attacker's find: at 0.3 m/s the scheduled depth hold was unstable at every period
    (the Sailfish sank 10 m in 900 s, the REMUS surfaced in 94 s), yet the run was accepted."""
    vehicle, targets, h = vehicles[name], DepthPitchDesign(), 0.1
    with pytest.raises(InputError) as refused:
        Simulation(vehicle).run(10.0, 0.0, speed_mps=0.3)
    message = str(refused.value)
    assert message.startswith("speed_mps = 0.3 m/s: ")
    stated = re.search(r"speed_mps must be at least ([0-9.]+) m/s for this vehicle at "
                       r"control_period_s = 0\.1 s", message)  # fmt: skip
    assert stated is not None, message
    lowest = float(stated.group(1))
    for speed in (lowest, 0.5 * (lowest + 1.5), 1.5):  # python-control: stable
        gains = scheduled_gains(vehicle, speed, h, targets)
        assert _python_control_stable(vehicle, h, gains, speed), speed
    with pytest.raises(InputError, match="speed_mps"):
        scheduled_gains(vehicle, 0.98 * lowest, h, targets)

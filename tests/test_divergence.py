"""An absurd coefficient makes the run stop with its time and state, not produce garbage."""

import math
import re

import mujoco
import pytest

from auvsim.cli import main
from auvsim.errors import SimulationDiverged
from auvsim.physics.plugin import DISPATCHER
from auvsim.sim.simulation import MAX_RATE_RAD_S, MAX_SPEED_MPS, Simulation
from tests.helpers import vehicle_variant

STATE_KEYS = (
    "x_m",
    "y_m",
    "z_m",
    "roll_deg",
    "pitch_deg",
    "heading_deg",
    "u_mps",
    "v_mps",
    "w_mps",
    "p_rad_s",
    "q_rad_s",
    "r_rad_s",
)


def absurd(tmp_path_factory, remus, name: str, value: float):
    coefficients = dict(remus.coefficients.values)
    coefficients[name] = value
    return vehicle_variant(tmp_path_factory.mktemp("absurd"), coefficients=coefficients)


@pytest.fixture(scope="module")
def negative_damping(tmp_path_factory, remus):
    """N_r|r| = +1e5: yaw 'damping' that pumps energy in."""
    return absurd(tmp_path_factory, remus, "N_r|r|", 1.0e5)


@pytest.fixture(scope="module")
def munk_blowup(tmp_path_factory, remus):
    """N_uv multiplied by -1e4: a violently destabilising Munk moment."""
    return absurd(tmp_path_factory, remus, "N_uv", -1.0e4 * remus.coefficients.get("N_uv"))


@pytest.mark.parametrize("which", ["negative_damping", "munk_blowup"])
def test_run_raises_with_time_and_state(request, which):
    vehicle = request.getfixturevalue(which)
    sim = Simulation(vehicle)
    with pytest.raises(SimulationDiverged) as info:
        sim.run(20.0, math.radians(10.0))
    exc = info.value
    message = str(exc)
    found = re.search(r"diverged at t = (\d+\.\d{3}) s: (.+) \(state: (.+)\)$", message)
    assert found, message
    assert float(found.group(1)) == pytest.approx(exc.time_s, abs=5e-4)
    assert 0.0 < exc.time_s < 20.0
    assert abs(exc.time_s / 0.01 - round(exc.time_s / 0.01)) < 1e-6  # at a physics step
    # checked at control samples, or where the stops' look after every physics step ended the
    # period: the diverging hull flung out of the water (still reported as a divergence)
    assert abs(exc.time_s / 0.1 - round(exc.time_s / 0.1)) < 1e-6 or exc.state["z_m"] < 0.0
    for key in STATE_KEYS:
        assert f"{key}=" in found.group(3)
    assert set(exc.state) == set(STATE_KEYS)
    # the stated reason is true of the reported state
    reason = found.group(2)
    assert not exc.stopped and exc.reason == reason  # a divergence, not a stop: a batch fails
    speed = math.sqrt(sum(exc.state[k] ** 2 for k in ("u_mps", "v_mps", "w_mps")))
    rate = math.sqrt(sum(exc.state[k] ** 2 for k in ("p_rad_s", "q_rad_s", "r_rad_s")))
    if reason.startswith("speed"):
        assert speed > MAX_SPEED_MPS
    elif reason.startswith("angular rate"):
        assert rate > MAX_RATE_RAD_S
    else:
        assert reason == "non-finite state"
        assert not all(math.isfinite(v) for v in exc.state.values())
    # the layer went away with the exception
    assert DISPATCHER.active == 0
    assert getattr(mujoco, "get_mjcb_passive", lambda: None)() is None


@pytest.mark.parametrize(
    ("dofs", "values", "reason", "key", "expected"),
    [
        # world (NWU) velocity 60 m/s north at heading 0: u = 60 m/s through the check
        (slice(0, 3), [60.0, 0.0, 0.0], "speed 60 m/s > 50.0", "u_mps", 60.0),
        # body (FLU) yaw rate 25 rad/s about +z up = -25 rad/s in FRD
        (slice(3, 6), [0.0, 0.0, 25.0], "angular rate 25 rad/s > 20.0", "r_rad_s", -25.0),
    ],
)
def test_speed_and_rate_limits_name_the_time(remus, dofs, values, reason, key, expected):
    """Kick the state between two control samples: the next sample (t = 0.5 s) must stop."""
    sim = Simulation(remus)

    def kick(t):
        if abs(t - 0.5) < 1e-9:
            sim.data.qvel[dofs] = values

    with pytest.raises(SimulationDiverged) as info:
        sim.run(5.0, 0.0, progress=kick)
    exc = info.value
    assert str(exc).startswith(f"simulation diverged at t = 0.500 s: {reason} (state: ")
    assert exc.time_s == pytest.approx(0.5, abs=1e-9)
    assert exc.state[key] == pytest.approx(expected, rel=1e-3)
    assert DISPATCHER.active == 0


def test_the_same_run_with_sane_coefficients_does_not_diverge(remus):
    traj = Simulation(remus).run(3.0, math.radians(10.0))
    assert len(traj) == 31


def test_cli_on_a_diverging_vehicle_exits_2_with_no_output(tmp_path, capsys, negative_damping):
    out = tmp_path / "out"
    rc = main(
        [
            "simulate",
            "--vehicle",
            str(negative_damping.folder),
            "--rudder-deg",
            "10",
            "--duration-s",
            "20",
            "--out",
            str(out),
        ]
    )
    err = capsys.readouterr().err
    assert rc == 2
    assert "simulation diverged at t = " in err and "heading_deg=" in err, err
    assert not out.exists() or not any(out.iterdir())

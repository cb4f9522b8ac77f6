"""The command line: clear errors with exit 2 and no output, good runs, the vehicle report."""

import csv
import json
import math
import shutil
import subprocess
import sys
import tomllib

import numpy as np
import pytest

from auvsim.cli import main
from auvsim.vehicles import provenance
from auvsim.vehicles.vehicle import DEFAULT_VEHICLE, models_root


def run(argv, capsys) -> tuple[int, str, str]:
    rc = main(argv)
    captured = capsys.readouterr()
    return rc, captured.out, captured.err


def assert_no_output(out_dir) -> None:
    assert not out_dir.exists() or not any(out_dir.iterdir()), list(out_dir.iterdir())


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--vehicle", "nosuch"], "unknown vehicle 'nosuch'"),
        (["--duration-s", "-5"], "duration_s must be in"),
        (["--duration-s", "nan"], "duration_s"),
        (["--current-speed-mps", "nan"], "current speed_mps"),
        (["--current-speed-mps", "-0.2"], "current speed_mps"),
        (["--current-dir-deg", "inf"], "current direction_deg"),
        (["--rudder-deg", "45"], "--rudder-deg must be in [-30, 30]"),
        (["--rudder-deg", "-30.5"], "--rudder-deg"),
        (["--dt-s", "0"], "dt_s"),
        (["--control-period-s", "0.015"], "control_period_s"),
        (["--current-window-s", "20", "10"], "end_s"),
        (["--current-ramp-s", "0"], "ramp_s"),
        (["--speed-mps", "-1"], "speed_mps"),
        (["--video", "--video-camera", "side"], "camera must be one of"),
        (["--video", "--video-speed", "0"], "speed must be in"),
        (["--video", "--video-speed", "0.001", "--duration-s", "40"], "frames (more than"),
    ],
)
def test_bad_input_names_the_field_exits_2_and_writes_nothing(tmp_path, capsys, args, message):
    out = tmp_path / "out"
    duration = [] if "--duration-s" in args else ["--duration-s", "1"]
    rc, stdout, err = run(["simulate", *args, *duration, "--out", str(out)], capsys)
    assert rc == 2
    assert err.startswith("auvsim: error: ")
    assert message in err, err
    assert "Traceback" not in err
    assert stdout == ""
    assert_no_output(out)


@pytest.fixture
def vehicle_copy(tmp_path):
    folder = tmp_path / "vehicles" / "remus100"
    shutil.copytree(models_root() / "remus100", folder)
    return folder


def test_unreadable_model_file(tmp_path, capsys, vehicle_copy):
    """A broken MJCF that the stamp vouches for (as a generator bug would write it)."""
    xml = vehicle_copy / "remus100.xml"
    garbage = "<mujoco><worldbody><body name= garbage"
    xml.write_text(provenance.stamped(xml, provenance.inputs_digest(vehicle_copy), garbage))
    out = tmp_path / "out"
    rc, _, err = run(
        ["simulate", "--vehicle", str(vehicle_copy), "--duration-s", "1", "--out", str(out)], capsys
    )
    assert rc == 2
    assert "model file" in err and "remus100.xml" in err and "cannot be loaded" in err, err
    assert_no_output(out)


def _edit_coefficients(folder, old: str, new: str) -> None:
    path = folder / "hydrodynamics.toml"
    lines = path.read_text().splitlines()
    hits = [i for i, line in enumerate(lines) if line.startswith(old)]
    assert len(hits) == 1
    lines[hits[0]] = new
    path.write_text("\n".join(lines) + "\n")


def test_missing_coefficient(tmp_path, capsys, vehicle_copy):
    _edit_coefficients(vehicle_copy, '"N_ur" =', "")
    out = tmp_path / "out"
    rc, _, err = run(
        ["simulate", "--vehicle", str(vehicle_copy), "--duration-s", "1", "--out", str(out)], capsys
    )
    assert rc == 2
    assert "missing coefficient(s) N_ur" in err, err
    assert_no_output(out)


def test_coefficient_with_too_many_factors_is_a_clear_error(tmp_path, capsys, vehicle_copy):
    _edit_coefficients(vehicle_copy, '"N_ur" =', '"N_ur" = -2.0\n"N_uvwpr" = 1.0')
    out = tmp_path / "out"
    rc, _, err = run(
        ["simulate", "--vehicle", str(vehicle_copy), "--duration-s", "1", "--out", str(out)], capsys
    )
    assert rc == 2
    assert "N_uvwpr" in err
    assert_no_output(out)


EXPECTED_COLUMNS = [
    "t_s",
    "x_m",
    "y_m",
    "z_m",
    "roll_deg",
    "pitch_deg",
    "heading_deg",
    "u_mps",
    "v_mps",
    "w_mps",
    "p_dps",
    "q_dps",
    "r_dps",
    "rudder_deg",
    "rudder_cmd_deg",
    "stern_plane_deg",
    "thrust_N",
    "current_speed_mps",
    "current_dir_deg",
]


def test_good_run_writes_csv_npz_json(tmp_path, capsys):
    out = tmp_path / "out"
    rc, stdout, err = run(
        [
            "simulate",
            "--duration-s",
            "2",
            "--rudder-deg",
            "5",
            "--current-speed-mps",
            "0.3",
            "--current-dir-deg",
            "45",
            "--heading-deg",
            "90",
            "--out",
            str(out),
        ],
        capsys,
    )
    assert rc == 0, err
    assert sorted(p.name for p in out.iterdir()) == [
        ".auvsim-result.json",  # the manifest: what auvsim wrote here
        "trajectory.csv",
        "trajectory.json",
        "trajectory.npz",
    ]
    summary_line = json.loads(stdout.splitlines()[0])
    assert summary_line["vehicle"] == DEFAULT_VEHICLE and summary_line["duration_s"] == 2.0
    assert f"wrote {out / 'trajectory.csv'}" in stdout
    with open(out / "trajectory.csv", newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    assert header[0] == "t_s"
    for name in EXPECTED_COLUMNS:
        assert name in header, name
    table = np.array(rows[1:], dtype=float)
    assert table.shape == (21, len(header))  # 0 ... 2 s every 0.1 s
    col = {name: table[:, i] for i, name in enumerate(header)}
    np.testing.assert_allclose(col["t_s"], np.arange(21) * 0.1, atol=1e-9)
    np.testing.assert_allclose(col["rudder_cmd_deg"], 5.0, rtol=1e-8)
    np.testing.assert_allclose(col["current_speed_mps"], 0.3, rtol=1e-8)
    np.testing.assert_allclose(col["current_dir_deg"], 45.0, rtol=1e-8)
    assert col["heading_deg"][0] == pytest.approx(90.0, abs=1e-6)
    assert col["z_m"][0] == pytest.approx(10.0, abs=1e-9)
    summary = json.loads((out / "trajectory.json").read_text())
    assert summary["duration_s"] == 2.0 and summary["samples"] == 21
    assert summary["integrator"] == "rk4"
    with np.load(out / "trajectory.npz") as z:
        assert set(header) <= set(z.files)
        np.testing.assert_allclose(z["heading_deg"], col["heading_deg"], rtol=1e-8)


def hand_yaw_model(u: float) -> dict[str, float]:
    """equations.md section 5 with Y_rdot and N_vdot kept (vehicle.yaw_model's docstring),
    from the data files alone."""
    folder = models_root() / "remus100"
    v = tomllib.loads((folder / "vehicle.toml").read_text())
    c = {
        k: e["value"]
        for k, e in tomllib.loads((folder / "hydrodynamics.toml").read_text())[
            "coefficients"
        ].items()
    }
    m = v["mass"]["mass_kg"]
    xg, yg, _ = v["mass"]["cg_from_cb_m"]
    iz = v["mass"]["inertia_kg_m2"][2] + m * (xg**2 + yg**2)  # about the body origin
    y_v, y_r = c["Y_uv"] * u, c["Y_ur"] * u
    n_v, n_r = c["N_uv"] * u, c["N_ur"] * u
    y_d, n_d = c["Y_uudr"] * u * u, c["N_uudr"] * u * u
    m11, m12 = m - c["Y_vdot"], m * xg - c["Y_rdot"]
    m21, m22 = m * xg - c["N_vdot"], iz - c["N_rdot"]
    # det(M s - A) with A = [[Y_v, Y_r - m U], [N_v, N_r - m xg U]]
    a12, a22 = y_r - m * u, n_r - m * xg * u
    b2 = m11 * m22 - m12 * m21
    b1 = -(m11 * a22 + m22 * y_v - m12 * n_v - m21 * a12)
    b0 = y_v * a22 - a12 * n_v  # = Y_v N_r - N_v (Y_r - m U) for x_G = 0
    disc = math.sqrt(b1 * b1 - 4.0 * b2 * b0)
    return {
        "B2": b2,
        "B1": b1,
        "B0": b0,
        "K1": m11 * n_d - m21 * y_d,
        "K0": n_v * y_d - y_v * n_d,
        "poles": sorted([(-b1 - disc) / (2 * b2), (-b1 + disc) / (2 * b2)]),
    }


def test_yaw_model_matches_the_hand_computation(remus):
    ym, hand = remus.yaw_model(1.5), hand_yaw_model(1.5)
    # by hand: B0 = (-42.9)(-3) - (-36)(7.83 - 45.765) = -1236.96
    assert hand["B0"] == pytest.approx(-1236.96, rel=1e-12)
    for key in ("B2", "B1", "B0", "K1", "K0"):
        assert getattr(ym, key.lower()) == pytest.approx(hand[key], rel=1e-8), key
    np.testing.assert_allclose(sorted(np.real(ym.poles)), hand["poles"], rtol=1e-8)
    assert not ym.straight_line_stable


def test_vehicle_json_reports_the_unstable_yaw_model(capsys):
    rc, stdout, _ = run(["vehicle", "remus100", "--json", "--speed-mps", "1.5"], capsys)
    assert rc == 0
    report = json.loads(stdout)
    assert report["vehicle"] == "remus100"
    (ym,) = report["yaw_models"]
    assert ym["speed_mps"] == 1.5
    hand = hand_yaw_model(1.5)
    # by hand: B0 = (-42.9)(-3) - (-36)(7.83 - 45.765) = -1236.96
    assert hand["B0"] == pytest.approx(-1236.96, rel=1e-12)
    for key in ("B2", "B1", "B0", "K1", "K0"):
        assert ym[key] == pytest.approx(hand[key], rel=1e-8), key
    assert ym["B0"] < 0 and ym["straight_line_stable"] is False
    poles = sorted(ym["poles_1_per_s"])
    assert sum(p > 0 for p in poles) == 1
    np.testing.assert_allclose(poles, hand["poles"], rtol=1e-8)
    # an unstable model has no steady turn (found by a newcomer: K0/B0 was reported as one);
    # K0/B0 is its DC gain only
    assert ym["dc_gain_dps_per_deg"] == pytest.approx(hand["K0"] / hand["B0"], rel=1e-8)
    assert ym["steady_turn_rate_dps_per_deg"] is None
    assert report["mass_kg"] == pytest.approx(30.51, rel=1e-9)
    # the top speed a run may hold, stated where a user looks (a newcomer's find): full thrust
    # = X_u|u| u^2 by hand from the data files (Prestero's X_u|u| -1.62 kg/m, 10 N)
    assert report["top_speed_mps"] == pytest.approx(
        math.sqrt(report["max_thrust_N"] / 1.62), rel=1e-9)  # fmt: skip
    assert report["nominal_speed_mps"] == 1.5


def test_vehicle_text_report_and_several_speeds(capsys):
    rc, stdout, _ = run(["vehicle", "remus100", "--speed-mps", "1.0", "--speed-mps", "2.0"], capsys)
    assert rc == 0
    assert "straight-line UNSTABLE" in stdout
    assert "U = 1 m/s" in stdout and "U = 2 m/s" in stdout
    # found by a newcomer: an unstable model's DC gain was printed as a "steady turn"
    assert stdout.count("UNSTABLE: no steady turn") == 2 and "steady turn -" not in stdout
    rc, stdout, _ = run(["vehicle", "remus100"], capsys)  # default speeds: 1.5 and 0.5 m/s
    assert rc == 0 and f"B0 {hand_yaw_model(1.5)['B0']:.4g}," in stdout, stdout
    assert "U = 0.5 m/s" in stdout
    assert "top 2.485 m/s" in stdout and "full thrust" in stdout


def test_vehicle_unknown_name(capsys):
    rc, _, err = run(["vehicle", "nosuch"], capsys)
    assert rc == 2 and "unknown vehicle 'nosuch'" in err


def test_help_in_a_subprocess():
    proc = subprocess.run(
        [sys.executable, "-m", "auvsim.cli", "--help"],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    assert "simulate" in proc.stdout and "vehicle" in proc.stdout


@pytest.mark.parametrize("command", [["paper", "--quick", "--no-video"], ["tune", "--budget", "6"]])
def test_workers_must_be_positive(tmp_path, capsys, command):
    out = tmp_path / "out"
    rc, stdout, err = run([*command, "--workers", "0", "--out", str(out)], capsys)
    assert rc == 2 and "--workers must be in [1, 64]" in err and stdout == ""
    assert not out.exists()


def test_simulate_says_when_the_duration_is_not_whole_control_periods(tmp_path, capsys):
    """A newcomer's find: 20 s at 0.9 s periods recorded 19.8 s without a word."""
    out = tmp_path / "cut"
    rc, stdout, err = run(["simulate", "--duration-s", "2", "--control-period-s", "0.9",
                           "--out", str(out)], capsys)  # fmt: skip
    assert rc == 0, err
    assert "not a whole number of control periods (0.9 s): the run recorded 1.8 s" in err
    summary = json.loads(next(line for line in stdout.splitlines() if line.startswith("{")))
    assert summary["duration_s"] == pytest.approx(1.8)
    rc, _, err = run(["simulate", "--duration-s", "1.8", "--control-period-s", "0.9",
                      "--out", str(tmp_path / "whole")], capsys)  # fmt: skip
    assert rc == 0 and "whole number" not in err


def test_a_failed_batch_says_its_failed_runs_fail_again_on_resume(tmp_path, capsys):
    """An attacker's find: a compare whose seed surfaced suggested --resume, which ran the same
    failing run again; the hint now says so (a Ctrl-C's message has no such line)."""
    import argparse

    from auvsim.cli import _say_what_was_kept
    from auvsim.workers import BatchError

    args = argparse.Namespace(resume=False)
    failed = BatchError("compare", [({"seed": 1}, "simulation stopped at t = 9 s")], 4)
    failed.resumable_staging = tmp_path / ".cmp.auvsim-staging-x"
    _say_what_was_kept(failed, args, ["compare", "x.toml"])
    err = capsys.readouterr().err
    assert "auvsim compare x.toml --resume" in err and "run the same again on --resume" in err
    stopped = KeyboardInterrupt()
    stopped.resumable_staging = failed.resumable_staging
    _say_what_was_kept(stopped, args, ["compare", "x.toml"])
    err = capsys.readouterr().err
    assert "--resume" in err and "run the same again" not in err

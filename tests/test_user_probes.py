"""Issue #10's probes: each bad input or fault a user met, with the behaviour it must have now
(exit 2 with the field named and nothing written; or the Python error naming the argument)."""

import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

import controllers
from auvsim.cli import DEFAULT_TUNED_OUT, main
from auvsim.errors import InputError
from auvsim.experiments.catalog import shipped_scenarios
from auvsim.experiments.runner import make_controller, run_scenario
from auvsim.experiments.scenarios import load_scenario
from auvsim.experiments.tuned import tuned_file
from auvsim.sim.simulation import Simulation
from auvsim.vehicles.vehicle import available_vehicles

ROOT = Path(__file__).resolve().parents[1]
SHORT = ["--duration-s", "1"]


def run(argv, capsys) -> tuple[int, str, str]:
    rc = main(argv)
    captured = capsys.readouterr()
    return rc, captured.out, captured.err


def refused(argv, capsys, message: str) -> str:
    rc, out, err = run(argv, capsys)
    assert rc == 2, (out, err)
    assert err.startswith("auvsim: error: ") and message in err, err
    assert "Traceback" not in err
    return err


# -- outputs ---------------------------------------------------------------------------------
def test_paper_into_a_folder_with_foreign_files_is_refused_before_any_run(tmp_path, capsys):
    p = tmp_path / "p"
    p.mkdir()
    (p / "thesis.tex").write_text("x")
    refused(["paper", "--quick", "--no-video", "--out", str(p)], capsys, "thesis.tex")
    assert [f.name for f in p.iterdir()] == ["thesis.tex"]


def test_paper_into_the_working_directory_is_refused(tmp_path, capsys, monkeypatch):
    (tmp_path / "mine.txt").write_text("x")
    monkeypatch.chdir(tmp_path)
    refused(["paper", "--quick", "--no-video", "--out", "."], capsys, "holds the working directory")
    assert (tmp_path / "mine.txt").read_text() == "x"


def test_a_second_simulate_into_the_same_folder_needs_force(tmp_path, capsys):
    out = tmp_path / "sim"
    assert run(["simulate", *SHORT, "--out", str(out)], capsys)[0] == 0
    first = (out / "trajectory.csv").read_text()
    refused(["simulate", *SHORT, "--rudder-deg", "5", "--out", str(out)], capsys, "--force")
    assert (out / "trajectory.csv").read_text() == first
    again = ["simulate", *SHORT, "--rudder-deg", "5", "--out", str(out), "--force"]
    assert run(again, capsys)[0] == 0
    assert (out / "trajectory.csv").read_text() != first


@pytest.mark.parametrize("where", ["file", "under_file"])
def test_out_that_cannot_be_a_folder_is_refused_before_the_simulation(tmp_path, capsys, where):
    f = tmp_path / "f"
    f.write_text("x")
    out = f if where == "file" else f / "sub"
    refused(["simulate", "--duration-s", "500", "--out", str(out)], capsys, "is a file")
    assert f.read_text() == "x"


def test_run_writes_into_its_own_folder_by_default(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    scenario = tmp_path / "s.toml"
    scenario.write_text(short_scenario("probe"))
    rc, _, err = run(["run", str(scenario), "--controller", "pid"], capsys)
    assert rc == 0, err
    folder = tmp_path / "renders" / "run" / "probe__pid"
    assert (folder / "probe__pid.csv").is_file()


def short_scenario(name: str) -> str:
    return f"""
name = "{name}"
duration_s = 5.0
[reference]
kind = "steps"
steps = [[0.0, 10.0]]
[analysis]
kind = "step"
start_deg = 0.0
target_deg = 10.0
"""


# -- inputs ----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--seed", "-1"], "--seed must be an integer in [0, 4294967295]"),
        (["--depth-m", "-5"], "depth_m must be in [1, 11000]"),
        (["--depth-m", "nan"], "depth_m must be a finite number"),
        (["--heading-deg", "nan"], "heading_rad must be a finite number"),
        (["--duration-s", "1e6", "--control-period-s", "0.01"], "at most 5000000"),
    ],
)
def test_simulate_inputs_refused_up_front(tmp_path, capsys, args, message):
    out = tmp_path / "out"
    duration = [] if "--duration-s" in args else SHORT
    start = time.monotonic()
    refused(["simulate", *args, *duration, "--out", str(out)], capsys, message)
    assert time.monotonic() - start < 30  # refused, not simulated or allocated
    assert not out.exists()


def test_the_rudder_limit_itself_is_allowed(tmp_path, capsys):
    argv = ["simulate", "--rudder-deg", "30", *SHORT, "--out", str(tmp_path / "o")]
    rc, _, err = run(argv, capsys)
    assert rc == 0, err


def test_an_empty_rudder_profile_is_refused(tmp_path, capsys):
    profile = tmp_path / "empty.csv"
    profile.write_text("")
    refused(["simulate", "--rudder-profile", str(profile), "--out", str(tmp_path / "o")], capsys,
            "--rudder-profile")  # fmt: skip
    profile.write_text("t_s,rudder_deg\n")
    refused(["simulate", "--rudder-profile", str(profile), "--out", str(tmp_path / "o")], capsys,
            "no rows")  # fmt: skip
    assert not (tmp_path / "o").exists()


def test_python_api_arguments_are_checked_by_type(sailfish):
    with pytest.raises(TypeError, match="vehicle must be a Vehicle"):
        Simulation("sailfish")
    with pytest.raises(InputError, match="duration_s must be a finite number, got '60'"):
        Simulation(sailfish).run("60")
    with pytest.raises(TypeError, match="scenario must be a Scenario"):
        run_scenario("heading_change", "pid")


@pytest.mark.parametrize(
    ("call", "error", "message"),
    [
        (lambda v: Simulation(v, autopilots="x"), TypeError, "autopilots must be"),
        (lambda v: Simulation(v, integrator=[]), InputError, "integrator must be one of"),
        (lambda v: Simulation(v).run(1.0, lambda s: "a"), InputError, "must be a finite number"),
        (lambda v: Simulation(v).run(1.0, lambda s: None), InputError, "must be a finite number"),
        (lambda v: Simulation(v).run(1.0, ([0.0, math.nan], [0.0, 0.0])), InputError,
         "times must increase and values be finite"),
        (lambda v: run_scenario(load_scenario("heading_change"), "pid", "remus100"), TypeError,
         "vehicle must be a Vehicle"),
        (lambda v: run_scenario(load_scenario("heading_change"), "pid", v, "x"), TypeError,
         "params must be a dict"),
    ],
)  # fmt: skip
def test_python_api_misuse_names_the_argument(sailfish, call, error, message):
    with pytest.raises(error, match=message):
        call(sailfish)


def test_tune_writes_outside_the_package_by_default():
    assert DEFAULT_TUNED_OUT.parts[0] == "renders"
    assert tuned_file().parent.parent.name == "auvsim"  # --install's target is the package's


def test_tune_refuses_to_replace_a_file_it_did_not_write(tmp_path, capsys):
    foreign = tmp_path / "params.toml"
    foreign.write_text("my = 1\n")
    refused(["tune", "--controller", "pid", "--budget", "3", "--initial", "2",
             "--out", str(foreign)], capsys, "was not written by `auvsim tune`")  # fmt: skip
    assert foreign.read_text() == "my = 1\n"


def test_tune_refuses_a_scenario_its_vehicle_cannot_start_before_any_worker(tmp_path, capsys):
    """An attacker's find: a tuning scenario at 2.9 m/s (above the Sailfish's 2.85) was refused
    only by the workers, 6 s in ("1 of 1 runs failed")."""
    from auvsim.experiments.catalog import scenario_folder

    fast = tmp_path / "fast_tuning.toml"
    text = (scenario_folder() / "tuning.toml").read_text()
    fast.write_text(text.replace('name = "tuning"', 'name = "fast_tuning"').replace(
        "speed_mps = 1.5", "speed_mps = 2.9", 1))  # fmt: skip
    assert "speed_mps = 2.9" in fast.read_text()
    err = refused(["tune", "--controller", "pid", "--budget", "3", "--initial", "2",
                   "--scenario", str(fast), "--out", str(tmp_path / "t.toml")], capsys,
                  "scenario fast_tuning: speed_mps")  # fmt: skip
    assert "runs failed" not in err and not (tmp_path / "t.toml").exists()


# -- a user's own controller -----------------------------------------------------------------
def test_a_controller_object_runs_like_its_name(sailfish):
    scenario = load_scenario("heading_change")
    short = type(scenario)(**{**vars(scenario), "duration_s": 20.0})
    by_name = run_scenario(short, "pid", sailfish)
    obj = make_controller("pid", sailfish, short.control_period_s)
    by_object = run_scenario(short, obj, sailfish)
    assert by_object.metrics == by_name.metrics
    np.testing.assert_array_equal(
        by_object.trajectory["rudder_deg"], by_name.trajectory["rudder_deg"]
    )


def test_a_plain_function_is_a_controller_and_its_excess_is_saturated(sailfish):
    scenario = load_scenario("heading_change")
    short = type(scenario)(**{**vars(scenario), "duration_s": 5.0})

    def bang(desired, heading, rate, applied):
        return -1.0  # rad: beyond the 30 deg rudder

    result = run_scenario(short, bang, sailfish)
    limit = math.degrees(sailfish.spec.rudder.limit_rad)
    assert result.controller == "bang"
    assert np.all(result.trajectory["rudder_cmd_deg"] == pytest.approx(math.degrees(-1.0)))
    # the hinge follows its position servo: at the limit to a hundredth of a degree
    assert np.min(result.trajectory["rudder_deg"]) == pytest.approx(-limit, abs=0.01)


# -- the user's way around -------------------------------------------------------------------
def test_version_and_list(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip().startswith("auvsim 0.")
    rc, out, _ = run(["list"], capsys)
    assert rc == 0
    assert f"vehicles: {', '.join(available_vehicles())}" in out
    assert f"controllers: {', '.join(controllers.REGISTRY)}" in out
    assert f"scenarios: {', '.join(shipped_scenarios())}" in out


@pytest.mark.parametrize("command", ["simulate", "paper", "run", "tune", "vehicle", "plot"])
def test_every_flag_has_help_with_its_default(capsys, command):
    with pytest.raises(SystemExit):
        main([command, "--help"])
    text = capsys.readouterr().out
    flags = [line.split()[0] for line in text.splitlines() if line.startswith("  --")]
    assert flags
    options = text.split("options:")[1]
    for flag in flags:
        entry = options.split(flag, 1)[1].split("\n  -", 1)[0]
        assert len(entry.split()) > 1, f"{command} {flag} has no help"


def test_vehicle_primed_prints_its_header_first(capsys):
    rc, out, _ = run(["vehicle", "sailfish", "--primed"], capsys)
    assert rc == 0
    assert out.splitlines()[0].startswith("sailfish: ")
    assert "primed coefficients" in out


@pytest.mark.parametrize(("suffix", "magic"), [(".png", b"\x89PNG"), (".svg", b"<?xml"),
                                                (".pdf", b"%PDF")])  # fmt: skip
def test_plot_a_run_in_each_format(tmp_path, capsys, suffix, magic):
    out = tmp_path / "sim"
    assert run(["simulate", *SHORT, "--out", str(out)], capsys)[0] == 0
    figure = tmp_path / f"fig{suffix}"
    rc, _, err = run(["plot", str(out), "--out", str(figure)], capsys)
    assert rc == 0, err
    assert figure.read_bytes().startswith(magic)
    refused(["plot", str(out), "--out", str(figure)], capsys, "--force")
    refused(["plot", str(out), "--out", str(tmp_path / "fig.gif")], capsys, ".png, .svg, .pdf")
    # --force replaces auvsim's own figure, and no other file (an attacker's find: any file)
    assert run(["plot", str(out), "--out", str(figure), "--force"], capsys)[0] == 0
    mine = tmp_path / f"mine{suffix}"
    mine.write_bytes(magic + b" a figure of the user's own")
    refused(["plot", str(out), "--out", str(mine), "--force"], capsys, "auvsim did not write it")
    assert mine.read_bytes() == magic + b" a figure of the user's own"


def test_written_by_auvsim_reads_a_mark_across_chunks_or_its_folders_manifest(tmp_path):
    from auvsim.outputs import AUTHOR_MARK, result_set, written_by_auvsim

    split = tmp_path / "split.bin"  # the mark straddles the 1 MB read boundary
    mark = AUTHOR_MARK.encode()
    split.write_bytes(b"\0" * ((1 << 20) - 5) + mark + b"\0")
    assert written_by_auvsim(split)
    split.write_bytes(b"\0" * ((1 << 20) - 5) + mark[:-1] + b"\0")
    assert not written_by_auvsim(split)
    with result_set(tmp_path / "out", "run", False) as staging:
        (staging / "table.csv").write_text("t_s\n0\n")
    listed = tmp_path / "out" / "table.csv"
    assert written_by_auvsim(listed)
    listed.write_text("t_s\n10\n")  # changed since (another size): no longer as written
    assert not written_by_auvsim(listed)


def test_plot_on_a_folder_whose_runs_are_one_level_down_names_them(tmp_path, capsys):
    out = tmp_path / "paper" / "runs"
    assert run(["simulate", *SHORT, "--out", str(out)], capsys)[0] == 0
    err = refused(["plot", str(tmp_path / "paper")], capsys, "holds no .npz run")
    assert "its subfolders hold 1 (e.g. " in err and str(next(out.glob("*.npz"))) in err
    (tmp_path / "empty").mkdir()
    refused(["plot", str(tmp_path / "empty")], capsys, "holds no .npz run: name a run's .npz")


def test_to_pandas_has_the_columns_and_the_metadata(sailfish):
    traj = Simulation(sailfish).run(2.0, math.radians(5))
    frame = traj.to_pandas()
    assert list(frame.columns) == list(traj.columns)
    np.testing.assert_array_equal(frame["rudder_deg"].to_numpy(), traj["rudder_deg"])
    assert frame.attrs["vehicle"] == "sailfish"


def test_progress_lines_when_stderr_is_not_a_terminal():
    done = subprocess.run(
        [sys.executable, "-m", "auvsim.cli", "simulate", "--duration-s", "30",
         "--out", tempfile.mkdtemp() + "/o"],
        capture_output=True, text=True, env={**os.environ, "AUVSIM_PROGRESS_EVERY_S": "0"},
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    lines = [x for x in done.stderr.splitlines() if x.startswith("simulate: ")]
    assert len(lines) >= 2 and lines[-1].startswith("simulate: 30/30 sim s (100 %)"), lines


@pytest.mark.parametrize(("sent", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)],
                         ids=["ctrl_c", "term"])  # fmt: skip
def test_ctrl_c_exits_130_with_one_line_and_leaves_nothing(tmp_path, sent, code):
    """SIGTERM (`timeout`, a CI cancel, `docker stop`) stops it as Ctrl-C does, exit 128+15."""
    out = tmp_path / "o"
    proc = subprocess.Popen(
        [sys.executable, "-m", "auvsim.cli", "simulate", "--duration-s", "3000", "--out", str(out)],
        stderr=subprocess.PIPE, text=True, env={**os.environ, "AUVSIM_PROGRESS_EVERY_S": "0"},
        # a shell's background job (CI may run so) ignores SIGINT, and a child inherits that:
        # give the command the terminal's default, as a user's Ctrl-C meets it
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )  # fmt: skip
    # wait until it is simulating (a progress line), then interrupt
    first = proc.stderr.readline()
    assert first.startswith("simulate: "), first
    proc.send_signal(sent)
    rest = proc.stderr.read()
    assert proc.wait(timeout=60) == code
    lines = [x for x in rest.splitlines() if not x.startswith("simulate: ")]
    assert lines == ["auvsim: interrupted; nothing was published"], rest
    assert list(tmp_path.iterdir()) == []


def test_numba_cache_falls_back_when_home_is_unwritable(tmp_path):
    home = tmp_path / "home-is-a-file"
    home.write_text("")
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "XDG_CACHE_HOME")}
    code = (
        "import os, tempfile, auvsim; from auvsim.physics import layer_kernel; "
        "print(os.environ['NUMBA_CACHE_DIR'].startswith(tempfile.gettempdir()))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env={**env, "HOME": str(home)}, cwd=ROOT)  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "True"


@pytest.mark.parametrize("argv", [["list"], ["--version"], ["run", "--help"]])
def test_light_commands_load_no_physics(argv):
    """Start-up: listing and help must not pay for MuJoCo, numba or the renderer."""
    code = (
        "import sys\nfrom auvsim.cli import main\n"
        f"try:\n    main({argv!r})\nexcept SystemExit:\n    pass\n"
        "print(sorted(m for m in ('mujoco', 'numba', 'dm_control', 'matplotlib') "
        "if m in sys.modules))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1] == "[]"


@pytest.mark.parametrize("value", ["foo", "EGLL"])
def test_an_unknown_mujoco_gl_is_a_clear_error(value, tmp_path):
    """MuJoCo itself raises a RuntimeError on import: the command names the values instead."""
    proc = subprocess.run(
        [sys.executable, "-m", "auvsim.cli", "simulate", "--duration-s", "1",
         "--out", str(tmp_path / "o")],
        capture_output=True, text=True, env={**os.environ, "MUJOCO_GL": value},
    )  # fmt: skip
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    assert f"MUJOCO_GL={value!r}" in proc.stderr
    assert all(name in proc.stderr for name in ("egl", "osmesa", "glfw"))
    assert not (tmp_path / "o").exists()

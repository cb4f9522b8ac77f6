"""The interactive viewer (`auvsim view`): its run is `auvsim run`'s, its keys move the set
points the vehicle then reaches, its pacing keeps to the clock, and under a real X server
(Xvfb, started here) its window shows the vehicle in the model's colour and obeys keys."""

import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from auvsim.errors import InputError
from auvsim.experiments.runner import run_scenario
from auvsim.experiments.scenarios import load_scenario
from auvsim.vehicles.vehicle import load_vehicle
from auvsim.viewer import window
from auvsim.viewer.live import DEPTH_STEP_M, HEADING_STEP_DEG, LiveRun
from auvsim.viewer.pacing import MAX_LAG_S, Pacer

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def sailfish():
    return load_vehicle("sailfish")


def live_samples(live: LiveRun, periods: int) -> list:
    out = [live.sample]
    for _ in range(periods):
        out.append(live.step())
    return out


@pytest.mark.parametrize(
    ("scenario", "controller"),
    [("heading_change", "pid"), ("path_tracking_current_ilos", "fuzzy-adrc-mfac")],
)
def test_left_alone_the_live_run_is_the_recorded_run(sailfish, scenario, controller):
    """Sample for sample what run_scenario (Simulation.run's loop) records: the viewer steps
    the same physics, servos, holds, guidance, sensor and controller."""
    sc = replace(load_scenario(scenario), duration_s=6.0)
    traj = run_scenario(sc, controller, sailfish).trajectory
    live = LiveRun(sc, controller, sailfish)
    with live.sim.layer:
        live.start()
        native = live.sim.layer.native
        samples = live_samples(live, len(traj["t_s"]) - 1)
    # the record's heading is in [0, 360), the sample's in (-180, 180]
    got = np.array([[*s.position_ned_m, math.degrees(s.heading_rad) % 360.0,
                     math.degrees(s.rudder_rad)] for s in samples])  # fmt: skip
    want = np.column_stack([traj[c] for c in ("x_m", "y_m", "z_m", "heading_deg", "rudder_deg")])
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)
    if scenario == "heading_change":  # still water: MuJoCo calls the compiled layer itself
        assert native


def test_keys_move_the_set_points_and_the_vehicle_follows(sailfish):
    """Two presses to starboard and one down: the desired heading is the scenario's 30 deg
    plus 20, the depth set point 1 m deeper, and 60 s later the vehicle holds both."""
    sc = load_scenario("heading_change")  # 30 deg from t = 0 to 40 s
    live = LiveRun(sc, "pid", sailfish)
    with live.sim.layer:
        live.start()
        live.step()
        assert math.degrees(live.desired_rad) == pytest.approx(30.0)
        live.turn(+1)
        live.turn(+1)
        live.dive(+1)
        assert math.degrees(live.manual_heading_rad) == pytest.approx(30 + 2 * HEADING_STEP_DEG)
        assert live.holds.depth_m == sc.depth_m + DEPTH_STEP_M
        samples = live_samples(live, 600)
    last = samples[-50:]  # the last 5 s
    headings = np.degrees([s.heading_rad for s in last])
    depths = np.array([s.position_ned_m[2] for s in last])
    assert np.max(np.abs(headings - 50.0)) < 1.0
    assert np.max(np.abs(depths - (sc.depth_m + 1.0))) < 0.15
    # the scenario's own step to 60 deg at 40 s no longer applies: the keys hold 50
    assert math.degrees(live.desired_rad) == pytest.approx(50.0)


def test_turning_wraps_through_north(sailfish):
    live = LiveRun(load_scenario("heading_change"), "pid", sailfish)
    live.start()
    live.desired_rad = math.radians(175.0)
    live.turn(+1)
    assert math.degrees(live.manual_heading_rad) == pytest.approx(-175.0)


def test_a_depth_beyond_the_range_is_refused_and_named(sailfish):
    sc = replace(load_scenario("heading_change"), depth_m=1.5)
    live = LiveRun(sc, "pid", sailfish)
    live.start()
    with pytest.raises(InputError, match=r"depth set point must be in \[1, 11000\] m"):
        live.dive(-1)
    assert live.holds.depth_m == 1.5  # not clamped, not applied


def test_an_unknown_controller_is_refused_before_the_simulation_is_built(sailfish):
    with pytest.raises(InputError, match="unknown controller 'nope'; known: pid"):
        LiveRun(load_scenario("heading_change"), "nope", sailfish)


def test_the_key_codes_are_glfws():
    glfw = pytest.importorskip("glfw")
    assert (window.KEY_RIGHT, window.KEY_LEFT, window.KEY_UP, window.KEY_DOWN, window.KEY_SPACE) \
        == (glfw.KEY_RIGHT, glfw.KEY_LEFT, glfw.KEY_UP, glfw.KEY_DOWN, glfw.KEY_SPACE)


def test_queued_keys_act_at_the_next_sample(sailfish):
    live = LiveRun(load_scenario("heading_change"), "pid", sailfish)
    viewer = window.Viewer(live)
    live.start()
    live.desired_rad = 0.0
    for key in (window.KEY_LEFT, window.KEY_UP, window.KEY_UP, window.KEY_SPACE):
        viewer.keys.put(key)
    assert live.manual_heading_rad is None  # nothing before the stepping thread takes them
    viewer.handle_keys()
    assert math.degrees(live.manual_heading_rad) == pytest.approx(-HEADING_STEP_DEG)
    assert live.holds.depth_m == live.scenario.depth_m - 2 * DEPTH_STEP_M
    assert viewer.paused


class FakeClock:
    def __init__(self):
        self.now = 100.0
        self.slept = []

    def __call__(self):
        return self.now

    def sleep(self, s):
        self.slept.append(s)
        self.now += s


def test_pacing_waits_for_the_wall_clock_at_the_speed_factor():
    clock = FakeClock()
    pacer = Pacer(speed=2.0, clock=clock, sleep=clock.sleep)
    pacer.start(10.0)
    clock.now += 0.1  # computing took 0.1 s
    assert pacer.wait(11.0) == 0.0  # 1 simulated second is due 0.5 wall s after the start
    assert clock.slept == [pytest.approx(0.4)]
    assert pacer.reached(11.0) == pytest.approx(2.0)


def test_pacing_behind_levels_the_clocks_instead_of_a_burst():
    clock = FakeClock()
    pacer = Pacer(speed=1.0, clock=clock, sleep=clock.sleep)
    pacer.start(0.0)
    clock.now += 0.2
    assert pacer.wait(0.1) == pytest.approx(0.1)  # behind, within MAX_LAG_S: no sleep
    clock.now += 1.0
    assert pacer.wait(0.2) == pytest.approx(1.0) and 1.0 > MAX_LAG_S
    # levelled at (now, 0.2): the next 0.1 s is due 0.1 s from now, not at once
    assert pacer.wait(0.3) == 0.0
    assert clock.slept == [pytest.approx(0.1)]
    assert pacer.reached(0.3) == pytest.approx(0.3 / 1.3)


def test_a_pause_is_left_out_of_the_reached_speed():
    clock = FakeClock()
    pacer = Pacer(speed=1.0, clock=clock, sleep=clock.sleep)
    pacer.start(0.0)
    pacer.wait(1.0)
    pacer.stop(1.0)
    clock.now += 50.0  # paused
    pacer.start(1.0)
    pacer.wait(2.0)
    assert pacer.reached(2.0) == pytest.approx(1.0)


@pytest.mark.parametrize(("speed", "duration"), [(0.0, None), (1e3, None), (1.0, -1.0)])
def test_bad_numbers_are_refused_with_their_range(speed, duration):
    with pytest.raises(InputError, match=r"(--speed|--duration-s) must be in [(\[].*[)\]]"):
        window.check_options(speed, duration)


def test_no_display_is_a_clear_error():
    with pytest.raises(window.NoDisplay, match=r"DISPLAY is not set.*xvfb-run -a auvsim view"):
        window.check_display({})
    window.check_display({"DISPLAY": ":0"})  # named: the window will tell


def run_cli(args, env, timeout=120):
    return subprocess.run([sys.executable, "-m", "auvsim.cli", *args], capture_output=True,
                          text=True, env=env, timeout=timeout, cwd=ROOT)  # fmt: skip


def test_cli_without_a_display_exits_2_with_the_remedy():
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    proc = run_cli(["view", "heading_change"], env)
    assert proc.returncode == 2
    assert "DISPLAY is not set" in proc.stderr and "xvfb-run" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_cli_with_an_unreachable_display_exits_2(tmp_path):
    env = {**os.environ, "DISPLAY": ":9999"}  # no server there
    proc = run_cli(["view", "heading_change"], env)
    assert proc.returncode == 2, proc.stderr
    assert "cannot open the display ':9999'" in proc.stderr
    assert "Traceback" not in proc.stderr


class FakeHandle:
    """launch_passive's handle, closed by the user after `closes_after` syncs."""

    def __init__(self, closes_after):
        import mujoco

        self.cam = mujoco.MjvCamera()
        self.user_scn = mujoco.MjvScene(mujoco.MjModel.from_xml_string("<mujoco/>"), 2000)
        self.syncs, self.closes_after, self.closed, self.texts = 0, closes_after, False, None
        self.data, self.sync_times = None, []

    def launch(self, model, data, **kwargs):
        self.data = data
        return self

    def is_running(self):
        return not self.closed and self.syncs < self.closes_after

    def sync(self):
        self.syncs += 1
        self.sync_times.append(self.data.time)

    def lock(self):
        import contextlib

        return contextlib.nullcontext()

    def set_texts(self, texts):
        self.texts = texts

    def close(self):
        self.closed = True


def test_closing_the_window_ends_the_run_and_removes_the_layer(sailfish, monkeypatch):
    import mujoco.viewer

    from auvsim.physics.plugin import DISPATCHER

    handle = FakeHandle(closes_after=40)
    monkeypatch.setattr(window, "check_display", lambda: None)
    monkeypatch.setattr(window, "_open_glfw", lambda: None)
    monkeypatch.setattr(mujoco.viewer, "launch_passive", handle.launch, raising=False)
    live = LiveRun(load_scenario("heading_change"), "pid", sailfish)
    viewer = window.Viewer(live, speed=100.0)
    summary = viewer.run()
    assert summary.stopped == "window closed"
    assert handle.closed and DISPATCHER.active == 0 and not live.sim.layer.installed
    # a frame every 100 / 30 simulated seconds (100 x real time, 30 frames a wall second), at
    # the first physics step (dt) that reaches it; the run ends within the period of the last
    gaps = np.diff(handle.sync_times)
    assert len(gaps) == 39
    assert np.all((gaps >= 100 / 30 - 1e-6) & (gaps < 100 / 30 + live.scenario.dt_s + 1e-6))
    h = live.scenario.control_period_s
    assert handle.sync_times[-1] <= summary.t_s <= handle.sync_times[-1] + h + 1e-9
    assert "heading" in handle.texts[0][2] and "Left / Right" in handle.texts[1][2]


# -- a real window under Xvfb ----------------------------------------------------------------

needs_xvfb = pytest.mark.skipif(
    shutil.which("Xvfb") is None,
    reason="Xvfb is not installed (make setup-system installs it, with the GL libraries)",
)


@pytest.fixture
def xserver():
    """A private X server on a free display number (Xvfb chooses it: -displayfd)."""
    read, write = os.pipe()
    proc = subprocess.Popen(
        ["Xvfb", "-displayfd", str(write), "-screen", "0", "800x600x24", "-nolisten", "tcp"],
        pass_fds=(write,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    os.close(write)
    with os.fdopen(read) as f:
        number = f.readline().strip()
    assert number.isdigit(), "Xvfb did not start"
    yield f":{number}"
    proc.terminate()
    proc.wait(timeout=10)


@pytest.fixture
def start_view():
    """Starts `auvsim view` on a display; whatever is still running at the end is killed."""
    started = []

    def start(display, args):
        env = {**os.environ, "DISPLAY": display}
        proc = subprocess.Popen(
            [sys.executable, "-m", "auvsim.cli", "view", *args], env=env, cwd=ROOT,
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
            # a shell's background job (CI may run so) ignores SIGINT, and a child inherits
            # that: give the command the terminal's default, as a user's Ctrl-C meets it
            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
        )  # fmt: skip
        started.append(proc)
        return proc

    yield start
    for proc in started:
        if proc.poll() is None:
            proc.kill()
            proc.communicate(timeout=30)


def wait_for_window(proc) -> None:
    """Until the command says its window is open."""
    line = proc.stderr.readline()
    assert line.startswith("view: heading_change"), line + proc.stderr.read()


def hull_pixels(image: np.ndarray, rgba) -> int:
    """Pixels whose chromaticity (colour whatever the shading) is the hull's, lit enough to
    tell: the trail and set-point line are drawn lighter, the grid blue, the text white."""
    rgb = image[..., :3].astype(float)
    total = rgb.sum(axis=2)
    lit = total > 60
    chroma = rgb[lit] / total[lit, None]
    want = np.asarray(rgba[:3]) / sum(rgba[:3])
    return int(np.sum(np.max(np.abs(chroma - want), axis=1) < 0.05))


def grab(display) -> np.ndarray:
    from PIL import ImageGrab

    return np.asarray(ImageGrab.grab(xdisplay=display))


@needs_xvfb
def test_the_window_shows_the_vehicle_in_its_colour(xserver, sailfish, start_view):
    proc = start_view(xserver, ["heading_change", "--controller", "pid", "--duration-s", "40"])
    wait_for_window(proc)
    rgba = sailfish.model.geom_rgba[sailfish.model.geom("hull").id]
    best, frame = 0, None
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and best < 1000:
        time.sleep(0.5)
        image = grab(xserver)
        count = hull_pixels(image, rgba)
        if count > best:
            best, frame = count, image
    assert frame is not None, "the screen stayed without the vehicle's colour"
    # not blank: a good share of the screen drawn, in many colours
    drawn = frame[..., :3].sum(axis=2) > 30
    assert drawn.mean() > 0.01  # a black background: grid, hull and text are a few %
    assert len(np.unique(frame.reshape(-1, frame.shape[-1]), axis=0)) > 50
    # the hull: about 150 x 25 pixels at 2.4 hull lengths in this window
    assert best >= 1000, f"{best} pixels in the hull's colour"


def press(display: str, *keys: str) -> None:
    """Keys typed into the viewer's window (X test events to the focused window)."""
    if shutil.which("xdotool") is None:
        pytest.skip("xdotool is not installed (make setup-system installs it)")
    env = {**os.environ, "DISPLAY": display}
    found = subprocess.run(["xdotool", "search", "--sync", "--name", "MuJoCo"], env=env,
                           capture_output=True, text=True, timeout=60)  # fmt: skip
    typed = [word for key in keys for word in ("key", key)]
    subprocess.run(["xdotool", "windowfocus", "--sync", found.stdout.split()[0], *typed],
                   env=env, check=True, timeout=60)  # fmt: skip


@needs_xvfb
def test_keys_in_the_window_move_the_set_points(xserver, start_view):
    proc = start_view(xserver, ["heading_change", "--controller", "pid", "--duration-s", "20"])
    wait_for_window(proc)
    press(xserver, "Up", "Up", "Right")
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    summary = json.loads(out)
    assert summary["stopped"] == "duration reached"
    assert summary["t_s"] == pytest.approx(20.0)
    assert summary["depth_set_m"] == load_scenario("heading_change").depth_m - 2 * DEPTH_STEP_M
    assert summary["desired_heading_deg"] == pytest.approx(30.0 + HEADING_STEP_DEG)
    # paced: never ahead of the wall clock (under load it may be behind)
    assert summary["real_time_factor"] <= 1.05


@needs_xvfb
def test_backspace_restarts_the_run(xserver, start_view):
    """MuJoCo's reset key: the run starts again from the scenario's state, set points too,
    and runs its whole duration from there, whole control periods only."""
    proc = start_view(xserver, ["heading_change", "--controller", "pid", "--duration-s", "12"])
    wait_for_window(proc)
    press(xserver, "Up")
    time.sleep(3.0)
    press(xserver, "BackSpace")
    start = time.monotonic()
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    summary = json.loads(out)
    assert summary["t_s"] == pytest.approx(12.0, abs=1e-9)
    assert summary["depth_set_m"] == load_scenario("heading_change").depth_m
    assert time.monotonic() - start > 12.0 / 1.05  # the 12 s ran after the restart


@needs_xvfb
def test_ctrl_c_closes_the_window_and_exits_130(xserver, start_view):
    proc = start_view(xserver, ["heading_change", "--controller", "pid"])
    wait_for_window(proc)
    time.sleep(2.0)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "auvsim: interrupted" in err and "Traceback" not in err

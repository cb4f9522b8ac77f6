"""`auvsim view`: a LiveRun in MuJoCo's passive viewer (mujoco.viewer.launch_passive).

The viewer shows the Simulation's own MjModel and MjData, on which the hydrodynamic layer is
installed, so what is drawn is the state being simulated. This thread steps the physics and
calls `sync()` about FRAMES_PER_S times a wall second, paced to real time (auvsim.viewer.pacing);
MuJoCo's thread draws. Keys arrive on MuJoCo's thread and are queued; they take effect at the
next control sample. The text is the videos' (auvsim.video.hud) in MuJoCo's own font, which has
no degree sign.
"""

import math
import os
import queue
import sys
import threading
import time
import warnings
from collections import deque
from dataclasses import dataclass
from itertools import pairwise

import mujoco
import numpy as np

from auvsim.errors import AuvsimError, InputError, require_range
from auvsim.physics.frames import S3
from auvsim.video.colors import lighter, with_alpha
from auvsim.video.hud import header_text, vehicle_text
from auvsim.video.job import hull_length_m
from auvsim.video.overlay import Connector, GeomLayer, Segments
from auvsim.video.views import CHASE_DISTANCE_LENGTHS, CHASE_ELEVATION_DEG
from auvsim.viewer.live import DEPTH_STEP_M, HEADING_STEP_DEG, LiveRun
from auvsim.viewer.pacing import MAX_SPEED, MIN_SPEED, Pacer

FRAMES_PER_S = 30.0  # wall-clock frames a second handed to the viewer
TRAIL_POINTS = 600  # one a control period: a minute at 10 Hz
GRID_STEP_M = 4.0  # a reference grid below the vehicle, fixed in the world: the motion cue
GRID_HALF_M = 40.0
GRID_BELOW_M = 4.0
GRID_RGBA = (0.25, 0.45, 0.6, 0.6)
LINE_PX = 2.0
TRAIL_LIGHTER, DESIRED_LIGHTER = 0.35, 0.6  # mixed with white (auvsim.video.colors.lighter)
DEGREE = " deg"  # MuJoCo's font is ASCII
# GLFW key codes (glfw.KEY_*), as the viewer hands them to the key callback
KEY_RIGHT, KEY_LEFT, KEY_DOWN, KEY_UP, KEY_SPACE = 262, 263, 264, 265, 32
KEYS_HELP = (
    f"Left / Right   desired heading -/+ {HEADING_STEP_DEG:g}{DEGREE}\n"
    f"Up / Down      depth -/+ {DEPTH_STEP_M:g} m\n"
    "Space          pause\n"
    "Backspace      restart\n"
    "mouse          orbit, zoom (the camera follows the vehicle)"
)


class NoDisplay(AuvsimError):
    """There is no display to open a window on."""


NO_DISPLAY_HELP = (
    "auvsim view opens a window and needs a display. Run it on a desktop, over `ssh -X`, or "
    "in a virtual one: `xvfb-run -a auvsim view ...` (Debian package xvfb). For a video "
    "without a display use `auvsim run SCENARIO --video`."
)


def check_display(environ: "os._Environ[str] | dict[str, str]" = os.environ) -> None:
    """Refuse before any work when no display is named (Linux: DISPLAY or WAYLAND_DISPLAY)."""
    if sys.platform.startswith("linux") and not (
        environ.get("DISPLAY") or environ.get("WAYLAND_DISPLAY")
    ):
        raise NoDisplay(f"no display: DISPLAY is not set. {NO_DISPLAY_HELP}")


def _open_glfw() -> None:
    """GLFW initialised here, where a failure can be reported (in the viewer's own thread it
    would leave launch_passive waiting for ever)."""
    try:
        import glfw
    except ImportError as exc:
        raise NoDisplay(f"the Python package glfw is missing ({exc}); reinstall auvsim") from None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ok = glfw.init()
    if not ok:
        why = "; ".join(str(w.message) for w in caught) or "glfw.init() failed"
        shown = os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
        raise NoDisplay(f"cannot open the display {shown!r} ({why}). {NO_DISPLAY_HELP}")


@dataclass
class ViewSummary:
    """Where the run was when the viewer stopped."""

    stopped: str  # "window closed" or "duration reached"
    t_s: float
    heading_deg: float
    desired_heading_deg: float
    depth_m: float
    depth_set_m: float
    real_time_factor: float


class KeyQueue:
    """Key codes from the viewer's thread, taken by the stepping thread."""

    def __init__(self) -> None:
        self._keys: queue.SimpleQueue[int] = queue.SimpleQueue()

    def put(self, keycode: int) -> None:
        self._keys.put(int(keycode))

    def take(self) -> list[int]:
        out = []
        while True:
            try:
                out.append(self._keys.get_nowait())
            except queue.Empty:
                return out


class TextPoster:
    """Hands the latest text to the viewer from a thread of its own: the viewer's set_texts
    waits until MuJoCo's thread has drawn a frame (about 0.1 s on a CPU renderer), which
    would hold the simulation back to a third of real time."""

    def __init__(self, handle) -> None:
        self._handle = handle
        self._latest: list[tuple] | None = None
        self._ready = threading.Condition()
        self._closed = False
        self._thread = threading.Thread(target=self._serve, name="auvsim-view-text", daemon=True)
        self._thread.start()

    def post(self, texts: list[tuple]) -> None:
        with self._ready:
            self._latest = texts
            self._ready.notify()

    def close(self) -> None:
        with self._ready:
            self._closed = True
            self._ready.notify()

    def _serve(self) -> None:
        while True:
            with self._ready:
                self._ready.wait_for(lambda: self._latest is not None or self._closed)
                if self._closed:
                    return
                texts, self._latest = self._latest, None
            self._handle.set_texts(texts)


def check_options(speed: float, duration_s: float | None) -> None:
    """The command's numbers, checked before anything loads."""
    require_range("--speed", speed, MIN_SPEED, MAX_SPEED)
    if duration_s is not None:
        require_range("--duration-s", duration_s, 0.0, 1e6, low_open=True, unit="s")


class Viewer:
    """The live run, its keys, its text and its geoms, driven by `run()`."""

    def __init__(self, live: LiveRun, speed: float = 1.0, duration_s: float | None = None):
        check_options(speed, duration_s)
        self.live = live
        self.pacer = Pacer(speed)
        self.duration_s = duration_s
        self.keys = KeyQueue()
        self.paused = False
        self.message = ""
        self.trail: deque[np.ndarray] = deque(maxlen=TRAIL_POINTS)
        model = live.sim.model
        hull = model.geom("hull").id
        self.rgba = tuple(float(c) for c in model.geom_rgba[hull])
        self.length_m = hull_length_m(live.vehicle)
        self._layer: GeomLayer | None = None
        self._texts: TextPoster | None = None
        self._last_time = 0.0
        self._next_frame = 0.0

    # -- keys --------------------------------------------------------------------------------
    def handle_keys(self) -> None:
        """Apply the queued keys (at a control sample)."""
        for key in self.keys.take():
            try:
                if key in (KEY_RIGHT, KEY_LEFT):
                    self.live.turn(1 if key == KEY_RIGHT else -1)
                elif key in (KEY_UP, KEY_DOWN):
                    self.live.dive(1 if key == KEY_DOWN else -1)
                elif key == KEY_SPACE:
                    self.paused = not self.paused
                    t = self.live.sim.data.time
                    self.pacer.stop(t) if self.paused else self.pacer.start(t)
                self.message = ""
            except InputError as exc:  # a depth beyond the range: said on screen, not applied
                self.message = str(exc)

    # -- drawing -----------------------------------------------------------------------------
    def text(self) -> list[tuple]:
        live, s = self.live, self.live.sample
        current = None if s.water_ned is None else s.water_ned[:2]
        name = live.controller_name
        lines = [
            header_text(s.time_s, self.pacer.speed, current, DEGREE),
            vehicle_text(name, s.heading_rad, live.desired_rad, s.rudder_rad, DEGREE),
            f"depth {s.position_ned_m[2]:6.1f} m  set {live.holds.depth_m:6.1f} m  "
            f"pitch {math.degrees(s.pitch_rad):+5.1f}{DEGREE}  speed {s.nu_r[0]:4.2f} m/s",
        ]
        if live.manual_heading_rad is not None:
            lines.append("desired heading: from the keys")
        if self.paused:
            lines.append("paused")
        else:
            reached = self.pacer.reached(s.time_s)
            if reached < 0.9 * self.pacer.speed:
                lines.append(f"behind real time: x{reached:.2f} reached")
        if self.message:
            lines.append(self.message)
        fonts, grids = mujoco.mjtFontScale, mujoco.mjtGridPos
        return [
            (fonts.mjFONTSCALE_150, grids.mjGRID_TOPLEFT, "\n".join(lines), ""),
            (fonts.mjFONTSCALE_100, grids.mjGRID_BOTTOMLEFT, KEYS_HELP, ""),
        ]

    def geoms(self) -> list[Connector]:
        """The trail, the desired heading and the reference grid, MuJoCo world coordinates."""
        s, line = self.live.sample, mujoco.mjtGeom.mjGEOM_LINE
        here = self.live.sim.data.qpos[:3].copy()  # now, not at the last control sample
        out = []
        points = [*self.trail, here]
        # lighter than the hull, so the hull is the only thing in its own colour
        trail_rgba = np.array(with_alpha(lighter(self.rgba, TRAIL_LIGHTER), 0.9))
        out += [Connector(line, a, b, trail_rgba, LINE_PX) for a, b in pairwise(points)]
        if math.isfinite(self.live.desired_rad):
            d = self.live.desired_rad
            ahead = S3 @ (3.0 * self.length_m * np.array([math.cos(d), math.sin(d), 0.0]))
            rgba = np.array(lighter(self.rgba, DESIRED_LIGHTER))
            out.append(Connector(line, here, here + ahead, rgba, LINE_PX))
        out += self._grid(*s.position_ned_m)
        return out

    @staticmethod
    def _grid(north: float, east: float, depth: float) -> list[Connector]:
        """Lines every GRID_STEP_M north and east (fixed in the world) GRID_BELOW_M below the
        vehicle, GRID_HALF_M around it."""
        rgba, out = np.array(GRID_RGBA), []
        n = int(2 * GRID_HALF_M / GRID_STEP_M) + 2
        for axis, along, across in ((0, north, east), (1, east, north)):
            first = math.floor((along - GRID_HALF_M) / GRID_STEP_M) * GRID_STEP_M
            for k in range(n):
                a, b = np.full(3, depth + GRID_BELOW_M), np.full(3, depth + GRID_BELOW_M)
                a[axis] = b[axis] = first + k * GRID_STEP_M
                a[1 - axis], b[1 - axis] = across - GRID_HALF_M, across + GRID_HALF_M
                out.append(Connector(mujoco.mjtGeom.mjGEOM_LINE, S3 @ a, S3 @ b, rgba, 1.0))
        return out

    def draw(self, handle, texts: TextPoster) -> None:
        scn = handle.user_scn
        if self._layer is None:
            empty = np.zeros((0, 3))
            self._layer = GeomLayer(scn, Segments(empty, empty, np.zeros((0, 4)), LINE_PX))
        scn.ngeom = 0
        self._layer.draw(0, self.geoms())
        texts.post(self.text())

    # -- running -----------------------------------------------------------------------------
    def run(self) -> ViewSummary:
        check_display()
        _open_glfw()
        try:
            import mujoco.viewer
        except (ImportError, RuntimeError) as exc:
            raise NoDisplay(f"MuJoCo's viewer cannot start ({exc}). {NO_DISPLAY_HELP}") from None
        live, sim = self.live, self.live.sim
        stopped = "window closed"
        with sim.layer:
            live.start()
            before = set(threading.enumerate())
            handle = mujoco.viewer.launch_passive(
                sim.model, sim.data, key_callback=self.keys.put,
                show_left_ui=False, show_right_ui=False,
            )  # fmt: skip
            window_threads = set(threading.enumerate()) - before
            print(f"view: {live.scenario.name} with {live.controller_name} on "
                  f"{live.vehicle.name}; close the window or press Ctrl-C to stop",
                  file=sys.stderr, flush=True)  # fmt: skip
            self._texts = TextPoster(handle)
            try:
                self._aim(handle)
                self.pacer.start(sim.data.time)
                self._frame(handle)
                while handle.is_running():
                    self.handle_keys()
                    if self.paused:
                        self._frame(handle, paced=False)
                        time.sleep(1.0 / FRAMES_PER_S)
                        continue
                    if self.duration_s is not None and live.sample.time_s >= self.duration_s - 1e-9:
                        stopped = "duration reached"
                        break
                    self.trail.append(S3 @ live.sample.position_ned_m)
                    live.step(lambda: self._frame_if_due(handle))
            finally:
                self._texts.close()
                handle.close()
                # MuJoCo's thread destroys the window and its GL context; leaving before it
                # has (GLFW terminated at exit under it) ends in an X error or a hang.
                for thread in window_threads:
                    thread.join(timeout=10.0)
        s = live.sample
        return ViewSummary(
            stopped, s.time_s, math.degrees(s.heading_rad), math.degrees(live.desired_rad),
            float(s.position_ned_m[2]), live.holds.depth_m, self.pacer.reached(s.time_s),
        )  # fmt: skip

    def _aim(self, handle) -> None:
        """The camera behind the vehicle, following it (the mouse still orbits and zooms)."""
        with handle.lock():
            cam = handle.cam
            cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
            cam.trackbodyid = self.live.sim.model.body("hull").id
            cam.distance = CHASE_DISTANCE_LENGTHS * self.length_m
            cam.elevation = CHASE_ELEVATION_DEG
            cam.azimuth = -math.degrees(self.live.sample.heading_rad)

    def _frame_if_due(self, handle) -> bool:
        t = self.live.sim.data.time
        return t + 1e-9 >= self._next_frame and handle.is_running() and self._frame(handle)

    def _frame(self, handle, paced: bool = True) -> bool:
        """Draw and hand the state to the viewer; True if the viewer reset it (Backspace) and
        the run was restarted."""
        d = self.live.sim.data
        if paced:
            self.pacer.wait(d.time)
        self.draw(handle, self._texts)
        handle.sync()
        restarted = d.time < self._last_time - 1e-9
        if restarted:  # the viewer reset the data (its Backspace): the run from its start
            self.pacer.stop(self._last_time)
            self.live.start()
            self.trail.clear()
            self.pacer.start(d.time)
        self._last_time = d.time
        self._next_frame = d.time + self.pacer.speed / FRAMES_PER_S
        return restarted

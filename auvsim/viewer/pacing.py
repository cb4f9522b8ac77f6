"""Real-time pacing: simulation time kept at `speed` times wall-clock time.

A simulation that runs ahead waits; one that falls behind (a slow machine, a large speed
factor) is not made to catch up in a burst: once it lags more than MAX_LAG_S of wall time the
clocks are set level again, and `reached` says how fast it really went.
"""

import time
from collections.abc import Callable

from auvsim.errors import require_range

MAX_LAG_S = 0.25  # wall seconds behind before the clocks are set level
MIN_SPEED, MAX_SPEED = 0.01, 100.0


class Pacer:
    """wait(t) returns once the wall-clock time at which simulation time t is due has come."""

    def __init__(
        self,
        speed: float = 1.0,
        clock: Callable[[], float] = time.monotonic,
        sleep: Callable[[float], None] = time.sleep,
    ):
        self.speed = require_range("--speed", speed, MIN_SPEED, MAX_SPEED)
        self._clock, self._sleep = clock, sleep
        self._wall0 = self._sim0 = 0.0  # the clocks' common origin
        self._seg_wall = self._seg_sim = 0.0  # where the running stretch began
        self._done_wall = self._done_sim = 0.0  # the stretches before it (pauses left out)

    def start(self, sim_time_s: float) -> None:
        """Begin, or resume after a pause or restart, at this simulation time, now."""
        now = self._clock()
        self._wall0 = self._seg_wall = now
        self._sim0 = self._seg_sim = sim_time_s

    def stop(self, sim_time_s: float) -> None:
        """A pause begins (or the run restarts): the stretch since start() is counted."""
        self._done_wall += self._clock() - self._seg_wall
        self._done_sim += sim_time_s - self._seg_sim

    def wait(self, sim_time_s: float) -> float:
        """Sleep until sim_time_s is due; returns how far behind (wall s) it was, 0 if not."""
        due = self._wall0 + (sim_time_s - self._sim0) / self.speed
        now = self._clock()
        if due > now:
            self._sleep(due - now)
            return 0.0
        if now - due > MAX_LAG_S:  # no burst to catch up: level again
            self._wall0, self._sim0 = now, sim_time_s
        return now - due

    def reached(self, sim_time_s: float) -> float:
        """Simulation seconds per wall second so far (nan before any wall time has passed)."""
        wall = self._done_wall + self._clock() - self._seg_wall
        sim = self._done_sim + sim_time_s - self._seg_sim
        return sim / wall if wall > 0.0 else float("nan")

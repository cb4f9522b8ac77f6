"""The sensor models: each samples the simulator's truth at its own instants k / rate_hz,
delivers a measurement latency_s after its instant and holds it until the next (a zero-order
hold), with its noise and bias drawn from its own seeded generator.

The truth is given once a control sample (auvsim.sim.sample.Sample); at an instant between two
samples it is interpolated linearly (heading unwrapped first), so a sensor's delay does not
snap to the control period. Before t = 0 the vehicle is taken as in its initial state.
"""

import math
from collections import deque

import numpy as np

from auvsim.navigation.specs import AhrsSpec, DepthSensorSpec, DvlSpec, GnssSpec, GyroSpec
from auvsim.physics.frames import wrap_pi
from auvsim.sim.sample import Sample

_EPS_S = 1e-9  # times within this are the same instant (float sums of control periods)


class SampleClock:
    """When a sensor measures (instants k / rate_hz) and what the truth was then."""

    def __init__(self, rate_hz: float, latency_s: float):
        self.period_s = 1.0 / rate_hz
        self.latency_s = latency_s
        self._times: deque[float] = deque()
        self._values: deque[np.ndarray] = deque()
        self._k: int | None = None

    def feed(self, t_s: float, truth: np.ndarray) -> tuple[float, np.ndarray] | None:
        """Take the truth at t_s (times increase from call to call). Returns (instant, the
        truth at that instant) if a newer measurement is out by t_s, else None (the sensor
        holds its last one). A sensor faster than the calls gives only its latest instant."""
        times, values = self._times, self._values
        times.append(t_s)
        values.append(truth)
        k = math.floor((t_s - self.latency_s) / self.period_s + 1e-9)
        if k == self._k:
            return None
        self._k = k
        instant = k * self.period_s
        while len(times) > 1 and times[1] <= instant + _EPS_S:
            times.popleft()
            values.popleft()
        if len(times) == 1 or instant <= times[0] + _EPS_S:
            return instant, values[0]
        f = (instant - times[0]) / (times[1] - times[0])
        return instant, values[0] + f * (values[1] - values[0])


class Ahrs:
    """Roll, pitch and heading (rad): truth + constant bias + white noise."""

    def __init__(self, spec: AhrsSpec, rng: np.random.Generator):
        self.spec, self.rng = spec, rng
        self.clock = SampleClock(spec.rate_hz, spec.latency_s)
        bias, noise = spec.attitude_bias_deg, spec.attitude_noise_deg
        self._bias = np.radians([bias, bias, spec.heading_bias_deg])
        self._sigma = np.radians([noise, noise, spec.heading_noise_deg])
        self._unwrapped: float | None = None  # the truth's heading made continuous
        self.roll_rad = self.pitch_rad = self.heading_rad = math.nan

    def update(self, s: Sample) -> bool:
        last = self._unwrapped
        heading = s.heading_rad if last is None else last + wrap_pi(s.heading_rad - last)
        self._unwrapped = heading
        out = self.clock.feed(s.time_s, np.array([s.roll_rad, s.pitch_rad, heading]))
        if out is None:
            return False
        m = out[1] + self._bias + self._sigma * self.rng.standard_normal(3)
        self.roll_rad, self.pitch_rad, self.heading_rad = float(m[0]), float(m[1]), wrap_pi(m[2])
        return True


class Gyro:
    """Body rates p, q, r (rad/s): truth + a bias random walk + white noise."""

    def __init__(self, spec: GyroSpec, rng: np.random.Generator):
        self.spec, self.rng = spec, rng
        self.clock = SampleClock(spec.rate_hz, spec.latency_s)
        self.bias_rad_s = np.full(3, math.radians(spec.bias_dps))
        self._walk = math.radians(spec.bias_walk_dps_rts)
        self._sigma = math.radians(spec.noise_dps)
        self._bias_time_s = 0.0  # the walk starts at t = 0
        self.rates_rad_s = np.full(3, math.nan)

    def update(self, s: Sample) -> bool:
        out = self.clock.feed(s.time_s, s.nu[3:6].copy())
        if out is None:
            return False
        instant, truth = out
        # the walk over the time since its last step, however many instants went unread:
        # Gaussian increments of variance walk^2 dt add up exactly
        elapsed = max(instant - self._bias_time_s, 0.0)
        self._bias_time_s = max(instant, self._bias_time_s)
        step = self._walk * math.sqrt(elapsed)
        self.bias_rad_s = self.bias_rad_s + step * self.rng.standard_normal(3)
        self.rates_rad_s = truth + self.bias_rad_s + self._sigma * self.rng.standard_normal(3)
        return True


class DepthSensor:
    """Depth (m, down): truth + constant bias + white noise."""

    def __init__(self, spec: DepthSensorSpec, rng: np.random.Generator):
        self.spec, self.rng = spec, rng
        self.clock = SampleClock(spec.rate_hz, spec.latency_s)
        self.depth_m = math.nan

    def update(self, s: Sample) -> bool:
        out = self.clock.feed(s.time_s, s.position_ned_m[2:3].copy())
        if out is None:
            return False
        noise = self.spec.noise_m * self.rng.standard_normal()
        self.depth_m = float(out[1][0] + self.spec.bias_m + noise)
        return True


class Dvl:
    """Body-frame velocity (m/s, FRD) over the seabed while locked on it, else through the
    water, with white noise of std noise_fraction |v| + noise_mps on each axis. Bottom lock:
    mode "bottom" and an altitude over the seabed in (0, bottom_range_m]."""

    def __init__(self, spec: DvlSpec, seabed_depth_m: float | None, rng: np.random.Generator):
        self.spec, self.rng = spec, rng
        self.seabed_depth_m = seabed_depth_m
        self.clock = SampleClock(spec.rate_hz, spec.latency_s)
        self.velocity_mps = np.full(3, math.nan)
        self.bottom_lock = False
        self.instant_s = math.nan

    def update(self, s: Sample) -> bool:
        truth = np.concatenate((s.nu[0:3], s.nu_r[0:3], s.position_ned_m[2:3]))
        out = self.clock.feed(s.time_s, truth)
        if out is None:
            return False
        self.instant_s, v = out
        self.bottom_lock = self.locked(float(v[6]))
        velocity = v[0:3] if self.bottom_lock else v[3:6]
        sigma = self.spec.noise_fraction * float(np.linalg.norm(velocity)) + self.spec.noise_mps
        self.velocity_mps = velocity + sigma * self.rng.standard_normal(3)
        return True

    def locked(self, depth_m: float) -> bool:
        """Bottom lock at this depth."""
        if self.spec.mode != "bottom" or self.seabed_depth_m is None:
            return False
        return 0.0 < self.seabed_depth_m - depth_m <= self.spec.bottom_range_m


class Gnss:
    """Horizontal position fixes (north, east; m) with white noise, only while the depth is
    at most surface_depth_m; without a fix the last one is kept and `fix` is False."""

    def __init__(self, spec: GnssSpec, rng: np.random.Generator):
        self.spec, self.rng = spec, rng
        self.clock = SampleClock(spec.rate_hz, spec.latency_s)
        self.position_ne_m = np.full(2, math.nan)
        self.fix = False
        self.instant_s = math.nan

    def update(self, s: Sample) -> bool:
        """True if a new fix came out."""
        out = self.clock.feed(s.time_s, s.position_ned_m.copy())
        if out is None:
            return False
        self.instant_s, truth = out
        noise = self.spec.noise_m * self.rng.standard_normal(2)
        self.fix = bool(truth[2] <= self.spec.surface_depth_m)
        if self.fix:
            self.position_ne_m = truth[0:2] + noise
        return self.fix

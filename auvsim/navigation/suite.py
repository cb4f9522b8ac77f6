"""The navigation sensors of one run together: fed the truth once a control sample, they give
the heading controller its heading and yaw rate and keep the dead reckoning going."""

import math

import numpy as np

from auvsim.navigation.dead_reckoning import DeadReckoning
from auvsim.navigation.sensors import Ahrs, DepthSensor, Dvl, Gnss, Gyro
from auvsim.navigation.specs import SensorSuite
from auvsim.sim.sample import Sample

# the recorded columns (a trajectory's extra signals), in order
COLUMNS = (
    "meas_roll_deg",
    "meas_pitch_deg",
    "meas_heading_deg",
    "meas_p_dps",
    "meas_q_dps",
    "meas_r_dps",
    "meas_depth_m",
    "meas_dvl_u_mps",
    "meas_dvl_v_mps",
    "meas_dvl_w_mps",
    "dvl_bottom_lock",
    "gnss_fix",
    "meas_gnss_north_m",
    "meas_gnss_east_m",
    "dr_north_m",
    "dr_east_m",
    "dr_depth_m",
    "dr_error_m",
)


class Navigation:
    """One run's sensors (each with its own generator, spawned from the suite's seed in a
    fixed order) and its dead reckoning. Call `update` once a control sample, times
    increasing; `measure` is update plus what the heading controller reads."""

    def __init__(self, spec: SensorSuite):
        if not isinstance(spec, SensorSuite):
            raise TypeError(f"spec must be a SensorSuite, got {spec!r}")
        self.spec = spec
        rngs = [np.random.default_rng(s) for s in np.random.SeedSequence(spec.seed).spawn(5)]
        self.ahrs = Ahrs(spec.ahrs, rngs[0])
        self.gyro = Gyro(spec.gyro, rngs[1])
        self.depth = DepthSensor(spec.depth, rngs[2])
        self.dvl = Dvl(spec.dvl, spec.seabed_depth_m, rngs[3])
        self.gnss = Gnss(spec.gnss, rngs[4])
        self.dead_reckoning: DeadReckoning | None = None
        self._row: dict[str, float] = dict.fromkeys(COLUMNS, math.nan)

    def update(self, s: Sample) -> None:
        if self.dead_reckoning is None:
            self.dead_reckoning = DeadReckoning(s.position_ned_m)
        dr = self.dead_reckoning
        a = self.ahrs
        a.update(s)
        self.gyro.update(s)
        if self.depth.update(s):
            dr.depth_m = self.depth.depth_m
        if self.dvl.update(s):
            dr.add_velocity(self.dvl.instant_s, self.dvl.velocity_mps, a.roll_rad, a.pitch_rad,
                            a.heading_rad)  # fmt: skip
        if self.gnss.update(s):
            dr.reset_horizontal(self.gnss.instant_s, self.gnss.position_ne_m)
        estimate = dr.estimate_ne_m(s.time_s)
        error = math.hypot(estimate[0] - s.position_ned_m[0], estimate[1] - s.position_ned_m[1])
        self._row = dict(
            zip(
                COLUMNS,
                (
                    math.degrees(a.roll_rad),
                    math.degrees(a.pitch_rad),
                    math.degrees(a.heading_rad) % 360.0,
                    *np.degrees(self.gyro.rates_rad_s).tolist(),
                    self.depth.depth_m,
                    *self.dvl.velocity_mps.tolist(),
                    float(self.dvl.bottom_lock),
                    float(self.gnss.fix),
                    *self.gnss.position_ne_m.tolist(),
                    float(estimate[0]),
                    float(estimate[1]),
                    dr.depth_m,
                    error,
                ),
                strict=True,
            )
        )

    def measure(self, s: Sample) -> tuple[float, float]:
        """Update, then the AHRS heading and the gyro's yaw rate (rad, rad/s)."""
        self.update(s)
        return self.ahrs.heading_rad, float(self.gyro.rates_rad_s[2])

    def hold_sample(self, s: Sample) -> Sample:
        """The sample as the depth and pitch hold reads it (after `update` with it): the depth
        sensor's depth, the AHRS pitch and the gyro's pitch rate. The speed through the water
        stays the truth: the speed hold stands for the propeller's own speed loop."""
        position, nu = s.position_ned_m.copy(), s.nu.copy()
        position[2], nu[4] = self.depth.depth_m, self.gyro.rates_rad_s[1]
        return s._replace(position_ned_m=position, pitch_rad=self.ahrs.pitch_rad, nu=nu)

    def signals(self) -> dict[str, float]:
        """The latest measurements and dead-reckoning estimate, for the trajectory record."""
        return dict(self._row)

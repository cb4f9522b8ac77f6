"""Dead reckoning: the position from the DVL's body velocity turned to north-east-down by the
AHRS attitude, integrated at the DVL's rate, with the depth from the depth sensor; and its
drift against the true track."""

import math

import numpy as np

from auvsim.physics.frames import rotation_from_euler


class DeadReckoning:
    """Integrates each DVL velocity by the trapezoidal rule between DVL instants (second-order:
    exact for a velocity linear in time), starting at t = 0 from the known launch position.
    Between DVL instants the position is carried on with the last velocity, so it is an
    estimate for the time it is read, not for the DVL's last instant."""

    def __init__(self, start_ned_m: np.ndarray):
        self.position_ne_m = np.array(start_ned_m[0:2], dtype=float)
        self.depth_m = float(start_ned_m[2])
        self._time_s = 0.0  # of position_ne_m
        self._velocity_ne: np.ndarray | None = None  # at _time_s

    def add_velocity(
        self, instant_s: float, body_velocity_mps: np.ndarray, roll: float, pitch: float,
        heading: float,
    ) -> None:  # fmt: skip
        """One DVL measurement (its instant, FRD velocity) with the attitude (rad) then."""
        ne = (rotation_from_euler(roll, pitch, heading) @ body_velocity_mps)[0:2]
        t = max(instant_s, 0.0)  # before t = 0 the vehicle is at its launch position
        if self._velocity_ne is not None:
            self.position_ne_m += 0.5 * (t - self._time_s) * (self._velocity_ne + ne)
        self._time_s, self._velocity_ne = t, ne

    def reset_horizontal(self, instant_s: float, fix_ne_m: np.ndarray) -> None:
        """Take a position fix (e.g. GNSS at the surface) as the position at its instant."""
        self.position_ne_m = np.array(fix_ne_m, dtype=float)
        self._time_s = max(instant_s, 0.0)

    def estimate_ne_m(self, t_s: float) -> np.ndarray:
        """The horizontal position at t_s (at or after the last DVL instant)."""
        if self._velocity_ne is None:
            return self.position_ne_m.copy()
        return self.position_ne_m + (t_s - self._time_s) * self._velocity_ne


def drift_metrics(
    north_m: np.ndarray, east_m: np.ndarray, dr_north_m: np.ndarray, dr_east_m: np.ndarray
) -> dict[str, float]:
    """The dead reckoning's horizontal error against the true track: at the end, its
    maximum, the distance travelled (the true track's length) and the final error as a
    percentage of that distance."""
    error = np.hypot(dr_north_m - north_m, dr_east_m - east_m)
    distance = float(np.sum(np.hypot(np.diff(north_m), np.diff(east_m))))
    final = float(error[-1])
    return {
        "dr_final_error_m": final,
        "dr_max_error_m": float(np.max(error)),
        "dr_distance_m": distance,
        "dr_drift_percent": 100.0 * final / distance if distance > 0.0 else math.nan,
    }

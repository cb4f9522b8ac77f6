"""The kinds of moving water besides the uniform current (`currents.CurrentSpec`) and the
waves (`waves`): depth profiles, horizontal shear, an eddy, each optionally modulated by a
tide. Each is a frozen, validated description; `field.WaterField` evaluates their sum.

Frames and signs: positions and velocities in NED (x north, y east, z down, z = depth below
the mean surface); a direction is where the water flows toward, clockwise from north, like a
heading (as in `currents`).
"""

import math
from dataclasses import dataclass, field

from auvsim.errors import InputError, require_range
from auvsim.physics.currents import SPEED_RANGE_MPS

# Sea floors where AUVs work: from a 1 m deep lake edge to the deepest trench.
WATER_DEPTH_RANGE_M = (1.0, 11_000.0)
# Seabed roughness length z0: about 1e-5 m (mud) to 0.01 m (gravel and ripples), Soulsby,
# Dynamics of Marine Sands (1997), table 7; up to 0.1 m for rock and kelp.
ROUGHNESS_RANGE_M = (1e-6, 0.1)
# A shear of 0.1 1/s changes the current by 1 m/s over 10 m: the strongest frontal and
# tidal-channel shears; beyond it the water is turbulent, which these fields are not.
SHEAR_RANGE_PER_S = (-0.1, 0.1)
# Eddies: circulation up to ~1e6 m^2/s (a Gulf Stream ring: 1 m/s at 150 km radius), core
# radius from 1 m (a wake vortex behind a pier) to 500 km.
CIRCULATION_RANGE_M2_S = (-1e6, 1e6)
CORE_RADIUS_RANGE_M = (1.0, 5e5)
DRIFT_RANGE_MPS = (-5.0, 5.0)
# Tides: the semi-diurnal M2 is 12.42 h, the diurnal K1 23.93 h; from 10 min (seiches in a
# lake or harbour) to 30 days (spring-neap and longer).
TIDE_PERIOD_RANGE_S = (600.0, 30 * 86400.0)
TIDE_FACTOR_RANGE = (-10.0, 10.0)
POSITION_RANGE_M = (-1e7, 1e7)


def _direction(name: str, value: float) -> float:
    return require_range(name, value, -360.0, 360.0, unit="deg")


@dataclass(frozen=True)
class Tide:
    """Multiplies a kind's velocity by mean + amplitude cos(2 pi t / period + phase): with
    the defaults (mean 0, amplitude 1) a reversing tidal stream whose peak is the kind's
    stated velocity."""

    period_s: float = 44_712.0  # M2
    amplitude: float = 1.0
    phase_deg: float = 0.0
    mean: float = 0.0

    def __post_init__(self) -> None:
        require_range("tide period_s", self.period_s, *TIDE_PERIOD_RANGE_S, unit="s")
        require_range("tide amplitude", self.amplitude, *TIDE_FACTOR_RANGE)
        require_range("tide mean", self.mean, *TIDE_FACTOR_RANGE)
        _direction("tide phase_deg", self.phase_deg)


@dataclass(frozen=True)
class PowerLawProfile:
    """U(z) = U_surface ((d - z)/d)^exponent over water depth d, toward direction; the 1/7
    law of DNV-RP-C205 (2019) sec. 4.1.4 for tidal currents. Zero at and below the seabed."""

    surface_speed_mps: float
    direction_deg: float
    water_depth_m: float
    exponent: float = 1.0 / 7.0
    tide: Tide | None = None

    def __post_init__(self) -> None:
        require_range("power_law surface_speed_mps", self.surface_speed_mps, *SPEED_RANGE_MPS,
                      unit="m/s")  # fmt: skip
        _direction("power_law direction_deg", self.direction_deg)
        require_range("power_law water_depth_m", self.water_depth_m, *WATER_DEPTH_RANGE_M,
                      unit="m")  # fmt: skip
        # below 1/20 the profile is a plug; above 1 it is concave the wrong way
        require_range("power_law exponent", self.exponent, 0.05, 1.0)


@dataclass(frozen=True)
class LogProfile:
    """The bottom boundary layer, U(h) = U_ref ln(h/z0) / ln(h_ref/z0) at height h = d - z
    above the seabed (the law of the wall; Soulsby 1997 sec. 3.2), zero for h <= z0."""

    reference_speed_mps: float
    direction_deg: float
    water_depth_m: float
    reference_height_m: float = 1.0
    roughness_m: float = 0.001
    tide: Tide | None = None

    def __post_init__(self) -> None:
        require_range("log_profile reference_speed_mps", self.reference_speed_mps,
                      *SPEED_RANGE_MPS, unit="m/s")  # fmt: skip
        _direction("log_profile direction_deg", self.direction_deg)
        require_range("log_profile water_depth_m", self.water_depth_m, *WATER_DEPTH_RANGE_M,
                      unit="m")  # fmt: skip
        require_range("log_profile roughness_m", self.roughness_m, *ROUGHNESS_RANGE_M, unit="m")
        require_range("log_profile reference_height_m", self.reference_height_m,
                      self.roughness_m, self.water_depth_m, low_open=True,
                      unit="m (above roughness_m, at most water_depth_m)")  # fmt: skip


@dataclass(frozen=True)
class TabulatedProfile:
    """Rows (depth m, speed m/s, direction deg), depths increasing: the north and east
    components are interpolated linearly in depth and held beyond the first and last rows
    (the DNV-RP-C205 sec. 4.1.5 way of stating a measured profile)."""

    rows: tuple[tuple[float, float, float], ...]
    tide: Tide | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.rows, tuple) or len(self.rows) < 2:
            raise InputError(f"profile rows must be at least two (depth, speed, direction) rows, "
                             f"got {self.rows!r}")  # fmt: skip
        for i, row in enumerate(self.rows):
            if not isinstance(row, tuple) or len(row) != 3:
                raise InputError(f"profile rows[{i}] must be (depth_m, speed_mps, "
                                 f"direction_deg), got {row!r}")  # fmt: skip
            require_range(f"profile rows[{i}].depth_m", row[0], 0.0, WATER_DEPTH_RANGE_M[1],
                          unit="m")  # fmt: skip
            require_range(f"profile rows[{i}].speed_mps", row[1], *SPEED_RANGE_MPS, unit="m/s")
            _direction(f"profile rows[{i}].direction_deg", row[2])
            if i and not row[0] > self.rows[i - 1][0]:
                raise InputError(f"profile rows[{i}].depth_m ({row[0]}) must be deeper than "
                                 f"the row before ({self.rows[i - 1][0]})")  # fmt: skip


@dataclass(frozen=True)
class LinearShear:
    """A horizontal current that grows across its direction: U = speed + rate * n, n the
    distance to starboard of the flow direction from the point (north_m, east_m). Its
    vorticity is -rate about the down axis (rate > 0: faster water to starboard of the flow)."""

    speed_mps: float
    direction_deg: float
    rate_per_s: float
    north_m: float = 0.0
    east_m: float = 0.0
    tide: Tide | None = None

    def __post_init__(self) -> None:
        require_range("shear speed_mps", self.speed_mps, *SPEED_RANGE_MPS, unit="m/s")
        _direction("shear direction_deg", self.direction_deg)
        require_range("shear rate_per_s", self.rate_per_s, *SHEAR_RANGE_PER_S, unit="1/s")
        require_range("shear north_m", self.north_m, *POSITION_RANGE_M, unit="m")
        require_range("shear east_m", self.east_m, *POSITION_RANGE_M, unit="m")


@dataclass(frozen=True)
class LambOseenEddy:
    """A Lamb-Oseen vortex, v_theta(r) = Gamma / (2 pi r) (1 - exp(-r^2 / r_c^2)), the same
    at every depth, centred at (north_m, east_m) + drift * t. Gamma > 0 turns clockwise seen
    from above (positive about the down axis, like a heading)."""

    circulation_m2_s: float
    core_radius_m: float
    north_m: float = 0.0
    east_m: float = 0.0
    drift_north_mps: float = 0.0
    drift_east_mps: float = 0.0
    tide: Tide | None = None

    def __post_init__(self) -> None:
        require_range("eddy circulation_m2_s", self.circulation_m2_s, *CIRCULATION_RANGE_M2_S,
                      unit="m^2/s")  # fmt: skip
        require_range("eddy core_radius_m", self.core_radius_m, *CORE_RADIUS_RANGE_M, unit="m")
        require_range("eddy north_m", self.north_m, *POSITION_RANGE_M, unit="m")
        require_range("eddy east_m", self.east_m, *POSITION_RANGE_M, unit="m")
        require_range("eddy drift_north_mps", self.drift_north_mps, *DRIFT_RANGE_MPS,
                      unit="m/s")  # fmt: skip
        require_range("eddy drift_east_mps", self.drift_east_mps, *DRIFT_RANGE_MPS, unit="m/s")

    @property
    def peak_speed_mps(self) -> float:
        """Largest v_theta, at r = 1.1209 r_c (the root of 1 + 2 x = exp(x), x = (r/r_c)^2)."""
        x = 1.2564312086261696
        return self.circulation_m2_s / (2 * math.pi * self.core_radius_m * math.sqrt(x)) * (
            1 - math.exp(-x))


@dataclass(frozen=True)
class GriddedField:
    """A current read from a NetCDF file (see `gridded.load_grid`): the arrays on a
    rectilinear grid (time s, depth m, north m, east m), each axis increasing (a single
    point means constant along that axis), and u_north, u_east of shape (nt, nz, ny, nx)."""

    time_s: tuple[float, ...]
    depth_m: tuple[float, ...]
    north_m: tuple[float, ...]
    east_m: tuple[float, ...]
    u_north: object = field(repr=False)  # numpy arrays; compared by identity
    u_east: object = field(repr=False)
    source: str = ""
    tide: Tide | None = None


KINDS = (PowerLawProfile, LogProfile, TabulatedProfile, LinearShear, LambOseenEddy, GriddedField)

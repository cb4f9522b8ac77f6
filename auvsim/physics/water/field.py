"""The water: any sum of currents, profiles, shear, eddies, gridded fields and waves.

`WaterSpec` lists the parts; `WaterField` packs them once into the two arrays the compiled
kernel reads (`layer_kernel.water_point`) and evaluates them at a point: velocity, gradient
and time derivative in NED, and the material acceleration Dv/Dt = dv/dt + (v . grad) v that
a fluid particle (and the Froude-Krylov and added-mass forces) feels. A current with
Gauss-Markov variation draws its random sequence block by block as the run goes, which only
Python can do: it is evaluated by `currents.CurrentField` and passed to the kernel as a
uniform velocity and acceleration; every other kind is evaluated inside the kernel.
"""

import math
from dataclasses import dataclass, fields, is_dataclass

import numba
import numpy as np

from auvsim.errors import InputError, require_range
from auvsim.physics import layer_kernel as lk
from auvsim.physics.currents import CurrentField, CurrentSpec
from auvsim.physics.water import kinds as wk
from auvsim.physics.water import waves as ww

PARTS = (CurrentSpec, *wk.KINDS, *ww.WAVE_KINDS)


@dataclass(frozen=True)
class WaterSpec:
    """The sum of its parts (each a CurrentSpec, a kind of `kinds` or a wave of `waves`)."""

    parts: tuple = ()

    def __post_init__(self) -> None:
        if not isinstance(self.parts, tuple):
            raise TypeError(f"water parts must be a tuple, got {self.parts!r}")
        for i, part in enumerate(self.parts):
            if not isinstance(part, PARTS):
                names = ", ".join(c.__name__ for c in PARTS)
                raise TypeError(f"water parts[{i}] must be one of {names}, got {part!r}")

    def description(self) -> list[dict]:
        """Each part as plain data for a run's JSON: its kind and its fields (a grid's arrays
        left out, as in its repr)."""
        return [_described(part) for part in self.parts]

    @classmethod
    def of(cls, *parts: object) -> "WaterSpec":
        """A WaterSpec of these parts; None parts and still currents are left out."""
        kept = tuple(p for p in parts if p is not None
                     and not (isinstance(p, CurrentSpec) and p.is_still))  # fmt: skip
        return cls(kept)

    @property
    def is_still(self) -> bool:
        return not self.parts

    @property
    def currents(self) -> tuple[CurrentSpec, ...]:
        return tuple(p for p in self.parts if isinstance(p, CurrentSpec))

    def __add__(self, other: "WaterSpec") -> "WaterSpec":
        return WaterSpec(self.parts + other.parts)

    def seabeds(self) -> list[tuple[str, float]]:
        """(field, depth m) of every part that states a finite water depth: a depth profile
        or a finite-depth wave (the water ends there: below it the fields are not defined)."""
        names = {wk.PowerLawProfile: "power_law water_depth_m",
                 wk.LogProfile: "log_profile water_depth_m",
                 ww.RegularWave: "regular wave water_depth_m",
                 ww.IrregularSea: "sea water_depth_m"}  # fmt: skip
        return [(names[type(p)], float(p.water_depth_m)) for p in self.parts
                if type(p) in names and math.isfinite(p.water_depth_m)]  # fmt: skip


def bottoms(water: WaterSpec, seabed_depth_m: float | None = None) -> list[tuple[str, float]]:
    """(field, depth m) of every bottom the hull must stay above: the water's own (its
    seabeds) and a stated seabed (the DVL's), which must be a positive depth."""
    found = water.seabeds()
    if seabed_depth_m is not None:
        found.append(("sensors seabed_depth_m", require_range(
            "seabed_depth_m", seabed_depth_m, 0.0, None, low_open=True, unit="m")))  # fmt: skip
    return found


def check_hull_above(
    depth_m: float, radius_m: float, seabeds: list[tuple[str, float]], low_m: float,
    what: str = "depth_m",
) -> None:  # fmt: skip
    """Refuse a depth (`what`, of the CB, m; the start depth by default) that puts the hull
    (radius_m about the CB) at or below any (field, depth) of seabeds, naming the depth's
    allowed range (from low_m)."""
    for field, seabed in seabeds:
        if seabed - radius_m <= low_m:
            raise InputError(
                f"{field} = {seabed:g} m leaves no room for the hull (radius {radius_m:g} m) "
                f"below the shallowest depth allowed, {low_m:g} m: it must exceed "
                f"{low_m + radius_m:g} m"
            )
        if depth_m + radius_m >= seabed:
            raise InputError(
                f"{what} {depth_m:g} m puts the hull (radius {radius_m:g} m) at or below "
                f"{field} = {seabed:g} m: {what} must be in [{low_m:g}, "
                f"{seabed - radius_m:g}) m"
            )


def _described(value: object) -> object:
    if is_dataclass(value) and not isinstance(value, type):
        shown = {f.name: _described(getattr(value, f.name)) for f in fields(value) if f.repr}
        return {"kind": type(value).__name__, **shown}
    if isinstance(value, tuple | list):
        return [_described(v) for v in value]
    return value


def _tide_row(tide: wk.Tide | None) -> list[float]:
    if tide is None:
        return []
    return [tide.mean, tide.amplitude, 2 * math.pi / tide.period_s, math.radians(tide.phase_deg)]


def _direction(deg: float) -> list[float]:
    a = math.radians(deg)
    return [math.cos(a), math.sin(a)]


def _uniform_row(spec: CurrentSpec) -> list[float]:
    field = CurrentField(spec)
    rows = [x for start, before, after in field.segments for x in (start, *before, *after)]
    return [spec.ramp_s, len(field.segments), *field.initial, *rows]


def _pack_part(part: object) -> tuple[int, list[float]]:
    """(kernel kind, its params) of one part (the layouts `layer_kernel` documents)."""
    if isinstance(part, CurrentSpec):
        return lk.UNIFORM, _uniform_row(part)
    if isinstance(part, wk.PowerLawProfile):
        return lk.POWER_LAW, [part.surface_speed_mps, *_direction(part.direction_deg),
                              part.water_depth_m, part.exponent]  # fmt: skip
    if isinstance(part, wk.LogProfile):
        norm = math.log(part.reference_height_m / part.roughness_m)
        return lk.LOG_PROFILE, [part.reference_speed_mps, *_direction(part.direction_deg),
                                part.water_depth_m, part.roughness_m, norm]  # fmt: skip
    if isinstance(part, wk.TabulatedProfile):
        depth = [r[0] for r in part.rows]
        north = [r[1] * math.cos(math.radians(r[2])) for r in part.rows]
        east = [r[1] * math.sin(math.radians(r[2])) for r in part.rows]
        return lk.TABLE, [len(depth), *depth, *north, *east]
    if isinstance(part, wk.LinearShear):
        return lk.SHEAR, [part.speed_mps, *_direction(part.direction_deg), part.north_m,
                          part.east_m, part.rate_per_s]  # fmt: skip
    if isinstance(part, wk.LambOseenEddy):
        return lk.EDDY, [part.circulation_m2_s, part.core_radius_m, part.north_m, part.east_m,
                         part.drift_north_mps, part.drift_east_mps]  # fmt: skip
    if isinstance(part, wk.GriddedField):
        axes = (part.time_s, part.depth_m, part.north_m, part.east_m)
        return lk.GRID, [*(len(a) for a in axes), *(x for a in axes for x in a),
                         *np.ravel(part.u_north), *np.ravel(part.u_east)]  # fmt: skip
    rows = part.components_array()
    return lk.WAVES, [len(rows), *rows.ravel()]


class WaterField:
    """A WaterSpec packed for the kernel. `update(t)` brings the Python-evaluated currents
    (Gauss-Markov) to time t; `sample(position, t)` evaluates everything at one point."""

    def __init__(self, spec: WaterSpec):
        if not isinstance(spec, WaterSpec):
            raise TypeError(f"spec must be a WaterSpec, got {spec!r}")
        self.spec = spec
        self.python_currents = [CurrentField(c) for c in spec.currents
                                if c.gauss_markov is not None]  # fmt: skip
        rows, params = [], []
        for part in spec.parts:
            if isinstance(part, CurrentSpec) and part.gauss_markov is not None:
                continue
            kind, values = _pack_part(part)
            tide = _tide_row(getattr(part, "tide", None))
            offset = len(params)
            params += values
            rows.append((kind, offset, len(params) if tide else -1))
            params += tide
        self.kinds = np.array(rows, dtype=np.int64).reshape(-1, 3)
        self.params = np.array(params or [0.0], dtype=np.float64)
        self.extra_velocity = np.zeros(3)  # the Python-evaluated currents' sum, NED
        self.extra_acceleration = np.zeros(3)
        self._out = np.zeros(lk.WATER_SAMPLE + 3)
        # every wave part's components (waves.py rows), for the free surface's elevation
        waves = [p.components_array() for p in spec.parts if isinstance(p, ww.WAVE_KINDS)]
        self.wave_rows = r = np.concatenate(waves) if waves else np.zeros((0, ww.WAVE_COLUMNS))
        # elevation's operands, contiguous: the wavenumber vectors (north, east), w, eps, a
        self._wave_k = np.stack([r[:, ww.K] * r[:, ww.COS_BETA], r[:, ww.K] * r[:, ww.SIN_BETA]])
        self._wave_omega, self._wave_phase, self._wave_a = (
            r[:, ww.OMEGA].copy(), r[:, ww.PHASE].copy(), r[:, ww.AMPLITUDE].copy())
        self.update(0.0)

    @property
    def needs_python(self) -> bool:
        """Some part must be evaluated in Python before each physics evaluation."""
        return bool(self.python_currents)

    @property
    def is_uniform(self) -> bool:
        """The same water at every point (only uniform currents, however scheduled)."""
        return bool((self.kinds[:, 0] == lk.UNIFORM).all())

    @property
    def wave_update(self) -> tuple[float, float]:
        """(update period s, path tolerance m) of the waves on the hull (`update_period_s`):
        (0, 0), exact at every evaluation, unless every wave part asks for a period; then the
        shortest period and the tightest tolerance of them."""
        seas = [part for part in self.spec.parts if isinstance(part, ww.WAVE_KINDS)]
        if not seas or any(sea.update_period_s == 0.0 for sea in seas):
            return 0.0, 0.0
        return (min(sea.update_period_s for sea in seas),
                min(ww.path_tolerance_m(sea.components_array()) for sea in seas))  # fmt: skip

    def update(self, t: float) -> None:
        self.extra_velocity[:] = 0.0
        self.extra_acceleration[:] = 0.0
        for field in self.python_currents:
            field.update(t)
            self.extra_velocity += field.velocity_ned
            self.extra_acceleration += field.acceleration_ned

    def sample(self, position_ned: np.ndarray, t: float) -> "WaterSample":
        """The water at a NED position and time t (updates the Python-evaluated parts)."""
        self.update(t)
        out = self._out
        lk.water_sample(self.kinds, self.params, float(t), np.asarray(position_ned, float),
                        self.extra_velocity, self.extra_acceleration, out)  # fmt: skip
        return WaterSample(
            velocity=out[0:3].copy(),
            gradient=out[3:12].reshape(3, 3).copy(),
            time_derivative=out[12:15].copy(),
            acceleration=out[18:21].copy(),
        )

    def velocity(self, position_ned: np.ndarray, t: float) -> np.ndarray:
        return self.sample(position_ned, t).velocity

    def elevation(self, north_m: np.ndarray, east_m: np.ndarray, t: float) -> np.ndarray:
        """The free surface's elevation (m, up from the mean level) at horizontal points
        (arrays of one shape) at time t: the waves' sum of a cos(theta) (waves.py); 0 where
        there are none (no other part moves the surface). Linear theory's, as its kinematics."""
        north, east = np.broadcast_arrays(np.asarray(north_m, float), np.asarray(east_m, float))
        points = zip(north.ravel().tolist(), east.ravel().tolist(), strict=True)
        flat = [elevation_at(*self.wave_arrays, n, e, float(t)) for n, e in points]
        return np.array(flat).reshape(north.shape)

    @property
    def wave_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """elevation_at's first four arguments: the waves' wavenumber vectors (2, n; north,
        east), w, eps and a (contiguous, for the compiled surface stop)."""
        return self._wave_k, self._wave_omega, self._wave_phase, self._wave_a


@numba.njit(**lk.KERNEL_OPTIONS)
def elevation_at(wave_k: np.ndarray, omega: np.ndarray, phase: np.ndarray,
                 amplitude: np.ndarray, north: float, east: float, t: float) -> float:  # fmt: skip
    """The waves' free-surface elevation (m, up) at one horizontal point: sum over the
    components of a cos(k . x - w t + eps) (waves.py)."""
    eta = 0.0
    for i in range(amplitude.size):
        eta += amplitude[i] * math.cos(wave_k[0, i] * north + wave_k[1, i] * east
                                       - omega[i] * t + phase[i])  # fmt: skip
    return eta


@dataclass(frozen=True)
class WaterSample:
    """The water at one point: velocity (NED, m/s), gradient G[i, j] = dv_i/dx_j without the
    waves (1/s), dv/dt and the material acceleration Dv/Dt (m/s^2)."""

    velocity: np.ndarray
    gradient: np.ndarray
    time_derivative: np.ndarray
    acceleration: np.ndarray

    @property
    def rotation_rate(self) -> np.ndarray:
        """Half the vorticity, the local rotation rate of the water (NED, rad/s)."""
        g = self.gradient
        return 0.5 * np.array([g[2, 1] - g[1, 2], g[0, 2] - g[2, 0], g[1, 0] - g[0, 1]])

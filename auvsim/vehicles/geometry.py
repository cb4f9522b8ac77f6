"""Torpedo-AUV geometry: a Myring hull with cruciform tail fins, read from a TOML file.

Conventions (design/equations.md sections 1-2): body axes FRD, origin at the centre of buoyancy
(CB), x measured forward from the CB, so the nose tip is at x = +cb_from_nose_m and the tail end
at x = cb_from_nose_m - length_m. SI units, angles in radians.

Hull profile: Myring, "A theoretical study of body drag in subcritical axisymmetric flow",
Aeronautical Quarterly 27(3), 1976, with the truncated nose and tail (offsets a_off, c_off) of
Prestero, "Verification of a Six-Degree of Freedom Simulation Model for the REMUS Autonomous
Underwater Vehicle", MS thesis, MIT/WHOI, 2001 (hull-profile equations). With xi measured aft
from the nose tip, l_f = a - a_off + b and L = l_f + c - c_off:

    nose  (0 <= xi <= a - a_off):  R = d/2 [1 - ((xi + a_off - a) / a)^2]^(1/n)
    body  (a - a_off < xi <= l_f): R = d/2
    tail  (l_f < xi <= L):         R = d/2 - (3d/(2c^2) - tan(theta)/c) t^2
                                              + (d/c^3 - tan(theta)/c^2) t^3,   t = xi - l_f

Integrals over the hull use scipy.integrate.quad split at the profile's junctions (and at the
fins' edges), with epsabs 1e-13 and epsrel 1e-11: quad's error estimates are below 1e-10 of
each result for both vehicles in models/.
"""

import math
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, fields
from functools import cached_property
from pathlib import Path

import numpy as np
from scipy.integrate import quad

from auvsim.errors import InputError, require_range

QUAD_EPSABS = 1e-13
QUAD_EPSREL = 1e-11


@dataclass(frozen=True)
class _Range:
    """Allowed interval of one TOML field (bounds may depend on other fields, see checks)."""

    low: float
    high: float
    unit: str
    low_open: bool = True

    def check(self, name: str, value: object) -> float:
        return require_range(name, value, self.low, self.high, low_open=self.low_open,
                             unit=self.unit)  # fmt: skip

    def text(self) -> str:
        return f"{'(' if self.low_open else '['}{self.low:g}, {self.high:g}] {self.unit}".strip()


# Generous physical bounds: anything from a 0.5 m glider to a 20 m submarine model.
_HULL_FIELDS: dict[str, _Range] = {
    "a_m": _Range(0.0, 20.0, "m"),
    "a_offset_m": _Range(0.0, 20.0, "m", low_open=False),
    "b_m": _Range(0.0, 50.0, "m", low_open=False),
    "c_m": _Range(0.0, 20.0, "m"),
    "c_offset_m": _Range(0.0, 20.0, "m", low_open=False),
    "diameter_m": _Range(0.0, 5.0, "m"),
    "n": _Range(0.5, 10.0, ""),  # Myring's nose exponent; 2 is an ellipse
    "theta_rad": _Range(0.0, math.pi / 2, "rad", low_open=False),
    "crossflow_cd": _Range(0.0, 3.0, ""),  # Hoerner: 1.1 for a circular cylinder
    "skin_friction_cf": _Range(0.0, 0.05, ""),  # flat-plate value; about 3-5e-3 for AUVs
}
_HULL_OPTIONAL = ("cb_from_nose_m",)
_FIN_FIELDS: dict[str, _Range] = {
    "area_m2": _Range(0.0, 10.0, "m^2"),
    "span_m": _Range(0.0, 5.0, "m"),
    "effective_aspect_ratio": _Range(0.0, 20.0, ""),
    "post_x_m": _Range(-50.0, 50.0, "m", low_open=False),
    "leading_edge_x_m": _Range(-50.0, 50.0, "m", low_open=False),
    "trailing_edge_x_m": _Range(-50.0, 50.0, "m", low_open=False),
    "crossflow_cd": _Range(0.0, 3.0, ""),  # Prestero/Hoerner: 0.56 for REMUS's fins
}


def _myring_tail(t: np.ndarray, d: float, c: float, theta: float) -> np.ndarray:
    """Myring's cubic tail radius at t aft of the tail's start."""
    tan_th = math.tan(theta)
    return d / 2 - (3 * d / (2 * c**2) - tan_th / c) * t**2 + (d / c**3 - tan_th / c**2) * t**3


@dataclass(frozen=True)
class HullGeometry:
    """A Myring hull of revolution and the drag constants that belong to its surface."""

    a_m: float  # nose length of the untruncated Myring nose
    a_offset_m: float  # length cut off the nose tip
    b_m: float  # cylindrical mid-body length
    c_m: float  # tail length of the untruncated Myring tail
    c_offset_m: float  # length cut off the tail end
    diameter_m: float
    n: float  # nose exponent
    theta_rad: float  # tail half-angle at the (untruncated) tail tip
    crossflow_cd: float  # cross-flow drag coefficient of the hull's sections
    skin_friction_cf: float  # flat-plate skin-friction coefficient for the axial drag
    cb_from_nose_m: float | None = None  # stated CB position; None: the centroid of volume

    def __post_init__(self) -> None:
        for name, spec in _HULL_FIELDS.items():
            spec.check(f"hull.{name}", getattr(self, name))
        require_range("hull.a_offset_m", self.a_offset_m, 0.0, self.a_m, high_open=True,
                      unit="m (below hull.a_m)")  # fmt: skip
        require_range("hull.c_offset_m", self.c_offset_m, 0.0, self.c_m, high_open=True,
                      unit="m (below hull.c_m)")  # fmt: skip
        if self.cb_from_nose_m is not None:
            require_range("hull.cb_from_nose_m", self.cb_from_nose_m, 0.0, self.length_m,
                          low_open=True, high_open=True, unit="m (inside the hull)")  # fmt: skip
        # Myring's tail stays within 0 <= R <= d/2 exactly when tan(theta) <= 3d / (2c):
        # R - d/2 is t^2 times a linear function of t that is negative at t = c.
        require_range("hull.theta_rad", self.theta_rad, 0.0,
                      math.atan(1.5 * self.diameter_m / self.c_m),
                      unit="rad (= atan(1.5 d/c); steeper tails bulge beyond d/2)")  # fmt: skip

    # --- profile -------------------------------------------------------------------------
    @property
    def length_m(self) -> float:
        return self.a_m - self.a_offset_m + self.b_m + self.c_m - self.c_offset_m

    @property
    def _forebody_m(self) -> float:
        """l_f: nose tip to the start of the tail."""
        return self.a_m - self.a_offset_m + self.b_m

    @cached_property
    def nose_x_m(self) -> float:
        """x of the nose tip (forward of the CB)."""
        if self.cb_from_nose_m is not None:
            return self.cb_from_nose_m
        return self.centroid_from_nose_m()

    @property
    def tail_x_m(self) -> float:
        """x of the tail end (negative: aft of the CB)."""
        return self.nose_x_m - self.length_m

    def radius_from_nose(self, xi: float | np.ndarray) -> float | np.ndarray:
        """R at distance xi aft of the nose tip (0 outside the hull)."""
        xi_arr = np.asarray(xi, dtype=float)
        d, a, a_off = self.diameter_m, self.a_m, self.a_offset_m
        nose_end = a - a_off
        nose_arg = np.clip(1.0 - ((xi_arr + a_off - a) / a) ** 2, 0.0, None)
        tail = _myring_tail(xi_arr - self._forebody_m, d, self.c_m, self.theta_rad)
        r = np.where(xi_arr <= nose_end, d / 2 * nose_arg ** (1.0 / self.n),
                     np.where(xi_arr <= self._forebody_m, d / 2, tail))  # fmt: skip
        r = np.where((xi_arr < 0.0) | (xi_arr > self.length_m), 0.0, np.maximum(r, 0.0))
        return float(r) if r.ndim == 0 else r

    def radius(self, x: float | np.ndarray) -> float | np.ndarray:
        """R(x), x forward from the CB (0 outside the hull)."""
        return self.radius_from_nose(self.nose_x_m - np.asarray(x, dtype=float))

    def slope_from_nose(self, xi: float) -> float:
        """dR/dxi (analytic; infinite at an untruncated nose tip, where it is not needed)."""
        d, a, a_off, c = self.diameter_m, self.a_m, self.a_offset_m, self.c_m
        if xi <= a - a_off:
            s = (xi + a_off - a) / a
            base = max(1.0 - s * s, 1e-300)
            return d / 2 * (1.0 / self.n) * base ** (1.0 / self.n - 1.0) * (-2.0 * s / a)
        if xi <= self._forebody_m:
            return 0.0
        t, tan_th = xi - self._forebody_m, math.tan(self.theta_rad)
        return -2 * (3 * d / (2 * c**2) - tan_th / c) * t + 3 * (d / c**3 - tan_th / c**2) * t**2

    def breakpoints_x(self) -> tuple[float, float]:
        """x of the nose/mid-body and mid-body/tail junctions (kinks for quadrature)."""
        return (self.nose_x_m - (self.a_m - self.a_offset_m), self.nose_x_m - self._forebody_m)

    def profile_points(self, count: int = 64) -> tuple[np.ndarray, np.ndarray]:
        """(x, R) at `count` stations from the nose tip to the tail end, clustered at both
        ends (cosine spacing) where the profile curves most; x forward from the CB."""
        if count < 2:
            raise InputError(f"profile_points count must be at least 2, got {count!r}")
        xi = self.length_m * 0.5 * (1.0 - np.cos(np.linspace(0.0, math.pi, count)))
        return self.nose_x_m - xi, np.asarray(self.radius_from_nose(xi))

    # --- integrals (xi from the nose; independent of where the CB is) --------------------
    def _integrate_xi(self, f: Callable[[float], float]) -> float:
        points = (self.a_m - self.a_offset_m, self._forebody_m)
        value, _ = quad(f, 0.0, self.length_m, points=points, limit=200,
                        epsabs=QUAD_EPSABS, epsrel=QUAD_EPSREL)  # fmt: skip
        return value

    def plan_area_m2(self) -> float:
        """Projected (plan) area, integral of 2R."""
        return self._integrate_xi(lambda s: 2.0 * self.radius_from_nose(s))

    def volume_m3(self) -> float:
        """Displaced volume of the hull, integral of pi R^2."""
        return self._integrate_xi(lambda s: math.pi * self.radius_from_nose(s) ** 2)

    def centroid_from_nose_m(self) -> float:
        """Centroid of volume (the hull's own centre of buoyancy), aft of the nose tip."""
        moment = self._integrate_xi(lambda s: s * math.pi * self.radius_from_nose(s) ** 2)
        return moment / self.volume_m3()

    def wetted_area_m2(self) -> float:
        """Surface area of revolution, integral of 2 pi R sqrt(1 + R'^2) (end faces excluded)."""
        return self._integrate_xi(
            lambda s: 2 * math.pi * self.radius_from_nose(s)
            * math.sqrt(1.0 + self.slope_from_nose(s) ** 2)
        )  # fmt: skip

    def frontal_area_m2(self) -> float:
        return math.pi * self.diameter_m**2 / 4


@dataclass(frozen=True)
class FinGeometry:
    """Four identical fins in a cruciform at the tail: one pair is the rudder (upper and
    lower blades), the other the stern planes (port and starboard)."""

    area_m2: float  # planform area of one fin
    span_m: float  # one fin, root (hull surface at the post) to tip
    effective_aspect_ratio: float  # Hoerner's, for the fin on the hull (2 span^2 / area)
    post_x_m: float  # x of the fin post (the hinge), from the CB
    leading_edge_x_m: float
    trailing_edge_x_m: float
    crossflow_cd: float  # cross-flow drag coefficient of a fin

    def __post_init__(self) -> None:
        for name, spec in _FIN_FIELDS.items():
            spec.check(f"fins.{name}", getattr(self, name))
        require_range("fins.trailing_edge_x_m", self.trailing_edge_x_m, None,
                      self.leading_edge_x_m, high_open=True,
                      unit="m (aft of fins.leading_edge_x_m)")  # fmt: skip
        require_range("fins.post_x_m", self.post_x_m, self.trailing_edge_x_m,
                      self.leading_edge_x_m, unit="m (between the fins' edges)")  # fmt: skip

    @property
    def chord_m(self) -> float:
        """Root chord, leading to trailing edge."""
        return self.leading_edge_x_m - self.trailing_edge_x_m

    def tip_radius_m(self, hull: HullGeometry) -> float:
        """Fin tip height above the centre line (Prestero's a_fin): root radius + span."""
        return float(hull.radius(self.post_x_m)) + self.span_m

    def check_fits(self, hull: HullGeometry) -> None:
        """The fins must sit on the hull, and their tips must stand clear of it."""
        for name in ("leading_edge_x_m", "trailing_edge_x_m"):
            require_range(f"fins.{name}", getattr(self, name), hull.tail_x_m, hull.nose_x_m,
                          unit="m (on the hull)")  # fmt: skip


def _from_table(cls: type, table: object, section: str, ranges: Mapping[str, _Range],
                optional: tuple[str, ...] = ()) -> object:  # fmt: skip
    """Build a geometry dataclass from a TOML table; unknown or missing keys name the field."""
    if not isinstance(table, dict):
        raise InputError(f"missing [{section}] table")
    known = {f.name for f in fields(cls)}
    unknown = sorted(set(table) - known)
    if unknown:
        raise InputError(f"[{section}] has unknown key(s) {', '.join(unknown)}; "
                         f"known: {', '.join(sorted(known))}")  # fmt: skip
    for name, spec in ranges.items():
        if name not in table:
            raise InputError(f"{section}.{name} is missing; allowed range {spec.text()}")
    values = {k: table[k] for k in (*ranges, *optional) if k in table}
    return cls(**values)


def load_geometry(path: str | Path) -> tuple[HullGeometry, FinGeometry]:
    """Read [hull] and [fins] from a geometry TOML file; bad fields raise InputError
    (a ValueError) naming the field and its allowed range."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise InputError(f"geometry file not found: {path}") from None
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise InputError(f"geometry file {path} is unreadable: {exc}") from None
    hull = _from_table(HullGeometry, data.get("hull"), "hull", _HULL_FIELDS, _HULL_OPTIONAL)
    fins = _from_table(FinGeometry, data.get("fins"), "fins", _FIN_FIELDS)
    fins.check_fits(hull)
    return hull, fins

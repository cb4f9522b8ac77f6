"""Semi-empirical hydrodynamic coefficients of a finned Myring hull, after Prestero (2001).

T. Prestero, "Verification of a Six-Degree of Freedom Simulation Model for the REMUS Autonomous
Underwater Vehicle", MS thesis, MIT/WHOI, 2001, estimated every coefficient of REMUS 100 from
its geometry. This module rebuilds that estimate for any HullGeometry + FinGeometry. Output:
dimensional SI coefficients, body axes FRD, origin at the centre of buoyancy (CB), in
Prestero's lumped convention (the combined coefficients contain their added-mass/Munk, body and
fin parts; see design/equations.md section 2). Formulas and their sources are listed in
docs/estimation.md; each function below cites the one it implements.

Sign conventions (Prestero's): a positive rudder angle gives Y_uudr > 0 and N_uudr < 0; a
positive stern-plane angle gives Z_uuds < 0 and M_uuds < 0.
"""

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from scipy.integrate import quad

from auvsim.physics.coefficients import ANGULAR, REQUIRED, parse_name
from auvsim.vehicles.geometry import QUAD_EPSABS, QUAD_EPSREL, FinGeometry, HullGeometry

ADDED_MASS, BODY, FIN = "added_mass", "body", "fin"

# Every coefficient the model needs, and the fins' linear roll damping K_up, which Prestero's
# published set lacks (roll_lift_damping)
COEFFICIENT_KEYS = (*REQUIRED, "K_up")

# Hoerner, Fluid-Dynamic Lift (1985): body-lift slope of a slender body, 0.003 per degree per
# unit l/d (his figure for 6.7 <= l/d <= 10), centre of that lift at 0.65 l aft of the nose:
# Prestero's section 4.4 (Eqs. 4.34-4.36; his Table A.1 gives REMUS c_ydbeta = 1.20 per rad).
BODY_LIFT_PER_DEG_PER_LD = 0.003
BODY_LIFT_CP_FROM_NOSE_PER_L = 0.65
# Hoerner's section lift efficiency in c_L_alpha = 1 / (1/(2 a0 pi) + 1/(pi ARe)) (Prestero
# Eq. 4.38, a about 0.9).
FIN_SECTION_EFFICIENCY = 0.9


def _angular_count(key: str) -> int:
    """How many angles (rates, rudder angles, angular accelerations) the key multiplies."""
    term = parse_name(key)
    angular = sum(f.strip("|") in ANGULAR or f in ("dr", "ds") for f in term.factors)
    return angular + sum(f[0] in ANGULAR and f.endswith("dot") for f in term.factors)


def _unit(key: str) -> str:
    """SI unit with radians shown (Prestero's style): kg/m, kg/rad, kg m^2/rad^2, ..."""
    base, n = parse_name(key).unit, _angular_count(key)
    if n == 0:
        return base
    rad = "rad" if n == 1 else f"rad^{n}"
    return f"{base}/{rad}" if "/" not in base else f"{base.replace('/', '/(')} {rad})"


UNITS: dict[str, str] = {key: _unit(key) for key in COEFFICIENT_KEYS}


# --- integrals --------------------------------------------------------------------------------
def _integrate(
    f: Callable[[float], float], lo: float, hi: float, kinks: tuple[float, ...]
) -> float:
    """quad over [lo, hi], split at the kinks inside (accuracy: see auvsim.vehicles.geometry)."""
    points = [k for k in kinks if lo < k < hi]
    value, _ = quad(f, lo, hi, points=points or None, limit=200,
                    epsabs=QUAD_EPSABS, epsrel=QUAD_EPSREL)  # fmt: skip
    return value


def section_added_mass(hull: HullGeometry, fins: FinGeometry, rho: float, x: float) -> float:
    """Cross-flow added mass per unit length (strip theory; Prestero after Newman 1977 and
    Blevins 1979): pi rho R^2 for a circle, pi rho (a^2 - R^2 + R^4/a^2) for a circle with two
    fins of tip height a, used between the fins' leading and trailing edges."""
    r = hull.radius(x)
    if fins.trailing_edge_x_m <= x <= fins.leading_edge_x_m:
        a = fins.tip_radius_m(hull)
        return math.pi * rho * (a * a - r * r + r**4 / (a * a))
    return math.pi * rho * r * r


def _strip_added_mass_moment(hull: HullGeometry, fins: FinGeometry, rho: float, k: int) -> float:
    """Integral of x^k m_a(x) dx over the hull, fin section included."""
    kinks = (*hull.breakpoints_x(), fins.trailing_edge_x_m, fins.leading_edge_x_m)
    return _integrate(lambda x: x**k * section_added_mass(hull, fins, rho, x),
                      hull.tail_x_m, hull.nose_x_m, kinks)  # fmt: skip


# Strip-theory stations for the layer: 24 over a 3.6 m hull are 0.15 m apart, so the midpoint
# rule's relative error on a wave of length lambda is about (pi h / lambda)^2 / 6: 0.1 % at
# 3 m, the shortest wave that still acts across the hull (about 10 diameters).
HULL_STATIONS = 24


def hull_stations(hull: HullGeometry, fins: FinGeometry, rho: float,
                  count: int = HULL_STATIONS) -> np.ndarray:
    """(count, 3) rows (x forward of the CB, rho A(x) dx, (rho A(x) + m_a(x)) dx) at the
    midpoints of equal strips from the tail to the nose: the sectional displaced mass (the
    Froude-Krylov part) and cross-flow added mass (Prestero's m_a, as for Y_vdot) that the
    hydrodynamic layer weighs the water's acceleration with."""  # fmt: skip
    h = hull.length_m / count
    x = hull.tail_x_m + h * (np.arange(count) + 0.5)
    area = np.pi * np.asarray(hull.radius(x)) ** 2
    added = np.array([section_added_mass(hull, fins, rho, xi) for xi in x])
    return np.column_stack([x, rho * area * h, (rho * area + added) * h])


def lamb_k1(length_over_diameter: float) -> float:
    """Lamb's axial added-mass coefficient k1 of a prolate spheroid (Lamb, Hydrodynamics, 1932,
    sec. 373; tabulated by Blevins 1979, table 14.1, as Prestero's empirical alpha)."""
    e = math.sqrt(1.0 - 1.0 / length_over_diameter**2)
    alpha0 = 2.0 * (1.0 - e * e) / e**3 * (0.5 * math.log((1.0 + e) / (1.0 - e)) - e)
    return alpha0 / (2.0 - alpha0)


@dataclass(frozen=True)
class AddedMass:
    """The independent added-mass derivatives of a finned body of revolution; every other
    added-mass term follows from them (axisymmetry and C_A, see added_mass_parts)."""

    x_udot: float
    y_vdot: float  # = Z_wdot
    y_rdot: float  # = N_vdot = -Z_qdot = -M_wdot
    n_rdot: float  # = M_qdot
    k_pdot: float


def _added_mass(hull: HullGeometry, fins: FinGeometry, rho: float) -> AddedMass:
    """Prestero's added masses: strip theory across the hull (Y_vdot = -int m_a, Y_rdot =
    -int x m_a, N_rdot = -int x^2 m_a); X_udot from the equivalent spheroid,
    -(4/3) pi rho k1 (l/2)(d/2)^2; K_pdot from Blevins's cruciform, -int (2/pi) rho a^4 dx over
    the fin section (the hull of revolution adds nothing in roll)."""
    length, d = hull.length_m, hull.diameter_m
    spheroid_mass = 4.0 / 3.0 * math.pi * rho * (length / 2) * (d / 2) ** 2
    a = fins.tip_radius_m(hull)
    return AddedMass(
        x_udot=-lamb_k1(length / d) * spheroid_mass,
        y_vdot=-_strip_added_mass_moment(hull, fins, rho, 0),
        y_rdot=-_strip_added_mass_moment(hull, fins, rho, 1),
        n_rdot=-_strip_added_mass_moment(hull, fins, rho, 2),
        k_pdot=-2.0 / math.pi * rho * a**4 * fins.chord_m,
    )


def added_mass_parts(am: AddedMass) -> dict[str, float]:
    """The added-mass part of every coefficient that has one: the added masses, the cross terms
    of -C_A(nu) nu (C_A of Fossen, Handbook of Marine Craft Hydrodynamics, 2011, eq. 6.43) and
    the added-mass parts of the combined terms, Munk's N_uva = Y_vdot - X_udot among them
    (Prestero section 4.7)."""
    xu, yv, yr, nr, kp = am.x_udot, am.y_vdot, am.y_rdot, am.n_rdot, am.k_pdot
    zw, zq, mq = yv, -yr, nr  # axisymmetry: heave/pitch mirror sway/yaw
    return {
        "X_udot": xu, "X_wq": zw, "X_qq": zq, "X_vr": -yv, "X_rr": -yr,
        "Y_ur": xu, "Y_vdot": yv, "Y_rdot": yr, "Y_wp": -zw, "Y_pq": -zq,
        "Z_uq": -xu, "Z_wdot": zw, "Z_qdot": zq, "Z_vp": yv, "Z_rp": yr,
        "K_pdot": kp,
        "M_uw": -(zw - xu), "M_uq": -zq, "M_wdot": zq, "M_qdot": mq, "M_vp": -yr,
        "M_rp": kp - nr,
        "N_uv": yv - xu, "N_ur": yr, "N_vdot": yr, "N_rdot": nr, "N_wp": zq, "N_pq": mq - kp,
    }  # fmt: skip


# --- drag and lift ----------------------------------------------------------------------------
def axial_drag(hull: HullGeometry, rho: float) -> float:
    """X_u|u| = -1/2 rho c_f S_w (1 + 60 (d/l)^3 + 0.0025 (l/d)): the streamlined-body form
    factor Prestero takes from Hoerner (Fluid-Dynamic Drag, 1965) / Principles of Naval
    Architecture. Prestero writes the wetted area as pi A_p (A_p the plan area); the exact
    surface of revolution is used here (0.72 m^2 for REMUS against pi A_p = 0.71)."""
    l_over_d = hull.length_m / hull.diameter_m
    form_factor = 1.0 + 60.0 / l_over_d**3 + 0.0025 * l_over_d
    return -0.5 * rho * hull.skin_friction_cf * hull.wetted_area_m2() * form_factor


def fin_lift_slope(fins: FinGeometry) -> float:
    """c_L_alpha = 1 / (1/(2 a0 pi) + 1/(pi ARe)), a0 = 0.9 (Hoerner, Fluid-Dynamic Lift, 1985;
    Prestero Eq. 4.38; REMUS's ARe = 2.21 gives his 3.12 per rad, Table A.5)."""
    return 1.0 / (1.0 / (2.0 * FIN_SECTION_EFFICIENCY * math.pi)
                  + 1.0 / (math.pi * fins.effective_aspect_ratio))  # fmt: skip


def fin_lift_constant(rho: float, c_l_alpha: float, area_m2: float) -> float:
    """Y_uudr = 1/2 rho c_L_alpha S_fin (kg/(m rad)): the lift per u^2 and per radian of one fin
    of area S_fin (Prestero Eq. 4.37; with his Table A.5 inputs 10.685). His linearised model
    (Tables D.1/D.2) uses it for the fin damping Z_wf; see docs/estimation.md for the published
    9.64 and for that model's control terms Z_ds, M_ds, which use twice it."""
    return 0.5 * rho * c_l_alpha * area_m2


def fin_parts(lift: float, x_fin_m: float) -> dict[str, float]:
    """The fin part of each lift coefficient, from the fin seeing delta - (v + x_fin r)/u
    (rudder) and delta + (w - x_fin q)/u (stern planes) (Prestero section 4.6, Eqs. 4.44-4.45):
    one lift constant at one arm, x_fin."""
    xf = x_fin_m
    return {
        "Y_uv": -lift, "Y_ur": -xf * lift, "Y_uudr": lift,
        "Z_uw": -lift, "Z_uq": xf * lift, "Z_uuds": -lift,
        "M_uw": xf * lift, "M_uq": -xf * xf * lift, "M_uuds": xf * lift,
        "N_uv": -xf * lift, "N_ur": -xf * xf * lift, "N_uudr": xf * lift,
    }  # fmt: skip


def hoerner_body_lift_inputs(hull: HullGeometry) -> tuple[float, float]:
    """(c_ydbeta per rad, x_cp) of a hull, after Hoerner (Fluid-Dynamic Lift, 1985) as Prestero
    (Eq. 4.35): c_ydbeta = 0.003 (l/d) per degree, the lift centred 0.65 l aft of the nose.
    REMUS: 1.199 (his Table A.1: 1.20) and x_cp = -0.255 m (his Table A.1: -0.321 m, which
    Hoerner's 0.65 l does not give; docs/estimation.md)."""
    l_over_d = hull.length_m / hull.diameter_m
    c_ydbeta = BODY_LIFT_PER_DEG_PER_LD * l_over_d * 180.0 / math.pi
    return c_ydbeta, hull.nose_x_m - BODY_LIFT_CP_FROM_NOSE_PER_L * hull.length_m


def body_lift_coefficient(rho: float, diameter_m: float, c_ydbeta: float) -> float:
    """Y_uvl = Z_uwl = -1/2 rho d^2 c_ydbeta (Prestero Eq. 4.34, Hoerner's body lift)."""
    return -0.5 * rho * diameter_m**2 * c_ydbeta


def body_lift_parts(y_uvl: float, x_cp_m: float) -> dict[str, float]:
    """The body-lift part of each lift coefficient: Y_uvl = Z_uwl acting at x_cp, so
    N_uvl = x_cp Y_uvl and M_uwl = -x_cp Z_uwl (Prestero Eq. 4.36; the signs are those of his
    Tables C.4 and D.1: a lift centred aft of the CB gives N_uvl > 0, M_uwl < 0)."""
    return {"Y_uv": y_uvl, "Z_uw": y_uvl, "M_uw": -x_cp_m * y_uvl, "N_uv": x_cp_m * y_uvl}


class Profile(Protocol):
    """What the cross-flow strip integrals need of a body of revolution (HullGeometry has it)."""

    @property
    def nose_x_m(self) -> float: ...
    @property
    def tail_x_m(self) -> float: ...
    def radius(self, x: float) -> float: ...
    def breakpoints_x(self) -> tuple[float, ...]: ...


@dataclass(frozen=True)
class StripIntegrals:
    """The cross-flow strip integrals int 2R(x) w(x) dx over a hull, x forward from the CB."""

    plan: float  # w = 1: the plan area (m^2)
    x: float  # w = x (m^3)
    x_abs_x: float  # w = x|x| (m^4)
    abs_x3: float  # w = |x|^3 (m^5)


def strip_integrals(profile: Profile) -> StripIntegrals:
    """The four strip integrals of the cross-flow drag terms (see crossflow_parts)."""

    def integral(weight: Callable[[float], float]) -> float:
        return _integrate(lambda x: 2.0 * profile.radius(x) * weight(x), profile.tail_x_m,
                          profile.nose_x_m, profile.breakpoints_x())  # fmt: skip

    return StripIntegrals(
        plan=integral(lambda x: 1.0),
        x=integral(lambda x: x),
        x_abs_x=integral(lambda x: x * abs(x)),
        abs_x3=integral(lambda x: abs(x) ** 3),
    )


def crossflow_parts(
    strips: StripIntegrals, rho: float, hull_cd: float, fin_area_m2: float, fin_cd: float,
    x_fin_m: float,
) -> dict[str, dict[str, float]]:  # fmt: skip
    """Quadratic cross-flow drag by strip theory (Prestero after Hoerner 1965), split into the
    hull part (BODY) and the fin part (FIN): a section at x in a cross-flow v + x r feels
    -1/2 rho c_dc 2R (v + x r)|v + x r|, and the two fins of a pair, at x_fin,
    -2 (1/2 rho S_fin c_df) times the same. The pure-translation and pure-rotation terms
    follow (x, x|x|, |x|^3: the exact strip integrals); heave and pitch mirror sway and yaw
    (a section at x sees w - x q)."""
    q_hull, q_fin = 0.5 * rho * hull_cd, 0.5 * rho * fin_area_m2 * fin_cd
    xf = x_fin_m
    y_vv = {BODY: -q_hull * strips.plan, FIN: -2 * q_fin}
    n_vv = {BODY: -q_hull * strips.x, FIN: -2 * q_fin * xf}
    y_rr = {BODY: -q_hull * strips.x_abs_x, FIN: -2 * q_fin * xf * abs(xf)}
    n_rr = {BODY: -q_hull * strips.abs_x3, FIN: -2 * q_fin * abs(xf) ** 3}
    return {
        "Y_v|v|": y_vv, "Y_r|r|": y_rr, "Z_w|w|": y_vv, "Z_q|q|": _negated(y_rr),
        "M_w|w|": _negated(n_vv), "M_q|q|": n_rr, "N_v|v|": n_vv, "N_r|r|": n_rr,
    }  # fmt: skip


def roll_drag(hull: HullGeometry, fins: FinGeometry, rho: float) -> float:
    """K_p|p| of the four fins: strips at radius s feel -1/2 rho c_df (s p)|s p| per unit area;
    with the fin area spread evenly over the span, -1/2 rho c_df (S/b) (a^4 - r0^4) for four
    fins. (Prestero writes Y_vvf r_mean^3, the same idea with one mean radius.)"""
    r0, a = float(hull.radius(fins.post_x_m)), fins.tip_radius_m(hull)
    return -0.5 * rho * fins.crossflow_cd * fins.area_m2 / fins.span_m * (a**4 - r0**4)


def roll_lift_damping(hull: HullGeometry, fins: FinGeometry, lift: float) -> float:
    """K_up of the four fins' lift. Rolling at p, a fin strip at radius s meets the incidence
    s p / u; with each pair's lift constant Y_uudr (`lift`, the one behind every other fin
    derivative) spread evenly over the span b from r0 to a, a pair gives -Y_uudr u p int s^2 ds
    / b, so for both pairs -2 Y_uudr (a^3 - r0^3) / (3 b). Linear in p, unlike K_p|p|: at small
    roll rates it is the roll damping (Prestero's set has none; docs/physics.md)."""
    r0, a = float(hull.radius(fins.post_x_m)), fins.tip_radius_m(hull)
    return -2.0 * lift * (a**3 - r0**3) / (3.0 * fins.span_m)


def _negated(parts: dict[str, float]) -> dict[str, float]:
    return {k: -v for k, v in parts.items()}


def assemble_parts(
    added_mass: dict[str, float], body: dict[str, float], fin: dict[str, float]
) -> dict[str, dict[str, float]]:
    """Every coefficient (COEFFICIENT_KEYS order) with its parts, in the order added mass,
    body, fin; a coefficient no group names gets no parts."""
    groups = ((ADDED_MASS, added_mass), (BODY, body), (FIN, fin))
    unknown = set().union(*(g for _, g in groups)) - set(COEFFICIENT_KEYS)
    if unknown:
        raise ValueError(f"unknown coefficient key(s): {', '.join(sorted(unknown))}")
    return {key: {kind: g[key] for kind, g in groups if key in g} for key in COEFFICIENT_KEYS}


def coefficient_parts(
    hull: HullGeometry, fins: FinGeometry, rho: float = 1030.0
) -> dict[str, dict[str, float]]:
    """Every coefficient split into its added-mass, body and fin parts (Prestero's breakdown),
    from the term functions above with their inputs derived from the geometry."""
    fins.check_fits(hull)
    c_ydbeta, x_cp = hoerner_body_lift_inputs(hull)
    y_uvl = body_lift_coefficient(rho, hull.diameter_m, c_ydbeta)
    lift = fin_lift_constant(rho, fin_lift_slope(fins), fins.area_m2)
    drag = crossflow_parts(strip_integrals(hull), rho, hull.crossflow_cd, fins.area_m2,
                           fins.crossflow_cd, fins.post_x_m)  # fmt: skip
    return assemble_parts(
        added_mass_parts(_added_mass(hull, fins, rho)),
        body={"X_u|u|": axial_drag(hull, rho), **body_lift_parts(y_uvl, x_cp),
              **{key: p[BODY] for key, p in drag.items()}},
        fin={**fin_parts(lift, fins.post_x_m), **{key: p[FIN] for key, p in drag.items()},
             "K_p|p|": roll_drag(hull, fins, rho),
             "K_up": roll_lift_damping(hull, fins, lift)},
    )  # fmt: skip


def estimate_coefficients(
    hull: HullGeometry, fins: FinGeometry, rho: float = 1030.0
) -> dict[str, float]:
    """Dimensional SI coefficients (FRD, origin at the CB), keyed as COEFFICIENT_KEYS, units in
    UNITS; each is the sum of its parts in coefficient_parts()."""
    return {key: sum(parts.values()) for key, parts in coefficient_parts(hull, fins, rho).items()}


@dataclass(frozen=True)
class MassProperties:
    mass_kg: float
    cg_x_m: float  # x of the CG from the CB (FRD)
    inertia_kg_m2: tuple[float, float, float]  # Ixx, Iyy, Izz about the CG, body axes


def estimate_mass_properties(hull: HullGeometry, mass_kg: float) -> MassProperties:
    """Mass properties of the hull as a solid of revolution of uniform density m/V: a first
    estimate for a vehicle with no published inertia (the CG then falls on the centroid of
    volume). Per unit length a disc of radius R carries Ixx' = rho_s pi R^4/2 and
    Iyy' = rho_s pi R^2 (R^2/4 + (x - x_cg)^2). For REMUS this gives Izz = 3.38 kg m^2 against
    Prestero's 3.45 and Ixx = 0.128 against 0.177 (real vehicles carry mass near the skin)."""
    if not mass_kg > 0:
        raise ValueError(f"mass_kg must be positive, got {mass_kg!r}")
    density = mass_kg / hull.volume_m3()
    x_cg = hull.nose_x_m - hull.centroid_from_nose_m()

    def integral(f: Callable[[float, float], float]) -> float:
        return _integrate(lambda x: f(x, float(hull.radius(x))), hull.tail_x_m, hull.nose_x_m,
                          hull.breakpoints_x())  # fmt: skip

    ixx = density * integral(lambda x, r: math.pi * r**4 / 2)
    iyy = density * integral(lambda x, r: math.pi * r * r * (r * r / 4 + (x - x_cg) ** 2))
    return MassProperties(mass_kg, x_cg, (ixx, iyy, iyy))

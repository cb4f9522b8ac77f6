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

from scipy.integrate import quad

from auvsim.coefficients import ANGULAR, parse_name
from auvsim.geometry import QUAD_EPSABS, QUAD_EPSREL, FinGeometry, HullGeometry

ADDED_MASS, BODY, FIN = "added_mass", "body", "fin"

COEFFICIENT_KEYS = (
    "X_u|u|", "X_udot", "X_wq", "X_qq", "X_vr", "X_rr",
    "Y_v|v|", "Y_r|r|", "Y_uv", "Y_ur", "Y_vdot", "Y_rdot", "Y_wp", "Y_pq", "Y_uudr",
    "Z_w|w|", "Z_q|q|", "Z_uw", "Z_uq", "Z_wdot", "Z_qdot", "Z_vp", "Z_rp", "Z_uuds",
    "K_p|p|", "K_up", "K_pdot",
    "M_w|w|", "M_q|q|", "M_uw", "M_uq", "M_wdot", "M_qdot", "M_vp", "M_rp", "M_uuds",
    "N_v|v|", "N_r|r|", "N_uv", "N_ur", "N_vdot", "N_rdot", "N_wp", "N_pq", "N_uudr",
)  # fmt: skip

# Hoerner, Fluid-Dynamic Lift (1985): body-lift slope of a slender body, 0.003 per degree per
# unit l/d (his figure for 6.7 <= l/d <= 10), centre of that lift at 0.65 l aft of the nose. The
# constants are the ones of Prestero's estimate as used in public rebuilds of it (Ariza Ramirez
# 2019, AddedMassCalculatorRemus.m; Sgarioto 2006 lists c_ydbeta = 1.2 for REMUS).
BODY_LIFT_PER_DEG_PER_LD = 0.003
BODY_LIFT_CP_FROM_NOSE_PER_L = 0.65
# Hoerner's section lift efficiency in c_L_alpha = 1 / (1/(2 a0 pi) + 1/(pi ARe)) (Prestero).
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
    """quad over [lo, hi], split at the kinks inside (accuracy: see auvsim.geometry)."""
    points = [k for k in kinks if lo < k < hi]
    value, _ = quad(f, lo, hi, points=points or None, limit=200,
                    epsabs=QUAD_EPSABS, epsrel=QUAD_EPSREL)  # fmt: skip
    return value


def _hull_integral(hull: HullGeometry, weight: Callable[[float], float]) -> float:
    """Integral over the hull of 2R(x) weight(x) dx (the cross-flow strip integrals)."""
    return _integrate(lambda x: 2.0 * hull.radius(x) * weight(x), hull.tail_x_m, hull.nose_x_m,
                      hull.breakpoints_x())  # fmt: skip


def _section_added_mass(hull: HullGeometry, fins: FinGeometry, rho: float, x: float) -> float:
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
    return _integrate(lambda x: x**k * _section_added_mass(hull, fins, rho, x),
                      hull.tail_x_m, hull.nose_x_m, kinks)  # fmt: skip


def lamb_k1(length_over_diameter: float) -> float:
    """Lamb's axial added-mass coefficient k1 of a prolate spheroid (Lamb, Hydrodynamics, 1932,
    sec. 373; tabulated by Blevins 1979, table 14.1, as Prestero's empirical alpha)."""
    e = math.sqrt(1.0 - 1.0 / length_over_diameter**2)
    alpha0 = 2.0 * (1.0 - e * e) / e**3 * (0.5 * math.log((1.0 + e) / (1.0 - e)) - e)
    return alpha0 / (2.0 - alpha0)


@dataclass(frozen=True)
class _AddedMass:
    """The independent added-mass derivatives of a finned body of revolution."""

    x_udot: float
    y_vdot: float  # = Z_wdot
    y_rdot: float  # = N_vdot = -Z_qdot = -M_wdot
    n_rdot: float  # = M_qdot
    k_pdot: float


def _added_mass(hull: HullGeometry, fins: FinGeometry, rho: float) -> _AddedMass:
    """Prestero's added masses: strip theory across the hull (Y_vdot = -int m_a, Y_rdot =
    -int x m_a, N_rdot = -int x^2 m_a); X_udot from the equivalent spheroid,
    -(4/3) pi rho k1 (l/2)(d/2)^2; K_pdot from Blevins's cruciform, -int (2/pi) rho a^4 dx over
    the fin section (the hull of revolution adds nothing in roll)."""
    length, d = hull.length_m, hull.diameter_m
    spheroid_mass = 4.0 / 3.0 * math.pi * rho * (length / 2) * (d / 2) ** 2
    a = fins.tip_radius_m(hull)
    return _AddedMass(
        x_udot=-lamb_k1(length / d) * spheroid_mass,
        y_vdot=-_strip_added_mass_moment(hull, fins, rho, 0),
        y_rdot=-_strip_added_mass_moment(hull, fins, rho, 1),
        n_rdot=-_strip_added_mass_moment(hull, fins, rho, 2),
        k_pdot=-2.0 / math.pi * rho * a**4 * fins.chord_m,
    )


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
    """c_L_alpha = 1 / (1/(2 a0 pi) + 1/(pi ARe)), a0 = 0.9 (Hoerner, Fluid-Dynamic Lift, 1985,
    as used by Prestero; REMUS's ARe = 2.21 gives his 3.12 per rad)."""
    return 1.0 / (1.0 / (2.0 * FIN_SECTION_EFFICIENCY * math.pi)
                  + 1.0 / (math.pi * fins.effective_aspect_ratio))  # fmt: skip


def fin_lift_constant(fins: FinGeometry, rho: float) -> float:
    """Y_uudr = 1/2 rho c_L_alpha S_fin (kg/(m rad)): the lift per u^2 and per radian of one
    rudder (or stern-plane) pair, in the form of the public rebuilds of Prestero's estimate."""
    return 0.5 * rho * fin_lift_slope(fins) * fins.area_m2


def body_lift(hull: HullGeometry, rho: float) -> tuple[float, float]:
    """Hoerner's body lift, as Prestero: Y_uvl = Z_uwl = -1/2 rho d^2 c_ydbeta with
    c_ydbeta = 0.003 (l/d) per degree, acting at x_cp = x_nose - 0.65 l. Returns (Y_uvl, x_cp)."""
    l_over_d = hull.length_m / hull.diameter_m
    c_ydbeta = BODY_LIFT_PER_DEG_PER_LD * l_over_d * 180.0 / math.pi
    x_cp = hull.nose_x_m - BODY_LIFT_CP_FROM_NOSE_PER_L * hull.length_m
    return -0.5 * rho * hull.diameter_m**2 * c_ydbeta, x_cp


def _crossflow(hull: HullGeometry, fins: FinGeometry, rho: float) -> dict[str, dict[str, float]]:
    """Quadratic cross-flow drag by strip theory (Prestero after Hoerner 1965): a section at x
    in a cross-flow v + x r feels -1/2 rho c_dc 2R (v + x r)|v + x r|, and the two fins of a
    pair, at x_fin, -2 (1/2 rho S_fin c_df) times the same. Pure translation and pure rotation
    terms follow; the moment forms (x, x|x|, |x|^3) are the exact strip integrals."""
    q_hull, q_fin = 0.5 * rho * hull.crossflow_cd, 0.5 * rho * fins.area_m2 * fins.crossflow_cd
    xf = fins.post_x_m
    return {
        "Y_v|v|": {BODY: -q_hull * _hull_integral(hull, lambda x: 1.0), FIN: -2 * q_fin},
        "N_v|v|": {BODY: -q_hull * _hull_integral(hull, lambda x: x), FIN: -2 * q_fin * xf},
        "Y_r|r|": {BODY: -q_hull * _hull_integral(hull, lambda x: x * abs(x)),
                   FIN: -2 * q_fin * xf * abs(xf)},
        "N_r|r|": {BODY: -q_hull * _hull_integral(hull, lambda x: abs(x) ** 3),
                   FIN: -2 * q_fin * abs(xf) ** 3},
    }  # fmt: skip


def roll_drag(hull: HullGeometry, fins: FinGeometry, rho: float) -> float:
    """K_p|p| of the four fins: strips at radius s feel -1/2 rho c_df (s p)|s p| per unit area;
    with the fin area spread evenly over the span, -1/2 rho c_df (S/b) (a^4 - r0^4) for four
    fins. (Prestero writes Y_vvf r_mean^3, the same idea with one mean radius.)"""
    r0, a = float(hull.radius(fins.post_x_m)), fins.tip_radius_m(hull)
    return -0.5 * rho * fins.crossflow_cd * fins.area_m2 / fins.span_m * (a**4 - r0**4)


def roll_lift_damping(hull: HullGeometry, fins: FinGeometry, rho: float) -> float:
    """K_up of the four fins' lift. Rolling at p, a fin strip at radius s meets the incidence
    s p / u; with each pair's lift constant Y_uudr (the one behind every other fin derivative)
    spread evenly over the span b from r0 to a, a pair gives -Y_uudr u p int s^2 ds / b, so for
    both pairs -2 Y_uudr (a^3 - r0^3) / (3 b). Linear in p, unlike K_p|p|: at small roll rates
    it is the roll damping (Prestero's set has none; docs/physics.md, the roll oscillation)."""
    r0, a = float(hull.radius(fins.post_x_m)), fins.tip_radius_m(hull)
    return -2.0 * fin_lift_constant(fins, rho) * (a**3 - r0**3) / (3.0 * fins.span_m)


def _negated(parts: dict[str, float]) -> dict[str, float]:
    return {k: -v for k, v in parts.items()}


def coefficient_parts(
    hull: HullGeometry, fins: FinGeometry, rho: float = 1030.0
) -> dict[str, dict[str, float]]:
    """Every coefficient split into its added-mass, body and fin parts (Prestero's breakdown).

    The added-mass cross terms are those of the added-mass Coriolis matrix C_A(nu) (Fossen,
    Handbook of Marine Craft Hydrodynamics, 2011, eq. 6.43) for this M_A; the fin parts follow
    from the fin seeing the local incidence delta - (v + x_fin r)/u (Prestero)."""
    fins.check_fits(hull)
    am = _added_mass(hull, fins, rho)
    xu, yv, yr, nr, kp = am.x_udot, am.y_vdot, am.y_rdot, am.n_rdot, am.k_pdot
    zw, zq, mq = yv, -yr, nr  # axisymmetry: heave/pitch mirror sway/yaw
    lift, xf = fin_lift_constant(fins, rho), fins.post_x_m
    yuvl, x_cp = body_lift(hull, rho)
    cf = _crossflow(hull, fins, rho)
    return {
        "X_u|u|": {BODY: axial_drag(hull, rho)},
        "X_udot": {ADDED_MASS: xu},
        "X_wq": {ADDED_MASS: zw}, "X_qq": {ADDED_MASS: zq},
        "X_vr": {ADDED_MASS: -yv}, "X_rr": {ADDED_MASS: -yr},
        "Y_v|v|": cf["Y_v|v|"], "Y_r|r|": cf["Y_r|r|"],
        "Y_uv": {BODY: yuvl, FIN: -lift},
        "Y_ur": {ADDED_MASS: xu, FIN: -xf * lift},
        "Y_vdot": {ADDED_MASS: yv}, "Y_rdot": {ADDED_MASS: yr},
        "Y_wp": {ADDED_MASS: -zw}, "Y_pq": {ADDED_MASS: -zq},
        "Y_uudr": {FIN: lift},
        "Z_w|w|": cf["Y_v|v|"], "Z_q|q|": _negated(cf["Y_r|r|"]),
        "Z_uw": {BODY: yuvl, FIN: -lift},
        "Z_uq": {ADDED_MASS: -xu, FIN: xf * lift},
        "Z_wdot": {ADDED_MASS: zw}, "Z_qdot": {ADDED_MASS: zq},
        "Z_vp": {ADDED_MASS: yv}, "Z_rp": {ADDED_MASS: yr},
        "Z_uuds": {FIN: -lift},
        "K_p|p|": {FIN: roll_drag(hull, fins, rho)},
        "K_up": {FIN: roll_lift_damping(hull, fins, rho)}, "K_pdot": {ADDED_MASS: kp},
        "M_w|w|": _negated(cf["N_v|v|"]), "M_q|q|": cf["N_r|r|"],
        "M_uw": {ADDED_MASS: -(zw - xu), BODY: -x_cp * yuvl, FIN: xf * lift},
        "M_uq": {ADDED_MASS: -zq, FIN: -xf * xf * lift},
        "M_wdot": {ADDED_MASS: zq}, "M_qdot": {ADDED_MASS: mq},
        "M_vp": {ADDED_MASS: -yr}, "M_rp": {ADDED_MASS: kp - nr},
        "M_uuds": {FIN: xf * lift},
        "N_v|v|": cf["N_v|v|"], "N_r|r|": cf["N_r|r|"],
        "N_uv": {ADDED_MASS: yv - xu, BODY: x_cp * yuvl, FIN: -xf * lift},
        "N_ur": {ADDED_MASS: yr, FIN: -xf * xf * lift},
        "N_vdot": {ADDED_MASS: yr}, "N_rdot": {ADDED_MASS: nr},
        "N_wp": {ADDED_MASS: zq}, "N_pq": {ADDED_MASS: mq - kp},
        "N_uudr": {FIN: xf * lift},
    }  # fmt: skip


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

"""Coefficient estimation (Prestero 2001) checked term by term: against his own formulas on his
own inputs (Tables A.1/A.5), against his linearised model (Tables D.1/D.2), and with each row of
his published REMUS 100 set explained by its parts.

References: tests/data/prestero_remus100_thesis.toml (his inputs, parts, linearised model and
the field-trial factors of Table 8.2) and tests/data/prestero_remus100_published.toml (his
appendix set). Expected numbers are worked by hand from the formula's inputs in each test;
docs/estimation.md has the comparison table (`python -m tests.prestero_thesis` prints it).
"""

import math
from dataclasses import dataclass

import numpy as np
import pytest

from auvsim.vehicles.estimation import (
    ADDED_MASS,
    BODY,
    COEFFICIENT_KEYS,
    FIN,
    UNITS,
    StripIntegrals,
    added_mass_parts,
    assemble_parts,
    body_lift_coefficient,
    body_lift_parts,
    coefficient_parts,
    crossflow_parts,
    estimate_coefficients,
    estimate_mass_properties,
    fin_lift_constant,
    fin_lift_slope,
    fin_parts,
    hoerner_body_lift_inputs,
    lamb_k1,
    strip_integrals,
)
from auvsim.vehicles.geometry import load_geometry
from tests.prestero_thesis import PUBLISHED, ROOT, THESIS, his_added_mass

REF = PUBLISHED["coefficients"]
IN = THESIS["inputs"]
PARTS = THESIS["published_parts"]
LIN = THESIS["linearised"]
FACTORS = THESIS["field_trial_factors"]
RHO = IN["rho_kg_m3"]
U = LIN["speed_mps"]  # Tables D.1/D.2: 1.54 m/s


@pytest.fixture(scope="module")
def remus_est():
    hull, fins = load_geometry(ROOT / "models/remus100/geometry.toml")
    return hull, fins, estimate_coefficients(hull, fins), coefficient_parts(hull, fins)


def rel_err(ours: float, published: float) -> float:
    return abs(ours - published) / abs(published)


# --- the inputs: what the geometry gives against his Tables A.1 and A.5 ----------------------
def test_remus_geometry_holds_his_fin_inputs(remus_est):
    _, fins, _, _ = remus_est
    assert (fins.area_m2, fins.span_m, fins.post_x_m, fins.crossflow_cd) == (
        IN["fin_area_m2"], IN["fin_span_m"], IN["x_fin_m"], IN["fin_cd"])  # fmt: skip
    # Eq. 4.39, AR_e = 2 b^2 / S_fin: 2 x 0.0857^2 / 6.65e-3 = 2.209 (Table A.5: 2.21)
    assert 2 * 0.0857**2 / 6.65e-3 == pytest.approx(IN["effective_aspect_ratio"], rel=0.02)
    assert fins.effective_aspect_ratio == IN["effective_aspect_ratio"]


def test_fin_lift_slope_is_eq_4_38(remus_est):
    # Eq. 4.38 with a = 0.9, AR_e = 2.21: 1 / (1/(1.8 pi) + 1/(2.21 pi)) = 1 / 0.32087 = 3.1165
    hand = 1 / (1 / (2 * 0.9 * math.pi) + 1 / (2.21 * math.pi))
    assert fin_lift_slope(remus_est[1]) == pytest.approx(hand, rel=1e-12)
    assert hand == pytest.approx(IN["c_l_alpha"], rel=0.002)  # Table A.5: 3.12


def test_body_lift_inputs_from_the_remus_hull(remus_est):
    c_ydbeta, x_cp = hoerner_body_lift_inputs(remus_est[0])
    # Hoerner: 0.003 per degree per unit l/d, l/d = 1.3327 / 0.191: 0.003 x 6.977 x 57.30 = 1.199
    assert c_ydbeta == pytest.approx(0.003 * (1.3327 / 0.191) * 180 / math.pi, rel=1e-9)
    assert c_ydbeta == pytest.approx(IN["c_ydbeta"], rel=0.02)  # Table A.1: 1.20
    # 0.65 l aft of the nose tip, which is 0.611 m forward of the CB: 0.611 - 0.65 x 1.3327.
    # Table A.1's x_cp = -0.321 m is not this (docs/estimation.md, "The body lift").
    assert x_cp == pytest.approx(0.611 - 0.65 * 1.3327, rel=1e-9)


# --- his formulas on his inputs, term by term -------------------------------------------------
def test_body_lift_on_his_inputs():
    # Eq. 4.34 on Table A.1: Y_uvl = -1/2 x 1030 x 0.191^2 x 1.20 = -22.545 kg/m; Eq. 4.36 at
    # x_cp = -0.321 m: N_uvl = 0.321 x 22.545 = +7.237 kg (the lift aft of the CB weathervanes),
    # M_uwl = -7.237 kg (it pitches the nose down), the signs of Tables C.4 and D.1.
    y_uvl = body_lift_coefficient(RHO, IN["diameter_m"], IN["c_ydbeta"])
    hand = -0.5 * 1030 * 0.191**2 * 1.20
    assert y_uvl == pytest.approx(hand, rel=1e-12)
    moment = 0.321 * 0.5 * 1030 * 0.191**2 * 1.20
    assert moment == pytest.approx(7.24, rel=0.002)  # the thesis note's Eq. 4.36 value
    expected = {"Y_uv": hand, "Z_uw": hand, "N_uv": moment, "M_uw": -moment}
    assert body_lift_parts(y_uvl, IN["x_cp_m"]) == pytest.approx(expected, rel=1e-12)


def test_fin_terms_on_his_inputs():
    # Eq. 4.37 on Table A.5: 1/2 x 1030 x 3.12 x 6.65e-3 = 10.685 kg/(m rad)
    lift = fin_lift_constant(RHO, IN["c_l_alpha"], IN["fin_area_m2"])
    assert lift == pytest.approx(10.685, rel=1e-4)
    # The fins sit 0.638 m aft of the CB. Sway v > 0 meets them at incidence -v/u: force -Y,
    # moment +N (arm -0.638). Yaw rate r > 0 moves them to port at 0.638 r: force +Y, moment
    # -N. Rudder +delta: +Y, -N (Prestero's sign). Heave and pitch mirror this with Z = -Y
    # (w > 0: force -Z, nose-down -M; q > 0 moves them down: -Z, -M; +delta_s: -Z, -M).
    arm = 0.638
    expected = {
        "Y_uudr": lift, "Y_uv": -lift, "Y_ur": arm * lift,
        "N_uudr": -arm * lift, "N_uv": arm * lift, "N_ur": -(arm**2) * lift,
        "Z_uuds": -lift, "Z_uw": -lift, "Z_uq": -arm * lift,
        "M_uuds": -arm * lift, "M_uw": -arm * lift, "M_uq": -(arm**2) * lift,
    }  # fmt: skip
    assert fin_parts(lift, IN["x_fin_m"]) == pytest.approx(expected, rel=1e-12)


def test_munk_and_added_mass_parts_on_his_added_masses():
    parts = added_mass_parts(his_added_mass())
    # Munk moment Y_vdot - X_udot = -35.5 + 0.93 (his N_uva -34.6); Y_ura = X_udot;
    # N_ura = Y_rdot (section 4.7); heave/pitch mirror them (Z_wdot = Y_vdot, Z_qdot = -Y_rdot).
    hand = {"N_uv": -35.5 + 0.93, "M_uw": 35.5 - 0.93, "Y_ur": -0.93, "Z_uq": 0.93,
            "N_ur": 1.93, "M_uq": 1.93}  # fmt: skip
    assert {k: parts[k] for k in hand} == pytest.approx(hand, rel=1e-12)
    assert parts["N_uv"] == pytest.approx(PARTS["munk_N_uv"], rel=0.02)
    assert parts["Y_ur"] == pytest.approx(PARTS["am_Y_ur"], rel=0.02)
    assert parts["N_ur"] == pytest.approx(PARTS["am_N_ur"], rel=0.02)


# Added-mass (Coriolis) cross terms: C_A on his added masses gives his published ones.
CROSS_TERMS = (
    "X_wq", "X_qq", "X_vr", "X_rr", "Y_wp", "Y_pq", "Z_vp", "Z_rp", "M_vp", "M_rp", "N_wp", "N_pq",
)  # fmt: skip


def test_cross_terms_worked_by_hand():
    # -C_A(nu) nu for an axisymmetric M_A (Z_wdot = Y_vdot, Z_qdot = -Y_rdot, M_qdot = N_rdot),
    # on X_udot -0.93, Y_vdot -35.5, Y_rdot 1.93, N_rdot -4.88 and K_pdot -0.0141.
    am = his_added_mass()
    k = am.k_pdot
    hand = {
        "X_wq": -35.5, "X_qq": -1.93, "X_vr": 35.5, "X_rr": -1.93,
        "Y_wp": 35.5, "Y_pq": 1.93, "Z_vp": -35.5, "Z_rp": 1.93,
        "M_vp": -1.93, "M_rp": k + 4.88, "N_wp": -1.93, "N_pq": -4.88 - k,
    }  # fmt: skip
    assert k == pytest.approx(-0.0704 / 5, rel=1e-12)
    parts = added_mass_parts(am)
    assert {key: parts[key] for key in hand} == pytest.approx(hand, rel=1e-12)


@pytest.mark.parametrize("key", CROSS_TERMS)
def test_cross_terms_on_his_added_masses(key):
    # With K_pdot unadjusted (-0.0704 / 5, Table 8.2): M_rp = -0.0141 + 4.88 = 4.866 (4.86).
    assert added_mass_parts(his_added_mass())[key] == pytest.approx(REF[key], rel=0.02)


def test_crossflow_translation_on_his_inputs():
    strips = StripIntegrals(plan=IN["plan_area_m2"], x=0.0, x_abs_x=0.0, abs_x3=0.0)
    parts = crossflow_parts(strips, RHO, IN["hull_cd"], IN["fin_area_m2"], IN["fin_cd"],
                            IN["x_fin_m"])  # fmt: skip
    # hull -1/2 x 1030 x 1.1 x 0.226 = -128.03; two fins -2 x 1/2 x 1030 x 6.65e-3 x 0.558
    # = -3.822 kg/m
    hand = {BODY: -0.5 * 1030 * 1.1 * 0.226, FIN: -1030 * 6.65e-3 * 0.558}
    assert parts["Y_v|v|"] == pytest.approx(hand, rel=1e-12)
    total = sum(hand.values())  # -131.86
    assert total == pytest.approx(REF["Z_w|w|"], rel=0.02)  # left unadjusted in the appendix
    assert FACTORS["Y_v|v|"] * total == pytest.approx(REF["Y_v|v|"], rel=0.02)  # Table 8.2 x10


# --- his linearised model, Tables D.1/D.2 at U = 1.54 m/s -------------------------------------
def his_lift_terms() -> tuple[dict[str, float], dict[str, float]]:
    """(fin parts, body-lift parts) of the estimator's term functions on his inputs."""
    lift = fin_lift_constant(RHO, IN["c_l_alpha"], IN["fin_area_m2"])
    y_uvl = body_lift_coefficient(RHO, IN["diameter_m"], IN["c_ydbeta"])
    return fin_parts(lift, IN["x_fin_m"]), body_lift_parts(y_uvl, IN["x_cp_m"])


def test_linearised_plant_terms_on_his_inputs():
    fin, body = his_lift_terms()
    assert fin["Z_uw"] * U == pytest.approx(LIN["Z_wf"], rel=0.02)  # -10.685 x 1.54 = -16.46
    assert body["Z_uw"] * U == pytest.approx(LIN["Z_wl"], rel=0.02)  # -22.545 x 1.54 = -34.72
    assert body["M_uw"] * U == pytest.approx(LIN["M_wl"], rel=0.02)  # -7.237 x 1.54 = -11.15


def test_linearised_control_terms_count_both_fins_at_another_arm():
    """His linearised control terms are -rho c_L_alpha S_fin U^2: both fins of the pair, twice
    the one-fin constant of Eq. 4.37 that his Z_wf and the estimator use (docs/estimation.md)."""
    fin, _ = his_lift_terms()
    assert 2 * fin["Z_uuds"] * U**2 == pytest.approx(LIN["Z_ds"], rel=0.02)  # -50.68
    # M_ds = -x_fin Z_ds puts his fin at -(-34.6)/(-50.6) = -0.684 m, not Table A.5's -0.638
    # m: the digits transposed (Sgarioto's REMUS file has x_fin = -0.6827).
    assert -LIN["M_ds"] / LIN["Z_ds"] == pytest.approx(-0.683, rel=0.002)
    lift = fin_lift_constant(RHO, IN["c_l_alpha"], IN["fin_area_m2"])
    assert 2 * fin_parts(lift, -0.683)["M_uuds"] * U**2 == pytest.approx(LIN["M_ds"], rel=0.02)


def test_remus_estimate_against_linearised_z_wf_and_z_wl(remus_est):
    parts = remus_est[3]
    assert parts["Z_uw"][FIN] * U == pytest.approx(LIN["Z_wf"], rel=0.02)
    assert parts["Z_uw"][BODY] * U == pytest.approx(LIN["Z_wl"], rel=0.02)


# --- his published rows, explained by their parts ---------------------------------------------
LINEAR = (
    "Y_uv", "Y_ur", "N_uv", "N_ur", "Z_uw", "Z_uq", "M_uw", "M_uq",
    "Y_uudr", "N_uudr", "Z_uuds", "M_uuds",
)  # fmt: skip


@pytest.mark.parametrize("key", LINEAR)
def test_published_linear_row_is_its_tabulated_parts(key):
    """Each published lift row is C_A on his added masses + Table C.4's body lift (-28.6, at
    the x_cp its N_uvl = 4.47 implies) + the fin part of Table C.10's 9.64 at x_fin = -0.638,
    except that Y_uv and Z_uw carry no fin part (section 4.7)."""
    x_cp = PARTS["body_N_uv"] / PARTS["body_Y_uv"]
    groups = [added_mass_parts(his_added_mass()), body_lift_parts(PARTS["body_Y_uv"], x_cp)]
    if key not in ("Y_uv", "Z_uw"):
        groups.append(fin_parts(PARTS["fin_constant"], IN["x_fin_m"]))
    rebuilt = sum(g.get(key, 0.0) for g in groups)
    assert rebuilt == pytest.approx(REF[key], rel=0.01)  # his values have 3 figures


def test_k_pdot_consistent_with_prestero_cross_terms(remus_est):
    # M_rp = K_pdot - N_rdot and N_pq = M_qdot - K_pdot (C_A) with his 3-figure values
    # (4.86, -4.86, -4.88, each +-0.005) put K_pdot in [-0.03, -0.01]; so do his published
    # -0.0704 without Table 8.2's factor 5, and ours.
    implied = [REF["M_rp"] + REF["N_rdot"], REF["M_qdot"] - REF["N_pq"]]
    assert implied == pytest.approx([-0.02, -0.02])
    assert -0.03 <= REF["K_pdot"] / FACTORS["K_pdot"] <= -0.01
    assert -0.03 <= remus_est[2]["K_pdot"] <= -0.01


# --- the REMUS estimate from the geometry -----------------------------------------------------
ADDED_MASSES = (
    "X_udot", "Y_vdot", "Y_rdot", "Z_wdot", "Z_qdot", "M_wdot", "M_qdot", "N_vdot", "N_rdot",
)  # fmt: skip


@pytest.mark.parametrize("key", ADDED_MASSES + CROSS_TERMS)
def test_added_mass_within_3_percent(remus_est, key):
    assert rel_err(remus_est[2][key], REF[key]) < 0.03


def test_crossflow_drag_matches_unadjusted_z_ww_and_y_vv(remus_est):
    values = remus_est[2]
    assert rel_err(values["Z_w|w|"], REF["Z_w|w|"]) < 0.03
    assert values["Y_v|v|"] == values["Z_w|w|"]
    # Published Y_v|v| = -1310 is 10 x the unadjusted value (Table 8.2).
    assert rel_err(values["Y_v|v|"], REF["Y_v|v|"] / FACTORS["Y_v|v|"]) < 0.03


def test_axial_drag_within_10_percent(remus_est):
    assert rel_err(remus_est[2]["X_u|u|"], REF["X_u|u|"]) < 0.10


# --- cross-flow drag: the strip integrals and every part, worked by hand ----------------------
@dataclass(frozen=True)
class Cylinder:
    """A bare cylinder of radius r from tail_x_m to nose_x_m (an estimation.Profile)."""

    r: float
    nose_x_m: float
    tail_x_m: float

    def radius(self, x: float) -> float:
        return self.r

    def breakpoints_x(self) -> tuple[float, ...]:
        return ()


def test_strip_integrals_of_a_fore_aft_symmetric_cylinder():
    # R = 0.1 m over -0.5..0.5 m: int 2R = 0.2 m^2; the odd integrals (x, x|x|) vanish;
    # int 2R |x|^3 = 0.2 x 2 x 0.5^4 / 4 = 0.00625 m^5.
    s = strip_integrals(Cylinder(0.1, 0.5, -0.5))
    assert s.plan == pytest.approx(0.2, rel=1e-12)
    assert s.x == pytest.approx(0.0, abs=1e-15)
    assert s.x_abs_x == pytest.approx(0.0, abs=1e-15)
    assert s.abs_x3 == pytest.approx(0.00625, rel=1e-12)


def test_strip_integrals_of_an_offset_cylinder():
    # R = 0.1 m over -0.8..0.4 m: int 2R = 0.24; int 2R x = 0.2 (0.4^2 - 0.8^2)/2 = -0.048;
    # int 2R x|x| = 0.2 (0.4^3 - 0.8^3)/3 = -0.029867; int 2R |x|^3 = 0.2 (0.4^4 + 0.8^4)/4
    # = 0.02176.
    s = strip_integrals(Cylinder(0.1, 0.4, -0.8))
    assert (s.plan, s.x, s.x_abs_x, s.abs_x3) == pytest.approx(
        (0.24, -0.048, 0.2 * (0.064 - 0.512) / 3, 0.02176), rel=1e-12)  # fmt: skip


def flat(parts: dict[str, dict[str, float]]) -> dict[tuple[str, str], float]:
    return {(key, kind): v for key, p in parts.items() for kind, v in p.items()}


def test_crossflow_parts_worked_by_hand():
    # The offset cylinder's integrals, REMUS's fins (Table A.5) at x_fin = -0.638 m. Hull:
    # q_h = 1/2 x 1030 x 1.1 = 566.5; a section at x feels -q_h 2R (v + x r)|v + x r|. Two fins:
    # -2 x 1/2 x 1030 x 6.65e-3 x 0.558 = -3.8220 times (v + x_fin r)|v + x_fin r|.
    strips = StripIntegrals(plan=0.24, x=-0.048, x_abs_x=-0.0298667, abs_x3=0.02176)
    parts = crossflow_parts(strips, 1030.0, 1.1, 6.65e-3, 0.558, -0.638)
    q_h, fins = 566.5, -1030 * 6.65e-3 * 0.558
    y_vv = {BODY: -q_h * 0.24, FIN: fins}
    n_vv = {BODY: q_h * 0.048, FIN: -0.638 * fins}  # x Y: aft area weathervanes, N_v|v| > 0
    y_rr = {BODY: q_h * 0.0298667, FIN: -(0.638**2) * fins}  # v_local = x r: x|x| r|r|
    n_rr = {BODY: -q_h * 0.02176, FIN: 0.638**3 * fins}  # x times that: |x|^3, damping
    # A section at x in heave sees w - x q and gives M = -x Z: M_w|w| = -N_v|v|,
    # Z_q|q| = -Y_r|r|, M_q|q| = N_r|r|.
    expected = {
        "Y_v|v|": y_vv, "Z_w|w|": y_vv, "N_v|v|": n_vv, "Y_r|r|": y_rr, "N_r|r|": n_rr,
        "M_w|w|": {k: -v for k, v in n_vv.items()}, "Z_q|q|": {k: -v for k, v in y_rr.items()},
        "M_q|q|": n_rr,
    }  # fmt: skip
    assert flat(parts) == pytest.approx(flat(expected), rel=1e-12)


def test_remus_crossflow_parts_by_hand(remus_est):
    """Every cross-flow part of the REMUS estimate: the hull parts against a fine trapezoid
    over R(x) (independent of quad), the fin parts worked by hand from Table A.5."""
    hull, _, _, parts = remus_est
    x = np.linspace(hull.tail_x_m, hull.nose_x_m, 400_001)
    two_r, q_h = 2 * np.asarray(hull.radius(x)), 0.5 * 1030 * 1.1
    fins = -1030 * 6.65e-3 * 0.558  # -2 x 1/2 rho S_fin c_df
    for key, weight, fin in (("Y_v|v|", 1.0, fins), ("N_v|v|", x, -0.638 * fins),
                             ("Y_r|r|", x * abs(x), -(0.638**2) * fins),
                             ("N_r|r|", abs(x) ** 3, 0.638**3 * fins)):  # fmt: skip
        hull_part = -q_h * np.trapezoid(two_r * weight, x)
        assert parts[key][BODY] == pytest.approx(hull_part, rel=1e-5), key
        assert parts[key][FIN] == pytest.approx(fin, rel=1e-12), key


# --- structure ---------------------------------------------------------------------------------
def test_keys_units_and_parts(remus_est):
    _, _, values, parts = remus_est
    assert tuple(values) == COEFFICIENT_KEYS
    assert set(UNITS) == set(COEFFICIENT_KEYS)
    assert UNITS["Y_uudr"] == "kg/(m rad)" and UNITS["N_uudr"] == "kg/rad"
    assert UNITS["Y_rdot"] == "kg m/rad" and UNITS["M_q|q|"] == "kg m^2/rad^2"
    for key, value in values.items():
        assert value == pytest.approx(sum(parts[key].values()))
        assert math.isfinite(value)
    assert parts["N_uv"][ADDED_MASS] == pytest.approx(values["Y_vdot"] - values["X_udot"])


def test_assemble_parts_rejects_unknown_keys():
    with pytest.raises(ValueError, match="Y_uvv"):
        assemble_parts({}, {"Y_uvv": 1.0}, {})


def test_prestero_sign_convention(remus_est):
    values = remus_est[2]
    assert values["Y_uudr"] > 0 and values["N_uudr"] < 0
    assert values["Z_uuds"] < 0 and values["M_uuds"] < 0


def test_axisymmetric_mirror_terms(remus_est):
    v = remus_est[2]
    assert v["Z_wdot"] == v["Y_vdot"] and v["M_qdot"] == v["N_rdot"]
    assert v["Z_qdot"] == -v["Y_rdot"] and v["N_vdot"] == v["Y_rdot"] == -v["M_wdot"]
    assert v["Z_uw"] == v["Y_uv"] and v["M_uw"] == -v["N_uv"] and v["M_uq"] == v["N_ur"]
    assert v["Z_q|q|"] == -v["Y_r|r|"] and v["M_w|w|"] == -v["N_v|v|"]
    assert v["M_q|q|"] == v["N_r|r|"]


@pytest.mark.parametrize(("l_over_d", "k1"), [(2.0, 0.209), (4.99, 0.059), (6.97, 0.036),
                                              (9.97, 0.021)])  # fmt: skip
def test_lamb_k1_matches_lambs_table(l_over_d, k1):
    assert lamb_k1(l_over_d) == pytest.approx(k1, abs=0.0015)


def test_mass_properties_of_remus(remus_est):
    hull = remus_est[0]
    props = estimate_mass_properties(hull, 30.51)
    ixx, iyy, izz = props.inertia_kg_m2
    assert iyy == izz and ixx < izz
    assert izz == pytest.approx(3.45, rel=0.05)  # Prestero's Izz
    assert props.cg_x_m == pytest.approx(hull.nose_x_m - hull.centroid_from_nose_m())
    with pytest.raises(ValueError, match="mass_kg"):
        estimate_mass_properties(hull, 0.0)


# --- Sailfish ----------------------------------------------------------------------------------
def test_sailfish_estimate_is_complete_and_signed():
    hull, fins = load_geometry(ROOT / "models/sailfish/geometry.toml")
    values = estimate_coefficients(hull, fins)
    assert tuple(values) == COEFFICIENT_KEYS
    assert all(math.isfinite(v) for v in values.values())
    assert values["Y_uudr"] > 0 and values["N_uudr"] < 0
    assert values["Y_vdot"] < 0 and values["N_rdot"] < 0 and values["X_u|u|"] < 0


def test_sailfish_uses_the_formula_lift_terms():
    """The Sailfish takes Eqs. 4.34-4.37 as validated on REMUS, not Prestero's published 9.64
    (0.902 of the formula) nor his C.4 body lift (docs/estimation.md, "Sailfish")."""
    hull, fins = load_geometry(ROOT / "models/sailfish/geometry.toml")
    parts = coefficient_parts(hull, fins)
    # Eq. 4.37: 1/2 x 1030 x c_L_alpha(AR_e 2.21) x 0.031 = 1/2 x 1030 x 3.1165 x 0.031 = 49.76
    lift = 0.5 * 1030 * 0.031 / (1 / (2 * 0.9 * math.pi) + 1 / (2.21 * math.pi))
    assert parts["Y_uudr"][FIN] == pytest.approx(lift, rel=1e-12)
    assert parts["N_uudr"][FIN] == pytest.approx(-1.718 * lift, rel=1e-12)
    assert parts["Y_uv"][FIN] == pytest.approx(-lift, rel=1e-12)
    # Eq. 4.34 with Hoerner's c_ydbeta = 0.003 x (3.6 / 0.324) x 180/pi = 1.910 per rad, the lift
    # 0.65 l aft of the nose tip: x_cp = 1.655 - 0.65 x 3.6 = -0.685 m.
    y_uvl = -0.5 * 1030 * 0.324**2 * 0.003 * (3.6 / 0.324) * 180 / math.pi
    assert parts["Y_uv"][BODY] == pytest.approx(y_uvl, rel=1e-9)
    assert parts["N_uv"][BODY] == pytest.approx((1.655 - 0.65 * 3.6) * y_uvl, rel=1e-9)

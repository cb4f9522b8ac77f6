"""Prestero's REMUS 100 formulas on his own inputs, next to his published values and ours.

    .venv/bin/python -m tests.prestero_thesis    # prints the tables of docs/estimation.md

"His formula" is auvsim.vehicles.estimation's term functions (each checked against a hand
computation in tests/test_estimation.py) evaluated on the inputs of his Tables A.1/A.5 and on
his tabulated added masses (tests/data/prestero_remus100_thesis.toml); "published" is his
appendix set
(tests/data/prestero_remus100_published.toml); "ours" is the estimate from
models/remus100/geometry.toml.
"""

import tomllib
from pathlib import Path

from auvsim.vehicles.estimation import (
    BODY,
    COEFFICIENT_KEYS,
    FIN,
    UNITS,
    AddedMass,
    StripIntegrals,
    added_mass_parts,
    assemble_parts,
    body_lift_coefficient,
    body_lift_parts,
    coefficient_parts,
    crossflow_parts,
    fin_lift_constant,
    fin_parts,
)
from auvsim.vehicles.geometry import load_geometry

ROOT = Path(__file__).resolve().parents[1]
THESIS = tomllib.loads((ROOT / "tests/data/prestero_remus100_thesis.toml").read_text())
PUBLISHED = tomllib.loads((ROOT / "tests/data/prestero_remus100_published.toml").read_text())
IN = THESIS["inputs"]
LINEARISED = THESIS["linearised"]

# Why each published value differs from his formula (thesis sections and tables).
_C10 = "fin part from Table C.10's unexplained 9.64 = 0.902 x Eq. 4.37's 10.685 (sec. 4.6)"
_C4 = "body part Table C.4's 4.47 = 0.62 x Eq. 4.36's 7.24 (sec. 4.4)"
_ADDED = "formula output (strip theory), not adjusted (Table 8.2)"
_CA = "C_A on his added masses (sec. 4.7)"
WHY = {
    "X_u|u|": "no formula value: c_f not among the inputs read",
    "X_udot": "formula output (Blevins's spheroid), not adjusted (Table 8.2)",
    "Y_v|v|": "x10 field-trial factor (sec. 8.1.2, Table 8.2): -1310 = 10 x -131",
    "Y_r|r|": "his form not in the thesis notes read; not in Table 8.2",
    "Y_uv": "body-lift term alone, no fin part (sec. 4.7, Tables 4.2/B.1); and that term is "
    "Table C.4's -28.6 = 1.27 x Eq. 4.34's -22.5",
    "Y_ur": _C10,
    "Y_uudr": _C10,
    "Z_w|w|": "formula value: not adjusted in the appendix although Table 8.2 says x10",
    "Z_q|q|": "his form not in the thesis notes read; not in Table 8.2",
    "Z_uw": "as Y_uv",
    "Z_uq": _C10,
    "Z_uuds": _C10,
    "K_p|p|": "x100 field-trial factor (Table 8.2): unadjusted -0.0013; his form not read",
    "K_pdot": "x5 field-trial factor (Table 8.2): -0.0704 = 5 x -0.0141",
    "M_w|w|": "his form not in the thesis notes read; opposite sign to the strip integral",
    "M_q|q|": "x20 of the unadjusted -9.40 (sec. 8.1.2; Table 8.2 says x12.5)",
    "M_uw": _C4 + "; " + _C10,
    "M_uq": _C10,
    "M_rp": _CA + ", K_pdot unadjusted",
    "M_uuds": _C10,
    "N_v|v|": "as M_w|w|",
    "N_r|r|": "x10 field-trial factor (Table 8.2) of the unadjusted -9.40",
    "N_uv": _C4 + "; " + _C10,
    "N_ur": _C10,
    "N_pq": _CA + ", K_pdot unadjusted",
    "N_uudr": _C10,
}
for _key in ("Y_vdot", "Y_rdot", "Z_wdot", "Z_qdot", "M_wdot", "M_qdot", "N_vdot", "N_rdot"):
    WHY[_key] = _ADDED
for _key in ("X_wq", "X_qq", "X_vr", "X_rr", "Y_wp", "Y_pq", "Z_vp", "Z_rp", "M_vp", "N_wp"):
    WHY[_key] = _CA


def his_added_mass() -> AddedMass:
    """His tabulated added masses; K_pdot before the field-trial factor of Table 8.2."""
    am = THESIS["added_mass"]
    k_pdot = PUBLISHED["coefficients"]["K_pdot"] / THESIS["field_trial_factors"]["K_pdot"]
    return AddedMass(am["x_udot"], am["y_vdot"], am["y_rdot"], am["n_rdot"], k_pdot)


def his_fin_constant() -> float:
    """Eq. 4.37 on Table A.5: 1/2 rho c_L_alpha S_fin."""
    return fin_lift_constant(IN["rho_kg_m3"], IN["c_l_alpha"], IN["fin_area_m2"])


def his_body_lift() -> float:
    """Eq. 4.34 on Table A.1: Y_uvl = -1/2 rho d^2 c_ydbeta."""
    return body_lift_coefficient(IN["rho_kg_m3"], IN["diameter_m"], IN["c_ydbeta"])


def formula_parts() -> dict[str, dict[str, float]]:
    """The parts his formulas give on his inputs. Of the cross-flow terms only the translation
    ones: his strip moments are not tabulated (nor, for the rotary terms, his forms)."""
    drag = crossflow_parts(StripIntegrals(IN["plan_area_m2"], 0.0, 0.0, 0.0), IN["rho_kg_m3"],
                           IN["hull_cd"], IN["fin_area_m2"], IN["fin_cd"], IN["x_fin_m"])
    translation = {key: drag[key] for key in ("Y_v|v|", "Z_w|w|")}
    return assemble_parts(
        added_mass_parts(his_added_mass()),
        body={**body_lift_parts(his_body_lift(), IN["x_cp_m"]),
              **{key: p[BODY] for key, p in translation.items()}},
        fin={**fin_parts(his_fin_constant(), IN["x_fin_m"]),
             **{key: p[FIN] for key, p in translation.items()}},
    )  # fmt: skip


def ours_parts() -> dict[str, dict[str, float]]:
    return coefficient_parts(*load_geometry(ROOT / "models/remus100/geometry.toml"))


def _dev(value: float, reference: float) -> float:
    return value / reference - 1.0


def part_deviations() -> list[tuple[float, str, str]]:
    """(ours / formula - 1, key, part) for every part his formulas give."""
    formula, ours = formula_parts(), ours_parts()
    return sorted(((_dev(ours[k][kind], v), k, kind) for k, parts in formula.items()
                   for kind, v in parts.items()), key=lambda t: -abs(t[0]))  # fmt: skip


def linearised_rows() -> list[tuple[str, float, float, float]]:
    """(name, Table D.1/D.2 value, estimator form on his inputs, ours) at his U = 1.54 m/s.
    The control terms Z_ds, M_ds are shown with the estimator's one-fin constant: his use
    twice it."""
    u, ours = LINEARISED["speed_mps"], ours_parts()
    fin, body = fin_parts(his_fin_constant(), IN["x_fin_m"]), body_lift_parts(
        his_body_lift(), IN["x_cp_m"]
    )
    return [
        ("Z_wf", LINEARISED["Z_wf"], fin["Z_uw"] * u, ours["Z_uw"][FIN] * u),
        ("Z_wl", LINEARISED["Z_wl"], body["Z_uw"] * u, ours["Z_uw"][BODY] * u),
        ("M_wl", LINEARISED["M_wl"], body["M_uw"] * u, ours["M_uw"][BODY] * u),
        ("Z_ds", LINEARISED["Z_ds"], fin["Z_uuds"] * u**2, ours["Z_uuds"][FIN] * u**2),
        ("M_ds", LINEARISED["M_ds"], fin["M_uuds"] * u**2, ours["M_uuds"][FIN] * u**2),
    ]


def _cell(text: str) -> str:
    """Markdown table cell text (pipes escaped)."""
    return text.replace("|", "\\|")


def _fmt(value: float | None) -> str:
    return "—" if value is None else f"{value:.4g}"


def _pct(value: float | None) -> str:
    return "" if value is None else f"{100 * value:+.1f} %"


def main() -> None:
    formula = {k: sum(p.values()) for k, p in formula_parts().items() if p}
    ours = {k: sum(p.values()) for k, p in ours_parts().items()}
    published = PUBLISHED["coefficients"]
    print("| coefficient | unit | his formula, his inputs | published | ours | ours vs formula "
          "| published vs formula | why the published value differs |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for key in COEFFICIENT_KEYS:
        f = formula.get(key)
        dev_ours = None if f is None else _dev(ours[key], f)
        dev_pub = None if f is None else _dev(published[key], f)
        name = _cell(key)
        print(f"| `{name}` | {UNITS[key]} | {_fmt(f)} | {_fmt(published[key])} | "
              f"{_fmt(ours[key])} | {_pct(dev_ours)} | {_pct(dev_pub)} | {_cell(WHY[key])} |")
    print("\nParts, ours against his formula on his inputs (worst first):")
    for dev, key, kind in part_deviations()[:8]:
        print(f"  {key} {kind}: {100 * dev:+.2f} %")
    print(f"\nTables D.1/D.2 at U = {LINEARISED['speed_mps']} m/s "
          "(Z_ds, M_ds count both fins of a pair: twice the one-fin form):")
    for name, table, his, mine in linearised_rows():
        print(f"  {name}: table {table:.4g}; estimator form on his inputs {his:.4g} "
              f"({_pct(_dev(his, table))}); ours {mine:.4g} ({_pct(_dev(mine, table))})")


if __name__ == "__main__":
    main()

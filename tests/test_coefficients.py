"""Coefficient names, units, the primed form and loading: known answers by hand."""

import math
import tomllib

import pytest

from auvsim.errors import InputError
from auvsim.physics.coefficients import (
    REQUIRED,
    from_primed,
    load_coefficients,
    parse_name,
    to_primed,
)
from auvsim.vehicles.vehicle import models_root
from tests.helpers import dump_toml

RHO, LENGTH = 1030.0, 1.33
REMUS_FILE = models_root() / "remus100" / "hydrodynamics.toml"

# (name, axis, factors, k in 1/2 rho L^k, SI unit), each worked out by hand:
# coefficient unit = [force or moment] / [factors]; the primed form is nondimensional when
# 1/2 rho L^k (kg m^(k-3)) has that unit.
PARSED = [
    ("X_u|u|", 0, ("u", "|u|"), 2, "kg/m"),  # N / (m/s)^2 = kg/m
    ("Y_uv", 1, ("u", "v"), 2, "kg/m"),
    ("Y_ur", 1, ("u", "r"), 3, "kg"),  # N / (m/s * 1/s) = kg
    ("N_uv", 5, ("u", "v"), 3, "kg"),  # N m / (m/s)^2 = kg
    ("N_ur", 5, ("u", "r"), 4, "kg m"),
    ("N_r|r|", 5, ("r", "|r|"), 5, "kg m^2"),  # N m / (1/s)^2
    ("K_p|p|", 3, ("p", "|p|"), 5, "kg m^2"),
    ("M_w|w|", 4, ("w", "|w|"), 3, "kg"),
    ("Y_uudr", 1, ("u", "u", "dr"), 2, "kg/m"),  # angle dimensionless
    ("M_uuds", 4, ("u", "u", "ds"), 3, "kg"),
    ("Y_v|v|", 1, ("v", "|v|"), 2, "kg/m"),
    # the paper's cross-flow forms: v/|v| |(v^2+w^2)^1/2| |r| and |(v^2+w^2)^1/2| r
    ("Y_sv|vw||r|", 1, ("sv", "|vw|", "|r|"), 3, "kg"),
    ("Z_sw|vw||q|", 2, ("sw", "|vw|", "|q|"), 3, "kg"),
    ("N_|vw|r", 5, ("|vw|", "r"), 4, "kg m"),
    ("N_v|vw|", 5, ("v", "|vw|"), 3, "kg"),
    ("X_wq", 0, ("w", "q"), 3, "kg"),
    ("Y_pq", 1, ("p", "q"), 4, "kg m"),
    # added mass: kg (force on linear acceleration) ... kg m^2 (moment on angular)
    ("X_udot", 0, ("udot",), 3, "kg"),
    ("Y_rdot", 1, ("rdot",), 4, "kg m"),
    ("N_vdot", 5, ("vdot",), 4, "kg m"),
    ("N_rdot", 5, ("rdot",), 5, "kg m^2"),
    ("M_wdot", 4, ("wdot",), 4, "kg m"),
]


@pytest.mark.parametrize(("name", "axis", "factors", "k", "unit"), PARSED)
def test_parse_name_factors_axis_power_and_unit(name, axis, factors, k, unit):
    term = parse_name(name)
    assert term.axis == axis
    assert term.factors == factors
    assert term.length_power == k
    assert term.unit == unit
    assert term.is_added_mass == name.endswith("dot")


# An independent dimensional analysis, (kg, m, s) exponents.
_LINEAR = {"u", "v", "w", "|u|", "|v|", "|w|", "|vw|"}
_ANGULAR = {"p", "q", "r", "|p|", "|q|", "|r|"}


def _dimension(name: str) -> tuple[int, int, int]:
    target = (1, 2, -2) if name[0] in "KMN" else (1, 1, -2)
    kg, m, s = target
    for f in parse_name(name).factors:
        if f in _LINEAR:
            m, s = m - 1, s + 1
        elif f in _ANGULAR:
            s += 1
        elif f in ("udot", "vdot", "wdot"):
            m, s = m - 1, s + 2
        elif f in ("pdot", "qdot", "rdot"):
            s += 2
    return kg, m, s


def test_every_remus_coefficient_has_a_nondimensional_primed_form():
    """For each name in the REMUS file: 1/2 rho L^k has exactly the coefficient's dimension."""
    names = tomllib.loads(REMUS_FILE.read_text())["coefficients"]
    assert len(names) > 40
    for name in names:
        kg, m, s = _dimension(name)
        assert (kg, s) == (1, 0), name
        assert parse_name(name).length_power == m + 3, name


@pytest.mark.parametrize(
    "bad",
    [
        "",
        "N",
        "N_",
        "Nuv",
        "n_uv",
        "Q_uv",
        "N_xyz",
        "N_u|v",
        "N_|uv|",
        "N_|vw",
        "N_uv ",
        "N_udotv",
        "N_vdotvdot",
        "X_u-u",
    ],
)
def test_bad_names_raise_input_error(bad):
    with pytest.raises(InputError, match="coefficient name"):
        parse_name(bad)


def test_hand_computed_primed_to_dimensional():
    """N_ur = N'_ur * 1/2 rho L^4; 1.33^4 = 3.12900721, * 515 = 1611.43871315."""
    dim = from_primed({"N_ur": -1.0e-3}, RHO, LENGTH)
    assert dim["N_ur"] == pytest.approx(-1.61143871315, rel=1e-12)
    # 1/2 rho L^2 = 515 * 1.7689 = 910.9835 for X_u|u|; 1/2 rho L^3 = 1211.608055 for Y_vdot
    primed = to_primed({"X_u|u|": -1.62, "Y_vdot": -35.5}, RHO, LENGTH)
    assert primed["X_u|u|"] == pytest.approx(-1.62 / 910.9835, rel=1e-12)
    assert primed["Y_vdot"] == pytest.approx(-35.5 / 1211.608055, rel=1e-12)


def test_round_trip_of_the_whole_remus_set(remus):
    values = remus.coefficients.values
    primed = remus.coefficients.primed()
    back = from_primed(primed, remus.coefficients.rho, remus.coefficients.length)
    assert set(back) == set(values)
    for name, v in values.items():
        assert back[name] == pytest.approx(v, rel=1e-12, abs=0.0), name
        assert primed[name] != v or v == 0.0


def _remus_tables() -> dict:
    return tomllib.loads(REMUS_FILE.read_text())


def test_primed_file_loads_to_the_same_si_values(tmp_path):
    data = _remus_tables()
    rho, length = data["meta"]["rho_kg_m3"], data["meta"]["length_m"]
    si = {k: e["value"] for k, e in data["coefficients"].items()}
    primed = {k: v / (0.5 * rho * length ** (_dimension(k)[1] + 3)) for k, v in si.items()}
    (tmp_path / "dim.toml").write_text(dump_toml({"meta": data["meta"], "coefficients": si}))
    meta_p = {**data["meta"], "form": "primed"}
    (tmp_path / "primed.toml").write_text(dump_toml({"meta": meta_p, "coefficients": primed}))
    a = load_coefficients(tmp_path / "dim.toml")
    b = load_coefficients(tmp_path / "primed.toml")
    assert set(a.values) == set(b.values) == set(si)
    for k, v in si.items():
        assert a.values[k] == v
        assert b.values[k] == pytest.approx(v, rel=1e-12, abs=0.0), k


def _write(tmp_path, meta: dict, coefficients: dict):
    path = tmp_path / "hydrodynamics.toml"
    path.write_text(dump_toml({"meta": meta, "coefficients": coefficients}))
    return path


def _base() -> tuple[dict, dict]:
    data = _remus_tables()
    return data["meta"], {k: e["value"] for k, e in data["coefficients"].items()}


# Names the loader used to let go as zero: nonlinear damping, added-mass cross terms, roll.
@pytest.mark.parametrize("name", ["N_ur", "K_p|p|", "X_wq", "M_rp", "Y_r|r|", "X_u|u|"])
def test_missing_coefficient_is_named_with_its_file(tmp_path, name):
    meta, coef = _base()
    del coef[name]
    path = _write(tmp_path, meta, coef)
    with pytest.raises(InputError, match=r"missing coefficient\(s\) ") as err:
        load_coefficients(path)
    assert name in str(err.value) and str(path) in str(err.value)
    assert "0.0 to declare it zero" in str(err.value)


def test_a_coefficient_written_as_zero_is_declared_zero(tmp_path):
    """A vehicle without roll damping says so: K_p|p| = 0.0 loads, and the term drops out."""
    meta, coef = _base()
    coef["K_p|p|"] = 0.0
    c = load_coefficients(_write(tmp_path, meta, coef))
    assert c.get("K_p|p|") == 0.0
    assert "K_p|p|" not in {t.name for t, _ in c.terms()}
    assert "N_r|r|" in {t.name for t, _ in c.terms()}


def test_every_model_coefficient_is_required():
    """The required list is Prestero's REMUS set: the whole torpedo model, nothing optional."""
    assert set(REQUIRED) == set(_remus_tables()["coefficients"])
    assert len(REQUIRED) == len(set(REQUIRED)) == 44


@pytest.mark.parametrize("key", ["vehicle", "rho_kg_m3", "length_m", "form", "convention"])
def test_missing_meta_key_is_named(tmp_path, key):
    meta, coef = _base()
    del meta[key]
    with pytest.raises(InputError, match=f"missing '{key}'"):
        load_coefficients(_write(tmp_path, meta, coef))


def test_missing_meta_table(tmp_path):
    _, coef = _base()
    path = tmp_path / "h.toml"
    path.write_text(dump_toml({"coefficients": coef}))
    with pytest.raises(InputError, match=r"missing \[meta\]"):
        load_coefficients(path)


@pytest.mark.parametrize("bad", ['"abc"', "nan", "inf", "[1.0]", '{ source = "x" }'])
def test_non_numeric_value_is_named(tmp_path, bad):
    meta, coef = _base()
    path = _write(tmp_path, meta, coef)
    text = path.read_text().replace('"N_ur" = -2.0', f'"N_ur" = {bad}')
    assert text != path.read_text()
    path.write_text(text)
    with pytest.raises(InputError, match="coefficient N_ur must be a finite number"):
        load_coefficients(path)


def test_boolean_value_is_rejected(tmp_path):
    meta, coef = _base()
    path = _write(tmp_path, meta, coef)
    path.write_text(path.read_text().replace('"N_ur" = -2.0', '"N_ur" = true'))
    with pytest.raises(InputError, match="N_ur"):
        load_coefficients(path)


def test_bad_name_in_file_is_named(tmp_path):
    meta, coef = _base()
    coef["N_uq|x|"] = 1.0
    with pytest.raises(InputError, match=r"N_uq\|x\|"):
        load_coefficients(_write(tmp_path, meta, coef))


@pytest.mark.parametrize(
    ("field", "value"), [("rho_kg_m3", -1.0), ("length_m", 0.0), ("form", "nondimensional")]
)
def test_bad_meta_values(tmp_path, field, value):
    meta, coef = _base()
    meta[field] = value
    with pytest.raises(InputError, match=field.split("_")[0]):
        load_coefficients(_write(tmp_path, meta, coef))


def test_missing_and_unreadable_files(tmp_path):
    with pytest.raises(InputError, match="not found"):
        load_coefficients(tmp_path / "nope.toml")
    with pytest.raises(InputError, match="unreadable"):
        load_coefficients(tmp_path)  # a folder
    garbage = tmp_path / "garbage.toml"
    garbage.write_text("[meta\nthis is not toml = = =")
    with pytest.raises(InputError, match="unreadable"):
        load_coefficients(garbage)


def test_an_absent_coefficient_is_an_error_naming_it_and_the_file(remus):
    c = remus.coefficients
    with pytest.raises(InputError, match=r"coefficient N_sv\|vw\|\|r\| is not given") as err:
        c.get("N_sv|vw||r|")
    assert str(REMUS_FILE) in str(err.value)
    changed = c.with_values({"N_ur": 1.5, "N_sv|vw||r|": 0.25})
    assert changed.get("N_ur") == 1.5 and c.get("N_ur") == -2.0
    assert changed.get("N_sv|vw||r|") == 0.25 and changed.origin == c.origin
    with pytest.raises(InputError):
        c.with_values({"N_bogus": 1.0})
    assert math.isclose(c.rho, RHO) and math.isclose(c.length, LENGTH)

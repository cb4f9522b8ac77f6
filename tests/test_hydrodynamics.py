"""The hydrodynamic wrench term by term, against sums written out by hand."""

import math

import numpy as np
import pytest

from auvsim.physics.coefficients import BASIS, CoefficientSet, parse_name
from auvsim.physics.hydrodynamics import MAX_FACTORS, PackedTerms, hydrodynamic_wrench
from auvsim.physics.layer_kernel import wrench_kernel

AXES = "XYZKMN"


def single(name: str, value: float) -> CoefficientSet:
    return CoefficientSet("test", 1030.0, 1.33, "test", {name: value}, {}, "a test term")


def only(axis: str, value: float) -> np.ndarray:
    out = np.zeros(6)
    out[AXES.index(axis)] = value
    return out


# (coefficient, value, nu_r, delta_r, delta_s, expected wrench), worked out by hand
CASES = [
    # X = X_u|u| u |u| = -1.62 * (-1.2) * 1.2 (negative u: the drag flips with the flow)
    ("X_u|u|", -1.62, [-1.2, 0.1, 0.2, 0.0, 0.0, 0.0], 0.0, 0.0, only("X", 2.3328)),
    ("X_u|u|", -1.62, [1.5, 0.0, 0.0, 0.0, 0.0, 0.0], 0.0, 0.0, only("X", -3.645)),
    # Y = Y_uv u v = -28.6 * 1.5 * 0.2
    ("Y_uv", -28.6, [1.5, 0.2, -0.3, 0.1, 0.2, 0.3], 0.0, 0.0, only("Y", -8.58)),
    # N = N_ur u r = -2.0 * 1.5 * 0.1
    ("N_ur", -2.0, [1.5, 0.2, 0.0, 0.0, 0.0, 0.1], 0.0, 0.0, only("N", -0.3)),
    # Y = Y_uudr u^2 delta_r = 9.64 * 2.25 * 0.2
    ("Y_uudr", 9.64, [1.5, 0.0, 0.0, 0.0, 0.0, 0.0], 0.2, -0.1, only("Y", 4.338)),
    # N = N_uudr u^2 delta_r = -6.15 * 1.44 * (-0.25)
    ("N_uudr", -6.15, [-1.2, 0.0, 0.0, 0.0, 0.0, 0.0], -0.25, 0.3, only("N", 2.214)),
    # M = M_uuds u^2 delta_s = -6.15 * 2.25 * 0.1
    ("M_uuds", -6.15, [1.5, 0.0, 0.0, 0.0, 0.0, 0.0], 0.2, 0.1, only("M", -1.38375)),
    # Y = Y_v|v| v |v| = -131 * (-0.3) * 0.3
    ("Y_v|v|", -131.0, [1.5, -0.3, 0.0, 0.0, 0.0, 0.0], 0.0, 0.0, only("Y", 11.79)),
    # Y = Y_sv|vw||r| sign(v) sqrt(v^2 + w^2) |r| = -50 * (-1) * 0.5 * 0.2
    ("Y_sv|vw||r|", -50.0, [1.5, -0.3, 0.4, 0.0, 0.0, -0.2], 0.0, 0.0, only("Y", 5.0)),
    # sign(0) = 0: no cross-flow force at v = 0 even with w and r
    ("Y_sv|vw||r|", -50.0, [1.5, 0.0, 0.4, 0.0, 0.0, -0.2], 0.0, 0.0, only("Y", 0.0)),
    # Z = Z_sw|vw||q| sign(w) sqrt(v^2 + w^2) |q| = 20 * (-1) * 0.5 * 0.1
    ("Z_sw|vw||q|", 20.0, [1.5, 0.3, -0.4, 0.0, -0.1, 0.0], 0.0, 0.0, only("Z", -1.0)),
    # N = N_|vw|r sqrt(v^2 + w^2) r = 4 * 0.5 * (-0.1)
    ("N_|vw|r", 4.0, [1.5, -0.3, 0.4, 0.0, 0.0, -0.1], 0.0, 0.0, only("N", -0.2)),
    # K = K_p|p| p |p| = -0.13 * (-0.5) * 0.5
    ("K_p|p|", -0.13, [1.5, 0.0, 0.0, -0.5, 0.0, 0.0], 0.0, 0.0, only("K", 0.0325)),
    # M = M_rp r p = 4.86 * 0.3 * (-0.2)
    ("M_rp", 4.86, [1.5, 0.0, 0.0, -0.2, 0.0, 0.3], 0.0, 0.0, only("M", -0.2916)),
    # added mass is not part of the sum
    ("N_rdot", -4.88, [1.5, 0.2, 0.1, 0.3, 0.2, 0.1], 0.1, 0.1, np.zeros(6)),
]


@pytest.mark.parametrize(("name", "value", "nu_r", "dr", "ds", "expected"), CASES)
def test_single_term_against_hand_value(name, value, nu_r, dr, ds, expected):
    w = hydrodynamic_wrench(single(name, value), np.array(nu_r), dr, ds)
    np.testing.assert_allclose(w, expected, rtol=1e-13, atol=1e-14)


def prestero_by_hand(c, nu_r, dr, ds) -> np.ndarray:
    """Prestero's REMUS force model written out term by term."""
    u, v, w, p, q, r = nu_r
    g = c.get
    x = (
        g("X_u|u|") * u * abs(u)
        + g("X_wq") * w * q
        + g("X_qq") * q * q
        + g("X_vr") * v * r
        + g("X_rr") * r * r
    )
    y = (
        g("Y_v|v|") * v * abs(v)
        + g("Y_r|r|") * r * abs(r)
        + g("Y_uv") * u * v
        + g("Y_ur") * u * r
        + g("Y_wp") * w * p
        + g("Y_pq") * p * q
        + g("Y_uudr") * u * u * dr
    )
    z = (
        g("Z_w|w|") * w * abs(w)
        + g("Z_q|q|") * q * abs(q)
        + g("Z_uw") * u * w
        + g("Z_uq") * u * q
        + g("Z_vp") * v * p
        + g("Z_rp") * r * p
        + g("Z_uuds") * u * u * ds
    )
    k = g("K_p|p|") * p * abs(p)
    m = (
        g("M_w|w|") * w * abs(w)
        + g("M_q|q|") * q * abs(q)
        + g("M_uw") * u * w
        + g("M_uq") * u * q
        + g("M_vp") * v * p
        + g("M_rp") * r * p
        + g("M_uuds") * u * u * ds
    )
    n = (
        g("N_v|v|") * v * abs(v)
        + g("N_r|r|") * r * abs(r)
        + g("N_uv") * u * v
        + g("N_ur") * u * r
        + g("N_wp") * w * p
        + g("N_pq") * p * q
        + g("N_uudr") * u * u * dr
    )
    return np.array([x, y, z, k, m, n])


HAND_TERMS = {
    "X_u|u|",
    "X_wq",
    "X_qq",
    "X_vr",
    "X_rr",
    "Y_v|v|",
    "Y_r|r|",
    "Y_uv",
    "Y_ur",
    "Y_wp",
    "Y_pq",
    "Y_uudr",
    "Z_w|w|",
    "Z_q|q|",
    "Z_uw",
    "Z_uq",
    "Z_vp",
    "Z_rp",
    "Z_uuds",
    "K_p|p|",
    "M_w|w|",
    "M_q|q|",
    "M_uw",
    "M_uq",
    "M_vp",
    "M_rp",
    "M_uuds",
    "N_v|v|",
    "N_r|r|",
    "N_uv",
    "N_ur",
    "N_wp",
    "N_pq",
    "N_uudr",
}


def test_hand_sum_covers_every_remus_term(remus):
    assert {t.name for t, _ in remus.coefficients.terms()} == HAND_TERMS


@pytest.mark.parametrize(
    ("nu_r", "dr", "ds"),
    [
        ([1.5, 0.12, -0.08, 0.05, -0.03, 0.11], math.radians(10.0), math.radians(-4.0)),
        ([1.2, -0.3, 0.2, -0.4, 0.25, -0.35], math.radians(-30.0), math.radians(15.0)),
        ([-0.4, 0.05, 0.0, 0.0, 0.0, 0.0], 0.0, 0.0),
    ],
)
def test_full_remus_set_against_prestero_by_hand(remus, nu_r, dr, ds):
    nu_r = np.array(nu_r)
    expected = prestero_by_hand(remus.coefficients, nu_r, dr, ds)
    got = hydrodynamic_wrench(remus.coefficients, nu_r, dr, ds)
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12)
    assert np.count_nonzero(expected) >= 2


_TOKENS = {
    "u": lambda n: n[0],
    "v": lambda n: n[1],
    "w": lambda n: n[2],
    "p": lambda n: n[3],
    "q": lambda n: n[4],
    "r": lambda n: n[5],
    "|vw|": lambda n: math.hypot(n[1], n[2]),
    "sv": lambda n: float(np.sign(n[1])),
    "sw": lambda n: float(np.sign(n[2])),
}


def python_wrench(coefficients: CoefficientSet, nu_r, dr: float, ds: float) -> np.ndarray:
    """A plain-Python evaluation of the coefficient grammar."""
    out = [0.0] * 6
    for name, value in coefficients.values.items():
        term = parse_name(name)
        if term.is_added_mass:
            continue
        product = value
        for f in term.factors:
            if f == "dr":
                product *= dr
            elif f == "ds":
                product *= ds
            elif f.startswith("|") and f != "|vw|":
                product *= abs(_TOKENS[f[1]](nu_r))
            else:
                product *= _TOKENS[f](nu_r)
        out[term.axis] += product
    return np.array(out)


def test_numba_kernel_matches_pure_python(remus):
    extra = {
        "Y_sv|vw||r|": -12.0,
        "N_|vw|r": 3.0,
        "Z_sw|vw||q|": 7.0,
        "M_v|vw|": -2.5,
        "K_uudr": 0.4,
        "X_uvwp": 1.5,
    }
    coefficients = remus.coefficients.with_values(extra)
    packed = PackedTerms(coefficients)
    basis, out, out_py = np.zeros(len(BASIS)), np.zeros(6), np.zeros(6)
    rng = np.random.default_rng(7)
    for i in range(200):
        nu_r = rng.normal(0.0, [1.0, 0.5, 0.5, 0.5, 0.5, 0.5])
        if i % 10 == 0:
            nu_r[1 + i % 20 // 10] = 0.0  # exercise sign(0)
        dr, ds = rng.uniform(-0.5, 0.5, 2)
        expected = python_wrench(coefficients, nu_r, dr, ds)
        wrench_kernel(nu_r, dr, ds, packed.axis, packed.factors, packed.value, basis, out)
        np.testing.assert_allclose(out, expected, rtol=1e-12, atol=1e-12)
        # numba's own interpreted twin of the kernel agrees to the last bit or so
        wrench_kernel.py_func(
            nu_r, dr, ds, packed.axis, packed.factors, packed.value, basis, out_py
        )
        np.testing.assert_allclose(out, out_py, rtol=1e-14, atol=1e-14)


def test_too_many_factors_is_refused():
    name = "N_" + "u" * (MAX_FACTORS + 1)
    with pytest.raises(ValueError, match=str(MAX_FACTORS)):
        PackedTerms(single(name, 1.0))

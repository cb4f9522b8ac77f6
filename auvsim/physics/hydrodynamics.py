"""The hydrodynamic force model of Eqs. 1-6 as a pure function (no MuJoCo here).

The wrench is a sum of terms coefficient * product of factors (see `coefficients`), evaluated
on the velocity relative to the water. Terms are packed into arrays once, so the per-step
evaluation is one compiled loop.
"""

import numpy as np

from auvsim.errors import InputError
from auvsim.physics.coefficients import BASIS, CoefficientSet
from auvsim.physics.layer_kernel import MAX_FACTORS, wrench_kernel


class PackedTerms:
    """A coefficient set's non-added-mass terms as arrays for the compiled kernel."""

    def __init__(self, coefficients: CoefficientSet):
        terms = coefficients.terms()
        self.axis = np.array([t.axis for t, _ in terms], dtype=np.int64)
        self.value = np.array([v for _, v in terms], dtype=np.float64)
        self.factors = np.zeros((len(terms), MAX_FACTORS), dtype=np.int64)
        for i, (t, _) in enumerate(terms):
            if len(t.factors) > MAX_FACTORS:
                raise InputError(f"coefficient {t.name}: at most {MAX_FACTORS} factors")
            for j, f in enumerate(t.factors):
                self.factors[i, j] = BASIS.index(f)


def hydrodynamic_wrench(
    terms: CoefficientSet | PackedTerms,
    nu_r: np.ndarray,
    delta_r: float = 0.0,
    delta_s: float = 0.0,
) -> np.ndarray:
    """Wrench [X, Y, Z, K, M, N] (N, N m; FRD, about the body origin) on relative velocity."""
    packed = terms if isinstance(terms, PackedTerms) else PackedTerms(terms)
    out = np.zeros(6)
    wrench_kernel(
        np.asarray(nu_r, dtype=float),
        delta_r,
        delta_s,
        packed.axis,
        packed.factors,
        packed.value,
        np.zeros(len(BASIS)),
        out,
    )
    return out

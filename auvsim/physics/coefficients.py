"""Hydrodynamic coefficient sets: names, units, the primed (nondimensional) form, loading.

A coefficient's name says which force it belongs to and which factors it multiplies:
``N_ur`` is N += N_ur * u * r, ``Y_v|v|`` is Y += Y_v|v| * v * |v|, ``Y_uudr`` is
Y += Y_uudr * u^2 * delta_r. Factor tokens:

    u v w p q r        relative body velocities (FRD, m/s and rad/s)
    |u| ... |r|        their absolute values
    |vw|               sqrt(v^2 + w^2), the cross-flow speed of Eqs. 2-6
    sv sw              v/|v| and w/|w| (0 at 0)
    dr ds              rudder and stern-plane angles (rad)
    udot ... rdot      accelerations: added-mass coefficients, which go into M_A, not the sum

The paper's primed form is X = 1/2 rho L^k X' * factors. Dimensional analysis fixes k: 2 for a
force on two linear velocities, plus one for every angular-rate factor, plus one for a moment;
an acceleration coefficient starts at 3 (m/s^2 against m/s * m/s / m). Eq. 6 prints the
last N bracket with L^4; by this rule it is L^3 (as in Gertler and Hagen 1967).
"""

import math
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from auvsim.errors import InputError

FORCE_AXES = "XYZKMN"
MOMENT_AXES = "KMN"
LINEAR = ("u", "v", "w")
ANGULAR = ("p", "q", "r")
# Basis quantities, in the order the hydrodynamic kernel computes them.
BASIS = (
    "1",
    "u",
    "v",
    "w",
    "p",
    "q",
    "r",
    "|u|",
    "|v|",
    "|w|",
    "|p|",
    "|q|",
    "|r|",
    "|vw|",
    "sv",
    "sw",
    "dr",
    "ds",
)
_TOKEN = re.compile(r"\|vw\||\|[uvwpqr]\||[uvwpqr]dot|sv|sw|dr|ds|[uvwpqr]")
_ANGULAR_TOKENS = {"p", "q", "r", "|p|", "|q|", "|r|"}
ACCELERATIONS = ("udot", "vdot", "wdot", "pdot", "qdot", "rdot")


@dataclass(frozen=True)
class Term:
    """One parsed coefficient: axis (0-5 for X..N) and its factor tokens."""

    name: str
    axis: int
    factors: tuple[str, ...]

    @property
    def is_added_mass(self) -> bool:
        return len(self.factors) == 1 and self.factors[0] in ACCELERATIONS

    @property
    def length_power(self) -> int:
        """k in 1/2 rho L^k of the primed form."""
        moment = 1 if self.axis >= 3 else 0
        if self.is_added_mass:
            return 3 + moment + (1 if self.factors[0][0] in ANGULAR else 0)
        return 2 + moment + sum(f in _ANGULAR_TOKENS for f in self.factors)

    @property
    def unit(self) -> str:
        """SI unit of the dimensional coefficient (rad counted as dimensionless)."""
        # force = N = kg m s^-2; each linear velocity brings m s^-1, each rate s^-1.
        if self.is_added_mass:
            acc = self.factors[0][0]
            mass_m = (1 if self.axis >= 3 else 0) + (1 if acc in ANGULAR else 0)
        else:
            n_lin = sum(f in ("u", "v", "w", "|u|", "|v|", "|w|", "|vw|") for f in self.factors)
            n_ang = sum(f in _ANGULAR_TOKENS for f in self.factors)
            if n_lin + n_ang != 2:
                return "SI"
            mass_m = 1 + (1 if self.axis >= 3 else 0) - n_lin
        return {-1: "kg/m", 0: "kg", 1: "kg m", 2: "kg m^2"}.get(mass_m, "SI")


def parse_name(name: str) -> Term:
    """Parse a coefficient name such as ``N_uv`` or ``Y_sv|vw||r|``."""
    if len(name) < 3 or name[0] not in FORCE_AXES or name[1] != "_":
        raise InputError(f"coefficient name {name!r} must look like 'N_uv' (axis X, Y, Z, K, M, N)")
    body = name[2:]
    factors = tuple(_TOKEN.findall(body))
    if "".join(factors) != body or not factors:
        raise InputError(f"coefficient name {name!r}: cannot read the factors {body!r}")
    if any(f in ACCELERATIONS for f in factors) and len(factors) != 1:
        raise InputError(f"coefficient name {name!r}: an acceleration stands alone")
    return Term(name, FORCE_AXES.index(name[0]), factors)


def primed_scale(term: Term, rho: float, length: float) -> float:
    """Dimensional value = primed value * this."""
    return 0.5 * rho * length**term.length_power


def to_primed(values: dict[str, float], rho: float, length: float) -> dict[str, float]:
    return {k: v / primed_scale(parse_name(k), rho, length) for k, v in values.items()}


def from_primed(values: dict[str, float], rho: float, length: float) -> dict[str, float]:
    return {k: v * primed_scale(parse_name(k), rho, length) for k, v in values.items()}


# The torpedo model's coefficients (Prestero 2001's set: what the hydrodynamic layer applies to
# the shipped vehicles, what the estimator produces, and what the linear yaw and pitch models,
# the autopilots and the robustness study read by name). Every vehicle file must give each of
# them; one the vehicle does not have is declared by writing it as 0.0, never left out, so that
# a forgotten line is an error and not a silent zero. A file may add further terms (say the
# paper's Y_sv|vw||r|): the layer applies whatever it lists.
REQUIRED = (
    "X_u|u|", "X_udot", "X_wq", "X_qq", "X_vr", "X_rr",
    "Y_v|v|", "Y_r|r|", "Y_uv", "Y_ur", "Y_vdot", "Y_rdot", "Y_wp", "Y_pq", "Y_uudr",
    "Z_w|w|", "Z_q|q|", "Z_uw", "Z_uq", "Z_wdot", "Z_qdot", "Z_vp", "Z_rp", "Z_uuds",
    "K_p|p|", "K_pdot",
    "M_w|w|", "M_q|q|", "M_uw", "M_uq", "M_wdot", "M_qdot", "M_vp", "M_rp", "M_uuds",
    "N_v|v|", "N_r|r|", "N_uv", "N_ur", "N_vdot", "N_rdot", "N_wp", "N_pq", "N_uudr",
)  # fmt: skip
_DECLARE_ZERO = "write it as 0.0 to declare it zero"


@dataclass(frozen=True)
class CoefficientSet:
    """Dimensional SI coefficients of one vehicle, with the convention they follow and the
    file (or other origin) they came from, which errors name."""

    vehicle: str
    rho: float
    length: float
    convention: str
    values: dict[str, float]
    sources: dict[str, str]
    origin: str

    def get(self, name: str) -> float:
        """A coefficient by name; one the set does not give is an error, not a zero."""
        if name not in self.values:
            raise InputError(f"{self.origin}: coefficient {name} is not given ({_DECLARE_ZERO})")
        return self.values[name]

    def terms(self) -> list[tuple[Term, float]]:
        """Every non-added-mass term with its dimensional value."""
        parsed = [(parse_name(k), v) for k, v in self.values.items()]
        return [(t, v) for t, v in parsed if not t.is_added_mass and v != 0.0]

    def added_mass_matrix(self) -> np.ndarray:
        """M_A = -[derivatives], 6x6 in FRD about the body origin."""
        ma = np.zeros((6, 6))
        for name, value in self.values.items():
            t = parse_name(name)
            if t.is_added_mass:
                ma[t.axis, ACCELERATIONS.index(t.factors[0])] = -value
        return ma

    def primed(self) -> dict[str, float]:
        return to_primed(self.values, self.rho, self.length)

    def with_values(self, changes: dict[str, float]) -> "CoefficientSet":
        """A copy with some coefficients replaced or added."""
        for name in changes:
            parse_name(name)
        values = dict(self.values)
        values.update(changes)
        return CoefficientSet(
            self.vehicle, self.rho, self.length, self.convention, values, self.sources, self.origin
        )


def load_coefficients(path: Path) -> CoefficientSet:
    """Read a hydrodynamics TOML file (dimensional or primed) into SI values."""
    try:
        data = tomllib.loads(Path(path).read_text())
    except FileNotFoundError:
        raise InputError(f"hydrodynamic data file not found: {path}") from None
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise InputError(f"hydrodynamic data file {path} is unreadable: {exc}") from None
    meta = data.get("meta")
    if not isinstance(meta, dict):
        raise InputError(f"{path}: missing [meta] table")
    for key in ("vehicle", "rho_kg_m3", "length_m", "form", "convention"):
        if key not in meta:
            raise InputError(f"{path}: [meta] is missing '{key}'")
    rho, length = float(meta["rho_kg_m3"]), float(meta["length_m"])
    if not (rho > 0 and length > 0 and math.isfinite(rho) and math.isfinite(length)):
        raise InputError(f"{path}: rho_kg_m3 and length_m must be positive")
    form = meta["form"]
    if form not in ("dimensional", "primed"):
        raise InputError(f"{path}: [meta] form must be 'dimensional' or 'primed', got {form!r}")
    table = data.get("coefficients", {})
    values: dict[str, float] = {}
    sources: dict[str, str] = {}
    for name, entry in table.items():
        parse_name(name)
        raw = entry.get("value") if isinstance(entry, dict) else entry
        if isinstance(raw, bool) or not isinstance(raw, int | float) or not math.isfinite(raw):
            raise InputError(f"{path}: coefficient {name} must be a finite number, got {raw!r}")
        values[name] = float(raw)
        sources[name] = entry.get("source", "") if isinstance(entry, dict) else ""
    missing = [k for k in REQUIRED if k not in values]
    if missing:
        raise InputError(
            f"{path}: missing coefficient(s) {', '.join(missing)} (every coefficient of the "
            f"torpedo model must be given; {_DECLARE_ZERO})"
        )
    if form == "primed":
        values = from_primed(values, rho, length)
    return CoefficientSet(
        meta["vehicle"], rho, length, meta["convention"], values, sources, str(path)
    )

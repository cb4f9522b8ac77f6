"""Linear (Airy) surface waves: regular waves and irregular seas as sums of components.

Each component i has amplitude a_i, angular frequency w_i, wavenumber k_i from the dispersion
relation w^2 = g k tanh(k d) (d the water depth; k = w^2/g in deep water), a propagation
direction beta_i (where the wave travels toward, clockwise from north) and a phase eps_i. With
theta = k (x cos beta + y sin beta) - w t + eps the elevation is eta = a cos(theta), and at
depth z (NED, z down) the water velocity is (Dean & Dalrymple, Water Wave Mechanics, 1991,
ch. 3; Newman, Marine Hydrodynamics, 1977, sec. 6.3)

    u_h = a w cosh(k (d - z)) / sinh(k d) cos(theta) [cos beta, sin beta]
    w_down = -a w sinh(k (d - z)) / sinh(k d) sin(theta)

(deep water: both depth factors are exp(-k z)). Irregular seas draw the components from a
Pierson-Moskowitz or JONSWAP spectrum (DNV-RP-C205 (2019) sec. 3.5.5), with random phases and,
for short-crested seas, a random direction per component drawn from the cos-2s spreading
function: one direction per frequency, so the components never phase-lock. The frequencies
are jittered inside their bins (seeded), so the sea does not repeat with the bin spacing.
"""

import math
from dataclasses import dataclass

import numpy as np

from auvsim.errors import InputError, require_range
from auvsim.physics.currents import check_seed

G = 9.80665  # standard gravity, m/s^2 (the models' MuJoCo gravity is the same)
HS_RANGE_M = (0.0, 20.0)  # the WMO code's 9 ("phenomenal", over 14 m) with margin
PERIOD_RANGE_S = (0.5, 30.0)  # wind ripples to the longest swell
GAMMA_RANGE = (1.0, 7.0)  # DNV-RP-C205 sec. 3.5.5.5: 1 (= Pierson-Moskowitz) to 7
SPREADING_RANGE = (1.0, 100.0)  # cos-2s: s 1 (broad wind sea) ... 15-75 (swell)
COMPONENTS_RANGE = (1, 2000)
INFINITE_DEPTH = math.inf
# The spectrum is discretised from 0.5 to 5 peak frequencies: the Pierson-Moskowitz shape
# holds below 0.5 wp less than 1e-6 of its energy and beyond 5 wp less than 0.2 %.
BAND_PER_PEAK = (0.5, 5.0)
# WMO sea-state code: its significant-wave-height band (WMO No. 306, code table 3700), each
# mapped to the band's middle (code 9: its lower bound, 14 m).
# The opt-in cheaper sea (`update_period_s`, docs/physics.md "The sea on a coarser time
# grid"): the waves' hull quantities are evaluated exactly at 0, T/2 and T along the hull's
# path at constant velocity and angular rate and interpolated quadratically between. For one
# harmonic of encounter frequency w_e the interpolation's error is at most
# (w_e T)^3 / (72 sqrt 3) of its amplitude (max |s (s - 1/2) (s - 1)| = 1/(12 sqrt 3) on
# [0, 1], times the third derivative's w_e^3 T^3 / 6); a period is refused when that bound
# exceeds UPDATE_ERROR_LIMIT at the sea's highest significant frequency (below it lies
# SIGNIFICANT_ENERGY of the elevation variance), encountered at ENCOUNTER_SPEED_M_S (above the
# vehicles' top speed: orbital velocity and a station's speed from the turn rate included).
UPDATE_ERROR_LIMIT = 1e-2  # of the significant component's amplitude
SIGNIFICANT_ENERGY = 0.99
ENCOUNTER_SPEED_M_S = 3.0
UPDATE_PERIOD_MAX_S = 1.0  # the TOML range; the sea's own bound is tighter
WMO_HS_BANDS_M = {1: (0.0, 0.1), 2: (0.1, 0.5), 3: (0.5, 1.25), 4: (1.25, 2.5), 5: (2.5, 4.0),
                  6: (4.0, 6.0), 7: (6.0, 9.0), 8: (9.0, 14.0), 9: (14.0, 14.0)}  # fmt: skip


def wavenumber(omega: float, depth_m: float = INFINITE_DEPTH, g: float = G) -> float:
    """k solving w^2 = g k tanh(k d) (Newton from the deep-water value; converges for all
    k d because the right-hand side is increasing and concave)."""
    k = omega * omega / g
    if math.isinf(depth_m):
        return k
    # start at the larger of the deep and shallow roots: Newton then descends monotonically
    k = max(k, omega / math.sqrt(g * depth_m))
    for _ in range(100):
        t = math.tanh(k * depth_m)
        f = g * k * t - omega * omega
        df = g * t + g * k * depth_m * (1.0 - t * t)
        step = f / df
        k -= step
        if abs(step) <= 1e-15 * k:
            return k
    raise ArithmeticError(f"dispersion relation did not converge for w = {omega}, d = {depth_m}")


def interpolation_error_bound(omega_e: float, period_s: float) -> float:
    """The quadratic interpolation's largest error over one update period, as a fraction of
    a harmonic's amplitude, for encounter frequency omega_e (rad/s)."""
    return (omega_e * period_s) ** 3 / (72.0 * math.sqrt(3.0))


def significant_component(rows: np.ndarray) -> tuple[float, float]:
    """(omega, k) of the sea's highest significant frequency: the lowest component frequency
    at or below which SIGNIFICANT_ENERGY of the elevation variance (sum of a^2) lies."""
    order = np.argsort(rows[:, OMEGA], kind="stable")
    energy = np.cumsum(rows[order, AMPLITUDE] ** 2)
    i = order[min(int(np.searchsorted(energy, SIGNIFICANT_ENERGY * energy[-1])), len(order) - 1)]
    return float(rows[i, OMEGA]), float(rows[i, K])


def max_update_period(rows: np.ndarray) -> float:
    """The longest update_period_s whose interpolation bound is UPDATE_ERROR_LIMIT at the
    significant frequency encountered at ENCOUNTER_SPEED_M_S."""
    omega, k = significant_component(rows)
    omega_e = omega + k * ENCOUNTER_SPEED_M_S
    return (72.0 * math.sqrt(3.0) * UPDATE_ERROR_LIMIT) ** (1.0 / 3.0) / omega_e


def path_tolerance_m(rows: np.ndarray) -> float:
    """How far a station may stray from the predicted path before the sea is evaluated
    again: the phase error k delta at the significant wavenumber is UPDATE_ERROR_LIMIT."""
    return UPDATE_ERROR_LIMIT / significant_component(rows)[1]


def _update_period(name: str, value: float, rows: np.ndarray) -> None:
    require_range(name, value, 0.0, UPDATE_PERIOD_MAX_S, unit="s")
    if value > 0.0:
        limit = max_update_period(rows)
        require_range(name, value, 0.0, limit, unit=(
            f"s (0: every evaluation; the limit is this sea's, where the interpolation "
            f"error bound reaches {UPDATE_ERROR_LIMIT:g} of the amplitude of its highest "
            f"significant component, met at {ENCOUNTER_SPEED_M_S:g} m/s)"))  # fmt: skip


def _depth(name: str, value: float) -> float:
    if value == INFINITE_DEPTH:
        return value
    return require_range(name, value, 1.0, 11_000.0, unit="m (or inf for deep water)")


@dataclass(frozen=True)
class RegularWave:
    """One Airy wave: height H = 2 a, period, direction of travel, phase at the origin."""

    height_m: float
    period_s: float
    direction_deg: float = 0.0
    phase_deg: float = 0.0
    water_depth_m: float = INFINITE_DEPTH
    update_period_s: float = 0.0  # 0: exact at every evaluation (see UPDATE_ERROR_LIMIT)

    def __post_init__(self) -> None:
        require_range("regular wave height_m", self.height_m, *HS_RANGE_M, unit="m")
        require_range("regular wave period_s", self.period_s, *PERIOD_RANGE_S, unit="s")
        require_range("regular wave direction_deg", self.direction_deg, -360, 360, unit="deg")
        require_range("regular wave phase_deg", self.phase_deg, -360, 360, unit="deg")
        _depth("regular wave water_depth_m", self.water_depth_m)
        _update_period("regular wave update_period_s", self.update_period_s,
                       self.components_array())

    def components_array(self) -> np.ndarray:
        """The wave as one component row (see `_rows`)."""
        w = 2 * math.pi / self.period_s
        return _rows([0.5 * self.height_m], [w], [math.radians(self.direction_deg)],
                     [math.radians(self.phase_deg)], self.water_depth_m)  # fmt: skip


@dataclass(frozen=True)
class IrregularSea:
    """A sea from a spectrum: JONSWAP with peak enhancement gamma (gamma = 1 is
    Pierson-Moskowitz), significant wave height Hs and peak period Tp, travelling toward
    direction_deg; short-crested with cos-2s spreading when spreading_s is given."""

    hs_m: float
    tp_s: float
    direction_deg: float = 0.0
    gamma: float = 1.0
    spreading_s: float | None = None
    components: int = 200
    seed: int = 0
    water_depth_m: float = INFINITE_DEPTH
    update_period_s: float = 0.0  # 0: exact at every evaluation (see UPDATE_ERROR_LIMIT)

    def __post_init__(self) -> None:
        require_range("sea hs_m", self.hs_m, *HS_RANGE_M, unit="m")
        require_range("sea tp_s", self.tp_s, *PERIOD_RANGE_S, unit="s")
        require_range("sea direction_deg", self.direction_deg, -360, 360, unit="deg")
        require_range("sea gamma", self.gamma, *GAMMA_RANGE)
        if self.spreading_s is not None:
            require_range("sea spreading_s", self.spreading_s, *SPREADING_RANGE)
        if isinstance(self.components, bool) or not isinstance(self.components, int):
            raise InputError(f"sea components must be an integer, got {self.components!r}")
        require_range("sea components", self.components, *COMPONENTS_RANGE)
        check_seed("sea seed", self.seed)
        _depth("sea water_depth_m", self.water_depth_m)
        if self.update_period_s != 0.0:  # draws the components: only when asked
            _update_period("sea update_period_s", self.update_period_s, self.components_array())

    def spectrum(self, omega: np.ndarray) -> np.ndarray:
        """S(w), m^2 s/rad: DNV-RP-C205 Eqs. 3.5.5.1-3.5.5.4."""
        wp = 2 * math.pi / self.tp_s
        pm = 5.0 / 16.0 * self.hs_m**2 * wp**4 * omega**-5.0 * np.exp(-1.25 * (wp / omega) ** 4)
        sigma = np.where(omega <= wp, 0.07, 0.09)
        peak = self.gamma ** np.exp(-0.5 * ((omega - wp) / (sigma * wp)) ** 2)
        return (1.0 - 0.287 * math.log(self.gamma)) * pm * peak

    def components_array(self) -> np.ndarray:
        """The sea's components as rows (see `_rows`): seeded, reproducible."""
        rng = np.random.default_rng(self.seed)
        n, wp = self.components, 2 * math.pi / self.tp_s
        edges = np.linspace(BAND_PER_PEAK[0] * wp, BAND_PER_PEAK[1] * wp, n + 1)
        dw = np.diff(edges)
        omega = edges[:-1] + dw * rng.uniform(0.0, 1.0, n)
        amplitude = np.sqrt(2.0 * self.spectrum(omega) * dw)
        phase = rng.uniform(0.0, 2 * math.pi, n)
        beta = math.radians(self.direction_deg) + (
            np.zeros(n) if self.spreading_s is None else spread_directions(self.spreading_s, rng, n)
        )
        return _rows(amplitude, omega, beta, phase, self.water_depth_m)


def spread_directions(s: float, rng: np.random.Generator, n: int) -> np.ndarray:
    """n draws from D(b) ~ cos^(2s)(b/2) on (-pi, pi] (Longuet-Higgins et al. 1963), by
    inverting its cumulative distribution on a fine grid."""
    b = np.linspace(-math.pi, math.pi, 4001)
    cdf = np.concatenate([[0.0], np.cumsum(np.diff(b) * 0.5 * (
        np.cos(b[1:] / 2) ** (2 * s) + np.cos(b[:-1] / 2) ** (2 * s)))])  # fmt: skip
    return np.interp(rng.uniform(0.0, cdf[-1], n), cdf, b)


def pierson_moskowitz_tp(hs_m: float, g: float = G) -> float:
    """Peak period of a fully developed Pierson-Moskowitz sea of this Hs: Hs = 0.21 U^2/g and
    wp = 0.877 g/U (U the wind at 19.5 m; Pierson & Moskowitz 1964) give
    Tp = 2 pi / 0.877 sqrt(Hs / (0.21 g))."""
    return 2 * math.pi / 0.877 * math.sqrt(hs_m / (0.21 * g))


def wmo_sea(code: int, **kw: object) -> IrregularSea:
    """The sea of a WMO sea-state code (1-9): Hs the middle of the code's band, Tp that of a
    fully developed sea of that Hs; other IrregularSea fields by keyword."""
    if isinstance(code, bool) or code not in WMO_HS_BANDS_M:
        raise InputError(f"WMO sea state must be an integer in [1, 9], got {code!r}")
    hs = sum(WMO_HS_BANDS_M[code]) / 2
    tp = min(max(pierson_moskowitz_tp(hs), PERIOD_RANGE_S[0]), PERIOD_RANGE_S[1])
    return IrregularSea(hs_m=hs, tp_s=tp, **kw)


# columns of a component row, as the kernel reads them
AMPLITUDE, OMEGA, K, COS_BETA, SIN_BETA, PHASE, K_DEPTH = range(7)
WAVE_COLUMNS = 7


def _rows(amplitude, omega, beta, phase, depth_m: float) -> np.ndarray:
    """(n, 7) rows: a, w, k, cos beta, sin beta, eps, k d (inf in deep water)."""
    omega = np.asarray(omega, dtype=float)
    rows = np.empty((len(omega), WAVE_COLUMNS))
    rows[:, AMPLITUDE] = amplitude
    rows[:, OMEGA] = omega
    rows[:, K] = [wavenumber(w, depth_m) for w in omega]
    rows[:, COS_BETA] = np.cos(beta)
    rows[:, SIN_BETA] = np.sin(beta)
    rows[:, PHASE] = phase
    rows[:, K_DEPTH] = rows[:, K] * depth_m
    return rows


WAVE_KINDS = (RegularWave, IrregularSea)

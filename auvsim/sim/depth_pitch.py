"""The depth and pitch autopilot: its design on the sampled linear heave-pitch model, its speed
schedule and its stability margins (docs/physics.md, "Depth and pitch autopilot").

The autopilot (run in `auvsim.sim.simulation`) is a cascade evaluated once per control period h:
depth PI -> pitch set point, PD on pitch and pitch rate -> stern-plane command, held over the
period (zero-order hold), then slewed by the servo. While nothing saturates it is the state
feedback

    delta_cmd = kd q + kp theta - kp kz z - kp ki int(z)

on the vehicle's linear heave-pitch model (`Vehicle.pitch_model`) with the stern-plane servo
(critically damped, its stated bandwidth) in series. Everything here works on that loop sampled
at h: x = [w, q, theta, z, delta, delta_dot, int z].
"""

import math
import weakref
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from auvsim.errors import InputError, require_range
from auvsim.vehicles.vehicle import Vehicle

N_STATES = 7
_Q, _THETA, _Z, _INT = 1, 2, 3, 6  # the states the autopilot feeds back


@dataclass(frozen=True)
class DepthPitchGains:
    """Gains of the cascade (SI; errors are measured minus set point, depth positive down)."""

    depth_kp_rad_per_m: float
    depth_ki_rad_per_ms: float
    pitch_kp: float
    pitch_kd_s: float

    def feedback_row(self) -> np.ndarray:
        """K with delta_cmd = K x on the sampled loop's state."""
        k = np.zeros(N_STATES)
        k[_Q] = self.pitch_kd_s
        k[_THETA] = self.pitch_kp
        k[_Z] = -self.pitch_kp * self.depth_kp_rad_per_m
        k[_INT] = -self.pitch_kp * self.depth_ki_rad_per_ms
        return k

    def scheduled(self, design_speed_mps: float, speed_mps: float) -> "DepthPitchGains":
        """The gains at another speed, every one scaled by U0/U.

        The pitch gains: the stern planes' moment grows as U^2 and the hull's own linear
        moments (damping, the destabilising Munk moment) as U, so with kp, kd ~ 1/U the control
        moment keeps its proportion to the hydrodynamic ones. (U0/U)^2, which keeps the control
        moment itself fixed, lets the Munk moment erode the gain-reduction margin at speed
        (REMUS at 2 m/s, h = 0.25 s: 4.7 dB against 7.2 dB) and multiplies the gains by 9 at
        0.5 m/s, where the CG below the CB already gives most of the stiffness. The depth
        gains: zdot = -U theta, so theta per metre ~ 1/U keeps the depth loop's gain."""
        s = design_speed_mps / speed_mps
        return DepthPitchGains(
            depth_kp_rad_per_m=self.depth_kp_rad_per_m * s,
            depth_ki_rad_per_ms=self.depth_ki_rad_per_ms * s,
            pitch_kp=self.pitch_kp * s,
            pitch_kd_s=self.pitch_kd_s * s,
        )


@dataclass(frozen=True)
class DepthPitchDesign:
    """Closed-loop targets at the design speed (the vehicle's nominal speed), as continuous-time
    pole pairs: the pitch pair at pitch_to_pendulum times the hull's own pitch-pendulum
    frequency (`pendulum_frequency`), the depth pair depth_separation times slower."""

    pitch_to_pendulum: float = 1.25
    pitch_zeta: float = 0.7
    depth_separation: float = 4.0
    depth_zeta: float = 0.8


@dataclass(frozen=True)
class Margins:
    """Stability margins of the sampled loop broken at the stern-plane command.

    gain_up_db: how far the loop gain can rise before instability (inf: never);
    gain_down_db: how far it can fall (-inf: to zero; finite when the open loop is unstable);
    phase_deg: the smallest phase change that destabilises, at phase_crossover_rad_s;
    disk: min |1 + L|, the distance of the Nyquist curve from -1."""

    gain_up_db: float
    gain_down_db: float
    phase_deg: float
    phase_crossover_rad_s: float
    disk: float


def sampled_loop(vehicle: Vehicle, speed_mps: float, h_s: float) -> tuple[np.ndarray, np.ndarray]:
    """(Phi, Gamma) of x[k+1] = Phi x[k] + Gamma delta_cmd[k]: the pitch model with the servo
    in series, zero-order hold over h, and the autopilot's depth integral (forward Euler, as the
    autopilot sums it)."""
    require_range("control period", h_s, 0.0, None, low_open=True, unit="s")
    pm = vehicle.pitch_model(speed_mps)
    ws = vehicle.spec.stern_plane.servo_bandwidth_rad_s
    a = np.zeros((6, 6))
    b = np.zeros(6)
    a[0:4, 0:4] = pm.a
    a[0:4, 4] = pm.b
    a[4, 5] = 1.0
    a[5, 4], a[5, 5] = -ws * ws, -2.0 * ws  # critically damped position servo
    b[5] = ws * ws
    aug = np.zeros((7, 7))
    aug[0:6, 0:6] = a * h_s
    aug[0:6, 6] = b * h_s
    e = expm(aug)
    phi = np.eye(N_STATES)
    phi[0:6, 0:6] = e[0:6, 0:6]
    phi[6, _Z] = h_s
    gamma = np.zeros(N_STATES)
    gamma[0:6] = e[0:6, 6]
    return phi, gamma


def closed_loop_poles(
    vehicle: Vehicle, speed_mps: float, h_s: float, gains: DepthPitchGains
) -> np.ndarray:
    """The sampled closed loop's poles as continuous-time equivalents, log(z)/h (1/s)."""
    phi, gamma = sampled_loop(vehicle, speed_mps, h_s)
    z = np.linalg.eigvals(phi + np.outer(gamma, gains.feedback_row()))
    return np.log(z.astype(complex)) / h_s


def pendulum_frequency(vehicle: Vehicle) -> float:
    """sqrt(W z_G / J): the hull's pitch oscillation from its CG below the CB alone, J the pitch
    inertia with added mass, Iy - M_qdot, less what the heave coupling of the mass matrix takes
    (Sailfish 0.384 rad/s; 0.382 with Iy - M_qdot alone)."""
    pm = vehicle.pitch_model(1.0)  # the restoring term does not depend on speed
    stiffness = -pm.a[1, 2]  # W z_G (M^-1)_qq
    if stiffness <= 0.0:
        raise InputError(f"{vehicle.name}: the CG is not below the CB; no pitch pendulum")
    return math.sqrt(stiffness)


# design() (and _stable_at) per vehicle object, by (h_s, targets) (and speed, gains), with the
# coefficients it was made from: every run designs its holds, and the design (about 30 ms)
# would otherwise be a few percent of a 400 s run. Weak keys: a vehicle that goes also takes
# its designs.
_DESIGNS: "weakref.WeakKeyDictionary[Vehicle, dict]" = weakref.WeakKeyDictionary()


def design(vehicle: Vehicle, h_s: float, targets: DepthPitchDesign) -> DepthPitchGains:
    """`place_poles`, remembered for this vehicle object while its coefficients stay the
    same object."""
    key = (float(h_s), targets)
    known = _DESIGNS.setdefault(vehicle, {}).get(key)
    if known is not None and known[0] is vehicle.coefficients:
        return known[1]
    gains = place_poles(vehicle, h_s, targets)
    _DESIGNS[vehicle][key] = (vehicle.coefficients, gains)
    return gains


class _Infeasible(Exception):
    """The pole placement fails at this control period (why, in words)."""


def place_poles(vehicle: Vehicle, h_s: float, targets: DepthPitchDesign) -> DepthPitchGains:
    """Gains at the vehicle's nominal speed placing the two target pole pairs exactly on the
    sampled loop (servo and zero-order hold included); refused, naming control_period_s and the
    periods this vehicle's design is stable at (`stable_period_limit_s`), where it fails.

    The autopilot feeds back four states with four gains, and for one input
    det(zI - Phi - Gamma K) = det(zI - Phi) (1 - K (zI - Phi)^-1 Gamma), so each target pole z*
    gives K (z*I - Phi)^-1 Gamma = 1: two linear equations (real and imaginary parts) in
    (kd, kp, -kp kz, -kp ki). The other poles (heave, servo) fall where they fall; they are
    checked to be stable."""
    try:
        return _placed(vehicle, h_s, targets)
    except _Infeasible as exc:
        raise InputError(_period_message(vehicle, h_s, targets, str(exc))) from None


def _placed(vehicle: Vehicle, h_s: float, targets: DepthPitchDesign) -> DepthPitchGains:
    speed = vehicle.spec.nominal_speed_mps
    phi, gamma = sampled_loop(vehicle, speed, h_s)
    w_pitch = targets.pitch_to_pendulum * pendulum_frequency(vehicle)
    pairs = [
        (w_pitch, targets.pitch_zeta),
        (w_pitch / targets.depth_separation, targets.depth_zeta),
    ]
    rows, rhs = [], []
    for omega, zeta in pairs:
        s = complex(-zeta * omega, omega * math.sqrt(1.0 - zeta * zeta))
        v = np.linalg.solve(np.exp(s * h_s) * np.eye(N_STATES) - phi, gamma.astype(complex))
        row = v[[_Q, _THETA, _Z, _INT]]
        rows += [row.real, row.imag]
        rhs += [1.0, 0.0]
    kd, kp, k_z, k_int = np.linalg.solve(np.array(rows), np.array(rhs))
    if kp <= 0.0 or kd < 0.0:
        raise _Infeasible(f"the target poles need kp {kp:.3g}, kd {kd:.3g}")
    gains = DepthPitchGains(
        depth_kp_rad_per_m=float(-k_z / kp),
        depth_ki_rad_per_ms=float(-k_int / kp),
        pitch_kp=float(kp),
        pitch_kd_s=float(kd),
    )
    if np.max(closed_loop_poles(vehicle, speed, h_s, gains).real) >= 0.0:
        raise _Infeasible("the placed design leaves an unstable pole")
    return gains


# stable_period_limit_s's search: a geometric scan from SHORTEST_PERIOD_S, then bisection
SHORTEST_PERIOD_S, SCAN_POINTS, BISECTIONS = 1e-3, 32, 24


def scan_start_s(beyond_s: float) -> float:
    """Where stable_period_limit_s's scan starts: SHORTEST_PERIOD_S, or half of a shorter
    refused period."""
    return min(SHORTEST_PERIOD_S, 0.5 * beyond_s)


def stable_period_limit_s(vehicle: Vehicle, targets: DepthPitchDesign, beyond_s: float,
                          speed_mps: float | None = None) -> float:
    """The longest control period below which the design succeeds (kp > 0, kd >= 0, every
    closed-loop pole stable; with speed_mps, also every pole of the gains scheduled to that
    speed) from scan_start_s up, given a period `beyond_s` where it fails: the first failure
    on a geometric scan from scan_start_s to beyond_s (the last point, a failure), bisected
    against the last success. 0 if it fails already at the scan's start. About 50 designs
    (1.2 s of CPU here): asked only to word a refusal."""  # fmt: skip

    def works(h: float) -> bool:
        try:
            gains = _placed(vehicle, h, targets)
        except _Infeasible:
            return False
        return speed_mps is None or _stable_at(vehicle, speed_mps, h, gains)

    good, bad = 0.0, beyond_s
    for h in np.geomspace(scan_start_s(beyond_s), beyond_s, SCAN_POINTS):
        if not works(float(h)):
            bad = float(h)
            break
        good = float(h)
    if good == 0.0:
        return 0.0
    for _ in range(BISECTIONS):
        mid = 0.5 * (good + bad)
        good, bad = (mid, bad) if works(mid) else (good, mid)
    return good


def _period_message(vehicle: Vehicle, h_s: float, targets: DepthPitchDesign, why: str,
                    speed_mps: float | None = None) -> str:  # fmt: skip
    limit = stable_period_limit_s(vehicle, targets, h_s, speed_mps)
    speed = vehicle.spec.nominal_speed_mps
    at = "" if speed_mps is None else f" and scheduled to speed_mps = {speed_mps:g} m/s"
    head = (
        f"control_period_s = {h_s:g} s: {vehicle.name}'s depth and pitch hold, designed at "
        f"its nominal {speed:g} m/s{at}, cannot be made stable at this period ({why})"
    )
    if limit == 0.0:
        return f"{head}; it fails at every period down to {scan_start_s(h_s):g} s"
    # three digits, rounded down: every period in the stated range is one the design takes
    shown = float(f"{limit:.3g}")
    if shown > limit:
        shown -= 10.0 ** (math.floor(math.log10(limit)) - 2)
    where = "" if speed_mps is None else f" at {speed_mps:g} m/s"
    return f"{head}; control_period_s must be in (0, {shown:.3g}] s for this vehicle{where}"


def _stable_at(vehicle: Vehicle, speed_mps: float, h_s: float, gains: DepthPitchGains) -> bool:
    """The nominal design's gains, scheduled to speed_mps, leave every sampled pole stable
    there (the schedule keeps the loop's proportions, not its poles: at a long period and
    speed they can leave the unit circle, as the Sailfish's do at 3 s and 2.5 m/s).
    Remembered beside the designs (a run asks it in check_start and again in its holds)."""
    key = ("stable", float(speed_mps), float(h_s), gains)
    known = _DESIGNS.setdefault(vehicle, {}).get(key)
    if known is not None and known[0] is vehicle.coefficients:
        return known[1]
    scheduled = gains.scheduled(vehicle.spec.nominal_speed_mps, speed_mps)
    stable = bool(np.max(closed_loop_poles(vehicle, speed_mps, h_s, scheduled).real) < 0.0)
    _DESIGNS[vehicle][key] = (vehicle.coefficients, stable)
    return stable


def scheduled_gains(
    vehicle: Vehicle, speed_mps: float, h_s: float, targets: DepthPitchDesign,
    held: bool = True,
) -> DepthPitchGains:
    """The autopilot's gains at a speed: designed at the nominal speed, scheduled by U0/U;
    refused, naming control_period_s, speed_mps and the periods stable at this speed, where
    the scheduled loop is unstable. held=False: the speed is only where a run with a given
    thrust starts (a coast-down, a body at rest), not one the loop keeps: not checked."""
    require_range("speed_mps", speed_mps, 0.0, None, low_open=True, unit="m/s")
    gains = design(vehicle, h_s, targets)
    if held and not _stable_at(vehicle, speed_mps, h_s, gains):
        why = f"the gains scheduled to {speed_mps:g} m/s leave an unstable pole"
        if stable_period_limit_s(vehicle, targets, h_s, speed_mps) == 0.0:  # the speed's fault
            raise InputError(_speed_message(vehicle, h_s, gains, speed_mps, why))
        raise InputError(_period_message(vehicle, h_s, targets, why, speed_mps))
    return gains.scheduled(vehicle.spec.nominal_speed_mps, speed_mps)


def _speed_message(vehicle: Vehicle, h_s: float, gains: DepthPitchGains, speed_mps: float,
                   why: str) -> str:  # fmt: skip
    """speed_mps refused where no control period makes the scheduled hold stable: the speeds
    it is stable at for this period, bisected between the refused speed and the nominal one
    (stable: the design succeeded there), rounded inward to three digits."""
    nominal = vehicle.spec.nominal_speed_mps
    good, bad = nominal, speed_mps
    for _ in range(BISECTIONS):
        mid = 0.5 * (good + bad)
        good, bad = (mid, bad) if _stable_at(vehicle, mid, h_s, gains) else (good, mid)
    step = 10.0 ** (math.floor(math.log10(good)) - 2)
    side, bound = (("at least", math.ceil(good / step) * step) if speed_mps < nominal
                   else ("at most", math.floor(good / step) * step))  # fmt: skip
    return (f"speed_mps = {speed_mps:g} m/s: {vehicle.name}'s depth and pitch hold, designed "
            f"at its nominal {nominal:g} m/s and scheduled to this speed, is unstable at every "
            f"control period ({why}); speed_mps must be {side} {bound:.3g} m/s for this "
            f"vehicle at control_period_s = {h_s:g} s")


def loop_response(
    vehicle: Vehicle, speed_mps: float, h_s: float, gains: DepthPitchGains, omega: np.ndarray
) -> np.ndarray:
    """L(e^{j omega h}) = -K (zI - Phi)^-1 Gamma: the loop broken at the stern-plane command
    (closed loop 1 + L = 0)."""
    phi, gamma = sampled_loop(vehicle, speed_mps, h_s)
    return _loop(phi, gamma, gains.feedback_row(), h_s, np.asarray(omega, dtype=float))


def _loop(
    phi: np.ndarray, gamma: np.ndarray, k: np.ndarray, h_s: float, omega: np.ndarray
) -> np.ndarray:
    z = np.exp(1j * omega * h_s)
    mats = z[:, None, None] * np.eye(N_STATES)[None] - phi[None]
    rhs = np.broadcast_to(gamma.astype(complex), (len(z), N_STATES))[..., None]
    return -(np.linalg.solve(mats, rhs)[..., 0] @ k)


def _bisect(f, lo: float, hi: float) -> float:
    """A sign change of f in [lo, hi], to machine precision."""
    flo = f(lo)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        fm = f(mid)
        if (fm > 0.0) == (flo > 0.0):
            lo, flo = mid, fm
        else:
            hi = mid
    return 0.5 * (lo + hi)


def margins(
    vehicle: Vehicle, speed_mps: float, h_s: float, gains: DepthPitchGains, points: int = 20000
) -> Margins:
    """Gain, phase and disk margins from L on a log grid from 1e-5 rad/s to the Nyquist
    frequency, each crossing refined by bisection. The closed loop must be stable."""
    if np.max(closed_loop_poles(vehicle, speed_mps, h_s, gains).real) >= 0.0:
        raise InputError("margins of an unstable closed loop are not defined")
    phi, gamma = sampled_loop(vehicle, speed_mps, h_s)
    k = gains.feedback_row()
    omega = np.geomspace(1e-5, math.pi / h_s, points)
    loop = _loop(phi, gamma, k, h_s, omega)

    def at(w: float) -> complex:
        return complex(_loop(phi, gamma, k, h_s, np.array([w]))[0])

    # loop-gain factors that put a closed-loop pole on the unit circle: -1/L where L < 0
    factors = []
    for i in np.nonzero(np.sign(loop.imag[:-1]) != np.sign(loop.imag[1:]))[0]:
        value = at(_bisect(lambda x: at(x).imag, omega[i], omega[i + 1]))
        if value.real < 0.0:
            factors.append(-1.0 / value.real)
    if loop[-1].real < 0.0:  # L is real at the Nyquist frequency
        factors.append(-1.0 / loop[-1].real)
    up = min((f for f in factors if f > 1.0), default=math.inf)
    down = max((f for f in factors if f < 1.0), default=0.0)
    phase, crossover = math.inf, math.nan
    mag = np.abs(loop) - 1.0
    for i in np.nonzero(np.sign(mag[:-1]) != np.sign(mag[1:]))[0]:
        w = _bisect(lambda x: abs(at(x)) - 1.0, omega[i], omega[i + 1])
        pm = 180.0 - abs(math.degrees(np.angle(at(w))))
        if pm < phase:
            phase, crossover = pm, w
    return Margins(
        gain_up_db=20.0 * math.log10(up) if math.isfinite(up) else math.inf,
        gain_down_db=20.0 * math.log10(down) if down > 0.0 else -math.inf,
        phase_deg=phase,
        phase_crossover_rad_s=crossover,
        disk=float(np.min(np.abs(1.0 + loop))),
    )

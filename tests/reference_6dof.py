"""An independent 6-DOF integration of the vehicle in moving water, for checking the MuJoCo
coupling and the compiled layer. It shares no code with auvsim.physics or MuJoCo: its own
hydrodynamic wrench (every term of the torpedo model written out, Prestero 2001 ch. 3 and
Fossen 2021 ch. 8), its own water (uniform scheduled currents, linear shear, Lamb-Oseen eddy,
regular Airy waves: the textbook formulas, derivatives by central differences), its own rigid
body. What it takes from the vehicle is data: mass, CG, inertia, buoyancy and thrust torque
(vehicle.toml), the coefficients by name (hydrodynamics.toml) and the strip-theory stations
(x, rho A dx, (rho A + m_a) dx) the estimator computes from the hull's geometry.

Fossen's vector form about the body origin (the CB), body FRD, earth NED, unit quaternion:

    (M_RB + M_A) nudot = -C_RB(nu) nu + tau_hyd(nu_r, delta) + M_A nudot_c + m_disp R^T a(CB)
                         + tau_strip + g(eta) + tau_prop

- nu_r = [v - R^T v_w(CB); omega - R^T Omega_w]: the velocity relative to the water at the CB
  and the angular velocity relative to the water's own rotation, half its curl (a shear yaws
  the hull through it; Fossen 2021 sec. 8.4, issue #13);
- nudot_c = [-omega x R^T v_w + R^T a; 0], a = dv_w/dt + (v_w . grad) v_w the material
  acceleration (Auton, Hunt & Prud'homme 1988): the added mass acts on the relative
  acceleration, and the displaced water's pressure gradient (Froude-Krylov) gives m_disp a;
- tau_strip: the water's acceleration along the hull beyond its value at the CB, by strip
  theory (Newman 1977 sec. 7.8): a section at x feels rho A dx times its axial and
  (rho A + m_a) dx times its transverse acceleration, with moments r x F about the CB;
- waves are linear (Airy, Dean & Dalrymple 1991 ch. 3): their velocity, dv/dt and their part
  of the convective acceleration enter (a hull riding the orbit sinks without it: issue #13,
  docs/physics.md "The waves' mean pull"), their rotation is zero (irrotational), and no
  wave-current interaction. These are the model's stated assumptions (docs/physics.md), so
  the reference makes them too: what it checks is that the layer computes this model.

Integrated with scipy's solve_ivp (DOP853) at tight tolerance.
"""

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

G_WAVES = 9.80665  # standard gravity, the waves' dispersion


# -- the water --------------------------------------------------------------------------


@dataclass(frozen=True)
class Uniform:
    """A current of speed U toward direction alpha (deg, clockwise from north), vertical_up;
    changes (time, U, alpha, vertical_up) ramp over ramp_s by smoothstep 3 s^2 - 2 s^3, the
    direction turning the short way."""

    speed: float
    direction_deg: float
    vertical_up: float = 0.0
    changes: tuple = ()
    ramp_s: float = 2.0

    def values(self, t: float) -> tuple[float, float, float]:
        now = (self.speed, math.radians(self.direction_deg), self.vertical_up)
        for start, speed, direction, vertical in self.changes:
            turn = math.remainder(math.radians(direction) - now[1], 2 * math.pi)
            new = (speed, now[1] + turn, vertical)
            if t < start:
                break
            if t < start + self.ramp_s:
                s = (t - start) / self.ramp_s
                b = s * s * (3 - 2 * s)
                return tuple(x + b * (y - x) for x, y in zip(now, new, strict=True))
            now = new
        return now

    def velocity(self, points: np.ndarray, t: float) -> np.ndarray:
        speed, alpha, up = self.values(t)
        v = np.array([speed * math.cos(alpha), speed * math.sin(alpha), -up])
        return np.broadcast_to(v, points.shape).copy()


@dataclass(frozen=True)
class Shear:
    """U = speed + rate * n toward direction alpha, n the distance to starboard of the flow
    through (north, east)."""

    speed: float
    direction_deg: float
    rate: float
    north: float = 0.0
    east: float = 0.0

    def velocity(self, points: np.ndarray, t: float) -> np.ndarray:
        a = math.radians(self.direction_deg)
        along = np.array([math.cos(a), math.sin(a), 0.0])
        starboard = np.array([-math.sin(a), math.cos(a), 0.0])
        n = (points - [self.north, self.east, 0.0]) @ starboard
        return (self.speed + self.rate * n)[:, None] * along


@dataclass(frozen=True)
class Eddy:
    """Lamb-Oseen: v_theta = Gamma / (2 pi r) (1 - exp(-r^2 / r_c^2)), clockwise from above
    for Gamma > 0, centre (north, east) + drift t."""

    circulation: float
    core_radius: float
    north: float = 0.0
    east: float = 0.0
    drift_north: float = 0.0
    drift_east: float = 0.0

    def velocity(self, points: np.ndarray, t: float) -> np.ndarray:
        dn = points[:, 0] - self.north - self.drift_north * t
        de = points[:, 1] - self.east - self.drift_east * t
        r2 = dn * dn + de * de
        speed_over_r = self.circulation / (2 * math.pi * r2) * -np.expm1(-r2 / self.core_radius**2)
        # clockwise seen from above in NED: north -> east
        return np.stack([-speed_over_r * de, speed_over_r * dn, np.zeros_like(dn)], axis=1)


@dataclass(frozen=True)
class AiryWave:
    """A regular linear wave: height H, period T, travelling toward direction beta, phase
    eps at the origin, over water depth d (inf: deep). eta = H/2 cos(k x_beta - w t + eps)."""

    height: float
    period: float
    direction_deg: float = 0.0
    phase_deg: float = 0.0
    depth: float = math.inf

    @cached_property
    def k(self) -> float:
        """The wavenumber, from w^2 = g k tanh(k d)."""
        w = 2 * math.pi / self.period
        if math.isinf(self.depth):
            return w * w / G_WAVES
        return brentq(lambda k: G_WAVES * k * math.tanh(k * self.depth) - w * w, 1e-9, 1e3,
                      xtol=1e-15, rtol=1e-15)  # fmt: skip

    def velocity(self, points: np.ndarray, t: float) -> np.ndarray:
        w, k, a = 2 * math.pi / self.period, self.k, self.height / 2
        b = math.radians(self.direction_deg)
        x_b = points[:, 0] * math.cos(b) + points[:, 1] * math.sin(b)
        theta = k * x_b - w * t + math.radians(self.phase_deg)
        z = points[:, 2]  # depth below the mean surface
        if math.isinf(self.depth):
            horizontal = vertical = np.exp(-k * z)
        else:
            horizontal = np.cosh(k * (self.depth - z)) / math.sinh(k * self.depth)
            vertical = np.sinh(k * (self.depth - z)) / math.sinh(k * self.depth)
        u = a * w * horizontal * np.cos(theta)
        # z down: the surface rises (eta grows) where the water moves up, w_down < 0
        return np.stack([u * math.cos(b), u * math.sin(b), -a * w * vertical * np.sin(theta)],
                        axis=1)  # fmt: skip


WAVES = (AiryWave,)
H_SPACE, H_TIME = 1e-3, 1e-4  # central-difference steps, m and s


class Water:
    """The sum of its parts at many points at once: velocity, the currents' gradient by
    central differences (exact for a linear field), dv/dt by central differences in time and
    the material acceleration."""

    def __init__(self, *parts):
        self.currents = [p for p in parts if not isinstance(p, WAVES)]
        self.waves = [p for p in parts if isinstance(p, WAVES)]

    @staticmethod
    def _sum(parts, points: np.ndarray, t: float) -> np.ndarray:
        out = np.zeros_like(points)
        for p in parts:
            out += p.velocity(points, t)
        return out

    def sample(self, points: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(v, G, Dv/Dt) at n points: v (n, 3) of everything; G[n, i, j] = d v_i / d x_j of
        the currents; Dv/Dt = dv/dt + (v . grad) v, everything's."""
        n = len(points)
        steps = np.concatenate([np.zeros((1, 3)), H_SPACE * np.eye(3), -H_SPACE * np.eye(3)])
        shifted = (points[None, :, :] + steps[:, None, :]).reshape(-1, 3)
        currents = self._sum(self.currents, shifted, t).reshape(7, n, 3)
        grad = np.stack([(currents[1 + j] - currents[4 + j]) / (2 * H_SPACE) for j in range(3)],
                        axis=2)  # fmt: skip
        everything = self.currents + self.waves
        dvdt = (self._sum(everything, points, t + H_TIME)
                - self._sum(everything, points, t - H_TIME)) / (2 * H_TIME)  # fmt: skip
        waves = self._sum(self.waves, shifted, t).reshape(7, n, 3)
        wave_grad = np.stack([(waves[1 + j] - waves[4 + j]) / (2 * H_SPACE) for j in range(3)],
                             axis=2)  # fmt: skip
        v = currents[0] + waves[0]
        return v, grad, dvdt + np.einsum("nij,nj->ni", grad + wave_grad, v)

    def velocity(self, points: np.ndarray, t: float) -> np.ndarray:
        return self._sum(self.currents + self.waves, points, t)


def half_curl(g: np.ndarray) -> np.ndarray:
    """The rotation rate of water with velocity gradient g (3, 3)."""
    return 0.5 * np.array([g[2, 1] - g[1, 2], g[0, 2] - g[2, 0], g[1, 0] - g[0, 1]])


# -- the hull -----------------------------------------------------------------------------

# Every term of the torpedo model, axis by axis (Prestero 2001 sec. 3.5-3.8; the fin terms
# u^2 delta; Sailfish's K_up, the fins' linear roll damping): name -> its velocity factors.
TERMS = {
    "X": {"X_u|u|": "u|u|", "X_wq": "wq", "X_qq": "qq", "X_vr": "vr", "X_rr": "rr"},
    "Y": {"Y_v|v|": "v|v|", "Y_r|r|": "r|r|", "Y_uv": "uv", "Y_ur": "ur", "Y_wp": "wp",
          "Y_pq": "pq", "Y_uudr": "uudr"},
    "Z": {"Z_w|w|": "w|w|", "Z_q|q|": "q|q|", "Z_uw": "uw", "Z_uq": "uq", "Z_vp": "vp",
          "Z_rp": "rp", "Z_uuds": "uuds"},
    "K": {"K_p|p|": "p|p|", "K_up": "up"},
    "M": {"M_w|w|": "w|w|", "M_q|q|": "q|q|", "M_uw": "uw", "M_uq": "uq", "M_vp": "vp",
          "M_rp": "rp", "M_uuds": "uuds"},
    "N": {"N_v|v|": "v|v|", "N_r|r|": "r|r|", "N_uv": "uv", "N_ur": "ur", "N_wp": "wp",
          "N_pq": "pq", "N_uudr": "uudr"},
}  # fmt: skip
ADDED_MASS = {"X_udot": (0, 0), "Y_vdot": (1, 1), "Y_rdot": (1, 5), "Z_wdot": (2, 2),
              "Z_qdot": (2, 4), "K_pdot": (3, 3), "M_wdot": (4, 2), "M_qdot": (4, 4),
              "N_vdot": (5, 1), "N_rdot": (5, 5)}  # fmt: skip


class Hull:
    """The coefficients by name, checked to be exactly the terms this file writes out."""

    def __init__(self, values: dict[str, float]):
        known = {n for axis in TERMS.values() for n in axis} | set(ADDED_MASS)
        unknown = sorted(set(values) - known)
        if unknown:
            raise ValueError(f"the reference does not model the terms {unknown}")
        self.c = {n: values.get(n, 0.0) for n in known}
        self.added_mass = np.zeros((6, 6))
        for name, (i, j) in ADDED_MASS.items():
            self.added_mass[i, j] = -self.c[name]

    def wrench(self, nu_r: np.ndarray, rudder: float, stern: float) -> np.ndarray:
        u, v, w, p, q, r = nu_r
        c = self.c
        x = (c["X_u|u|"] * u * abs(u) + c["X_wq"] * w * q + c["X_qq"] * q * q
             + c["X_vr"] * v * r + c["X_rr"] * r * r)
        y = (c["Y_v|v|"] * v * abs(v) + c["Y_r|r|"] * r * abs(r) + c["Y_uv"] * u * v
             + c["Y_ur"] * u * r + c["Y_wp"] * w * p + c["Y_pq"] * p * q
             + c["Y_uudr"] * u * u * rudder)
        z = (c["Z_w|w|"] * w * abs(w) + c["Z_q|q|"] * q * abs(q) + c["Z_uw"] * u * w
             + c["Z_uq"] * u * q + c["Z_vp"] * v * p + c["Z_rp"] * r * p
             + c["Z_uuds"] * u * u * stern)
        k = c["K_p|p|"] * p * abs(p) + c["K_up"] * u * p
        m = (c["M_w|w|"] * w * abs(w) + c["M_q|q|"] * q * abs(q) + c["M_uw"] * u * w
             + c["M_uq"] * u * q + c["M_vp"] * v * p + c["M_rp"] * r * p
             + c["M_uuds"] * u * u * stern)
        n = (c["N_v|v|"] * v * abs(v) + c["N_r|r|"] * r * abs(r) + c["N_uv"] * u * v
             + c["N_ur"] * u * r + c["N_wp"] * w * p + c["N_pq"] * p * q
             + c["N_uudr"] * u * u * rudder)  # fmt: skip
        return np.array([x, y, z, k, m, n])


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b of 3-vectors (numpy's cross costs 50 us a call, the reference calls it often)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])  # fmt: skip


def skew(a: np.ndarray) -> np.ndarray:
    return np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])


def quat_to_rot(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


class Reference:
    def __init__(self, vehicle, water: Water | None = None, gravity: float = 9.81):
        spec = vehicle.spec
        mass, rg = spec.mass_kg, np.array(spec.cg_from_cb_m)
        self.m, self.rg = mass, rg
        s = skew(rg)
        self.io = np.diag(spec.inertia_kg_m2) - mass * s @ s  # about the CB (parallel axes)
        m_rb = np.zeros((6, 6))
        m_rb[:3, :3] = mass * np.eye(3)
        m_rb[:3, 3:] = -mass * s
        m_rb[3:, :3] = mass * s
        m_rb[3:, 3:] = self.io
        self.hull = Hull(vehicle.coefficients.values)
        self.ma = self.hull.added_mass
        self.minv = np.linalg.inv(m_rb + self.ma)
        self.weight = mass * gravity
        self.buoyancy = spec.buoyancy_n
        self.m_disp = self.buoyancy / gravity
        self.water = water if water is not None else Water()
        stations = vehicle.stations()
        self.x_stations = stations[:, 0]
        self.axial, self.transverse = stations[:, 1], stations[:, 2]
        self.torque_per_thrust = spec.torque_per_thrust_m

    def strip(self, rot: np.ndarray, acc: np.ndarray) -> np.ndarray:
        """The sections' inertial forces from the water's acceleration acc (n, 3, NED) at the
        stations beyond its value acc_cb at the CB."""
        extra = acc @ rot  # body components
        forces = np.stack([self.axial * extra[:, 0], self.transverse * extra[:, 1],
                           self.transverse * extra[:, 2]], axis=1)  # fmt: skip
        # moments about the CB: (x, 0, 0) x F = (0, -x F_z, x F_y)
        x = self.x_stations
        moments = [0.0, -(x * forces[:, 2]).sum(), (x * forces[:, 1]).sum()]
        return np.concatenate([forces.sum(0), moments])

    def rhs(self, t, x, rudder, stern, thrust):
        position, q, nu = x[:3], x[3:7], x[7:13]
        rot = quat_to_rot(q)
        v, w = nu[:3], nu[3:]
        # the CB, then the stations along the body's x axis
        points = np.vstack([position, position + np.outer(self.x_stations, rot[:, 0])])
        v_water, grad, acc = self.water.sample(points, t)
        nu_c = rot.T @ v_water[0]
        nu_r = np.concatenate([v - nu_c, w - rot.T @ half_curl(grad[0])])
        tau = self.hull.wrench(nu_r, rudder(t), stern(t))
        nudot_c = np.concatenate([-cross(w, nu_c) + rot.T @ acc[0], np.zeros(3)])
        tau = tau + self.ma @ nudot_c + self.strip(rot, acc[1:] - acc[0])
        tau[:3] += self.m_disp * rot.T @ acc[0]
        c_rb = np.zeros(6)
        c_rb[:3] = self.m * cross(w, v) + self.m * cross(w, cross(w, self.rg))
        c_rb[3:] = self.m * cross(self.rg, cross(w, v)) + cross(w, self.io @ w)
        fg = rot.T @ np.array([0.0, 0.0, self.weight])
        fb = rot.T @ np.array([0.0, 0.0, -self.buoyancy])
        g = np.concatenate([fg + fb, cross(self.rg, fg)])
        th = thrust(t)
        prop = np.array([th, 0.0, 0.0, self.torque_per_thrust * th, 0.0, 0.0])
        nudot = self.minv @ (tau - c_rb + g + prop)
        omega = np.array(
            [
                [0, -w[0], -w[1], -w[2]],
                [w[0], 0, w[2], -w[1]],
                [w[1], -w[2], 0, w[0]],
                [w[2], w[1], -w[0], 0],
            ]
        )
        return np.concatenate([rot @ v, 0.5 * omega @ q, nudot])

    def integrate(self, t_eval, x0, rudder, stern, thrust, rtol=1e-10, atol=1e-10, max_step=0.01):
        return solve_ivp(
            self.rhs,
            (t_eval[0], t_eval[-1]),
            x0,
            method="DOP853",
            t_eval=t_eval,
            args=(rudder, stern, thrust),
            rtol=rtol,
            atol=atol,
            max_step=max_step,
        )

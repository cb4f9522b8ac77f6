"""Vehicles: their data files, the compiled MuJoCo model and the linear yaw and pitch models.

A vehicle is a folder in models/ with vehicle.toml (mass, control surfaces, propeller),
geometry.toml (hull and fins), hydrodynamics.toml (coefficients) and the MJCF generated from
them. The compiled MuJoCo model is the one source of mass and inertia for every consumer.
"""

import copy
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from scipy.optimize import brentq

from auvsim.errors import InputError, require_range
from auvsim.physics.coefficients import CoefficientSet, load_coefficients
from auvsim.vehicles.catalog import DEFAULT_VEHICLE, available_vehicles, models_root
from auvsim.vehicles.estimation import hull_stations
from auvsim.vehicles.geometry import load_geometry
from auvsim.vehicles.provenance import check_generated, mjcf_path

HULL_BODY = "hull"
# top_speed_mps's search: no vehicle of this simulator is faster (the speed hold's and the
# scenarios' own bound is 20 m/s)
TOP_SPEED_SEARCH_MPS = 1000.0
DEFAULT_RGBA = (0.9, 0.7, 0.1, 1.0)  # hull colour in videos when vehicle.toml gives none


@dataclass(frozen=True)
class SurfaceSpec:
    """A servo-driven control surface pair (rudder or stern plane)."""

    limit_rad: float
    rate_rad_s: float
    servo_bandwidth_rad_s: float
    moving_mass_kg: float


@dataclass(frozen=True)
class VehicleSpec:
    name: str
    description: str
    nominal_speed_mps: float
    mass_kg: float
    inertia_kg_m2: tuple[float, float, float]
    cg_from_cb_m: tuple[float, float, float]
    buoyancy_n: float
    rudder: SurfaceSpec
    stern_plane: SurfaceSpec
    max_thrust_n: float
    torque_per_thrust_m: float
    rgba: tuple[float, float, float, float]


def _table(data: dict, path: Path, name: str) -> dict:
    value = data.get(name)
    if not isinstance(value, dict):
        raise InputError(f"{path}: missing [{name}] table")
    return value


def _number(table: dict, path: Path, section: str, key: str, low=None, high=None, **kw) -> float:
    if key not in table:
        raise InputError(f"{path}: [{section}] is missing '{key}'")
    return require_range(f"{path.name} [{section}] {key}", table[key], low, high, **kw)


def _vector(table: dict, path: Path, section: str, key: str, n: int) -> tuple[float, ...]:
    value = table.get(key)
    if not isinstance(value, list) or len(value) != n:
        raise InputError(f"{path}: [{section}] {key} must be a list of {n} numbers")
    return tuple(require_range(f"{path.name} [{section}] {key}", v) for v in value)


def _rgba(table: dict, path: Path) -> tuple[float, ...]:
    if "rgba" not in table:
        return DEFAULT_RGBA
    rgba = _vector(table, path, "vehicle", "rgba", 4)
    return tuple(require_range(f"{path.name} [vehicle] rgba", c, 0.0, 1.0) for c in rgba)


def _surface(data: dict, path: Path, section: str) -> SurfaceSpec:
    t = _table(data, path, section)
    return SurfaceSpec(
        limit_rad=math.radians(_number(t, path, section, "limit_deg", 0, 90, low_open=True)),
        rate_rad_s=math.radians(_number(t, path, section, "rate_deg_s", 0, None, low_open=True)),
        servo_bandwidth_rad_s=_number(
            t, path, section, "servo_bandwidth_rad_s", 0, 200, low_open=True
        ),
        moving_mass_kg=_number(t, path, section, "moving_mass_kg", 0, None, low_open=True),
    )


def load_vehicle_spec(path: Path) -> VehicleSpec:
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise InputError(f"vehicle file not found: {path}") from None
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise InputError(f"vehicle file {path} is unreadable: {exc}") from None
    v, m, p = (_table(data, path, s) for s in ("vehicle", "mass", "propeller"))
    inertia = _vector(m, path, "mass", "inertia_kg_m2", 3)
    if min(inertia) <= 0:
        raise InputError(f"{path}: [mass] inertia_kg_m2 must be positive")
    return VehicleSpec(
        name=str(v.get("name", path.parent.name)),
        description=str(v.get("description", "")),
        nominal_speed_mps=_number(v, path, "vehicle", "nominal_speed_mps", 0, 20, low_open=True),
        mass_kg=_number(m, path, "mass", "mass_kg", 0, None, low_open=True),
        inertia_kg_m2=inertia,
        cg_from_cb_m=_vector(m, path, "mass", "cg_from_cb_m", 3),
        buoyancy_n=_number(m, path, "mass", "buoyancy_N", 0, None),
        rudder=_surface(data, path, "rudder"),
        stern_plane=_surface(data, path, "stern_plane"),
        max_thrust_n=_number(p, path, "propeller", "max_thrust_N", 0, None, low_open=True),
        torque_per_thrust_m=_number(p, path, "propeller", "torque_per_thrust_m"),
        rgba=_rgba(v, path),
    )


@dataclass(frozen=True)
class YawModel:
    """Linear sway-yaw model at speed U: r/delta = (K1 s + K0) / (B2 s^2 + B1 s + B0)."""

    speed_mps: float
    b2: float
    b1: float
    b0: float
    k1: float
    k0: float

    @property
    def poles(self) -> np.ndarray:
        return np.roots([self.b2, self.b1, self.b0])

    @property
    def straight_line_stable(self) -> bool:
        return bool(self.b2 > 0 and self.b1 > 0 and self.b0 > 0)

    @property
    def steady_turn_rate_per_rudder(self) -> float:
        """Steady yaw rate per unit rudder angle (rad/s per rad = deg/s per deg)."""
        return self.k0 / self.b0


@dataclass(frozen=True, eq=False)
class PitchModel:
    """Linear heave-pitch model at speed U about straight and level flight.

    x = [w, q, theta, z] (heave speed through the water, pitch rate, pitch, depth; FRD/NED,
    SI), input the actual stern-plane angle: xdot = a x + b delta_s.
    """

    speed_mps: float
    a: np.ndarray  # 4 x 4
    b: np.ndarray  # 4

    @property
    def poles(self) -> np.ndarray:
        """The heave-pitch poles (depth adds a pure integrator at 0)."""
        return np.linalg.eigvals(self.a[:3, :3])

    @property
    def stable(self) -> bool:
        """Whether the heave-pitch motion with fixed stern planes decays."""
        return bool(np.all(self.poles.real < 0))


class Vehicle:
    """A vehicle's data and its compiled MuJoCo model."""

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        self.spec = load_vehicle_spec(self.folder / "vehicle.toml")
        check_generated(self.folder)  # before the coefficients: an estimated set is generated
        self.coefficients: CoefficientSet = load_coefficients(self.folder / "hydrodynamics.toml")
        self.mjcf_path = mjcf_path(self.folder)
        self._model: mujoco.MjModel | None = None
        self._check_nominal_speed()

    def _check_nominal_speed(self) -> None:
        """A nominal speed the full thrust cannot hold is the vehicle file's fault, said at
        load, not as a speed_mps refusal of a run that gave none (an attacker's find)."""
        try:
            top = self.top_speed_mps()
        except InputError:  # no axial drag to balance the thrust: only a run that holds says
            return
        nominal = self.spec.nominal_speed_mps
        if nominal > top:
            raise InputError(
                f"{self.folder / 'vehicle.toml'}: [vehicle] nominal_speed_mps {nominal:g} m/s "
                f"is above this vehicle's top speed, {top:.6g} m/s (its max_thrust_N "
                f"{self.spec.max_thrust_n:g} N against its axial drag): it must be in "
                f"(0, {top:.6g}] m/s"
            )

    @property
    def name(self) -> str:
        return self.spec.name

    def with_coefficients(self, coefficients: CoefficientSet) -> "Vehicle":
        """The same vehicle (data, MJCF, name) with other hydrodynamic coefficients: a plant
        that differs from the model a controller was designed for."""
        other = copy.copy(self)
        other.coefficients = coefficients
        return other

    def stations(self) -> np.ndarray:
        """The hull's strip-theory stations (estimation.hull_stations) at the coefficients'
        water density."""
        hull, fins = load_geometry(self.folder / "geometry.toml")
        return hull_stations(hull, fins, self.coefficients.rho)

    @property
    def hull_radius_m(self) -> float:
        """The hull's largest radius (half its diameter; the fins reach further, the hull's
        own envelope does not)."""
        hull, _ = load_geometry(self.folder / "geometry.toml")
        return hull.diameter_m / 2.0

    @property
    def hull_envelope_m(self) -> tuple[float, float, float]:
        """(nose x, tail x, radius) of the hull about the CB (FRD, m): a cylinder of the hull's
        largest radius between its ends bounds it (the fins not included)."""
        hull, _ = load_geometry(self.folder / "geometry.toml")
        return hull.nose_x_m, hull.tail_x_m, hull.diameter_m / 2.0

    def compile(self) -> mujoco.MjModel:
        """A fresh MjModel of this vehicle (each simulation gets its own)."""
        try:
            return mujoco.MjModel.from_xml_path(str(self.mjcf_path))
        except (ValueError, OSError) as exc:
            raise InputError(f"model file {self.mjcf_path} cannot be loaded: {exc}") from None

    @property
    def model(self) -> mujoco.MjModel:
        """A shared compiled model, read only: for mass properties and the like."""
        if self._model is None:
            self._model = self.compile()
        return self._model

    def mass_properties(self) -> tuple[float, np.ndarray, np.ndarray]:
        """Total mass, CG (FRD from the body origin) and inertia about the CG (FRD axes)."""
        m = self.model
        d = mujoco.MjData(m)
        mujoco.mj_forward(m, d)
        root = m.body(HULL_BODY).id
        bodies = [b for b in range(m.nbody) if _is_in_subtree(m, b, root)]
        mass = float(sum(m.body_mass[b] for b in bodies))
        origin = d.xpos[root]
        com = sum(m.body_mass[b] * (d.xipos[b] - origin) for b in bodies) / mass
        inertia = np.zeros((3, 3))
        for b in bodies:
            rot = d.ximat[b].reshape(3, 3)
            offset = d.xipos[b] - origin - com
            inertia += rot @ np.diag(m.body_inertia[b]) @ rot.T
            inertia += m.body_mass[b] * (offset @ offset * np.eye(3) - np.outer(offset, offset))
        s = np.diag([1.0, -1.0, -1.0])  # MuJoCo body FLU -> FRD
        return mass, s @ com, s @ inertia @ s

    def top_speed_mps(self) -> float:
        """The surge speed through the water (m/s) at which the propeller's full thrust
        (vehicle.toml max_thrust_N, the thrust actuator's ctrlrange) equals the hydrodynamic
        axial force of straight and level flight with the fins at zero, nu_r = (u, 0, 0, 0,
        0, 0): there every factor but u and |u| vanishes (sv and sw are 0 at 0), so the force
        is the sum of the X terms in u alone (X_u|u| u^2 for the shipped sets, whose top
        speed is then sqrt(T / -X_u|u|)), solved with brentq. Computed from these
        coefficients each call: a plant with other coefficients has its own."""
        thrust = self.spec.max_thrust_n
        surge = [(len(t.factors), value) for t, value in self.coefficients.terms()
                 if t.axis == 0 and set(t.factors) <= {"u", "|u|"}]  # fmt: skip

        def surplus(u: float) -> float:  # thrust minus drag (N), u >= 0
            return thrust + sum(value * u**n for n, value in surge)

        high = self.spec.nominal_speed_mps
        while surplus(high) > 0.0:
            high *= 2.0
            if high > TOP_SPEED_SEARCH_MPS:
                raise InputError(
                    f"vehicle {self.name}: its axial drag does not reach its max_thrust_N "
                    f"{thrust:g} N below {TOP_SPEED_SEARCH_MPS:g} m/s (check X_u|u| in "
                    f"{self.folder / 'hydrodynamics.toml'})"
                )
        return float(brentq(surplus, 0.0, high, xtol=1e-12, rtol=1e-12))

    def check_speed(self, speed_mps: float, name: str = "speed_mps") -> float:
        """speed_mps (through the water), refused unless the vehicle can hold it:
        0 < speed <= top_speed_mps (no margin: at the top speed the hold has no thrust left
        for a disturbance, docs/physics.md)."""
        top = self.top_speed_mps()
        return require_range(name, speed_mps, 0.0, top, low_open=True, unit=(
            f"m/s: the {self.name}'s top speed, where its full thrust "
            f"{self.spec.max_thrust_n:g} N equals its axial drag"))  # fmt: skip

    def yaw_model(self, speed_mps: float) -> YawModel:
        """Linear sway-yaw model (equations.md section 5, with Y_rdot and N_vdot kept)."""
        require_range("speed_mps", speed_mps, 0.0, None, low_open=True, unit="m/s")
        c = self.coefficients
        mass, cg, inertia = self.mass_properties()
        u = speed_mps
        iz = inertia[2, 2] + mass * (cg[0] ** 2 + cg[1] ** 2)  # about the body origin
        m11, m12 = mass - c.get("Y_vdot"), mass * cg[0] - c.get("Y_rdot")
        m21, m22 = mass * cg[0] - c.get("N_vdot"), iz - c.get("N_rdot")
        a11, a12 = c.get("Y_uv") * u, c.get("Y_ur") * u - mass * u
        a21, a22 = c.get("N_uv") * u, c.get("N_ur") * u - mass * cg[0] * u
        b1, b2 = c.get("Y_uudr") * u * u, c.get("N_uudr") * u * u
        return YawModel(
            speed_mps=float(u),
            b2=float(m11 * m22 - m12 * m21),
            b1=float(-(m11 * a22 + m22 * a11 - m12 * a21 - m21 * a12)),
            b0=float(a11 * a22 - a12 * a21),
            k1=float(m11 * b2 - m21 * b1),
            k0=float(a21 * b1 - a11 * b2),
        )

    def pitch_model(self, speed_mps: float) -> PitchModel:
        """Linear heave-pitch model, the vertical-plane counterpart of yaw_model.

        (m - Z_wdot) wdot - (m x_G + Z_qdot) qdot = Z_uw U w + (Z_uq + m) U q + Z_uuds U^2 ds
        -(m x_G + M_wdot) wdot + (Iy - M_qdot) qdot
            = M_uw U w + (M_uq - m x_G) U q - W z_G theta + M_uuds U^2 ds
        thetadot = q, zdot = w - U theta (Iy about the body origin, the CB). Buoyancy acts at
        the CB, so only the weight W at the CG makes a pitch moment: -W z_G sin(theta).
        """
        require_range("speed_mps", speed_mps, 0.0, None, low_open=True, unit="m/s")
        c = self.coefficients
        mass, cg, inertia = self.mass_properties()
        u = speed_mps
        weight = -mass * float(self.model.opt.gravity[2])
        iy = inertia[1, 1] + mass * (cg[0] ** 2 + cg[2] ** 2)  # about the body origin
        m_mat = np.array(
            [
                [mass - c.get("Z_wdot"), -mass * cg[0] - c.get("Z_qdot")],
                [-mass * cg[0] - c.get("M_wdot"), iy - c.get("M_qdot")],
            ]
        )
        forces = np.array(  # columns w, q, theta
            [
                [c.get("Z_uw") * u, (c.get("Z_uq") + mass) * u, 0.0],
                [c.get("M_uw") * u, (c.get("M_uq") - mass * cg[0]) * u, -weight * cg[2]],
            ]
        )
        fin = np.array([c.get("Z_uuds"), c.get("M_uuds")]) * u * u
        a = np.zeros((4, 4))
        a[0:2, 0:3] = np.linalg.solve(m_mat, forces)
        a[2, 1] = 1.0
        a[3, 0], a[3, 2] = 1.0, -u
        b = np.zeros(4)
        b[0:2] = np.linalg.solve(m_mat, fin)
        return PitchModel(speed_mps=float(u), a=a, b=b)


def _is_in_subtree(m: mujoco.MjModel, body: int, root: int) -> bool:
    while body > 0:
        if body == root:
            return True
        body = m.body_parentid[body]
    return False


def load_vehicle(name_or_folder: str | Path = DEFAULT_VEHICLE) -> Vehicle:
    """A vehicle by name (one of `available_vehicles()`) or by the path of its folder."""
    candidate = Path(name_or_folder)
    names = available_vehicles()
    if candidate.is_dir() and (candidate / "vehicle.toml").is_file():
        return Vehicle(candidate)
    if candidate.is_dir() and str(name_or_folder) not in names:
        raise InputError(f"vehicle folder {candidate} has no vehicle.toml (docs/vehicles.md)")
    if str(name_or_folder) not in names:
        raise InputError(f"unknown vehicle {name_or_folder!r}; available: {', '.join(names)}")
    return Vehicle(models_root() / str(name_or_folder))

"""Generate each vehicle's MJCF from its data files (vehicle.toml and geometry.toml).

    python -m auvsim.vehicles.build_models          # rewrite every models/<name>/<name>.xml
                                                    # (and hydrodynamics.toml where estimated)
    python -m auvsim.vehicles.build_models --check  # exit 1 if a checked-in file is stale
    python -m auvsim.vehicles.build_models --vehicle-dir PATH [--check]   # one folder only
                                                    # (a copied vehicle; docs/vehicles.md)

The hull is a convex mesh of revolution sampled from the Myring profile, with its origin at
the centre of buoyancy; the CG sits below it. The rudder (upper and lower blades) and the stern
planes (port and starboard blades) are bodies on hinges driven by position servos; the hull's
own inertial is chosen so that hull plus moving fins have exactly the vehicle's total mass, CG
and inertia. MuJoCo's fluid model is off: the hydrodynamic layer supplies all water forces.
"""

import argparse
import json
import math
import sys
import tomllib
from pathlib import Path

import mujoco
import numpy as np
from dm_control import mjcf

from auvsim.errors import InputError, require_range
from auvsim.vehicles.estimation import COEFFICIENT_KEYS, UNITS, coefficient_parts
from auvsim.vehicles.geometry import FinGeometry, HullGeometry, load_geometry
from auvsim.vehicles.provenance import (
    HYDRODYNAMICS_FILE,
    generated_paths,
    inputs_digest,
    regenerate_command,
    stamped,
)
from auvsim.vehicles.vehicle import (
    HULL_BODY,
    VehicleSpec,
    available_vehicles,
    load_vehicle_spec,
    models_root,
)

S3 = np.diag([1.0, -1.0, -1.0])
RING_POINTS = 24
STATIONS = 48
FIN_THICKNESS_M_PER_CHORD = 0.1


def _hull_mesh_vertices(hull: HullGeometry) -> np.ndarray:
    """Rings of the profile, nose to tail (x forward from the CB, MuJoCo body frame)."""
    xs, radii = hull.profile_points(STATIONS)
    angles = np.linspace(0.0, 2.0 * math.pi, RING_POINTS, endpoint=False)
    rings = []
    for x, r in zip(xs, radii, strict=True):
        radius = max(r, 1e-4)  # a point at the nose tip would make a degenerate ring
        rings.append(
            np.column_stack(
                [np.full(RING_POINTS, x), radius * np.cos(angles), radius * np.sin(angles)]
            )
        )
    return np.vstack(rings)


def _add_surface(
    parent, name: str, fins: FinGeometry, hull: HullGeometry, spec_surface, vertical: bool, rgba
):
    """A pair of blades on one hinge at the fin post. The blades are mass-balanced (hinge at
    mid-chord, the pair's CG on the hinge axis), so neither gravity nor the hull's acceleration
    loads the servo."""
    root_r = hull.radius(fins.post_x_m)
    chord, span = fins.chord_m, fins.span_m
    body = parent.add("body", name=name, pos=[fins.post_x_m, 0.0, 0.0])
    # Positive angle: rudder trailing edge to port (Y > 0, N < 0); stern-plane trailing edge
    # down (Z < 0, M < 0), Prestero's convention. In MuJoCo's FLU body frame these are
    # rotations about -z and -y.
    axis = [0.0, 0.0, -1.0] if vertical else [0.0, -1.0, 0.0]
    limit = spec_surface.limit_rad
    body.add(
        "joint",
        name=name,
        type="hinge",
        axis=axis,
        range=[-limit, limit],
        limited="true",
        armature=1e-3,
        damping=0.0,
    )
    half = [chord / 2, FIN_THICKNESS_M_PER_CHORD * chord / 2, span / 2]
    for side in (1.0, -1.0):
        offset = side * (root_r + span / 2)
        pos = [0.0, 0.0, offset] if vertical else [0.0, offset, 0.0]
        size = half if vertical else [half[0], half[2], half[1]]
        body.add(
            "geom",
            type="box",
            size=size,
            pos=pos,
            mass=spec_surface.moving_mass_kg / 2,
            rgba=rgba,
            contype=0,
            conaffinity=0,
            group=1,
        )
    return body


def _servo(root, name: str, surface) -> None:
    limit = surface.limit_rad
    root.actuator.add(
        "position",
        name=f"{name}_servo",
        joint=name,
        kp=1.0,
        dampratio=1.0,
        ctrlrange=[-limit, limit],
        ctrllimited="true",
    )


def _tune_servos(root: mjcf.RootElement, spec: VehicleSpec) -> None:
    """kp = hinge inertia (blades + armature, from the compiled model) * bandwidth^2; MuJoCo's
    dampratio = 1 then makes each servo critically damped."""
    model = mujoco.MjModel.from_xml_string(root.to_xml_string())
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    for name, surface in (("rudder", spec.rudder), ("stern_plane", spec.stern_plane)):
        dof = model.jnt_dofadr[model.joint(name).id]
        kp = full[dof, dof] * surface.servo_bandwidth_rad_s**2
        root.find("actuator", f"{name}_servo").kp = kp


def build_mjcf(spec: VehicleSpec, hull: HullGeometry, fins: FinGeometry) -> mjcf.RootElement:
    root = mjcf.RootElement(model=spec.name)
    root.compiler.angle = "radian"
    root.option.timestep = 0.01
    root.option.integrator = "implicitfast"
    root.option.density = 0.0
    root.option.viscosity = 0.0
    root.option.gravity = [0.0, 0.0, -9.81]
    root.visual.headlight.ambient = [0.4, 0.4, 0.4]
    root.asset.add("mesh", name="hull", vertex=_hull_mesh_vertices(hull).reshape(-1))
    hull_body = root.worldbody.add("body", name=HULL_BODY, pos=[0.0, 0.0, 0.0])
    hull_body.add("freejoint", name="hull_free")
    hull_body.add(
        "geom",
        name="hull",
        type="mesh",
        mesh="hull",
        rgba=list(spec.rgba),
        contype=0,
        conaffinity=0,
        mass=0.0,
        group=1,
    )
    fin_rgba = [0.15, 0.15, 0.15, 1.0]
    _add_surface(hull_body, "rudder", fins, hull, spec.rudder, True, fin_rgba)
    _add_surface(hull_body, "stern_plane", fins, hull, spec.stern_plane, False, fin_rgba)
    tail_x = hull.tail_x_m
    hull_body.add("site", name="imu", pos=[0.0, 0.0, 0.0], size=[0.01])
    hull_body.add("site", name="propeller", pos=[tail_x, 0.0, 0.0], size=[0.01])
    hull_body.add("site", name="cg", pos=list(S3 @ np.array(spec.cg_from_cb_m)), size=[0.01])
    _servo(root, "rudder", spec.rudder)
    _servo(root, "stern_plane", spec.stern_plane)
    root.actuator.add(
        "motor",
        name="thrust",
        site="propeller",
        gear=[1.0, 0.0, 0.0, spec.torque_per_thrust_m, 0.0, 0.0],
        ctrlrange=[0.0, spec.max_thrust_n],
        ctrllimited="true",
    )
    root.sensor.add("framequat", name="attitude", objtype="site", objname="imu")
    root.sensor.add("gyro", name="gyro", site="imu")
    root.sensor.add("velocimeter", name="velocity", site="imu")
    _set_hull_inertial(root, hull_body, spec)
    _tune_servos(root, spec)
    return root


def _set_hull_inertial(root: mjcf.RootElement, hull_body, spec: VehicleSpec) -> None:
    """Hull inertial = vehicle totals minus the moving fins' share (about the vehicle CG)."""
    hull_body.add("inertial", pos=[0, 0, 0], mass=1.0, diaginertia=[1.0, 1.0, 1.0])
    model = mujoco.MjModel.from_xml_string(root.to_xml_string())
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    cg = S3 @ np.array(spec.cg_from_cb_m)
    fin_mass, fin_moment, fin_inertia = 0.0, np.zeros(3), np.zeros((3, 3))
    hull_id = model.body(HULL_BODY).id
    for b in range(model.nbody):
        if model.body_parentid[b] != hull_id or b == hull_id:
            continue
        mb, rot = model.body_mass[b], data.ximat[b].reshape(3, 3)
        offset = data.xipos[b] - cg
        fin_mass += mb
        fin_moment += mb * (data.xipos[b])
        fin_inertia += rot @ np.diag(model.body_inertia[b]) @ rot.T
        fin_inertia += mb * (offset @ offset * np.eye(3) - np.outer(offset, offset))
    hull_mass = spec.mass_kg - fin_mass
    if hull_mass <= 0:
        raise InputError(
            f"{spec.name}: [rudder] and [stern_plane] moving_mass_kg ({fin_mass:g} kg together) "
            f"must be less than [mass] mass_kg ({spec.mass_kg:g} kg)"
        )
    hull_com = (spec.mass_kg * cg - fin_moment) / hull_mass
    d = hull_com - cg
    target = np.diag(spec.inertia_kg_m2)  # FRD and FLU diagonals are the same
    hull_inertia = target - fin_inertia - hull_mass * (d @ d * np.eye(3) - np.outer(d, d))
    if np.any(np.linalg.eigvalsh(hull_inertia) <= 0):
        raise InputError(
            f"{spec.name}: [mass] inertia_kg_m2 {list(spec.inertia_kg_m2)} is too small for the "
            "moving fins' share of it (their moving_mass_kg at the fin post)"
        )
    inertial = hull_body.inertial
    inertial.pos = list(hull_com)
    inertial.mass = hull_mass
    inertial.diaginertia = None
    i = hull_inertia
    inertial.fullinertia = [i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]]


def generate(folder: Path) -> str:
    spec = load_vehicle_spec(folder / "vehicle.toml")
    hull, fins = load_geometry(folder / "geometry.toml")
    return build_mjcf(spec, hull, fins).to_xml_string(precision=12)


def estimated_hydrodynamics(folder: Path) -> str:
    """hydrodynamics.toml text of a vehicle whose coefficients are estimated from its geometry
    ([hydrodynamics] source = "estimated" in vehicle.toml)."""
    path = folder / "vehicle.toml"
    table = tomllib.loads(path.read_text())["hydrodynamics"]
    if "rho_kg_m3" not in table:
        raise InputError(f"{path}: [hydrodynamics] is missing 'rho_kg_m3' (kg/m^3)")
    rho = require_range(f"{path.name} [hydrodynamics] rho_kg_m3", table["rho_kg_m3"], 0.0, None,
                        low_open=True, unit="kg/m^3")  # fmt: skip
    hull, fins = load_geometry(folder / "geometry.toml")
    parts = coefficient_parts(hull, fins, rho)
    name = load_vehicle_spec(path).name
    lines = [
        f"# {json.dumps(name)}: hydrodynamic coefficients ESTIMATED from geometry.toml by",
        "# auvsim.vehicles.estimation (Prestero 2001's methods; docs/estimation.md).",
        "# Generated by `python -m auvsim.vehicles.build_models`; do not edit by hand. Dimensional",
        "# SI, body axes FRD, origin at the centre of buoyancy; Prestero's convention (added-mass",
        "# Coriolis, Munk and fin parts lumped into the combined coefficients).",
        "",
        "[meta]",
        f"vehicle = {json.dumps(name)}",  # JSON's string escapes are TOML's basic string's
        'form = "dimensional"',
        f"rho_kg_m3 = {rho!r}",
        f"length_m = {hull.length_m!r}",
        'convention = "prestero2001: added-mass Coriolis/Munk and fin parts lumped into the '
        'combined coefficients"',
        "",
        "[coefficients]",
    ]
    for key in COEFFICIENT_KEYS:
        split = ", ".join(f"{part} {value:.6g}" for part, value in parts[key].items() if value)
        value = sum(parts[key].values())
        source = f"estimated: {split}" if split else "estimated"
        lines.append(
            f'"{key}" = {{ value = {value!r}, unit = "{UNITS[key]}", source = "{source}" }}'
        )
    return "\n".join(lines) + "\n"


def generated_files(folder: Path) -> dict[Path, str]:
    """Every file generated for one vehicle folder, with its content, stamped with the digest
    of its inputs (auvsim.vehicles.provenance)."""
    inputs = inputs_digest(folder)
    files = {}
    for path in generated_paths(folder):
        estimated = path.name == HYDRODYNAMICS_FILE
        body = estimated_hydrodynamics(folder) if estimated else generate(folder)
        files[path] = stamped(path, inputs, body)
    return files


def write_generated(folders: list[Path]) -> list[Path]:
    """Generate every folder's files, and only then write them: bad data writes nothing."""
    files = {path: text for folder in folders for path, text in generated_files(folder).items()}
    for path, text in files.items():
        path.write_text(text)
    return list(files)


def stale_files(folders: list[Path]) -> list[Path]:
    """Generated files that differ from what the generator makes now (also after a change of
    the generator's code, which the load-time stamp cannot see)."""
    return [
        path
        for folder in folders
        for path, text in generated_files(folder).items()
        if not path.is_file() or path.read_text() != text
    ]


def _folders(vehicle_dir: Path | None) -> tuple[list[Path], str]:
    """The folders to work on and the command that regenerates them."""
    if vehicle_dir is None:
        names = available_vehicles()
        return [models_root() / n for n in names], "python -m auvsim.vehicles.build_models"
    if not (vehicle_dir / "vehicle.toml").is_file():
        raise InputError(f"--vehicle-dir {vehicle_dir}: not a vehicle folder (no vehicle.toml)")
    return [vehicle_dir], regenerate_command(vehicle_dir)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="fail if a file is stale")
    parser.add_argument(
        "--vehicle-dir", type=Path, help="only this vehicle folder (default: every shipped one)"
    )
    args = parser.parse_args(argv)
    try:
        folders, command = _folders(args.vehicle_dir)
        if not args.check:
            for path in write_generated(folders):
                print(f"wrote {path}")
            return 0
        stale = stale_files(folders)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if stale:
        print(f"stale generated files: {', '.join(map(str, stale))} (run {command})")
        return 1
    return 0

if __name__ == "__main__":
    sys.exit(main())

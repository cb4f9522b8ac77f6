"""Test helpers: vehicle variants built in a temporary folder from modified data files, and a
scenario whose layer needs the Python callback."""

import dataclasses
import shutil
import tomllib
from pathlib import Path

import numpy as np

from auvsim.experiments.scenarios import Scenario, load_scenario
from auvsim.physics.currents import CurrentSpec, GaussMarkov
from auvsim.vehicles.build_models import write_generated
from auvsim.vehicles.vehicle import Vehicle, models_root


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int | float):
        return repr(float(v))
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(v)


def dump_toml(data: dict) -> str:
    lines = []
    for section, table in data.items():
        lines.append(f"[{section}]")
        for key, value in table.items():
            lines.append(f'"{key}" = {_toml_value(value)}')
        lines.append("")
    return "\n".join(lines)


def vehicle_variant(
    tmp_path: Path,
    base: str = "remus100",
    vehicle_changes: dict[str, dict] | None = None,
    coefficients: dict[str, float] | None = None,
) -> Vehicle:
    """A copy of a shipped vehicle with some vehicle.toml fields and/or the whole coefficient
    table replaced; its generated files are made afresh."""
    folder = tmp_path / base
    shutil.copytree(models_root() / base, folder)
    if vehicle_changes:
        data = tomllib.loads((folder / "vehicle.toml").read_text())
        for section, fields in vehicle_changes.items():
            data[section].update(fields)
        (folder / "vehicle.toml").write_text(dump_toml(data))
    if coefficients is not None:
        data = tomllib.loads((folder / "hydrodynamics.toml").read_text())
        data["coefficients"] = {k: {"value": v} for k, v in coefficients.items()}
        (folder / "hydrodynamics.toml").write_text(dump_toml(data))
    write_generated([folder])
    return Vehicle(folder)


def diagonal_added_mass_only(vehicle: Vehicle) -> dict[str, float]:
    """The vehicle's diagonal added-mass coefficients, every other required one zero."""
    from auvsim.physics.coefficients import REQUIRED

    c = vehicle.coefficients
    table = {k: 0.0 for k in REQUIRED}
    for k in ("X_udot", "Y_vdot", "Z_wdot", "K_pdot", "M_qdot", "N_rdot"):
        table[k] = c.get(k)
    return table


def heading_error_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return (np.asarray(a) - np.asarray(b) + 180.0) % 360.0 - 180.0


def python_water(name: str) -> Scenario:
    """The shipped scenario in a Gauss-Markov current: drawn block by block in Python, so its
    layer needs the Python callback (every other water and the wave yaw moment are
    compiled)."""
    gm = GaussMarkov(speed_sigma_mps=0.05, direction_sigma_deg=5.0, tau_s=60.0)
    current = CurrentSpec(0.2, 45.0, gauss_markov=gm)
    return dataclasses.replace(load_scenario(name), current=current)

"""The generated MJCF: up to date, the vehicle's mass data, no MuJoCo fluid model, packaged."""

import math
import os
import shutil
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import mujoco
import numpy as np
import pytest

from auvsim.vehicles import build_models
from auvsim.vehicles.vehicle import available_vehicles, load_vehicle, models_root

ROOT = Path(__file__).resolve().parents[1]


def spec_of(name: str) -> dict:
    return tomllib.loads((models_root() / name / "vehicle.toml").read_text())


def test_checked_in_mjcf_is_the_regenerated_one(capsys):
    assert build_models.main(["--check"]) == 0, capsys.readouterr().out


def test_check_detects_a_stale_file(tmp_path, monkeypatch, capsys):
    root = tmp_path / "models"
    shutil.copytree(models_root() / "remus100", root / "remus100")
    xml = root / "remus100" / "remus100.xml"
    xml.write_text(xml.read_text().replace("remus100", "remus100 ", 1))
    monkeypatch.setattr(build_models, "models_root", lambda: root)
    monkeypatch.setattr(build_models, "available_vehicles", lambda: ["remus100"])
    assert build_models.main(["--check"]) == 1
    out = capsys.readouterr().out
    assert "stale" in out and "remus100.xml" in out, out


@pytest.mark.parametrize("name", available_vehicles())
def test_mass_cg_and_inertia_equal_the_vehicle_file(name):
    data = spec_of(name)["mass"]
    mass, cg, inertia = load_vehicle(name).mass_properties()
    assert mass == pytest.approx(data["mass_kg"], rel=1e-9)
    np.testing.assert_allclose(cg, data["cg_from_cb_m"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(inertia, np.diag(data["inertia_kg_m2"]), rtol=0, atol=1e-9)


@pytest.mark.parametrize("name", available_vehicles())
def test_mujoco_fluid_model_is_off_and_surface_ranges(name):
    vehicle = load_vehicle(name)
    m = vehicle.model
    assert m.opt.density == 0.0 and m.opt.viscosity == 0.0
    np.testing.assert_array_equal(m.opt.wind, 0.0)
    assert np.all(m.geom_fluid[:, 0] == 0.0)  # no geom uses the ellipsoid fluid model
    spec = spec_of(name)
    for joint, section in (("rudder", "rudder"), ("stern_plane", "stern_plane")):
        limit = math.radians(spec[section]["limit_deg"])
        j = m.joint(joint).id
        assert m.jnt_limited[j] == 1
        np.testing.assert_allclose(m.jnt_range[j], [-limit, limit], rtol=1e-12)
        servo = m.actuator(f"{joint}_servo").id
        np.testing.assert_allclose(m.actuator_ctrlrange[servo], [-limit, limit], rtol=1e-12)
    assert m.body("hull").id == 1 and m.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE


def test_a_plain_wheel_carries_the_models_and_finds_them(tmp_path):
    """Build a wheel from a copy of the source tree (so no build/ or egg-info lands in the
    repository), check its file list, and import the vehicles from the unpacked wheel."""
    src = tmp_path / "src"
    shutil.copytree(
        ROOT,
        src,
        ignore=shutil.ignore_patterns(
            ".venv",
            ".git",
            "__pycache__",
            "build",
            "dist",
            "*.egg-info",
            "renders",
            ".*cache",
            ".hypothesis",
            ".benchmarks",
            "*.mp4",
        ),
    )
    pip = Path(sys.executable).with_name("pip")
    proc = subprocess.run(
        [str(pip), "wheel", "--no-deps", "-q", "-w", str(tmp_path / "dist"), str(src)],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    if proc.returncode != 0 and "No matching distribution" in proc.stdout + proc.stderr:
        pytest.skip("no index to fetch the build backend from")
    assert proc.returncode == 0, proc.stderr[-3000:]
    (wheel,) = (tmp_path / "dist").glob("auvsim-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    for vehicle in available_vehicles():
        for f in (f"{vehicle}.xml", "vehicle.toml", "hydrodynamics.toml", "geometry.toml"):
            assert f"auvsim/models/{vehicle}/{f}" in names, f
    assert "auvsim/models/remus100/remus100.xml" in names
    assert "auvsim/cli.py" in names and "controllers/__init__.py" in names
    # unpacked on its own (ahead of the editable install on sys.path), it finds its models
    unpacked = tmp_path / "site"
    zipfile.ZipFile(wheel).extractall(unpacked)
    code = (
        "import auvsim, auvsim.vehicles.vehicle as v; print(auvsim.__file__); "
        "print(v.models_root()); print(v.available_vehicles()); "
        "print(v.load_vehicle('remus100').compile().nbody)"
    )
    env = {**os.environ, "PYTHONPATH": str(unpacked)}
    run = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
        timeout=120,
        check=False,
    )
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    assert lines[0].startswith(str(unpacked))
    assert lines[1] == str(unpacked / "auvsim" / "models")
    assert "remus100" in lines[2]
    assert (
        int(lines[3])
        == mujoco.MjModel.from_xml_path(str(models_root() / "remus100" / "remus100.xml")).nbody
    )

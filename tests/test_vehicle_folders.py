"""A vehicle folder's generated files belong to its vehicle.toml and geometry.toml: a copied,
edited and regenerated folder is the vehicle its data say; a stale, hand-edited or misnamed one
is refused with the command that fixes it (docs/vehicles.md)."""

import json
import shlex
import shutil
import subprocess
import sys

import mujoco
import pytest

from auvsim.cli import main as cli_main
from auvsim.errors import InputError
from auvsim.vehicles import build_models
from auvsim.vehicles.vehicle import load_vehicle, models_root

G = 9.81
NEW_MASS_KG = 275.0


def copy_of(tmp_path, name: str, base: str = "sailfish"):
    folder = tmp_path / name
    shutil.copytree(models_root() / base, folder)
    return folder


def edit(path, old: str, new: str) -> None:
    """Replace one line's text as a user would in an editor (comments stay)."""
    text = path.read_text()
    assert text.count(old) == 1, old
    path.write_text(text.replace(old, new))


def heavier(folder) -> None:
    """The documented edit: a new mass, with buoyancy kept neutral (B = m g)."""
    toml = folder / "vehicle.toml"
    edit(toml, "mass_kg = 260.0", f"mass_kg = {NEW_MASS_KG!r}")
    edit(toml, "buoyancy_N = 2550.6", f"buoyancy_N = {NEW_MASS_KG * G!r}")


def refusal(folder) -> str:
    with pytest.raises(InputError) as err:
        load_vehicle(folder)
    return str(err.value)


def run_printed_command(message: str) -> None:
    """Run the command the refusal names, as printed, with this interpreter as `python`."""
    command = shlex.split(message.split("Regenerate with: ", 1)[1])
    assert command[0] == "python"
    proc = subprocess.run(
        [sys.executable, *command[1:]], capture_output=True, text=True, timeout=300, check=False
    )
    assert proc.returncode == 0, proc.stderr


def test_a_copy_under_a_new_name_edited_and_regenerated_has_the_new_mass(tmp_path, capsys):
    folder = copy_of(tmp_path, "heavyfish")
    edit(folder / "vehicle.toml", 'name = "sailfish"', 'name = "heavyfish"')
    heavier(folder)
    message = refusal(folder)
    assert "heavyfish.xml is missing (sailfish.xml there is named for another folder)" in message
    assert f"--vehicle-dir {folder.resolve()}" in message
    run_printed_command(message)
    vehicle = load_vehicle(folder)
    assert vehicle.name == "heavyfish"
    model = vehicle.compile()
    assert float(sum(model.body_mass)) == pytest.approx(NEW_MASS_KG, rel=1e-12)
    assert mujoco.mj_getTotalmass(model) == pytest.approx(NEW_MASS_KG, rel=1e-12)
    assert cli_main(["vehicle", str(folder), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["mass_kg"] == pytest.approx(NEW_MASS_KG, rel=1e-12)
    assert report["weight_N"] == pytest.approx(report["buoyancy_N"], rel=1e-12)  # neutral


def test_a_stale_copy_is_refused_with_the_command_and_build_models_check_agrees(tmp_path, capsys):
    folder = copy_of(tmp_path, "sailfish")
    heavier(folder)
    message = refusal(folder)
    # sailfish's coefficients are estimated: hydrodynamics.toml is generated, and stale, too
    assert "sailfish.xml is stale" in message and "hydrodynamics.toml is stale" in message
    assert message.endswith(
        f"Regenerate with: python -m auvsim.vehicles.build_models --vehicle-dir {folder.resolve()}"
    )
    assert build_models.main(["--check", "--vehicle-dir", str(folder)]) == 1
    assert "--vehicle-dir" in capsys.readouterr().out
    assert build_models.main(["--vehicle-dir", str(folder)]) == 0
    assert build_models.main(["--check", "--vehicle-dir", str(folder)]) == 0
    assert load_vehicle(folder).mass_properties()[0] == pytest.approx(NEW_MASS_KG, rel=1e-12)


def test_given_coefficients_are_an_input_only_the_mjcf_goes_stale(tmp_path):
    folder = copy_of(tmp_path, "remus100", base="remus100")
    edit(folder / "geometry.toml", "span_m = 0.0857", "span_m = 0.09")
    message = refusal(folder)
    assert "remus100.xml is stale" in message and "hydrodynamics.toml" not in message


def test_editing_comments_or_layout_changes_nothing(tmp_path):
    folder = copy_of(tmp_path, "sailfish")
    edit(folder / "vehicle.toml", "mass_kg = 260.0", "mass_kg   =   260.0   # checked")
    edit(folder / "geometry.toml", "[fins]", "# a note\n[fins]")
    assert load_vehicle(folder).mass_properties()[0] == pytest.approx(260.0, rel=1e-12)


@pytest.mark.parametrize("file", ["sailfish.xml", "hydrodynamics.toml"])
def test_a_hand_edited_generated_file_is_refused(tmp_path, file):
    folder = copy_of(tmp_path, "sailfish")
    text = (folder / file).read_text()
    first, _, body = text.partition("\n")
    (folder / file).write_text(f"{first}\n{body.replace('0', '1', 1)}")
    message = refusal(folder)
    assert f"{file} was edited by hand" in message and "--vehicle-dir" in message


def test_a_generated_file_without_its_stamp_is_refused(tmp_path):
    folder = copy_of(tmp_path, "sailfish")
    xml = folder / "sailfish.xml"
    xml.write_text(xml.read_text().partition("\n")[2])
    assert "sailfish.xml has no build_models stamp" in refusal(folder)


def test_an_unknown_hydrodynamics_source_is_named(tmp_path):
    folder = copy_of(tmp_path, "sailfish")
    edit(folder / "vehicle.toml", 'source = "estimated"', 'source = "estimate"')
    message = refusal(folder)
    assert "[hydrodynamics] source must be one of estimated, given" in message
    assert "'estimate'" in message


def test_build_models_refuses_a_folder_that_is_no_vehicle_and_writes_nothing(tmp_path, capsys):
    empty = tmp_path / "empty"
    empty.mkdir()
    assert build_models.main(["--vehicle-dir", str(empty)]) == 2
    assert "not a vehicle folder (no vehicle.toml)" in capsys.readouterr().err
    assert list(empty.iterdir()) == []


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("rho_kg_m3 = 1030.0", "rho_kg_m3 = -1.0", "rho_kg_m3 must be in (0, inf] kg/m^3"),
        # hydrodynamics.toml (written first) is fine, the MJCF fails: still nothing is written
        ("moving_mass_kg = 1.0", "moving_mass_kg = 300.0", "must be less than [mass] mass_kg"),
    ],
)
def test_build_models_writes_nothing_when_the_data_are_bad(tmp_path, capsys, old, new, message):
    folder = copy_of(tmp_path, "sailfish")
    toml = folder / "vehicle.toml"
    toml.write_text(toml.read_text().replace(old, new, 1))
    before = {p.name: p.read_text() for p in folder.iterdir()}
    assert build_models.main(["--vehicle-dir", str(folder)]) == 2
    assert message in capsys.readouterr().err
    assert {p.name: p.read_text() for p in folder.iterdir()} == before


@pytest.mark.parametrize(
    ("rgba", "message"),
    [("[0.9, 0.35, 0.1, 1.5]", r"rgba must be in \[0, 1\], got 1.5"),
     ("[0.9, 0.35, 0.1]", "rgba must be a list of 4 numbers")],
)  # fmt: skip
def test_a_bad_colour_is_named(tmp_path, rgba, message):
    folder = copy_of(tmp_path, "sailfish")
    edit(folder / "vehicle.toml", "rgba = [0.9, 0.35, 0.1, 1.0]", f"rgba = {rgba}")
    with pytest.raises(InputError, match=message):
        load_vehicle(folder)


def test_a_folder_without_vehicle_toml_is_named(tmp_path):
    with pytest.raises(InputError, match=r"has no vehicle\.toml"):
        load_vehicle(tmp_path)


def test_a_vehicle_name_with_quotes_and_newlines_stays_readable(tmp_path):
    import tomllib

    from auvsim.vehicles.build_models import estimated_hydrodynamics

    folder = tmp_path / "odd"
    shutil.copytree(models_root() / "sailfish", folder)
    name = 'my "boat" \\ \n two'
    spec = (folder / "vehicle.toml").read_text()
    (folder / "vehicle.toml").write_text(
        spec.replace('name = "sailfish"', f"name = {json.dumps(name)}")
    )
    assert tomllib.loads(estimated_hydrodynamics(folder))["meta"]["vehicle"] == name

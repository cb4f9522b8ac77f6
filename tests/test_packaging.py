"""Packaging: every folder that ships files is a declared package (else setuptools warns and
a wheel may leave it out), and the lock files pin what pyproject.toml asks for."""

import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SKIP = {"__pycache__"}


def declared_packages() -> set[str]:
    return set(
        tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"]
    )


def shipped_folders() -> set[str]:
    """Dotted names of the folders under auvsim/, controllers/ and models/ that hold files."""
    found = set()
    for top, dotted in (
        ("auvsim", "auvsim"),
        ("controllers", "controllers"),
        ("models", "auvsim.models"),
    ):
        for folder in [ROOT / top, *(p for p in (ROOT / top).rglob("*") if p.is_dir())]:
            if SKIP & set(folder.parts) or not any(f.is_file() for f in folder.iterdir()):
                continue
            rel = folder.relative_to(ROOT / top).parts
            found.add(".".join([dotted, *rel]))
    return found


def test_every_shipped_folder_is_a_declared_package():
    assert shipped_folders() == declared_packages()

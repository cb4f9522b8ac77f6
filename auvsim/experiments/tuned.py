"""The tuned controller parameters shipped with the package (written by `auvsim tune`)."""

import tomllib
from importlib import resources
from pathlib import Path

TUNED_FILE = "tuned_parameters.toml"


def tuned_file() -> Path:
    return Path(str(resources.files("auvsim"))) / "data" / TUNED_FILE


def load_tuned(path: Path | None = None) -> dict:
    path = path or tuned_file()
    if not path.is_file():
        return {}
    return tomllib.loads(path.read_text())


def tuned_parameters(
    vehicle: str, controller: str, profile: str = "simulation"
) -> dict[str, float]:
    """Tuned parameters for a vehicle, tuning profile and controller; empty (the controller's
    defaults) if none are shipped."""
    return dict(load_tuned().get(vehicle, {}).get(profile, {}).get(controller, {}))

"""Which vehicles there are: the installed models folder and its vehicle folders (cheap: no
MuJoCo, so the command line can list them without loading a physics engine)."""

from importlib import resources
from pathlib import Path

DEFAULT_VEHICLE = "sailfish"  # the paper's vehicle


def models_root() -> Path:
    """The installed models folder (the repository's top-level models/)."""
    return Path(str(resources.files("auvsim.models")))


def available_vehicles() -> list[str]:
    root = models_root()
    return sorted(p.name for p in root.iterdir() if (p / "vehicle.toml").is_file())

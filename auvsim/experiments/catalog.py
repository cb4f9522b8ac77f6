"""Which scenarios are shipped (cheap: no MuJoCo, so the command line lists them fast)."""

from importlib import resources
from pathlib import Path


def scenario_folder() -> Path:
    return Path(str(resources.files("auvsim"))) / "data" / "scenarios"


def shipped_scenarios() -> list[str]:
    return sorted(p.stem for p in scenario_folder().glob("*.toml"))

"""The tuned controller parameters shipped with the package (written by `auvsim tune`), or
those of the file AUVSIM_TUNED_FILE names (a retune tried before `--install`)."""

import os
import tomllib
from importlib import resources
from pathlib import Path

from auvsim.errors import InputError

TUNED_FILE = "tuned_parameters.toml"
TUNED_FILE_VARIABLE = "AUVSIM_TUNED_FILE"
# the scenario each tuning profile is tuned on (auvsim.experiments.tuning)
PROFILE_SCENARIOS = {"simulation": "tuning", "lake": "tuning_lake"}
# the shipped file's last parse, keyed on its path and stat: every run_scenario asks for its
# parameters, and parsing the TOML each time cost 5-15 ms a run (a few % of a 400 s run)
_last_parse: dict[tuple, dict] = {}


def tuned_file() -> Path:
    """The package's own file (what `auvsim tune --install` writes)."""
    return Path(str(resources.files("auvsim"))) / "data" / TUNED_FILE


def parameters_file() -> Path:
    """The file the runs read: AUVSIM_TUNED_FILE's if set (it must be a file: a typo would
    otherwise run every controller on its defaults), else the package's own."""
    given = os.environ.get(TUNED_FILE_VARIABLE)
    if not given:
        return tuned_file()
    path = Path(given).expanduser().absolute()
    if not path.is_file():
        raise InputError(f"{TUNED_FILE_VARIABLE} must name a tuned-parameters file (as "
                         f"`auvsim tune --out` writes), got {given!r}: no such file")  # fmt: skip
    return path


def load_tuned(path: Path | None = None) -> dict:
    path = path or parameters_file()
    if not path.is_file():
        return {}
    return tomllib.loads(path.read_text())


def tuned_parameters(
    vehicle: str, controller: str, profile: str = "simulation"
) -> dict[str, float]:
    """Tuned parameters for a vehicle, tuning profile and controller; empty (the controller's
    defaults) if none are shipped."""
    path = parameters_file()
    try:
        st = path.stat()
    except FileNotFoundError:
        return {}
    key = (str(path), st.st_ino, st.st_mtime_ns, st.st_size)  # a rewritten file is read anew
    tuned = _last_parse.get(key)
    if tuned is None:
        tuned = load_tuned(path)
        _last_parse.clear()
        _last_parse[key] = tuned
    return dict(tuned.get(vehicle, {}).get(profile, {}).get(controller, {}))

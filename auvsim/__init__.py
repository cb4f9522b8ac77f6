"""auvsim: a MuJoCo simulator of torpedo AUVs and their heading control."""

import os
import tempfile
from pathlib import Path

# Off-screen rendering needs the GL backend chosen before MuJoCo or dm_control is imported;
# EGL works on a CPU through Mesa. Users may still set MUJOCO_GL=osmesa themselves.
os.environ.setdefault("MUJOCO_GL", "egl")

__version__ = "0.1.0"


def _numba_cache_dir() -> str:
    """Where numba keeps the compiled physics kernels: the user's cache folder, else a
    temporary one. Numba's own default (beside the installed sources, then the home folder)
    fails outright on a read-only install with no writable home."""
    home_cache = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    for base in (home_cache, tempfile.gettempdir()):
        folder = Path(base) / f"auvsim-{__version__}" / "numba"
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError:
            continue
        if os.access(folder, os.W_OK | os.X_OK):
            return str(folder)
    return ""  # numba then compiles every run, uncached


# Read by numba when it is first imported, so it is set here, before any auvsim module loads it.
os.environ.setdefault("NUMBA_CACHE_DIR", _numba_cache_dir())

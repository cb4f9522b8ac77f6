"""auvsim: a MuJoCo simulator of torpedo AUVs and their heading control."""

import hashlib
import os
import tempfile
from pathlib import Path

# Off-screen rendering needs the GL backend chosen before MuJoCo or dm_control is imported;
# EGL works on a CPU through Mesa. Users may still set MUJOCO_GL=osmesa themselves.
os.environ.setdefault("MUJOCO_GL", "egl")
# One OpenBLAS thread: the simulator's linear algebra is on matrices of 7 x 7 at most, and each
# call woke OpenBLAS's worker threads, which then spin for about 0.1 s: 0.19 s of CPU a 400 s
# run (20 % of it; a batch's other worker loses it), for nothing. Read by numpy when it is
# first imported, so set here, before any auvsim module imports numpy (a process that imported
# numpy before auvsim keeps its own setting), and inherited by the batch's worker processes.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

__version__ = "0.1.0"


# The folders whose modules hold compiled kernels that call each other's (numba inlines them)
KERNEL_PACKAGES = ("physics", "sim", "envs")


def _kernel_sources_digest(root: Path | None = None) -> str:
    """A digest of the kernels' sources. Numba checks a cached function against its own
    file's time stamp only: a kernel whose callee in another file changed (hold_step in
    state_kernel.py, called from stepping.py) would load stale, so the cache is kept per
    digest. About 5 ms at start-up."""
    root = root or Path(__file__).parent
    digest = hashlib.sha256()
    for package in KERNEL_PACKAGES:
        for path in sorted((root / package).rglob("*.py")):
            digest.update(path.relative_to(root).as_posix().encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def _numba_cache_dir() -> str:
    """Where numba keeps the compiled physics kernels: the user's cache folder, else a
    temporary one, one folder per version of the kernels' sources. Numba's own default
    (beside the installed sources, then the home folder) fails outright on a read-only
    install with no writable home."""
    home_cache = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    kernels = _kernel_sources_digest()
    for base in (home_cache, tempfile.gettempdir()):
        folder = Path(base) / f"auvsim-{__version__}" / f"numba-{kernels}"
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError:
            continue
        if os.access(folder, os.W_OK | os.X_OK):
            return str(folder)
    return ""  # numba then compiles every run, uncached


# Read by numba when it is first imported, so it is set here, before any auvsim module loads it.
os.environ.setdefault("NUMBA_CACHE_DIR", _numba_cache_dir())

# A kernel every run compiles: the compiled passive callback, which every layer's install
# builds or loads once a process (the layer's evaluation is inlined into it, so apply_layer
# has no cache file of its own unless the Python callback ran), by numba's cache file name
FIRST_COMPILED = "layer_kernel.build_passive.locals.passive-*.nbi"


# The layer's evaluation as the Python callback calls it (a Gauss-Markov current, a Python
# disturbance): compiled apart from the compiled callback, the first time such a run comes
PYTHON_CALLBACK_COMPILED = "layer_kernel.apply_layer-*.nbi"


def kernels_cached(pattern: str = FIRST_COMPILED) -> bool:
    """Whether numba's cache holds this installation's layer kernel already (or the kernel
    of another cache file name pattern); if not, the next simulation compiles the kernels
    first (about a minute, more on a busy machine). Numba
    keeps each source folder's cache in a subfolder of NUMBA_CACHE_DIR named after that
    folder's path (so another checkout of the same sources has its own: only this one's is
    looked at), or, with NUMBA_CACHE_DIR empty, in __pycache__ beside the sources."""
    from numba.core.caching import _CacheLocator  # numba's own naming of that subfolder

    physics = Path(__file__).parent / "physics"
    folder = os.environ.get("NUMBA_CACHE_DIR", "")
    if folder:
        where = Path(folder) / _CacheLocator.get_suitable_cache_subpath(
            str(physics / "layer_kernel.py"))  # fmt: skip
    else:
        where = physics / "__pycache__"
    return any(where.glob(pattern))

"""The OpenGL backend of off-screen rendering: this process's, else EGL or OSMesa in a subprocess.

MuJoCo picks its GL backend from MUJOCO_GL when it is first imported (auvsim/__init__.py sets
egl unless the user chose one), and it cannot switch in a running process. So when the
backend of this process cannot create a context, the same render job is pickled and run again
by a fresh Python with each other backend in turn: EGL (when this process has another one,
e.g. because MuJoCo was imported before auvsim), then OSMesa. This module imports nothing of
MuJoCo at its top: in that subprocess, importing MuJoCo itself fails when libOSMesa is
missing, and that failure must come back as a clear message, not a traceback.
"""

import importlib
import json
import os
import pickle
import subprocess
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from auvsim.errors import AuvsimError, InputError

PACKAGES = {"egl": "libegl1 libopengl0 libgl1-mesa-dri", "osmesa": "libosmesa6"}
# What MuJoCo 4's `import mujoco` accepts in MUJOCO_GL on Linux (its rendering/classic/
# gl_context.py; any other value makes the import raise a RuntimeError), its own spellings of
# "the default" and "no GL" included.
MUJOCO_GL_ACCEPTED = frozenset({
    "egl", "osmesa", "glfw", "glx", "", "enable", "enabled", "on", "true", "1",
    "disable", "disabled", "off", "false", "0",
})  # fmt: skip
BACKENDS = ("egl", "osmesa")  # tried in this order


class GLUnavailable(AuvsimError):
    """This process's GL backend cannot create an off-screen context."""


class NoGLBackend(AuvsimError):
    """No GL backend can create an off-screen context, here or in a subprocess."""


def check_mujoco_gl(environ: "os._Environ[str] | dict[str, str]" = os.environ) -> None:
    """Refuse an MUJOCO_GL that MuJoCo would fail to import with, naming the useful values
    (checked on Linux, where these are MuJoCo's; elsewhere MuJoCo's own list applies)."""
    value = environ.get("MUJOCO_GL")
    if value is None or not sys.platform.startswith("linux"):
        return
    if value.strip().lower() not in MUJOCO_GL_ACCEPTED:
        raise InputError(
            f"MUJOCO_GL={value!r} is not a GL backend MuJoCo knows: use egl (off-screen, the "
            "default), osmesa (off-screen in software) or glfw (a window on a display), or "
            "unset it"
        )


def loaded_backend() -> str:
    """The GL backend MuJoCo loaded in this process: MUJOCO_GL as it was when MuJoCo was first
    imported (glfw if it was unset, e.g. when MuJoCo was imported before auvsim)."""
    try:
        import mujoco.gl_context

        module = mujoco.gl_context.GLContext.__module__  # mujoco.egl, mujoco.glfw, ...
    except (ImportError, AttributeError):
        module = ""
    if module.startswith("mujoco.") and module.count(".") == 1:
        return module.split(".")[1]
    return os.environ.get("MUJOCO_GL", "").strip().lower() or "none"


def _no_backend(failures: dict[str, str]) -> NoGLBackend:
    tried = "; ".join(f"{name}: {why}" for name, why in failures.items())
    return NoGLBackend(
        f"no OpenGL backend can render off-screen ({tried}). Install the Debian packages "
        f"{PACKAGES['egl']} for EGL (MUJOCO_GL=egl, the default) or {PACKAGES['osmesa']} "
        f"for OSMesa (MUJOCO_GL=osmesa): sudo apt-get install {PACKAGES['egl']}"
    )


def run_with_fallback(render: Callable[[Any], Path], job: Any) -> Path:
    """render(job) here; if this backend has no context, in a subprocess with another."""
    failures = {}
    try:
        return render(job)
    except GLUnavailable as exc:
        failures[loaded_backend()] = str(exc)
    for backend in BACKENDS:
        if backend in failures:
            continue
        outcome = _run_in_subprocess(render, job, backend)
        if "path" in outcome:
            return Path(outcome["path"])
        if "error" in outcome:
            raise AuvsimError(outcome["error"])
        failures[backend] = outcome["gl_error"]
    raise _no_backend(failures)


def _run_in_subprocess(render: Callable[[Any], Path], job: Any, backend: str) -> dict[str, str]:
    with tempfile.TemporaryDirectory(prefix="auvsim-render-") as folder:
        job_file, result_file = Path(folder) / "job.pickle", Path(folder) / "result.json"
        job_file.write_bytes(pickle.dumps(job))
        # PyOpenGL's platform must match; this process's MuJoCo import may have set it.
        env = {**os.environ, "MUJOCO_GL": backend, "PYOPENGL_PLATFORM": backend}
        code = "import sys; from auvsim.video.backend import child_main; child_main(sys.argv[1:])"
        proc = subprocess.run(
            [sys.executable, "-c", code, render.__module__, render.__qualname__, str(job_file),
             str(result_file)],
            env=env,
            check=False,
        )
        if not result_file.is_file():
            return {"error": f"the {backend} rendering subprocess failed (exit {proc.returncode})"}
        return json.loads(result_file.read_text())


def child_main(argv: list[str]) -> None:
    """The subprocess: render the pickled job with the named function, write the outcome as
    JSON. The function comes by name so that this module needs no import of its caller."""
    module, name = argv[0], argv[1]
    job_file, result_file = (Path(a) for a in argv[2:])
    try:
        render = getattr(importlib.import_module(module), name)  # loads MuJoCo, hence GL
    except Exception as exc:  # any failure here is the GL library failing to load
        outcome = {"gl_error": f"{type(exc).__name__}: {exc}"}
    else:
        try:
            outcome = {"path": str(render(pickle.loads(job_file.read_bytes())))}
        except GLUnavailable as exc:
            outcome = {"gl_error": str(exc)}
        except AuvsimError as exc:
            outcome = {"error": str(exc)}
    result_file.write_text(json.dumps(outcome))

"""Writing results safely: nothing half-written, nothing foreign deleted, one writer at a time.

A result set is a folder that auvsim writes as a whole. It is filled in a hidden sibling
staging folder and renamed into place when complete, with a manifest (MANIFEST) that lists
every file in it. A folder that holds files the manifest does not list was not written by
auvsim, and auvsim never deletes or replaces it; a previous auvsim result is replaced only when
asked (force). A lock file beside the folder keeps a second writer out, and the staging left by
a killed run is removed by the next run that takes the lock. Single files go through a
temporary file and a rename.
"""

import contextlib
import datetime
import errno
import fcntl
import json
import os
import re
import shutil
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO, Any

from auvsim import __version__
from auvsim.errors import InputError

MANIFEST = ".auvsim-result.json"
MAX_LISTED = 5  # foreign files named in an error


class OutputBusy(InputError):
    """Another auvsim process is writing the same result folder."""


def publish(tmp: str | Path, path: Path) -> None:
    """Give a finished temporary file the usual permissions (mkstemp makes it 0600) and
    rename it into place."""
    os.chmod(tmp, 0o666 & ~_umask())
    os.replace(tmp, path)


def atomic_write(path: Path, writer: Callable[[IO[Any]], object], mode: str = "w") -> Path:
    """Write through a temporary file in the same folder, then rename: never half a file."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, mode, newline="" if "b" not in mode else None) as f:
            writer(f)
        publish(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _umask() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return umask


FILE_STEM = re.compile(r"[A-Za-z0-9_\-][A-Za-z0-9_.\-]{0,99}")
FILE_STEM_RULE = (
    "a file-name-safe string: 1 to 100 characters, each a letter (A-Z, a-z), a digit, "
    "'_', '-' or '.', not starting with '.'"
)


def safe_stem(name: object, what: str = "name") -> str:
    """`name` if it stays inside its folder as a file name (FILE_STEM_RULE), else an
    InputError naming `what`."""
    if not (isinstance(name, str) and FILE_STEM.fullmatch(name)):
        raise InputError(f"{what} must be {FILE_STEM_RULE}, got {name!r}")
    return name


# -- what a folder holds ---------------------------------------------------------------------
def _files(folder: Path) -> set[str]:
    return {
        p.relative_to(folder).as_posix()
        for p in folder.rglob("*")
        if not p.is_dir() and p.name != MANIFEST
    }


def read_manifest(folder: Path) -> dict | None:
    """The manifest of an auvsim result folder, or None if the folder has none."""
    try:
        data = json.loads((folder / MANIFEST).read_text())
    except (OSError, ValueError):
        return None
    ok = isinstance(data, dict) and data.get("written_by") == "auvsim"
    return data if ok and isinstance(data.get("files"), list) else None


def check_writable(path: Path, flag: str = "--out") -> Path:
    """Refuse a path that cannot be made: under a file, or where writing is not permitted."""
    path = Path(path)
    ancestor = path
    while not ancestor.exists() and ancestor.parent != ancestor:
        ancestor = ancestor.parent
    if ancestor != path and not ancestor.is_dir():
        raise InputError(f"{flag} {path}: {ancestor} is a file, so nothing can be made under it")
    where = ancestor if ancestor != path or path.is_dir() else path.parent
    if not os.access(where, os.W_OK | os.X_OK):
        raise InputError(f"{flag} {path}: no permission to write in {where}")
    return path


def check_destination(out: Path, force: bool = False, flag: str = "--out") -> Path:
    """Refuse, before any work, a result folder auvsim could not write or must not replace."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError(f"{flag} {out} is a file; give a folder (new, empty or auvsim's own)")
    check_writable(out, flag)
    if out.is_dir() and any(out.iterdir()):
        manifest = read_manifest(out)
        foreign = sorted(_files(out) - set(manifest["files"] if manifest else ()))
        if manifest is None or foreign:
            shown = ", ".join(foreign[:MAX_LISTED]) + (", ..." if len(foreign) > MAX_LISTED else "")
            raise InputError(
                f"{flag} {out} holds files auvsim did not write ({shown or 'no manifest'}); "
                "give a new or empty folder"
            )
        if not force:
            raise InputError(
                f"{flag} {out} holds an earlier auvsim result ({manifest.get('command')}, "
                f"{manifest.get('created_utc')}); pass --force to replace it, or give another "
                "folder"
            )
    return out


# -- one writer at a time --------------------------------------------------------------------
@contextlib.contextmanager
def _lock(out: Path) -> Iterator[None]:
    path = out.parent / f".{out.name}.lock"
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666 & ~_umask())
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            os.close(fd)
            if exc.errno not in (errno.EAGAIN, errno.EACCES):
                raise
            raise OutputBusy(
                f"another auvsim process is writing {out}; wait for it to finish or give "
                "another folder"
            ) from None
        # the holder before us may have removed the file after we opened it: lock the live one
        if _same_file(fd, path):
            break
        os.close(fd)
    try:
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        yield
    finally:
        path.unlink(missing_ok=True)
        os.close(fd)


def _same_file(fd: int, path: Path) -> bool:
    try:
        return os.stat(path).st_ino == os.fstat(fd).st_ino
    except FileNotFoundError:
        return False


def _clean_stale(out: Path) -> None:
    """Under the lock, any staging or replaced folder of `out` is a killed run's leftover. A
    previous result caught between its two renames is put back."""
    for old in sorted(out.parent.glob(f".{out.name}.old-*")):
        previous = old / "result"
        if not out.exists() and read_manifest(previous) is not None:
            previous.rename(out)
        shutil.rmtree(old, ignore_errors=True)
    for staging in out.parent.glob(f".{out.name}.staging-*"):
        shutil.rmtree(staging, ignore_errors=True)


# -- a result set ----------------------------------------------------------------------------
@contextlib.contextmanager
def result_set(
    out: Path, command: str, force: bool = False, flag: str = "--out"
) -> Iterator[Path]:
    """Yield an empty staging folder; on success it becomes `out`, with its manifest.

    On any exception (Ctrl-C included) the staging folder is removed and `out` is untouched.
    """
    out = Path(out).absolute()
    check_destination(out, force, flag)
    out.parent.mkdir(parents=True, exist_ok=True)
    with _lock(out):
        _clean_stale(out)
        check_destination(out, force, flag)  # again, now that no one else can write it
        staging = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.staging-"))
        try:
            yield staging
            _write_manifest(staging, command)
            os.chmod(staging, 0o777 & ~_umask())
            _commit(staging, out)
        except BaseException:
            shutil.rmtree(staging, ignore_errors=True)
            raise


def _write_manifest(folder: Path, command: str) -> None:
    manifest = {
        "written_by": "auvsim",
        "version": __version__,
        "command": command,
        "created_utc": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "files": sorted(_files(folder)),
    }
    atomic_write(folder / MANIFEST, lambda f: json.dump(manifest, f, indent=2))


def _commit(staging: Path, out: Path) -> None:
    if out.is_dir() and any(out.iterdir()):
        old = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.old-"))
        out.rename(old / "result")  # one rename; then the whole old folder goes
        staging.rename(out)
        shutil.rmtree(old)
    else:
        if out.is_dir():
            out.rmdir()
        staging.rename(out)

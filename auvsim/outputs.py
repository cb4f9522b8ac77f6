"""Writing results safely: nothing half-written, nothing foreign deleted, one writer at a time.

A result set is a folder that auvsim writes as a whole. It is filled in a hidden sibling
staging folder and renamed into place when complete, with a manifest (MANIFEST) that lists
every file in it with its size and modification time, and every folder. A folder holding
anything the manifest does not list (or a listed file since changed) was not written by
auvsim, and auvsim never deletes or replaces it; a previous auvsim result is replaced only when
asked (force). A lock file beside the folder keeps a second writer out, and the staging left by
a killed run (marked as auvsim's) is removed by the next run that takes the lock. Single files
go through a temporary file and a rename.
"""

import contextlib
import datetime
import errno
import fcntl
import glob
import json
import os
import re
import shutil
import sys
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO, Any

from auvsim import __version__
from auvsim.errors import InputError

MANIFEST = ".auvsim-result.json"
STAGING_MARK = ".auvsim-staging"  # inside every staging folder: the cleanup deletes only those
# inside a batch's staging folder: kept when the batch stops short, so --resume can adopt it
RESUMABLE_MARK = ".auvsim-resumable"
# inside a resumed batch's staging folder: the stopped batch's, whose checked runs it adopts
PREVIOUS = ".auvsim-previous"
LOCK_TEXT = b"auvsim lock\n"
# atomic_write's temporary files end so: the only ones a resume deletes (a user's ".x.tmp" is
# set aside like any foreign file)
TMP_SUFFIX = ".auvsim-tmp"
MAX_LISTED = 5  # foreign entries named in an error

NAME_LENGTH = 100  # a scenario's name, say; a run's files are <scenario>__<controller>
RUN_STEM_LENGTH = 200
FILE_STEM = re.compile(rf"[A-Za-z0-9_\-][A-Za-z0-9_.\-]{{0,{NAME_LENGTH - 1}}}")
_STEM_RULE = (
    "a file-name-safe string: 1 to {} characters, each a letter (A-Z, a-z), a digit, "
    "'_', '-' or '.', not starting with '.'"
)
FILE_STEM_RULE = _STEM_RULE.format(NAME_LENGTH)
_STEM_CHARS = re.compile(r"[A-Za-z0-9_\-][A-Za-z0-9_.\-]*")


class OutputBusy(InputError):
    """Another auvsim process is writing the same result."""


def publish(tmp: str | Path, path: Path) -> None:
    """Give a finished temporary file the usual permissions (mkstemp makes it 0600) and
    rename it into place."""
    os.chmod(tmp, 0o666 & ~_umask())
    os.replace(tmp, path)


def atomic_write(path: Path, writer: Callable[[IO[Any]], object], mode: str = "w") -> Path:
    """Write through a temporary file in the same folder, then rename: never half a file."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=TMP_SUFFIX)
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


def safe_stem(name: object, what: str = "name", max_length: int = NAME_LENGTH) -> str:
    """`name` if it stays inside its folder as a file name (the rule of FILE_STEM_RULE, up to
    max_length characters), else an InputError naming `what`."""
    ok = isinstance(name, str) and len(name) <= max_length and _STEM_CHARS.fullmatch(name)
    if not ok:
        raise InputError(f"{what} must be {_STEM_RULE.format(max_length)}, got {name!r}")
    return name


# -- what a folder holds ---------------------------------------------------------------------
def _entries(folder: Path) -> tuple[dict[str, dict[str, int]], list[str]]:
    """Files (with size and mtime) and folders below `folder`, symlinks as files, none
    followed; the top-level manifest left out."""
    files, folders = {}, []
    for root, dirs, names in os.walk(folder):
        rel_root = Path(root).relative_to(folder)
        for d in list(dirs):
            if (Path(root) / d).is_symlink():
                dirs.remove(d)
                names.append(d)
            else:
                folders.append((rel_root / d).as_posix())
        for n in names:
            rel = (rel_root / n).as_posix()
            if rel == MANIFEST:
                continue
            st = os.lstat(Path(root) / n)
            files[rel] = {"size": st.st_size, "mtime_ns": st.st_mtime_ns}
    return files, sorted(folders)


def read_manifest(folder: Path) -> dict | None:
    """The manifest of an auvsim result folder, or None if the folder has no valid one."""
    try:
        data = json.loads((folder / MANIFEST).read_text())
    except (OSError, ValueError, UnicodeDecodeError):
        return None
    if not (isinstance(data, dict) and data.get("written_by") == "auvsim"):
        return None
    files, folders = data.get("files"), data.get("folders")
    ok = (
        isinstance(files, dict)
        and all(isinstance(k, str) and isinstance(v, dict) for k, v in files.items())
        and isinstance(folders, list)
        and all(isinstance(f, str) for f in folders)
    )
    return data if ok else None


def _foreign(folder: Path) -> list[str]:
    """What in `folder` auvsim did not write (empty for its own unchanged result)."""
    manifest = read_manifest(folder)
    if manifest is None:  # no need to list a whole tree: the first names say enough
        with os.scandir(folder) as it:
            names = sorted(e.name for _, e in zip(range(MAX_LISTED + 1), it, strict=False))
        return names or ["no manifest"]
    files, folders = _entries(folder)
    listed = manifest["files"]
    changed = [p for p, st in files.items() if listed.get(p) != st]
    return sorted(changed + [f + "/" for f in folders if f not in manifest["folders"]])


def check_writable(path: Path, flag: str = "--out") -> Path:
    """Refuse a path that cannot be made: under a file, or where writing is not permitted."""
    path = Path(path)
    ancestor = path
    while not ancestor.exists() and not ancestor.is_symlink() and ancestor.parent != ancestor:
        ancestor = ancestor.parent
    if ancestor != path and not ancestor.is_dir():
        raise InputError(f"{flag} {path}: {ancestor} is a file, so nothing can be made under it")
    where = ancestor if ancestor != path or path.is_dir() else path.parent
    if not os.access(where, os.W_OK | os.X_OK):
        raise InputError(f"{flag} {path}: no permission to write in {where}")
    return path


# What auvsim writes into a single output file's own metadata (a figure's Creator, a video's
# comment), so that --force replaces a file auvsim wrote and no other
AUTHOR_MARK = "written by auvsim"


def written_by_auvsim(path: Path) -> bool:
    """path is auvsim's own: listed, as it is now, in its folder's result manifest, or holding
    AUTHOR_MARK (its metadata; read in 1 MB chunks, a video's may sit at its end)."""
    manifest = read_manifest(path.parent)
    entry = manifest["files"].get(path.name) if manifest is not None else None
    st = os.lstat(path)
    if entry is not None and (entry.get("size"), entry.get("mtime_ns")) == (
            st.st_size, st.st_mtime_ns):  # fmt: skip
        return True
    mark = AUTHOR_MARK.encode()
    with open(path, "rb") as f:
        tail = b""
        while chunk := f.read(1 << 20):
            if mark in tail + chunk:
                return True
            tail = chunk[-len(mark):]
    return False


def check_new_file(path: Path, force: bool, flag: str = "--out") -> None:
    """A single output file: refuse a folder or a link there, an existing file unless forced,
    and, forced, one auvsim did not write (never overwrite a file the tool did not write)."""
    check_writable(path, flag)
    if path.is_symlink() or path.is_dir():
        raise InputError(f"{flag} {path} is a folder or a link; give a file name")
    if path.exists() and not force:
        raise InputError(f"{flag} {path} exists; pass --force to replace it")
    if path.exists() and not written_by_auvsim(path):
        raise InputError(
            f"{flag} {path} exists and auvsim did not write it (it bears no auvsim mark and no "
            "result folder lists it): --force replaces only auvsim's own files; give another "
            "name"
        )


def check_destination(out: Path, force: bool = False, flag: str = "--out") -> Path:
    """Refuse, before any work, a result folder auvsim could not write or must not replace."""
    out = Path(out)
    if out.is_symlink():
        raise InputError(f"{flag} {out} is a symbolic link; give the folder itself")
    if out.exists() and not out.is_dir():
        raise InputError(f"{flag} {out} is a file; give a folder (new, empty or auvsim's own)")
    if out.exists() and Path.cwd().resolve().is_relative_to(out.resolve()):
        raise InputError(f"{flag} {out} holds the working directory; give another folder")
    check_writable(out, flag)
    if out.is_dir() and any(out.iterdir()):
        foreign = _foreign(out)
        if foreign:
            shown = ", ".join(foreign[:MAX_LISTED]) + (", ..." if len(foreign) > MAX_LISTED else "")
            raise InputError(
                f"{flag} {out} holds files auvsim did not write ({shown}); give a new or empty "
                "folder"
            )
        if not force:
            manifest = read_manifest(out) or {}
            force_it = "--force" if flag.startswith("--") else "force=True"  # CLI or Python
            raise InputError(
                f"{flag} {out} holds an earlier auvsim result ({manifest.get('command')}, "
                f"{manifest.get('created_utc')}); pass {force_it} to replace it, or give "
                "another folder"
            )
    return out


# -- one writer at a time --------------------------------------------------------------------
@contextlib.contextmanager
def single_writer(target: Path, flag: str = "--out") -> Iterator[None]:
    """Hold the lock of `target` (a result folder or a file) or refuse with OutputBusy. The
    lock is a file of auvsim's beside the target; a file of that name that is not one is
    refused, never overwritten, and a symbolic link is never followed."""
    path = target.parent / f".{target.name}.auvsim-lock"
    fd = _open_lock(path, flag)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            if exc.errno not in (errno.EAGAIN, errno.EACCES):
                raise
            raise OutputBusy(
                f"another auvsim process is writing {target}; wait for it to finish or give "
                "another name"
            ) from None
        if not _same_file(fd, path):  # the holder before us removed it: try the live one
            os.close(fd)
            fd = -1
            with single_writer(target, flag):
                yield
            return
        try:
            yield
        finally:
            path.unlink(missing_ok=True)
    finally:
        if fd >= 0:
            os.close(fd)


def _open_lock(path: Path, flag: str) -> int:
    flags = os.O_RDWR | os.O_NOFOLLOW
    try:
        fd = os.open(path, flags | os.O_CREAT | os.O_EXCL, 0o666 & ~_umask())
        os.write(fd, LOCK_TEXT)
        return fd
    except FileExistsError:
        pass
    except OSError as exc:
        raise InputError(f"{flag}: cannot make the lock file {path}: {exc.strerror}") from None
    try:
        fd = os.open(path, flags)
    except OSError as exc:  # ELOOP: a symbolic link
        raise InputError(f"{flag}: {path} exists and is not auvsim's lock file ({exc.strerror})"
                         ) from None  # fmt: skip
    if os.read(fd, len(LOCK_TEXT) + 1) != LOCK_TEXT:
        os.close(fd)
        raise InputError(f"{flag}: {path} exists and is not auvsim's lock file; remove it")
    return fd


def _same_file(fd: int, path: Path) -> bool:
    try:
        return os.stat(path, follow_symlinks=False).st_ino == os.fstat(fd).st_ino
    except FileNotFoundError:
        return False


def _ours(folder: Path) -> bool:
    return folder.is_dir() and not folder.is_symlink() and (folder / STAGING_MARK).is_file()


def _clean_stale(out: Path, resume: bool = False) -> Path | None:
    """Under the lock, any marked staging or replaced folder of `out` is a killed run's
    leftover. A previous result caught between its two renames is put back. With `resume`,
    the newest resumable staging (a batch that stopped short) is kept and returned."""
    name = glob.escape(out.name)
    for old in sorted(out.parent.glob(f".{name}.auvsim-old-*")):
        if not _ours(old):
            continue
        previous = old / "result"
        if not out.exists() and read_manifest(previous) is not None:
            previous.rename(out)
        shutil.rmtree(old, ignore_errors=True)
    stale = [s for s in out.parent.glob(f".{name}.auvsim-staging-*") if _ours(s)]
    stale.sort(key=lambda s: s.stat().st_mtime_ns)
    adopted = None
    if resume and stale and (stale[-1] / RESUMABLE_MARK).is_file():
        adopted = stale.pop()
        for root, _, names in os.walk(adopted):  # a file cut short by the kill; links not
            for n in names:  # followed: what they lead to is not the engine's
                if n.startswith(".") and n.endswith(TMP_SUFFIX):
                    (Path(root) / n).unlink()
    for staging in stale:
        shutil.rmtree(staging, ignore_errors=True)
    return adopted


def keep_for_resume(staging: Path, evidence: str) -> None:
    """Mark a batch's staging folder: if the batch stops short (a failed run, Ctrl-C, a
    kill) and holds a file matching the glob `evidence` (a finished run's done mark), it
    stays (hidden, beside --out) for a re-run with resume; else it is removed. Any other run
    of the same --out removes it."""
    (staging / RESUMABLE_MARK).write_text(evidence)


def _resumable(staging: Path) -> bool:
    try:
        evidence = (staging / RESUMABLE_MARK).read_text()
    except OSError:
        return False
    return bool(evidence) and next(staging.glob(evidence), None) is not None


def previous_staging(staging: Path) -> Path | None:
    """In a resumed result set: the stopped batch's staging folder, whose runs the batch
    checks and adopts (auvsim.workers.run_batch's `previous`); None if nothing is resumed."""
    folder = staging / PREVIOUS
    return folder if folder.is_dir() else None


def _set_aside(previous: Path, out: Path) -> Path | None:
    """After a resumed batch: what it did not adopt from the stopped one. The engine's own
    leftovers (its marks, a killed task's folder) are removed; anything else may not be
    auvsim's, so it is never deleted nor published: it moves to a visible folder beside
    `out`, which is returned (None if nothing was left)."""
    for mark in (STAGING_MARK, RESUMABLE_MARK):
        (previous / mark).unlink(missing_ok=True)
    for folder in sorted(previous.rglob(".auvsim-task-*")):
        if _ours(folder):
            shutil.rmtree(folder)
    for root, _, _ in sorted(os.walk(previous), reverse=True):  # the empty folders, deepest first
        with contextlib.suppress(OSError):
            Path(root).rmdir()
    if not previous.exists():
        return None
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    kept = Path(tempfile.mkdtemp(dir=out.parent, prefix=f"{out.name}.not-adopted-{stamp}-"))
    kept.rmdir()
    previous.rename(kept)
    print(f"auvsim: files of the stopped batch that no valid done mark names were not "
          f"adopted (nor deleted): they are in {kept}", file=sys.stderr, flush=True)  # fmt: skip
    return kept


# -- a result set ----------------------------------------------------------------------------
@contextlib.contextmanager
def result_set(
    out: Path, command: str, force: bool = False, flag: str = "--out", resume: bool = False
) -> Iterator[Path]:
    """Yield an empty staging folder; on success it becomes `out`, with its manifest.

    On any exception (Ctrl-C included) the staging folder is removed, `out` is untouched and
    the parent folders made for it are removed again; a staging folder marked with
    keep_for_resume that holds a finished run is kept instead (the exception's
    `resumable_staging` names it). With `resume`, the newest kept staging of `out` becomes
    previous_staging() of the new one: its runs are adopted only as the batch engine checks
    them, and what it does not adopt is set aside, never published. If `out` gained foreign
    files while the work ran, it is left as it is and the result is kept beside it, under a
    new name.
    """
    if not isinstance(force, bool):
        raise TypeError(f"force must be True or False, got {force!r}")
    out = Path(os.path.abspath(out))
    check_destination(out, force, flag)
    made = _make_parents(out.parent)
    try:
        with single_writer(out, flag):
            adopted = _clean_stale(out, resume)
            check_destination(out, force, flag)  # again, now that no one else can write it
            staging = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.auvsim-staging-"))
            (staging / STAGING_MARK).touch()
            if adopted is not None:
                adopted.rename(staging / PREVIOUS)
            try:
                yield staging
                if (staging / PREVIOUS).exists():
                    _set_aside(staging / PREVIOUS, out)
                (staging / RESUMABLE_MARK).unlink(missing_ok=True)
                (staging / STAGING_MARK).unlink()
                _write_manifest(staging, command)
                os.chmod(staging, 0o777 & ~_umask())
                _commit(staging, out, force, flag)
            except BaseException as exc:
                _stop(staging, out, exc)
                raise
    except BaseException:
        for folder in reversed(made):
            with contextlib.suppress(OSError):
                folder.rmdir()  # only if still empty
        raise


def _stop(staging: Path, out: Path, exc: BaseException) -> None:
    """A result set that stopped short: kept if it can be resumed (its path on the exception,
    for the message), else removed; a stopped batch it was resuming and has not adopted from
    yet is put back as it was."""
    previous = staging / PREVIOUS
    if _resumable(staging):
        if previous.exists():
            _set_aside(previous, out)
        exc.resumable_staging = staging
        return
    if previous.exists() and _resumable(previous):  # nothing adopted yet: the old one stays
        exc.resumable_staging = previous.rename(
            Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.auvsim-staging-"))
        )  # fmt: skip
    elif previous.exists():
        _set_aside(previous, out)
    # a staging folder is made by this process, hidden and uniquely named: all it holds is
    # its own work (docs/experiments.md)
    shutil.rmtree(staging, ignore_errors=True)


def _make_parents(folder: Path) -> list[Path]:
    """Make `folder` and its missing parents; return those made, outermost first."""
    missing = []
    while not folder.exists():
        missing.append(folder)
        folder = folder.parent
    for f in reversed(missing):
        f.mkdir()
    return list(reversed(missing))


def _write_manifest(folder: Path, command: str) -> None:
    files, folders = _entries(folder)
    manifest = {
        "written_by": "auvsim",
        "version": __version__,
        "command": command,
        "created_utc": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "files": files,
        "folders": folders,
    }
    atomic_write(folder / MANIFEST, lambda f: json.dump(manifest, f, indent=2))


def _commit(staging: Path, out: Path, force: bool, flag: str) -> None:
    try:
        check_destination(out, force, flag)
    except InputError as exc:  # foreign files arrived while the work ran: touch nothing
        stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
        kept = Path(tempfile.mkdtemp(dir=out.parent, prefix=f"{out.name}.new-{stamp}-"))
        kept.rmdir()
        staging.rename(kept)
        raise InputError(f"{exc} (it changed while auvsim worked); the result is in {kept}"
                         ) from None  # fmt: skip
    if out.is_dir() and any(out.iterdir()):
        old = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.auvsim-old-"))
        (old / STAGING_MARK).touch()
        out.rename(old / "result")  # one rename; then the whole old folder goes
        staging.rename(out)
        shutil.rmtree(old)
    else:
        if out.is_dir():
            out.rmdir()
        staging.rename(out)


def add_to_result(path: Path) -> None:
    """A file auvsim has just written into one of its result folders (a figure beside a
    run, say) joins that folder's manifest, so the result can still be replaced whole."""
    folder = path.parent
    with single_writer(folder):
        manifest = read_manifest(folder)
        if manifest is None:
            return
        st = os.lstat(path)
        manifest["files"][path.name] = {"size": st.st_size, "mtime_ns": st.st_mtime_ns}
        atomic_write(folder / MANIFEST, lambda f: json.dump(manifest, f, indent=2))

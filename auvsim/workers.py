"""Batches on Dask: every batch (paper, tune, compare) runs its tasks through one engine.

By default an embedded dask.distributed LocalCluster sized to the machine (processes, one
thread each: the simulator is single-threaded Python and numba); `scheduler` (the CLI's
--scheduler, or the environment's DASK_SCHEDULER_ADDRESS) sends the same tasks to an existing
cluster instead. Workers there must run the same auvsim (tasks are module-level functions,
pickled by name).

A task carries a key (the digest of its spec: what it runs, not where), its spec (reported
when it fails) and a module-level function of (argument, folder). The function writes its
files into a folder of its own (`<folder>/.auvsim-task-<key>`), then returns a small
JSON-able summary; the engine moves the files into `folder` and writes, last, the done mark
`<key>.auvsim-done.json`: plain JSON (never a pickle: reading a file from disk must not run
code) naming the batch (the digest of every task's key), the task's key, the summary and every
file the task wrote with its size and SHA-256, sealed by the SHA-256 of all that (against
accidents and hand edits, not a forger who recomputes it). A worker that cannot see the
client's folder (another machine) writes into a temporary folder and the files travel back
with the summary.

Resume: a task is not run again only if a done mark of this batch and this task names files
that are all there with their size and hash, reached through no symbolic link, and a summary
that reads back (in `folder`, or in `previous`, a stopped batch's folder, from which they are
moved). Anything else (a tampered or foreign file, a mark of another batch, a truncated or
edited mark, a linked folder) is not adopted: the task runs again, and what was not
adopted is named on stderr. A worker that dies mid-task (SIGKILL) costs that task only: the
scheduler runs it again elsewhere; a task that raises is reported with its spec after the
others have finished. A cluster with no worker for NO_WORKER_TIMEOUT_S is an error naming the
scheduler; a task running far beyond the others is named on the progress line. Results come
back in task order, so where a task ran changes nothing.
"""

import contextlib
import dataclasses
import hashlib
import json
import logging
import math
import os
import shutil
import signal
import statistics
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from auvsim.errors import AuvsimError, InputError
from auvsim.outputs import STAGING_MARK, atomic_write
from auvsim.progress import Progress

SCHEDULER_ENV = "DASK_SCHEDULER_ADDRESS"
DONE_SUFFIX = ".auvsim-done.json"
TASK_PREFIX = ".auvsim-task-"  # a running task's own folder inside the batch's folder
MAX_WORKERS = 64
PARENT_POLL_S = 0.5
POLL_S = 1.0  # how often a waiting batch looks at the cluster
WAKE_S = 0.05  # how often it looks for finished tasks
NO_WORKER_ENV = "AUVSIM_NO_WORKER_TIMEOUT_S"
NO_WORKER_TIMEOUT_S = 60.0  # a cluster without a worker this long is an error
LONG_FACTOR = 5.0  # a task running this many times the median finished one is named
# The embedded cluster's housekeeping, less often than Dask's defaults (made for a long-lived
# cluster watched on its dashboard): its scheduler and the workers' nannies run on this
# command's own event loop, so each periodic callback there is serial CPU the batch waits for
# (an idle 2-worker cluster: about 5 % of a core with the defaults, under 1 % with these;
# docs/experiments.md). None changes what runs or a result; a remote cluster keeps its own.
QUIET_CLUSTER = {
    "distributed.admin.tick.interval": "1s",  # the event loop's blocking check (20 ms)
    "distributed.admin.system-monitor.interval": "5s",  # psutil CPU, memory, IO (500 ms)
    "distributed.worker.memory.monitor-interval": "1s",  # the memory limit's check (100 ms)
    "distributed.worker.profile.enabled": False,  # the dashboard's profiler (10 ms samples)
}


class BatchError(AuvsimError):
    """Some tasks of a batch failed; `failures` holds (spec, error text) of each."""

    def __init__(self, label: str, failures: list[tuple[dict, str]], total: int):
        self.failures = failures
        lines = [f"{label}: {len(failures)} of {total} runs failed:"]
        lines += [f"  {json.dumps(spec, sort_keys=True)}: {error}" for spec, error in failures]
        super().__init__("\n".join(lines))


@dataclass(frozen=True)
class Task:
    spec: dict  # JSON-able: what runs (scenario, controller, seed, plant, ...)
    function: Callable[[Any, Path], Any]  # module-level: (argument, folder) -> summary
    argument: Any
    # the summary from its JSON form (a dataclass from its dict, say); runs on the client
    restore: Callable[[Any], Any] = lambda summary: summary
    # a done mark of a task that writes files but names none is never adopted
    writes_files: bool = True

    @property
    def key(self) -> str:
        return spec_digest(self.spec)


def spec_digest(spec: dict) -> str:
    """A run's identity: the SHA-256 of its spec as canonical JSON (16 hex digits suffice)."""
    text = json.dumps(spec, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def scheduler_address(flag: str | None) -> str | None:
    """The cluster to use: --scheduler, else DASK_SCHEDULER_ADDRESS, else None (embedded);
    an address not of the form [scheme://]host:port is refused, naming where it came from."""
    source = "--scheduler" if flag is not None else SCHEDULER_ENV
    address = flag if flag is not None else os.environ.get(SCHEDULER_ENV) or None
    if address is None:
        return None
    from distributed.comm.addressing import parse_address, parse_host_port

    try:
        _, location = parse_address(address.strip(), strict=False)
        host, port = parse_host_port(location)
        if not host or port is None:
            raise ValueError("no host or port")
    except (ValueError, TypeError) as exc:
        raise InputError(f"{source} must be a scheduler address such as tcp://host:8786, got "
                         f"{address!r} ({exc})") from None  # fmt: skip
    return address.strip()


def default_workers() -> int:
    """Worker processes of the embedded cluster: the cores this process may use."""
    return max(1, len(os.sched_getaffinity(0)))


def require_workers(workers: int | None) -> None:
    if workers is not None and not 1 <= workers <= MAX_WORKERS:
        raise InputError(f"--workers must be in [1, {MAX_WORKERS}], got {workers}")


@contextlib.contextmanager
def client(workers: int | None = None, scheduler: str | None = None) -> Iterator[Any]:
    """A dask.distributed Client: on the cluster at `scheduler`, or on an embedded
    LocalCluster of `workers` processes (None: one a core) that ends with the block."""
    from distributed import Client, LocalCluster

    require_workers(workers)
    if scheduler is not None:
        try:
            c = Client(scheduler, timeout="10s")
        except Exception as exc:  # whatever answers there (or nothing), it is no scheduler
            raise InputError(f"no Dask scheduler answers at {scheduler} "
                             f"({type(exc).__name__}: {exc})") from None  # fmt: skip
        with c:
            yield c
        return
    import dask

    # read when the scheduler and the nannies are made; the nannies hand it to their workers
    with dask.config.set(QUIET_CLUSTER):
        cluster = LocalCluster(
            n_workers=workers or default_workers(),
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",  # the embedded cluster listens on loopback only
            # on loopback too, any free port: a fixed one may be another cluster's
            dashboard_address="127.0.0.1:0",
            silence_logs=logging.ERROR,
        )
    with cluster, Client(cluster) as c:
        c.run(_start_worker, os.getpid())
        yield c


def _start_worker(parent_pid: int) -> None:
    """In an embedded worker: leave Ctrl-C to the parent (one message, not a traceback per
    process) and exit within a second when the parent is gone (killed with SIGKILL, say)."""
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_exit_with_parent, args=(parent_pid,), daemon=True).start()


def _exit_with_parent(parent_pid: int) -> None:
    while _alive(parent_pid):
        time.sleep(PARENT_POLL_S)
    os._exit(1)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@dataclass(frozen=True)
class _Refused:
    """A task that stopped on the user's input (an AuvsimError): returned, not raised, so
    that the client says it once and Dask does not log it with a traceback on the worker."""

    error: str


def _execute(
    function: Callable[[Any, Path], Any], argument: Any, folder: str, key: str, batch: str
) -> tuple[str, dict[str, bytes] | None] | _Refused:
    """On a worker: run the task into a folder of its own, move its files into `folder` and
    write its done mark, if this machine sees `folder`; else run it into a temporary folder
    whose files go back with the summary. Returns the summary as JSON text (and the files).
    Any other exception (a defect) is raised, and Dask logs its traceback."""
    try:
        return _run_task(function, argument, folder, key, batch)
    except AuvsimError as exc:
        return _Refused(f"{type(exc).__name__}: {exc}")


def _run_task(
    function: Callable[[Any, Path], Any], argument: Any, folder: str, key: str, batch: str
) -> tuple[str, dict[str, bytes] | None]:
    target = Path(folder)
    if target.is_dir():
        own = target / f"{TASK_PREFIX}{key}"
        shutil.rmtree(own, ignore_errors=True)  # a killed attempt's leftovers: the engine's
        own.mkdir()
        (own / STAGING_MARK).touch()
        try:
            text = _encode(function(argument, own))
            (own / STAGING_MARK).unlink()
            written = _move_up(own, target)
        finally:
            shutil.rmtree(own, ignore_errors=True)
        _mark_done(target, batch, key, text, written)
        return text, None
    with tempfile.TemporaryDirectory(prefix="auvsim-task-") as tmp:
        text = _encode(function(argument, Path(tmp)))
        files = {
            p.relative_to(tmp).as_posix(): p.read_bytes()
            for p in sorted(Path(tmp).rglob("*"))
            if p.is_file()
        }
    return text, files


def _encode(summary: Any) -> str:
    """A summary as JSON text, NaN kept (the done mark is the engine's, not a result file):
    dataclasses as dicts, numpy scalars and arrays as numbers and lists."""

    def default(value: Any) -> Any:
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            return {f.name: getattr(value, f.name) for f in dataclasses.fields(value)}
        if hasattr(value, "tolist"):
            return value.tolist()
        raise TypeError(f"a task's summary must be JSON-able, got {type(value).__name__}")

    return json.dumps(summary, default=default, sort_keys=True)


def _move_up(own: Path, target: Path) -> dict[str, dict]:
    """Move every file of a task's own folder into `target`; their sizes and hashes."""
    written = {}
    for p in sorted(own.rglob("*")):
        if p.is_file():
            rel = p.relative_to(own).as_posix()
            written[rel] = _fingerprint(p)
            dest = target / rel
            dest.parent.mkdir(parents=True, exist_ok=True)
            os.replace(p, dest)
    return written


def _fingerprint(path: Path) -> dict:
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return {"size": path.stat().st_size, "sha256": digest.hexdigest()}


def _mark_done(folder: Path, batch: str, key: str, summary: str, files: dict) -> None:
    mark = {"written_by": "auvsim", "batch": batch, "task": key, "files": files,
            "summary": summary}  # fmt: skip
    mark["seal"] = _seal(mark)
    atomic_write(folder / f"{key}{DONE_SUFFIX}", lambda f: json.dump(mark, f, indent=1))


def batch_digest(keys: Sequence[str]) -> str:
    """A batch's identity: the digest of its tasks' keys (the same command, the same batch)."""
    return spec_digest({"tasks": sorted(keys)})


def _seal(mark: dict) -> str:
    """The SHA-256 of a done mark's canonical JSON without its seal: a mark edited by hand or
    by accident no longer matches (a forger who recomputes it is not guarded against)."""
    rest = {k: v for k, v in mark.items() if k != "seal"}
    return hashlib.sha256(json.dumps(rest, sort_keys=True, separators=(",", ":")).encode()
                          ).hexdigest()  # fmt: skip


def _direct(folder: Path, name: str) -> bool:
    """Whether `folder`/`name` is reached through no symbolic link below the staging folder
    holding `folder` (its nearest ancestor with the staging mark; else `folder`): a linked
    component would make the engine adopt, and move, files from anywhere."""
    folder = Path(os.path.abspath(folder))
    root = next((f for f in (folder, *folder.parents) if (f / STAGING_MARK).is_file()), folder)
    path = folder / name
    return path.resolve() == root.resolve() / path.relative_to(root)


def finished(folder: Path, batch: str, key: str, writes_files: bool = True
             ) -> tuple[str | None, str]:  # fmt: skip
    """(summary JSON text, "") if a valid, sealed done mark of this batch and task is in
    `folder` and every file it names (at least one if the task `writes_files`) is there with
    its size and hash, reached through no symbolic link; else (None, why not)."""
    path = folder / f"{key}{DONE_SUFFIX}"
    if not path.exists():
        return None, "no done mark"
    if not _direct(folder, path.name):
        return None, f"{path.name} is reached through a symbolic link"
    try:
        mark = json.loads(path.read_text())
    except (OSError, ValueError, UnicodeDecodeError) as exc:
        return None, f"{path.name} is not a valid done mark ({type(exc).__name__})"
    files = mark.get("files") if isinstance(mark, dict) else None
    if not (isinstance(files, dict) and isinstance(mark.get("summary"), str)):
        return None, f"{path.name} is not a valid done mark (fields missing)"
    if mark.get("seal") != _seal(mark):
        return None, f"{path.name} was changed since its run (its seal does not match)"
    if mark.get("batch") != batch or mark.get("task") != key:
        return None, f"{path.name} belongs to another batch"
    if writes_files and not files:
        return None, f"{path.name} names no file, but its task writes files"
    for name, expected in files.items():
        if not isinstance(name, str) or ".." in Path(name).parts or Path(name).is_absolute():
            return None, f"{path.name} names a file outside its folder ({name!r})"
        p = folder / name
        if not _direct(folder, name):
            return None, f"{name} is reached through a symbolic link"
        if p.is_symlink() or not p.is_file() or _fingerprint(p) != expected:
            return None, f"{name} is missing or changed since its run"
    return mark["summary"], ""


def _restored(task: Task, folder: Path, batch: str) -> tuple[Any, str]:
    """(the task's summary, "") from its checked done mark in `folder`; else (None, why not).
    A summary this code cannot read back (not JSON, a field it does not know) is as untrusted
    as a changed file: the task runs again."""
    text, why = finished(folder, batch, task.key, task.writes_files)
    if text is None:
        return None, why
    try:
        return task.restore(json.loads(text)), ""
    except Exception as exc:  # whatever the restore raises, the run is not adopted
        return None, f"its summary cannot be read back ({type(exc).__name__}: {exc})"


def _adopt(previous: Path, folder: Path, key: str) -> None:
    """Move a task's checked done mark and files from a stopped batch's folder."""
    mark = json.loads((previous / f"{key}{DONE_SUFFIX}").read_text())
    for name in mark["files"]:
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        os.replace(previous / name, folder / name)
    os.replace(previous / f"{key}{DONE_SUFFIX}", folder / f"{key}{DONE_SUFFIX}")


def _brief(spec: dict) -> str:
    """A task in a few words, for the progress line."""
    named = [f"{spec[k]}" for k in ("scenario", "controller", "seed", "plant") if spec.get(k)
             is not None]  # fmt: skip
    text = " ".join(str(Path(n).stem) if "/" in n else n for n in named)
    return text or json.dumps(spec, sort_keys=True)[:60]


def no_worker_timeout_s() -> float:
    """Seconds a batch waits with no worker before it stops: AUVSIM_NO_WORKER_TIMEOUT_S,
    else 60; a value that is not a positive number is refused, naming the variable."""
    text = os.environ.get(NO_WORKER_ENV, str(NO_WORKER_TIMEOUT_S))
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not 0.0 < value < math.inf:
        raise InputError(f"{NO_WORKER_ENV} must be a number of seconds > 0, got {text!r}")
    return value


def run_batch(
    tasks: Sequence[Task],
    folder: Path,
    label: str,
    workers: int | None = None,
    scheduler: str | None = None,
    unit: str = "runs",
    previous: Path | None = None,
    then: Callable[[list[Any]], Sequence[Task]] | None = None,
) -> list[Any]:
    """Every task's summary, in task order; each task writes its files into `folder`.

    Tasks already finished in `folder` (or in `previous`, a stopped batch's folder) are not
    run again. Raises BatchError after the rest have finished if any task raised (the
    finished ones stay in `folder`), NoWorkers if the cluster has had no worker for
    no_worker_timeout_s(). `then`: follow-up tasks made on the client from every summary
    (the figures drawn from the runs, say), run once those are in, on the same cluster (no
    second start-up) and into the same folder; their summaries follow the first ones'."""
    folder = Path(folder)
    timeout_s = no_worker_timeout_s()
    try:
        return _stages(tasks, folder, label, workers, scheduler, unit, previous, then,
                       timeout_s)  # fmt: skip
    except BaseException as exc:  # from here on the batch ran: the CLI says what was kept
        exc.batch_started = True
        raise


def _stages(tasks: Sequence[Task], folder: Path, label: str, workers: int | None,
            scheduler: str | None, unit: str, previous: Path | None,
            then: Callable[[list[Any]], Sequence[Task]] | None, timeout_s: float
            ) -> list[Any]:  # fmt: skip
    """run_batch once its input is checked: the tasks, then the follow-up ones."""
    with contextlib.ExitStack() as stack:
        opened: list[Any] = []

        def cluster() -> Any:  # started only if some task must run: a resume may need none
            if not opened:
                opened.append(stack.enter_context(client(workers, scheduler)))
            return opened[0]

        done = _stage(tasks, folder, label, unit, previous, cluster, scheduler, timeout_s)
        if then is None:
            return done
        more = list(then(done))
        return done + _stage(more, folder, label, "tasks", previous, cluster, scheduler,
                             timeout_s)  # fmt: skip


def _stage(
    tasks: Sequence[Task],
    folder: Path,
    label: str,
    unit: str,
    previous: Path | None,
    cluster: Callable[[], Any],
    scheduler: str | None,
    timeout_s: float,
) -> list[Any]:
    """run_batch's tasks or its follow-up ones: adopt the finished, run the rest."""
    keys = [t.key for t in tasks]
    if len(set(keys)) != len(keys):
        raise ValueError(f"{label}: two tasks have the same spec")
    batch = batch_digest(keys)
    results: dict[str, Any] = {}
    todo, refused = [], []
    for t in tasks:
        result, why = _restored(t, folder, batch)
        if why and previous is not None and (previous / f"{t.key}{DONE_SUFFIX}").exists():
            result, why = _restored(t, previous, batch)
            if why:
                refused.append(f"{_brief(t.spec)}: {why}")
            else:
                _adopt(previous, folder, t.key)
        if why:
            todo.append(t)
        else:
            results[t.key] = result
    if refused:
        print(f"{label}: {len(refused)} earlier run(s) not adopted, run again:\n  "
              + "\n  ".join(refused), file=sys.stderr, flush=True)  # fmt: skip
    failures: list[tuple[dict, str]] = []
    with Progress(len(tasks), label, unit) as bar:
        bar.update(len(results))
        if todo:
            where = scheduler or "the embedded cluster"
            _gather(cluster(), todo, folder, batch, results, failures, bar, where, timeout_s)
    if failures:
        raise BatchError(label, failures, len(tasks))
    return [results[t.key] for t in tasks]


class NoWorkers(AuvsimError):
    """The cluster has had no worker for longer than the stated time."""


def _gather(c, todo: list[Task], folder: Path, batch: str, results: dict, failures: list, bar,
            where: str, timeout_s: float) -> None:  # fmt: skip
    from distributed import as_completed

    futures = {
        c.submit(
            _execute, t.function, t.argument, str(folder), t.key, batch, key=f"auvsim-{t.key}",
            pure=False,  # a raising task is not retried; a dead worker's task is (Dask's own)
        ): t
        for t in todo
    }  # fmt: skip
    watch = _Watch(c, {f"auvsim-{t.key}": t for t in todo}, where, timeout_s)
    finishing = as_completed(futures)
    left, looked = len(futures), time.monotonic()
    while left:
        # polled, not a blocking wait: Ctrl-C then lands in time.sleep, not in Dask's loop
        done = finishing.next_batch(block=False)
        if not done:
            time.sleep(WAKE_S)
        left -= len(done)
        for future in done:
            task = futures[future]
            watch.finished(f"auvsim-{task.key}")
            try:
                out = future.result()
            except Exception as exc:  # a defect in the task, or its workers kept dying
                out = _Refused(f"{type(exc).__name__}: {exc}")
            if isinstance(out, _Refused):
                failures.append((task.spec, out.error))
                bar.advance()
                continue
            text, files = out
            if files is not None:  # ran where the folder is not: write what came back
                written = {}
                for name, data in files.items():
                    path = folder / name
                    path.parent.mkdir(parents=True, exist_ok=True)
                    atomic_write(path, lambda f, d=data: f.write(d), "wb")
                    written[name] = _fingerprint(path)
                _mark_done(folder, batch, task.key, text, written)
            results[task.key] = task.restore(json.loads(text))
            bar.advance()
        if left and time.monotonic() - looked >= POLL_S:  # look at the cluster
            watch.check(bar)
            looked = time.monotonic()


class _Watch:
    """What the cluster does while a batch waits: no worker for `timeout_s` is an error
    naming the scheduler; once a task has finished, one executing LONG_FACTOR times longer
    than the median finished one is named on the progress line (a queued task is not
    running, and before any finished there is no measure of slow)."""

    def __init__(self, c, tasks: dict[str, Task], where: str, timeout_s: float):
        self.c, self.tasks, self.where, self.timeout_s = c, tasks, where, timeout_s
        self.started: dict[str, float] = {}
        self.durations: list[float] = []
        self.last_worker = time.monotonic()

    def finished(self, key: str) -> None:
        start = self.started.pop(key, None)
        if start is not None:
            self.durations.append(time.monotonic() - start)

    def check(self, bar: Progress) -> None:
        now = time.monotonic()
        try:
            workers, executing = self.c.run_on_scheduler(_executing)
        except Exception:  # the scheduler itself is gone: as good as no worker
            workers, executing = 0, {}
        if workers:
            self.last_worker = now
        elif now - self.last_worker > self.timeout_s:
            raise NoWorkers(
                f"no Dask worker at {self.where} for {self.timeout_s:g} s while "
                f"{len(self.tasks) - len(self.durations)} task(s) wait: start workers "
                f"(`dask worker <scheduler address>`), run without --scheduler for the "
                f"embedded cluster, or set {NO_WORKER_ENV} to wait longer"
            )
        running = {k: s for k, s in executing.items() if k in self.tasks}
        for k, seconds in running.items():
            self.started.setdefault(k, now - seconds)
        if not self.durations:
            return
        expected = LONG_FACTOR * statistics.median(self.durations)
        slow = sorted((now - self.started[k], k) for k in running
                      if now - self.started[k] > expected)  # fmt: skip
        detail = ", ".join(f"{_brief(self.tasks[k].spec)} ({s:.0f} s)" for s, k in slow[-3:])
        bar.set_detail(f"still running: {detail}" if detail else "")


def _executing(dask_scheduler) -> tuple[int, dict[str, float]]:
    """On the scheduler: how many workers it has, and the tasks executing on them (not
    merely queued there) with the seconds each has run, as the workers' heartbeats said."""
    return len(dask_scheduler.workers), {
        str(ts.key): seconds
        for ws in dask_scheduler.workers.values()
        for ts, seconds in ws.executing.items()
    }


def forget_done(folder: Path) -> None:
    """Remove the done marks from a finished batch's folder (the engine's, not the
    result's)."""
    for p in Path(folder).glob(f"*{DONE_SUFFIX}"):
        p.unlink()

"""Batches on Dask: every batch (paper, tune, compare) runs its tasks through one engine.

By default an embedded dask.distributed LocalCluster sized to the machine (processes, one
thread each: the simulator is single-threaded Python and numba); `scheduler` (the CLI's
--scheduler, or the environment's DASK_SCHEDULER_ADDRESS) sends the same tasks to an existing
cluster instead. Workers there must run the same auvsim (tasks are module-level functions,
pickled by name).

A task carries a key (the digest of its spec: what it runs, not where), its spec (reported
when it fails) and a module-level function of (argument, folder). The function writes its
files into `folder` on the worker, then returns a small summary; the engine then writes
`<key>.auvsim-done.pkl` (the summary) beside them, last, so a folder that holds it holds the
whole run. A worker
that cannot see the client's folder (another machine) writes into a temporary folder and the
files travel back with the summary. Finished tasks found in the folder are not run again
(resume). A worker that dies mid-task (SIGKILL) costs that task only: the scheduler runs it
again elsewhere; a task that raises is reported with its spec after the others have finished.
Results come back in task order, so where a task ran changes nothing.
"""

import contextlib
import hashlib
import json
import logging
import os
import signal
import tempfile
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from auvsim.errors import AuvsimError, InputError
from auvsim.outputs import atomic_write
from auvsim.progress import Progress

SCHEDULER_ENV = "DASK_SCHEDULER_ADDRESS"
DONE_SUFFIX = ".auvsim-done.pkl"
MAX_WORKERS = 64
PARENT_POLL_S = 0.5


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


def _execute(function: Callable[[Any, Path], Any], argument: Any, folder: str, key: str):
    """On a worker: run the task into `folder` if this machine sees it, else into a temporary
    folder whose files go back with the summary."""
    target = Path(folder)
    if target.is_dir():
        summary = function(argument, target)
        _mark_done(target, key, summary)
        return summary, None
    with tempfile.TemporaryDirectory(prefix="auvsim-task-") as tmp:
        summary = function(argument, Path(tmp))
        files = {
            p.relative_to(tmp).as_posix(): p.read_bytes()
            for p in sorted(Path(tmp).rglob("*"))
            if p.is_file()
        }
    return summary, files


def _mark_done(folder: Path, key: str, summary: Any) -> None:
    import pickle

    atomic_write(folder / f"{key}{DONE_SUFFIX}", lambda f: f.write(pickle.dumps(summary)), "wb")


def finished(folder: Path, key: str) -> tuple[bool, Any]:
    """(True, summary) if the task of `key` has finished into `folder` before."""
    import pickle

    path = folder / f"{key}{DONE_SUFFIX}"
    try:
        return True, pickle.loads(path.read_bytes())
    except (OSError, pickle.UnpicklingError, EOFError, AttributeError, ImportError):
        return False, None


def run_batch(
    tasks: Sequence[Task],
    folder: Path,
    label: str,
    workers: int | None = None,
    scheduler: str | None = None,
    unit: str = "runs",
) -> list[Any]:
    """Every task's summary, in task order; each task writes its files into `folder`.

    Tasks already finished in `folder` are not run again. Raises BatchError after the rest
    have finished if any task raised (the finished ones stay in `folder`)."""
    folder = Path(folder)
    keys = [t.key for t in tasks]
    if len(set(keys)) != len(keys):
        raise ValueError(f"{label}: two tasks have the same spec")
    results: dict[str, Any] = {}
    todo = []
    for t in tasks:
        done, summary = finished(folder, t.key)
        if done:
            results[t.key] = summary
        else:
            todo.append(t)
    failures: list[tuple[dict, str]] = []
    with Progress(len(tasks), label, unit) as bar:
        bar.update(len(results))
        if todo:
            with client(workers, scheduler) as c:
                _gather(c, todo, folder, results, failures, bar)
    if failures:
        raise BatchError(label, failures, len(tasks))
    return [results[k] for k in keys]


def _gather(c, todo: list[Task], folder: Path, results: dict, failures: list, bar) -> None:
    from distributed import as_completed

    futures = {
        c.submit(
            _execute, t.function, t.argument, str(folder), t.key, key=f"auvsim-{t.key}",
            pure=False,  # a raising task is not retried; a dead worker's task is (Dask's own)
        ): t
        for t in todo
    }  # fmt: skip
    for future in as_completed(futures):
        task = futures[future]
        try:
            summary, files = future.result()
        except Exception as exc:  # the task's own error, or its workers kept dying
            failures.append((task.spec, f"{type(exc).__name__}: {exc}"))
            bar.advance()
            continue
        if files is not None:  # ran where the folder is not: write what came back
            for name, data in files.items():
                path = folder / name
                path.parent.mkdir(parents=True, exist_ok=True)
                atomic_write(path, lambda f, d=data: f.write(d), "wb")
            _mark_done(folder, task.key, summary)
        results[task.key] = summary
        bar.advance()


def forget_done(folder: Path) -> None:
    """Remove the done marks from a finished batch's folder (the engine's, not the
    result's)."""
    for p in Path(folder).glob(f"*{DONE_SUFFIX}"):
        p.unlink()

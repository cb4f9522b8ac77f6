"""The Dask batch engine: where a run ran changes nothing; a killed worker costs nothing; a
failed run is named and loses no other; a re-run resumes; a stopped batch's runs survive for
--resume and only for it."""

import hashlib
import json
import operator
import os
import pickle
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from auvsim.experiments.montecarlo import Case, run_case, run_cases
from auvsim.outputs import keep_for_resume, previous_staging, result_set
from auvsim.workers import (
    DONE_SUFFIX,
    QUIET_CLUSTER,
    BatchError,
    Task,
    run_batch,
    scheduler_address,
    spec_digest,
)
from tests.batch_tasks import (
    refuse_input,
    short_scenario,
    sleep_then_square,
    square,
    square_noted,
    square_or_fail,
    total,
)

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent


def _cases(scenario: Path) -> list[Case]:
    return [Case(str(scenario), c, "sailfish", k, None) for k in (0, 1) for c in ("pid", "mfac")]


def _canon(summaries: list[dict]) -> list[str]:
    # JSON text keeps every float's repr (and NaN), so equal text is bit-identical metrics
    return [json.dumps(s["metrics"], sort_keys=True) for s in summaries]


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    """The runs in this process, one after another: the answer every cluster must give."""
    folder = tmp_path_factory.mktemp("serial")
    scenario = short_scenario(folder)
    return scenario, [run_case(c, folder) for c in _cases(scenario)]


def test_a_local_cluster_gives_the_serial_metrics(serial, tmp_path):
    scenario, expected = serial
    runs = tmp_path / "runs"
    runs.mkdir()
    got = run_cases(_cases(scenario), runs, workers=2, scheduler=None)
    assert _canon(got) == _canon(expected)
    # seeds 0 and 1 differ (the test could not pass on a scenario without random parts)
    assert _canon(expected)[0] != _canon(expected)[2]
    # each run's summary was written by its worker, beside its done mark
    for c, summary in zip(_cases(scenario), got, strict=True):
        key = spec_digest({k: v for k, v in summary.items() if k != "metrics"})
        assert json.loads((runs / f"{key}.json").read_text())["seed"] == c.seed
        assert (runs / f"{key}.auvsim-done.json").is_file()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _start(args: list[str], log: Path) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.Popen(args, stdout=log.open("w"), stderr=subprocess.STDOUT, env=env)


def test_a_killed_worker_of_an_external_cluster_costs_nothing(serial, tmp_path):
    """A `dask scheduler` and two `dask worker` processes on loopback; one worker is killed
    (SIGKILL) while it runs a task: the batch completes, with the serial run's metrics."""
    from distributed import Client

    scenario, expected = serial
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = [_start([str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port",
                     str(port), "--no-dashboard"], tmp_path / "scheduler.log")]  # fmt: skip
    try:
        workers = [
            _start([str(BIN / "dask"), "worker", address, "--nthreads", "1", "--no-nanny",
                    "--no-dashboard", "--host", "127.0.0.1"], tmp_path / f"worker{i}.log")
            for i in range(2)
        ]  # fmt: skip
        procs += workers
        with Client(address, timeout="60s") as watcher:
            watcher.wait_for_workers(2, timeout=120)
            runs = tmp_path / "runs"
            runs.mkdir()
            cases = _cases(scenario)
            box: dict = {}
            batch = threading.Thread(
                target=lambda: box.update(got=run_cases(cases, runs, None, address))
            )
            batch.start()
            pids = watcher.run(os.getpid)  # worker address -> pid
            deadline = time.monotonic() + 120
            busy = {}
            while not busy:
                assert time.monotonic() < deadline, "no worker ever took a task"
                busy = {w: t for w, t in watcher.processing().items() if t}
                time.sleep(0.05)
            victim = next(iter(busy))
            os.kill(pids[victim], signal.SIGKILL)
            batch.join(timeout=300)
            assert not batch.is_alive(), "the batch did not finish after the kill"
        assert _canon(box["got"]) == _canon(expected)
        killed = [w for w in workers if w.poll() is not None]
        assert len(killed) == 1 and killed[0].returncode == -signal.SIGKILL
    finally:
        for p in procs:
            if p.poll() is None:
                p.terminate()
        for p in procs:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()


def test_a_failed_task_is_named_and_the_others_are_kept_and_not_rerun(tmp_path):
    folder = tmp_path / "runs"
    folder.mkdir()
    tasks = [Task({"x": x}, square_or_fail, x) for x in range(5)]
    with pytest.raises(BatchError) as caught:
        run_batch(tasks, folder, "test batch", workers=1)
    assert len(caught.value.failures) == 1
    spec, error = caught.value.failures[0]
    assert spec == {"x": 3} and "three is refused" in error and '{"x": 3}' in str(caught.value)
    assert sorted(p.name for p in folder.glob("square_*")) == [f"square_{x}.txt" for x in
                                                               (0, 1, 2, 4)]  # fmt: skip
    # the re-run runs only the failed task (now with a function that accepts it); each task
    # runs in a folder of its own inside `folder`, so square's log is in `folder`
    calls = (folder / "calls.log").read_text().split()[::2]
    assert sorted(calls) == ["0", "1", "2", "4"]
    again = [Task({"x": x}, square, x) for x in range(5)]
    assert run_batch(again, folder, "test batch", workers=1) == [0, 1, 4, 9, 16]
    calls = (folder / "calls.log").read_text().split()[::2]
    assert sorted(calls) == ["0", "1", "2", "3", "4"]


def test_the_results_come_back_in_task_order_whatever_finishes_first(tmp_path):
    tasks = [Task({"x": x}, square, x) for x in (7, 2, 5, 0, 3, 9)]
    assert run_batch(tasks, tmp_path, "order", workers=2) == [49, 4, 25, 0, 9, 81]


def _sum_of(done: list[int]) -> list[Task]:
    return [Task({"sum of": done}, total, done)]


def test_follow_up_tasks_get_the_first_summaries_and_run_on_the_same_workers(tmp_path):
    folder = tmp_path / "runs"
    folder.mkdir()
    tasks = [Task({"x": x}, square, x) for x in (3, 1, 2)]
    assert run_batch(tasks, folder, "t", workers=1, then=_sum_of) == [9, 1, 4, 14]
    assert (folder / "total.txt").read_text() == "14"
    calls = [line.split() for line in (folder / "calls.log").read_text().splitlines()]
    assert sorted(c[0] for c in calls[:3]) == ["1", "2", "3"] and calls[3][0] == "total"
    # one worker process for both stages: the follow-up tasks start no second cluster
    assert len({c[1] for c in calls}) == 1
    # a re-run adopts both stages' done marks and calls nothing again
    assert run_batch(tasks, folder, "t", workers=1, then=_sum_of) == [9, 1, 4, 14]
    assert len((folder / "calls.log").read_text().splitlines()) == 4


def test_two_tasks_of_one_spec_are_refused(tmp_path):
    with pytest.raises(ValueError, match="same spec"):
        run_batch([Task({"x": 1}, square, 1), Task({"x": 1}, square, 2)], tmp_path, "t")


def _stopped_batch(tmp_path: Path, xs=range(4)) -> tuple[Path, Path]:
    """A result set whose batch of squares finished, then was stopped (Ctrl-C): its kept
    staging folder and the --out it was for."""
    out = tmp_path / "result"
    with pytest.raises(KeyboardInterrupt) as caught, result_set(out, "test") as staging:
        keep_for_resume(staging, f"runs/*{DONE_SUFFIX}")
        (staging / "runs").mkdir()
        run_batch(_squares(tmp_path, xs), staging / "runs", "t", workers=1)
        raise KeyboardInterrupt
    assert not out.exists()
    (kept,) = tmp_path.glob(".result.auvsim-staging-*")
    assert caught.value.resumable_staging == kept
    return kept, out


def _squares(tmp_path: Path, xs) -> list[Task]:
    # a summary is read back as an int, or raises (as a dataclass does on a field it lacks)
    return [Task({"x": x}, square_noted, (x, str(tmp_path / "calls.log")), operator.index)
            for x in xs]  # fmt: skip


def _resume(out: Path, xs=range(4)) -> list:
    with result_set(out, "test", resume=True) as staging:
        (staging / "runs").mkdir()
        previous = previous_staging(staging)
        return run_batch(_squares(out.parent, xs), staging / "runs", "t", workers=1,
                         previous=previous and previous / "runs")  # fmt: skip


def _calls(tmp_path: Path) -> list[str]:
    return [line.split()[0] for line in (tmp_path / "calls.log").read_text().splitlines()]


def test_a_resumed_batch_adopts_its_checked_runs_and_runs_nothing_again(tmp_path):
    kept, out = _stopped_batch(tmp_path)
    mark = json.loads(next((kept / "runs").glob(f"*{DONE_SUFFIX}")).read_text())
    (name, fingerprint), = mark["files"].items()
    data = (kept / "runs" / name).read_bytes()
    assert fingerprint == {"size": len(data), "sha256": hashlib.sha256(data).hexdigest()}
    assert _resume(out) == [0, 1, 4, 9]
    assert sorted(_calls(tmp_path)) == ["0", "1", "2", "3"]  # each ran once only
    assert sorted(p.name for p in (out / "runs").glob("square_*")) == [
        f"square_{x}.txt" for x in range(4)]  # fmt: skip
    assert [p.name for p in tmp_path.iterdir() if p.name != "calls.log"] == ["result"]


def _sealed(mark: dict) -> dict:
    """A mark whose seal a forger recomputed (an independent SHA-256 of its canonical JSON)."""
    rest = {k: v for k, v in mark.items() if k != "seal"}
    text = json.dumps(rest, sort_keys=True, separators=(",", ":"))
    return {**rest, "seal": hashlib.sha256(text.encode()).hexdigest()}


@pytest.mark.parametrize("attack", ["tampered output", "truncated mark", "pickle as mark",
                                    "mark of another batch", "edited summary",
                                    "mark naming no files", "sealed mark naming no files",
                                    "summary not JSON", "summary of another kind"])  # fmt: skip
def test_a_run_whose_done_mark_does_not_check_out_is_run_again_never_adopted(
    tmp_path, capfd, attack
):
    kept, out = _stopped_batch(tmp_path)
    runs = kept / "runs"
    victim = _squares(tmp_path, [2])[0].key
    mark = runs / f"{victim}{DONE_SUFFIX}"
    if attack == "tampered output":
        (runs / "square_2.txt").write_text("5")  # the same size, another content
        why = "square_2.txt is missing or changed"
    elif attack == "truncated mark":
        mark.write_bytes(mark.read_bytes()[:40])
        why = "is not a valid done mark"
    elif attack == "pickle as mark":  # loading it would make a file: it must never be loaded
        mark.write_bytes(pickle.dumps(Evil(str(tmp_path / "pwned"))))
        why = "is not a valid done mark"
    elif attack == "mark of another batch":
        other = _sealed({**json.loads(mark.read_text()), "batch": spec_digest({"tasks": ["x"]})})
        mark.write_text(json.dumps(other))
        why = "belongs to another batch"
    elif attack == "edited summary":  # 4 -> 999, every file intact
        mark.write_text(json.dumps({**json.loads(mark.read_text()), "summary": "999"}))
        why = "its seal does not match"
    elif "naming no files" in attack:  # and its file gone: a run counted with no data
        (runs / "square_2.txt").unlink()
        edited = {**json.loads(mark.read_text()), "files": {}}
        mark.write_text(json.dumps(_sealed(edited) if attack.startswith("sealed") else edited))
        why = "names no file" if attack.startswith("sealed") else "its seal does not match"
    else:  # sealed, so only reading it back can fail
        summary = "{not json" if attack == "summary not JSON" else '{"extra": 1}'
        mark.write_text(json.dumps(_sealed({**json.loads(mark.read_text()), "summary": summary})))
        why = "its summary cannot be read back"
    capfd.readouterr()
    assert _resume(out) == [0, 1, 4, 9]
    err = capfd.readouterr().err
    assert "not adopted, run again" in err and why in err, err
    assert sorted(_calls(tmp_path)) == ["0", "1", "2", "2", "3"]  # only the victim again
    assert (out / "runs" / "square_2.txt").read_text() == "4"
    assert not (tmp_path / "pwned").exists()
    assert "Traceback" not in err


def test_a_stopped_batch_reached_through_a_link_is_neither_adopted_nor_moved(tmp_path, capfd):
    """The user moved the stopped batch's runs into a folder of theirs and linked it back:
    nothing there is adopted, moved or deleted; every run is run again."""
    kept, out = _stopped_batch(tmp_path)
    user = tmp_path / "elsewhere" / "userruns"
    user.parent.mkdir()
    (kept / "runs").rename(user)
    (kept / "runs").symlink_to(user)
    (user / "my_notes.txt").write_text("x")
    before = {p.name: p.read_bytes() for p in user.iterdir()}
    capfd.readouterr()
    assert _resume(out) == [0, 1, 4, 9]
    err = capfd.readouterr().err
    assert "reached through a symbolic link" in err, err
    assert {p.name: p.read_bytes() for p in user.iterdir()} == before
    assert sorted(_calls(tmp_path)) == ["0", "0", "1", "1", "2", "2", "3", "3"]
    assert not (out / "runs" / "my_notes.txt").exists()


def test_a_resume_deletes_only_the_engines_own_temporary_files(tmp_path):
    kept, out = _stopped_batch(tmp_path)
    (kept / "runs" / ".keep.tmp").write_text("keep")  # the user's, only named like one
    # as atomic_write names its temporary file, left by a kill mid-write
    (kept / "runs" / ".report.md.k2j3h4l5.auvsim-tmp").write_text("half")
    assert _resume(out) == [0, 1, 4, 9]
    (aside,) = tmp_path.glob("result.not-adopted-*")
    assert (aside / "runs" / ".keep.tmp").read_text() == "keep"
    assert not list(tmp_path.rglob("*.auvsim-tmp"))
    assert not (out / "runs" / ".keep.tmp").exists()


class Evil:
    """Unpickling it creates a file (as a hostile pickle could do anything)."""

    def __init__(self, path: str):
        self.path = path

    def __reduce__(self):
        return (Path.touch, (Path(self.path),))


def test_a_foreign_file_in_a_stopped_batch_is_neither_published_nor_deleted(tmp_path, capfd):
    kept, out = _stopped_batch(tmp_path)
    (kept / "runs" / "planted.txt").write_text("not auvsim's")
    (kept / "report.md").write_text("not auvsim's either")
    assert _resume(out) == [0, 1, 4, 9]
    assert not (out / "runs" / "planted.txt").exists() and not (out / "report.md").exists()
    (aside,) = tmp_path.glob("result.not-adopted-*")
    assert (aside / "runs" / "planted.txt").read_text() == "not auvsim's"
    assert (aside / "report.md").read_text() == "not auvsim's either"
    assert str(aside) in capfd.readouterr().err
    assert sorted(_calls(tmp_path)) == ["0", "1", "2", "3"]


def test_a_failed_batch_keeps_its_staging_only_if_something_can_be_resumed(tmp_path):
    # every run fails: nothing to resume, so nothing is left
    out = tmp_path / "nothing"
    with pytest.raises(BatchError) as caught, result_set(out, "test") as staging:
        keep_for_resume(staging, f"runs/*{DONE_SUFFIX}")
        (staging / "runs").mkdir()
        run_batch([Task({"x": 3}, square_or_fail, 3)], staging / "runs", "t", workers=1)
    assert getattr(caught.value, "resumable_staging", None) is None
    assert list(tmp_path.iterdir()) == []
    # one of two fails: the other is kept, for --resume only
    out = tmp_path / "some"
    with pytest.raises(BatchError) as caught, result_set(out, "test") as staging:
        keep_for_resume(staging, f"runs/*{DONE_SUFFIX}")
        (staging / "runs").mkdir()
        run_batch([Task({"x": x}, square_or_fail, x) for x in (1, 3)], staging / "runs", "t",
                  workers=1)  # fmt: skip
    (kept,) = tmp_path.glob(".some.auvsim-staging-*")
    assert caught.value.resumable_staging == kept
    with result_set(out, "test") as staging:  # a run without --resume removes it
        pass
    assert list(tmp_path.glob(".some.auvsim-staging-*")) == []


def test_a_resume_stopped_before_it_adopted_anything_keeps_the_stopped_batch(tmp_path):
    _, out = _stopped_batch(tmp_path)
    with pytest.raises(KeyboardInterrupt) as caught, result_set(out, "test", resume=True) as s:
        keep_for_resume(s, f"runs/*{DONE_SUFFIX}")
        raise KeyboardInterrupt
    (again,) = tmp_path.glob(".result.auvsim-staging-*")
    assert caught.value.resumable_staging == again
    assert len(list((again / "runs").glob(f"*{DONE_SUFFIX}"))) == 4
    assert _resume(out) == [0, 1, 4, 9] and sorted(_calls(tmp_path)) == ["0", "1", "2", "3"]


def test_a_result_set_without_the_mark_still_leaves_nothing(tmp_path):
    with pytest.raises(KeyboardInterrupt), result_set(tmp_path / "o", "test") as staging:
        (staging / "half.txt").write_text("x")
        raise KeyboardInterrupt
    assert list(tmp_path.iterdir()) == []


def test_the_scheduler_comes_from_the_flag_then_the_environment(monkeypatch):
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", "tcp://10.0.0.1:8786")
    assert scheduler_address(None) == "tcp://10.0.0.1:8786"
    assert scheduler_address("tcp://127.0.0.1:9") == "tcp://127.0.0.1:9"
    monkeypatch.delenv("DASK_SCHEDULER_ADDRESS")
    assert scheduler_address(None) is None


@pytest.mark.parametrize("address", ["nonsense", "http://[::1", "tcp://host", ":8786"])
def test_a_scheduler_address_of_the_wrong_form_is_refused_naming_its_source(monkeypatch, address):
    """Found by attack: these gave a ValueError traceback, and the environment variable's
    address was blamed on a --scheduler flag never given."""
    from auvsim.errors import InputError

    with pytest.raises(InputError, match="--scheduler must be a scheduler address"):
        scheduler_address(address)
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", address)
    with pytest.raises(InputError, match="DASK_SCHEDULER_ADDRESS must be a scheduler address"):
        scheduler_address(None)


def test_an_unreachable_scheduler_is_a_clear_error(tmp_path):
    from auvsim.errors import InputError

    address = f"tcp://127.0.0.1:{_free_port()}"
    with pytest.raises(InputError, match="no Dask scheduler answers"):
        run_batch([Task({"x": 1}, square, 1)], tmp_path, "t", scheduler=address)


@pytest.mark.parametrize(("sent", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)],
                         ids=["ctrl_c", "term"])  # fmt: skip
def test_ctrl_c_keeps_the_finished_runs_and_resume_does_not_run_them_again(tmp_path, sent, code):
    """Ctrl-C reaches the whole process group; SIGTERM (`timeout`, `docker stop`) only the
    command: both keep the finished runs and say how to go on."""
    scenario = short_scenario(tmp_path)
    out = tmp_path / "cmp"
    command = [sys.executable, "-m", "auvsim.cli", "compare", str(scenario), "--seeds", "4",
               "--controllers", "pid", "--workers", "1", "--out", str(out)]  # fmt: skip
    proc = subprocess.Popen(
        command, stderr=subprocess.PIPE, text=True,
        env={**os.environ, "AUVSIM_PROGRESS_EVERY_S": "0", "PYTHONPATH": str(ROOT)},
        preexec_fn=lambda: (signal.signal(signal.SIGINT, signal.SIG_DFL), os.setpgrp()),
    )  # fmt: skip
    for line in proc.stderr:  # wait until two runs are done, then Ctrl-C (the whole group)
        if line.startswith("auvsim compare: 2/4"):
            break
    if sent == signal.SIGINT:
        os.killpg(proc.pid, sent)
    else:
        proc.send_signal(sent)
    rest = proc.stderr.read()
    assert proc.wait(timeout=120) == code
    assert "kept for a re-run with --resume" in rest and "Traceback" not in rest, rest
    assert not out.exists()
    (staging,) = tmp_path.glob(".cmp.auvsim-staging-*")
    # the message gives the exact command that goes on
    assert f"auvsim {' '.join(command[3:])} --resume" in rest, rest
    kept = {p.name: p.stat().st_mtime_ns for p in (staging / "runs").glob("*.json")
            if not p.name.endswith(DONE_SUFFIX)}  # fmt: skip
    assert 2 <= len(kept) < 4
    done = subprocess.run([*command, "--resume"], capture_output=True, text=True, timeout=600,
                          env={**os.environ, "PYTHONPATH": str(ROOT)})  # fmt: skip
    assert done.returncode == 0, done.stderr
    after = {p.name: p.stat().st_mtime_ns for p in (out / "runs").glob("*.json")}
    assert len(after) == 4 and all(after[name] == t for name, t in kept.items())
    assert list(tmp_path.glob(".cmp.auvsim-staging-*")) == []


def test_a_cluster_whose_workers_all_close_mid_batch_is_a_clear_error(tmp_path, monkeypatch):
    """A LocalCluster of one worker, closed while the batch runs: no hang, an error that
    names the scheduler and what to do, within the stated time."""
    from distributed import LocalCluster

    from auvsim.workers import NoWorkers

    monkeypatch.setenv("AUVSIM_NO_WORKER_TIMEOUT_S", "3")
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address="127.0.0.1:0") as cluster:  # fmt: skip
        address = cluster.scheduler_address
        box: dict = {}

        def batch() -> None:
            tasks = [Task({"x": x}, sleep_then_square, x) for x in range(8)]
            try:
                run_batch(tasks, tmp_path, "t", scheduler=address)
            except Exception as exc:
                box["error"] = exc

        thread = threading.Thread(target=batch)
        thread.start()
        time.sleep(2.5)  # the batch is under way
        cluster.scale(0)
        thread.join(timeout=60)
        assert not thread.is_alive(), "the batch hangs with no worker"
    error = box.get("error")
    assert isinstance(error, NoWorkers), error
    assert address in str(error) and "dask worker" in str(error)
    assert "AUVSIM_NO_WORKER_TIMEOUT_S" in str(error)


def test_a_scheduler_with_no_worker_is_a_clear_error(tmp_path, monkeypatch):
    from auvsim.workers import NoWorkers

    monkeypatch.setenv("AUVSIM_NO_WORKER_TIMEOUT_S", "2")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    scheduler = _start([str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port",
                        str(port), "--no-dashboard"], tmp_path / "scheduler.log")  # fmt: skip
    try:
        start = time.monotonic()
        with pytest.raises(NoWorkers, match=f"no Dask worker at {address} for 2 s"):
            run_batch([Task({"x": 1}, square, 1)], tmp_path, "t", scheduler=address)
        assert time.monotonic() - start < 60
    finally:
        scheduler.terminate()
        scheduler.wait(timeout=30)


@pytest.mark.parametrize("value", ["0", "-5", "nan", "inf", "soon"])
def test_a_bad_no_worker_timeout_is_refused_naming_the_variable(tmp_path, monkeypatch, value):
    from auvsim.errors import InputError

    monkeypatch.setenv("AUVSIM_NO_WORKER_TIMEOUT_S", value)
    with pytest.raises(InputError, match="AUVSIM_NO_WORKER_TIMEOUT_S must be a number"):
        run_batch([Task({"x": 1}, square, 1)], tmp_path, "t")


class _Scheduler:
    """What _executing reads of a Dask scheduler: its workers, each with the tasks it
    executes now and the seconds each has run (a task only queued on a worker is not there)."""

    def __init__(self, executing: dict[str, float]):
        class Key:
            def __init__(self, key):
                self.key = key

        class Worker:
            pass

        worker = Worker()
        worker.executing = {Key(k): seconds for k, seconds in executing.items()}
        self.workers = {"tcp://w": worker}


class _Cluster:
    def __init__(self, executing: dict[str, float]):
        self.scheduler = _Scheduler(executing)

    def run_on_scheduler(self, function):
        return function(dask_scheduler=self.scheduler)


def _watched(executing: dict[str, float], durations: list[float]) -> str:
    import io

    from auvsim.progress import Progress
    from auvsim.workers import _Watch

    slow = Task({"scenario": "lake_15", "controller": "pid", "seed": 4}, square, 1)
    quick = Task({"scenario": "lake_15", "controller": "mfac", "seed": 4}, square, 2)
    queued = Task({"scenario": "lake_15", "controller": "adrc", "seed": 4}, square, 3)
    named = {"slow": slow, "quick": quick, "queued": queued}
    cluster = _Cluster({f"auvsim-{named[n].key}": s for n, s in executing.items()})
    watch = _Watch(cluster, {f"auvsim-{t.key}": t for t in named.values()}, "here", 60.0)
    watch.durations = durations
    stream = io.StringIO()
    watch.check(Progress(3, "batch", "runs", stream=stream, every_s=0.0))
    return stream.getvalue()


def test_a_task_executing_far_beyond_the_others_is_named_on_the_progress_line():
    # one finished in 2 s: 5 x 2 s is far beyond; the queued task (not executing) is not named
    line = _watched({"slow": 30.0, "quick": 1.0}, [2.0])
    assert "still running: lake_15 pid 4 (30 s)" in line, line
    assert "mfac" not in line and "adrc" not in line, line


def test_no_task_is_called_slow_before_one_has_finished():
    assert "still running" not in _watched({"slow": 3000.0}, [])


def test_a_changing_detail_prints_no_more_often_than_the_line_rate():
    import io

    from auvsim.progress import Progress

    now = [0.0]
    stream = io.StringIO()
    bar = Progress(3, "batch", "runs", stream=stream, every_s=10.0, clock=lambda: now[0])
    for second in range(1, 131):  # a slow task's seconds change the detail every second
        now[0] = float(second)
        bar.set_detail(f"still running: x ({second} s)")
    assert len(stream.getvalue().splitlines()) == 13  # at 10, 20, ..., 130 s


def test_closing_prints_the_last_line_only_if_it_would_say_something_new():
    import io

    from auvsim.progress import Progress

    now = [0.0]
    stream = io.StringIO()
    bar = Progress(2, "batch", "runs", stream=stream, every_s=10.0, clock=lambda: now[0])
    now[0] = 12.0
    bar.advance()  # 10 s passed: a line
    bar.close()  # 1/2 was said: no second line
    assert stream.getvalue().splitlines() == ["batch: 1/2 runs (50 %), 12 s"]
    now[0] = 13.0
    bar.advance()
    bar.close()  # 2/2 is new
    assert stream.getvalue().splitlines()[-1] == "batch: 2/2 runs (100 %), 13 s"


def test_a_task_refused_on_its_input_is_reported_once_without_a_worker_traceback(
    tmp_path, capfd
):
    with pytest.raises(BatchError) as caught:
        run_batch([Task({"n": 1}, refuse_input, 1)], tmp_path, "probe", workers=1)
    assert "InputError: speed_mps must be in (0, 20]" in str(caught.value), caught.value
    assert "Compute Failed" not in capfd.readouterr().err


def _housekeeping() -> dict:
    import dask

    return {k: dask.config.get(k) for k in QUIET_CLUSTER}


def _scheduler_tick_s(dask_scheduler) -> float:
    return dask_scheduler._tick_interval


def test_the_embedded_cluster_runs_its_housekeeping_at_the_quieter_rates():
    """Its scheduler and nannies live on the command's own event loop, so Dask's default
    rates were serial CPU (issue #14): the scheduler is made with them, and the nannies hand
    them to their workers (which are other processes, with their own configuration)."""
    import dask

    from auvsim.workers import client

    assert dask.config.get("distributed.admin.tick.interval") != QUIET_CLUSTER[
        "distributed.admin.tick.interval"
    ]  # the defaults differ, so what follows can tell them apart
    with client(1) as c:
        assert c.run_on_scheduler(_scheduler_tick_s) == 1.0
        (on_worker,) = c.run(_housekeeping).values()
    assert on_worker == QUIET_CLUSTER
    assert _housekeeping() != QUIET_CLUSTER  # set for the cluster's making, not left behind


def test_the_paper_command_does_not_import_matplotlib_or_xarray():
    """The figures are drawn on the workers and no shipped scenario reads a NetCDF grid, so
    the command's serial start-up need not import either (about a second of CPU)."""
    code = ("import sys, auvsim.cli, auvsim.experiments.paper; "
            "print(sorted({'matplotlib', 'xarray'} & set(sys.modules)))")  # fmt: skip
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout  # fmt: skip
    assert out.strip() == "[]"

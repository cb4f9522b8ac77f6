"""The Dask batch engine: where a run ran changes nothing; a killed worker costs nothing; a
failed run is named and loses no other; a re-run resumes; a stopped batch's runs survive for
--resume and only for it."""

import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from auvsim.experiments.montecarlo import Case, run_case, run_cases
from auvsim.outputs import keep_for_resume, result_set
from auvsim.workers import BatchError, Task, run_batch, scheduler_address, spec_digest
from tests.batch_tasks import short_scenario, square, square_or_fail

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
        assert (runs / f"{key}.auvsim-done.pkl").is_file()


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
    # the re-run runs only the failed task (now with a function that accepts it)
    calls = (tmp_path / "calls.log").read_text().split()[::2]
    assert sorted(calls) == ["0", "1", "2", "4"]
    again = [Task({"x": x}, square, x) for x in range(5)]
    assert run_batch(again, folder, "test batch", workers=1) == [0, 1, 4, 9, 16]
    calls = (tmp_path / "calls.log").read_text().split()[::2]
    assert sorted(calls) == ["0", "1", "2", "3", "4"]


def test_the_results_come_back_in_task_order_whatever_finishes_first(tmp_path):
    tasks = [Task({"x": x}, square, x) for x in (7, 2, 5, 0, 3, 9)]
    assert run_batch(tasks, tmp_path, "order", workers=2) == [49, 4, 25, 0, 9, 81]


def test_two_tasks_of_one_spec_are_refused(tmp_path):
    with pytest.raises(ValueError, match="same spec"):
        run_batch([Task({"x": 1}, square, 1), Task({"x": 1}, square, 2)], tmp_path, "t")


def test_a_stopped_batch_is_kept_for_resume_and_only_for_it(tmp_path):
    out = tmp_path / "result"
    with pytest.raises(KeyboardInterrupt), result_set(out, "test") as staging:
        keep_for_resume(staging)
        (staging / "finished_run.txt").write_text("done")
        raise KeyboardInterrupt
    assert not out.exists()
    kept = [p for p in tmp_path.iterdir() if p.name.startswith(".result.auvsim-staging-")]
    assert len(kept) == 1
    with result_set(out, "test", resume=True) as staging:
        assert staging == kept[0] and (staging / "finished_run.txt").read_text() == "done"
    assert (out / "finished_run.txt").read_text() == "done"
    assert not (out / ".auvsim-resumable").exists()
    # without resume, a stopped batch's leftovers are removed by the next run
    with pytest.raises(KeyboardInterrupt), result_set(tmp_path / "r2", "test") as staging:
        keep_for_resume(staging)
        raise KeyboardInterrupt
    with result_set(tmp_path / "r2", "test") as staging:
        assert list(staging.iterdir()) == [staging / ".auvsim-staging"]
    assert [p.name for p in tmp_path.iterdir() if "staging" in p.name] == []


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


def test_ctrl_c_keeps_the_finished_runs_and_resume_does_not_run_them_again(tmp_path):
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
    os.killpg(proc.pid, signal.SIGINT)
    rest = proc.stderr.read()
    assert proc.wait(timeout=120) == 130
    assert "kept for a re-run with --resume" in rest and "Traceback" not in rest, rest
    assert not out.exists()
    (staging,) = tmp_path.glob(".cmp.auvsim-staging-*")
    kept = {p.name: p.stat().st_mtime_ns for p in (staging / "runs").glob("*.json")}
    assert 2 <= len(kept) < 4
    done = subprocess.run([*command, "--resume"], capture_output=True, text=True, timeout=600,
                          env={**os.environ, "PYTHONPATH": str(ROOT)})  # fmt: skip
    assert done.returncode == 0, done.stderr
    after = {p.name: p.stat().st_mtime_ns for p in (out / "runs").glob("*.json")}
    assert len(after) == 4 and all(after[name] == t for name, t in kept.items())
    assert list(tmp_path.glob(".cmp.auvsim-staging-*")) == []

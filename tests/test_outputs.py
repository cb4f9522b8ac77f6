"""Result sets (auvsim.outputs): written whole or not at all, never over foreign files, one
writer at a time, a killed run's leftovers cleaned; batch workers die with their parent."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from auvsim.errors import InputError
from auvsim.outputs import (
    MANIFEST,
    OutputBusy,
    check_destination,
    read_manifest,
    result_set,
    safe_stem,
)


def write_result(out, text="new", force=False):
    with result_set(out, "test", force) as staging:
        (staging / "a.txt").write_text(text)
        (staging / "sub").mkdir()
        (staging / "sub" / "b.txt").write_text(text)


def test_a_result_appears_whole_with_its_manifest(tmp_path):
    out = tmp_path / "res"
    write_result(out)
    assert (out / "a.txt").read_text() == "new"
    manifest = read_manifest(out)
    assert manifest["files"] == ["a.txt", "sub/b.txt"] and manifest["command"] == "test"
    assert [p.name for p in tmp_path.iterdir()] == ["res"]  # no staging, no lock left


def test_a_folder_with_foreign_files_is_never_touched(tmp_path):
    out = tmp_path / "p"
    out.mkdir()
    (out / "thesis.tex").write_text("x")
    for force in (False, True):
        with pytest.raises(InputError, match=r"did not write \(thesis.tex\)"):
            write_result(out, force=force)
    assert [p.name for p in out.iterdir()] == ["thesis.tex"]


def test_a_file_added_to_an_earlier_result_makes_it_foreign(tmp_path):
    out = tmp_path / "res"
    write_result(out)
    (out / "notes.md").write_text("mine")
    with pytest.raises(InputError, match=r"notes\.md"):
        write_result(out, force=True)
    assert (out / "notes.md").read_text() == "mine"


def test_an_earlier_result_is_replaced_only_with_force(tmp_path):
    out = tmp_path / "res"
    write_result(out, "old")
    with pytest.raises(InputError, match=r"earlier auvsim result.*--force"):
        write_result(out, "new")
    assert (out / "a.txt").read_text() == "old"
    write_result(out, "new", force=True)
    assert (out / "a.txt").read_text() == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["res"]


def test_a_failure_inside_leaves_nothing_and_the_old_result_intact(tmp_path):
    out = tmp_path / "res"
    write_result(out, "old")
    with pytest.raises(KeyboardInterrupt), result_set(out, "test", force=True) as staging:
        (staging / "a.txt").write_text("half")
        raise KeyboardInterrupt
    assert (out / "a.txt").read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["res"]


def test_an_empty_folder_is_used(tmp_path):
    out = tmp_path / "empty"
    out.mkdir()
    write_result(out)
    assert (out / "a.txt").is_file()


def test_a_second_writer_is_refused_while_the_first_writes(tmp_path):
    out = tmp_path / "res"
    with result_set(out, "first"):
        with pytest.raises(OutputBusy, match="another auvsim process is writing"):
            write_result(out)
    write_result(out, force=True)  # free again afterwards


def test_a_second_writer_in_another_process_is_refused(tmp_path):
    out = tmp_path / "res"
    code = textwrap.dedent(
        f"""
        from auvsim.outputs import result_set, OutputBusy
        try:
            with result_set({str(out)!r}, "other"):
                pass
        except OutputBusy as exc:
            print("busy:", exc)
        """
    )
    with result_set(out, "first"):
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.stdout.startswith("busy:"), done.stderr


def test_the_leftovers_of_a_killed_run_are_cleaned_by_the_next(tmp_path):
    out = tmp_path / "res"
    code = textwrap.dedent(
        f"""
        import os, signal
        from auvsim.outputs import result_set
        with result_set({str(out)!r}, "killed") as staging:
            (staging / "big.bin").write_bytes(b"0" * 100000)
            os.kill(os.getpid(), signal.SIGKILL)
        """
    )
    subprocess.run([sys.executable, "-c", code], check=False)
    left = sorted(p.name for p in tmp_path.iterdir())
    assert any(name.startswith(".res.staging-") for name in left), left
    assert not out.exists()
    write_result(out)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["res"]


def test_a_result_caught_between_its_two_renames_is_put_back(tmp_path):
    out = tmp_path / "res"
    write_result(out, "old")
    old = tmp_path / ".res.old-killed"
    old.mkdir()
    out.rename(old / "result")  # what a kill between the renames of a replacement leaves
    with pytest.raises(InputError, match="earlier auvsim result"):
        write_result(out, "new")  # the next writer restores it, then refuses without --force
    assert (out / "a.txt").read_text() == "old"
    assert not old.exists()


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda p: (p / "f").write_text("x") and p / "f", "is a file"),
        (lambda p: (p / "f").write_text("x") and p / "f" / "under", "is a file, so nothing"),
    ],
)
def test_destinations_that_cannot_be_folders_are_refused(tmp_path, make, message):
    with pytest.raises(InputError, match=message):
        check_destination(make(tmp_path))


def test_an_unwritable_parent_is_refused(tmp_path, monkeypatch):
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    # root may write anywhere, so the permission is denied the way a user would see it
    real_access = os.access
    monkeypatch.setattr(os, "access", lambda p, m: Path(p) != locked and real_access(p, m))
    with pytest.raises(InputError, match=r"no permission to write in .*locked"):
        check_destination(locked / "out")


def test_the_manifest_alone_does_not_make_a_stray_folder_ours(tmp_path):
    out = tmp_path / "res"
    out.mkdir()
    (out / MANIFEST).write_text(json.dumps({"written_by": "someone", "files": []}))
    (out / "x").write_text("x")
    with pytest.raises(InputError, match="did not write"):
        check_destination(out, force=True)


@pytest.mark.parametrize("stem", ["", "../../escaped", "a/b", ".hidden", "x" * 101, "é", None])
def test_unsafe_stems_are_refused(stem):
    with pytest.raises(InputError, match="file-name-safe string"):
        safe_stem(stem)


def test_safe_stems_pass():
    assert safe_stem("heading_change__fuzzy-adrc-mfac.v2") == "heading_change__fuzzy-adrc-mfac.v2"


def test_batch_workers_die_with_their_parent(tmp_path):
    """SIGKILL of the parent: its workers must not wait on their queue forever."""
    pids = tmp_path / "pids"
    code = textwrap.dedent(
        f"""
        import os, time
        from auvsim.workers import process_pool

        def worker_pid(_):
            return os.getpid()

        if __name__ == "__main__":
            with process_pool(2) as pool:
                found = set(pool.map(worker_pid, range(20)))
                open({str(pids)!r}, "w").write(" ".join(map(str, found)))
                time.sleep(60)
        """
    )
    script = tmp_path / "parent.py"
    script.write_text(code)
    parent = subprocess.Popen([sys.executable, str(script)])
    deadline = time.monotonic() + 60
    while not pids.exists() or not pids.read_text():
        assert time.monotonic() < deadline, "the workers never started"
        time.sleep(0.1)
    workers = [int(p) for p in pids.read_text().split()]
    parent.send_signal(signal.SIGKILL)
    parent.wait()
    deadline = time.monotonic() + 10
    alive = workers
    while alive and time.monotonic() < deadline:
        time.sleep(0.2)
        alive = [p for p in workers if _alive(p)]
    assert alive == [], f"workers {alive} outlived their parent"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # a zombie is gone for every purpose; its parent (init here) reaps it in time
    with open(f"/proc/{pid}/stat") as f:
        return f.read().split()[2] != "Z"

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
    add_to_result,
    check_destination,
    read_manifest,
    result_set,
    safe_stem,
    single_writer,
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
    assert sorted(manifest["files"]) == ["a.txt", "sub/b.txt"] and manifest["folders"] == ["sub"]
    assert manifest["files"]["a.txt"]["size"] == 3 and manifest["command"] == "test"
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
    assert any(name.startswith(".res.auvsim-staging-") for name in left), left
    assert not out.exists()
    write_result(out)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["res"]


def test_a_result_caught_between_its_two_renames_is_put_back(tmp_path):
    out = tmp_path / "res"
    write_result(out, "old")
    old = tmp_path / ".res.auvsim-old-killed"
    old.mkdir()
    (old / ".auvsim-staging").touch()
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
    (out / MANIFEST).write_text(json.dumps({"written_by": "someone", "files": {}, "folders": []}))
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
        from auvsim.workers import client

        if __name__ == "__main__":
            with client(2) as c:
                found = set(c.run(os.getpid).values())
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


# -- what the attack of this change found (each was a way to lose a file) ------------
def test_files_that_appear_in_out_during_the_work_are_kept(tmp_path):
    out = tmp_path / "res"
    with pytest.raises(InputError, match=r"changed while auvsim worked.*result is in"):
        with result_set(out, "test") as staging:
            (staging / "a.txt").write_text("new")
            out.mkdir()
            (out / "notes.txt").write_text("mine")  # e.g. a figure plotted there meanwhile
    assert (out / "notes.txt").read_text() == "mine"
    kept = [p for p in tmp_path.iterdir() if p.name.startswith("res.new-")]
    assert len(kept) == 1 and (kept[0] / "a.txt").read_text() == "new"


def test_glob_characters_in_the_name_clean_nothing_else(tmp_path):
    """`--out 'run[1]'` must not take another run's staging (of run1) for its own."""
    other = tmp_path / ".run1.auvsim-staging-x"
    other.mkdir()
    (other / ".auvsim-staging").touch()  # a live run's staging is marked too
    (other / "important.txt").write_text("x")
    write_result(tmp_path / "run[1]")
    assert (other / "important.txt").read_text() == "x"


def test_unmarked_leftover_lookalikes_are_not_deleted(tmp_path):
    lookalike = tmp_path / ".res.auvsim-staging-mine"
    lookalike.mkdir()
    (lookalike / "x").write_text("x")
    write_result(tmp_path / "res")
    assert (lookalike / "x").read_text() == "x"


@pytest.mark.parametrize("kind", ["file", "symlink"])
def test_a_lock_file_name_that_is_taken_is_refused_not_overwritten(tmp_path, kind):
    target = tmp_path / "important.txt"
    target.write_text("thesis")
    lock = tmp_path / ".res.auvsim-lock"
    if kind == "file":
        lock.write_text("mine")
    else:
        lock.symlink_to(target)
    with pytest.raises(InputError, match="not auvsim's lock file"):
        write_result(tmp_path / "res")
    assert target.read_text() == "thesis"
    assert lock.is_symlink() or lock.read_text() == "mine"


@pytest.mark.parametrize(
    "tamper",
    [
        lambda out: (out / "a.txt").write_text("replaced by the user, same name"),
        lambda out: (out / "sub" / MANIFEST).write_text("a user file with that name"),
        lambda out: (out / "link").symlink_to(out.parent),
        lambda out: (out / "empty").mkdir(),
    ],
)
def test_force_replaces_nothing_the_manifest_does_not_account_for(tmp_path, tamper):
    out = tmp_path / "res"
    write_result(out, "old")
    tamper(out)
    with pytest.raises(InputError, match="did not write"):
        write_result(out, force=True)
    assert (out / "sub" / "b.txt").read_text() == "old"


@pytest.mark.parametrize("target", ["result", "empty", "dangling"])
def test_a_symlink_as_out_is_refused(tmp_path, target):
    real = tmp_path / "real"
    if target == "result":
        write_result(real)
    elif target == "empty":
        real.mkdir()
    link = tmp_path / "link"
    link.symlink_to(real)
    with pytest.raises(InputError, match="symbolic link"):
        write_result(link, force=True)
    assert link.is_symlink()


def test_out_holding_the_working_directory_is_refused(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(InputError, match="working directory"):
        write_result(Path("."))


def test_a_tampered_manifest_is_no_manifest(tmp_path):
    out = tmp_path / "res"
    write_result(out)
    data = json.loads((out / MANIFEST).read_text())
    data["files"] = [{}]
    (out / MANIFEST).write_text(json.dumps(data))
    assert read_manifest(out) is None
    with pytest.raises(InputError, match="did not write"):
        write_result(out, force=True)


def test_a_failure_removes_the_parent_folders_it_made(tmp_path):
    with pytest.raises(RuntimeError), result_set(tmp_path / "a" / "b" / "res", "test"):
        raise RuntimeError
    assert list(tmp_path.iterdir()) == []


def test_a_file_added_by_auvsim_joins_the_result(tmp_path):
    out = tmp_path / "res"
    write_result(out)
    figure = out / "figure.png"
    figure.write_bytes(b"png")
    add_to_result(figure)
    write_result(out, force=True)  # replaced whole: the figure was auvsim's
    assert not figure.exists()


def test_single_writer_refuses_a_second_holder(tmp_path):
    target = tmp_path / "tuned.toml"
    with single_writer(target), pytest.raises(OutputBusy):
        with single_writer(target):
            pass
    assert list(tmp_path.iterdir()) == []

"""The compiled kernels' cache follows their sources (numba checks only a function's own file:
a kernel whose callee in another file changed loaded stale, seen on a fused run that kept
recording a heading of 360 after the recorder's kernel was fixed)."""

import os
import shutil
from pathlib import Path

import auvsim
from auvsim import KERNEL_PACKAGES, _kernel_sources_digest

ROOT = Path(auvsim.__file__).parent


def test_the_cache_folder_changes_with_any_kernel_source_and_only_with_them(tmp_path):
    for package in (*KERNEL_PACKAGES, "experiments"):
        shutil.copytree(ROOT / package, tmp_path / package)
    before = _kernel_sources_digest(tmp_path)
    assert before == _kernel_sources_digest(ROOT)
    (tmp_path / "experiments" / "plots.py").write_text("# not a kernel\n")
    assert _kernel_sources_digest(tmp_path) == before
    kernel = tmp_path / "sim" / "state_kernel.py"
    kernel.write_text(kernel.read_text() + "\n# a callee changed\n")
    assert _kernel_sources_digest(tmp_path) != before


def test_this_process_caches_into_the_folder_of_its_kernels_digest():
    assert os.environ["NUMBA_CACHE_DIR"].endswith(f"numba-{_kernel_sources_digest()}")


def test_the_compiled_callback_is_found_in_the_cache_once_a_simulation_has_run(tmp_path,
                                                                                monkeypatch):
    from auvsim.sim.simulation import Simulation
    from auvsim.vehicles.vehicle import load_vehicle

    Simulation(load_vehicle("sailfish")).run(0.05)  # compiles or loads the callback
    assert auvsim.kernels_cached()  # numba's own file name for it, in this process's cache
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    assert not auvsim.kernels_cached()
    # another checkout's callback (numba names the subfolder after the source folder's path):
    # this one still compiles its own (a newcomer's second clone waited 118 s in silence)
    other = tmp_path / "physics_0123456789abcdef0123456789abcdef01234567"
    other.mkdir()
    (other / "layer_kernel.build_passive.locals.passive-1196.py311.nbi").write_bytes(b"")
    assert not auvsim.kernels_cached()
    # NUMBA_CACHE_DIR empty: numba caches beside the sources (an attacker's find: the note came
    # every run); that folder is looked at, so the answer is whether it holds the kernel
    monkeypatch.setenv("NUMBA_CACHE_DIR", "")
    beside = ROOT / "physics" / "__pycache__"
    assert auvsim.kernels_cached() == any(beside.glob(auvsim.FIRST_COMPILED))


def test_a_simulating_command_says_it_compiles_on_a_fresh_cache_and_a_light_one_does_not(
    tmp_path, monkeypatch, capsys
):
    from auvsim.cli import main

    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "fresh"))
    bad = tmp_path / "bad.toml"
    bad.write_text("duration_s = -1\n")
    assert main(["run", str(bad)]) == 2  # refused after the note, before any physics
    assert "compiling the simulator's kernels" in capsys.readouterr().err
    assert main(["list"]) == 0
    assert "compiling" not in capsys.readouterr().err


def test_the_python_callbacks_first_compile_is_said_once(monkeypatch, capsys):
    """A run that needs MuJoCo's Python callback compiles its kernel apart, the first time
    (an attacker waited 32 s in silence): said once a process, when neither this process nor
    numba's cache has it; a compiled layer says nothing."""
    from types import SimpleNamespace

    from auvsim.physics import plugin
    from auvsim.physics.currents import CurrentSpec, GaussMarkov
    from auvsim.sim.simulation import Simulation
    from auvsim.vehicles.vehicle import load_vehicle

    looked = []
    monkeypatch.setattr(plugin, "_SAID", [])
    monkeypatch.setattr(plugin, "kernels_cached", lambda pattern: looked.append(pattern))
    monkeypatch.setattr(plugin, "apply_layer", SimpleNamespace(signatures=[]))  # not compiled
    vehicle = load_vehicle("sailfish")
    with Simulation(vehicle, CurrentSpec(0.5, 45.0)).layer:
        pass
    assert "compiling" not in capsys.readouterr().err and looked == []
    gm = CurrentSpec(0.5, 45.0, gauss_markov=GaussMarkov(0.1, 5.0, 60.0, seed=3))
    for _ in range(2):
        sim = Simulation(vehicle, gm)
        sim.layer._bind()
    err = capsys.readouterr().err
    assert looked == [auvsim.PYTHON_CALLBACK_COMPILED]
    assert err.count("compiling the layer's kernel for MuJoCo's Python callback") == 1

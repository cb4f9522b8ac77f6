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

"""Scaling of a batch: `auvsim paper --no-video` with 2 Dask workers against 1, in one run.

    python benchmarks/bench_batch.py [--quick] [--seeds N] [--repeats 1]

Each case is a fresh `auvsim paper` process into a new folder under a temporary directory,
timed end to end (wall clock, what a user waits for) and by CPU time (the process and every
worker it started, from getrusage of the children), the cases interleaved. The wall-clock
ratio is the speed-up; on a machine shared with other jobs it is bounded by the cores those
leave free, which the CPU times and the load average printed beside it show.
"""

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def one(workers: int, quick: bool, seeds: int, folder: Path) -> tuple[float, float]:
    out = folder / f"paper-{workers}-{time.monotonic_ns()}"
    args = [sys.executable, "-m", "auvsim.cli", "paper", "--no-video", "--workers", str(workers),
            "--seeds", str(seeds), "--out", str(out)]  # fmt: skip
    if quick:
        args.append("--quick")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(args, check=True, capture_output=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="the scenarios cut to 60 s")
    parser.add_argument("--seeds", type=int, default=1, help="Monte Carlo seeds (1: none)")
    parser.add_argument("--repeats", type=int, default=1)
    args = parser.parse_args()
    times: dict[int, list[tuple[float, float]]] = {1: [], 2: []}
    with tempfile.TemporaryDirectory(prefix="bench-batch-") as tmp:
        for _ in range(args.repeats):
            for workers in (1, 2):
                times[workers].append(one(workers, args.quick, args.seeds, Path(tmp)))
                print(f"  {workers} worker(s): wall {times[workers][-1][0]:.1f} s, CPU "
                      f"{times[workers][-1][1]:.1f} s, load {os.getloadavg()[0]:.1f}",
                      flush=True)  # fmt: skip
    best = {w: min(t, key=lambda x: x[0]) for w, t in times.items()}
    print(f"paper --no-video{' --quick' if args.quick else ''} --seeds {args.seeds}")
    for w, (wall, cpu) in best.items():
        print(f"  {w} worker(s): {wall:6.1f} s wall, {cpu:6.1f} s CPU")
    print(f"  speed-up 2 vs 1 worker: {best[1][0] / best[2][0]:.2f}x wall "
          f"(CPU 2/1: {best[2][1] / best[1][1]:.2f}), {os.cpu_count()} cores, "
          f"load average {os.getloadavg()[0]:.1f}")  # fmt: skip


if __name__ == "__main__":
    main()

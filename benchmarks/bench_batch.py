"""Scaling of a batch: `auvsim paper --no-video` with 2 Dask workers against 1, in one run.

    python benchmarks/bench_batch.py [--quick] [--seeds N] [--repeats 1]

Each case is a fresh `auvsim paper` process into a new folder under a temporary directory,
timed end to end (wall clock, what a user waits for) and by CPU time: the command's own (the
serial part: set-up, figures, report) and its workers' (the runs), from getrusage. The
wall-clock ratio is the speed-up; on a machine shared with other jobs it is bounded by the
cores those leave free (the load average is printed), so the CPU times are projected too.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CHILD = """
import json, resource, sys
from auvsim.cli import main
rc = main(sys.argv[1:])
me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
print(json.dumps({"rc": rc, "parent_cpu_s": me.ru_utime + me.ru_stime,
                  "workers_cpu_s": kids.ru_utime + kids.ru_stime}))
"""


def one(workers: int, quick: bool, seeds: int, folder: Path) -> dict:
    """One `auvsim paper` in a fresh process: wall time, its own CPU (the serial part: set-up,
    figures, report) and its workers' CPU (the runs)."""
    out = folder / f"paper-{workers}-{time.monotonic_ns()}"
    args = ["paper", "--no-video", "--workers", str(workers), "--seeds", str(seeds),
            "--out", str(out)] + (["--quick"] if quick else [])  # fmt: skip
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", CHILD, *args], capture_output=True, text=True)
    wall = time.perf_counter() - start
    lines = done.stdout.strip().splitlines()
    got = json.loads(lines[-1]) if done.returncode == 0 and lines else {"rc": done.returncode}
    if got["rc"] != 0:  # say why, not a bare traceback of this script
        sys.exit(f"bench_batch: auvsim {' '.join(args)} failed (exit {got['rc']}):\n"
                 f"{done.stderr[-3000:]}")  # fmt: skip
    return {"wall_s": wall, **got}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="the scenarios cut to 60 s")
    parser.add_argument("--seeds", type=int, default=1, help="Monte Carlo seeds (1: none)")
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--tmp", default=None, help="folder for the temporary results")
    args = parser.parse_args()
    times: dict[int, list[dict]] = {1: [], 2: []}
    with tempfile.TemporaryDirectory(prefix="bench-batch-", dir=args.tmp) as tmp:
        for _ in range(args.repeats):
            for workers in (1, 2):
                t = one(workers, args.quick, args.seeds, Path(tmp))
                times[workers].append(t)
                print(f"  {workers} worker(s): wall {t['wall_s']:.1f} s, CPU parent "
                      f"{t['parent_cpu_s']:.1f} s + workers {t['workers_cpu_s']:.1f} s, load "
                      f"{os.getloadavg()[0]:.1f}", flush=True)  # fmt: skip
    best = {w: min(t, key=lambda x: x["wall_s"]) for w, t in times.items()}
    print(f"paper --no-video{' --quick' if args.quick else ''} --seeds {args.seeds}")
    print(f"  speed-up 2 vs 1 worker: {best[1]['wall_s'] / best[2]['wall_s']:.2f}x wall, "
          f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}")
    # Amdahl on CPU time, for a machine with two free cores: the parent's CPU is serial, the
    # workers' CPU divides among them (a projection: it ignores waiting on each other)
    one_w = best[1]
    serial, runs = one_w["parent_cpu_s"], one_w["workers_cpu_s"]
    two = best[2]["parent_cpu_s"] + best[2]["workers_cpu_s"] / 2
    print(f"  on free cores (CPU time, Amdahl): 1 worker {serial + runs:.1f} s, 2 workers "
          f"{two:.1f} s: {(serial + runs) / two:.2f}x")


if __name__ == "__main__":
    main()

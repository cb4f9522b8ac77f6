"""The embedded Dask cluster's own CPU: Dask's default housekeeping rates against
auvsim.workers.QUIET_CLUSTER, interleaved, in one run.

    python benchmarks/bench_cluster.py [--idle-s 20] [--tasks 300] [--repeats 2]

Each case is a fresh process that starts the embedded 2-worker cluster (auvsim.workers.client),
waits idle, runs a number of no-op tasks and closes it. Its scheduler and the nannies live on
the command's own event loop, so their CPU is serial CPU that a batch (`auvsim paper`) waits
for: printed are the command's CPU per second idle and for the tasks, and its workers' CPU.
"""

import argparse
import json
import subprocess
import sys

CHILD = """
import json, resource, sys, time
from auvsim import workers
if sys.argv[1] == "default":
    workers.QUIET_CLUSTER = {}
idle_s, n = float(sys.argv[2]), int(sys.argv[3])
def cpu(who):
    r = resource.getrusage(who)
    return r.ru_utime + r.ru_stime
if __name__ == "__main__":
    start = cpu(resource.RUSAGE_SELF)
    with workers.client(2) as c:
        up = cpu(resource.RUSAGE_SELF)
        time.sleep(idle_s)
        idle = cpu(resource.RUSAGE_SELF)
        c.gather([c.submit(int, i, pure=False) for i in range(n)])
        tasks = cpu(resource.RUSAGE_SELF)
    print(json.dumps({"start_s": up - start, "idle_share": (idle - up) / idle_s,
                      "tasks_s": tasks - idle, "workers_s": cpu(resource.RUSAGE_CHILDREN)}))
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--idle-s", type=float, default=20.0)
    parser.add_argument("--tasks", type=int, default=300)
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args()
    got: dict[str, list[dict]] = {"default": [], "quiet": []}
    for _ in range(args.repeats):
        for mode in got:
            done = subprocess.run([sys.executable, "-c", CHILD, mode, str(args.idle_s),
                                   str(args.tasks)], capture_output=True, text=True)  # fmt: skip
            if done.returncode != 0:
                sys.exit(f"bench_cluster: {mode} failed:\n{done.stderr[-3000:]}")
            r = json.loads(done.stdout.strip().splitlines()[-1])
            got[mode].append(r)
            print(f"  {mode:7s}: start {r['start_s']:.2f} s, idle {100 * r['idle_share']:.1f} % "
                  f"of a core, {args.tasks} no-op tasks {r['tasks_s']:.2f} s, workers "
                  f"{r['workers_s']:.2f} s (CPU)", flush=True)  # fmt: skip
    best = {m: min(v, key=lambda r: r["idle_share"]) for m, v in got.items()}
    print(f"idle: the command's CPU {100 * best['default']['idle_share']:.1f} % -> "
          f"{100 * best['quiet']['idle_share']:.1f} % of a core (best of {args.repeats})")


if __name__ == "__main__":
    main()

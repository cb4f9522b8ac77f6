"""Worker processes for batches: they leave Ctrl-C to the parent and die with it.

A worker that ignores SIGINT lets the parent stop the batch with one clean message instead of
a traceback per process; a worker whose parent is gone (killed with SIGKILL, say) exits within
a second instead of waiting forever on its queue.
"""

import os
import signal
import threading
import time
from concurrent.futures import ProcessPoolExecutor

PARENT_POLL_S = 0.5


def process_pool(workers: int) -> ProcessPoolExecutor:
    return ProcessPoolExecutor(
        max_workers=max(1, workers), initializer=_start_worker, initargs=(os.getpid(),)
    )


def _start_worker(parent_pid: int) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_exit_with_parent, args=(parent_pid,), daemon=True).start()


def _exit_with_parent(parent_pid: int) -> None:
    while os.getppid() == parent_pid:
        time.sleep(PARENT_POLL_S)
    os._exit(1)

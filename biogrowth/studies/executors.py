"""Where a study's tasks run: a process pool (default), threads, the calling process, or any
``concurrent.futures.Executor`` (a Dask ``distributed`` client too), and how many workers."""
from __future__ import annotations

import os
import threading
import time
from concurrent.futures import Executor, Future, ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np

from ..errors import InvalidInputError, short_repr


class SerialExecutor(Executor):
    """Runs each task in the calling process when it is submitted (``executor="serial"``)."""

    def submit(self, fn, /, *args, **kwargs):
        fut = Future()
        try:
            fut.set_result(fn(*args, **kwargs))
        except BaseException as err:               # noqa: BLE001 -- handed to the future
            if isinstance(err, KeyboardInterrupt):
                raise
            fut.set_exception(err)
        return fut


#: thread counts a user may set for the numeric libraries; when one is set, workers keep it
THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
#: how often a worker checks that the process that started it is still there (seconds)
PARENT_CHECK_S = 0.2


def start_worker(sweep_pid: int):
    """Set up a worker process of a sweep's pool (its ``initializer``; ``sweep_pid`` started the pool).

    * One BLAS / OpenMP thread (``threadpoolctl``) for every library loaded, forked or spawned:
      the workers themselves use the cores (2 workers with 2 OpenBLAS threads each on a 2-core
      machine took 2.5x the time of 2 single-threaded ones). A count the user set in the
      environment (:data:`THREAD_VARIABLES`) is kept.
    * A worker exits when the process that started it dies (killed, even by SIGKILL): it would
      otherwise idle on, holding the parent's stdout and stderr, and a caller reading them waits.
      It watches its parent (the sweep, or the fork server that started it for the sweep).
    """
    from threadpoolctl import threadpool_limits

    if not any(os.environ.get(k) for k in THREAD_VARIABLES):
        threadpool_limits(1)
    parent = os.getppid()
    if parent != sweep_pid and not _alive(sweep_pid):
        os._exit(1)                                 # the sweep died before this worker started

    def watch():
        while os.getppid() == parent:
            time.sleep(PARENT_CHECK_S)
        os._exit(1)                                 # orphaned: nobody will read what we compute

    threading.Thread(target=watch, name="biogrowth-parent-watch", daemon=True).start()


def _alive(pid: int) -> bool:
    if os.name != "posix":                          # (signal 0 would terminate it on Windows)
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    return True


def usable_cpus() -> int:
    """The CPUs this process may run on: its affinity mask where the system has one (``taskset``,
    container cpusets), else ``os.cpu_count()``. The default number of workers."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:                         # macOS, Windows
        return os.cpu_count() or 1


def make_executor(executor, workers, n_tasks):
    """``(executor, owned)`` for ``n_tasks`` tasks; ``owned`` executors are shut down by the caller."""
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, (int, np.integer))
                                or workers < 1):
        raise InvalidInputError(f"workers must be a whole number >= 1; got {short_repr(workers)}")
    n = max(1, min(int(workers or usable_cpus()), max(n_tasks, 1)))
    if executor == "serial" or (executor is None and (workers == 1 or n_tasks <= 1)):
        return SerialExecutor(), True
    if executor is None or executor == "process":
        return ProcessPoolExecutor(max_workers=n, initializer=start_worker, initargs=(os.getpid(),)), True
    if executor == "thread":
        return ThreadPoolExecutor(max_workers=n), True
    if isinstance(executor, Executor):
        return executor, False
    if hasattr(executor, "get_executor"):          # a dask.distributed Client
        return executor.get_executor(), False
    raise InvalidInputError(f"executor must be a concurrent.futures.Executor, a dask Client, 'process', "
                            f"'thread' or 'serial'; got {short_repr(executor)}")

"""Where a study's tasks run: a process pool (default), threads, the calling process, or any
``concurrent.futures.Executor`` (a Dask ``distributed`` client too), and how many workers."""
from __future__ import annotations

import contextlib
import ctypes
import os
from concurrent.futures import Executor, Future, ProcessPoolExecutor, ThreadPoolExecutor, wait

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


#: the worker processes a sweep starts use one BLAS / OpenMP thread each: the workers themselves use
#: the cores (2 workers with 2 OpenBLAS threads each on a 2-core machine took 2.5x the time of 2
#: single-threaded ones; one process gains nothing from the second thread). A value the user set wins.
WORKER_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
#: the thread-count setters of the OpenBLAS builds numpy and scipy ship (and of a plain OpenBLAS)
OPENBLAS_SETTERS = ("scipy_openblas_set_num_threads64_", "scipy_openblas_set_num_threads", "openblas_set_num_threads",
                    "openblas_set_num_threads64_")


@contextlib.contextmanager
def _single_threaded_libraries():
    saved = {k: os.environ.get(k) for k in WORKER_ENV}
    os.environ.update({k: v for k, v in WORKER_ENV.items() if saved[k] is None})
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)


def _limit_blas_threads():
    """In a worker: one thread for every OpenBLAS already loaded (a forked worker inherits the parent's
    libraries, which read OPENBLAS_NUM_THREADS only when they were loaded). Linux only (it reads
    /proc/self/maps); elsewhere the workers are spawned and read :data:`WORKER_ENV`."""
    if os.environ.get("OPENBLAS_NUM_THREADS", "1") != "1":
        return                                      # the user asked for threads
    try:
        with open("/proc/self/maps", encoding="utf-8") as f:
            paths = {line.split()[-1] for line in f if "openblas" in line.lower() and "/" in line}
    except OSError:
        return
    for path in paths:
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        setter = next((getattr(lib, name) for name in OPENBLAS_SETTERS if hasattr(lib, name)), None)
        if setter is not None:
            setter(1)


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
        with _single_threaded_libraries():          # spawned workers read it when they import numpy
            pool = ProcessPoolExecutor(max_workers=n, initializer=_limit_blas_threads)
            # start every worker now, while the environment says so: n tasks at once (a finished one
            # would let a spawning pool reuse its worker instead of starting the next)
            wait([pool.submit(_limit_blas_threads) for _ in range(n)])
        return pool, True
    if executor == "thread":
        return ThreadPoolExecutor(max_workers=n), True
    if isinstance(executor, Executor):
        return executor, False
    if hasattr(executor, "get_executor"):          # a dask.distributed Client
        return executor.get_executor(), False
    raise InvalidInputError(f"executor must be a concurrent.futures.Executor, a dask Client, 'process', "
                            f"'thread' or 'serial'; got {short_repr(executor)}")

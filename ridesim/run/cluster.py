"""Executors for distributed sweeps: a Dask cluster on this machine or an existing scheduler.

:func:`ridesim.run.sweep.run_sweep` takes any :class:`concurrent.futures.Executor`; this module makes
the Dask one for the command line (``ridesim simulate --workers N`` / ``--scheduler ADDRESS``).
Dask (``dask.distributed``) is the engine: its scheduler places the batches, moves the results
back and reschedules the tasks of a worker that dies. It is an optional dependency (the ``dask``
extra, also part of ``test``), imported only here and only when asked for.
"""

from __future__ import annotations

from contextlib import contextmanager

from ..errors import InputError

#: The extra that installs dask.distributed.
EXTRA = 'pip install -e ".[dask]"  (or: pip install "distributed>=2024.1")'

#: Environment of the worker processes of a local cluster: the compiled kernel and the FFTs use
#: one thread in each worker, since the workers already occupy the cores.
WORKER_ENV = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
              "MKL_NUM_THREADS": "1"}
#: glibc's trim threshold in the workers [bytes]. Dask starts its workers with 64 kB, so that they
#: hand freed memory back to the system at once; a run allocates and frees its inputs and outputs
#: (megabytes each) over and over, and with 64 kB every reuse faults the pages in again: the wheel
#: inputs took 1.6 times as long in a worker as in this process (10.5 against 6.8 ms a run,
#: measured). Workers started elsewhere (--scheduler) can be given it in their environment.
MALLOC_TRIM_THRESHOLD = 1 << 30
#: glibc's mmap threshold in the workers [bytes]: blocks at least this large are mapped afresh for
#: each allocation and unmapped when freed. Setting any of glibc's thresholds (as Dask does with
#: the trim threshold) switches off its dynamic mmap threshold, which in an ordinary process rises
#: to the largest block freed (at most 32 MiB on 64-bit), so the worker stayed at 128 kB and every
#: array of the inputs, the kernel's outputs and the comfort evaluation (0.5-17 MB each) was mapped
#: and faulted in page by page: 700 000 minor page faults in 20 batches against 49 000 in an
#: ordinary process, and 1.44 times its time (measured; the same batches with this threshold:
#: 1 600 faults). 32 MiB is where an ordinary process ends up; workers started elsewhere can be
#: given it in their environment (MALLOC_MMAP_THRESHOLD_=33554432).
MALLOC_MMAP_THRESHOLD = 32 << 20

#: Dask's periodic callbacks in the processes of a local cluster, less often than Dask's defaults
#: (event-loop health tick 20 ms, statistical profiler 10 ms, memory monitor 100 ms, system
#: monitor 500 ms). With every core computing, each wake-up of another thread preempts a compute
#: thread: on two cores and two workers a worker's compute thread was switched out 1100-1600 times
#: in a 160-run sweep (18-74 times with one worker) and its batches took 1.13-1.15 times their CPU
#: time; with these intervals 510-630 times and 1.06 (measured). The profiler still samples
#: (``client.profile()``), and a worker still checks its memory twice a second.
DASK_CONFIG = {"distributed.admin.tick.interval": "1s",
               "distributed.worker.profile.interval": "50ms",
               "distributed.worker.memory.monitor-interval": "500ms",
               "distributed.admin.system-monitor.interval": "2s"}


def check_options(workers: int | None = None, scheduler: str | None = None):
    """Refuse a bad worker count, both options at once, or either without dask.distributed."""
    if workers is not None and scheduler is not None:
        raise InputError("--workers and --scheduler exclude each other: --workers starts a cluster "
                         "on this machine, --scheduler uses a running one")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or workers < 1):
        raise InputError(f"--workers {workers!r}: give a whole number of worker processes >= 1")
    if workers is not None or scheduler is not None:
        _distributed()


def local_cluster(workers: int):
    """A ``distributed.LocalCluster`` of ``workers`` processes for ridesim's batches: one thread
    each, loopback only, no dashboard, :data:`WORKER_ENV`, :data:`MALLOC_TRIM_THRESHOLD` and
    :data:`MALLOC_MMAP_THRESHOLD` (glibc reads the last two when a process starts, so they are
    set before the nanny spawns it), and :data:`DASK_CONFIG` in the scheduler, the nannies and
    the workers (each takes the configuration in force when it is made)."""
    check_options(workers)
    distributed = _distributed()
    import dask

    with dask.config.set({"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_":
                          MALLOC_TRIM_THRESHOLD,
                          "distributed.nanny.pre-spawn-environ.MALLOC_MMAP_THRESHOLD_":
                          MALLOC_MMAP_THRESHOLD, **DASK_CONFIG}):
        # the scheduler's HTTP server (health, metrics) starts even without a dashboard, on port
        # 8787 unless told: a free port on the loopback, so that another cluster on this machine
        # makes no "Port 8787 is already in use" warning (an error in the tests)
        return distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                        host="127.0.0.1", dashboard_address=None,
                                        scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
                                        env=dict(WORKER_ENV))


def _distributed():
    try:
        import distributed
    except ImportError:
        raise InputError(f"--workers and --scheduler need dask.distributed, which is not "
                         f"installed: {EXTRA}") from None
    return distributed


@contextmanager
def executor(workers: int | None = None, scheduler: str | None = None):
    """A ``concurrent.futures.Executor`` backed by Dask, or None when neither is given.

    Parameters
    ----------
    workers : int, optional
        Start a ``distributed.LocalCluster`` of this many worker processes (one thread each,
        loopback only, no dashboard) for the duration of the block.
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``, a scheduler file's address, a
        dask-jobqueue cluster's ``scheduler_address``); its workers must have ridesim installed.

    Every submission is a task of its own (``pure=False``): by default Dask names a task by its
    function and arguments, so a batch submitted again after a failure got the failed task's key
    and its error back at once, without running again, and the sweep's retries never ran.
    """
    check_options(workers, scheduler)
    if workers is None and scheduler is None:
        yield None
        return
    distributed = _distributed()
    if workers is not None:
        cluster = local_cluster(workers)
        try:
            with distributed.Client(cluster) as client:
                yield client.get_executor(pure=False)
        finally:
            cluster.close()
        return
    try:
        client = distributed.Client(scheduler, timeout="20s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError(f"--scheduler {scheduler}: cannot connect ({exc})") from None
    with client:
        yield client.get_executor(pure=False)

"""Sweeps on executors: the same batches give the same bits anywhere, and nothing is lost.

The reference of every comparison is the serial path of :func:`ridesim.run.sweep.run_sweep` (itself
checked against closed forms and the frequency domain in test_simulation.py and test_end_to_end.py).
A real Dask ``LocalCluster`` (worker processes on the loopback interface) runs the distributed
cases; no test asserts a time.
"""

import os
import signal
import subprocess
import sys
import time
from concurrent.futures import Executor, Future, ThreadPoolExecutor

import numpy as np
import pytest

from ridesim.errors import InputError
from ridesim.run.simulation import RunSpec, sweep_specs
from ridesim.run.sweep import SweepTimes, plan, run_batch, run_sweep

#: Short runs: 2 s settling + one 5 s block, at four speeds and two seeds.
SPECS = sweep_specs(speeds=(110, 130, 150, 170), seeds=(1, 2), duration=5.0, settle=2.0)


def _same(a, b):
    """Two results of the same run agree bit for bit in every array and value."""
    assert a.spec == b.spec
    for name in ("t", "eta", "eta_dot", "acc", "disp", "positions"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert a.ride_indices == b.ride_indices and a.ride_index_fd == b.ride_index_fd
    assert a.track == b.track and a.system == b.system


@pytest.fixture(scope="module")
def serial():
    return run_sweep(SPECS, batch=2)


def test_plan_groups_runs_that_share_a_system_and_a_grid():
    mixed = SPECS[:3] + [RunSpec(load="loaded", duration=5.0, settle=2.0),
                         RunSpec(duration=10.0, settle=2.0)]
    batches = plan(mixed, batch=2)
    assert [b.indices for b in batches] == [(0, 1), (2,), (3,), (4,)]
    assert all(b.specs == tuple(mixed[i] for i in b.indices) for b in batches)


def test_stage_times_cover_every_batch(serial):
    times = SweepTimes()
    run_sweep(SPECS[:4], batch=2, times=times, keep=False)
    assert times.runs == 4 and times.run_steps == 4 * 7001
    assert set(times.seconds) == {"prepare", "inputs", "kernel", "comfort", "fd", "results"}
    assert all(v >= 0 for v in times.seconds.values()) and times.seconds["kernel"] > 0


def test_a_thread_pool_gives_the_serial_results_in_completion_order(serial):
    seen = []
    with ThreadPoolExecutor(2) as ex:
        results = run_sweep(SPECS, batch=2, executor=ex, on_result=seen.append)
    assert sorted(r.spec.key() for r in seen) == sorted(s.key() for s in SPECS)   # each once
    for a, b in zip(serial, results):
        _same(a, b)


class _Flaky(Executor):
    """A thread pool whose first ``fail`` submissions fail as a lost worker would."""

    def __init__(self, fail, error=ConnectionError):
        self.pool, self.fail, self.error, self.submitted = ThreadPoolExecutor(1), fail, error, 0

    def submit(self, fn, *args, **kwargs):
        self.submitted += 1
        if self.submitted <= self.fail:
            f = Future()
            f.set_exception(self.error("worker lost"))
            return f
        return self.pool.submit(fn, *args, **kwargs)

    def shutdown(self, wait=True, **kw):
        self.pool.shutdown(wait)


def test_a_failed_batch_is_submitted_again_and_nothing_is_lost_or_doubled(serial):
    ex = _Flaky(fail=2)
    seen = []
    results = run_sweep(SPECS, batch=2, executor=ex, on_result=seen.append, retries=2)
    ex.shutdown()
    assert ex.submitted == 4 + 2                       # four batches, two of them twice
    assert sorted(r.spec.key() for r in seen) == sorted(s.key() for s in SPECS)
    for a, b in zip(serial, results):
        _same(a, b)


def test_a_batch_that_keeps_failing_is_reported_and_input_errors_are_not_retried():
    ex = _Flaky(fail=10)
    with pytest.raises(RuntimeError, match=r"a batch of 2 runs failed 3 times.*worker lost"):
        run_sweep(SPECS[:2], batch=2, executor=ex, retries=2)
    ex.shutdown()
    ex = _Flaky(fail=1, error=InputError)
    with pytest.raises(InputError, match="worker lost"):
        run_sweep(SPECS[:2], batch=2, executor=ex, retries=5)
    ex.shutdown()
    assert ex.submitted == 1


# ------------------------------------------------------------------------------ Dask cluster

def _distributed():
    return pytest.importorskip("distributed", reason="dask.distributed is not installed "
                               "(pip install -e '.[dask]'); the Dask tests are skipped")


@pytest.fixture(scope="module")
def cluster():
    _distributed()
    from ridesim.run.cluster import local_cluster

    with local_cluster(2) as c:
        yield c


@pytest.mark.slow   # a LocalCluster of two worker processes (docs/testing.md#quick-loop)
def test_a_local_dask_cluster_gives_the_serial_results_bit_for_bit(cluster, serial):
    with _distributed().Client(cluster) as client:
        results = run_sweep(SPECS, batch=2, executor=client.get_executor())
    for a, b in zip(serial, results):
        _same(a, b)


@pytest.mark.slow
def test_local_cluster_workers_start_with_glibc_thresholds_of_an_ordinary_process(cluster):
    """Both thresholds are in each worker's environment from its start: with the trim threshold
    alone glibc's mmap threshold stays at 128 kB and every array of a run is faulted in afresh."""
    from ridesim.run.cluster import MALLOC_MMAP_THRESHOLD, MALLOC_TRIM_THRESHOLD

    with _distributed().Client(cluster) as client:
        env = client.run(lambda: (os.environ.get("MALLOC_TRIM_THRESHOLD_"),
                                  os.environ.get("MALLOC_MMAP_THRESHOLD_")))
    assert set(env.values()) == {(str(MALLOC_TRIM_THRESHOLD), str(MALLOC_MMAP_THRESHOLD))}


@pytest.mark.slow
def test_local_cluster_workers_run_dasks_periodic_callbacks_at_ridesims_intervals(cluster):
    """Each worker process takes DASK_CONFIG (the intervals that keep its compute thread from
    being preempted), and its tick runs at that interval."""
    from ridesim.run.cluster import DASK_CONFIG

    def intervals(dask_worker):
        import dask

        return ({k: dask.config.get(k) for k in DASK_CONFIG},
                dask_worker.periodic_callbacks["tick"].callback_time)

    with _distributed().Client(cluster) as client:
        seen = client.run(intervals)
    assert len(seen) == 2
    for config, tick_ms in seen.values():
        assert config == DASK_CONFIG and tick_ms == 1000


@pytest.mark.slow
def test_a_local_cluster_starts_without_a_warning_while_port_8787_is_taken():
    """Another cluster on the machine (another user's, another test run's) holds Dask's default
    HTTP port: ours must start on a free one without the warning, an error under pytest."""
    import socket
    import warnings

    _distributed()
    from ridesim.run.cluster import local_cluster

    busy = socket.socket()
    try:
        busy.bind(("127.0.0.1", 8787))
        busy.listen()
    except OSError:
        pass                      # taken already: the case itself
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            with local_cluster(1):
                pass
    finally:
        busy.close()


def _fails_first(path):
    """Raises ConnectionError (a lost worker, as the sweep sees it) on its first call, then returns
    how many calls came before (the calls are counted as files in ``path``)."""
    calls = len(os.listdir(path))
    open(os.path.join(path, str(calls)), "w").close()
    if calls == 0:
        raise ConnectionError("worker lost")
    return calls


@pytest.mark.slow
def test_the_dask_executor_runs_a_resubmitted_task_again(tmp_path):
    """run_sweep resubmits a failed batch with the same arguments while it still holds the failed
    future: the Dask executor must make that a new task, not hand back the failed one's error."""
    _distributed()
    from ridesim.run.cluster import executor

    with executor(workers=1) as ex:
        failed = ex.submit(_fails_first, str(tmp_path))
        with pytest.raises(ConnectionError):
            failed.result()
        assert ex.submit(_fails_first, str(tmp_path)).result() == 1


@pytest.mark.slow
def test_a_worker_killed_mid_sweep_loses_no_run(cluster, serial):
    """Kill the worker process that is computing a batch: Dask runs the batch again on the other
    worker (its nanny restarts the dead one); every run arrives once, with the serial bits."""
    with _distributed().Client(cluster) as client:
        seen, killed = [], []

        def kill_a_busy_worker(result):
            seen.append(result)
            if killed:
                return
            for address, keys in client.processing().items():
                if keys:
                    pid = client.run(os.getpid, workers=[address])[address]
                    os.kill(pid, signal.SIGKILL)
                    killed.append(pid)
                    return

        results = run_sweep(SPECS, batch=1, executor=client.get_executor(),
                            on_result=kill_a_busy_worker)
        client.wait_for_workers(2, timeout=60)
    assert killed, "no worker was busy when the first run came back"
    assert sorted(r.spec.key() for r in seen) == sorted(s.key() for s in SPECS)
    for a, b in zip(serial, results):
        _same(a, b)


def _runs_in(path):
    import h5py

    try:
        with h5py.File(path, "r", locking=False) as f:
            return len(f["runs"]) if "runs" in f else 0
    except (OSError, KeyError):
        return 0


@pytest.mark.slow   # two CLI sweeps on process workers, one killed (docs/testing.md#quick-loop)
def test_simulate_on_workers_killed_with_sigkill_then_resumed_completes_the_rest(tmp_path):
    """`ridesim simulate --workers 2` is killed (SIGKILL, then its worker processes) as soon as
    the first runs are in the file; `--resume` computes the rest; every run is there once,
    undamaged, with the bits of the serial API run."""
    from ridesim.store import read_run, read_summary, verify_runs

    _distributed()
    specs = sweep_specs(speeds=(110, 130, 150, 170), seeds=(1, 2), duration=5.0)   # the command's
    out = tmp_path / "r.h5"
    cmd = [sys.executable, "-m", "ridesim.cli", "simulate", "--direction", "vertical",
           "--speeds", "110,130,150,170", "--realisations", "2", "--duration", "5",
           "--workers", "2", "--out", str(out)]
    env = dict(os.environ, RIDESIM_BATCH="1")
    log = tmp_path / "killed.log"
    with open(log, "wb") as err:
        proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=err,
                                start_new_session=True)
    deadline = time.monotonic() + 240
    while _runs_in(out) < 1 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    os.killpg(proc.pid, signal.SIGKILL)        # the cluster's processes, orphaned by the kill
    before = _runs_in(out)
    assert 1 <= before < len(specs), log.read_text()
    done = subprocess.run(cmd + ["--resume"], env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert f"resume: {before} of 8 runs already in" in done.stderr
    status = verify_runs(out)
    assert len(status) == len(specs) and all(why == "" for _, why in status.values())
    assert len(read_summary(out)) == 3 * len(specs)                  # 3 points, once per run
    for ref in run_sweep(specs, batch=1):
        run = read_run(out, ref.spec.name())
        np.testing.assert_array_equal(run["acc"], ref.acc)
        np.testing.assert_array_equal(run["eta"], ref.eta)


def test_a_sweep_without_histories_keeps_every_ride_index(serial):
    """histories=False (the summary store level) drops the time histories, nothing else."""
    slim = run_sweep(SPECS[:2], batch=2, histories=False)
    for a, b in zip(serial, slim):
        assert b.acc.shape == (3, 0) and b.eta.shape == (4, 0) and b.t.size == 0 and b.q is None
        assert a.ride_indices == b.ride_indices and a.ride_index_fd == b.ride_index_fd
        assert a.track == b.track and a.vehicle == b.vehicle


def test_a_spawned_process_pool_works_and_a_forking_one_is_refused(serial):
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as ex:
        results = run_sweep(SPECS[:2], batch=2, executor=ex)
    for a, b in zip(serial, results):
        _same(a, b)
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("fork")) as ex:
        with pytest.raises(InputError, match="get_context\\('spawn'\\)"):
            run_sweep(SPECS[:2], batch=2, executor=ex)

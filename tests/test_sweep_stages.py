"""The sweep's own bookkeeping: stage times, the default batch size, the retry count (each test
kills a mutant of ridesim/run/sweep.py that the suite let through; docs/testing.md)."""

import pytest

from ridesim.run import sweep
from ridesim.run import sweep_specs
from ridesim.run.sweep import SweepTimes, plan, run_batch, run_sweep
from test_sweep import _Flaky

SPECS = sweep_specs(speeds=(110, 130, 150), duration=5.0, settle=1.0, points=("centre",))


def test_stage_times_add_every_lap(monkeypatch):
    ticks = iter(range(10_000))
    monkeypatch.setattr(sweep.time, "perf_counter", lambda: float(next(ticks)))   # one second a call
    times = run_batch(plan(SPECS, batch=8)[0]).times
    # a fresh SweepTimes starts at zero, and each stage adds one second per lap: the system and
    # the inputs once for the batch, comfort, fd and results once per run, the kernel once
    assert SweepTimes().seconds == dict.fromkeys(sweep.STAGES, 0.0)
    assert times.seconds == {"prepare": 1.0, "inputs": 1.0, "kernel": 1.0, "comfort": 3.0,
                             "fd": 3.0, "results": 3.0}


def test_a_batch_holds_eight_runs_by_default():
    specs = sweep_specs(speeds=tuple(range(110, 210, 10)), duration=5.0)   # 10 runs, one group
    assert [len(b.indices) for b in plan(specs)] == [8, 2]


def test_a_batch_is_submitted_once_and_retried_retries_times():
    ex = _Flaky(fail=2)               # the batch's first two submissions are lost
    (r,) = run_sweep(SPECS[:1], executor=ex, retries=2)
    assert ex.submitted == 3 and r.spec == SPECS[0]
    ex.shutdown()
    ex = _Flaky(fail=10)
    with pytest.raises(RuntimeError, match="failed 3 times"):
        run_sweep(SPECS[:1], executor=ex, retries=2)
    assert ex.submitted == 3          # once, then twice more, then refused
    ex.shutdown()


def test_batches_of_one_sweep_build_its_systems_once_in_a_process_and_a_new_sweep_anew(monkeypatch):
    """A batch run without ``systems`` (as on a worker) reuses the systems its sweep's earlier
    batches built in this process and gives the serial path's bits; the batches of another plan
    (another sweep, whose vehicle files may have changed) build them again."""
    from ridesim.vertical import assembly
    from test_sweep import _same

    built, assemble = [], assembly.assemble
    monkeypatch.setattr(assembly, "assemble", lambda *a, **k: built.append(1) or assemble(*a, **k))
    serial = run_sweep(SPECS, batch=1)
    assert len(built) == 1
    outcomes = [run_batch(b) for b in plan(SPECS, batch=1)]      # three batches, one system
    assert len(built) == 2
    for outcome, ref in zip(outcomes, serial):
        _same(outcome.results[0], ref)
    run_batch(plan(SPECS, batch=1)[0])
    assert len(built) == 3


def test_a_batch_outcome_pickles_its_histories_as_out_of_band_buffers():
    """Every history of a result is a contiguous array (the states Fortran-ordered), so pickle
    protocol 5 (Dask's) hands it over as a buffer; a strided view would be copied into the
    pickle's bytes and out again."""
    import dataclasses
    import pickle

    outcome = run_batch(plan([dataclasses.replace(s, keep_states=True) for s in SPECS])[0])
    buffers = []
    inband = pickle.dumps(outcome, protocol=5, buffer_callback=buffers.append)
    histories = sum(a.nbytes for r in outcome.results
                    for a in (r.t, r.eta, r.eta_dot, r.acc, r.disp, r.q))
    assert sum(b.raw().nbytes for b in buffers) >= histories
    assert len(inband) < 0.01 * histories

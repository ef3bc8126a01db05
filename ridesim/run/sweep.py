"""Sweeps: many runs in batches through their model, here or on an executor.

The stages of a sweep, each a function of its own so that its cost shows in the code and in
:class:`SweepTimes`:

1. :func:`plan` groups the runs into :class:`Batch` es: runs whose model puts them in one group
   (:meth:`ridesim.run.model.LinearModel.group`: vehicle, load, equipment, direction, for the
   lateral direction the speed, and the time grid), at most ``batch`` of them. A batch is the unit
   of work, here and on a cluster.
2. :func:`run_batch` does everything for one batch and is the only function a worker runs: the
   model (:func:`ridesim.run.model_for`) prepares each run (system, evaluation points, track
   inputs: a :class:`~ridesim.run.PreparedRun`), their inputs are stacked
   (:func:`ridesim.run.step.stack`) and the model steps them together (the "kernel" stage), then
   for each run :func:`ridesim.run.ride_indices` (every point and method), the model's
   frequency-domain check and its :class:`~ridesim.run.RunResult`.
3. :func:`run_sweep` runs the batches one after the other, or submits them to any
   :class:`concurrent.futures.Executor` (a Dask ``Client.get_executor()``, a standard-library
   pool) and hands each result to ``on_result`` in the order the batches complete, in the one
   process that called it (where the HDF5 file is written).

The sweep knows models only through the contract of :mod:`ridesim.run.model`. A batch gives
bit-identical results wherever it runs: the same function, on the same runs.
"""

from __future__ import annotations

import threading
import time
import uuid
from concurrent.futures import FIRST_COMPLETED, wait
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError, OutOfMemoryError, ParameterError, RidesimError
from . import PreparedRun, RunResult, RunSpec, check_spec, model_for, ride_indices  # noqa: F401 (PreparedRun: its old home)
from .step import stack

#: Stages timed by :class:`SweepTimes`, in the order a batch passes them.
STAGES = ("prepare", "inputs", "kernel", "comfort", "fd", "results")


@dataclass
class SweepTimes:
    """Seconds spent in each stage (summed over batches, wherever they ran) and the work done."""

    seconds: dict = field(default_factory=lambda: dict.fromkeys(STAGES, 0.0))
    runs: int = 0
    run_steps: int = 0

    def add(self, other: "SweepTimes"):
        for k, v in other.seconds.items():
            self.seconds[k] = self.seconds.get(k, 0.0) + v
        self.runs += other.runs
        self.run_steps += other.run_steps

    def total(self) -> float:
        return float(sum(self.seconds.values()))


class _Clock:
    def __init__(self, times: SweepTimes):
        self.times, self.t = times, time.perf_counter()

    def lap(self, stage: str):
        now = time.perf_counter()
        self.times.seconds[stage] += now - self.t
        self.t = now


@dataclass(frozen=True)
class Batch:
    """Runs stepped together: their positions in the sweep, their definitions and the sweep's
    token (:func:`plan` gives every batch of one sweep the same, new one; see :func:`run_batch`)."""

    indices: tuple
    specs: tuple
    sweep: str = field(default="", compare=False)


@dataclass
class BatchOutcome:
    """What :func:`run_batch` returns: the results (in the batch's order) and its stage times."""

    indices: tuple
    results: list
    times: SweepTimes


def _group_key(s: RunSpec) -> tuple:
    model = model_for(s)
    return (model.name, *model.group(s))


def plan(specs, batch: int = 8) -> list:
    """The batches of a sweep: runs of the same group (see the module), ``batch`` at a time, all
    with one new sweep token (by which the batches share their systems wherever they run)."""
    groups: dict = {}
    for i, s in enumerate(specs):
        groups.setdefault(_group_key(s), []).append(i)
    out, token = [], uuid.uuid4().hex
    for idx in groups.values():
        for start in range(0, len(idx), batch):
            chunk = tuple(idx[start:start + batch])
            out.append(Batch(indices=chunk, specs=tuple(specs[i] for i in chunk), sweep=token))
    return out


#: Systems built in this process for the batches of the latest sweeps, by sweep token: a worker
#: builds each system once per sweep, as the serial path does, not once per batch (a vertical
#: lhb-tare system is read, calibrated and assembled in about 5 ms; a nonlinear coach's
#: wheel-rail table takes far longer). Only :data:`_SWEEPS_KEPT` sweeps are kept, so that a
#: long-lived worker neither grows nor serves a later sweep a system built from files since edited.
_systems_by_sweep: dict = {}
_SWEEPS_KEPT = 2
_systems_lock = threading.Lock()


def _sweep_systems(batch: Batch) -> dict:
    """The systems cache shared by the batches of ``batch``'s sweep in this process ({} for a
    batch made without :func:`plan`)."""
    if not batch.sweep:
        return {}
    with _systems_lock:
        systems = _systems_by_sweep.pop(batch.sweep, None)
        if systems is None:
            systems = {}
            while len(_systems_by_sweep) >= _SWEEPS_KEPT:
                _systems_by_sweep.pop(next(iter(_systems_by_sweep)))   # the oldest sweep
        _systems_by_sweep[batch.sweep] = systems                      # now the newest
        return systems


def run_batch(batch: Batch, on_chunk=None, systems: dict | None = None,
              histories: bool = True) -> BatchOutcome:
    """Everything for one batch, from the run definitions to the results (see the module).

    Without ``systems`` (a batch on an executor) the batch shares the systems of the other batches
    of its sweep that ran in this process (:func:`_sweep_systems`), as the serial path shares one
    dict: the same systems, built by the same functions, so the same bits.

    With ``histories=False`` the results carry no time histories (``t``, ``eta``, ``eta_dot``,
    ``acc``, ``disp`` of length 0 along time, no ``q``): what a sweep stored at the summary level
    needs, without moving the histories from a worker to the writer.

    Raises
    ------
    OutOfMemoryError
        An allocation failed (MemoryError, std::bad_alloc) although the sweep's estimate fit what
        :func:`ridesim.values.memory_budget` saw: one line naming the batch's runs and their size.
    """
    try:
        return _run_batch(batch, on_chunk, systems, histories)
    except RidesimError:
        raise
    except Exception as exc:
        if not _is_allocation_failure(exc):
            raise
        from .size import estimate_sweep
        from ..values import budget_text, bytes_text

        first = batch.specs[0]
        others = len(batch.specs) - 1
        need = estimate_sweep(batch.specs, batch=len(batch.specs))[0]
        raise OutOfMemoryError(
            f"run {first.name()} ({first.speed_kmh:g} km/h, {first.settle + first.duration:g} s at "
            f"dt {first.dt:g} s{f', with {others} more in its batch' if others else ''}) ran out "
            f"of memory ({type(exc).__name__}: {exc or 'no more memory'}): its estimate was about "
            f"{bytes_text(need)}, and {budget_text()} (a limit ridesim does not see, or memory "
            "taken since): shorten the runs "
            "(--duration, --dt, --band) or give the process more memory") from None


def _run_batch(batch: Batch, on_chunk, systems, histories) -> BatchOutcome:
    times = SweepTimes()
    clock = _Clock(times)
    systems = _sweep_systems(batch) if systems is None else systems
    model = model_for(batch.specs[0])   # one model per batch: its name leads the group key
    for s in batch.specs:
        model.system(s, systems)
    clock.lap("prepare")
    runs = [model.prepare(s, systems) for s in batch.specs]
    G, etas, eta_dots = stack(runs)
    clock.lap("inputs")
    res = model.step(runs, G, etas, eta_dots, on_chunk)
    del etas, eta_dots
    clock.lap("kernel")
    vehicle_dicts: dict = {}
    results = []
    extra, quantities = getattr(res, "extra", None) or {}, getattr(res, "quantities", None)
    for r, run in enumerate(runs):
        s = run.spec
        k0 = int(round(s.settle / s.dt))
        acc = np.ascontiguousarray(res.acc[r][:, k0:])
        ri = ride_indices(run, acc)
        clock.lap("comfort")
        fd = model.fd_ride_index(run)
        clock.lap("fd")
        vid = id(run.vehicle)
        if vid not in vehicle_dicts:
            vehicle_dicts[vid] = run.vehicle.to_dict()
        system = run.system
        inputs = run.inputs
        if histories:
            # contiguous copies, not views: pickle (protocol 5, Dask's) sends a contiguous array as
            # an out-of-band buffer, a strided view as bytes copied into the stream and out again,
            # and a view keeps the settling part alive with it
            t = inputs.t[k0:] - inputs.t[k0]
            eta, eta_dot = (np.ascontiguousarray(a[:, k0:]) for a in (inputs.eta, inputs.eta_dot))
            disp = np.ascontiguousarray(res.disp[r][:, k0:])
        else:   # empty arrays, not views: nothing of the run's histories is kept alive
            t, eta, eta_dot = np.empty(0), np.empty((inputs.eta.shape[0], 0)), np.empty((inputs.eta.shape[0], 0))
            acc = disp = np.empty((acc.shape[0], 0))
        results.append(RunResult(
            spec=s, t=t, eta=eta, eta_dot=eta_dot, acc=acc, disp=disp,
            positions=run.positions, ride_indices=ri, ride_index_fd=fd,
            vehicle=vehicle_dicts[vid], track=run.track,
            system=dict(EI_Nm2=system.meta.get("EI"), calibration=system.meta.get("calibration"),
                        direction=s.direction, input_labels=list(system.input_labels),
                        dof_labels=list(system.dof_labels),
                        axle_positions_m=[float(v) for v in system.input_positions]),
            q=None if res.q is None or not histories else res.q[r][:, k0:],
            extra={k: dict(h, data=np.ascontiguousarray(h["data"][r][:, k0:])) for k, h in extra.items()}
            if histories else {},
            quantities=dict(quantities[r]) if quantities else {}))
        clock.lap("results")
    times.runs = len(runs)
    times.run_steps = int(sum(r.inputs.t.size for r in runs))
    return BatchOutcome(indices=batch.indices, results=results, times=times)


#: Exceptions that are the runs' own fault: never retried (a retry would fail the same way).
_INPUT_ERRORS = (InputError, ParameterError, OutOfMemoryError)


def _is_allocation_failure(exc: BaseException) -> bool:
    """MemoryError (numpy's _ArrayMemoryError is one), or a C++ std::bad_alloc passed on as
    another exception by a compiled library."""
    return isinstance(exc, MemoryError) or "bad_alloc" in str(exc)


def run_sweep(specs, on_result=None, progress=None, batch: int = 8, keep: bool = True,
              executor=None, times: SweepTimes | None = None, retries: int = 2,
              histories: bool = True) -> list:
    """Run a list of :class:`~ridesim.run.RunSpec`; call ``on_result(result)`` as each
    run completes.

    Runs of the same vehicle, load and length are stepped together through
    :func:`ridesim.integrate.newmark_batch` (up to ``batch`` at a time); each is bit-identical to a
    single run.

    Parameters
    ----------
    specs : iterable of RunSpec
    on_result : callable, optional
        Called with each :class:`~ridesim.run.RunResult` in this process, as its batch
        completes (in completion order with an executor).
    progress : callable, optional
        ``progress(done, total)`` as the runs are stepped (``done`` counts runs; it is fractional
        while a batch is part-way, serially) and after each batch.
    batch : int
        Runs per batch (the unit of work).
    keep : bool
        Return the results (in the order of ``specs``); with False the list holds None, so that
        a long sweep written run by run through ``on_result`` keeps no time histories in memory.
    executor : concurrent.futures.Executor, optional
        Run the batches there: ``distributed.Client(...).get_executor()`` (a Dask cluster), or a
        standard-library pool. Without it the batches run here, one after the other. A process
        pool must start its workers with "spawn" or "forkserver"
        (``ProcessPoolExecutor(mp_context=multiprocessing.get_context("spawn"))``): a forked child
        of a process whose compiled kernel has started its OpenMP threads is killed by the
        OpenMP runtime.
    times : SweepTimes, optional
        Receives the seconds of each stage, summed over the batches.
    histories : bool
        False: the results carry the ride indices and parameters only (see :func:`run_batch`).
    retries : int
        Times a batch is submitted again after it failed for a reason other than its input (a
        worker that died, a lost connection). Dask itself already reschedules the tasks of a
        worker that dies; this covers executors that do not.

    Returns
    -------
    list
        The results, or None for each with ``keep=False``.
    """
    specs = list(specs)
    for s in specs:
        check_spec(s)
    batches = plan(specs, batch)
    results: list = [None] * len(specs)
    total = len(specs)
    done = 0
    if progress:
        progress(0, total)

    def deliver(outcome: BatchOutcome):
        nonlocal done
        if times is not None:
            times.add(outcome.times)
        for i, result in zip(outcome.indices, outcome.results):
            if on_result is not None:
                on_result(result)
            results[i] = result if keep else None
        done += len(outcome.indices)
        if progress:
            progress(done, total)

    if executor is None:
        systems: dict = {}
        for b in batches:
            on_chunk = (None if progress is None else
                        lambda fraction, base=done, size=len(b.indices): progress(base + fraction * size, total))
            deliver(run_batch(b, on_chunk, systems, histories))
        return results
    run_tasks(executor, run_batch, batches, deliver, retries, args=(None, None, histories),
              describe=lambda b: f"a batch of {len(b.indices)} runs")
    return results


def run_tasks(executor, fn, tasks, deliver, retries: int = 2, args: tuple = (),
              describe=lambda task: "a task"):
    """Run ``fn(task, *args)`` for every task on ``executor`` and ``deliver(outcome)`` each result
    in this process as it completes: the sweep engine's submission, shared by every study that
    runs through it (:func:`run_sweep`'s batches, :mod:`ridesim.sensitivity`'s samples).

    A task whose worker failed for a reason other than its input (a worker that died, a lost
    connection) is submitted again, up to ``retries`` times; an input error (InputError,
    ParameterError, OutOfMemoryError) cancels the rest and is raised. ``describe(task)`` names a
    task in the error of one that failed for good (a RuntimeError). A
    :class:`~concurrent.futures.ProcessPoolExecutor` that forks its workers is refused (OpenMP
    kills a forked child of a process whose compiled kernel has started its threads). A Dask
    executor must be ``client.get_executor(pure=False)`` (as :func:`ridesim.run.cluster.executor`
    gives) for a retry to run again: Dask names a pure task by its function and arguments, so a
    resubmitted one gets the failed task's error back at once.
    """
    from concurrent.futures import ProcessPoolExecutor

    context = getattr(executor, "_mp_context", None)
    if isinstance(executor, ProcessPoolExecutor) and context is not None and \
            context.get_start_method() == "fork":
        raise InputError("a ProcessPoolExecutor that forks its workers cannot run ridesim's "
                         "compiled kernel (OpenMP kills a forked child): create it with "
                         "mp_context=multiprocessing.get_context('spawn')")
    pending = {executor.submit(fn, t, *args): (t, 0) for t in tasks}
    try:
        while pending:
            finished, _ = wait(list(pending), return_when=FIRST_COMPLETED)
            for fut in finished:
                t, tries = pending.pop(fut)
                try:
                    outcome = fut.result()
                except _INPUT_ERRORS:
                    raise
                except Exception as exc:
                    if tries >= retries:
                        raise RuntimeError(f"{describe(t)} failed {tries + 1} times on the "
                                           f"executor ({type(exc).__name__}: {exc})") from exc
                    pending[executor.submit(fn, t, *args)] = (t, tries + 1)
                    continue
                deliver(outcome)
    finally:
        for fut in pending:
            fut.cancel()

"""A study run: its samples in tasks through the sweep engine, each task stored as it completes,
then the analysis.

1. The design (:meth:`Study.unit_samples`) and the values of every row are computed here, in the
   process that writes the file; the rows the file already holds (a resumed or extended study)
   are left out.
2. The other rows go in :class:`Task` s of ``grain`` rows: the unit of work, here one after the
   other or on any executor through :func:`ridesim.run.sweep.run_tasks` (a Dask
   ``Client.get_executor()``: ``--workers N`` / ``--scheduler ADDRESS``), which resubmits a task
   whose worker died. A task carries its evaluator and its rows' values, nothing else, and every
   row is evaluated on its own: a row's outputs do not depend on the task, the worker or the
   order, so a resumed study gives the same outputs, and the same indices, bit for bit.
3. Each outcome lands in the study file (:class:`ridesim.store.study.StudyFile`) in this process.
4. With every row present, :func:`ridesim.sensitivity.analyse.analyse` gives the indices and
   distributions, stored in the file too.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .analyse import CONFIDENCE

#: Target seconds of computing per task (the grain chosen from the evaluator's estimate): long
#: enough that a task's transfer and scheduling (milliseconds on Dask) are a small share.
TASK_SECONDS = 2.0


@dataclass(frozen=True)
class Task:
    """Rows of the design to evaluate: their indices and their values (k, d)."""

    model: object
    keys: tuple
    rows: np.ndarray
    values: np.ndarray


@dataclass
class TaskOutcome:
    rows: np.ndarray
    outputs: np.ndarray
    notes: np.ndarray


def evaluate_task(task: Task) -> TaskOutcome:
    """The outputs of a task's rows (the function a worker runs)."""
    samples = [dict(zip(task.keys, (float(v) for v in row))) for row in task.values]
    Y, notes = task.model.evaluate(samples)
    return TaskOutcome(rows=task.rows, outputs=Y, notes=notes)


def grain_for(study) -> int:
    """Rows per task: about :data:`TASK_SECONDS` of computing, at least 1."""
    return max(1, int(TASK_SECONDS / max(study.model.seconds_per_sample(), 1e-9)))


def tasks_of(study, values: np.ndarray, todo: np.ndarray, grain: int) -> list:
    keys = tuple(p.key for p in study.parameters)
    return [Task(study.model, keys, todo[i:i + grain], values[todo[i:i + grain]])
            for i in range(0, todo.size, grain)]


@dataclass
class StudyResult:
    """A finished study: its design, outputs and analysis."""

    study: object
    unit: np.ndarray
    values: np.ndarray
    outputs: np.ndarray
    notes: np.ndarray
    analysis: list
    computed: int          #: rows computed by this call (the others came from the file)

    def to_dict(self) -> dict:
        """JSON-ready: the study (vehicle, method, samples, parameters) and each output's
        analysis (what ``--json`` prints, the plot and the report take)."""
        s = self.study
        return {"vehicle": getattr(s.model, "vehicle", s.model.definition().get("function")),
                "method": s.method, "samples": s.samples, "rows": s.rows,
                "computed": self.computed, "seed": s.seed, "confidence": CONFIDENCE,
                "parameters": [p.to_dict() for p in s.parameters], "outputs": self.analysis}


def run_study(study, path=None, executor=None, resume: bool = False, overwrite: bool = False,
              progress=None, grain: int | None = None, retries: int = 2) -> StudyResult:
    """Run ``study`` (module docstring), writing ``path`` when given (``resume``: continue the
    file's study, or extend it; ``overwrite``: replace it).

    ``executor``: a :class:`concurrent.futures.Executor` (Dask's), None for this process;
    ``progress(done, total)`` after each task; ``grain``: rows per task (default
    :func:`grain_for`).
    """
    from ..run.sweep import run_tasks
    from .analyse import analyse
    from .design import check_size

    check_size(study)
    unit = study.unit_samples()
    values = study.values(unit)
    n, m = unit.shape[0], len(study.model.names)
    outputs, notes = np.full((n, m), np.nan), np.zeros((n, m), dtype=np.int8)
    done = np.zeros(n, dtype=bool)
    store = None
    if path is not None:
        from ..store.study import StudyFile, read_study

        store = StudyFile(path, study.definition(), study.key(), n, study.model.names,
                          overwrite=overwrite, resume=resume)
        if store.done.any():
            have = read_study(path)
            rows = np.flatnonzero(store.done)
            if not np.array_equal(have["unit"][rows], unit[rows]):
                store.close()
                from ..errors import InputError

                raise InputError(f"{path}: its stored samples differ from this study's design "
                                 "(another SALib version?): give another --out or --overwrite")
            outputs[rows], notes[rows], done[rows] = have["outputs"][rows], have["notes"][rows], True
    todo = np.flatnonzero(~done)
    computed = [0]
    try:
        if progress:
            progress(int(done.sum()), n)

        def deliver(outcome: TaskOutcome):
            r = outcome.rows
            outputs[r], notes[r], done[r] = outcome.outputs, outcome.notes, True
            if store is not None:
                store.write_task(r, unit[r], values[r], outcome.outputs, outcome.notes)
            computed[0] += r.size
            if progress:
                progress(int(done.sum()), n)

        tasks = tasks_of(study, values, todo, grain or grain_for(study))
        if executor is None:
            for t in tasks:
                deliver(evaluate_task(t))
        else:
            run_tasks(executor, evaluate_task, tasks, deliver, retries,
                      describe=lambda t: f"a task of {t.rows.size} samples (rows {t.rows[0]}-{t.rows[-1]})")
        analysis = analyse(study, outputs, notes, unit)
        if store is not None:
            store.write_analysis(analysis)
    finally:
        if store is not None:
            store.close()
    return StudyResult(study=study, unit=unit, values=values, outputs=outputs, notes=notes,
                       analysis=analysis, computed=computed[0])

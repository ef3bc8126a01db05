"""The file of a sensitivity study: its definition, its samples' outputs as tasks complete, its
analysis (format "ridesim-study", docs/uncertainty.md#the-study-file).

Layout (plain h5py can read it)::

    /                  attrs: format, format_version, study_key, definition_json, software_version,
                              created_utc, rows (the design's), analysis_json (once analysed)
    /tasks/<first row> one group per completed task: rows (k,) int64, unit (k, d), values (k, d),
                       outputs (k, m), notes (k, m) int8; attrs: checksum_sha256 (of them all)
    /_partial/...      a task being written (dropped on resume)

The safety rules are the result file's (:mod:`ridesim.store.write`): one writer at a time (the
sidecar lock), every dataset with HDF5's fletcher32 checksum and each task a SHA-256; a task is
staged under /_partial and moved to /tasks when complete, with SIGINT and SIGTERM held off while
it lands; the file is opened and closed around each write, so that a ``kill -9`` between writes
leaves it whole and one during a write loses that task only. A new file (or ``overwrite``) is
built beside the target and moved onto it when its first task lands, so that a refused or
interrupted start leaves an existing file as it was. On resume the tasks whose checksums hold are
kept and their rows are not computed again; a file of another study (another key) is refused.
"""

from __future__ import annotations

import json as _json
import os as _os

import numpy as np

from ..errors import InputError
from ._layout import _READ_ERRORS, _digest_of, _h5, _now, _text, _version
from ._lock import WriterLock as _WriterLock
from .write import _StagedWriter, _signals_held

STUDY_FORMAT, STUDY_FORMAT_VERSION = "ridesim-study", 1
_FIELDS = ("rows", "unit", "values", "outputs", "notes")


def _task_digest(attrs: dict, data: dict) -> str:
    return _digest_of(attrs, {k: (np.asarray(v), {}) for k, v in data.items()})


def read_study(path) -> dict:
    """Everything a study file holds: ``definition`` (dict), ``key``, ``rows`` (the design's
    count), ``names`` (the outputs'), ``analysis`` (list or None), ``done`` (bool per row), and the row arrays ``unit``,
    ``values``, ``outputs``, ``notes`` (NaN / 0 where not computed); tasks whose checksum fails
    are left out and counted in ``damaged``.

    Raises
    ------
    InputError
        No such file, not a study file, or unreadable.
    """
    p = _os.fspath(path)
    if not _os.path.isfile(p):
        raise InputError(f"{p}: no such study file")
    try:
        with _h5(p) as h5:
            if _text(h5.attrs.get("format", "")) != STUDY_FORMAT:
                raise InputError(f"{p} is not a ridesim study file (format "
                                 f"{_text(h5.attrs.get('format', 'none'))!r})")
            definition = _json.loads(_text(h5.attrs["definition_json"]))
            n = int(h5.attrs["rows"])
            analysis = (_json.loads(_text(h5.attrs["analysis_json"]))
                        if "analysis_json" in h5.attrs else None)
            names = _json.loads(_text(h5.attrs["output_names_json"]))
            d, m = len(definition["parameters"]), len(names)
            tasks, damaged = [], 0
            for name in (h5["tasks"] if "tasks" in h5 else {}):
                try:
                    g = h5["tasks"][name]
                    data = {k: g[k][()] for k in _FIELDS}
                    ok = _text(g.attrs["checksum_sha256"]) == _task_digest({}, data)
                except _READ_ERRORS:
                    ok = False
                if ok:
                    tasks.append(data)
                else:
                    damaged += 1
            key = _text(h5.attrs["study_key"])
            created = _text(h5.attrs.get("created_utc", ""))
            version = _text(h5.attrs.get("software_version", ""))
    except InputError:
        raise
    except _READ_ERRORS as exc:
        raise InputError(f"{p}: cannot be read as a study file ({type(exc).__name__}: {exc})") from None
    out = dict(definition=definition, key=key, rows=n, names=names, analysis=analysis, damaged=damaged,
               created_utc=created, software_version=version,
               done=np.zeros(n, dtype=bool), unit=np.full((n, d), np.nan),
               values=np.full((n, d), np.nan), outputs=np.full((n, m), np.nan),
               notes=np.zeros((n, m), dtype=np.int8))
    for t in tasks:
        r = t["rows"]
        keep = r < n       # a longer study's rows beyond this file's design are not read
        for k in ("unit", "values", "outputs", "notes"):
            out[k][r[keep]] = t[k][keep]
        out["done"][r[keep]] = True
    return out


def is_study_file(path) -> bool:
    """Whether ``path`` is a readable HDF5 file of format "ridesim-study" (False, never an error,
    for anything else)."""
    p = _os.fspath(path)
    if not _os.path.isfile(p):
        return False
    try:
        with _h5(p) as h5:
            return _text(h5.attrs.get("format", "")) == STUDY_FORMAT
    except _READ_ERRORS:
        return False


def check_resume(path, key: str) -> dict:
    """:func:`read_study` of ``path``, refused (one InputError) when it holds another study than
    the one of ``key`` (:meth:`ridesim.sensitivity.Study.key`): what ``--resume`` checks first."""
    have = read_study(path)
    if have["key"] != key:
        raise InputError(f"{_os.fspath(path)} holds another study (its vehicle, outputs, "
                         "parameters, method or seed differ): give another --out, or "
                         "--overwrite to replace it")
    return have


class StudyFile(_StagedWriter):
    """Writer of a study file (module docstring). Every check runs before the file system is
    touched; use it as a context manager so that the writer lock is released.

    ``definition``: the study's (JSON-ready), ``key``: its :meth:`Study.key`, ``rows``: its
    design's count, ``names``: its outputs'. With ``resume`` an existing file of the same key is continued (its design
    may be extended: a Sobol' study's rows are a prefix of a larger one's).
    """

    def __init__(self, path, definition: dict, key: str, rows: int, names, overwrite: bool = False,
                 resume: bool = False):
        self.path = _os.fspath(path)
        self._lock = None
        self._staged = None
        self.done = np.zeros(rows, dtype=bool)
        self.damaged = 0
        self.rows = rows
        if overwrite and resume:
            raise InputError("--resume and --overwrite exclude each other")
        exists = self._check_target(overwrite, resume, "study.h5",
                                    "use --resume to continue the study in it or --overwrite to "
                                    "replace it")
        resuming = exists and resume
        if resuming:
            have = check_resume(self.path, key)
            self.damaged = have["damaged"]
            self.done[: min(rows, have["rows"])] = have["done"][:rows]
        self._lock = _WriterLock(self.path)
        try:
            attrs = dict(format=STUDY_FORMAT, format_version=STUDY_FORMAT_VERSION, study_key=key,
                         definition_json=_json.dumps(definition, default=str), rows=rows,
                         output_names_json=_json.dumps(list(names)))
            if resuming:
                with _signals_held(), _h5(self.path, "a") as h5:
                    if "_partial" in h5:
                        del h5["_partial"]
                    h5.attrs.update(attrs)      # an extended design: the new count
                    if rows != have["rows"] and "analysis_json" in h5.attrs:
                        del h5.attrs["analysis_json"]   # the smaller design's analysis
                    h5.flush()
            else:
                self._staged = self.path + ".tmp"
                with _h5(self._staged, "w") as h5:
                    h5.attrs.update(attrs, software_version=_version(), created_utc=_now())
                    h5.create_group("tasks")
        except BaseException:
            self.close()
            raise

    def write_task(self, rows, unit, values, outputs, notes):
        """One completed task's rows, atomically."""
        if self._lock is None:
            raise RuntimeError("write_task on a closed StudyFile")
        data = dict(rows=np.asarray(rows, dtype=np.int64), unit=np.asarray(unit, dtype=float),
                    values=np.asarray(values, dtype=float), outputs=np.asarray(outputs, dtype=float),
                    notes=np.asarray(notes, dtype=np.int8))
        name = f"{int(data['rows'][0]):09d}"
        with _signals_held():
            with _h5(self._staged or self.path, "a") as h5:
                if "_partial" in h5:
                    del h5["_partial"]
                g = h5.create_group(f"_partial/{name}")
                for k, v in data.items():
                    g.create_dataset(k, data=v, fletcher32=True, chunks=True)
                g.attrs["checksum_sha256"] = _task_digest({}, data)
                if f"tasks/{name}" in h5:
                    del h5[f"tasks/{name}"]
                h5.move(f"_partial/{name}", f"tasks/{name}")
                del h5["_partial"]
                h5.flush()
            if self._staged is not None:
                _os.replace(self._staged, self.path)
                self._staged = None
        self.done[data["rows"]] = True

    def write_analysis(self, analysis: list):
        """The analysis of the complete study (JSON in the root attributes)."""
        with _signals_held(), _h5(self._staged or self.path, "a") as h5:
            h5.attrs["analysis_json"] = _json.dumps(analysis)
            h5.flush()
        if self._staged is not None:
            _os.replace(self._staged, self.path)
            self._staged = None

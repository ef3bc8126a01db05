"""Writing a result file: one run at a time, each landing whole (docs/hdf5-layout.md, "Safety")."""

from __future__ import annotations

import json as _json
import os as _os
import signal as _signal
import threading as _threading
from contextlib import contextmanager as _contextmanager

import numpy as np

from ._lock import WriterLock as _WriterLock
from ..errors import InputError
from ._layout import (CHUNK_SAMPLES, COMPRESSIONS, DEFAULT_STORE, FORMAT, FORMAT_VERSION,
                      STORE_LEVELS, _READ_ERRORS, _WRITER_ADVICE, _check_format, _digest_of, _h5,
                      _now, _plain, _reading, _root_problem, _rows_of, _run_groups, _runs_level,
                      _seal_root, _summary_problem, _summary_table, _text, _version)
from .read import is_damaged, verify_runs


@_contextmanager
def _signals_held():
    """Defer SIGINT and SIGTERM until the block ends (main thread only)."""
    if _threading.current_thread() is not _threading.main_thread():
        yield
        return
    pending = []
    old = {s: _signal.getsignal(s) for s in (_signal.SIGINT, _signal.SIGTERM)}
    for s in old:
        _signal.signal(s, lambda signum, frame: pending.append(signum))
    try:
        yield
    finally:
        for s, h in old.items():
            _signal.signal(s, h)
        for signum in pending:
            _signal.raise_signal(signum)


class _StagedWriter:
    """What the writers of ridesim's files share (:class:`ResultFile`, and the study file's
    :class:`ridesim.store.study.StudyFile`): the target's checks before anything is touched, the
    writer lock, the context manager, and a staged new file removed if nothing ever landed."""

    _lock = None
    _staged = None

    def _check_target(self, overwrite: bool, resume: bool, example: str, exists: str) -> bool:
        """Refuse a folder, an existing file without ``overwrite`` or ``resume`` (``exists``
        says what to do), a missing folder or no permission; True if the file exists."""
        if _os.path.isdir(self.path):
            raise InputError(f"--out {self.path} is a folder; give a file name, e.g. "
                             f"{_os.path.join(self.path, example)}")
        found = _os.path.lexists(self.path)
        if found and not (overwrite or resume):
            raise InputError(f"{self.path} exists; {exists}")
        folder = _os.path.dirname(_os.path.abspath(self.path))
        if not _os.path.isdir(folder):
            raise InputError(f"cannot write {self.path}: folder {folder} does not exist")
        if not _os.access(folder, _os.W_OK) or (found and not _os.access(self.path, _os.W_OK)):
            raise InputError(f"cannot write {self.path}: permission denied")
        return found

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        self.close()

    def close(self):
        """Release the writer lock; remove the staged new file if nothing ever landed in it."""
        staged, self._staged = getattr(self, "_staged", None), None
        if staged is not None:
            try:
                _os.unlink(staged)
            except FileNotFoundError:
                pass
        lock, self._lock = getattr(self, "_lock", None), None
        if lock is not None:
            lock.release()


class ResultFile(_StagedWriter):
    """Writer of a result file; each :meth:`write_run` is a complete, self-contained update.

    Every check (options, folder, permissions, the file's format, another writer) runs before the
    file system is touched. Use it as a context manager (or call :meth:`close`) so that the writer
    lock is released.

    Parameters
    ----------
    path : str or path-like
        The result file.
    overwrite : bool
        Replace an existing file (it is replaced when the first run lands, not before).
    resume : bool
        Add to an existing file; runs already complete and undamaged are kept (:meth:`keys`); a
        damaged /summary or damaged root attributes are rebuilt by the first :meth:`write_run`
        or by :meth:`repair`.
    store : {"summary", "outputs", "all"}, optional
        What each run stores (:data:`STORE_LEVELS`); a resumed file must keep its level. Default:
        "outputs", and "all" for a run whose result kept every DOF.
    compression : {"none", "gzip"}
        Compression of the time histories (:data:`COMPRESSIONS`).

    Raises
    ------
    InputError
        Both ``overwrite`` and ``resume``; an existing file without either; ``path`` a folder; no
        folder or no permission; not a ridesim result file; another process writing it.
    """

    def __init__(self, path, overwrite: bool = False, resume: bool = False,
                 store: str | None = None, compression: str = "none"):
        self.path = _os.fspath(path)
        self._lock = None
        self._staged = None
        self.damaged: dict = {}   #: run name -> why it is damaged (found on resume; recomputed)
        self._keys: set = set()
        self._rows: dict = {}     #: run name -> its summary rows (the /summary table)
        self._summary_synced = False  #: /summary rebuilt by this writer (then only appended to)
        self._repairs: dict = {}  #: "/summary", "root attributes" -> why (found on resume; rebuilt)
        self._root_rebuilt = False
        if store is not None and store not in STORE_LEVELS:
            raise InputError(f"--store {store}: choose one of {', '.join(STORE_LEVELS)}")
        if compression not in COMPRESSIONS:
            raise InputError(f"--compression {compression}: choose one of {', '.join(COMPRESSIONS)}")
        self.store, self.compression = store, compression
        if overwrite and resume:
            raise InputError("--resume and --overwrite exclude each other: --resume adds the missing "
                             "runs to the file, --overwrite replaces it")
        exists = self._check_target(overwrite, resume, "ridesim-results.h5",
                                    "pass resume=True to add the missing runs to it or "
                                    "overwrite=True to replace it")
        resuming = exists and resume
        if resuming:
            _check_format(self.path)
            if store is not None:
                _check_level(self.path, store)
        self._lock = _WriterLock(self.path)
        try:
            if resuming:
                status = verify_runs(self.path)
                self.damaged = {n: why for n, (key, why) in status.items() if is_damaged(why)}
                self._keys = {key for n, (key, why) in status.items() if not is_damaged(why)}
                with _h5(self.path, "a") as h5:
                    if "_partial" in h5:
                        del h5["_partial"]
                    skip = set(self.damaged)
                    for name, g in _run_groups(h5):
                        if name not in self.damaged:
                            try:
                                self._rows[name] = _rows_of(name, g)
                            except _READ_ERRORS:
                                skip.add(name)
                    rows = [r for n in sorted(self._rows) for r in self._rows[n]]
                    for part, why in (("/summary", _summary_problem(h5, rows, skip)),
                                      ("the root attributes", _root_problem(h5))):
                        if is_damaged(why):
                            self._repairs[part] = why
            else:
                self._staged = self.path + ".tmp"
                with _h5(self._staged, "w") as h5:
                    h5.attrs.update(format=FORMAT, format_version=FORMAT_VERSION,
                                    software_version=_version(), created_utc=_now(),
                                    store=store or DEFAULT_STORE)
                    _seal_root(h5)
                    h5.create_group("runs")
        except BaseException:
            self.close()
            raise

    def keys(self) -> set:
        """Keys of the runs already complete (and undamaged) in the file."""
        return set(self._keys)

    def repair(self) -> str:
        """Rebuild the parts of a resumed file found damaged or missing when it was opened (the
        /summary table from the sound runs, the root attributes from the runs), unless a
        :meth:`write_run` has already done so.

        The root attributes are rebuilt as ridesim writes them: ``format``, ``format_version``,
        ``store`` (the level of the runs), and the ``software_version`` and ``created_utc`` of the
        earliest run (a file is created when its first run lands). A root header that HDF5
        cannot rewrite in place is left behind: the file's objects are copied into
        ``<path>.tmp``, which is moved onto ``path``.

        Returns
        -------
        str
            One line naming each part rebuilt and why, "" when nothing was damaged.
        """
        if not self._repairs:
            return ""
        if self._lock is None:
            raise RuntimeError("repair on a closed ResultFile")
        self._repair_now(summary=True)
        parts = " and ".join(f"{part} (damaged: {why})" for part, why in self._repairs.items())
        n = len(self._rows)
        return f"{self.path}: rebuilt {parts} from its {n} sound run{'s' if n != 1 else ''}"

    def _repair_now(self, summary: bool):
        """Rebuild (once) the root attributes found damaged, and /summary if ``summary``; a root
        header HDF5 cannot rewrite in place is left behind by copying the file's objects."""
        with _signals_held():
            if "the root attributes" in self._repairs and not self._root_rebuilt:
                try:
                    with _h5(self.path, "a") as h5:
                        _rebuild_root(h5, self.store)
                except _READ_ERRORS:
                    _rebuild_file(self.path, self.store)
                self._root_rebuilt = True
            if summary and "/summary" in self._repairs and not self._summary_synced:
                with _h5(self.path, "a") as h5:
                    _write_summary(h5, [r for n in sorted(self._rows) for r in self._rows[n]])
                    h5.flush()
                self._summary_synced = True

    def write_run(self, result, command_line: str = ""):
        """Write one completed run (a :class:`ridesim.run.RunResult`) atomically."""
        if self._lock is None:
            raise RuntimeError("write_run on a closed ResultFile")
        target = self._staged or self.path
        name = result.spec.name()
        # store=None (the API's default): "all" for a run that kept its states, else "outputs"
        store = self.store or ("all" if result.q is not None else DEFAULT_STORE)
        if not self._staged:
            self._repair_now(summary=False)   # the summary is rebuilt below (first write)
        with _signals_held():
            with _h5(target, "a") as h5:
                _stage_run(h5, result, command_line, store, self.compression)
                _land_run(h5, name)
                replaced = name in self._rows
                self._rows[name] = _rows_of(name, h5[f"runs/{name}"])
                if replaced or not self._summary_synced:   # the table rebuilt from the runs
                    _write_summary(h5, [r for n in sorted(self._rows) for r in self._rows[n]])
                    self._summary_synced = True
                else:                                      # a new run: its rows appended
                    _append_summary(h5, self._rows[name])
                h5.attrs["format_version"] = FORMAT_VERSION  # a resumed version-1 file now holds v2 runs
                if self.store is not None or store == "all":
                    h5.attrs["store"] = store
                _seal_root(h5)
                h5.flush()
            if self._staged is not None:
                _os.replace(self._staged, self.path)
                self._staged = None
            self._keys.add(result.spec.key())


def _dataset(group, name, data, compress=True, **attrs):
    """A chunked dataset with the fletcher32 checksum, deflated after shuffling when ``compress``.

    A 2-D history gets one chunk per channel and :data:`CHUNK_SAMPLES` samples."""
    data = np.asarray(data)
    chunks = True
    if data.dtype.kind == "f" and data.ndim in (1, 2) and data.size:
        chunks = (1,) * (data.ndim - 1) + (min(data.shape[-1], CHUNK_SAMPLES),)
    filters = dict(compression="gzip", compression_opts=1, shuffle=True) if compress else {}
    d = group.create_dataset(name, data=data, fletcher32=True, chunks=chunks, **filters)
    d.attrs.update(attrs)
    return d


class _Digest:
    """The SHA-256 of a run group (see :func:`_digest`), built from the values as they are written
    instead of reading them back."""

    def __init__(self):
        self.group_attrs: dict = {}
        self.datasets: dict = {}

    def dataset(self, group, name, data, **kw):
        d = _dataset(group, name, data, **kw)
        self.datasets[name] = (np.asarray(data), dict(d.attrs))
        return d

    def hexdigest(self, group) -> str:
        return _digest_of(dict(group.attrs), self.datasets)


def _stage_run(h5, result, command_line, store=DEFAULT_STORE, compression="none"):
    """Write the run under /_partial/<name> (any older partial group is dropped first), with the
    datasets of the ``store`` level."""
    spec = result.spec
    if "_partial" in h5:
        del h5["_partial"]
    g = h5.create_group(f"_partial/{spec.name()}")
    direction = getattr(spec, "direction", "vertical")
    digest = _Digest()
    histories = compression == "gzip"
    g.attrs.update(store=store)
    g.attrs.update(key=spec.key(), direction=direction, speed_kmh=spec.speed_kmh, speed_ms=spec.speed_kmh / 3.6,
                   load=spec.load, seed=spec.seed, vehicle=spec.vehicle, dt_s=spec.dt,
                   fs_hz=1.0 / spec.dt, settle_s=spec.settle, software_version=result.software_version,
                   command_line=command_line, created_utc=_now(),
                   spec_json=_json.dumps(_plain(spec.__dict__)),
                   vehicle_json=_json.dumps(_plain(result.vehicle)),
                   track_json=_json.dumps(_plain(result.track)),
                   system_json=_json.dumps(_plain(result.system)),
                   ride_index_fd_json=_json.dumps(result.ride_index_fd))
    if getattr(result, "quantities", None):   # a model's scalar results (absent for the linear models)
        g.attrs["quantities_json"] = _json.dumps(_plain(result.quantities))
    if store != "summary":
        digest.dataset(g, "time", result.t, units="s",
                       description="time from the end of the settling period")
        inputs = ("track elevation under wheelsets 1-4 (front first)" if direction == "vertical" else
                  "alignment [m] and cross-level [rad] under wheelsets 1-4, interleaved (front first)")
        digest.dataset(g, "wheel_inputs/eta", result.eta, compress=histories,
                       units="m" if direction == "vertical" else "m, rad", description=inputs,
                       direction=direction, axle_positions_m=result.system["axle_positions_m"])
        digest.dataset(g, "wheel_inputs/eta_dot", result.eta_dot, compress=histories,
                       description="time derivative of eta",
                       units="m/s" if direction == "vertical" else "m/s, rad/s", direction=direction)
        for key, units, what in (("acc", "m/s^2", "acceleration"), ("disp", "m", "displacement")):
            digest.dataset(g, f"outputs/{key}", result.acc if key == "acc" else result.disp,
                           compress=histories, units=units,
                           description=f"{direction} car-body {what} at the points",
                           direction=direction, positions_m=result.positions,
                           position_names=[str(p) for p in spec.points], fs=1.0 / spec.dt)
        for key, h in getattr(result, "extra", {}).items():   # a model's further histories
            digest.dataset(g, f"outputs/{key}", h["data"], compress=histories,
                           units=h.get("units", ""), description=h.get("description", ""),
                           direction=direction, fs=1.0 / spec.dt,
                           **({"labels": list(h["labels"])} if "labels" in h else {}))
    if store == "all" and result.q is not None:
        digest.dataset(g, "states/q", result.q, compress=histories, units="m or rad",
                       dof_labels=result.system["dof_labels"])
    rows = np.array([(r["position"], r["x_m"], r["direction"], r["method"], r["mean"], r["max"],
                      r["p95"], r["block_s"]) for r in result.ride_indices],
                    dtype=[("position", "S32"), ("x_m", "f8"), ("direction", "S16"),
                           ("method", "S16"), ("mean", "f8"), ("max", "f8"), ("p95", "f8"),
                           ("block_s", "f8")])
    digest.dataset(g, "ride_index", rows,
                   description="Sperling Wz over blocks: mean, max and 95th percentile",
                   block_values_json=_json.dumps([r["values"] for r in result.ride_indices]))
    g.attrs["checksum_sha256"] = digest.hexdigest(g)


def _land_run(h5, name):
    """Move the staged run onto /runs/<name> (replacing a damaged or older one) and rebuild the summary."""
    if f"runs/{name}" in h5:
        del h5[f"runs/{name}"]
    h5.move(f"_partial/{name}", f"runs/{name}")
    del h5["_partial"]


def _write_summary(h5, rows):
    """/summary rebuilt from ``rows`` (extendable, so that later runs are appended to it)."""
    if "summary" in h5:
        del h5["summary"]
    data = _summary_table(rows)
    d = h5.create_dataset("summary", data=data, maxshape=(None,), chunks=(max(64, data.size),),
                          fletcher32=True, compression="gzip", compression_opts=1, shuffle=True)
    d.attrs["description"] = ("Sperling ride index of every run: ride_index = mean over blocks, max, "
                              "p95 = 95th percentile; ride_index_fd = frequency-domain value")


def _append_summary(h5, rows):
    """The rows of one new run added at the end of /summary (no rewrite of the others)."""
    d = h5["summary"]
    data = _summary_table(rows)
    d.resize((d.shape[0] + data.size,))
    d[-data.size:] = data


def _rebuild_root(h5, store=None):
    """The documented root attributes written anew and sealed (a resumed file whose ones were
    damaged); other attributes a user added are left alone."""
    first = {}
    for _, g in _run_groups(h5):
        try:
            if not first or _text(g.attrs["created_utc"]) < first["created_utc"]:
                first = dict(created_utc=_text(g.attrs["created_utc"]),
                             software_version=_text(g.attrs["software_version"]))
        except _READ_ERRORS:
            continue
    h5.attrs.update(format=FORMAT, format_version=FORMAT_VERSION,
                    software_version=first.get("software_version", _version()),
                    created_utc=first.get("created_utc", _now()), store=store or _runs_level(h5))
    _seal_root(h5)


def _rebuild_file(path, store=None):
    """A file whose root header HDF5 cannot rewrite: every object copied (the stored chunks as
    they are) into ``<path>.tmp`` with new root attributes, which is then moved onto ``path``."""
    tmp = path + ".tmp"
    try:
        with _h5(path) as src, _h5(tmp, "w") as dst:
            for name in src:
                if name != "_partial":
                    src.copy(src[name], dst, name=name)
            _rebuild_root(dst, store)
        _os.replace(tmp, path)
    finally:
        if _os.path.exists(tmp):
            _os.unlink(tmp)


def _check_level(path, store):
    """A resumed file keeps one store level (see :func:`_runs_level`; the root attribute unless
    it is damaged)."""
    with _reading(path, root="ignore", advice=_WRITER_ADVICE) as h5:
        try:
            have = _text(h5.attrs.get("store", "")) if not is_damaged(_root_problem(h5)) else ""
        except _READ_ERRORS:
            have = ""
        if not have:
            have = _runs_level(h5)
    if have != store:
        raise InputError(f"{_os.fspath(path)} stores its runs at level {have!r}; resume it with "
                         f"--store {have} (not {store}), or write the new runs to another file")

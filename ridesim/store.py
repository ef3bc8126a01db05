"""HDF5 input and output (the only module that imports h5py).

For now: :func:`read_signal`, which reads one measured or simulated channel from an HDF5 file.
"""

from __future__ import annotations

import numpy as np

from .errors import InputError


def read_signal(path, dataset):
    """Read a 1-D signal and its attributes from an HDF5 dataset.

    Parameters
    ----------
    path : str or path-like
        HDF5 file.
    dataset : str
        Path of the dataset inside the file, e.g. ``"/run1/acc_z"``. Shapes (n,), (n, 1) and (1, n)
        are accepted.

    Returns
    -------
    data : ndarray of float, shape (n,)
        The samples, in the units the file uses (the caller converts).
    attrs : dict
        The dataset's attributes as plain Python values (e.g. ``fs`` [Hz], ``units``), so a caller
        can pick up a sampling rate stored with the data.

    Raises
    ------
    InputError
        The dataset does not exist (the message lists the datasets in the file) or is not 1-D.
    OSError
        The file cannot be opened as HDF5.
    """
    import h5py

    try:
        h5 = _h5(path)
    except _READ_ERRORS as exc:
        raise InputError(f"{_os.fspath(path)}: cannot be opened as HDF5 ({_one_line(exc)})") from None
    with h5:
        obj = h5.get(dataset)
        if not isinstance(obj, h5py.Dataset):
            names = []
            h5.visititems(lambda name, o: names.append("/" + name)
                          if isinstance(o, h5py.Dataset) else None)
            listed = ", ".join(names[:20]) + (" ..." if len(names) > 20 else "")
            raise InputError(f"{path}: no dataset {dataset!r}; datasets in the file: "
                             f"{listed or '(none)'}")
        kind = obj.dtype.kind
        if obj.shape is None or obj.size == 0:
            raise InputError(f"{path}:{dataset} holds no samples")
        if kind == "c":
            raise InputError(f"{path}:{dataset} is complex; give the real acceleration")
        if kind not in "iuf":
            raise InputError(f"{path}:{dataset} holds {obj.dtype} data, not numbers; give a "
                             "dataset of real numbers")
        data = np.asarray(obj[()], dtype=float)
        attrs = {k: (v.item() if isinstance(v, np.generic) else
                     v.decode() if isinstance(v, bytes) else v) for k, v in obj.attrs.items()}
    if data.ndim == 2 and 1 in data.shape:
        data = data.ravel()
    if data.ndim != 1:
        raise InputError(f"{path}:{dataset} has shape {data.shape}; give a 1-D dataset (one "
                         "channel)")
    return data, attrs


# --------------------------------------------------------------------------------------------------
# Result files of `ridesim simulate`
# --------------------------------------------------------------------------------------------------
#
# Format "ridesim-results", version 2 (version 1 had vertical runs only), readable with plain h5py; the layout (one group /runs/<name>
# per run with its datasets and a SHA-256 of them, a /summary copy for other tools) and the safety
# rules are in docs/hdf5-layout.md. In short: every dataset has HDF5's fletcher32 checksum; a run
# is staged under /_partial/<name> and moved to /runs/<name> when complete, with SIGINT and SIGTERM
# held off until it has landed and the file is closed; a new (or --overwrite) file is built beside
# the target and moved onto it when its first run lands; one writer at a time (ridesim._lock), and
# the writer opens the file without HDF5 locking so that a reader holding it open cannot abort it.

import hashlib as _hashlib
import json as _json
import os as _os
import signal as _signal
import threading as _threading
from contextlib import contextmanager as _contextmanager
from datetime import datetime as _datetime, timezone as _timezone

from ._lock import WriterLock as _WriterLock

FORMAT = "ridesim-results"
FORMAT_VERSION = 2
#: What a run stores (``ridesim simulate --store``): "summary" the ride indices with every block
#: value and the run's parameters; "outputs" (default) adds the time, the wheel inputs and the
#: car-body outputs; "all" adds every DOF's history.
STORE_LEVELS = ("summary", "outputs", "all")
DEFAULT_STORE = "outputs"
#: Compression of the time histories (``--compression``): "none" (default: float64 histories
#: shrink only to 0.80 of their size with deflate and shuffle, at 50 MB/s, which made writing
#: several times slower than computing; docs/hdf5-layout.md has the figures) or "gzip" (HDF5's
#: deflate at level 1 after its shuffle filter, both part of every HDF5 library, so any reader
#: opens the file). Small datasets (the time axis, ride-index tables) are always compressed so.
COMPRESSIONS = ("none", "gzip")
#: Samples per chunk along time; one chunk holds one channel (a point, a wheelset, a DOF).
CHUNK_SAMPLES = 65536
_SUMMARY_FIELDS = (("run", "S128"), ("speed_kmh", "f8"), ("load", "S16"), ("seed", "i8"),
                   ("direction", "S16"), ("position", "S32"), ("x_m", "f8"), ("method", "S16"),
                   ("ride_index", "f8"), ("max", "f8"), ("p95", "f8"), ("ride_index_fd", "f8"))
#: Exceptions h5py raises on a damaged or foreign file (turned into one-line InputErrors).
_READ_ERRORS = (OSError, KeyError, ValueError, TypeError, RuntimeError, UnicodeDecodeError,
                AttributeError, IndexError)


def _now() -> str:
    return _datetime.now(_timezone.utc).isoformat(timespec="seconds")


def _h5(path, mode="r"):
    """h5py.File without HDF5 file locking (see the module notes); a reader never blocks a writer."""
    import h5py

    return h5py.File(path, mode, locking=False)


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


class ResultFile:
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
        Add to an existing file; runs already complete and undamaged are kept (:meth:`keys`).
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
        if store is not None and store not in STORE_LEVELS:
            raise InputError(f"--store {store}: choose one of {', '.join(STORE_LEVELS)}")
        if compression not in COMPRESSIONS:
            raise InputError(f"--compression {compression}: choose one of {', '.join(COMPRESSIONS)}")
        self.store, self.compression = store, compression
        if overwrite and resume:
            raise InputError("--resume and --overwrite exclude each other: --resume adds the missing "
                             "runs to the file, --overwrite replaces it")
        if _os.path.isdir(self.path):
            raise InputError(f"--out {self.path} is a folder; give a file name, e.g. "
                             f"{_os.path.join(self.path, 'ridesim-results.h5')}")
        exists = _os.path.lexists(self.path)
        if exists and not (overwrite or resume):
            raise InputError(f"{self.path} exists; use --resume to add the missing runs to it or "
                             "--overwrite to replace it")
        folder = _os.path.dirname(_os.path.abspath(self.path))
        if not _os.path.isdir(folder):
            raise InputError(f"cannot write {self.path}: folder {folder} does not exist")
        if not _os.access(folder, _os.W_OK) or (exists and not _os.access(self.path, _os.W_OK)):
            raise InputError(f"cannot write {self.path}: permission denied")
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
                    for name, g in _run_groups(h5):
                        if name not in self.damaged:
                            try:
                                self._rows[name] = _rows_of(name, g)
                            except _READ_ERRORS:
                                pass
            else:
                self._staged = self.path + ".tmp"
                with _h5(self._staged, "w") as h5:
                    h5.attrs.update(format=FORMAT, format_version=FORMAT_VERSION,
                                    software_version=_version(), created_utc=_now(),
                                    store=store or DEFAULT_STORE)
                    h5.create_group("runs")
        except BaseException:
            self.close()
            raise

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        self.close()

    def close(self):
        """Release the writer lock; remove the staged new file if no run ever landed in it."""
        staged, self._staged = getattr(self, "_staged", None), None
        if staged is not None:
            try:
                _os.unlink(staged)
            except FileNotFoundError:
                pass
        lock, self._lock = getattr(self, "_lock", None), None
        if lock is not None:
            lock.release()

    def keys(self) -> set:
        """Keys of the runs already complete (and undamaged) in the file."""
        return set(self._keys)

    def write_run(self, result, command_line: str = ""):
        """Write one completed run (a :class:`ridesim.simulation.RunResult`) atomically."""
        if self._lock is None:
            raise RuntimeError("write_run on a closed ResultFile")
        target = self._staged or self.path
        name = result.spec.name()
        # store=None (the API's default): "all" for a run that kept its states, else "outputs"
        store = self.store or ("all" if result.q is not None else DEFAULT_STORE)
        with _signals_held():
            with _h5(target, "a") as h5:
                _stage_run(h5, result, command_line, store, self.compression)
                _land_run(h5, name)
                self._rows[name] = _rows_of(name, h5[f"runs/{name}"])
                _write_summary(h5, [r for n in sorted(self._rows) for r in self._rows[n]])
                h5.attrs["format_version"] = FORMAT_VERSION  # a resumed version-1 file now holds v2 runs
                if self.store is not None or store == "all":
                    h5.attrs["store"] = store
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


def _canon(value) -> bytes:
    """Bytes that identify an attribute or dataset value (type, shape and content)."""
    a = np.asarray(value)
    if a.dtype.kind in "OSU":
        body = "\x1f".join(_text(v) for v in a.ravel()).encode("utf-8", "surrogatepass")
        return f"text{a.shape}".encode() + body
    return f"{a.dtype.str}{a.shape}".encode() + np.ascontiguousarray(a).tobytes()


def _digest(group) -> str:
    """SHA-256 of a run group: its attributes (but the checksum) and every dataset with its attributes."""
    import h5py

    names = []
    group.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
    return _digest_of(dict(group.attrs), {n: (group[n][()], dict(group[n].attrs)) for n in names})


def _digest_of(group_attrs: dict, datasets: dict) -> str:
    """SHA-256 of a group's attributes and of ``datasets`` (name -> (value, attributes))."""
    h = _hashlib.sha256()

    def attrs(a):
        for k in sorted(a):
            if k != "checksum_sha256":
                h.update(k.encode() + b"=" + _canon(a[k]) + b";")

    attrs(group_attrs)
    for n in sorted(datasets):
        value, a = datasets[n]
        h.update(b"dataset " + n.encode() + b":" + _canon(value))
        attrs(a)
    return h.hexdigest()


def _version():
    from . import __version__

    return __version__


def _plain(obj):
    """JSON-friendly copy (tuples to lists, numpy scalars and arrays to Python)."""
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    return obj


def _text(v):
    return v.decode("utf-8", "replace") if isinstance(v, bytes) else str(v)


def _run_groups(h5):
    """(name, group) of every run under /runs, however deep (files written before run names were
    sanitised could nest a run under a "/" of its vehicle path)."""
    import h5py

    found = []

    def visit(name, obj):
        if isinstance(obj, h5py.Group) and "key" in obj.attrs:
            found.append((name, obj))

    if isinstance(h5.get("runs"), h5py.Group):
        h5["runs"].visititems(visit)
    return sorted(found, key=lambda item: item[0])


def _rows_of(name, g) -> list[dict]:
    fd = _json.loads(_text(g.attrs["ride_index_fd_json"]))
    rows = []
    for r in g["ride_index"][()]:
        pos = _text(r["position"])
        rows.append(dict(run=name, speed_kmh=float(g.attrs["speed_kmh"]), load=_text(g.attrs["load"]),
                         seed=int(g.attrs["seed"]), direction=_text(r["direction"]), position=pos,
                         x_m=float(r["x_m"]), method=_text(r["method"]), ride_index=float(r["mean"]),
                         max=float(r["max"]), p95=float(r["p95"]),
                         ride_index_fd=float(fd.get(pos, np.nan))))
    return rows


def _summary_rows(h5, damaged=None) -> list[dict]:
    """Rows of every run's ride-index table. A run that cannot be read is named in ``damaged``
    (name -> reason) when a dict is given, else raises InputError."""
    out = []
    for name, g in _run_groups(h5):
        try:
            out.extend(_rows_of(name, g))
        except _READ_ERRORS as exc:
            if damaged is None:
                raise InputError(f"{h5.filename}: run {name} is damaged ({_one_line(exc)}); "
                                 f"`ridesim info {h5.filename} --verify` lists the damaged runs, "
                                 "`ridesim simulate ... --resume` computes them again") from None
            damaged[name] = _one_line(exc)
    return out


def _write_summary(h5, rows):
    if "summary" in h5:
        del h5["summary"]
    data = np.array([tuple(r[k] for k, _ in _SUMMARY_FIELDS) for r in rows], dtype=list(_SUMMARY_FIELDS))
    d = _dataset(h5, "summary", data)
    d.attrs["description"] = ("Sperling ride index of every run: ride_index = mean over blocks, max, "
                              "p95 = 95th percentile; ride_index_fd = frequency-domain value")


def _one_line(exc) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


@_contextmanager
def _reading(path):
    """Open a result file for reading; every h5py failure becomes one InputError naming the file."""
    try:
        h5 = _h5(path)
    except _READ_ERRORS as exc:
        raise InputError(f"{_os.fspath(path)}: cannot be opened as HDF5 ({_one_line(exc)})") from None
    try:
        with h5:
            if _text(h5.attrs.get("format", "")) != FORMAT:
                raise InputError(f"{_os.fspath(path)} is not a ridesim result file (no format "
                                 f"attribute {FORMAT!r})")
            yield h5
    except InputError:
        raise
    except _READ_ERRORS as exc:
        raise InputError(f"{_os.fspath(path)} is damaged ({_one_line(exc)}); move it away or use "
                         "--overwrite") from None


def _check_format(path):
    with _reading(path):
        pass


def _check_level(path, store):
    """A resumed file keeps one store level (files older than the levels stored "outputs", or
    "all" where a run holds every DOF)."""
    with _reading(path) as h5:
        have = _text(h5.attrs.get("store", ""))
        if not have:
            have = "all" if any("states" in g for _, g in _run_groups(h5)) else DEFAULT_STORE
    if have != store:
        raise InputError(f"{_os.fspath(path)} stores its runs at level {have!r}; resume it with "
                         f"--store {have} (not {store}), or write the new runs to another file")


def file_store_level(path) -> str:
    """The store level of a result file ("outputs" for files written before there were levels)."""
    with _reading(path) as h5:
        return _text(h5.attrs.get("store", DEFAULT_STORE))


def read_summary(path, damaged=None) -> list[dict]:
    """Ride indices of every run in a result file, one dict per run, position and method.

    The rows are read from the runs themselves (the ``/summary`` dataset is a convenience copy for
    other tools). A run that cannot be read raises :class:`InputError` naming it, unless
    ``damaged`` is a dict, which then receives ``name -> reason`` and the other runs are returned.
    """
    with _reading(path) as h5:
        return _summary_rows(h5, damaged)


def verify_runs(path) -> dict:
    """Check every run of a result file against its checksums.

    Returns
    -------
    dict
        run name -> ``(key, problem)``. ``problem`` is ``""`` for a sound run, else what is wrong:
        a dataset that fails HDF5's fletcher32 check or cannot be read, a SHA-256 mismatch (a
        value changed after it was written). A run written before checksums were stored has the
        problem ``"unchecked: ..."``; it is reported, not recomputed. ``key`` is None when the run
        cannot be read.
    """
    out = {}
    with _reading(path) as h5:
        for name, g in _run_groups(h5):
            key = None
            try:
                key = _text(g.attrs["key"])
                stored = _text(g.attrs.get("checksum_sha256", ""))
                if not stored:
                    why = UNCHECKED + "no checksum (written by ridesim before checksums were stored)"
                elif _digest(g) != stored:
                    why = "checksum mismatch: a value was changed after it was written"
                else:
                    why = ""
            except _READ_ERRORS as exc:
                why = f"unreadable ({_one_line(exc)})"
            out[name] = (key, why)
    return out


#: Start of the problem of a run that has no checksum to check (see :func:`verify_runs`).
UNCHECKED = "unchecked: "


def is_damaged(problem: str) -> bool:
    """True if a problem of :func:`verify_runs` means the run is damaged (and must be recomputed)."""
    return bool(problem) and not problem.startswith(UNCHECKED)


def read_run(path, name) -> dict:
    """One run's arrays and attributes as a dict (``time``, ``acc``, ``disp``, ``eta``, ...)."""
    with _reading(path) as h5:
        groups = dict(_run_groups(h5))
        if name not in groups:
            raise InputError(f"{path}: no run {name!r}; runs: {', '.join(groups) or '(none)'}")
        g = groups[name]
        out = {k: (_text(v) if isinstance(v, (bytes, str)) else v) for k, v in g.attrs.items()}
        for k in ("spec_json", "vehicle_json", "track_json", "system_json", "ride_index_fd_json"):
            out[k[:-5]] = _json.loads(out.pop(k))
        out.setdefault("store", DEFAULT_STORE)
        if "outputs/acc" not in g:
            raise InputError(f"{path}: run {name} holds no time histories (the file was written "
                             f"with --store {out['store']}); run it again with --store outputs")
        out["time"] = g["time"][()]
        out["eta"] = g["wheel_inputs/eta"][()]
        out["eta_dot"] = g["wheel_inputs/eta_dot"][()]
        out["acc"] = g["outputs/acc"][()]
        out["disp"] = g["outputs/disp"][()]
        out["positions_m"] = g["outputs/acc"].attrs["positions_m"]
        out["position_names"] = [_text(p) for p in g["outputs/acc"].attrs["position_names"]]
        if "states/q" in g:
            out["q"] = g["states/q"][()]
    return out

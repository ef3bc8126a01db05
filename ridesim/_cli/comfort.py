"""``ridesim comfort``: ride indices of a measured or simulated acceleration record.

The record is a CSV file (one column per channel, a header row naming them, optionally a time
column ``t`` / ``time`` [s] or ``t_ms`` [ms]), an HDF5 dataset (``FILE.h5:/path/to/dataset`` or
``--dataset``), or a result file of ``ridesim simulate`` (every run and point, or ``--run`` and
``--position``, at the file's sampling rate). A column that rises in even steps is a time column
whatever its name; when more than one column could be the signal, ``--column`` must say which.
The same functions as the Python API compute Sperling Wz with its verdicts, the EN 12299 continuous
comfort and the ISO 2631-1 weighted rms of the axis, and, given three channels with ``--xyz``,
the EN 12299 mean comfort N_MV. ``--method all`` gives the spectral, per-line and peak Sperling
forms side by side, each line and JSON key naming its method.
"""

from __future__ import annotations

import csv
import json
import re
import sys
import warnings
from pathlib import Path


from ..errors import InputError

#: Acceleration units accepted at the interface and their factor to [m/s^2].
UNITS = {"m/s2": 1.0, "g": 9.80665, "cm/s2": 0.01}
_HDF5_SUFFIXES = (".h5", ".hdf5", ".he5")
#: Time columns by name, with their unit: seconds or milliseconds.
_TIME_S = re.compile(r"^(t|time|zeit|temps|tiempo)(\s*[\[(]\s*(s|sec|secs|seconds?)\s*[\])]|_s|_sec)?$",
                     re.IGNORECASE)
_TIME_MS = re.compile(r"^(t|time|zeit)(\s*[\[(]\s*ms\s*[\])]|_ms)$", re.IGNORECASE)
#: Names that say "time" without a unit this reader knows.
_TIME_HINT = re.compile(r"time|zeit|stamp|date|clock", re.IGNORECASE)
#: Sperling direction -> axis of EN 12299 / ISO 2631-1.
_AXIS = {"vertical": "z", "lateral": "y"}
_SCALES = ("sperling", "rdso", "lhb")

from .._lazy import LazyModule

np = LazyModule("numpy")
comfort = LazyModule("ridesim.comfort")
peak = LazyModule("ridesim.peak")

#: The Sperling methods offered by --method (the keys of ridesim.comfort.SPERLING_METHODS, written
#: out so that building the parser does not import SciPy; a test keeps the two equal).
METHOD_NAMES = ("spectral", "per-line", "peak")

#: One line for `ridesim --help`.
HELP = 'ride indices (Sperling, EN 12299, ISO 2631) of an acceleration record'


def register(subparsers):
    p = subparsers.add_parser(
        "comfort", help=HELP,
        description=__doc__.split("\n\n")[1])
    p.add_argument("file", metavar="FILE",
                   help="CSV with a header row, or HDF5 as FILE.h5:/path/to/dataset")
    p.add_argument("--fs", type=float, metavar="HZ",
                   help="sampling rate [Hz] (default: from the CSV time column or the HDF5 "
                        "dataset's 'fs' attribute)")
    p.add_argument("--column", metavar="NAME",
                   help="CSV column to evaluate (default: the first numeric non-time column)")
    p.add_argument("--dataset", metavar="PATH", help="HDF5 dataset (instead of FILE.h5:PATH)")
    p.add_argument("--xyz", nargs=3, metavar=("X", "Y", "Z"),
                   help="three floor channels (CSV columns or HDF5 datasets) for EN 12299 N_MV")
    p.add_argument("--period", type=float, default=300.0, metavar="S",
                   help="N_MV evaluation period [s] (default 300)")
    p.add_argument("--direction", choices=("vertical", "lateral"), default=None,
                   help="direction of the record (default vertical; for a result file, each run's "
                        "own, or only the runs of this direction)")
    p.add_argument("--method", choices=METHOD_NAMES + ("all",),
                   default="spectral",
                   help="Sperling method (default spectral; per-line depends on --block; peak: "
                        "peak-count form of Indian Railways practice; all: the three side by side)")
    p.add_argument("--block", type=float, default=5.0, metavar="S",
                   help="Sperling block length [s] (default 5; EN 12299 always uses 5 s)")
    p.add_argument("--percentile", type=float, default=95.0, metavar="P",
                   help="percentile of the block values to report (default 95)")
    p.add_argument("--units", choices=tuple(UNITS), default="m/s2",
                   help="acceleration units in the file (default m/s2)")
    p.add_argument("--run", metavar="NAME",
                   help="result file of `ridesim simulate`: only this run (default every run)")
    p.add_argument("--position", metavar="NAME",
                   help="result file: only this evaluation point, e.g. centre (default every point)")
    p.add_argument("--json", action="store_true", help="print machine-readable JSON")
    p.set_defaults(func=run)


# --------------------------------------------------------------------------- reading


def _split_hdf5(file, dataset):
    """Return (path, dataset) for an HDF5 input, or None for CSV."""
    head, sep, tail = file.rpartition(":")
    if sep and head.lower().endswith(_HDF5_SUFFIXES):
        return head, tail
    if file.lower().endswith(_HDF5_SUFFIXES):
        if not dataset:
            raise InputError(f"{file} is HDF5: name the dataset as {file}:/path or --dataset")
        return file, dataset
    return None


def _read_csv(path):
    """Columns of a CSV file: {name: list of str}. A file whose first row is all numbers has no
    header; its columns are named ``column 1``, ``column 2``, ..."""
    from .._text import read_text

    rows = [r for r in csv.reader(read_text(path).splitlines()) if r and any(c.strip() for c in r)]
    if not rows:
        raise InputError(f"{path}: the file is empty")
    header = [h.strip() for h in rows[0]]
    if all(_is_float(h) for h in header):
        header, data, first = [f"column {j + 1}" for j in range(len(header))], rows, 1
    else:
        data, first = rows[1:], 2
    if not data:
        raise InputError(f"{path}: needs a header row and at least one data row")
    if len(set(header)) != len(header):
        dup = next(h for i, h in enumerate(header) if h in header[:i])
        raise InputError(f"{path}: column {dup!r} appears twice in the header")
    for i, r in enumerate(data, start=first):
        if len(r) != len(header):
            raise InputError(f"{path}: line {i} has {len(r)} fields, the header has {len(header)}")
    return {h: [r[j] for r in data] for j, h in enumerate(header)}


def _is_ramp(values) -> bool:
    """Strictly increasing in even steps (within 1e-3 of a step): a time column, not a signal."""
    if values.size < 3 or not np.all(np.isfinite(values)):
        return False
    d = np.diff(values)
    return bool(np.all(d > 0) and np.max(np.abs(d - d.mean())) <= 1e-3 * d.mean())


def _time_columns(path, cols):
    """{name: factor to s, or None if the unit is unknown} of the columns that are time."""
    out = {}
    for name, cells in cols.items():
        numeric = all(map(_is_float, cells))
        if _TIME_S.match(name):
            out[name] = 1.0
        elif _TIME_MS.match(name):
            out[name] = 1e-3
        elif numeric and (_TIME_HINT.search(name) or _is_ramp(np.array([float(c) for c in cells]))):
            out[name] = None
    return out


def _numeric(path, name, cells):
    try:
        return np.array([float(c) for c in cells])
    except ValueError:
        bad = next(i for i, c in enumerate(cells) if not _is_float(c))
        raise InputError(f"{path}: column {name!r} is not numeric (data row {bad + 1}: "
                         f"{cells[bad]!r})") from None


def _is_float(c):
    try:
        float(c)
    except ValueError:
        return False
    return True


def _fs_from_time(path, t):
    if t.size < 2 or not np.all(np.diff(t) > 0):
        raise InputError(f"{path}: the time column must increase strictly")
    fs = (t.size - 1) / (t[-1] - t[0])
    dev = np.max(np.abs(t - (t[0] + np.arange(t.size) / fs))) * fs
    if dev > 0.5:
        raise InputError(f"{path}: time stamps depart from a uniform grid by up to {dev:.2g} "
                         "samples; resample the record to a constant rate first")
    return fs


def _load(args):
    """Return (channels {label: samples [file units]}, fs or None, main label)."""
    h5 = _split_hdf5(args.file, args.dataset)
    if h5 is not None:
        from ..store import read_signal

        path, main = h5
        names = [main] + list(args.xyz or [])
        chans, fs = {}, None
        for name in names:
            chans[name], attrs = read_signal(path, name)
            if fs is None and "fs" in attrs:
                fs = _fs_attribute(path, name, attrs["fs"])
        return chans, fs, main
    path = Path(args.file)
    cols = _read_csv(path)
    times = _time_columns(path, cols)
    fs = None
    for name, factor in times.items():
        if factor is not None:
            fs = _fs_from_time(path, _numeric(path, name, cols[name]) * factor)
            break
    unknown = [n for n, factor in times.items() if factor is None]
    if fs is None and unknown and args.fs is None:
        raise InputError(f"{path}: column {unknown[0]!r} is a time column of unknown unit (it rises in "
                         "even steps or says time): give --fs, or name it t [s] or t_ms [ms]")
    if args.column is not None:
        if args.column in times:
            raise InputError(f"{path}: column {args.column!r} is a time column, not a signal; "
                             f"signals: {', '.join(n for n in cols if n not in times) or '(none)'}")
        main = args.column
    else:
        candidates = [n for n in cols if n not in times and all(map(_is_float, cols[n]))]
        if not candidates:
            raise InputError(f"{path}: no numeric column other than the time column")
        if len(candidates) > 1:
            raise InputError(f"{path}: {len(candidates)} columns could be the signal "
                             f"({', '.join(candidates)}): choose one with --column")
        main = candidates[0]
    chans = {}
    for name in [main] + list(args.xyz or []):
        if name not in cols:
            raise InputError(f"{path}: no column {name!r}; columns are: {', '.join(cols)}")
        chans[name] = _numeric(path, name, cols[name])
    return chans, fs, main


def _fs_attribute(path, name, value):
    """The sampling rate stored as a dataset's ``fs`` attribute: a finite number > 0 [Hz]."""
    v = np.asarray(value)
    if v.ndim != 0 or v.dtype.kind not in "iuf" or not np.isfinite(v) or not v > 0:
        raise InputError(f"{path}:{name}: attribute fs = {value!r} is not a sampling rate; it must "
                         "be one finite number > 0 [Hz] (or give --fs)")
    return float(v)


def _sampling_rate(args, fs_file):
    if args.fs is None:
        if fs_file is None:
            raise InputError("give the sampling rate with --fs (the file has no time column or "
                             "'fs' attribute)")
        return fs_file
    if fs_file is not None and abs(fs_file / args.fs - 1) > 1e-3:
        raise InputError(f"--fs {args.fs:g} Hz disagrees with the file's {fs_file:.6g} Hz")
    return args.fs


# --------------------------------------------------------------------------- evaluation


def _try(fn):
    """Run an optional evaluation; return (value, None) or (None, reason)."""
    try:
        return fn(), None
    except InputError as exc:
        return None, str(exc)


def _sperling(acc, fs, args, method, direction):
    """Sperling result of one method as a dictionary, with verdicts and the method's warnings."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", peak.PeakWarning)
        ws = comfort.sperling(acc, fs, direction=direction, method=method,
                              block=args.block, percentile=args.percentile)
    d = ws.to_dict()
    d["verdicts"] = {
        key: {s: comfort.rating(getattr(ws, attr), s) for s in _SCALES}
        for key, attr in (("max", "max"), ("mean", "mean"), ("percentile", "percentile_value"))}
    d["warnings"] = [str(w.message) for w in caught]
    return d


def _evaluate(args):
    chans, fs_file, main = _load(args)
    fs = _sampling_rate(args, fs_file)
    return _evaluate_record(args, chans, fs, main, args.file, args.direction or "vertical")


def _evaluate_record(args, chans, fs, main, file, direction):
    factor = UNITS[args.units]
    acc = chans[main] * factor
    out = {"file": file, "channel": main, "direction": direction, "fs": fs, "samples": int(acc.size),
           "duration": acc.size / fs, "units_in_file": args.units}
    if args.method == "all":
        out["sperling_by_method"], out["sperling_errors"] = {}, {}
        for m in comfort.SPERLING_METHODS:
            d, err = _try(lambda: _sperling(acc, fs, args, m, direction))
            if d is None:
                out["sperling_errors"][m] = err
            else:
                out["sperling_by_method"][m] = d
        if not out["sperling_by_method"]:
            raise InputError("no Sperling method could evaluate the record: " + "; ".join(
                f"{m}: {e}" for m, e in out["sperling_errors"].items()))
    else:
        out["sperling"] = _sperling(acc, fs, args, args.method, direction)
    axis = _AXIS[direction]
    # EN 12299 fixes its own 5 s rms blocks; --block applies to Sperling only.
    en, out["en12299_error"] = _try(lambda: comfort.en12299_continuous(acc, fs, axis))
    out["en12299"] = None if en is None else dict(
        en.to_dict(), cc_max=float(en.cc.max()), cc_mean=float(en.cc.mean()),
        cc_max_verdict=comfort.rating(en.cc.max(), "en12299-cc"))
    out["iso2631"], out["iso2631_error"] = _try(lambda: {
        "axis": axis, "weighting": comfort.ISO2631_WEIGHTING[axis],
        "a_w": comfort.iso2631_rms(acc, fs, axis)})
    if args.xyz:
        xyz = [chans[n] * factor for n in args.xyz]
        nmv, out["n_mv_error"] = _try(lambda: comfort.en12299_mean_comfort(
            *xyz, fs, period=args.period))
        out["n_mv"] = None if nmv is None else {
            "channels": list(args.xyz), "period": args.period, "values": [float(v) for v in nmv],
            "verdicts": [comfort.rating(v, "en12299") for v in nmv]}
    return out


def _print_sperling(s, tag=""):
    """Lines of one Sperling result; ``tag`` (the method) starts each value line if given."""
    print(f"Sperling Wz, {s['direction']}, {s['method']}, {s['block']:g} s blocks, "
          f"{s['band'][0]:g}-{s['band'][1]:g} Hz, {len(s['values'])} blocks:")
    for key, label, attr in (("max", "max", "max"), ("mean", "mean", "mean"),
                             ("percentile", f"P{s['percentile']:g}", "percentile_value")):
        v = s["verdicts"][key]
        print(f"  {tag}{label:>5} {s[attr]:5.2f}  {v['sperling']}; RDSO: {v['rdso']}; "
              f"LHB: {v['lhb']}")
    for w in s["warnings"]:
        print(f"warning ({s['method']}): {w}", file=sys.stderr)


def _print_text(out):
    print(f"{out['file']}  channel {out['channel']}: {out['samples']} samples at {out['fs']:g} Hz "
          f"({out['duration']:.1f} s)")
    if "sperling" in out:
        _print_sperling(out["sperling"])
    else:
        width = max(map(len, comfort.SPERLING_METHODS))
        for m, s in out["sperling_by_method"].items():
            _print_sperling(s, f"{m:<{width}} ")
        for m, e in out["sperling_errors"].items():
            print(f"Sperling Wz, {m}: not computed ({e})")
    en = out["en12299"]
    if en is None:
        print(f"EN 12299: not computed ({out['en12299_error']})")
    else:
        print(f"EN 12299 continuous comfort ({en['axis']}, {en['weighting']}, {en['block']:g} s): "
              f"C_C max {en['cc_max']:.3f} m/s^2 ({en['cc_max_verdict']}), "
              f"mean {en['cc_mean']:.3f} m/s^2; a_w P95 {en['a95']:.4f} m/s^2")
    iso = out["iso2631"]
    if iso is None:
        print(f"ISO 2631-1: not computed ({out['iso2631_error']})")
    else:
        print(f"ISO 2631-1 weighted rms ({iso['axis']}, {iso['weighting']}): "
              f"{iso['a_w']:.4f} m/s^2")
    if "n_mv" in out:
        n = out["n_mv"]
        if n is None:
            print(f"EN 12299 N_MV: not computed ({out['n_mv_error']})")
        else:
            axes = "; ".join(n["channels"]) if n["channels"][0].startswith("x: not") else ""
            if axes:
                print(f"EN 12299 N_MV from {axes}")
            if n.get("period_note"):
                print(f"  ({n['period_note']})")
            for i, (v, verdict) in enumerate(zip(n["values"], n["verdicts"])):
                print(f"EN 12299 N_MV, period {i + 1} ({n['period']:g} s): {v:.2f}  {verdict}")


def _check_options(args):
    if args.fs is not None and not (np.isfinite(args.fs) and args.fs > 0):
        raise InputError(f"--fs {args.fs:g}: the sampling rate must be a finite number > 0 [Hz]")
    for option, value in (("--block", args.block), ("--period", args.period)):
        if not (np.isfinite(value) and value > 0):
            raise InputError(f"{option} {value:g}: must be a finite number of seconds > 0")
    if not 0 <= args.percentile <= 100:
        raise InputError(f"--percentile {args.percentile:g}: must be between 0 and 100")


def _result_records(args):
    """(label, channels, fs, main) of each run and point of a `ridesim simulate` result file."""
    from ..store import read_run, read_summary

    path = args.file
    runs = sorted({r["run"] for r in read_summary(path)})
    if args.run is not None:
        if args.run not in runs:
            raise InputError(f"{path}: no run {args.run!r}; runs: {', '.join(runs) or '(none)'}")
        runs = [args.run]
    if args.xyz or args.column or args.dataset:
        raise InputError("a result file holds one acceleration per run and point: --xyz, --column "
                         "and --dataset do not apply (use --run, --position and --direction)")
    if args.units != "m/s2":
        raise InputError("result files are in m/s^2: --units does not apply")
    out = []
    for name in runs:
        run = read_run(path, name)
        direction = run["spec"].get("direction", "vertical")   # format version 1: vertical only
        if args.direction not in (None, direction):
            continue
        names = run["position_names"]
        if args.position is not None and args.position not in names:
            raise InputError(f"{path}: run {name} has no position {args.position!r}; positions: "
                             f"{', '.join(names)}")
        fs = float(run["fs_hz"])
        if args.fs is not None and abs(args.fs / fs - 1) > 1e-3:
            raise InputError(f"--fs {args.fs:g} Hz disagrees with the file's {fs:g} Hz")
        for i, pos in enumerate(names):
            if args.position in (None, pos):
                spec = {k: v for k, v in run["spec"].items() if k not in ("direction", "keep_states")}
                pair = (json.dumps(spec, sort_keys=True, default=str), pos)  # same run but direction
                out.append((f"{path} run {name}", {pos: run["acc"][i]}, fs, pos, direction, pair))
    if not out:
        raise InputError(f"{path}: no {args.direction} run to rate")
    return out


def _add_result_n_mv(args, records, outs):
    """EN 12299 N_MV from the y (lateral run) and z (vertical run) floor accelerations of the same
    run definition and point; the x axis is not simulated and enters as zero (said in the output).
    A record shorter than --period is evaluated over its own length in whole blocks, and that is
    stated too."""
    by_pair: dict = {}
    for k, rec in enumerate(records):
        by_pair.setdefault(rec[5], {})[rec[4]] = k
    for pair, ks in by_pair.items():
        if set(ks) != {"vertical", "lateral"}:
            continue
        kz, ky = ks["vertical"], ks["lateral"]
        az, ay = records[kz][1][records[kz][3]], records[ky][1][records[ky][3]]
        fs = records[kz][2]
        period = args.period
        whole = int(az.size / fs // args.block) * args.block
        if whole < period:
            period = whole
        nmv, err = _try(lambda: comfort.en12299_mean_comfort(np.zeros_like(az), ay, az, fs,
                                                             block=args.block, period=period))
        outs[kz]["n_mv_error"] = err
        outs[kz]["n_mv"] = None if nmv is None else {
            "channels": ["x: not simulated, taken as 0", f"y: {records[ky][0]}", f"z: {records[kz][0]}"],
            "period": period, "period_note": None if period == args.period else
            f"the record is shorter than {args.period:g} s: evaluated over {period:g} s",
            "values": [float(v) for v in nmv], "verdicts": [comfort.rating(v, "en12299") for v in nmv]}


def _is_result_file(args):
    if args.dataset or not args.file.lower().endswith(_HDF5_SUFFIXES):
        return False
    import h5py

    try:
        with h5py.File(args.file, "r", locking=False) as h5:
            return h5.attrs.get("format") in ("ridesim-results", b"ridesim-results")
    except OSError:
        return False


def run(args) -> int:
    _check_options(args)
    if _is_result_file(args):
        records = _result_records(args)
        outs = [_evaluate_record(args, ch, fs, main, label, direction)
                for label, ch, fs, main, direction, _ in records]
        _add_result_n_mv(args, records, outs)
        if args.json:
            print(json.dumps(outs, indent=2))
        else:
            for i, out in enumerate(outs):
                if i:
                    print()
                _print_text(out)
        return 0
    if args.run is not None or args.position is not None:
        raise InputError(f"--run and --position select from a result file of `ridesim simulate`; "
                         f"{args.file} is not one")
    out = _evaluate(args)
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        _print_text(out)
    return 0

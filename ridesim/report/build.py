"""What a trial report holds, gathered from a result file (and measured data, and the stability
analysis) through the public names of the store, comfort, trials and stability.

:func:`check` refuses bad input before anything is computed or written; :func:`collect` gathers
the content as plain data (rows, tables, figures as data URIs); :mod:`ridesim.report.html` lays
it out. Every ride-index number comes from :func:`ridesim.store.read_summary`, the rows that
``ridesim info --json`` prints.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError

#: Verdict scales a report may apply (``ridesim/data/criteria.toml``): rdso and lhb rate the
#: Sperling Wz; en12299 rates the EN 12299 continuous comfort C_C of the stored histories.
CRITERIA = ("rdso", "lhb", "en12299")
DEFAULT_CRITERIA = ("rdso", "lhb", "en12299")
#: Conicities and speed scan of the stability summary: those of ``ridesim stability``.
DEFAULT_CONICITIES = (0.05, 0.1, 0.2, 0.3)
STABILITY_SCAN_KMH = (20.0, 500.0, 20.0)
#: EN 12299 axis of each ride direction (continuous comfort: Wb on z, Wd on y).
EN12299_AXIS = {"vertical": "z", "lateral": "y"}


def check_criteria(names) -> tuple:
    """A tuple of known, distinct criteria names (:data:`CRITERIA`), else one InputError."""
    names = tuple(names)
    if not names:
        raise InputError(f"--criteria: give one or more of {', '.join(CRITERIA)}")
    for n in names:
        if n not in CRITERIA:
            raise InputError(f"--criteria {n!r} is unknown; allowed: {', '.join(CRITERIA)}")
    if len(set(names)) != len(names):
        raise InputError(f"--criteria {','.join(names)} names a scale twice")
    return names


def check(path, trials=None, stability=False, criteria=DEFAULT_CRITERIA, conicities=DEFAULT_CONICITIES,
          sensitivity=()):
    """Read and check every input of a report; return what :func:`collect` needs.

    Raises :class:`InputError` (one line naming the value) for a file that is not a readable
    result file or holds no runs, a bad trial file, unknown criteria, EN 12299 asked of a file
    without histories, ``stability`` for a vehicle without lateral tables, or a ``sensitivity``
    file that is not a complete study file (:func:`ridesim.report.sensitivity.read`).
    """
    from ..store import read_summary
    from ..store.attributes import read_attributes
    from ..records.trials import read_trials

    criteria = check_criteria(criteria)
    bad = [c for c in conicities if not (np.isfinite(c) and 0.0 < c <= 1.0)]
    if bad:
        raise InputError(f"--conicity {bad[0]:g}: an equivalent conicity must be > 0 and <= 1")
    from ..store.study import is_study_file

    if is_study_file(path):
        raise InputError(f"{path} is a study file of `ridesim sensitivity`, not a result file: "
                         f"give a result file of `ridesim simulate` and --sensitivity {path}")
    rows = read_summary(path)
    attrs = read_attributes(path)
    if not rows:
        raise InputError(f"{path} holds no runs: nothing to report")
    store = attrs["file"].get("store", "outputs")
    if "en12299" in criteria and store == "summary":
        raise InputError(f"--criteria en12299 needs the time histories, and {path} was written with "
                         "--store summary; leave en12299 out or simulate with --store outputs")
    records = read_trials(trials) if trials else []
    notes = trial_notes(path, rows, records)
    vehicles = {}
    if stability:
        vehicles = _stability_vehicles(attrs["runs"])
    from . import sensitivity as _sensitivity   # the report's own module (its section)

    if len({str(p) for p in sensitivity}) != len(tuple(sensitivity)):
        raise InputError("--sensitivity names a study file twice")
    studies = [_sensitivity.read(p) for p in sensitivity]
    return dict(path=str(path), rows=rows, attrs=attrs, trials=records, trials_path=trials,
                trial_notes=notes, criteria=criteria, conicities=tuple(float(c) for c in conicities),
                vehicles=vehicles, histories=store != "summary", studies=studies)


def _stability_vehicles(runs: dict) -> dict:
    """(vehicle as given, load) -> the loaded Vehicle, each with its lateral tables."""
    from ..errors import RidesimError
    from ..lateral import require_lateral
    from ..run import resolve_load_case
    from ..vehicle import load_vehicle

    out = {}
    for a in sorted(runs.values(), key=lambda a: (str(a["spec"]["vehicle"]), a["load"] != "tare")):
        key = (str(a["spec"]["vehicle"]), str(a["load"]))
        if key in out:
            continue
        try:
            v = load_vehicle(resolve_load_case(*key))
            require_lateral(v)
        except RidesimError as exc:
            raise InputError(f"--stability: vehicle {key[0]!r} ({key[1]}) of the result file: "
                             f"{exc}") from None
        out[key] = v
    return out


def trial_notes(path, rows, records) -> list:
    """The measured rows of ``records`` that match no run of ``path`` (summary ``rows``), one note
    each, by the rule of ``ridesim compare`` (:func:`ridesim.records.trials.unmatched`: a row no run of
    the file's vehicles could ever match raises :class:`InputError` instead). Issue 34: the report
    dropped such a row without a word ("5 values" over a table of 4)."""
    from ..store import run_parameters
    from ..records.trials import unmatched

    if not records:
        return []
    lengths = {p["spec"]["vehicle"]: p["vehicle"]["car_body"]["length"]
               for p in run_parameters(path).values()}
    return unmatched(records, mean_over_seeds(rows), lengths)


def direction_order(rows) -> list:
    """The directions present, vertical first."""
    return sorted({r["direction"] for r in rows}, key=lambda d: (d != "vertical", d))


def position_order(rows) -> list:
    """Evaluation points in the order of their distance from the front end."""
    xs = {}
    for r in rows:
        xs.setdefault(r["position"], r["x_m"])
    return sorted(xs, key=lambda p: (xs[p], p))


def ride_table(rows, direction: str, criteria: tuple) -> list:
    """Rows of one direction (those of ``info --json``), sorted by load, speed, point, method and
    seed, each with its verdict on every Sperling scale of ``criteria``."""
    from ..comfort import rating

    order = position_order(rows)
    out = []
    for r in sorted((r for r in rows if r["direction"] == direction),
                    key=lambda r: (r["load"] != "tare", r["load"], r["speed_kmh"],
                                   order.index(r["position"]), r["method"], r["seed"])):
        verdicts = {c: rating(r["ride_index"], c) for c in criteria if c != "en12299"}
        out.append({**r, "verdicts": verdicts})
    return out


def mean_over_seeds(rows) -> list:
    """Mean ride index of each (direction, load, speed, position, method) over the seeds (the
    simulated values of the figures and of the comparison with measured data)."""
    groups = {}
    for r in rows:
        groups.setdefault((r["direction"], r["load"], r["speed_kmh"], r["position"], r["method"]),
                          []).append(r)
    return [dict(direction=k[0], load=k[1], speed_kmh=k[2], position=k[3], method=k[4],
                 x_m=rs[0]["x_m"], ride_index=float(np.mean([r["ride_index"] for r in rs])),
                 ride_index_fd=float(rs[0]["ride_index_fd"]), realisations=len(rs))
            for k, rs in sorted(groups.items())]


def en12299_table(run: dict, name: str) -> list:
    """EN 12299 continuous comfort C_C of one stored run at each point: the 5 s rms of the
    weighted floor acceleration (Wb vertical, Wd lateral), its largest and mean block value
    [m/s^2] and the verdict of the largest on the ``en12299-cc`` scale."""
    from ..comfort import en12299_continuous, rating

    direction = run.get("direction", "vertical")
    out = []
    for i, pos in enumerate(run["position_names"]):
        res = en12299_continuous(run["acc"][i], float(run["fs_hz"]), axis=EN12299_AXIS[direction])
        cc = np.asarray(res.a_rms, dtype=float)
        out.append(dict(run=name, direction=direction, load=run["load"],
                        speed_kmh=float(run["speed_kmh"]), seed=int(run["seed"]), position=str(pos),
                        cc_max=float(cc.max()), cc_mean=float(cc.mean()), blocks=int(cc.size),
                        verdict=rating(float(cc.max()), "en12299-cc")))
    return out


def load_cases(runs: dict) -> list:
    """One entry per (vehicle as given, load): the resolved parameters the runs used, the
    vertical system's EI and calibration, the directions run, and the source of each parameter
    from its vehicle file's comments (:mod:`ridesim.report.sources`)."""
    out = {}
    for a in runs.values():
        key = (str(a["spec"]["vehicle"]), str(a["load"]))
        e = out.setdefault(key, dict(vehicle=key[0], load=key[1], parameters=a["vehicle_parameters"],
                                     system=None, directions=set()))
        e["directions"].add(a["direction"])
        if a["direction"] == "vertical":
            e["system"] = a["system"]
    from .sources import vehicle_sources

    cases = [dict(e, directions=sorted(e["directions"], key=lambda d: d != "vertical"))
             for _, e in sorted(out.items(), key=lambda kv: (kv[0][0], kv[0][1] != "tare", kv[0][1]))]
    for e in cases:
        e["sources"], e["sources_note"] = vehicle_sources(e["vehicle"], e["load"])
    return cases


def tracks(runs: dict) -> list:
    """The tracks of the runs: spectrum or profile, source, band [m], realisation method, with the
    seeds, directions and speeds run on each."""
    out = {}
    for a in runs.values():
        t = a["track"]
        key = (t.get("kind"), t.get("name") or t.get("path") or a["spec"].get("profile"),
               tuple(t.get("band_m") or ()), t.get("method", ""),
               tuple(t.get("components") or ()), a["direction"])
        e = out.setdefault(key, dict(kind=key[0], name=key[1], band_m=list(key[2]), method=key[3],
                                     source=t.get("source", ""), seeds=set(), directions=set(),
                                     speeds=set()))
        e["seeds"].add(int(a["seed"]))
        e["directions"].add(a["direction"])
        e["speeds"].add(float(a["speed_kmh"]))
    return [dict(e, seeds=sorted(e["seeds"]), directions=sorted(e["directions"]),
                 speeds=sorted(e["speeds"]))
            for _, e in sorted(out.items(), key=lambda kv: (kv[0][5] != "vertical", str(kv[0])))]


def commands(runs: dict) -> list:
    """The command lines that wrote the runs, with the software version and the number of runs."""
    out = {}
    for a in runs.values():
        key = (str(a.get("command_line", "")), str(a.get("software_version", "")))
        out[key] = out.get(key, 0) + 1
    return [dict(command_line=k[0], software_version=k[1], runs=n) for k, n in sorted(out.items())]


def stability_summary(vehicles: dict, conicities, speeds_kmh, progress=None) -> list:
    """Critical speed of each load case at each conicity (the scan of ``ridesim stability``:
    20-500 km/h in steps of 20 km/h, refined by root-finding) and the least-damped lateral mode
    at each speed of the scan; ``speeds_kmh`` are the speeds of the result file, where the least
    damping is also given."""
    from ..lateral.stability import critical_speed, operating_limit_kmh, root_locus, with_conicity

    lo, hi, step = STABILITY_SCAN_KMH
    scan = np.arange(lo, hi + 0.5 * step, step) / 3.6
    limit = operating_limit_kmh()
    out = []
    for (name, load), v in vehicles.items():
        crit = [critical_speed(v, with_conicity(v, c), v_min=float(scan[0]), v_max=float(scan[-1]),
                               step=float(np.min(np.diff(scan)))) for c in conicities]
        locus = root_locus(v, scan)
        at_file = root_locus(v, np.asarray(sorted(speeds_kmh), dtype=float) / 3.6)
        out.append(dict(vehicle=name, load=load, conicity_of_vehicle=locus.conicity,
                        operating_limit_kmh=limit, critical=[c.to_dict() for c in crit],
                        least_damped=[_mode(V, m) for V, m in zip(locus.speeds, locus.least_damped)],
                        at_file_speeds=[_mode(V, m) for V, m in zip(at_file.speeds, at_file.least_damped)]))
        if progress is not None:
            progress()
    return out


def _mode(V, m) -> dict:
    return {"speed_kmh": float(V * 3.6), "frequency_hz": float(m.frequency),
            "damping_ratio": float(m.damping_ratio), "mode": m.label}


def safety_rows(runs: dict) -> list:
    """The running safety and stability of the nonlinear runs (their quantities), by load and
    speed; [] for a file without nonlinear runs."""
    out = []
    for name, a in runs.items():
        q = a.get("quantities") or {}
        if q.get("model") != "nonlinear":
            continue
        out.append({"run": name, "load": a["load"], "speed_kmh": float(a["speed_kmh"]),
                    "seed": int(a["seed"]), **{k: v for k, v in q.items() if not isinstance(v, dict)}})
    return sorted(out, key=lambda r: (r["load"] != "tare", r["load"], r["speed_kmh"], r["seed"]))


def collect(inputs: dict, progress=None) -> dict:
    """The content of the report from the checked ``inputs`` of :func:`check`.

    ``progress(done, total)`` is called as the figures, the EN 12299 values and the stability
    summary are made. Returns a dict of plain data that :func:`ridesim.report.html.render` lays
    out.
    """
    from ..store import read_run
    from ..records.trials import compare

    from . import figures

    rows, attrs, criteria = inputs["rows"], inputs["attrs"], inputs["criteria"]
    runs = attrs["runs"]
    directions = direction_order(rows)
    pairs = sorted({(a["direction"], a["load"]) for a in runs.values()},
                   key=lambda p: (p[0] != "vertical", p))
    with_psd = inputs["histories"]
    with_cc = "en12299" in criteria and with_psd
    studies = inputs.get("studies", [])
    total = (len(directions) + (len(pairs) if with_psd else 0) + (len(runs) if with_cc else 0)
             + len(inputs["vehicles"]) + len(studies))
    done = [0]

    def tick():
        done[0] += 1
        if progress is not None:
            progress(done[0], total)

    if progress is not None:
        progress(0, total)
    mean = mean_over_seeds(rows)
    positions = position_order(rows)
    sperling = [c for c in criteria if c != "en12299"]
    out = dict(path=inputs["path"], file=attrs["file"], criteria=criteria, directions=directions,
               load_cases=load_cases(runs), tracks=tracks(runs), commands=commands(runs),
               tables={d: ride_table(rows, d, criteria) for d in directions}, n_runs=len(runs),
               trials_path=inputs["trials_path"], trials=inputs["trials"], comparison=[],
               trial_notes=list(inputs.get("trial_notes", [])),
               figures={}, psd={}, en12299={}, stability=None, histories=with_psd,
               positions=positions)
    for d in directions:
        measured = [t for t in inputs["trials"] if t.direction == d]
        out["figures"][d] = figures.ride_index_figure([r for r in mean if r["direction"] == d], d,
                                                      criteria, measured, positions)
        tick()
    if inputs["trials"]:
        scale = sperling[0] if sperling else "rdso"
        out["comparison_scale"] = scale
        out["comparison"] = [c.to_dict() for c in compare(mean, inputs["trials"], criteria=scale)
                             if c.measured is not None]
    if with_psd or with_cc:
        for d, load in pairs:
            names = sorted(n for n, a in runs.items() if (a["direction"], a["load"]) == (d, load))
            curves = []
            for n in names:   # one run's histories in memory at a time
                run = read_run(inputs["path"], n)
                curves.append(figures.psd_curves(run))
                if with_cc:
                    out["en12299"].setdefault(d, []).extend(en12299_table(run, n))
                    tick()
            out["psd"][(d, load)] = figures.psd_figure(curves, d, load)
            tick()
    out["safety"] = safety_rows(runs)
    if inputs["vehicles"]:
        out["stability"] = stability_summary(inputs["vehicles"], inputs["conicities"],
                                             {float(a["speed_kmh"]) for a in runs.values()}, tick)
        out["stability_figure"] = figures.damping_figure(out["stability"])
    from . import sensitivity as _sensitivity

    out["sensitivity"] = []
    for study in studies:
        out["sensitivity"].append(_sensitivity.content(study))
        tick()
    return out

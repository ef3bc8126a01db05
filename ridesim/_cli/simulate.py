"""``ridesim simulate``: run the coach over a track at the trial speeds; table + HDF5 file."""

from __future__ import annotations

import json
import shlex
import sys

#: One line for `ridesim --help`.
HELP = 'ride index of the coach over a track at the trial speeds (the main job)'


def register(sub):
    from ..nonlinear.coach import DEFAULT_FRICTION
    from ..run import CONTACT_MODELS, DEFAULT_DURATION, DEFAULT_TRACK, REALISATIONS
    from ..store import COMPRESSIONS, STORE_LEVELS
    from . import _checks

    p = sub.add_parser(
        "simulate", help=HELP,
        description="Run the coach over a random track at each speed, print the vertical and "
                    "lateral Sperling ride index at each evaluation point with the verdict, and "
                    "store every time history in an HDF5 file.")
    p.add_argument("--vehicle", default="lhb-tare", metavar="NAME|FILE", help="preset or TOML file (default lhb-tare)")
    p.add_argument("--load", choices=("tare", "loaded", "both"), default="tare", help="load case(s) (default tare)")
    p.add_argument("--direction", choices=("vertical", "lateral", "both"), default=None,
                   help="ride direction(s) (default both; vertical with --profile, whose lateral "
                        "columns are optional, and with --equipment, which the lateral model "
                        "ignores; in Python a RunSpec is one run in one direction, vertical "
                        "unless it says direction='lateral')")
    p.add_argument("--track", default=None, metavar="SPECTRUM",
                   help=f"track spectrum name or spectrum-table CSV (default {DEFAULT_TRACK}); see `ridesim track`")
    p.add_argument("--profile", metavar="FILE.csv", help="measured profile CSV instead of a spectrum")
    p.add_argument("--band", nargs=2, type=float, metavar=("MIN", "MAX"),
                   help="wavelength band [m] (default 1 100: covers 0.5-30 Hz at 110-180 km/h; the "
                        "spectra's own 2-100 m, which `ridesim track` uses, would leave the inputs "
                        "empty above V / 2 m, 15-25 Hz)")
    p.add_argument("--speeds", default="110:180:10", help="km/h: START:STOP:STEP or a list (default 110:180:10)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--duration", type=float, help=f"evaluated duration per run [s] (default {DEFAULT_DURATION:g})")
    g.add_argument("--length", type=float, help="evaluated track section per run [m] (duration = length / speed)")
    p.add_argument("--dt", type=float, default=1e-3, help="time step [s] (default 0.001)")
    p.add_argument("--seed", type=int, default=1, help="seed of the first track realisation (default 1)")
    p.add_argument("--realisations", type=int, default=1, help="track realisations per speed (seeds SEED, SEED+1, ...; default 1)")
    p.add_argument("--points", default="front-bogie,centre,rear-bogie",
                   help="evaluation points, comma separated: front-bogie, centre, rear-bogie or metres "
                        "from the front end (default front-bogie,centre,rear-bogie)")
    p.add_argument("--method", default="spectral", help="ride-index method(s), comma separated (default spectral)")
    p.add_argument("--criteria", choices=("rdso", "lhb"), default="rdso", help="verdict scale (default rdso)")
    p.add_argument("--equipment", choices=("elastic", "rigid", "none"), help="override the equipment mounting")
    _checks.profile_options(p, "the vehicle file's [lateral.contact] in the lateral runs")
    p.add_argument("--alignment", metavar="FILE.csv",
                   help="lateral runs through the track's design geometry: a section file "
                        "(chainage with curvature or radius and cant, or straight/transition/curve "
                        "segments: docs/curving.md), the irregularities on top; the coach in the "
                        "track-following frame. Without --duration/--length a run covers the whole "
                        "file")
    p.add_argument("--radius", type=float, metavar="M",
                   help="lateral runs in one steady left-hand curve of this radius [m] (with --cant)")
    p.add_argument("--cant", type=float, metavar="MM",
                   help="the steady curve's cant [mm], the outer rail's height over the inner (with "
                        "--radius)")
    p.add_argument("--contact", choices=CONTACT_MODELS, default="linear",
                   help="lateral runs: linear (default: the linear coach on its equivalent "
                        "conicity) or nonlinear (the wheel-rail forces from the contact geometry of "
                        "the profiles, saturating creep, flange contact, bump stops, yaw-damper "
                        "blow-off; running safety in every run: sum of Y, Y/Q, wheel unloading)")
    p.add_argument("--friction", type=float, metavar="MU",
                   help=f"wheel-rail friction coefficient of --contact nonlinear (default "
                        f"{DEFAULT_FRICTION:g}, assumed: see ridesim.nonlinear.coach)")
    p.add_argument("--realisation", choices=REALISATIONS, default=REALISATIONS[0],
                   help="how a spectrum becomes wheel inputs: wheel-fft (default: synthesised on "
                        "the time grid at each wheelset) or profile (a profile realised along the "
                        "track and splined under the wheels, the default of ridesim 0.1)")
    p.add_argument("--store", choices=STORE_LEVELS, default=None,
                   help="what each run stores: summary (ride indices with every block value), "
                        "outputs (default: adds the time histories of the car-body outputs and "
                        "the wheel inputs) or all (adds every DOF)")
    p.add_argument("--all-dofs", action="store_true", help="the same as --store all")
    p.add_argument("--compression", choices=COMPRESSIONS, default="none",
                   help="compression of the time histories: none (default) or gzip (deflate "
                        "level 1 after shuffle: about 20 %% smaller, several times slower to write)")
    p.add_argument("--workers", type=int, metavar="N",
                   help="run the batches on a Dask cluster of N worker processes on this machine")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run the batches on the workers of a running Dask scheduler "
                        "(e.g. tcp://host:8786, one started by dask-jobqueue)")
    p.add_argument("--timings", action="store_true",
                   help="print the seconds spent in each stage of the sweep and in writing the file")
    p.add_argument("--out", default="ridesim-results.h5", metavar="FILE.h5", help="result file (default ridesim-results.h5)")
    p.add_argument("--resume", action="store_true", help="add only the runs missing from an existing --out file")
    p.add_argument("--overwrite", action="store_true", help="replace an existing --out file")
    p.add_argument("--plot", metavar="FILE.png", help="ride index against speed with the criteria bands")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    from ._uncertainty import add_option

    add_option(p, "the exact frequency-domain ride index (Wz FD, the linear coach)")
    p.set_defaults(func=run)



#: Profile options held in metres (ridesim.contact.resolve_contact's keywords), printed in mm.
_MM = ("gauge", "flange_back")


def _contact_text(contact) -> str:
    """The profile options of the header, lengths in mm as the options take them (issue 34: the
    gauge read "gauge 1.676", metres, where every other length is in mm)."""
    def one(k, v):
        if k in _MM and isinstance(v, float):
            return f"{k.replace('_', ' ')} {v * 1e3:.4g} mm"
        return f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}"

    return ", ".join(one(k, v) for k, v in contact)

def _alignment(args) -> tuple:
    """RunSpec.alignment of --alignment, or of --radius with --cant (one clear error otherwise)."""
    import hashlib
    import math

    from ..errors import InputError

    if args.alignment is not None:
        if args.radius is not None or args.cant is not None:
            raise InputError(f"--alignment {args.alignment} and --radius/--cant exclude each other: "
                             "a section file holds its own radii and cants")
        from ..track.design import read_design_csv

        read_design_csv(args.alignment)   # the file's checks first: nothing is written otherwise
        with open(args.alignment, "rb") as fh:
            sha = hashlib.sha256(fh.read()).hexdigest()
        return (("file", str(args.alignment)), ("sha256", sha))
    if args.radius is None and args.cant is None:
        return ()
    if args.radius is None or args.cant is None:
        raise InputError("a steady curve needs both --radius M and --cant MM (--cant 0 for none)")
    if not (math.isfinite(args.radius) and args.radius > 0.0):
        raise InputError(f"--radius {args.radius:g}: a curve's radius must be > 0 m (the steady curve "
                         "turns left; a section file's signed radii give either hand)")
    from ..track.design import steady_curve

    steady_curve(args.radius, args.cant)   # the radius's and cant's bounds
    return (("cant_mm", float(args.cant)), ("radius_m", float(args.radius)))


def run(args) -> int:
    import dataclasses
    import time

    from ..comfort import SPERLING_METHODS, rating
    from ..errors import InputError, OutOfMemoryError
    from ..run import DEFAULT_BAND, DEFAULT_DURATION, DEFAULT_TRACK, RunSpec
    from ..run.sweep import run_sweep
    from ..store import ResultFile
    from ..run.sweep import SweepTimes

    from . import _checks
    from ._progress import Progress

    if args.resume and args.overwrite:
        raise InputError("--resume and --overwrite exclude each other: --resume adds the missing "
                         "runs to the file, --overwrite replaces it")
    if args.profile is not None and args.track is not None:
        raise InputError(f"--profile {args.profile} and --track {args.track} exclude each other: a "
                         "run follows a measured profile or a spectrum, not both")
    track = args.track or DEFAULT_TRACK
    if args.all_dofs and args.store not in (None, "all"):
        raise InputError(f"--all-dofs stores every DOF, --store {args.store} does not: give one of them")
    store_level = "all" if args.all_dofs else (args.store or "outputs")
    from ..run.cluster import check_options

    check_options(args.workers, args.scheduler)   # before anything is computed or written
    _checks.output_path(args.plot, "--plot")
    _checks.output_path(args.out, "--out")
    speeds = _checks.speeds(args.speeds)
    _checks.count(args.realisations, "--realisations")
    _checks.seed(args.seed, count=args.realisations)
    methods = _checks.names(args.method, "--method", tuple(SPERLING_METHODS), "methods")
    _checks.positive(args.duration, "--duration", "s")
    _checks.positive(args.length, "--length", "m")
    points = _checks.points(args.points)
    loads = ("tare", "loaded") if args.load == "both" else (args.load,)
    direction = args.direction or ("vertical" if args.profile or args.equipment else "both")
    if args.direction is None and direction == "both":
        why = _no_lateral_run(args.vehicle, args.load, track)
        if why:
            direction = "vertical"
            print(f"note: {why}: the vertical direction only (--direction vertical says so and "
                  "silences this note)", file=sys.stderr)
    if direction != "vertical" and args.equipment not in (None, "rigid"):
        raise InputError(f"--direction {direction} with --equipment {args.equipment}: the lateral "
                         "model treats every item as rigidly fixed; give --direction vertical")
    alignment = _alignment(args)
    if alignment:
        if args.direction in ("vertical", "both"):
            raise InputError(f"--direction {args.direction} with a curve: curving is a lateral run "
                             "(the vertical model has no curving terms); give --direction lateral")
        direction = "lateral"
    directions = ("vertical", "lateral") if direction == "both" else (direction,)
    nonlinear = args.contact == "nonlinear"
    if nonlinear and "lateral" not in directions:
        raise InputError(f"--contact nonlinear is for the lateral runs, and this sweep has none "
                         f"(--direction {direction})")
    if args.friction is not None and not nonlinear:
        raise InputError(f"--friction {args.friction:g}: only --contact nonlinear has a friction "
                         "coefficient (the linear creep forces do not saturate)")
    if args.normal_contact is not None and not nonlinear:
        raise InputError(f"--normal-contact {args.normal_contact}: only --contact nonlinear has a "
                         "normal contact model (the linear runs use the contact's linearisation)")
    contact = tuple(sorted(_checks.profile_overrides(args).items()))
    if contact and "lateral" not in directions:
        raise InputError(f"--{contact[0][0]}: a contact from profiles is for the lateral runs, and "
                         f"this sweep has none (--direction {direction})")
    own_tables = {}
    if "lateral" in directions and not contact:
        own_tables = _own_tables(args.vehicle, loads)   # a vehicle file's table: its hash in the key
    n_runs = len(speeds) * args.realisations * len(loads) * len(directions)
    if n_runs > _checks.MAX_RUNS:
        raise InputError(f"the sweep has {n_runs} runs ({len(speeds)} speeds x {args.realisations} "
                         f"realisations x {len(loads)} loads x {len(directions)} directions); at most {_checks.MAX_RUNS} fit in one "
                         "sweep: split it over several --out files")
    from ..run import check_runs, duration_text, profile_duration, resolve_load_case

    band = _checks.band(args.band) or DEFAULT_BAND

    def duration(load, v):
        if args.length:
            return args.length / (v / 3.6)
        if args.duration:
            return args.duration
        if dict(alignment).get("file"):   # the whole file, in whole blocks
            from ..run.curving import whole_file_duration

            return whole_file_duration(alignment, resolve_load_case(args.vehicle, load), v)
        if args.profile:  # as long as the measured profile allows, in whole blocks
            return profile_duration(args.profile, v, vehicle=resolve_load_case(args.vehicle, load),
                                    component="vertical" if "vertical" in directions else "alignment")
        return DEFAULT_DURATION

    specs = []
    shortened = set()
    for d in directions:
        for load in loads:
            durations = {v: duration(load, v) for v in speeds}
            shortened |= {(v, t) for v, t in durations.items()
                          if args.profile and not (args.length or args.duration) and t != DEFAULT_DURATION}
            for k in range(args.realisations):
                for v in speeds:
                    specs.append(RunSpec(vehicle=args.vehicle, load=load, track=track,
                                         profile=args.profile, speed_kmh=v, duration=durations[v],
                                         dt=args.dt, seed=args.seed + k, band=band, points=points,
                                         methods=methods, equipment=args.equipment,
                                         keep_states=store_level == "all", direction=d,
                                         realisation=args.realisation,
                                         contact=(tuple(sorted(contact + own_tables.get(load, ())))
                                                  if d == "lateral" else ()),
                                         contact_model=args.contact if d == "lateral" else "linear",
                                         friction=args.friction if d == "lateral" else None,
                                         alignment=alignment))
    if shortened:
        each = ", ".join(f"{t:g} s at {v:g} km/h" for v, t in sorted(shortened))
        print(f"note: --profile {args.profile}: each run evaluates as many whole 5 s blocks as the "
              f"profile allows after {specs[0].settle:g} s settling, not the default "
              f"{DEFAULT_DURATION:g} s: {each} (--duration or --length sets it)", file=sys.stderr)
        block = specs[0].block
        single = sorted(v for v, t in shortened if t < 2 * block)
        if single:
            print(f"note: --profile {args.profile}: at {', '.join(f'{v:g}' for v in single)} km/h only "
                  f"one {block:g} s block is evaluated: the ride index is that one block's, with "
                  "no spread over blocks (Wz max equals Wz)", file=sys.stderr)
    import os

    batch = int(os.environ.get("RIDESIM_BATCH", "8"))  # runs per compiled call (tests use 1)
    # every run checked, and the sweep's size, before anything is computed or written
    seconds = check_runs(specs, batch=batch)[1]
    from . import _uncertainty

    uncertainty = _uncertainty.for_simulate(args, loads, directions, speeds, points, track, band,
                                            contact, alignment)
    if seconds > 600:
        print(f"ridesim simulate: {len(specs)} runs, estimated {duration_text(seconds)} of computing",
              file=sys.stderr)
    if os.path.lexists(args.out) and not os.path.isdir(args.out) and not (args.resume or args.overwrite):
        raise InputError(f"{args.out} exists; use --resume to add the missing runs to it or "
                         "--overwrite to replace it")
    command = "ridesim " + " ".join(shlex.quote(a) for a in (args._argv or []))
    _uncertainty.announce(uncertainty)
    from ..run.cluster import executor

    # the cluster (or the connection to one) first: a scheduler that cannot be reached leaves the
    # result file untouched
    with executor(args.workers, args.scheduler) as ex, \
            ResultFile(args.out, overwrite=args.overwrite, resume=args.resume, store=store_level,
                       compression=args.compression) as store:
        for name, why in sorted(store.damaged.items()):
            print(f"resume: run {name} in {args.out} is damaged ({why}); it is computed again",
                  file=sys.stderr)
        done_keys = store.keys()
        todo = [s for s in specs if s.key() not in done_keys]
        if args.resume and len(todo) < len(specs):
            print(f"resume: {len(specs) - len(todo)} of {len(specs)} runs already in {args.out}",
                  file=sys.stderr)
        older = sum(dataclasses.replace(s, realisation="profile").key() in done_keys for s in todo
                    if s.realisation != "profile")
        if args.resume and older:
            print(f"resume: {older} of the runs to compute are in {args.out} with the track inputs "
                  "of ridesim 0.1 (--realisation profile); they are computed again with "
                  f"--realisation {args.realisation} beside them; give --realisation profile to "
                  "resume those instead", file=sys.stderr)
        times, write = SweepTimes(), [0.0]

        def on_result(result):
            t0 = time.perf_counter()
            store.write_run(result, command)
            write[0] += time.perf_counter() - t0

        start = time.perf_counter()
        progress = Progress("runs", "simulate")   # not a terminal: one final line
        try:
            run_sweep(todo, on_result=on_result, progress=progress, batch=batch, keep=False,
                      executor=ex, times=times, histories=store_level != "summary")
        except RuntimeError as exc:   # the executor lost a batch for good
            written = len(store.keys()) - len(done_keys)
            raise InputError(f"{exc}; {written} runs were written to {args.out}: "
                             "run the same command with --resume to compute the rest") from None
        except OutOfMemoryError as exc:   # an allocation failed although the estimate fit
            written = len(store.keys()) - len(done_keys)
            where = (f"{written} runs were written to {args.out} (--resume computes the rest)"
                     if written else f"nothing was written to {args.out}")
            raise OutOfMemoryError(f"{exc}; {where}") from None
        if args.timings:
            _print_timings(times, write[0], time.perf_counter() - start, args.out)
        repaired = store.repair()   # a damaged /summary or root attributes, rebuilt from the runs
        if repaired:
            print(f"resume: {repaired}", file=sys.stderr)
        spread = _uncertainty.run(uncertainty, ex)   # on the same executor, the file complete

    from ..store import read_summary

    rows = [r for r in read_summary(args.out) if r["run"] in {s.name() for s in specs}]
    rows.sort(key=lambda r: (r["direction"] != "vertical", r["load"], r["speed_kmh"], r["method"],
                             points.index(r["position"]) if r["position"] in points else 0, r["seed"]))
    table = _aggregate(rows)
    spread = _uncertainty.with_nominal(uncertainty, spread, _uncertainty.simulate_nominal(table))
    for row in table:
        row["verdict"] = rating(row["ride_index"], args.criteria)
    safety = []
    if nonlinear:
        from ._nonlinear import linear_beside, safety_rows

        safety = safety_rows(args.out, specs)
        linear_beside(table, safety)
    if args.plot:
        from ..plotting import ride_index_vs_speed

        ride_index_vs_speed(rows, criteria=args.criteria, path=args.plot,   # per seed: mean and scatter
                            title=f"{args.vehicle}, track {args.profile or track}")
    if args.json:
        out = {"file": args.out, "criteria": args.criteria, "rows": _checks.nan_to_null(table)}
        if nonlinear:
            out["running_safety"] = _checks.nan_to_null(safety)
        if spread is not None:
            out["uncertainty"] = _checks.nan_to_null(spread)
        print(json.dumps(out, indent=2))
        return 0
    for d in directions:
        print(f"{d.capitalize()} Sperling ride index, {args.vehicle}, track {args.profile or track}; "
              f"mean over 5 s blocks{' and ' + str(args.realisations) + ' realisations' if args.realisations > 1 else ''}; "
              f"Wz FD = exact frequency-domain value"
              + (f"; contact from profiles ({_contact_text(contact)})"
                 if contact and d == "lateral" else "")
              + ("; nonlinear contact" if nonlinear and d == "lateral" else ""))
        print(f"{'v [km/h]':>8} {'load':<7} {'position':<12} {'x [m]':>6} {'method':<9} {'Wz':>6} {'Wz max':>7} "
              f"{'Wz FD':>6}  verdict ({args.criteria.upper()})")
        for r in (r for r in table if r["direction"] == d):
            fd = f"{r['ride_index_fd']:6.2f}" if r["ride_index_fd"] == r["ride_index_fd"] else "     -"
            lin = (f"  (linear at lambda_e {r['equivalent_conicity']:.3g}: Wz FD "
                   f"{r['ride_index_fd_linear']:.2f})" if "ride_index_fd_linear" in r else "")
            print(f"{r['speed_kmh']:8.0f} {r['load']:<7} {r['position']:<12} {r['x_m']:6.2f} {r['method']:<9} "
                  f"{r['ride_index']:6.2f} {r['max']:7.2f} {fd}  {r['verdict']}{lin}")
        if d == "lateral" and nonlinear:
            from ._nonlinear import print_safety

            print("(nonlinear contact: no exact frequency-domain Wz, so Wz FD is -; the linear "
                  "coach's value at the equivalent conicity beside it)")
            print()
            print_safety(safety)
        print()
    if spread is not None:
        print(_uncertainty.section(spread))
        print()
    what = "ride indices and parameters" if store_level == "summary" else "time histories and parameters"
    print(f"{what} written to {args.out} (see `ridesim info {args.out}`)")
    return 0


def _print_timings(times, write: float, wall: float, out: str):
    """Stage seconds (summed over the batches, wherever they ran), the writing and the wall time."""
    import os

    stages = ", ".join(f"{k} {v:.2f}" for k, v in times.seconds.items())
    size = os.path.getsize(out) if os.path.exists(out) else 0
    rate = times.run_steps / times.seconds["kernel"] if times.seconds["kernel"] > 0 else float("nan")
    print(f"timings: {times.runs} runs, {times.run_steps} run-steps; compute [s]: {stages} "
          f"(total {times.total():.2f}; kernel {rate:.3g} run-steps/s); write {write:.2f} s; "
          f"wall {wall:.2f} s; file {size / 1e6:.1f} MB", file=sys.stderr)


def _own_tables(vehicle, loads) -> dict:
    """Per load case, (("table_sha256", hash),) when the vehicle's [lateral.contact] comes from a
    contact table file: the table's content is then part of what defines each lateral run (its
    key), so that --resume never mixes runs on different tables. {} where there is none (the
    keys of every other run stay as they were)."""
    from ..errors import RidesimError
    from ..run import resolve_load_case
    from ..vehicle import load_vehicle

    out = {}
    for load in loads:
        try:
            v = load_vehicle(resolve_load_case(vehicle, load))
        except RidesimError:
            continue   # reported, with its own message, by the checks of the runs
        own = getattr(v.lateral, "contact_table", None) if v.lateral is not None else None
        if own is not None:
            out[load] = (("table_sha256", own[1]),)
    return out


def _no_lateral_run(vehicle, load, track) -> str:
    """Why the default `both` cannot include the lateral direction ("" when it can)."""
    from ..errors import RidesimError
    from ..run import check_lateral_track, resolve_load_case
    from ..track import get_spectrum
    from ..vehicle import load_vehicle

    try:
        get_spectrum(track)
    except RidesimError:
        return ""   # an unknown track is refused, with the known ones, by the checks of the runs
    try:
        check_lateral_track(track)
    except RidesimError:
        return f"track {track} lacks the alignment or cross-level spectrum a lateral run needs"
    loads = ("tare", "loaded") if load == "both" else (load,)
    try:
        if any(load_vehicle(resolve_load_case(vehicle, c)).lateral is None for c in loads):
            return f"vehicle {vehicle} has no [lateral] tables"
    except RidesimError:
        return ""   # a bad vehicle is reported, with its own message, by the checks of the runs
    return ""


def _aggregate(rows):
    """Average the realisations of each (load, speed, position, method)."""
    import numpy as np

    groups = {}
    for r in rows:
        groups.setdefault((r["direction"], r["load"], r["speed_kmh"], r["position"], r["method"]),
                          []).append(r)
    out = []
    for (_, load, v, pos, method), rs in groups.items():
        out.append(dict(speed_kmh=v, load=load, position=pos, x_m=rs[0]["x_m"], method=method,
                        direction=rs[0]["direction"], realisations=len(rs),
                        ride_index=float(np.mean([r["ride_index"] for r in rs])),
                        max=float(np.max([r["max"] for r in rs])),
                        ride_index_fd=float(rs[0]["ride_index_fd"])))
    return out

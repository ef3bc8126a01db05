"""``ridesim info FILE.h5``: the runs in a result file and their ride indices."""

from __future__ import annotations

import json

#: One line for `ridesim --help`.
HELP = 'list the runs of a result file and their ride indices'


def register(sub):
    p = sub.add_parser(
        "info", help=HELP,
        description="List the runs of a result file of `ridesim simulate` (speed [km/h], load, "
                    "direction, seed, evaluation point, ride-index method) with their Sperling "
                    "ride index (mean and maximum over the blocks, and the exact "
                    "frequency-domain value), from the file alone. --run with --plot draws one "
                    "run's histories and PSDs; --verify checks every run against its checksums.")
    p.add_argument("file", metavar="FILE.h5", help="result file written by `ridesim simulate`")
    p.add_argument("--json", action="store_true", help="print the summary table as JSON")
    p.add_argument("--csv", metavar="FILE.csv", help="write the summary table (the rows of --json) as CSV")
    p.add_argument("--run", metavar="NAME", help="one run: with --plot, its time histories and PSDs")
    p.add_argument("--plot", metavar="FILE.png", help="plot the --run (or the ride index against speed)")
    p.add_argument("--verify", action="store_true",
                   help="check every run, /summary and the root attributes against their "
                        "checksums; exit 1 if any is damaged (`ridesim simulate ... --resume` "
                        "computes damaged runs again and rebuilds the others)")
    p.set_defaults(func=run)


def run(args) -> int:
    import sys

    from ..store import DamageWarning, read_summary
    from ._checks import nan_to_null, output_path, warnings_as_lines
    from ._table import check_csv_path, write_csv

    output_path(args.plot, "--plot")
    check_csv_path(args.csv)
    from ..store.study import is_study_file

    if is_study_file(args.file):
        return _study(args)
    if args.verify:
        return _verify(args.file)
    damaged: dict = {}
    with warnings_as_lines("info", DamageWarning):
        rows = read_summary(args.file, damaged=damaged)
    for name, why in sorted(damaged.items()):
        print(f"ridesim info: warning: run {name} cannot be read ({why}); see --verify", file=sys.stderr)
    if args.run and not any(r["run"] == args.run for r in rows):
        from ..errors import InputError

        raise InputError(f"--run {args.run}: no such run in {args.file} (`ridesim info "
                         f"{args.file}` lists them)")
    if args.plot:
        from .. import plotting

        if args.run:
            from ..store import read_run

            plotting.run_histories(read_run(args.file, args.run), path=args.plot)
        else:
            plotting.ride_index_vs_speed(rows, path=args.plot)
        print(f"plot written to {args.plot}", file=sys.stderr if args.json else sys.stdout)
    if args.run:   # that run only (read_run above refused an unknown name)
        rows = [r for r in rows if r["run"] == args.run]
    if args.csv:
        write_csv(args.csv, rows)
    if args.json:
        print(json.dumps(nan_to_null(rows), indent=2))   # JSON has no NaN: a missing FD Wz is null
        return 0
    runs = sorted({r["run"] for r in rows})
    print(f"{args.file}: {len(runs)} runs")
    print(f"{'run':<44} {'v km/h':>6} {'load':<7} {'dir':<8} {'seed':>4} {'position':<12} "
          f"{'method':<9} {'Wz mean':>7} {'Wz max':>7} {'Wz FD':>6}")
    for r in sorted(rows, key=lambda r: (r["direction"] != "vertical", r["load"], r["speed_kmh"],
                                         r["seed"], r["run"], r["method"])):
        fd = f"{r['ride_index_fd']:6.2f}" if r["ride_index_fd"] == r["ride_index_fd"] else "     -"
        print(f"{r['run']:<44} {r['speed_kmh']:6.0f} {r['load']:<7} {r['direction']:<8} {r['seed']:>4} "
              f"{r['position']:<12} {r['method']:<9} {r['ride_index']:7.2f} {r['max']:7.2f} {fd}")
    return 0


def _verify(path) -> int:
    from ..store import is_damaged, verify_file
    from ..store.verify import ROOT, SUMMARY

    check = verify_file(path)
    if check.unopened:
        print(f"{path}: damaged: HDF5 cannot open it ({check.unopened}); nothing in it can be read "
              "or rebuilt: restore it from a copy")
        return 1
    for part, why in ((ROOT, check.root), (SUMMARY, check.summary),
                      *((name, why) for name, (_, why) in sorted(check.runs.items()))):
        if why:
            print(f"{part}: {'damaged (' + why + ')' if is_damaged(why) else why}")
    n = len(check.runs)
    bad = sum(is_damaged(why) for _, why in check.runs.values())
    derived = [p for p in check.damaged if p in (ROOT, SUMMARY)]
    if not bad and not derived:
        print(f"{path}: {n} runs, all sound")
        return 0
    found = ([f"{bad} of {n} runs damaged"] if bad else []) + [f"{p} damaged" for p in derived]
    rebuilt = " and ".join("the root attributes" if p == ROOT else p for p in derived)
    redo = (["computes them again"] if bad else []) + ([f"rebuilds {rebuilt}"] if derived else [])
    print(f"{path}: {', '.join(found)}; `ridesim simulate ... --resume` with the same options "
          f"{' and '.join(redo)}")
    return 1


def _study(args) -> int:
    """A study file of ``ridesim sensitivity``: what it is and how far it got (--json: the same
    as a dict). Its analysis is printed by ``ridesim sensitivity ... --resume --out FILE``."""
    from ..errors import InputError
    from ..store.study import read_study

    given = [o for o in ("--run", "--plot", "--csv", "--verify") if getattr(args, o[2:])]
    if given:
        raise InputError(f"{given[0]}: {args.file} is a study file of `ridesim sensitivity`, not a "
                         "result file; `ridesim info` lists what it holds")
    s = read_study(args.file)
    d = s["definition"]
    model = d["model"]
    out = {"file": args.file, "format": "ridesim-study", "vehicle": model.get("vehicle"),
           "method": d["method"], "samples": d["samples"], "rows": s["rows"],
           "done": int(s["done"].sum()), "damaged": s["damaged"], "analysed": s["analysis"] is not None,
           "parameters": [p["key"] for p in d["parameters"]], "outputs": list(s["names"]),
           "seed": d["seed"], "created_utc": s["created_utc"], "software_version": s["software_version"]}
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    state = ("complete and analysed" if out["analysed"] else
             f"incomplete: {out['done']} of {out['rows']} samples done"
             + (f", {out['damaged']} tasks damaged" if out["damaged"] else ""))
    print(f"{args.file}: a study file of `ridesim sensitivity` ({d['method']}, vehicle "
          f"{out['vehicle']}, {out['rows']} samples, seed {d['seed']}; written by ridesim "
          f"{out['software_version']} on {out['created_utc']}): {state}")
    print(f"  parameters: {', '.join(out['parameters'])}")
    print(f"  outputs: {', '.join(out['outputs'])}")
    print(f"  `ridesim sensitivity ... --resume --out {args.file}` (the study's options) "
          + ("prints its analysis; `ridesim report RESULTS.h5 --sensitivity " + args.file
             + " --out R.html` reports it" if out["analysed"] else "finishes it"))
    return 0

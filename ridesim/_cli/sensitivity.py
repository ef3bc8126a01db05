"""``ridesim sensitivity``: which uncertain parameters decide the ride index, critical speed or
running safety, and how wide each output is (Sobol' indices or Morris screening, SALib)."""

from __future__ import annotations

import json
import sys

#: One line for `ridesim --help`.
HELP = "global sensitivity of ride index, critical speed, running safety to uncertain parameters"

#: Sobol' base samples by default: N (d + 2) evaluations, intervals of about +-0.05-0.1.
DEFAULT_SAMPLES = 256
#: Largest N the interval target (--target-width) may reach.
MAX_TARGET_SAMPLES = 1 << 14


def register(sub):
    from ..sensitivity.outputs import KINDS, SAFETY_QUANTITIES

    p = sub.add_parser(
        "sensitivity", help=HELP,
        description="Global sensitivity of chosen outputs over the uncertain parameters of a "
                    "vehicle file's [uncertain] table (docs/uncertainty.md): Sobol' first-order "
                    "and total indices with bootstrap intervals, or Morris screening, and each "
                    "output's distribution. The samples run through the sweep engine (here, or "
                    "on Dask with --workers/--scheduler) and are stored in --out as they "
                    "complete; --resume continues an interrupted study.")
    p.add_argument("--vehicle", default="lhb-tare", metavar="NAME|FILE",
                   help="preset or TOML file with an [uncertain] table (default lhb-tare)")
    p.add_argument("--outputs", default="ride", metavar="LIST",
                   help=f"comma list of {', '.join(KINDS)} (default ride: the exact "
                        "frequency-domain ride index; ride-td: the time-domain value)")
    p.add_argument("--direction", choices=("vertical", "lateral", "both"), default="lateral",
                   help="ride outputs' direction(s) (default lateral)")
    p.add_argument("--load", choices=("tare", "loaded", "both"), default="tare",
                   help="load case(s) (default tare)")
    p.add_argument("--speeds", default="110:180:10",
                   help="km/h of the ride and safety outputs (default 110:180:10)")
    p.add_argument("--points", default="front-bogie,centre,rear-bogie",
                   help="ride outputs' evaluation points (default front-bogie,centre,rear-bogie)")
    p.add_argument("--quantities", default="sum_y_max_kn,y_q_max",
                   help=f"safety outputs' quantities, comma list of {', '.join(SAFETY_QUANTITIES)} "
                        "(default sum_y_max_kn,y_q_max)")
    p.add_argument("--track", default=None, metavar="SPECTRUM",
                   help="track spectrum of the ride outputs (default ore-b176-high)")
    p.add_argument("--band", nargs=2, type=float, metavar=("MIN", "MAX"),
                   help="wavelength band [m] (default 1 100)")
    p.add_argument("--duration", type=float, default=20.0,
                   help="evaluated seconds of each time-domain run (ride-td, safety; default 20)")
    p.add_argument("--friction", type=float, metavar="MU",
                   help="wheel-rail friction of the nonlinear outputs (default the model's 0.3)")
    p.add_argument("--method", choices=("sobol", "morris"), default="sobol",
                   help="sobol (default: first-order and total indices, N (d + 2) samples) or "
                        "morris (screening: r (d + 1) samples)")
    p.add_argument("--samples", type=int, default=None, metavar="N",
                   help=f"Sobol' base samples N, a power of 2 (default {DEFAULT_SAMPLES}), or "
                        "Morris trajectories r (default 20)")
    p.add_argument("--target-width", type=float, metavar="W",
                   help="Sobol': double N from --samples until every total index's 95 %% "
                        f"interval is within +-W (at most N = {MAX_TARGET_SAMPLES})")
    p.add_argument("--seed", type=int, default=1, help="sampler and bootstrap seed (default 1)")
    p.add_argument("--workers", type=int, metavar="N",
                   help="run the samples on a Dask cluster of N worker processes on this machine")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run them on a running Dask scheduler")
    p.add_argument("--out", default="ridesim-sensitivity.h5", metavar="FILE.h5",
                   help="study file (default ridesim-sensitivity.h5)")
    p.add_argument("--resume", action="store_true",
                   help="continue (or extend) the study in an existing --out file")
    p.add_argument("--overwrite", action="store_true", help="replace an existing --out file")
    p.add_argument("--json", action="store_true", help="print the analysis as JSON")
    p.add_argument("--csv", metavar="FILE.csv",
                   help="one row per output and parameter: indices, intervals, distribution")
    p.add_argument("--plot", metavar="FILE.png",
                   help="the indices with their intervals and each output's distribution")
    p.set_defaults(func=run)


def build_study(args, method: str, samples: int):
    """The Study of the options (every value checked; nothing computed or written)."""
    from ..errors import InputError
    from ..run import DEFAULT_BAND, DEFAULT_TRACK, check_lateral_track, resolve_load_case
    from ..sensitivity import Study, VehicleOutputs, outputs_of
    from ..sensitivity.outputs import KINDS, SAFETY_QUANTITIES
    from ..vehicle.uncertain import uncertain_of
    from . import _checks

    kinds = _checks.names(args.outputs, "--outputs", KINDS, "outputs")
    loads = ("tare", "loaded") if args.load == "both" else (args.load,)
    directions = ("vertical", "lateral") if args.direction == "both" else (args.direction,)
    speeds = _checks.speeds(args.speeds)
    points = _checks.points(args.points)
    quantities = _checks.names(args.quantities, "--quantities", SAFETY_QUANTITIES, "quantities")
    _checks.positive(args.duration, "--duration", "s")
    if args.duration < 5.0:
        raise InputError(f"--duration {args.duration:g}: a time-domain output needs at least one "
                         "5 s ride-index block")
    track = args.track or DEFAULT_TRACK
    if "lateral" in directions and any(k in ("ride", "ride-td") for k in kinds):
        check_lateral_track(track)
    if args.friction is not None:
        from ..nonlinear.coach import check_friction

        check_friction(args.friction)
    for load in loads:
        resolve_load_case(args.vehicle, load)     # the loaded case exists
    parameters = uncertain_of(args.vehicle)
    if not parameters:
        raise InputError(f"{args.vehicle} has no [uncertain] table: name the uncertain values and "
                         "their distributions there (docs/uncertainty.md)")
    model = VehicleOutputs(args.vehicle, outputs_of(kinds, loads, directions, speeds, points,
                                                    quantities),
                           track=track, band=tuple(_checks.band(args.band) or DEFAULT_BAND),
                           duration=float(args.duration), friction=args.friction)
    return Study(model, parameters, method=method, samples=samples, seed=args.seed)


def run(args) -> int:
    from ..errors import InputError
    from ..run import duration_text
    from ..run.cluster import check_options, executor
    from ..sensitivity import check_size, run_study
    from ..sensitivity.analyse import widest_interval
    from ..sensitivity.design import sobol_samples_for
    from . import _checks
    from ._progress import Progress
    from ._table import check_csv_path, write_csv

    check_options(args.workers, args.scheduler)
    _checks.output_path(args.out, "--out")
    _checks.output_path(args.plot, "--plot")
    check_csv_path(args.csv)
    _checks.seed(args.seed)
    if args.resume and args.overwrite:
        raise InputError("--resume and --overwrite exclude each other: --resume continues the "
                         "study in the file, --overwrite replaces it")
    samples = args.samples if args.samples is not None else (
        DEFAULT_SAMPLES if args.method == "sobol" else 20)
    if args.target_width is not None:
        if args.method != "sobol":
            raise InputError("--target-width is for --method sobol (Morris screening ranks, its "
                             "intervals are not the goal)")
        if not 0.0 < args.target_width < 0.5:
            raise InputError(f"--target-width {args.target_width:g}: give a half-width of the "
                             "indices' 95 % intervals between 0 and 0.5 (e.g. 0.05)")
    study = build_study(args, args.method, samples)
    check_size(study)
    import os

    if os.path.lexists(args.out) and not (args.resume or args.overwrite):
        raise InputError(f"{args.out} exists; use --resume to continue the study in it or "
                         "--overwrite to replace it")
    if args.resume and os.path.lexists(args.out):
        from ..store.study import check_resume

        check_resume(args.out, study.key())   # refused before the estimate is printed
    print(f"ridesim sensitivity: {study.dimension} parameters, {len(study.model.names)} outputs, "
          f"{args.method} with {study.rows} samples, estimated {duration_text(study.seconds())} "
          "on one core", file=sys.stderr)
    overwrite, resume = args.overwrite, args.resume
    with executor(args.workers, args.scheduler) as ex:
        while True:
            with Progress("samples", "sensitivity") as progress:
                result = run_study(study, args.out, executor=ex, resume=resume,
                                   overwrite=overwrite, progress=progress)
            width = widest_interval(result.analysis)
            if args.target_width is None or width <= args.target_width \
                    or study.samples >= MAX_TARGET_SAMPLES:
                break
            n = min(MAX_TARGET_SAMPLES, max(2 * study.samples,
                                            sobol_samples_for(args.target_width, width, study.samples)))
            print(f"sensitivity: widest total-index interval +-{width:.3f} at N = {study.samples}; "
                  f"extending to N = {n}", file=sys.stderr)
            study = study.extended(n)
            check_size(study)
            overwrite, resume = False, True
    if args.target_width is not None and width > args.target_width:
        print(f"note: the widest interval is +-{width:.3f} at N = {study.samples}, the most "
              f"--target-width allows; it is not within +-{args.target_width:g}", file=sys.stderr)
    out = result.to_dict()
    if args.csv:
        write_csv(args.csv, csv_rows(out))
    if args.plot:
        from ..plotting import plot_sensitivity

        plot_sensitivity(out, result.outputs, path=args.plot)
    if args.json:
        print(json.dumps(_checks.nan_to_null(out), indent=2))
        return 0
    print(text_report(out))
    if args.plot:
        print(f"plot written to {args.plot}")
    return 0


def csv_rows(out: dict) -> list:
    rows = []
    for o in out["outputs"]:
        dist = o.get("distribution", {})
        q = dist.get("quantiles", {})
        common = dict(output=o["output"], unit=o["unit"], samples=o["samples"],
                      mean=dist.get("mean"), sd=dist.get("sd"), q025=q.get("0.025"),
                      q50=q.get("0.5"), q975=q.get("0.975"),
                      undefined=o.get("undefined", {}).get("count", 0),
                      censored=o.get("censored", {}).get("count", 0))
        for i in o["indices"] or [{}]:
            rows.append({**common, "parameter": i.get("parameter"),
                         **{k: i.get(k) for k in ("S1", "S1_conf", "ST", "ST_conf", "mu_star",
                                                  "mu_star_conf", "sigma")}})
    return rows


def text_report(out: dict) -> str:
    """The analysis as text: per output its distribution and the parameters by influence."""
    from ..sensitivity.analyse import ranking

    lines = [f"{out['vehicle']}: {out['method']} over {len(out['parameters'])} parameters, "
             f"{out['rows']} samples (N = {out['samples']}), 95 % bootstrap intervals"]
    for p in out["parameters"]:
        lines.append(f"  {p['key']}: {p['given']} [{p['unit']}] (the file's {p['nominal']:.4g}; "
                     f"{p['source']})")
    for o in out["outputs"]:
        d = o.get("distribution")
        head = f"\n{o['output']}"
        if d:
            q = d["quantiles"]
            head += (f": mean {d['mean']:.4g} {o['unit']}, sd {d['sd']:.3g}, 95 % of samples "
                     f"{q['0.025']:.4g}-{q['0.975']:.4g}")
        lines.append(head)
        if o.get("censored"):
            c = o["censored"]
            lines.append(f"  censored in {c['count']} of {o['samples']} samples: {c['reason']}; the "
                         "indices are the censored output's")
        if o.get("undefined"):
            u = o["undefined"]
            lines.append(f"  no indices: {u['count']} of {o['samples']} samples undefined ({u['reason']})")
            continue
        by = {i["parameter"]: i for i in o["indices"]}
        for key in ranking(o):
            i = by[key]
            if "ST" in i:
                lines.append(f"  {key:<48} S1 {i['S1']:6.3f} +-{i['S1_conf']:.3f}   "
                             f"ST {i['ST']:6.3f} +-{i['ST_conf']:.3f}")
            else:
                lines.append(f"  {key:<48} mu* {i['mu_star']:.4g} +-{i['mu_star_conf']:.3g}   "
                             f"sigma {i['sigma']:.4g}")
        if any(i.get("constant") for i in o["indices"]):
            lines.append("  the output does not vary over the samples: every index is zero")
    return "\n".join(lines)

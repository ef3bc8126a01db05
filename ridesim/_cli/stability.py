"""``ridesim stability``: lateral eigenvalues against speed and the linear critical speed."""

from __future__ import annotations

import json

DEFAULT_SPEEDS = "20:500:20"
DEFAULT_CONICITIES = "0.05,0.1,0.2,0.3"
#: Bounds that keep a scan to seconds: each speed is one 34 x 34 eigen-solution per conicity and
#: load, and the refinement adds about 15 per conicity.
MAX_SPEEDS, MAX_CONICITIES, MAX_KMH = 1000, 20, 1500.0

#: One line for `ridesim --help`.
HELP = 'lateral stability: eigenvalues against speed, hunting critical speed'


def register(sub):
    from . import _checks

    p = sub.add_parser(
        "stability", help=HELP,
        description="Eigenvalues of the lateral model against speed (modes labelled), the damping "
                    "of the least-damped mode, and the linear critical speed (where that damping "
                    "crosses zero) for each equivalent conicity, against the trial speeds "
                    "110-180 km/h and 10 % above.")
    p.add_argument("--vehicle", default="lhb-tare", metavar="NAME|FILE",
                   help="preset or TOML file with [lateral] tables (default lhb-tare)")
    p.add_argument("--load", choices=("tare", "loaded", "both"), default="tare",
                   help="load case(s) (default tare)")
    p.add_argument("--speeds", default=DEFAULT_SPEEDS,
                   help=f"km/h: START:STOP:STEP or a list, the speeds scanned (default {DEFAULT_SPEEDS})")
    p.add_argument("--conicity", default=DEFAULT_CONICITIES,
                   help=f"equivalent conicities, comma separated (default {DEFAULT_CONICITIES})")
    _checks.profile_options(p)
    p.add_argument("--nonlinear", action="store_true",
                   help="the nonlinear coach instead (ridesim.nonlinear.bifurcation): the bifurcation "
                        "diagram by continuation (a 6 mm alignment pulse at the top speed, each "
                        "lower speed continued from the last one's final state, the fold refined; a "
                        "0.5 mm pulse at each speed stepping up), the nonlinear critical speed (the "
                        "fold) beside the linear one at the contact's equivalent conicity, and EN "
                        "14363's running-stability assessment of each run; the contact is the "
                        "profiles of --wheel/--rail/--inclination/--gauge/--flange-back (the others "
                        "from the vehicle file), a table of --contact-table FILE, the equivalent "
                        "cone of --conicity L (one value), or else the file's [lateral.contact] (its "
                        "profiles or table, or the cone of its given conicity); "
                        "--speeds defaults to a grid from 40 km/h to 1.25 times the larger linear "
                        "critical speed (pure or Maxwell yaw dampers)")
    p.add_argument("--friction", type=float, metavar="MU",
                   help="wheel-rail friction coefficient of --nonlinear, > 0 and <= 2 (default 0.3)")
    p.add_argument("--plot", metavar="FILE.png", help="root locus, damping against speed, critical "
                                                      "speed against conicity (with --nonlinear: the "
                                                      "bifurcation diagram)")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.add_argument("--csv", metavar="FILE.csv",
                   help="write the rows of --json as CSV, one per critical speed, least-damped "
                        "mode and mode (column table says which; with --uncertainty, rows of "
                        "table uncertainty, their columns in docs/uncertainty.md)")
    from ._uncertainty import add_option

    add_option(p, "the linear critical speed (with --nonlinear: the nonlinear one too, about 2 s "
                  "a sample)")
    p.set_defaults(func=run)


def _conicities(text: str) -> list[float]:
    from ..errors import InputError

    try:
        out = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise InputError(f"--conicity {text!r}: give a comma list of numbers, e.g. 0.05,0.1") from None
    if not out:
        raise InputError(f"--conicity {text!r} gives no conicity")
    if len(out) > MAX_CONICITIES:
        raise InputError(f"--conicity gives {len(out)} values; at most {MAX_CONICITIES}")
    bad = [c for c in out if not 0.0 < c <= 1.0]
    if bad:
        raise InputError(f"--conicity {bad[0]:g}: an equivalent conicity must be > 0 and <= 1")
    return out


def run(args) -> int:
    import numpy as np

    from ..errors import InputError
    from ..lateral import require_lateral
    from ..run import resolve_load_case
    from ..lateral.stability import critical_speed, operating_limit_kmh, root_locus, with_conicity
    from ..vehicle import load_vehicle
    from ._checks import output_path, profile_overrides
    from ._checks import speeds as _speeds

    from ._progress import Progress
    from ._table import check_csv_path, write_csv

    if args.nonlinear:
        from . import stability_nonlinear

        return stability_nonlinear.run(args)
    if args.friction is not None:
        raise InputError(f"--friction {args.friction:g}: the friction enters only the nonlinear "
                         "coach; add --nonlinear")
    if args.normal_contact is not None:
        raise InputError(f"--normal-contact {args.normal_contact}: the normal contact model is the "
                         "nonlinear coach's; add --nonlinear")
    output_path(args.plot, "--plot")
    check_csv_path(args.csv)
    speeds_kmh = sorted(set(_speeds(args.speeds)))
    if len(speeds_kmh) < 2:
        raise InputError("--speeds: give at least two speeds to scan")
    if len(speeds_kmh) > MAX_SPEEDS or speeds_kmh[-1] > MAX_KMH:
        raise InputError(f"--speeds {args.speeds!r} gives {len(speeds_kmh)} speeds up to "
                         f"{speeds_kmh[-1]:g} km/h; allowed at most {MAX_SPEEDS} speeds up to "
                         f"{MAX_KMH:g} km/h")
    loads = ("tare", "loaded") if args.load == "both" else (args.load,)
    vehicles = [(load, load_vehicle(resolve_load_case(args.vehicle, load))) for load in loads]
    for _, v in vehicles:
        require_lateral(v)
    profiles = profile_overrides(args)
    explicit = any(a == "--conicity" or a.startswith("--conicity=") for a in getattr(args, "_argv", []))
    if "table" in profiles and explicit:
        raise InputError(f"--contact-table {args.contact_table} and --conicity exclude each other: "
                         "the table gives its own equivalent conicity")
    if profiles:
        from ..contact.linearise import with_profiles

        vehicles = [(load, with_profiles(v, **profiles)) for load, v in vehicles]
        # the conicity the profiles (or the table) give, unless --conicity was given explicitly
        conicities = (_conicities(args.conicity) if explicit
                      else [vehicles[0][1].lateral.contact.conicity])
    else:
        conicities = _conicities(args.conicity)
    from . import _uncertainty

    plan = _uncertainty.for_stability(args, loads, False, profiles, explicit)
    _uncertainty.announce(plan)
    v_ms = np.asarray(speeds_kmh) / 3.6
    step = float(np.min(np.diff(v_ms)))
    results = []
    total = len(vehicles) * (len(conicities) + 1)   # each critical speed, each root locus
    with Progress("steps", "stability") as progress:
        progress(0, total)
        for i, (load, v) in enumerate(vehicles):
            crit = []
            for k, c in enumerate(conicities):
                crit.append(critical_speed(v, with_conicity(v, c), v_min=float(v_ms[0]),
                                           v_max=float(v_ms[-1]), step=step))
                progress(i * (len(conicities) + 1) + k + 1, total)
            locus = root_locus(v, v_ms)
            progress((i + 1) * (len(conicities) + 1), total)
            results.append({"load": load, "vehicle": v, "critical": crit, "locus": locus})
    spread = _uncertainty.with_nominal(plan, _uncertainty.run(plan),
                                       _uncertainty.stability_linear_nominal(plan, results))
    if args.plot:
        from ..plotting import plot_stability

        plot_stability(results, speeds_kmh, path=args.plot)
    if args.csv:
        rows, columns = csv_rows([_as_json(r) for r in results]), CSV_COLUMNS
        if spread is not None:
            rows += _uncertainty.csv_rows(spread, table="uncertainty",
                                          vehicle=vehicles[0][1].name)
            columns += _uncertainty.CSV_COLUMNS
        write_csv(args.csv, rows, columns)
    if args.json:
        out = [_as_json(r) for r in results]
        if spread is not None:   # a list has no keys: the results under "results"
            from ._checks import nan_to_null

            out = {"results": out, "uncertainty": nan_to_null(spread)}
        print(json.dumps(out, indent=2))
        return 0
    limit = operating_limit_kmh()
    for r in results:
        print(_report(r, limit))
    if spread is not None:
        print()
        print(_uncertainty.section(spread))
    if args.plot:
        print(f"plot written to {args.plot}")
    return 0


def _as_json(r) -> dict:
    locus = r["locus"]
    return {
        "load": r["load"], "vehicle": r["vehicle"].name, "conicity_of_vehicle": locus.conicity,
        "contact": {k: v for k, v in r["vehicle"].lateral.contact.__dict__.items()},
        "critical": [c.to_dict() for c in r["critical"]],
        "least_damped": [{"speed_kmh": float(V * 3.6), "frequency_hz": m.frequency,
                          "damping_ratio": m.damping_ratio, "mode": m.label}
                         for V, m in zip(locus.speeds, locus.least_damped)],
        "modes": [[{"speed_kmh": float(V * 3.6), "frequency_hz": m.frequency,
                    "damping_ratio": m.damping_ratio, "mode": m.label} for m in ms]
                  for V, ms in zip(locus.speeds, locus.modes)],
    }


#: Columns of ``--csv``: ``table`` is "critical" (a critical speed per conicity), "least_damped"
#: (the least-damped mode at each speed) or "mode" (every oscillatory mode at each speed).
CSV_COLUMNS = ("table", "load", "vehicle", "conicity", "speed_kmh", "critical_speed_kmh",
               "critical_speed_ms", "frequency_hz", "damping_ratio", "mode", "scanned_ms", "note")


def csv_rows(results: list) -> list:
    """The ``--json`` results as flat rows (the columns of :data:`CSV_COLUMNS`)."""
    rows = []
    for r in results:
        base = {"load": r["load"], "vehicle": r["vehicle"]}
        rows += [{"table": "critical", **base, **c} for c in r["critical"]]
        rows += [{"table": "least_damped", **base, "conicity": r["conicity_of_vehicle"], **m}
                 for m in r["least_damped"]]
        rows += [{"table": "mode", **base, "conicity": r["conicity_of_vehicle"], **m}
                 for ms in r["modes"] for m in ms]
    return rows


def _report(r, limit: float) -> str:
    v, locus = r["vehicle"], r["locus"]
    ct = v.lateral.contact
    where = "in the file" if ct.source == "given" else f"from {ct.source}"
    lines = [f"Vehicle: {v.name} ({v.origin}), load {r['load']}: lateral model, "
             f"{locus.n_dof} DOF, linear contact (lambda_e = {locus.conicity:.4g} {where})",
             "",
             f"Linear critical speed (operating range 110-180 km/h, trials to {limit:.0f} km/h):",
             f"  {'conicity':>8}  {'V_crit [km/h]':>13}  {'[m/s]':>7}  {'f [Hz]':>6}  mode / verdict"]
    for c in r["critical"]:
        if c.speed is None:
            lines.append(f"  {c.conicity:8.3f}  {'-':>13}  {'-':>7}  {'-':>6}  {c.note}")
            continue
        verdict = ("WITHIN the trial speeds" if c.speed_kmh <= limit else
                   f"{100 * (c.speed_kmh / limit - 1):.0f} % above {limit:.0f} km/h")
        note = f"; {c.note}" if c.note else ""
        lines.append(f"  {c.conicity:8.3f}  {c.speed_kmh:13.1f}  {c.speed:7.2f}  {c.frequency:6.2f}  "
                     f"{c.label}: {verdict}{note}")
    lines += ["", f"Least-damped mode against speed (lambda_e = {locus.conicity:g}):",
              f"  {'V [km/h]':>8}  {'f [Hz]':>6}  {'zeta':>7}  mode"]
    for V, m in zip(locus.speeds, locus.least_damped):
        lines.append(f"  {V * 3.6:8.0f}  {m.frequency:6.2f}  {m.damping_ratio:7.4f}  {m.label}")
    return "\n".join(lines)

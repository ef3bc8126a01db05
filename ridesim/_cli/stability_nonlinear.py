"""``ridesim stability --nonlinear``: the bifurcation diagram and the nonlinear critical speed
(:mod:`ridesim.nonlinear.bifurcation`) beside the linear one."""

from __future__ import annotations

import json
import math

#: Speeds of the default grid [km/h]: from LOWEST up in about COUNT steps of a multiple of 10 to
#: 1.25 times the larger linear critical speed (or DEFAULT_TOP when the linear model is stable).
LOWEST, COUNT, DEFAULT_TOP, MAX_KMH, MAX_SPEEDS = 40.0, 12, 400.0, 600.0, 40

#: Columns of ``--csv``: one row per run.
CSV_COLUMNS = ("branch", "vehicle", "load", "contact_source", "equivalent_conicity", "friction",
               "speed_kmh", "start", "disturbance_mm", "duration_s", "wheelset", "amplitude_mm",
               "cycle_amplitude_mm", "decay_rate_per_s", "frequency_hz", "outcome", "hunting",
               "stability_frequency_hz", "sum_y_rms_max_kn", "sum_y_rms_limit_kn",
               "frame_acc_rms_max_m_s2", "frame_acc_rms_limit_m_s2", "window_covered", "stable",
               "nonlinear_critical_speed_kmh", "small_disturbance_onset_kmh", "critical_speed_kmh",
               "critical_speed_maxwell_dampers_kmh")


#: JSON keys renamed in the CSV to carry their unit (the JSON keeps its keys: docs/nonlinear-model.md
#: documents them, with the unit beside; a CSV column has only its name).
CSV_NAMES = {"frame_acc_rms_max": "frame_acc_rms_max_m_s2",
             "frame_acc_rms_limit": "frame_acc_rms_limit_m_s2"}


def _given(args, option: str) -> bool:
    return any(a == option or a.startswith(option + "=") for a in getattr(args, "_argv", []))


def _conicity(text: str) -> float:
    from ..errors import InputError

    try:
        c = float(text)
    except ValueError:
        raise InputError(f"--conicity {text!r}: with --nonlinear give one equivalent conicity, "
                         "e.g. 0.1") from None
    if not (math.isfinite(c) and 0.0 < c <= 1.0):
        raise InputError(f"--conicity {text!r}: an equivalent conicity must be > 0 and <= 1")
    return c


def default_speeds(vehicle, contact, table) -> list[float]:
    """The default grid [km/h] (see :data:`LOWEST`)."""
    from ..nonlinear.bifurcation import maxwell_critical_speed
    from ..lateral.stability import critical_speed

    top_ms = MAX_KMH / 3.6
    lin = critical_speed(vehicle, contact, v_min=5.0, v_max=top_ms, step=2.0).speed
    mx = maxwell_critical_speed(vehicle, contact, table, 5.0, top_ms, 2.0)
    known = [v * 3.6 for v in (lin, mx) if v is not None]
    top = min(MAX_KMH, 10.0 * math.ceil(1.25 * max(known) / 10.0)) if known else DEFAULT_TOP
    step = max(10.0, 10.0 * round((top - LOWEST) / COUNT / 10.0))
    n = int(math.ceil((top - LOWEST) / step - 1e-9))
    return sorted({min(LOWEST + k * step, top) for k in range(n + 1)})


def run(args) -> int:
    from ..errors import InputError
    from ..lateral import require_lateral
    from ..nonlinear.bifurcation import bifurcation
    from ..nonlinear.coach import DEFAULT_FRICTION, check_friction, nonlinear_contact
    from ..run import resolve_load_case
    from ..vehicle import load_vehicle
    from ._checks import output_path, profile_overrides
    from ._checks import speeds as _speeds
    from ._progress import Progress
    from ._table import check_csv_path, write_csv

    output_path(args.plot, "--plot")
    check_csv_path(args.csv)
    friction = DEFAULT_FRICTION if args.friction is None else check_friction(args.friction)
    if args.load == "both":
        raise InputError("--load both: --nonlinear takes one load case (tare or loaded)")
    profiles = profile_overrides(args)
    conicity = _conicity(args.conicity) if _given(args, "--conicity") else None
    if conicity is not None and "table" in profiles:
        raise InputError(f"--contact-table {args.contact_table} and --conicity exclude each other: "
                         "the table gives its own equivalent conicity")
    speeds_kmh = sorted(set(_speeds(args.speeds))) if _given(args, "--speeds") else None
    if speeds_kmh is not None and (len(speeds_kmh) < 2 or len(speeds_kmh) > MAX_SPEEDS
                                   or speeds_kmh[-1] > MAX_KMH):
        raise InputError(f"--speeds {args.speeds!r}: with --nonlinear give 2 to {MAX_SPEEDS} speeds "
                         f"up to {MAX_KMH:g} km/h (each is a run of 10-15 s on each branch)")
    vehicle = load_vehicle(resolve_load_case(args.vehicle, args.load))
    require_lateral(vehicle)
    contact, table = nonlinear_contact(vehicle, conicity=conicity, **profiles)
    from . import _uncertainty

    plan = _uncertainty.for_stability(args, (args.load,), True, profiles, conicity is not None)
    if speeds_kmh is None:
        speeds_kmh = default_speeds(vehicle, contact, table)
    _uncertainty.announce(plan)
    with Progress("runs", "stability --nonlinear") as progress:
        diagram = bifurcation(vehicle, [v / 3.6 for v in speeds_kmh], contact, table, friction,
                              progress=progress)
    out = {"vehicle": vehicle.name, "load": args.load, **diagram.to_dict()}
    spread = _uncertainty.with_nominal(plan, _uncertainty.run(plan), _uncertainty.stability_nominal(
        plan, out, vehicle.lateral.contact.conicity))
    if spread is not None:
        from ._checks import nan_to_null

        out["uncertainty"] = nan_to_null(spread)
    if args.plot:
        diagram.plot(args.plot, title=f"{vehicle.name} ({args.load}): {diagram.table_source}, "
                                      f"mu = {friction:g}")
    if args.csv:
        rows, columns = csv_rows(out), CSV_COLUMNS
        if spread is not None:
            rows += _uncertainty.csv_rows(spread, branch="uncertainty", vehicle=vehicle.name)
            columns += _uncertainty.CSV_COLUMNS
        write_csv(args.csv, rows, columns)
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    print(report(out))
    if spread is not None:
        print()
        print(_uncertainty.section(spread))
    if args.plot:
        print(f"plot written to {args.plot}")
    return 0


def csv_rows(out: dict) -> list:
    """One row per run of the ``--json`` result (the columns of :data:`CSV_COLUMNS`)."""
    base = {k: out[k] for k in ("vehicle", "load", "contact_source", "equivalent_conicity",
                                "friction", "nonlinear_critical_speed_kmh",
                                "small_disturbance_onset_kmh", "critical_speed_kmh",
                                "critical_speed_maxwell_dampers_kmh")}
    rows = []
    for branch, pts in out["branches"].items():
        for p in pts:
            en = {CSV_NAMES.get(k, k): v for k, v in p["en14363"].items()}
            rows.append({"branch": branch, **base, **{k: v for k, v in p.items() if k != "en14363"},
                         **en})
    return rows


def _num(v, fmt: str) -> str:
    width = "".join(c for c in fmt.split(".")[0] if c.isdigit())
    return format("-", f">{width or 1}") if v is None else format(v, fmt)


def report(out: dict) -> str:
    """The table for humans."""
    crit = out["nonlinear_critical_speed_kmh"]
    lines = [f"Vehicle: {out['vehicle']}, load {out['load']}: nonlinear lateral coach on "
             f"{out['contact_source']}, friction {out['friction']}",
             f"  equivalent conicity of the contact: {out['equivalent_conicity']:.4g}",
             f"  nonlinear critical speed (the fold: lowest speed a hunting cycle survives, by "
             f"continuation): {_num(crit, '.1f')} km/h" + (f" ({out['note']})" if out["note"] else
                                             f", bracket {out['nonlinear_bracket_kmh'][0]:.1f}-"
                                             f"{out['nonlinear_bracket_kmh'][1]:.1f} km/h"),
             f"  a small disturbance (0.5 mm) first hunts at: "
             f"{_num(out['small_disturbance_onset_kmh'], '.1f')} km/h",
             f"  linear critical speed at that conicity: {_num(out['critical_speed_kmh'], '.1f')} km/h"
             f" ({out['critical_mode'] or 'stable over the scan'})"]
    if out["critical_speed_maxwell_dampers_kmh"] is not None:
        lines.append(f"  linear, yaw dampers with their series stiffness: "
                     f"{out['critical_speed_maxwell_dampers_kmh']:.1f} km/h")
    head = (f"  {'V [km/h]':>8}  {'start':>5}  {'A [mm]':>7}  {'rate [1/s]':>11}  {'f [Hz]':>6}  "
            f"{'outcome':<14}  {'SumY rms/lim [kN]':>17}  {'acc rms/lim [m/s^2]':>19}  EN 14363")
    for branch, title in (("large_disturbance_down", "large disturbance, speed stepping down, each "
                           "speed continued from the last"),
                          ("small_disturbance_up", "small disturbance, speed stepping up"),
                          ("fold_refinement", "refining the fold, continued in halving steps")):
        pts = out["branches"][branch]
        if not pts:
            continue
        lines += ["", f"Bifurcation branch: {title}", head]
        for p in pts:
            s = p["en14363"]
            en = ("-" if not s else f"{_num(s['sum_y_rms_max_kn'], '.1f')}/{s['sum_y_rms_limit_kn']:.1f}")
            acc = ("-" if not s else f"{s['frame_acc_rms_max']:.2f}/{s['frame_acc_rms_limit']:.2f}")
            verdict = "-" if not s else ("stable" if s["stable"] else "UNSTABLE")
            start = f"{p['disturbance_mm']:5.1f}" if p["start"] == "pulse" else f"{'cont.':>5}"
            lines.append(f"  {p['speed_kmh']:8.1f}  {start}  "
                         f"{_num(p['amplitude_mm'], '7.3f')}  {_num(p['decay_rate_per_s'], '11.4f')}  "
                         f"{_num(p['frequency_hz'], '6.2f')}  {p['outcome']:<14}  {en:>17}  "
                         f"{acc:>19}  {verdict}")
    return "\n".join(lines)

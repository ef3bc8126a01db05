"""``--uncertainty N`` of ``ridesim simulate`` and ``ridesim stability``: the spread of the
command's own outputs over the vehicle file's ``[uncertain]`` table (docs/uncertainty.md).

A command that takes the option builds a :class:`Plan` with its other checks (:func:`plan`: the
file has an ``[uncertain]`` table, N is a power of 2 >= :data:`MIN_SAMPLES`, the study fits this
machine), before anything is computed or written; once the command's own work is done,
:func:`run` runs the study (``method="uncertainty"``: N scrambled Sobol' points, seed
:data:`SEED`, no file) through :func:`ridesim.sensitivity.run_study`, on the command's executor
if it has one, and returns the :meth:`~ridesim.sensitivity.StudyResult.to_dict` of the study
(the ``"uncertainty"`` key of ``--json``) with, per output, its ``nominal`` value: the
command's own where it has one (``nominal_from`` "command"), else the evaluator's at the file's
values ("file"). :func:`section` prints it, :func:`csv_rows` gives its ``--csv`` rows
(:data:`CSV_COLUMNS`).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass

from ..errors import InputError

#: Fewest samples of --uncertainty (a power of 2; fewer would make the 2.5-97.5 % range the
#: samples' extremes and little else).
MIN_SAMPLES = 8
#: The sampler's seed (scrambled Sobol' points): the same N gives the same samples each time.
SEED = 1
#: Columns of an uncertainty row of ``--csv`` (after the command's own columns): the output, its
#: unit, the nominal value and where it comes from, the median and the 2.5 / 97.5 % quantiles of
#: the defined samples, their mean and standard deviation, the samples and how many of them are
#: undefined (NaN: unstable, or no critical speed within the scan) or censored (a value taken at
#: the end of its scan, where the analysis marks it so), each with the reason.
CSV_COLUMNS = ("output", "unit", "nominal", "nominal_from", "median", "q025", "q975", "mean", "sd",
               "samples", "undefined", "undefined_reason", "censored", "censored_reason")


def add_option(parser, what: str):
    """The ``--uncertainty N`` option, ``what`` naming the outputs it spreads."""
    parser.add_argument(
        "--uncertainty", type=int, metavar="N",
        help=f"also the spread of {what} over the vehicle file's [uncertain] table: N samples (a "
             f"power of 2, >= {MIN_SAMPLES}) of its parameters, each output's nominal value, "
             "median and 2.5-97.5 %% interval after the table (--json: key \"uncertainty\"; "
             "docs/uncertainty.md)")


@dataclass(frozen=True)
class Plan:
    """A checked --uncertainty study of a command (module docstring)."""

    command: str
    study: object
    notes: tuple = ()


def check_samples(n) -> int:
    """N of --uncertainty: a whole power of 2, at least :data:`MIN_SAMPLES`."""
    if isinstance(n, bool) or not isinstance(n, int) or n < MIN_SAMPLES or n & (n - 1):
        near = 1 << max(3, int(n).bit_length() - 1) if isinstance(n, int) and n > 0 else MIN_SAMPLES
        raise InputError(f"--uncertainty {n}: give a power of 2 of at least {MIN_SAMPLES} samples "
                         f"(a Sobol' design), e.g. {near} or {2 * near}")
    return n


def refuse_contact_overrides(contact: dict):
    """One error when profile or table options replace the file's contact: the samples vary the
    file's own values, [lateral.contact] included."""
    given = sorted(k for k in contact if k not in ("normal",) and not k.startswith("table_"))
    if given:
        option = "contact-table" if given[0] == "table" else given[0].replace("_", "-")
        raise InputError(f"--uncertainty with --{option}: the samples vary the vehicle file's own "
                         "values, its [lateral.contact] included, and this contact is not the "
                         f"file's; leave --{option} out or write the contact into the vehicle file")


def plan(command: str, vehicle, n, outputs, notes=(), **model) -> Plan | None:
    """The study of ``--uncertainty n`` (None when not given), every value checked and nothing
    computed: ``outputs`` (:func:`ridesim.sensitivity.outputs_of`) of ``vehicle``; ``model``:
    :class:`~ridesim.sensitivity.VehicleOutputs`' other fields (track, band, friction)."""
    if n is None:
        return None
    from ..sensitivity import Study, VehicleOutputs, check_size
    from ..vehicle.uncertain import uncertain_of

    check_samples(n)
    parameters = uncertain_of(vehicle)
    if not parameters:
        raise InputError(f"--uncertainty {n}: {vehicle} has no [uncertain] table; name the "
                         "uncertain values and their distributions there (docs/uncertainty.md)")
    study = Study(VehicleOutputs(str(vehicle), tuple(outputs), **model), parameters,
                  method="uncertainty", samples=n, seed=SEED)
    check_size(study)
    return Plan(command, study, tuple(notes))


def announce(p: Plan | None):
    """The study's size and estimated time on stderr, once every check has passed."""
    if p is None:
        return
    from ..run import duration_text

    s = p.study
    print(f"ridesim {p.command}: --uncertainty {s.samples}: {s.samples} samples of "
          f"{len(s.model.names)} outputs over {s.dimension} parameters, estimated "
          f"{duration_text(s.seconds())} on one core", file=sys.stderr)


def run(p: Plan | None, executor=None) -> dict | None:
    """Run the study of ``p`` (here, or on ``executor``); its dict (module docstring) without
    the nominal values (:func:`with_nominal` adds them)."""
    if p is None:
        return None
    from ..sensitivity import run_study
    from ._progress import Progress

    with Progress("samples", f"{p.command} --uncertainty") as progress:
        result = run_study(p.study, path=None, executor=executor, progress=progress)
    out = result.to_dict()
    out["outputs"] = [{**row, "kind": o.kind, "load": o.load, "direction": o.direction,
                       "speed_kmh": o.speed_kmh, "point": o.point}
                      for o, row in zip(p.study.model.outputs, out["outputs"])]
    out["notes"] = list(p.notes)
    return out


def with_nominal(p: Plan | None, u: dict | None, nominal=None) -> dict | None:
    """``u`` with each output's ``nominal`` and ``nominal_from``: ``nominal`` (output name -> the
    command's own value) where it gives a finite one, else the evaluator's at the file's values
    (one more sample, computed here)."""
    if p is None or u is None:
        return u
    import numpy as np

    model = p.study.model
    own = {k: float(v) for k, v in (nominal or {}).items() if v is not None and math.isfinite(v)}
    file_values = None
    if any(name not in own for name in model.names):
        file_values = model.evaluate([{}])[0][0]   # the file's own values, no sample
    rows = []
    for j, row in enumerate(u["outputs"]):
        if row["output"] in own:
            value, source = own[row["output"]], "command"
        else:
            v = float(file_values[j])
            value, source = (v if np.isfinite(v) else None), "file"
        rows.append({**row, "nominal": value, "nominal_from": source})
    return {**u, "outputs": rows}


def _num(v, unit: str) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return f"{v:.1f}" if unit == "km/h" else f"{v:.3f}"


def section(u: dict) -> str:
    """The printed section: the parameters, then per output its nominal value, median and
    2.5-97.5 % interval."""
    lines = [f"uncertainty over the [uncertain] table ({u['samples']} samples)"]
    for p in u["parameters"]:
        lines.append(f"  {p['key']}: {p['given']} [{p['unit']}] (the file's {p['nominal']:.4g}; "
                     f"{p['source']})")
    width = max(len(o["output"]) for o in u["outputs"])
    lines.append(f"  {'output':<{width}}  {'unit':<4}  {'nominal':>8}  {'median':>8}  "
                 f"{'2.5 %':>8}  {'97.5 %':>8}")
    for o in u["outputs"]:
        q = (o.get("distribution") or {}).get("quantiles", {})
        mark = "" if o["nominal_from"] == "command" else "*"
        lines.append(f"  {o['output']:<{width}}  {o['unit']:<4}  "
                     f"{_num(o['nominal'], o['unit']) + mark:>8}  {_num(q.get('0.5'), o['unit']):>8}  "
                     f"{_num(q.get('0.025'), o['unit']):>8}  {_num(q.get('0.975'), o['unit']):>8}")
        if o.get("undefined"):
            lines.append(f"    {o['undefined']['count']} of {o['samples']} samples undefined "
                         f"({o['undefined']['reason']}): the quantiles are of the others")
        if o.get("censored"):   # a value taken at the end of its scan (the analysis says so)
            lines.append(f"    {o['censored']['count']} of {o['samples']} samples censored "
                         f"({o['censored']['reason']}): the quantiles include them as taken")
    if any(o["nominal_from"] == "file" for o in u["outputs"]):
        lines.append("  *: the nominal is the output at the file's own values (the command "
                     "itself gives no such value)")
    lines.append(f"  2.5 %, 97.5 %: quantiles of the samples' values (scrambled Sobol' points, "
                 f"seed {u['seed']})")
    lines += [f"  note: {n}" for n in u.get("notes", [])]
    return "\n".join(lines)


def csv_rows(u: dict, **common) -> list:
    """One row per output (:data:`CSV_COLUMNS`), each with the ``common`` cells (the command's
    own columns that say what the row is, e.g. ``table="uncertainty"``)."""
    rows = []
    for o in u["outputs"]:
        d = o.get("distribution") or {}
        q = d.get("quantiles", {})
        und, cen = o.get("undefined") or {}, o.get("censored") or {}
        rows.append({**common, "load": o["load"], "output": o["output"], "unit": o["unit"],
                     "nominal": o["nominal"], "nominal_from": o["nominal_from"],
                     "median": q.get("0.5"), "q025": q.get("0.025"), "q975": q.get("0.975"),
                     "mean": d.get("mean"), "sd": d.get("sd"), "samples": o["samples"],
                     "undefined": und.get("count", 0), "undefined_reason": und.get("reason", ""),
                     "censored": cen.get("count", 0), "censored_reason": cen.get("reason", "")})
    return rows


def for_simulate(args, loads, directions, speeds, points, track, band, contact, alignment):
    """The Plan of ``ridesim simulate --uncertainty N``: the exact FD ride index (kind "ride") at
    the sweep's speeds, points, loads and directions, on the linear coach."""
    if args.uncertainty is None:
        return None
    from ..sensitivity import outputs_of

    n = check_samples(args.uncertainty)
    why = {"--profile": args.profile is not None, "--alignment": args.alignment is not None,
           "--radius": args.radius is not None}
    given = [k for k, v in why.items() if v]
    if given:
        raise InputError(f"--uncertainty {n} with {given[0]}: the interval is of the exact "
                         "frequency-domain ride index on straight track, which needs a spectrum "
                         "(--track) and no curve")
    if args.equipment is not None:
        raise InputError(f"--uncertainty {n} with --equipment {args.equipment}: the samples are "
                         "of the vehicle file's own mounting; leave --equipment out or write the "
                         "mounting into the vehicle file")
    refuse_contact_overrides(dict(contact))
    notes = []
    if args.contact == "nonlinear" and "lateral" in directions:
        notes.append("--contact nonlinear: the lateral interval is the linear coach's exact "
                     "frequency-domain ride index (the file's equivalent conicity, varied where "
                     "[uncertain] varies it), not the nonlinear runs' Wz: the nonlinear coach "
                     "has no frequency-domain value")
    return plan("simulate", args.vehicle, n, outputs_of(("ride",), loads, directions, speeds, points),
                notes, track=track, band=tuple(band))


def simulate_nominal(table) -> dict:
    """Output name -> the sweep's own exact FD ride index (its table's Wz FD, where it has one)."""
    from ..sensitivity import Output

    return {Output("ride", r["load"], r["direction"], float(r["speed_kmh"]), str(r["position"])).name():
            r["ride_index_fd"] for r in table}


def for_stability(args, loads, nonlinear: bool, contact: dict, conicity_given: bool):
    """The Plan of ``ridesim stability --uncertainty N``: the linear critical speed per load (kind
    "critical-speed") on the file's contact, and with --nonlinear the nonlinear critical speed
    (kind "nonlinear-critical-speed", about 2 s a sample)."""
    if args.uncertainty is None:
        return None
    from ..sensitivity import outputs_of

    n = check_samples(args.uncertainty)
    refuse_contact_overrides(contact)
    notes = ["the critical speeds are on the vehicle file's own contact (its [lateral.contact], "
             "varied where [uncertain] varies it)"]
    if nonlinear:
        if conicity_given:
            raise InputError(f"--uncertainty {n} with --conicity: the samples vary the vehicle "
                             "file's own contact; leave --conicity out or write the conicity into "
                             "the vehicle file")
        kinds = ("critical-speed", "nonlinear-critical-speed")
        notes.append("the nonlinear critical speed of each sample is the fold of its "
                     "bifurcation diagram on a grid of 100-600 km/h (down-branch only); the "
                     "command's own diagram, on its --speeds, gives the nominal")
    else:
        kinds = ("critical-speed",)
        if conicity_given:
            notes.append("--conicity sets the command's own scan only")
    return plan("stability", args.vehicle, n, outputs_of(kinds, loads), notes,
                friction=args.friction if nonlinear else None)


def stability_nominal(p: Plan | None, out: dict, conicity: float) -> dict:
    """Output name -> ``stability --nonlinear``'s own critical speeds (``out``: its --json): the
    nonlinear one, and the linear one where its contact's equivalent conicity is the vehicle's
    linear ``conicity`` (else the file's values give it: the samples' linear model is that)."""
    if p is None:
        return {}
    from ..sensitivity import Output

    load = out["load"]
    own = {Output("nonlinear-critical-speed", load).name(): out["nonlinear_critical_speed_kmh"]}
    if math.isclose(out["equivalent_conicity"], conicity, rel_tol=1e-9):
        own[Output("critical-speed", load).name()] = out["critical_speed_kmh"]
    return own


def stability_linear_nominal(p: Plan | None, results) -> dict:
    """Output name -> ``stability``'s own linear critical speed of each load at the vehicle
    file's conicity, where --conicity scans it (``results``: the command's, each with its
    ``load``, ``vehicle`` and ``critical`` speeds)."""
    if p is None:
        return {}
    from ..sensitivity import Output

    own = {}
    for r in results:
        at = r["vehicle"].lateral.contact.conicity
        for c in r["critical"]:
            if math.isclose(c.conicity, at, rel_tol=1e-12) and c.speed is not None:
                own[Output("critical-speed", r["load"]).name()] = c.speed_kmh
    return own

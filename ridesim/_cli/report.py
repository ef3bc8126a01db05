"""``ridesim report RESULTS.h5 --out REPORT.html``: a self-contained HTML trial report."""

from __future__ import annotations

#: One line for `ridesim --help`.
HELP = 'self-contained HTML trial report of a result file (tables, verdicts, figures)'


def register(sub):
    p = sub.add_parser(
        "report", help=HELP,
        description="Write one HTML file, readable offline and printable, with the vehicle and "
                    "load cases, the track, the software version and command lines, the ride "
                    "index tables with their verdicts and frequency-domain values, ride index "
                    "against speed, measured against simulated (--trials), the acceleration PSDs, "
                    "the lateral stability summary (--stability) and the studies of `ridesim "
                    "sensitivity` (--sensitivity).")
    p.add_argument("file", metavar="RESULTS.h5", help="result file of `ridesim simulate`")
    p.add_argument("--trials", metavar="TRIALS.csv", help="measured ride indices (validation/trial-data.md)")
    p.add_argument("--stability", action="store_true",
                   help="add the critical speeds and the least damping of the file's vehicles")
    p.add_argument("--conicity", default="0.05,0.1,0.2,0.3",
                   help="equivalent conicities of --stability, comma separated (default 0.05,0.1,0.2,0.3)")
    p.add_argument("--criteria", default="rdso,lhb,en12299",
                   help="verdict scales, comma separated, from rdso, lhb, en12299 (default all three)")
    p.add_argument("--sensitivity", action="extend", nargs="+", default=[], metavar="STUDY.h5",
                   help="add a section per study file of `ridesim sensitivity` (complete): its "
                        "parameters, each output's distribution and indices, its figure")
    p.add_argument("--out", required=True, metavar="REPORT.html", help="the report file")
    p.add_argument("--overwrite", action="store_true", help="replace an existing --out file")
    p.set_defaults(func=run)


def run(args) -> int:
    import os
    import sys
    import tempfile

    from ..errors import InputError
    from ..report import check, collect
    from ..report.sections import render
    from . import _checks
    from ._progress import Progress

    if not str(args.out).lower().endswith((".html", ".htm")):
        raise InputError(f"--out {args.out!r}: the report file must end in .html")
    _checks.output_path(args.out, "--out")
    if os.path.exists(args.out) and not args.overwrite:
        raise InputError(f"--out {args.out} exists; give --overwrite to replace it")
    criteria = _checks.names(args.criteria, "--criteria", ("rdso", "lhb", "en12299"), "scales")
    try:
        conicities = [float(c) for c in args.conicity.split(",")]
    except ValueError:
        raise InputError(f"--conicity {args.conicity!r}: give a comma list of numbers, e.g. 0.05,0.1") from None
    inputs = check(args.file, trials=args.trials, stability=args.stability, criteria=criteria,
                   conicities=conicities, sensitivity=args.sensitivity)
    for note in inputs["trial_notes"]:   # as `ridesim compare` says it; the report shows them too
        print(f"ridesim report: note: {note} in {args.file}", file=sys.stderr)
    with Progress("steps", "report") as progress:
        text = render(collect(inputs, progress))   # = ridesim.report.build_report
    folder = os.path.dirname(os.path.abspath(args.out))
    fd, tmp = tempfile.mkstemp(prefix=".ridesim-report-", suffix=".part", dir=folder)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, args.out)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    print(f"report written to {args.out} ({os.path.getsize(args.out) / 1e3:.0f} kB)", file=sys.stderr)
    return 0


def _umask() -> int:
    """The process's umask (a new file gets the permissions any other file would)."""
    import os

    mask = os.umask(0)
    os.umask(mask)
    return mask

"""``ridesim modes-import``: car-body modes from an ANSYS result or a UFF file, as a neutral TOML file."""

from __future__ import annotations

SOURCES = {".rst": "ANSYS result", ".uff": "UFF", ".unv": "UFF", ".toml": "neutral modes file"}

#: One line for `ridesim --help`.
HELP = "convert FE or modal-test car-body modes into a neutral modes file"


def register(sub):
    from ..body_modes.select import LENGTH_UNITS, MASS_UNITS, MIN_FREQUENCY

    p = sub.add_parser(
        "modes-import", help=HELP,
        description="Read the elastic modes of a car body from an ANSYS modal result (.rst) or a "
                    "Universal File Format file (.uff/.unv, dataset 55 with nodes in 15 or 2411), "
                    "sample them at the floor nodes chosen, and write the neutral TOML file that "
                    "[car_body] modes = \"FILE\" of a vehicle file reads (docs/body-modes.md). "
                    "A .toml source is checked and written again. Reading .rst and .uff needs the "
                    "optional extra: pip install -e \".[fe]\".")
    p.add_argument("source", metavar="SOURCE", help="the .rst, .uff/.unv or .toml file")
    p.add_argument("--out", required=True, metavar="FILE", help="the neutral modes file to write (.toml)")
    p.add_argument("--nodes", metavar="LIST", help="floor nodes by number: 1,5,9 or ranges 10-20")
    p.add_argument("--line", metavar="SPEC", help="floor nodes on a coordinate line, e.g. y=0,z=1.3 "
                   "(the two coordinates other than --along, model units)")
    p.add_argument("--tol", type=float, default=1e-6, metavar="D",
                   help="tolerance of --line [model length unit] (default 1e-6)")
    p.add_argument("--along", default="x", metavar="AXIS",
                   help="model axis from the front end to the rear: x, y, z, or signed, written "
                        "--along=-x (default x)")
    p.add_argument("--front", type=float, metavar="C",
                   help="coordinate of the body's front end along --along [model length unit] "
                        "(default: the selected node nearest the front)")
    p.add_argument("--axis", default="z", metavar="AXIS",
                   help="model axis pointing up (vertical): z, y, or --axis=-z when the model's z "
                        "points down (default z)")
    p.add_argument("--lateral-axis", metavar="AXIS",
                   help="model axis pointing left, to store lateral values too (default: none)")
    p.add_argument("--length-unit", choices=tuple(LENGTH_UNITS), default="m",
                   help="length unit of the model (default m)")
    p.add_argument("--mass-unit", choices=tuple(MASS_UNITS), default="kg",
                   help="mass unit of the model (default kg; t for mm-t-s models)")
    p.add_argument("--modes", metavar="LIST",
                   help="the source's mode numbers to import (1-based), e.g. 7,8,10 "
                        "(default: every mode at or above --min-frequency)")
    p.add_argument("--min-frequency", type=float, default=MIN_FREQUENCY, metavar="HZ",
                   help=f"lowest frequency imported without --modes [Hz] (default {MIN_FREQUENCY:g}: "
                        "skips a free model's rigid-body modes)")
    p.add_argument("--damping-ratio", type=float, metavar="ZETA",
                   help="modal damping ratio [-] of every mode: required for .rst (none stored), "
                        "replaces the file's values for .uff")
    p.add_argument("--mass-normalised", action="store_true",
                   help="UFF only: the shapes without a modal mass are mass-normalised")
    p.add_argument("--description", default="", help="free text written into the file")
    p.set_defaults(func=run)


def _numbers(text: str, option: str) -> tuple[int, ...]:
    from ..errors import InputError

    out = []
    for cell in text.split(","):
        cell = cell.strip()
        try:
            if "-" in cell[1:]:
                a, b = cell.split("-", 1) if not cell.startswith("-") else (cell, "")
                lo, hi = int(a), int(b)
                if hi < lo:
                    raise ValueError
                out += range(lo, hi + 1)
            else:
                out.append(int(cell))
        except ValueError:
            raise InputError(f"{option} {text!r}: give numbers and ranges like 1,5,9-20") from None
    dup = sorted({n for n in out if out.count(n) > 1})
    if dup:
        raise InputError(f"{option} {text!r} names {dup[0]} twice")
    return tuple(out)


def _line(text: str) -> dict:
    from ..errors import InputError

    out = {}
    for cell in text.split(","):
        name, eq, value = cell.partition("=")
        try:
            if not eq or name.strip() not in ("x", "y", "z") or name.strip() in out:
                raise ValueError
            out[name.strip()] = float(value)
        except ValueError:
            raise InputError(f"--line {text!r}: give the two fixed coordinates, e.g. y=0,z=1.3") from None
    return out


def selection(args):
    """The :class:`~ridesim.body_modes.select.Selection` of the options."""
    from ..body_modes.select import Selection, axis

    axis(args.along, "--along")
    axis(args.axis, "--axis")
    if args.lateral_axis is not None:
        axis(args.lateral_axis, "--lateral-axis")
    return Selection(nodes=_numbers(args.nodes, "--nodes") if args.nodes else None,
                     line=_line(args.line) if args.line else None, tol=args.tol, along=args.along,
                     vertical=args.axis, lateral=args.lateral_axis, front=args.front,
                     length_unit=args.length_unit, mass_unit=args.mass_unit,
                     modes=_numbers(args.modes, "--modes") if args.modes else None,
                     min_frequency=args.min_frequency)


def run(args) -> int:
    from pathlib import Path

    from ..body_modes import read_body_modes, write_body_modes
    from ..errors import InputError
    from . import _checks

    kind = SOURCES.get(Path(args.source).suffix.lower())
    if kind is None:
        raise InputError(f"{args.source}: unknown source type; give an ANSYS result (.rst), a UFF file "
                         "(.uff, .unv) or a neutral modes file (.toml)")
    if not Path(args.source).is_file():
        raise InputError(f"{args.source}: no such file")
    _checks.output_path(args.out, "--out")
    if Path(args.out).suffix.lower() != ".toml":
        raise InputError(f"--out {args.out}: the neutral modes file is TOML; give a .toml name")
    if Path(args.out).resolve() == Path(args.source).resolve():
        raise InputError("--out names the source file: give another file")
    for name in ("tol", "min_frequency"):
        _checks.positive(getattr(args, name), f"--{name.replace('_', '-')}", "")
    zeta = args.damping_ratio
    if zeta is not None and not 0.0 <= zeta < 1.0:
        raise InputError(f"--damping-ratio {zeta:g}: allowed 0 <= damping ratio < 1")
    if kind == "neutral modes file":
        modes = read_body_modes(args.source)
    else:
        sel = selection(args)
        if kind == "ANSYS result":
            from ..body_modes.ansys import read_ansys

            if zeta is None:
                raise InputError("--damping-ratio is required for an ANSYS result: it stores no modal "
                                 "damping (e.g. --damping-ratio 0.02)")
            if args.mass_normalised:
                raise InputError("--mass-normalised applies to UFF files; ANSYS shapes are mass-normalised")
            modes = read_ansys(args.source, sel, zeta)
        else:
            from ..body_modes.uff import read_uff

            modes = read_uff(args.source, sel, zeta, args.mass_normalised)
    if args.description:
        import dataclasses

        modes = dataclasses.replace(modes, description=args.description)
    write_body_modes(modes, args.out)
    print(f"{args.out}: {modes.n_modes} modes ({', '.join(f'{f:.3f}' for f in modes.frequencies)} Hz) "
          f"at {modes.stations.size} stations, x = {modes.stations[0]:g} to {modes.stations[-1]:g} m"
          f"{', with lateral values' if modes.lateral is not None else ''}")
    return 0

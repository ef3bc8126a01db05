"""The ``ridesim`` command: argparse subcommands, thin over the Python API.

Each subcommand lives in its own module ``ridesim/_cli/<name>.py`` that defines
``register(subparsers)``; that function adds the subparser and sets ``func`` to a callable taking the
parsed arguments and returning an exit code. Errors a user can cause (:class:`RidesimError`, and
files that cannot be read or written) are printed as one line, without a traceback, with exit code 2.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import warnings

from . import __version__
from .errors import RidesimError

#: Subcommands, in the order ``ridesim --help`` lists them; each in ``ridesim._cli.<name>`` with
#: ``-`` written ``_``.
COMMANDS = ("simulate", "curve", "modes", "modes-import", "stability", "contact", "conicity", "track", "comfort",
            "info", "compare", "study", "design", "sensitivity", "report")


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (``ridesim simulate: error: argument --seed: ...``, exit 2),
    like every other refusal of the command, instead of the usage block and the message."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser of every subcommand; with ``command``, only that one is built in full and the
    others are listed with their one-line help (their options, and the modules they import to
    describe them, are not needed to run ``command`` or to print ``ridesim --help``)."""
    parser = _Parser(
        prog="ridesim",
        description="Ride-comfort simulation of railway passenger coaches: vertical (rigid-flexible car body) and lateral ride, hunting stability.",
    )
    parser.add_argument("--version", action="version", version=f"ridesim {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    parser.commands = sub.choices   # subcommand name -> its parser
    for name in COMMANDS:
        module_name = f"ridesim._cli.{name.replace('-', '_')}"
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name == module_name:
                continue  # subcommand not built yet
            raise
        if command is None or name == command or not hasattr(module, "HELP"):
            module.register(sub)
        else:
            sub.add_parser(name, help=module.HELP)
    return parser


def _command(argv) -> str:
    """The subcommand named by ``argv`` ("" for none, e.g. ``ridesim --help``)."""
    for a in argv:
        if not a.startswith("-"):
            return a
    return ""


def _empty_option(parser, args) -> str:
    """The first option of the subcommand given an empty (or blank) string, or ""."""
    command = parser.commands.get(args.command)
    for action in getattr(command, "_actions", ()):   # argparse lists a parser's options only here
        value = getattr(args, action.dest, None)
        values = value if isinstance(value, list) else [value]
        if action.option_strings and any(isinstance(v, str) and not v.strip() for v in values) \
                and value != action.default:
            blank = next(v for v in values if isinstance(v, str) and not v.strip())
            return f"{'/'.join(action.option_strings)} {blank!r}"
    return ""


def _os_error(exc: OSError) -> str:
    """An OSError in one line: "FILE: no such file", "FILE: not readable: reason"."""
    if exc.filename is None:
        return exc.strerror or str(exc)
    if isinstance(exc, FileNotFoundError):
        return f"{exc.filename}: no such file"
    return f"{exc.filename}: not readable: {(exc.strerror or str(exc)).lower()}"


#: Options whose value may start with '-' (a negative speed or shift), which argparse would take
#: for an option: ``--speeds -110:180:10`` is passed on as ``--speeds=-110:180:10``, so that the
#: option's own check says what is allowed.
_SIGNED_VALUES = ("--speeds", "--shifts")


def _join_signed_values(argv: list) -> list:
    import re

    out, i = [], 0
    while i < len(argv):
        a = argv[i]
        if a in _SIGNED_VALUES and i + 1 < len(argv) and re.match(r"-[\d.]", str(argv[i + 1])):
            out.append(f"{a}={argv[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def _budget() -> str:
    from .values import budget_text

    return budget_text()


def main(argv=None) -> int:
    """Run the command line with ``argv`` (default ``sys.argv[1:]``); return the exit code."""
    argv = _join_signed_values(list(sys.argv[1:] if argv is None else argv))
    parser = build_parser(_command(argv))
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, or a bad option (already reported)
        return int(exc.code or 0) if not isinstance(exc.code, str) else 2
    args._argv = argv
    if getattr(args, "func", None) is None:
        parser.print_help()
        return 2
    empty = _empty_option(parser, args)
    if empty:   # one rule for every option that names a thing: "" is no name, not the default
        print(f"ridesim {args.command}: error: {empty}: an empty value; give a value or leave "
              f"the option out for its default (see ridesim {args.command} --help)", file=sys.stderr)
        return 2
    shown = warnings.showwarning
    warnings.showwarning = lambda message, category, *_a, **_k: print(
        f"ridesim {args.command}: warning: {message}", file=sys.stderr)   # one line, no source line
    try:
        return int(args.func(args) or 0)
    except BrokenPipeError:
        # output piped into e.g. `head`, which closed early: not an error of the run
        try:
            sys.stdout = open(os.devnull, "w")
        except OSError:
            pass
        return 0
    except RidesimError as exc:
        print(f"ridesim {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"ridesim {args.command}: error: {_os_error(exc)}", file=sys.stderr)
        return 2
    except MemoryError as exc:   # numpy's _ArrayMemoryError, a compiled library's std::bad_alloc
        print(f"ridesim {args.command}: error: out of memory ({exc or 'an allocation failed'}); "
              f"{_budget()}: make the problem smaller", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"ridesim {args.command}: interrupted", file=sys.stderr)
        return 130
    finally:
        warnings.showwarning = shown


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

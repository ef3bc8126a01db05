"""Named vehicle presets, shipped as TOML data files beside this module.

Each preset file gives every value with its unit and source in a comment. A preset may start from
another with ``base = "NAME"``: its tables are merged key by key over the base's, and an
``[[equipment]]`` list, when given, replaces the base's list. ``replace = ["car_body", ...]``
names tables (dotted for nested ones, ``"lateral.contact"``) that replace the base's whole instead
of being merged, so that a key of the base can be dropped: e.g. a car body that takes its modes
from a file (``[car_body] modes = ...``) in place of the base's uniform beam keys.

An ``[uncertain]`` table (the spread of the file's assumed numbers, :mod:`ridesim.vehicle.uncertain`)
is merged entry by entry: its entries are put under their dotted keys (:func:`uncertain_entries`,
whichever TOML spelling the file uses), and an entry of the file replaces the base's entry of the
same key whole (a ``percent`` over a base's ``uniform`` is not both).
"""

from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path

from ..errors import ParameterError


def preset_names() -> list[str]:
    """Names of the shipped presets, sorted."""
    folder = resources.files(__name__)
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def _read_toml(path, origin) -> dict:
    from .._util.text import read_text

    try:
        return tomllib.loads(read_text(path))
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{origin}: not valid TOML: {exc}") from None
    except OSError as exc:
        raise ParameterError(f"{origin}: cannot be read ({exc.strerror or exc})") from None


def _resolve_modes_path(data: dict, folder: Path):
    """A relative ``[car_body] modes`` or ``[lateral.contact] table`` path is relative to the file
    that names it (not to the working directory, nor to a file that takes this one as its ``base``)."""
    cb = data.get("car_body")
    if isinstance(cb, dict) and isinstance(cb.get("modes"), str) and not Path(cb["modes"]).is_absolute():
        cb["modes"] = str(folder / cb["modes"])
    # so is a [lateral.contact] table (a contact table file, ridesim.contact.tablefile)
    ct = data.get("lateral", {}).get("contact") if isinstance(data.get("lateral"), dict) else None
    if isinstance(ct, dict) and isinstance(ct.get("table"), str) and not Path(ct["table"]).is_absolute():
        ct["table"] = str(folder / ct["table"])


#: The distributions of an [uncertain] entry; with ``source`` they mark a table as an entry.
DISTRIBUTIONS = ("uniform", "percent", "normal", "lognormal")
ENTRY_KEYS = DISTRIBUTIONS + ("source",)


def _toml_key(parts) -> str:
    """The dotted key as TOML spells it (a part with a dot or a space quoted)."""
    bare = set("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-")
    return ".".join(p if p and set(p) <= bare else f'"{p}"' for p in parts)


def uncertain_entries(table) -> tuple[dict, list[str]]:
    """The entries of an ``[uncertain]`` table by dotted vehicle key, and the problems of its layout.

    TOML can spell an entry's key quoted (``"lateral.contact.f11" = {...}``) or as nested tables
    (``[uncertain.lateral.contact]`` ``f11 = {...}``; ``equipment."Battery box".mass = {...}``), or
    mix both; nested tables are followed down to the entry. A table is an entry when it holds one of
    :data:`ENTRY_KEYS`, or when none of its values is a table (an entry with a misspelt keyword,
    whose reader then names the allowed keys); otherwise it is a level of the key. A value that is
    not a table at a level is returned as the entry of its key (its reader says what an entry is).
    The problems are the layout's own: the table itself not a table, or one key spelt twice.
    Entries keep the file's order. A table that is already flat comes back as it is.
    """
    if not isinstance(table, dict):
        return {}, [f"[uncertain] must be a table of entries such as "
                    f'"primary.stiffness" = {{ percent = 20, source = "assumed" }}, got {table!r}']
    out, spelt, problems = {}, {}, []

    def walk(level: dict, parts: tuple):
        for name, value in level.items():
            here = parts + (str(name),)
            is_level = (isinstance(value, dict) and value and not any(k in value for k in ENTRY_KEYS)
                        and any(isinstance(v, dict) for v in value.values()))
            if is_level:
                walk(value, here)
                continue
            key = ".".join(here)
            if key in out:
                problems.append(f"[uncertain] {key} is given twice: as {spelt[key]} and as "
                                f"{_toml_key(here)}")
                continue
            out[key], spelt[key] = value, _toml_key(here)

    walk(table, ())
    return out, problems


def _flatten_uncertain(data: dict, origin: str):
    """Put a file's [uncertain] entries under their dotted keys (in place); a key spelt twice is
    refused at once, like TOML's own refusal of a key given twice. A table that is not a table is
    left for the reader to refuse with the file's other problems."""
    if isinstance(data.get("uncertain"), dict):
        flat, problems = uncertain_entries(data["uncertain"])
        if problems:
            raise ParameterError(f"{origin}: " + "; ".join(problems))
        data["uncertain"] = flat


def _merge_over(base: dict, over: dict) -> dict:
    """``over`` merged over ``base``; both [uncertain] tables (flat) entry by entry, an entry of
    ``over`` replacing the base's entry of its key whole."""
    out = _merge({k: v for k, v in base.items() if k != "uncertain"},
                 {k: v for k, v in over.items() if k != "uncertain"})
    below, above = base.get("uncertain"), over.get("uncertain")
    if isinstance(below, dict) and isinstance(above, dict):
        out["uncertain"] = {**below, **above}
    elif "uncertain" in over or "uncertain" in base:
        out["uncertain"] = above if "uncertain" in over else below
    return out


def _merge(base: dict, over: dict) -> dict:
    out = dict(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


def _replaced(data: dict, origin: str) -> list[str]:
    """The ``replace`` list of a file: table names (dotted for nested tables) that the file gives."""
    names = data.pop("replace", [])
    if not isinstance(names, list) or not all(isinstance(n, str) and n for n in names):
        raise ParameterError(f"{origin}: 'replace' must be a list of table names, e.g. "
                             f'replace = ["car_body"], got {names!r}')
    for name in names:
        if name.startswith("uncertain."):
            raise ParameterError(f"{origin}: replace names [{name}]: an [uncertain] entry of this "
                                 "file replaces the base's entry of its key anyway; replace the whole "
                                 '[uncertain] table (replace = ["uncertain"]) or nothing')
        table = data
        for part in name.split("."):
            table = table.get(part) if isinstance(table, dict) else None
        if not isinstance(table, dict):
            raise ParameterError(f"{origin}: replace names [{name}], which this file does not give "
                                 "as a table: give the whole table that replaces the base's")
    return names


def _drop(data: dict, name: str) -> dict:
    """A copy of ``data`` without the (dotted) table ``name``."""
    head, _, rest = name.partition(".")
    out = dict(data)
    if not rest:
        out.pop(head, None)
    elif isinstance(out.get(head), dict):
        out[head] = _drop(out[head], rest)
    return out


def load_parameters(name_or_path, _seen=(), _folder=None) -> tuple[dict, str]:
    """Raw parameter dictionary of a preset name or a TOML file path, with ``base`` resolved.

    Returns the dictionary and a description of where it came from (``preset NAME`` or the path).
    An unknown name that is not an existing file raises :class:`ParameterError` listing the presets.
    A relative ``base`` path is taken relative to the folder of the file that names it (``_folder``),
    not to the working directory, and so is a relative ``[car_body] modes`` path.
    """
    text = str(name_or_path)
    names = preset_names()
    if text in names:
        path = resources.files(__name__).joinpath(f"{text}.toml")
        origin = f"preset {text}"
    else:
        path = Path(text)
        if _folder is not None and not path.is_absolute():
            path = _folder / path
        if not path.is_file():
            import difflib

            where = f" (looked for {path})" if _folder is not None else ""
            close = difflib.get_close_matches(text, names, n=1, cutoff=0.6)
            hint = f"; did you mean {close[0]}?" if close else ""
            raise ParameterError(f"unknown vehicle {text!r}{where}: not a preset and not a file; "
                                 f"presets are: {', '.join(names)}{hint}")
        origin = str(path)
    if text in _seen:
        raise ParameterError(f"{origin}: 'base' presets form a cycle: {' -> '.join(_seen + (text,))}")
    data = _read_toml(path, origin)
    _resolve_modes_path(data, Path(str(path)).parent)
    _flatten_uncertain(data, origin)
    base = data.pop("base", None)
    replaced = _replaced(data, origin)
    if replaced and base is None:
        raise ParameterError(f"{origin}: 'replace' needs a 'base' whose tables it replaces")
    if base is not None:
        if not isinstance(base, str):
            raise ParameterError(f"{origin}: 'base' must be a preset name or path, got {base!r}")
        folder = None if origin.startswith("preset ") else Path(path).resolve().parent
        parent, _ = load_parameters(base, _seen + (text,), folder)
        for name in replaced:
            parent = _drop(parent, name)
        data = _merge_over(parent, data)
    return data, origin

"""Reading one table of a vehicle file against its schema (shared by the vertical and lateral tables).

A schema maps each key to ``(kind, required, unit, plausible range or None)``; kinds are
``number``, ``int``, ``bool``, ``str``, ``text``, ``table`` and ``list``. Problems are appended to
``errors``, each naming its key, so that a file's problems are all reported at once.
"""

from __future__ import annotations

NUMBER = "number"


def check_value(where: str, key: str, value, spec, errors: list):
    kind, _, unit, rng = spec
    if kind == NUMBER:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            hint = " (write a plain number in SI units, not a string with a unit)" if isinstance(value, str) else ""
            errors.append(f"{where}.{key} must be a number in [{unit}], got {value!r}{hint}")
            return None
        value = float(value)
        if value != value or value in (float("inf"), float("-inf")):
            errors.append(f"{where}.{key} must be finite, got {value}")
            return None
        if value < 0:
            errors.append(f"{where}.{key} must not be negative, got {value:g} [{unit}]")
            return None
        if rng is not None and not rng[0] <= value <= rng[1]:
            errors.append(f"{where}.{key} = {value:g} is outside the plausible range "
                          f"{rng[0]:g} to {rng[1]:g} [{unit}]: check the unit (values are SI, {unit})")
            return None
        return value
    if kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            errors.append(f"{where}.{key} must be an integer, got {value!r}")
            return None
        if rng is not None and not rng[0] <= value <= rng[1]:
            errors.append(f"{where}.{key} must be between {rng[0]} and {rng[1]}, got {value}")
            return None
        return value
    if kind == "bool":
        if not isinstance(value, bool):
            errors.append(f"{where}.{key} must be true or false, got {value!r}")
            return None
        return value
    if kind == "str":
        if not isinstance(value, str) or not value.strip():
            errors.append(f"{where}.{key} must be a non-empty string, got {value!r}")
            return None
        return value
    if kind == "text":
        if not isinstance(value, str):
            errors.append(f"{where}.{key} must be a string, got {value!r}")
            return None
        return value
    if kind == "table":
        if not isinstance(value, dict):
            errors.append(f"{where}.{key} must be a table, got {value!r}")
            return None
        return value
    if kind == "list":
        if not isinstance(value, list) or not value or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            errors.append(f"{where}.{key} must be a non-empty list of numbers in [{unit}], got {value!r}")
            return None
        return tuple(float(v) for v in value)
    raise AssertionError(kind)  # pragma: no cover


def read_table(where: str, table, schema: dict, errors: list) -> dict:
    if not isinstance(table, dict):
        errors.append(f"[{where}] must be a table, got {table!r}")
        return {}
    out = {}
    for key in table:
        if key not in schema:
            errors.append(f"{where}.{key} is not a known key; allowed: {', '.join(schema)}")
    for key, spec in schema.items():
        if key not in table:
            if spec[1]:
                errors.append(f"{where}.{key} is missing [{spec[2]}]")
            continue
        value = check_value(where, key, table[key], spec, errors)
        if value is not None:
            out[key] = value
    return out


def format_problems(where: str, errors: list[str]) -> str:
    """The message of a :class:`~ridesim.errors.ParameterError` listing ``errors`` of ``where``."""
    if len(errors) == 1:
        return f"{where}: {errors[0]}"
    return f"{where}: {len(errors)} problems:\n  - " + "\n  - ".join(errors)

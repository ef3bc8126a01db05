"""One value of a vehicle file by its dotted key, read or replaced on the raw parameter dictionary.

A dotted key names a number of the TOML layout: ``primary.stiffness``,
``lateral.contact.f11``, ``lateral.secondary.yaw_damping``; an equipment item's value is
``equipment.NAME.KEY`` with the item's ``name`` (``equipment.Transformer.frequency_ratio``; in
TOML a name with spaces is quoted: ``equipment."Battery box".mass``). Uncertainty studies
(:mod:`ridesim.vehicle.uncertain`, :mod:`ridesim.sensitivity`) and a run's
``RunSpec.vehicle_values`` use these to make each sample's vehicle from its file: the file's
dictionary with the sampled values put in, then checked by
:func:`ridesim.vehicle.vehicle_from_dict` like any file.
"""

from __future__ import annotations

import copy

from ..errors import ParameterError


def _parts(key: str) -> list:
    if not isinstance(key, str) or not key or any(not p for p in key.split(".")):
        raise ParameterError(f"vehicle key {key!r}: give a dotted key such as primary.stiffness "
                             "or lateral.contact.f11")
    return key.split(".")


def _item(data: dict, name: str, key: str) -> dict:
    items = data.get("equipment", [])
    for item in items if isinstance(items, list) else []:
        if isinstance(item, dict) and item.get("name") == name:
            return item
    names = [str(i.get("name")) for i in items if isinstance(i, dict)] if isinstance(items, list) else []
    raise ParameterError(f"vehicle key {key!r}: there is no equipment item named {name!r}; items: "
                         f"{', '.join(names) or 'none'}")


def _table(data: dict, key: str) -> tuple[dict, str]:
    """The table that holds ``key``'s last part, and that part."""
    parts = _parts(key)
    if parts[0] == "equipment":
        if len(parts) != 3:
            raise ParameterError(f"vehicle key {key!r}: an equipment value is equipment.NAME.KEY "
                                 "(e.g. equipment.Transformer.mass)")
        return _item(data, parts[1], key), parts[2]
    table = data
    for i, part in enumerate(parts[:-1]):
        table = table.get(part) if isinstance(table, dict) else None
        if not isinstance(table, dict):
            raise ParameterError(f"vehicle key {key!r}: the file has no table "
                                 f"[{'.'.join(parts[:i + 1])}]")
    return table, parts[-1]


def get_value(data: dict, key: str) -> float:
    """The number the file gives at ``key`` (after its ``base`` is resolved).

    Raises
    ------
    ParameterError
        The key names no table or value of the file, or its value is not a number.
    """
    table, last = _table(data, key)
    if last not in table:
        raise ParameterError(f"vehicle key {key!r}: the file gives no value {last!r} there; it "
                             f"gives: {', '.join(sorted(table)) or 'nothing'}")
    value = table[last]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(f"vehicle key {key!r} holds {value!r}, not a number: only numbers can "
                             "be varied")
    return float(value)


def with_values(data: dict, values) -> dict:
    """A copy of the raw dictionary ``data`` with each (dotted key, number) of ``values`` put in
    (every key must already hold a number in ``data``: :func:`get_value`)."""
    out = copy.deepcopy(data)
    for key, value in (values.items() if isinstance(values, dict) else values):
        get_value(out, key)
        table, last = _table(out, key)
        table[last] = float(value)
    return out

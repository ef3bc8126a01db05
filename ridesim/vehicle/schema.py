"""Reading and checking a vehicle's parameter dictionary (a TOML preset or a user file).

Every value is checked on the way in; all problems found are reported at once in one
:class:`~ridesim.errors.ParameterError`, each naming its key.
"""

from __future__ import annotations

from ..errors import ParameterError
from .distributions import read_entries
from .lateral import lateral_entry, lateral_from_dict
from .model import Bogies, CarBody, Equipment, MOUNTINGS, Payload, Suspension, Vehicle
from .tables import NUMBER, format_problems, read_table

# key: (kind, required, unit, plausible range or None). The plausible range catches values given in
# the wrong unit (MN/m for N/m, t for kg, mm for m); it is deliberately wide.
_NUM = NUMBER
_SCHEMA = {
    "car_body": {
        "length": (_NUM, True, "m", (5.0, 60.0)),
        "mass": (_NUM, True, "kg", (1e3, 2e5)),
        "pitch_inertia": (_NUM, False, "kg m^2", (1e4, 1e8)),
        "bending_modes": ("int", False, "-", (1, 8)),
        "EI": (_NUM, False, "N m^2", (1e7, 1e12)),
        "bending_frequency_bare": (_NUM, False, "Hz", (2.0, 60.0)),
        "bending_frequency_rigid_equipment": (_NUM, False, "Hz", (2.0, 60.0)),
        "damping_ratio": (_NUM, False, "-", (0.0, 0.5)),
        "mu_I": (_NUM, False, "N m^2 s", (0.0, 1e10)),
        "modes": ("str", False, "-", None),
        "modes_include_equipment": ("bool", False, "-", None),
    },
    "bogies": {
        "centre_distance": (_NUM, True, "m", (2.0, 40.0)),
        "wheelbase": (_NUM, True, "m", (1.0, 5.0)),
        "mass": (_NUM, True, "kg", (100.0, 2e4)),
        "pitch_inertia": (_NUM, False, "kg m^2", (1.0, 1e5)),
        "pitch": ("bool", False, "-", None),
    },
    "primary": {
        "stiffness": (_NUM, True, "N/m", (1e4, 1e9)),
        "damping": (_NUM, True, "N s/m", (0.0, 1e7)),
    },
    "secondary": {
        "stiffness": (_NUM, True, "N/m", (1e4, 1e9)),
        "damping": (_NUM, True, "N s/m", (0.0, 1e7)),
    },
    "wheelsets": {
        "mass": (_NUM, False, "kg", (100.0, 1e4)),
    },
    "payload": {
        "mass": (_NUM, False, "kg", (0.0, 1e5)),
        "start": (_NUM, False, "m", None),
        "end": (_NUM, False, "m", None),
    },
}
_EQUIPMENT_SCHEMA = {
    "name": ("str", True, "-", None),
    "mass": (_NUM, True, "kg", (1.0, 2e4)),
    "position": (_NUM, True, "m", None),
    "mounting": ("str", False, "-", None),
    "pitch_inertia": (_NUM, False, "kg m^2", (0.0, 1e6)),
    "mount_offsets": ("list", False, "m", None),
    "mount_stiffness": (_NUM, False, "N/m", (1e3, 1e10)),
    "mount_damping": (_NUM, False, "N s/m", (0.0, 1e7)),
    "frequency": (_NUM, False, "Hz", (0.5, 200.0)),
    "frequency_ratio": (_NUM, False, "-", (0.05, 20.0)),
    "damping_ratio": (_NUM, False, "-", (0.0, 2.0)),
}
#: [meta]: what the file is. ``load_cases`` (a table of tare/loaded vehicles) is checked apart.
_META_SCHEMA = {
    "name": ("str", False, "-", None),
    "description": ("text", False, "-", None),
    "note": ("text", False, "-", None),
    "load_cases": ("table", False, "-", None),
}
#: Known top-level sections of a vehicle file (one more model adds its section here); ``lateral``
#: is checked by :mod:`ridesim.vehicle.lateral`, ``uncertain`` (the spread of assumed numbers for
#: an uncertainty study) by :mod:`ridesim.vehicle.distributions`.
_TOP = {"meta", "car_body", "bogies", "wheelsets", "primary", "secondary", "payload", "equipment",
        "lateral", "uncertain"}


def schema_entry(key: str) -> tuple | None:
    """The schema entry ``(kind, required, unit, plausible range or None)`` of a dotted vehicle key
    (``primary.stiffness``, ``lateral.contact.f11``, ``equipment.NAME.mass``), or None when the
    schema knows no such key."""
    parts = key.split(".") if isinstance(key, str) else []
    if len(parts) == 3 and parts[0] == "lateral":
        return lateral_entry(parts[1], parts[2])
    if len(parts) == 3 and parts[0] == "equipment":
        return _EQUIPMENT_SCHEMA.get(parts[2])
    if len(parts) == 2:
        return {**_SCHEMA, "meta": _META_SCHEMA}.get(parts[0], {}).get(parts[1])
    return None


def vehicle_from_dict(data: dict, origin: str = "") -> Vehicle:
    """Build and check a :class:`Vehicle` from a parameter dictionary (the TOML layout).

    An ``[uncertain]`` table's entries are checked too (their syntax, keys and bounds:
    :func:`ridesim.vehicle.distributions.read_entries`); the vehicles at each entry's extreme
    values are built only by :func:`ridesim.vehicle.uncertain.read_uncertain`, which a study calls
    before it samples, so that loading such a file stays as cheap as loading any.

    Raises
    ------
    ParameterError
        Listing every problem found, each naming its key.
    """
    errors: list[str] = []
    vehicle = _build(data, origin, errors)
    if errors:
        raise ParameterError(format_problems(origin or "parameters", errors))
    return vehicle


def vehicle_problems(data: dict, origin: str = "") -> list[str]:
    """Every problem :func:`vehicle_from_dict` would report for ``data``, as a list ([] when the
    vehicle builds), without raising."""
    errors: list[str] = []
    _build(data, origin, errors)
    return errors


def _build(data: dict, origin: str, errors: list) -> Vehicle | None:
    """The checked :class:`Vehicle` of ``data``, or None with ``errors`` saying why."""
    if not isinstance(data, dict):
        errors.append("parameters must be a table")
        return None
    for key in data:
        if key not in _TOP:
            errors.append(f"'{key}' is not a known section; sections: {', '.join(sorted(_TOP))}")
    tables = {}
    for section in ("car_body", "bogies", "primary", "secondary"):
        if section not in data:
            errors.append(f"section [{section}] is missing")
            tables[section] = {}
        else:
            tables[section] = read_table(section, data[section], _SCHEMA[section], errors)
    tables["payload"] = read_table("payload", data.get("payload", {}), _SCHEMA["payload"], errors)
    tables["wheelsets"] = read_table("wheelsets", data.get("wheelsets", {}), _SCHEMA["wheelsets"], errors)
    raw_items = data.get("equipment", [])
    if not isinstance(raw_items, list):
        errors.append("equipment must be an array of tables ([[equipment]])")
        raw_items = []
    items = [read_table(f"equipment[{i}]", t, _EQUIPMENT_SCHEMA, errors) for i, t in enumerate(raw_items)]
    meta = read_table("meta", data.get("meta", {}), _META_SCHEMA, errors)
    cases = meta.get("load_cases", {})
    for key, value in cases.items():
        if key not in ("tare", "loaded"):
            errors.append(f"meta.load_cases.{key} is not a known load case; allowed: tare, loaded")
        elif not isinstance(value, str) or not value.strip():
            errors.append(f"meta.load_cases.{key} must be a preset name or file, got {value!r}")
    lateral = None
    if "lateral" in data:
        lateral = lateral_from_dict(data["lateral"], tables["wheelsets"].get("mass"),
                                    tables["payload"].get("mass", 0.0), errors,
                                    running_mass=_running_mass(tables, items))
    if "uncertain" in data:
        read_entries(data["uncertain"], data, schema_entry, errors)
    if errors:
        return None

    cb, bg = tables["car_body"], tables["bogies"]
    length = cb.get("length", 0.0)
    _check_car_body(cb, errors)
    if bg.get("centre_distance", 0.0) + bg.get("wheelbase", 0.0) > length:
        errors.append(f"bogies.centre_distance + bogies.wheelbase = "
                      f"{bg['centre_distance'] + bg['wheelbase']:g} m puts wheelsets beyond the car body "
                      f"(car_body.length = {length:g} m)")
    if bg.get("centre_distance", 0.0) <= bg.get("wheelbase", 0.0) and "wheelbase" in bg:
        errors.append(f"bogies.centre_distance = {bg.get('centre_distance', 0.0):g} m must exceed "
                      f"bogies.wheelbase = {bg['wheelbase']:g} m: the two bogies would overlap")
    if bg.get("pitch", True) and bg.get("pitch_inertia", 0.0) <= 0.0:
        errors.append("bogies.pitch_inertia must be > 0 when bogies.pitch = true")
    for section in ("primary", "secondary"):
        if tables[section].get("stiffness", 1.0) <= 0.0:
            errors.append(f"{section}.stiffness must be > 0 [N/m]")
    pl = tables["payload"]
    start, end = pl.get("start", 0.0), pl.get("end", length)
    if not 0.0 <= start < end <= length:
        errors.append(f"payload.start = {start:g} m and payload.end = {end:g} m must satisfy "
                      f"0 <= start < end <= car_body.length = {length:g} m")
    if "modes" in cb:
        _read_modes(cb, errors)
    equipment = []
    names = set()
    for i, e in enumerate(items):
        label = f"equipment[{i}] ({e.get('name', '?')})"
        if e.get("name") in names:
            errors.append(f"{label}: the name is used twice; equipment names must be unique")
        names.add(e.get("name"))
        equipment.append(_check_equipment(label, e, length, errors))
    if cb.get("modes") is not None and not errors:
        _check_stations(cb, _shape_points(bg, pl, equipment, length), errors)
    if errors:
        return None

    return Vehicle(
        name=str(meta.get("name", origin)),
        description=str(meta.get("description", "")),
        note=str(meta.get("note", "")),
        origin=origin,
        car_body=CarBody(**cb),
        bogies=Bogies(**bg),
        primary=Suspension(**tables["primary"]),
        secondary=Suspension(**tables["secondary"]),
        payload=Payload(**pl),
        equipment=tuple(equipment),
        wheelset_mass=tables["wheelsets"].get("mass"),
        lateral=lateral,
    )


_CALIBRATION = ("EI", "bending_frequency_bare", "bending_frequency_rigid_equipment")


def _running_mass(tables: dict, items: list) -> float | None:
    """Body, equipment, payload and two bogie frames [kg] (None if a mass is missing): with the
    wheelsets, the weight the contact carries (for a contact computed from profiles)."""
    try:
        return (tables["car_body"]["mass"] + sum(e.get("mass", 0.0) for e in items)
                + tables["payload"].get("mass", 0.0) + 2.0 * tables["bogies"]["mass"])
    except (KeyError, TypeError):
        return None


def _check_car_body(cb: dict, errors: list):
    if "modes" in cb:
        beam_only = [k for k in _CALIBRATION + ("bending_modes", "damping_ratio", "mu_I") if k in cb]
        if beam_only:
            errors.append(f"car_body.modes replaces the uniform beam: {', '.join(beam_only)} cannot go "
                          "with it (the modes file gives each mode's frequency, modal mass and damping)")
        if "modes_include_equipment" not in cb:
            errors.append("car_body.modes_include_equipment is missing: say whether the imported modes "
                          "were computed with this vehicle's equipment items as rigid point masses "
                          "(true, as in the paper's FE model) or without them (false)")
        return
    if "modes_include_equipment" in cb:
        errors.append("car_body.modes_include_equipment goes with car_body.modes (imported modes)")
    calib = [k for k in _CALIBRATION if k in cb]
    if len(calib) != 1:
        errors.append("car_body needs exactly one of EI [N m^2], bending_frequency_bare [Hz] or "
                      f"bending_frequency_rigid_equipment [Hz]; got {calib or 'none'}")
    for k in calib:
        if cb[k] <= 0:
            errors.append(f"car_body.{k} must be > 0")
    damping = [k for k in ("damping_ratio", "mu_I") if k in cb]
    if len(damping) > 1:
        errors.append("car_body takes damping_ratio or mu_I, not both")


def _read_modes(cb: dict, errors: list):
    """Replace ``cb["modes"]`` (a path) by the modes it names and set ``bending_modes``."""
    from ..body_modes import read_body_modes
    from ..errors import InputError

    try:
        cb["modes"] = read_body_modes(cb["modes"])
    except InputError as exc:
        errors.append(f"car_body.modes: {exc}")
        cb["modes"] = None
        return
    cb["bending_modes"] = cb["modes"].n_modes


def _shape_points(bogies: dict, payload: dict, equipment, length: float) -> dict:
    """Every x [m] at which the assembly evaluates the car body's shape, by what puts it there."""
    half, mid = 0.5 * bogies.get("centre_distance", 0.0), 0.5 * length
    points = {"the front bogie pivot": mid - half, "the rear bogie pivot": mid + half}
    if payload.get("mass", 0.0) > 0.0:
        points["payload.start"] = payload.get("start", 0.0)
        points["payload.end"] = payload.get("end", length)
    for e in filter(None, equipment):
        for a in (e.mount_offsets if e.mounting == "elastic" else (0.0,)):
            points[f"equipment {e.name!r} at {e.position + a:g} m"] = e.position + a
    return points


def _check_stations(cb: dict, points: dict, errors: list):
    """The stations lie on the body and cover every point the assembly needs."""
    x = cb["modes"].stations
    length = cb["length"]
    tol = 1e-9 * length
    if x[0] < -tol or x[-1] > length + tol:
        errors.append(f"car_body.modes: stations run from {x[0]:g} to {x[-1]:g} m, beyond the car body "
                      f"(0 to {length:g} m): x is measured from the front end in metres; check the "
                      "unit and the origin")
        return
    for what, xp in points.items():
        if not x[0] - tol <= xp <= x[-1] + tol:
            errors.append(f"car_body.modes: {what} (x = {xp:g} m) lies outside the stations "
                          f"({x[0]:g} to {x[-1]:g} m); the shapes are not extrapolated")


def _check_equipment(label: str, e: dict, length: float, errors: list) -> Equipment | None:
    mounting = e.get("mounting", "elastic")
    if mounting not in MOUNTINGS:
        errors.append(f"{label}.mounting must be one of {', '.join(MOUNTINGS)}, got {mounting!r}")
        return None
    x = e.get("position", 0.0)
    if not 0.0 <= x <= length:
        errors.append(f"{label}.position = {x:g} m lies outside the car body (0 to {length:g} m)")
    if e.get("mass", 1.0) <= 0.0:
        errors.append(f"{label}.mass must be > 0 [kg]")
    offsets = e.get("mount_offsets", (0.0,))
    for a in offsets:
        if not 0.0 <= x + a <= length:
            errors.append(f"{label}: mount at offset {a:g} m (x = {x + a:g} m) lies outside the car body")
    if mounting == "elastic":
        by_stiffness = "mount_stiffness" in e
        by_frequency = [k for k in ("frequency", "frequency_ratio") if k in e]
        if by_stiffness == bool(by_frequency) or len(by_frequency) > 1:
            errors.append(f"{label}: an elastic item needs either mount_stiffness (+ mount_damping) or one "
                          "of frequency / frequency_ratio (+ damping_ratio)")
        if by_stiffness and e["mount_stiffness"] <= 0.0:
            errors.append(f"{label}.mount_stiffness must be > 0 [N/m]")
        for k in by_frequency:
            if e[k] <= 0.0:
                errors.append(f"{label}.{k} must be > 0")
        if by_stiffness and "damping_ratio" in e:
            errors.append(f"{label}: damping_ratio goes with frequency; with mount_stiffness give mount_damping")
        if by_frequency and "mount_damping" in e:
            errors.append(f"{label}: mount_damping goes with mount_stiffness; with a frequency give damping_ratio")
        if len(set(offsets)) >= 2 and e.get("pitch_inertia", 0.0) <= 0.0:
            errors.append(f"{label}.pitch_inertia must be > 0 [kg m^2] for an item on two or more mounts "
                          "(it gets a pitch coordinate)")
    return Equipment(**e)


def load_vehicle(name_or_path="lhb-tare", values=()) -> Vehicle:
    """Load a vehicle from a preset name (see :func:`ridesim.parameters.preset_names`) or a TOML
    path; ``values``, (dotted key, number) pairs or a dict, replace the file's own numbers first
    (:func:`ridesim.vehicle.values.with_values`: a sample of an uncertainty study). A sample is
    one point of the file's ``[uncertain]`` spread, so that table is dropped before: its
    ``percent`` entries are relative to the file's own values, not to the sample's."""
    from ..parameters import load_parameters

    data, origin = load_parameters(name_or_path)
    if values:
        from .values import with_values

        data = with_values({k: v for k, v in data.items() if k != "uncertain"}, values)
    return vehicle_from_dict(data, origin)

"""The system of a run: vehicle and load case resolved, the model's system built and cached, the
evaluation points named.

A :class:`~ridesim.run.spec.RunSpec` names a vehicle (preset or file), a load case, an equipment
override and a direction; this stage turns them into the vehicle and its
:class:`~ridesim.system.LinearSystem` (vertical: :func:`ridesim.vertical.assembly.assemble`, EI calibrated
on the vehicle's own file so that tare and loaded share the body structure; lateral:
:func:`ridesim.lateral.assemble_lateral` at the run's speed, whose creep terms depend on it), and
the run's evaluation points into positions along the body. A lateral system above the vehicle's
linear critical speed is refused here (:func:`check_stable`): a linear model diverges there.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .spec import LOAD_CASES, RunSpec


def resolve_load_case(vehicle: str, load: str) -> str:
    """Vehicle (preset or file) to use for a load case.

    A preset or file may name its load cases in ``[meta] load_cases = {tare = ..., loaded = ...}``
    (the LHB presets do); the table is used when ``vehicle`` is one of the vehicles it names. Without that table, ``tare`` is the vehicle as given and ``loaded`` is an
    error that says how to give the loaded vehicle.
    """
    from ..parameters import load_parameters

    if load not in LOAD_CASES:
        raise InputError(f"load must be one of {', '.join(LOAD_CASES)}, got {load!r}")
    from ..vehicle import vehicle_from_dict

    data, origin = load_parameters(vehicle)
    vehicle_from_dict(data, origin)  # every table checked (a bad [meta] is named, not a traceback)
    cases = data.get("meta", {}).get("load_cases", {})
    # A file derived from a preset with `base` inherits its table; the table applies only to the
    # vehicles it names, so a user's variant of lhb-tare is simulated as given.
    if load in cases and str(vehicle) in map(str, cases.values()):
        return str(cases[load])
    if load == "tare":
        return vehicle
    raise InputError(f"vehicle {vehicle!r} ({origin}) defines no loaded case: pass the loaded "
                     "vehicle's preset or file with --vehicle and --load tare, or add "
                     "[meta] load_cases = {tare = ..., loaded = ...} to its file")


def vehicle_for(spec: RunSpec, cache: dict):
    """The vehicle of a spec (its load case resolved, its ``vehicle_values`` put in), cached in
    ``cache`` per file, load case and values: a study's sample asks for it at many speeds and for
    its critical speeds, and reading and checking the file costs more than a lateral system."""
    from ..vehicle import load_vehicle

    vk = ("vehicle", spec.vehicle, spec.load, spec.vehicle_values)
    if vk not in cache:
        cache[vk] = load_vehicle(resolve_load_case(spec.vehicle, spec.load), spec.vehicle_values)
    return cache[vk]


def system_for(spec: RunSpec, cache: dict):
    """(vehicle, LinearSystem) of a spec, cached in ``cache`` per vehicle, load and equipment
    override (and, for the lateral direction, per speed, whose creep terms depend on it, and per
    contact from profiles)."""
    from ..vertical.assembly import assemble, calibrate

    lateral = spec.direction == "lateral"
    k = (spec.vehicle, spec.load, spec.equipment, spec.direction, spec.speed_kmh if lateral else None)
    if spec.contact:
        k += (spec.contact,)
    if spec.alignment:
        k += ("curve",)
    if spec.vehicle_values:
        k += (spec.vehicle_values,)
    if k not in cache:
        vehicle = vehicle_for(spec, cache)
        if lateral:
            from ..lateral import assemble_lateral

            if spec.contact:   # the contact from profiles (ridesim.contact.resolve_contact)
                from ..contact.linearise import with_profiles

                vehicle = with_profiles(vehicle, **dict(spec.contact))

            if spec.alignment:   # in the track-following frame, the curve channels as inputs
                from ..lateral.curve import assemble_lateral_curving

                cache[k] = (vehicle, assemble_lateral_curving(vehicle, spec.speed_kmh / 3.6))
            else:
                cache[k] = (vehicle, assemble_lateral(vehicle, spec.speed_kmh / 3.6))
        else:
            cal = calibrate(vehicle)
            if spec.equipment is not None:
                vehicle = vehicle.with_mounting(spec.equipment)
            cache[k] = (vehicle, assemble(vehicle, cal))
    return cache[k]


def evaluation_positions(points, vehicle, system) -> np.ndarray:
    """Positions [m from the front end] of evaluation points given by name (``front-bogie``,
    ``centre``, ``rear-bogie``) or in metres (:func:`ridesim.records.trials.named_position`)."""
    from ..records.trials import named_position

    return np.array([named_position(str(p), vehicle.bogie_positions(), system.body_length)
                     for p in points])


def check_stable(vehicle, system, speed_kmh: float):
    """Refuse a lateral run above the vehicle's linear critical speed (naming it)."""
    from ..lateral import assemble_lateral
    from ..lateral.stability import find_critical_speed, margin

    if margin(system) <= 0.0:
        return
    V = speed_kmh / 3.6
    crit = find_critical_speed(lambda v: assemble_lateral(vehicle, v), 1.0, V, max(V / 100.0, 0.5),
                               conicity=vehicle.lateral.contact.conicity)
    where = (f"{crit.speed_kmh:.1f} km/h ({crit.label}, {crit.frequency:.2f} Hz)"
             if crit.speed is not None else "below the scan")
    raise InputError(f"{vehicle.name} is laterally unstable at {speed_kmh:g} km/h: its linear "
                     f"critical speed at conicity {vehicle.lateral.contact.conicity:g} is {where}. "
                     "A linear model diverges above it, so no ride index is computed; see "
                     "`ridesim stability`")

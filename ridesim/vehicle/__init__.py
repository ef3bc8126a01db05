"""Vehicle parameters: dataclasses for the car body, bogies, suspensions and equipment.

A :class:`Vehicle` is built from a parameter dictionary (a TOML preset or a user file, see
:mod:`ridesim.parameters`) by :func:`load_vehicle` or :func:`vehicle_from_dict`. Every value is
checked on the way in: a missing key, a value of the wrong type, an impossible value (negative mass,
equipment outside the body, zero stiffness where one is needed) or a value whose size suggests the
wrong unit raises one :class:`~ridesim.errors.ParameterError` that lists every problem found, each
naming the key.

Conventions (shared by the whole package): SI units; x runs along the car body from its front end
(x = 0) to its rear end (x = L); the front bogie and the front wheelset come first; z is vertical,
positive upwards; a pitch angle is positive when the rear (larger x) rises.

The package follows its stages: :mod:`~ridesim.vehicle.model` (the dataclasses),
:mod:`~ridesim.vehicle.tables` (one table read against its schema), :mod:`~ridesim.vehicle.schema`
(the vertical tables' keys, units and checks) and :mod:`~ridesim.vehicle.lateral` (the
``[lateral.*]`` tables beside them); :mod:`~ridesim.vehicle.values` (a number by its dotted key),
:mod:`~ridesim.vehicle.distributions` (the ``[uncertain]`` table's entries, checked with the
file) and :mod:`~ridesim.vehicle.uncertain` (their public face, with the vehicle built at each
entry's ends: docs/uncertainty.md).
"""

from .model import (MOUNTINGS, Bogies, CarBody, Equipment, Payload, Suspension,  # noqa: F401
                    Vehicle)
from .schema import load_vehicle, vehicle_from_dict  # noqa: F401

__all__ = ["MOUNTINGS", "Bogies", "CarBody", "Equipment", "Payload", "Suspension", "Vehicle",
           "load_vehicle", "vehicle_from_dict"]

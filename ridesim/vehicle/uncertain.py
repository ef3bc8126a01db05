"""The ``[uncertain]`` table of a vehicle file: the spread of its assumed numbers (issue 33).

A vehicle file may say how sure it is of its numbers: each entry of a top-level ``[uncertain]``
table names a number of the file by its dotted key and gives its distribution and a source::

    [uncertain]
    "lateral.contact.conicity" = { uniform = [0.02, 0.3], source = "assumed: worn to new wheels" }
    "lateral.contact.f11" = { percent = 30, source = "assumed: Hertz-scaled vs Kalker" }

    [uncertain.lateral.nonlinear]      # nested tables spell the same keys
    yaw_damper_series_stiffness = { lognormal = [6e6, 0.4], source = "assumed" }

The distributions (``uniform``, ``percent``, ``normal``, ``lognormal``), their truncation at
+- 4 standard deviations and the checks of each entry are those of
:mod:`ridesim.vehicle.distributions`; :func:`ridesim.vehicle.vehicle_from_dict` runs them with the
rest of the file (so every command accepts and checks such a file). :func:`read_uncertain`, which a
study calls before it samples, adds the one check that costs a vehicle build per end: the vehicle
built at each parameter's two support ends, one at a time with the others at the file's values,
must pass the schema (a payload or an equipment item pushed beyond the body is refused there).
The study engine (:mod:`ridesim.sensitivity`) maps its unit-interval samples through
:meth:`UncertainParameter.ppf` and runs each sample with ``RunSpec.vehicle_values``.
"""

from __future__ import annotations

from ..errors import ParameterError
from .distributions import KEPT_MASS, TRUNCATION, UncertainParameter, read_entries  # noqa: F401
from .schema import schema_entry, vehicle_problems
from .tables import NUMBER, format_problems
from .values import with_values

__all__ = ["KEPT_MASS", "TRUNCATION", "UncertainParameter", "number_spec", "read_uncertain",
           "uncertain_of"]


def number_spec(key: str) -> tuple[str, tuple | None]:
    """(unit, plausible range or None) the schema knows for the dotted vehicle key ``key``.

    Raises
    ------
    ParameterError
        The schema knows no such key, or the key is not a number (a string, a flag, an integer
        count, a list).
    """
    spec = schema_entry(key)
    if spec is None:
        raise ParameterError(f"vehicle key {key!r}: the schema knows no such key (give "
                             "SECTION.KEY, lateral.TABLE.KEY or equipment.NAME.KEY)")
    if spec[0] != NUMBER:
        raise ParameterError(f"vehicle key {key!r} is a {spec[0]} key, not a number")
    return spec[2], spec[3]


def read_uncertain(data: dict, origin: str = "") -> tuple[UncertainParameter, ...]:
    """The checked entries of the ``[uncertain]`` table of the vehicle dictionary ``data`` (after
    its ``base`` is resolved, :func:`ridesim.parameters.load_parameters`), in the file's order (a
    base's entries first); () when the file has no such table.

    Beyond the checks every load makes, the vehicle is built at each parameter's two support ends
    (the others at the file's values); a problem there is reported as ``[uncertain] KEY at its
    low end X: PROBLEM``.

    Raises
    ------
    ParameterError
        Listing every problem of the file (its own and its entries') at once, each naming its key.
    """
    where = origin or "parameters"
    if not isinstance(data, dict):
        raise ParameterError(f"{where}: parameters must be a table")
    if "uncertain" not in data:
        return ()
    plain = {k: v for k, v in data.items() if k != "uncertain"}   # no entry checks itself
    errors: list[str] = []
    params = read_entries(data["uncertain"], data, schema_entry, errors)
    own = vehicle_problems(plain, origin)
    if own:   # the vehicle itself does not build: its ends would only repeat that
        raise ParameterError(format_problems(where, own + errors))
    for p in params:
        for name, end in zip(("low", "high"), p.support()):
            for problem in vehicle_problems(with_values(plain, {p.key: end}), origin):
                errors.append(f"[uncertain] {p.key} at its {name} end {end:g}: {problem}")
    if errors:
        raise ParameterError(format_problems(where, errors))
    return tuple(params)


def uncertain_of(name_or_path) -> tuple[UncertainParameter, ...]:
    """:func:`read_uncertain` of a preset name or vehicle file (its ``base`` resolved)."""
    from ..parameters import load_parameters

    data, origin = load_parameters(name_or_path)
    return read_uncertain(data, origin)

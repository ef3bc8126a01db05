"""The entries of a vehicle file's ``[uncertain]`` table: one distribution per varied number.

Each entry names a number of the file by its dotted key (:mod:`ridesim.vehicle.values`) and gives
exactly one distribution and a ``source``::

    uniform = [low, high]        uniform between low and high
    percent = P                  uniform on the file's own value times (1 - P/100, 1 + P/100)
    normal = [mean, sd]          normal, truncated at mean +- 4 sd
    lognormal = [median, sigma]  ln X normal (mean ln(median), sd sigma), truncated at +- 4 sigma
    source = "..."               a citation, or "assumed" (optionally "assumed: why")

Why truncated: a study's sampler draws points of the unit interval and maps each through the
quantile function (:meth:`UncertainParameter.ppf`). An untruncated normal reaches any value, so a
stiffness could be drawn negative; cut at +- 4 standard deviations the distribution keeps
99.994 % of its mass and has ends that can be checked against what the key allows. Those ends
(the support) must lie inside the plausible range the schema knows for the key and must not be
negative (every number of a vehicle file is >= 0).

This module reads and checks the entries against the file they sit in; it knows the schema only
through the ``spec_of`` function it is handed (:func:`ridesim.vehicle.schema.schema_entry`), so
that the schema can check a file's entries with the rest of the file without an import circle.
The public face is :mod:`ridesim.vehicle.uncertain`, which also builds the vehicle at each entry's
ends.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError, ParameterError
from ..parameters import DISTRIBUTIONS, ENTRY_KEYS, uncertain_entries
from .tables import NUMBER
from .values import get_value

#: Normal and lognormal entries are cut at this many standard deviations (of X, or of ln X).
TRUNCATION = 4.0
#: The probability mass a truncated normal keeps, erf(4 / sqrt 2) = 0.999937.
KEPT_MASS = math.erf(TRUNCATION / math.sqrt(2.0))
_FORMS = {"uniform": "[low, high]", "percent": "P", "normal": "[mean, sd]",
          "lognormal": "[median, sigma]"}


def _num(value: float) -> str:
    return f"{value:.10g}"


@dataclass(frozen=True)
class UncertainParameter:
    """One entry of an ``[uncertain]`` table, checked.

    ``distribution`` is ``"uniform"``, ``"normal"`` or ``"lognormal"`` (a ``percent`` entry is
    stored as the uniform it means, ``given`` saying so); ``parameters`` are (low, high), (mean, sd)
    or (median, sigma) in the key's SI ``unit`` (sigma is of ln X, dimensionless); ``nominal`` is
    the file's own value (it need not lie inside a uniform's range: it is recorded, not refused);
    ``given`` is the entry as written (``"percent = 20"``).
    """

    key: str
    distribution: str
    parameters: tuple
    source: str
    unit: str
    nominal: float
    given: str

    def ppf(self, u) -> np.ndarray:
        """The values at unit-interval quantiles ``u`` (array-like, 0 <= u <= 1; 0 and 1 give the
        support's ends), the truncation included: a sampler's points mapped to this parameter."""
        from scipy.special import ndtr, ndtri

        q = np.asarray(u, dtype=float)
        if not np.all((q >= 0.0) & (q <= 1.0)):   # NaN fails both
            raise InputError(f"{self.key}: quantiles must lie in 0..1, got {q[~((q >= 0) & (q <= 1))][:3]}")
        a, b = self.parameters
        if self.distribution == "uniform":
            return a + q * (b - a)
        lo = ndtr(-TRUNCATION)
        z = np.clip(ndtri(lo + q * (1.0 - 2.0 * lo)), -TRUNCATION, TRUNCATION)
        if self.distribution == "normal":
            return a + b * z
        return a * np.exp(b * z)

    def support(self) -> tuple[float, float]:
        """The smallest and largest value :meth:`ppf` can return."""
        return _support(self.distribution, self.parameters)

    def describe(self) -> str:
        """One line for tables: ``uniform 0.05-0.3 [-], assumed``."""
        a, b = self.parameters
        if self.distribution == "uniform":
            what = f"uniform {a:g}-{b:g} [{self.unit}]"
            if self.given.startswith("percent"):
                what += f" (+-{self.given.split('=')[1].strip()} % of {self.nominal:g})"
        elif self.distribution == "normal":
            what = f"normal mean {a:g} sd {b:g} [{self.unit}] cut at +-{TRUNCATION:g} sd"
        else:
            what = f"lognormal median {a:g} [{self.unit}] sigma {b:g} cut at +-{TRUNCATION:g} sigma"
        return f"{what}, {self.source}"

    def to_dict(self) -> dict:
        """JSON-ready form (the support and truncation included, so a reader needs no code)."""
        low, high = self.support()
        return {"key": self.key, "distribution": self.distribution,
                "parameters": [float(p) for p in self.parameters], "source": self.source,
                "unit": self.unit, "nominal": self.nominal, "given": self.given,
                "support": [low, high],
                "truncation_sd": None if self.distribution == "uniform" else TRUNCATION}


def _support(distribution: str, parameters: tuple) -> tuple[float, float]:
    a, b = parameters
    if distribution == "uniform":
        return float(a), float(b)
    if distribution == "normal":
        return a - TRUNCATION * b, a + TRUNCATION * b
    return a * math.exp(-TRUNCATION * b), a * math.exp(TRUNCATION * b)


def _finite(value) -> bool:
    return (isinstance(value, (int, float)) and not isinstance(value, bool)
            and math.isfinite(float(value)))


def _pair(name: str, value, where: str, errors: list) -> tuple | None:
    """The two finite numbers of a ``uniform``/``normal``/``lognormal`` entry, or None."""
    if not isinstance(value, list) or len(value) != 2 or not all(_finite(v) for v in value):
        errors.append(f"{where}: {name} must be {_FORMS[name]}, two finite numbers, got {value!r}")
        return None
    return float(value[0]), float(value[1])


def _distribution(name: str, value, nominal: float, where: str, errors: list):
    """(distribution, parameters, given) of one entry's distribution keyword, or None."""
    if name == "percent":
        if not _finite(value) or not 0.0 < value < 100.0:
            errors.append(f"{where}: percent must be a number between 0 and 100 (exclusive), the "
                          f"relative half-width in %, got {value!r}")
            return None
        if nominal == 0.0:
            errors.append(f"{where}: percent of the file's value 0 is no range; give "
                          "uniform = [low, high]")
            return None
        p = float(value) / 100.0
        return "uniform", (nominal * (1.0 - p), nominal * (1.0 + p)), f"percent = {_num(value)}"
    pair = _pair(name, value, where, errors)
    if pair is None:
        return None
    a, b = pair
    given = f"{name} = [{_num(a)}, {_num(b)}]"
    if name == "uniform":
        if a == b:
            errors.append(f"{where}: uniform = {value!r} is an empty range (low = high); to keep the "
                          "value fixed leave the key out of [uncertain]")
            return None
        if a > b:
            errors.append(f"{where}: uniform = {value!r} is reversed (low {a:g} > high {b:g}); give "
                          "[low, high]")
            return None
    elif b <= 0.0:
        what = "sd" if name == "normal" else "sigma"
        errors.append(f"{where}: {name} = {value!r}: {what} must be > 0, got {b:g}")
        return None
    elif name == "lognormal" and a <= 0.0:
        errors.append(f"{where}: lognormal = {value!r}: the median must be > 0, got {a:g}")
        return None
    return name, pair, given


def _bound_problems(where: str, key: str, dist: str, params: tuple, unit: str, rng) -> list[str]:
    """The support's ends against the key's allowed values (>= 0, and its plausible range)."""
    low, high = _support(dist, params)
    lo = max(0.0, rng[0]) if rng else 0.0
    hi = rng[1] if rng else math.inf
    allowed = (f"the plausible range of {key} is {rng[0]:g} to {rng[1]:g} [{unit}]" if rng
               else f"{key} must not be negative")
    end = {"uniform": ("low", "high"), "normal": ("mean - 4 sd", "mean + 4 sd"),
           "lognormal": ("median exp(-4 sigma)", "median exp(+4 sigma)")}[dist]
    out = []
    a = params[0]
    if low < lo:
        text = (f"{where}: its low end ({end[0]}) is {low:g} [{unit}], "
                + ("below zero" if low < 0.0 else f"below {lo:g}") + f"; {allowed}")
        if dist == "normal":
            text += (f": a normal reaching below {lo:g} would draw impossible values; use "
                     "lognormal = [median, sigma] (always > 0)"
                     + (f" or sd <= {(a - lo) / TRUNCATION:g}" if a > lo else ""))
        elif dist == "lognormal" and a > lo > 0.0:
            text += f": use sigma <= {math.log(a / lo) / TRUNCATION:g}"
        out.append(text)
    if high > hi:
        text = f"{where}: its high end ({end[1]}) is {high:g} [{unit}], above {hi:g}; {allowed}"
        if dist == "normal" and a < hi:
            text += f": use sd <= {(hi - a) / TRUNCATION:g}"
        elif dist == "lognormal" and a < hi:
            text += f": use sigma <= {math.log(hi / a) / TRUNCATION:g}"
        out.append(text)
    return out


def read_entries(table, data: dict, spec_of, errors: list) -> list[UncertainParameter]:
    """Check the ``[uncertain]`` table ``table`` of the vehicle dictionary ``data``; append each
    problem to ``errors`` (naming its key) and return the entries that passed, in the file's order.

    ``spec_of(key)`` gives a dotted key's schema entry ``(kind, required, unit, range)`` or None.
    Checked here: the layout (:func:`ridesim.parameters.uncertain_entries`); each entry's keys,
    one distribution and a non-empty source; the key held by the file as a number
    (:func:`~ridesim.vehicle.values.get_value`) and known to the schema as one; the distribution's
    own numbers; and its support against the key's bounds. Not checked here: the vehicle at the
    support's ends (:func:`ridesim.vehicle.uncertain.read_uncertain` builds those).
    """
    entries, layout = uncertain_entries(table)
    errors.extend(layout)
    out = []
    for key, entry in entries.items():
        where = f"[uncertain] {key}"
        if not isinstance(entry, dict):
            errors.append(f"{where} = {entry!r} is not an entry: write {{ uniform = [low, high] | "
                          "percent = P | normal = [mean, sd] | lognormal = [median, sigma], "
                          'source = "..." }')
            continue
        n0 = len(errors)
        unknown = [k for k in entry if k not in ENTRY_KEYS]
        if unknown:
            errors.append(f"{where}: {', '.join(map(str, unknown))} "
                          f"{'is not a known key' if len(unknown) == 1 else 'are not known keys'}; "
                          f"allowed: {', '.join(ENTRY_KEYS)} (one distribution and the source)")
        given = [k for k in DISTRIBUTIONS if k in entry]
        if len(given) != 1:
            errors.append(f"{where} gives {' and '.join(given) if given else 'no distribution'}: "
                          "give exactly one of " + ", ".join(f"{k} = {f}" for k, f in _FORMS.items()))
        source = entry.get("source")
        if not isinstance(source, str) or not source.strip():
            errors.append(f"{where}: source is {'missing' if source is None else f'{source!r}'}: "
                          'cite where the spread comes from, or write "assumed" (or "assumed: why")')
        try:
            nominal = get_value(data, key)
        except ParameterError as exc:
            errors.append(f"{where}: {exc}")
            continue
        spec = spec_of(key)
        if spec is None or spec[0] != NUMBER:
            what = "a key the schema does not know" if spec is None else f"a {spec[0]} key"
            errors.append(f"{where}: {key} is {what}, not a number of the vehicle that can vary "
                          "continuously")
            continue
        if len(given) != 1:
            continue
        unit, rng = spec[2], spec[3]
        dist = _distribution(given[0], entry[given[0]], nominal, where, errors)
        if dist is None:
            continue
        errors.extend(_bound_problems(where, key, dist[0], dist[1], unit, rng))
        if len(errors) == n0:
            out.append(UncertainParameter(key=key, distribution=dist[0], parameters=dist[1],
                                          source=source.strip(), unit=unit, nominal=nominal,
                                          given=dist[2]))
    return out

"""Test functions whose Sobol indices are known in closed form, evaluated like a vehicle study.

They take the place of :class:`~ridesim.sensitivity.outputs.VehicleOutputs` in a
:class:`~ridesim.sensitivity.design.Study` (the same sampling, tasks, sweep engine, file and
analysis), so that the whole path is checked against exact values:

``ishigami``
    Y = sin x1 + a sin^2 x2 + b x3^4 sin x1 with x_i uniform on (-pi, pi), a = 7, b = 0.1
    (Ishigami and Homma 1990; the indices as in Saltelli et al., *Global Sensitivity Analysis:
    The Primer*, 2008): S1 = 0.3139, S2 = 0.4424, S3 = 0, ST1 = 0.5576, ST2 = 0.4424,
    ST3 = 0.2437 (:func:`ishigami_indices`).
``linear``
    Y = sum c_i x_i with independent x_i: S_i = ST_i = c_i^2 Var x_i / sum_j c_j^2 Var x_j
    (:func:`linear_indices`, the variances of the parameters' own distributions).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: The Ishigami function's constants (Ishigami and Homma 1990; Saltelli et al. 2008).
ISHIGAMI_A, ISHIGAMI_B = 7.0, 0.1


def ishigami(x1, x2, x3, a: float = ISHIGAMI_A, b: float = ISHIGAMI_B):
    return np.sin(x1) + a * np.sin(x2) ** 2 + b * x3 ** 4 * np.sin(x1)


def ishigami_indices(a: float = ISHIGAMI_A, b: float = ISHIGAMI_B) -> dict:
    """Exact first-order and total indices of the Ishigami function on (-pi, pi)^3.

    V1 = (1 + b pi^4 / 5)^2 / 2, V2 = a^2 / 8, V13 = b^2 pi^8 (1/18 - 1/50), V = V1 + V2 + V13."""
    pi4 = math.pi ** 4
    v1 = 0.5 * (1.0 + b * pi4 / 5.0) ** 2
    v2 = a * a / 8.0
    v13 = b * b * pi4 * pi4 * (1.0 / 18.0 - 1.0 / 50.0)
    v = v1 + v2 + v13
    return {"S1": (v1 / v, v2 / v, 0.0), "ST": ((v1 + v13) / v, v2 / v, v13 / v)}


def distribution_variance(p) -> float:
    """Variance of an uncertain parameter's distribution (uniform, or normal / lognormal
    truncated at +-4 sd as :mod:`ridesim.vehicle.uncertain` defines them), in closed form."""
    from scipy import stats

    if p.distribution == "uniform":
        lo, hi = p.parameters
        return (hi - lo) ** 2 / 12.0
    if p.distribution == "normal":
        mean, sd = p.parameters
        return float(stats.truncnorm(-4.0, 4.0, loc=mean, scale=sd).var())
    median, sigma = p.parameters   # lognormal: m exp(sigma Z), Z standard normal on (-4, 4)
    phi = stats.norm

    def moment(t):   # E exp(t Z) of the truncated Z
        return math.exp(0.5 * t * t) * (phi.cdf(4.0 - t) - phi.cdf(-4.0 - t)) \
            / (phi.cdf(4.0) - phi.cdf(-4.0))
    return median ** 2 * (moment(2.0 * sigma) - moment(sigma) ** 2)


def linear_indices(coefficients, parameters) -> dict:
    """Exact indices of Y = sum c_i x_i (first-order equal to total)."""
    parts = np.array([c * c * distribution_variance(p) for c, p in zip(coefficients, parameters)])
    s = tuple(float(v) for v in parts / parts.sum())
    return {"S1": s, "ST": s}


@dataclass(frozen=True)
class Analytic:
    """A closed-form test function as a study's evaluator (same protocol as VehicleOutputs)."""

    function: str                 #: "ishigami" or "linear"
    keys: tuple                   #: the parameters' keys, in the function's argument order
    coefficients: tuple = ()      #: linear: c_i

    @property
    def names(self) -> tuple:
        return (f"{self.function}",)

    def units(self) -> tuple:
        return ("-",)

    def definition(self) -> dict:
        return {"kind": "analytic", "function": self.function, "keys": list(self.keys),
                "coefficients": list(self.coefficients)}

    def seconds_per_sample(self) -> float:
        return 1e-5

    def evaluate(self, samples) -> tuple[np.ndarray, np.ndarray]:
        x = np.array([[s[k] for k in self.keys] for s in samples], dtype=float).reshape(-1, len(self.keys))
        if self.function == "ishigami":
            y = ishigami(x[:, 0], x[:, 1], x[:, 2])
        else:
            y = x @ np.asarray(self.coefficients, dtype=float)
        return y[:, None], np.zeros((len(samples), 1), dtype=np.int8)

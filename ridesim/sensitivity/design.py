"""A study's definition and its samples: which parameters, which method, how many samples.

Sampling is SALib's (Herman and Usher, JOSS 2017; Iwanaga et al., SESMO 2022), on the unit
hypercube; each parameter's values are its distribution's quantiles of those points
(:meth:`ridesim.vehicle.uncertain.UncertainParameter.ppf`), so every distribution goes through one
sampler and the indices are those of the parameters as distributed:

``sobol``
    Saltelli's extension of the Sobol' sequence (``SALib.sample.sobol``, scrambled, seeded):
    N (d + 2) samples for first-order and total indices of d parameters, N a power of 2. The
    design of N is the first rows of the design of 2N (the sequence is extensible), so a study
    can be extended without losing what it computed (:func:`Study.extended`).
``morris``
    Morris's elementary effects (``SALib.sample.morris``, ``levels`` grid levels): r (d + 1)
    samples for r trajectories; a screening of many parameters at a fraction of the cost.

A study's :meth:`~Study.key` is the hash of everything that defines its rows (the evaluator, the
parameters, the method, the seed, and for Morris the trajectories), so that a file resumed or
extended holds only rows of the same study.
"""

from __future__ import annotations

import hashlib
import json
import math
import warnings
from dataclasses import dataclass, replace

import numpy as np

from ..errors import InputError

METHODS = ("sobol", "morris", "uncertainty")
#: Largest number of samples of one study (rows of its file); the size estimate refuses before.
MAX_SAMPLES = 2_000_000
#: Morris grid levels (SALib's default, an even number so that the jump is half the grid).
MORRIS_LEVELS = 4


def _salib():
    try:
        import SALib  # noqa: F401
    except ImportError:
        raise InputError('sensitivity studies need SALib, which is not installed: '
                         'pip install -e ".[sensitivity]"  (or: pip install "SALib>=1.5")') from None


@dataclass(frozen=True)
class Study:
    """One global sensitivity study (module docstring).

    ``model``: the evaluator (:class:`~ridesim.sensitivity.outputs.VehicleOutputs` or
    :class:`~ridesim.sensitivity.analytic.Analytic`); ``parameters``: its uncertain parameters
    (:class:`~ridesim.vehicle.uncertain.UncertainParameter`); ``samples``: N (Sobol, a power of
    2) or the trajectories r (Morris); ``seed``: the sampler's scrambling and the bootstrap's.
    """

    model: object
    parameters: tuple
    method: str = "sobol"
    samples: int = 256
    seed: int = 1
    levels: int = MORRIS_LEVELS

    def __post_init__(self):
        if self.method not in METHODS:
            raise InputError(f"method {self.method!r}: choose {' or '.join(METHODS)}")
        if not self.parameters:
            raise InputError("a study needs at least one uncertain parameter (an [uncertain] "
                             "table in the vehicle file)")
        keys = [p.key for p in self.parameters]
        if len(set(keys)) != len(keys):
            raise InputError(f"a parameter is given twice: {keys}")
        n = self.samples
        if isinstance(n, bool) or not isinstance(n, int) or n < 2:
            raise InputError(f"samples {n!r}: give a whole number >= 2")
        if self.method in ("sobol", "uncertainty") and n & (n - 1):
            raise InputError(f"samples {n}: a Sobol' design needs a power of 2 (e.g. "
                             f"{1 << max(1, n.bit_length() - 1)} or {1 << n.bit_length()})")
        if self.method == "morris" and len(self.parameters) < 2:
            raise InputError("Morris screening needs at least two parameters")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise InputError(f"seed {self.seed!r}: give a whole number >= 0")

    @property
    def dimension(self) -> int:
        return len(self.parameters)

    @property
    def rows(self) -> int:
        """Number of samples (evaluations of the model)."""
        d = self.dimension
        return self.samples * {"sobol": d + 2, "morris": d + 1, "uncertainty": 1}[self.method]

    def problem(self) -> dict:
        """SALib's problem on the unit hypercube."""
        return {"num_vars": self.dimension, "names": [p.key for p in self.parameters],
                "bounds": [[0.0, 1.0]] * self.dimension}

    def definition(self) -> dict:
        """JSON-ready: the evaluator, parameters, method, samples, seed."""
        return {"model": self.model.definition(), "parameters": [p.to_dict() for p in self.parameters],
                "method": self.method, "samples": self.samples, "seed": self.seed,
                "levels": self.levels if self.method == "morris" else None}

    def key(self) -> str:
        """Hash of what defines the rows (a Sobol' study's N excluded: its rows are a prefix)."""
        d = self.definition()
        if self.method != "morris":
            d.pop("samples")
        return hashlib.sha1(json.dumps(d, sort_keys=True, default=str).encode()).hexdigest()[:16]

    def extended(self, samples: int) -> "Study":
        """The same study with more samples (Sobol': its rows begin with this one's)."""
        return replace(self, samples=samples)

    def unit_samples(self) -> np.ndarray:
        """The design on the unit hypercube, (rows, d)."""
        _salib()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")   # SALib's notes on sample sizes and its pandas use
            if self.method == "sobol":
                from SALib.sample import sobol

                u = sobol.sample(self.problem(), self.samples, calc_second_order=False,
                                 seed=self.seed)
            elif self.method == "uncertainty":
                from scipy.stats import qmc

                u = qmc.Sobol(self.dimension, scramble=True, seed=self.seed).random(self.samples)
            else:
                from SALib.sample import morris

                u = morris.sample(self.problem(), self.samples, num_levels=self.levels,
                                  seed=self.seed)
        return np.asarray(u, dtype=float)

    def values(self, unit: np.ndarray) -> np.ndarray:
        """The parameters' values at unit-hypercube points (rows, d). Morris's grid reaches 0 and
        1, which are taken as the support's ends (the distributions are truncated)."""
        u = np.clip(unit, 0.0, 1.0)
        return np.column_stack([p.ppf(u[:, j]) for j, p in enumerate(self.parameters)])

    def seconds(self) -> float:
        """Estimated computing time [s] on one core."""
        return self.rows * self.model.seconds_per_sample()


def check_size(study: Study, budget_bytes: float | None = None):
    """Refuse a study too large for this machine, on its estimate, before anything is written:
    its rows beyond :data:`MAX_SAMPLES`, or its arrays (unit and value samples, outputs and
    notes, each held twice while analysed) beyond the memory available."""
    from ..values import available_memory, bytes_text

    m = len(study.model.names)
    rows, d = study.rows, study.dimension
    need = 8.0 * rows * (2 * d + m) * 2 + rows * m
    budget = (available_memory() or None) if budget_bytes is None else budget_bytes
    if rows > MAX_SAMPLES or (budget is not None and need > 0.5 * budget):
        where = (f"its arrays need about {bytes_text(need)} against {bytes_text(budget)} "
                 "available" if budget is not None else "")
        per = {"sobol": "d + 2", "morris": "d + 1", "uncertainty": "1"}[study.method]
        raise InputError(f"the study has {rows:,} samples ({study.samples} x {per} with d = {d}; "
                         f"{where or 'too many'}; at most {MAX_SAMPLES:,} samples): give fewer "
                         "--samples or fewer parameters (Morris screening first)")
    return need


def sobol_samples_for(width: float, pilot_width: float, pilot_samples: int) -> int:
    """The Sobol' N (a power of 2) whose interval half-width is expected to be ``width``, from a
    pilot's ``pilot_width`` at ``pilot_samples``: the bootstrap interval shrinks as 1/sqrt(N)."""
    if not (width > 0 and pilot_width > 0):
        return pilot_samples
    n = pilot_samples * (pilot_width / width) ** 2
    return max(pilot_samples, 1 << max(1, math.ceil(math.log2(n))))

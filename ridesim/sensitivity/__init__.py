"""Global sensitivity and uncertainty of a vehicle's outputs over its uncertain parameters.

The stages, each using the ones before it through their public names:

1. :mod:`~ridesim.sensitivity.outputs`: what a sample computes (ride indices, critical speeds,
   running-safety maxima) and :class:`VehicleOutputs`, the evaluator of a vehicle's samples;
   :mod:`~ridesim.sensitivity.analytic`: closed-form test functions with the same protocol.
2. :mod:`~ridesim.sensitivity.design`: :class:`Study` (parameters, method, samples, seed) and its
   design on the unit hypercube (SALib).
3. :mod:`~ridesim.sensitivity.engine`: :func:`run_study`, the samples in tasks through the sweep
   engine (:func:`ridesim.run.sweep.run_tasks`), stored as they complete
   (:mod:`ridesim.store.study`), resumable.
4. :mod:`~ridesim.sensitivity.analyse`: Sobol' indices or Morris screening with bootstrap
   intervals, and each output's distribution.

The uncertain parameters come from a vehicle file's ``[uncertain]`` table
(:mod:`ridesim.vehicle.uncertain`); docs/uncertainty.md describes the whole.
"""

from .analyse import analyse, ranking  # noqa: F401
from .analytic import Analytic, ishigami_indices, linear_indices  # noqa: F401
from .design import METHODS, Study, check_size  # noqa: F401
from .engine import StudyResult, run_study  # noqa: F401
from .outputs import KINDS, Output, VehicleOutputs, outputs_of  # noqa: F401

"""A run, stage by stage: vehicle + track + speed -> rated outputs and ride indices.

A run passes these modules in order; each uses only the ones above it in this list, through their
public names:

1. :mod:`~ridesim.run.spec`: the contract. :class:`RunSpec` (one run: vehicle and load case,
   track, speed, duration, step, points, methods, direction), :class:`RunResult`, the checks of a
   definition on its own, the defaults; :mod:`~ridesim.run.size` the sweep's size estimate.
2. :mod:`~ridesim.run.system`: the vehicle and load case resolved, the system built and cached
   (vertical: EI calibrated on the vehicle's own file, so that tare and loaded share the body
   structure; lateral: at the run's speed), the evaluation points named, the lateral stability
   guard.
3. :mod:`~ridesim.run.inputs`: the track inputs of either direction: a named spectrum synthesised
   on the time grid at each wheelset (``realisation="wheel-fft"``) or realised along the track and
   splined (``"profile"``), or a measured profile band-limited and splined.
4. :mod:`~ridesim.run.step`: the batch's inputs stacked and stepped together (Newmark average
   acceleration from the static equilibrium on the track at t = 0).
5. :mod:`~ridesim.run.evaluate`: after the first ``settle`` seconds, the Sperling ride index of the
   rated accelerations at each point with each method, and the exact frequency-domain value for
   the same spectrum and band (named-spectrum runs), the check on the time-domain one.
6. :mod:`~ridesim.run.model`: the **model contract** (``group``, ``check``, ``prepare``, ``step``,
   ``fd_ride_index``) and its two linear implementations; :mod:`~ridesim.run.check` checks a whole
   sweep through it before anything runs.

On top, :mod:`ridesim.run.sweep` plans the batches and runs them here or on an executor, handing each
result to the store (:mod:`ridesim.store`) beside it; design, studies and the CLI use these stages
through the names below. ``docs/architecture.md`` shows the whole layout.
"""

from .check import check_runs  # noqa: F401
from .evaluate import FD_FREQUENCIES, frequency_domain_ride_index, ride_indices  # noqa: F401
from .inputs import (LATERAL_COMPONENTS, PLAUSIBLE_PROFILE_RMS, check_lateral_track,  # noqa: F401
                     check_plausible_profile, check_track, profile_duration, track_inputs)
from .model import MODELS, LinearModel, NonlinearLateralModel, PreparedRun, model_for  # noqa: F401
from .size import available_memory, bytes_text, duration_text, estimate_sweep  # noqa: F401
from .spec import (CONTACT_MODELS, DEFAULT_BAND, DEFAULT_DT, DEFAULT_DURATION, DEFAULT_POINTS,  # noqa: F401
                   DEFAULT_SETTLE, DEFAULT_SPEEDS_KMH, DEFAULT_TRACK, DIRECTIONS, LOAD_CASES,
                   REALISATIONS, RunResult, RunSpec, check_spec, sweep_specs)
from .system import (check_stable, evaluation_positions, resolve_load_case,  # noqa: F401
                     system_for, vehicle_for)

"""The run's contract: what defines a run (:class:`RunSpec`), what it gives (:class:`RunResult`),
the checks of a definition on its own, and the defaults.

This stage imports nothing of ridesim but its errors and version: every later stage takes a
:class:`RunSpec` and none of them changes it. What a run does with it is said in
:mod:`ridesim.run`.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import __version__
from ..errors import InputError

#: RDSO oscillation-trial speeds (paper, Sec. 4): 110-180 km/h in 10 km/h steps.
DEFAULT_SPEEDS_KMH = tuple(range(110, 181, 10))
#: Default track: ORE B176 high irregularity, as used by a published LHB-rake model validated
#: against RDSO measurements (Jha and Gokhale, WIT Press; docs/references.md#track).
DEFAULT_TRACK = "ore-b176-high"
DEFAULT_POINTS = ("front-bogie", "centre", "rear-bogie")
#: Default wavelength band [m] of the track input: 1-100 m, so that at every trial speed
#: (110-180 km/h, 30.6-50 m/s) the wheel inputs cover the whole Sperling band 0.5-30 Hz
#: (V / 1 m >= 30.6 Hz; V / 100 m <= 0.5 Hz). The spectra's own default (2-100 m) would leave
#: the inputs empty above V / 2 m, 15-25 Hz, where the coupled bending modes are.
DEFAULT_BAND = (1.0, 100.0)
#: Evaluated duration [s]: twelve 5 s blocks.
DEFAULT_DURATION = 60.0
#: Start transient dropped before evaluation [s]: the slowest mode (body bounce, ~0.9 Hz, zeta ~0.3)
#: decays by e^-9 in 5 s.
DEFAULT_SETTLE = 5.0
DEFAULT_DT = 1e-3
LOAD_CASES = ("tare", "loaded")
#: Lowest speed of a run [km/h]: at 1 km/h a 60 s run covers 17 m of track, and the wheel inputs
#: of the default 1-100 m band lie at 0.003-0.3 Hz, below the Sperling band (0.5-30 Hz).
MIN_SPEED_KMH = 1.0
DIRECTIONS = ("vertical", "lateral")
#: How a named spectrum becomes wheel inputs. "wheel-fft" (default since 0.2): synthesised on the
#: time grid at the wheels (:func:`ridesim.track.excitation.spectrum_wheel_inputs`); "profile" (the
#: default before): a profile realised along the track (harmonic sum, or inverse FFT for very
#: long sections) and interpolated under each wheelset with a cubic spline. Same spectrum and
#: statistics; for one seed the two give different realisations.
REALISATIONS = ("wheel-fft", "profile")
#: Contact models of a lateral run: the linear coach on its linearised contact (the default), or
#: the nonlinear coach on the wheel-rail table (:mod:`ridesim.nonlinear`).
CONTACT_MODELS = ("linear", "nonlinear")


#: Revision of the nonlinear coach's equations, part of a nonlinear run's key: 2 since issue 30
#: (wheelset spin, the weight's moment in the wheel loads, f23 with the file's f22 ratio), 3 since
#: issue 31 (elastic multi-point normal contact on profiles by default).
NONLINEAR_MODEL_REVISION = 3


@dataclass(frozen=True)
class RunSpec:
    """Everything that defines one run (and so its identity in a result file)."""

    vehicle: str = "lhb-tare"                 #: preset name or parameter-file path
    load: str = "tare"                        #: "tare" or "loaded" (see :func:`resolve_load_case`)
    track: str = DEFAULT_TRACK                #: spectrum name or spectrum-table path
    profile: str | None = None                #: measured-profile CSV instead of a spectrum
    speed_kmh: float = 160.0                  #: [km/h]
    duration: float = DEFAULT_DURATION        #: evaluated duration [s] (after ``settle``)
    settle: float = DEFAULT_SETTLE            #: dropped start [s]
    dt: float = DEFAULT_DT                    #: time step [s]
    seed: int = 1                             #: track realisation seed
    band: tuple | None = DEFAULT_BAND         #: wavelength band (min, max) [m]; None: spectrum default
    points: tuple = DEFAULT_POINTS            #: evaluation points (names or metres from the front end)
    methods: tuple = ("spectral",)            #: ride-index methods of :func:`ridesim.comfort.sperling`
    block: float = 5.0                        #: ride-index block length [s]
    equipment: str | None = None              #: override mounting: elastic, rigid, none
    keep_states: bool = False                 #: also keep every DOF's history
    direction: str = "vertical"               #: "vertical" or "lateral"
    realisation: str = "wheel-fft"            #: named-spectrum track inputs, see REALISATIONS
    #: lateral runs: the contact from profiles instead of the vehicle file's, as sorted
    #: (name, value) pairs of :func:`ridesim.contact.resolve_contact` (wheel, rail, inclination,
    #: gauge [m]); () for the file's own contact
    contact: tuple = ()
    #: lateral runs: "linear" or "nonlinear" (:data:`CONTACT_MODELS`)
    contact_model: str = "linear"
    #: nonlinear runs: the wheel-rail friction coefficient (None: the model's default)
    friction: float | None = None
    #: lateral runs in curves (issue 32): the track's design geometry as sorted (name, value)
    #: pairs: ("file", path) and ("sha256", its hash) of a section file, or ("cant_mm", h) and
    #: ("radius_m", R) of one steady curve (:mod:`ridesim.run.curving`); () on tangent track
    alignment: tuple = ()
    #: the vehicle file's numbers replaced, as sorted (dotted key, value) pairs
    #: (:mod:`ridesim.vehicle.values`; a sample of an uncertainty study, issue 33); () for the
    #: file as it is
    vehicle_values: tuple = ()

    def key(self) -> str:
        """Stable hash of the definition: equal keys mean the same run (used by ``--resume``)."""
        d = dataclasses.asdict(self)
        d["keep_states"] = False  # storing more does not change the run
        if d["direction"] == "vertical":
            del d["direction"]    # a vertical run keeps the key it had before lateral runs existed
        if d["realisation"] == "profile" or d["profile"] is not None:
            del d["realisation"]  # the method of files written before 0.2 keeps their keys
        if not d["contact"]:
            del d["contact"]      # a run on the file's own contact keeps the key it had
        if d["contact_model"] == "linear":
            del d["contact_model"]   # so does a linear run
        else:
            # the nonlinear model's revision: runs made before issue 30 (no wheelset spin, no W y
            # in the wheel loads, f23 at the table's own level) are not taken for today's
            d["nonlinear_model"] = NONLINEAR_MODEL_REVISION
        if d["friction"] is None:
            del d["friction"]
        if not d["alignment"]:
            del d["alignment"]    # a run on tangent track keeps the key it had before curving
        if not d["vehicle_values"]:
            del d["vehicle_values"]   # so does a run of the file as it is
        return hashlib.sha1(json.dumps(d, sort_keys=True, default=list).encode()).hexdigest()[:16]

    def name(self) -> str:
        """Readable, unique run name: vehicle, load, speed, seed (and the key's start)."""
        veh = Path(self.vehicle).stem if self.vehicle.endswith(".toml") else self.vehicle
        veh = re.sub(r"[^A-Za-z0-9._+-]+", "-", veh).strip(".") or "vehicle"  # one HDF5 name, no "/"
        lat = ("_lat" if self.direction == "lateral" else "") + ("nl" if self.contact_model == "nonlinear" else "")
        return f"{veh}_{self.load}{lat}_v{self.speed_kmh:g}_s{self.seed}_{self.key()[:6]}"


@dataclass
class RunResult:
    """The outcome of one run: time histories, ride indices and what made them."""

    spec: RunSpec
    t: np.ndarray                  #: [s], evaluated part only (t = 0 at the end of settling)
    eta: np.ndarray                #: (4, nt) wheel displacement inputs [m]
    eta_dot: np.ndarray            #: (4, nt) wheel velocity inputs [m/s]
    acc: np.ndarray                #: (p, nt) vertical car-body acceleration at the points [m/s^2]
    disp: np.ndarray               #: (p, nt) vertical car-body displacement at the points [m]
    positions: np.ndarray          #: (p,) point positions [m from the front end]
    ride_indices: list             #: dicts: position, x_m, direction, method, max, mean, p95, values
    ride_index_fd: dict            #: position -> frequency-domain Wz (spectral), or {}
    vehicle: dict                  #: resolved vehicle parameters
    track: dict                    #: track definition (spectrum/profile, band, seed, method, dx)
    system: dict                   #: EI, calibration, DOF labels
    q: np.ndarray | None = None    #: (n, nt) all DOFs, when kept
    #: further histories of the model by name: dict(data=(k, nt) array, units=..., description=...)
    extra: dict = field(default_factory=dict)
    #: scalar results of the model by name (e.g. a safety quantity's maximum)
    quantities: dict = field(default_factory=dict)
    # (a sweep run with ``histories=False`` leaves t, eta, eta_dot, acc and disp with 0 samples)
    software_version: str = __version__
    meta: dict = field(default_factory=dict)

    @property
    def fs(self) -> float:
        return 1.0 / self.spec.dt

    def summary_rows(self) -> list[dict]:
        """One row per (position, method): the values the summary table and ``compare`` use."""
        rows = []
        for r in self.ride_indices:
            rows.append(dict(run=self.spec.name(), speed_kmh=self.spec.speed_kmh, load=self.spec.load,
                             seed=self.spec.seed, direction=r["direction"], position=r["position"],
                             x_m=r["x_m"], method=r["method"], ride_index=r["mean"], max=r["max"],
                             p95=r["p95"], ride_index_fd=self.ride_index_fd.get(r["position"], np.nan)))
        return rows


def check_spec(spec: RunSpec):
    """Refuse a run definition whose values are impossible on their own (before any stage runs).

    Raises
    ------
    InputError
        Naming the value and what is allowed.
    """
    if not (np.isfinite(spec.speed_kmh) and spec.speed_kmh > 0):
        raise InputError(f"speed {spec.speed_kmh!r} km/h: speeds must be > 0 km/h")
    if spec.speed_kmh > 500:
        raise InputError(f"speed {spec.speed_kmh:g} km/h is beyond any railway coach (limit 500 km/h)")
    if spec.speed_kmh < MIN_SPEED_KMH:
        raise InputError(f"speed {spec.speed_kmh:g} km/h: speeds must be at least {MIN_SPEED_KMH:g} "
                         "km/h (slower, a run covers a few metres of track and its inputs lie far "
                         "below the ride-comfort band)")
    if not (np.isfinite(spec.dt) and 0 < spec.dt <= 0.01):
        raise InputError(f"dt = {spec.dt!r} s: the time step must be > 0 and <= 0.01 s (1 ms is the default)")
    if not (np.isfinite(spec.duration) and spec.duration >= spec.block):
        raise InputError(f"duration {spec.duration!r} s: it must be at least one ride-index block "
                         f"({spec.block:g} s)")
    if not spec.settle >= 0:
        raise InputError(f"settle = {spec.settle!r} s must be >= 0")
    if not spec.points:
        raise InputError("give at least one evaluation point")
    if spec.direction not in DIRECTIONS:
        raise InputError(f"direction {spec.direction!r}: choose one of {', '.join(DIRECTIONS)}")
    if spec.realisation not in REALISATIONS:
        raise InputError(f"realisation {spec.realisation!r}: choose one of {', '.join(REALISATIONS)}")
    if spec.contact and spec.direction != "lateral":
        raise InputError("a contact from profiles (--wheel, --rail, --inclination, --gauge) is for "
                         "lateral runs: the vertical model has no wheel-rail geometry")
    if spec.contact_model not in CONTACT_MODELS:
        raise InputError(f"contact model {spec.contact_model!r}: choose one of {', '.join(CONTACT_MODELS)}")
    if spec.contact_model == "nonlinear" and spec.direction != "lateral":
        raise InputError("the nonlinear contact (--contact nonlinear) is for lateral runs: the "
                         "vertical model has no wheel-rail geometry")
    if spec.friction is not None:
        if spec.contact_model != "nonlinear":
            raise InputError(f"friction {spec.friction!r}: only the nonlinear contact "
                             "(--contact nonlinear) has a friction coefficient; the linear creep "
                             "forces do not saturate")
        if not (isinstance(spec.friction, (int, float)) and np.isfinite(spec.friction)
                and 0.0 < spec.friction <= 2.0):
            raise InputError(f"friction {spec.friction!r}: the wheel-rail friction coefficient must "
                             "be > 0 and at most 2 (dry rail about 0.3-0.4, wet 0.1-0.2)")
    if spec.alignment and spec.direction != "lateral":
        raise InputError("a curve (--alignment, or --radius and --cant) is for lateral runs: the "
                         "vertical model has no curving terms")
    if spec.direction == "lateral" and spec.equipment not in (None, "rigid"):
        raise InputError(f"--equipment {spec.equipment}: the lateral model treats every item as "
                         "rigidly fixed; give --equipment only with --direction vertical")


def sweep_specs(vehicle="lhb-tare", loads=("tare",), speeds=DEFAULT_SPEEDS_KMH, seeds=(1,), **common) -> list[RunSpec]:
    """The runs of a sweep: every load case x speed x seed, with the common options."""
    return [RunSpec(vehicle=vehicle, load=load, speed_kmh=float(v), seed=int(seed), **common)
            for load in loads for seed in seeds for v in speeds]

"""What a vehicle study computes for each sample: the outputs and the evaluator that gives them.

An :class:`Output` is one scalar of one sample's vehicle:

``ride``
    the exact frequency-domain Sperling ride index (:func:`ridesim.run.frequency_domain_ride_index`)
    at a point, speed, load case and direction, on the study's track spectrum and band (the
    default: about 15 ms a design and speed, no realisation, no seed);
``ride-td``
    the time-domain value of the same (the mean over blocks of one run of the sweep engine, seed
    and duration as the study gives them): on request, about 50 ms a run;
``critical-speed``
    the linear critical speed [km/h] on the file's contact (:func:`ridesim.lateral.stability.critical_speed`,
    scanned to :data:`CRITICAL_SCAN_KMH`);
``nonlinear-critical-speed``
    the nonlinear critical speed [km/h], the fold of the bifurcation diagram by continuation
    (:func:`ridesim.nonlinear.bifurcation.bifurcation`, down-branch only: seconds a sample);
``safety``
    a running-safety maximum of a nonlinear run at a speed (EN 14363's processed values of
    :func:`ridesim.nonlinear.safety.assess_coach`: ``sum_y_max_kn``, ``y_q_max``,
    ``delta_q_max``, ``q_max_kn``).

A value the model cannot give is NaN with its reason counted (:data:`UNDEFINED`): a lateral ride
index above the sample's linear critical speed (the linear model diverges there). A critical
speed beyond its scan is censored at the scan's end, and counted (:data:`CENSORED`). :class:`VehicleOutputs` evaluates a list of samples (each a dict of dotted
vehicle keys and values) in the process that runs its task, through the run stage's public names.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from ..errors import InputError

KINDS = ("ride", "ride-td", "critical-speed", "nonlinear-critical-speed", "safety")
#: Running-safety maxima of a nonlinear run a study can take (keys of its quantities).
SAFETY_QUANTITIES = ("sum_y_max_kn", "y_q_max", "delta_q_max", "q_max_kn")
#: Highest speed [km/h] of the linear critical-speed scan (every 2 m/s, then Brent's method).
CRITICAL_SCAN_KMH = 540.0
#: The nonlinear critical speed's continuation grid [km/h]: every 20 km/h from 100 to 600.
NONLINEAR_GRID_KMH = tuple(range(100, 601, 20))
#: Costs [s] on one core (lhb-tare, measured order; for the size estimate and the tasks' grain):
#: per (load, direction, speed) of the FD ride index, per run of 20 s of the time-domain outputs
#: (linear, nonlinear), per critical speed.
COSTS = {"ride": 0.008, "ride-td": 0.04, "critical-speed": 0.06, "nonlinear-critical-speed": 2.0,
         "safety": 0.25}


@dataclass(frozen=True)
class Output:
    """One scalar of a sample (module docstring)."""

    kind: str
    load: str = "tare"
    direction: str | None = None     #: ride outputs: "vertical" or "lateral"
    speed_kmh: float | None = None   #: ride and safety outputs
    point: str | None = None         #: ride outputs: an evaluation point
    quantity: str | None = None      #: safety outputs: one of SAFETY_QUANTITIES

    def name(self) -> str:
        if self.kind in ("ride", "ride-td"):
            how = "FD" if self.kind == "ride" else "TD"
            return f"Wz {self.direction} {how} {self.load} {self.speed_kmh:g} km/h {self.point}"
        if self.kind == "safety":
            return f"{self.quantity} {self.load} {self.speed_kmh:g} km/h"
        return f"{self.kind.replace('-', ' ')} {self.load} [km/h]"

    def unit(self) -> str:
        if self.kind in ("critical-speed", "nonlinear-critical-speed"):
            return "km/h"
        if self.kind == "safety":
            return "kN" if self.quantity.endswith("_kn") else "-"
        return "-"


def outputs_of(kinds, loads=("tare",), directions=("lateral",), speeds=(160.0,),
               points=("centre",), quantities=("sum_y_max_kn",)) -> tuple:
    """Every Output of the kinds asked, over the loads, directions, speeds, points, quantities."""
    out = []
    for kind in kinds:
        if kind not in KINDS:
            raise InputError(f"output {kind!r}: choose from {', '.join(KINDS)}")
        for load in loads:
            if kind in ("ride", "ride-td"):
                out += [Output(kind, load, d, float(v), str(p))
                        for d in directions for v in speeds for p in points]
            elif kind == "safety":
                for q in quantities:
                    if q not in SAFETY_QUANTITIES:
                        raise InputError(f"safety quantity {q!r}: choose from "
                                         f"{', '.join(SAFETY_QUANTITIES)}")
                out += [Output(kind, load, "lateral", float(v), quantity=q)
                        for v in speeds for q in quantities]
            else:
                out.append(Output(kind, load))
    if not out:
        raise InputError("a study needs at least one output")
    return tuple(out)


#: Why an output of a sample is undefined (NaN), by the code :meth:`VehicleOutputs.evaluate`
#: notes.
UNDEFINED = {1: "laterally unstable at this speed (above the sample's linear critical speed)",
             3: "the run failed"}
#: Why an output of a sample is censored: the value is the scan's end, noted by these codes. A
#: critical speed beyond the scan is taken at its end (the output is then min(V_crit, top) or
#: max(V_crit, bottom)), so that the indices are those of the censored output, and say so.
CENSORED = {2: "stable up to the scan's top speed (the top taken)",
            4: "hunting down to the scan's lowest speed (the lowest taken)"}


@dataclass(frozen=True)
class VehicleOutputs:
    """The outputs of a vehicle (preset or file) for samples of its uncertain values.

    ``track``, ``band``: the spectrum and wavelength band [m] of the ride outputs; ``duration``,
    ``seed``, ``dt``: the time-domain runs (``ride-td``, ``safety``); ``friction``: the
    nonlinear outputs' (None: the model's default).
    """

    vehicle: str
    outputs: tuple
    track: str = "ore-b176-high"
    band: tuple = (1.0, 100.0)
    duration: float = 20.0
    seed: int = 1
    dt: float = 1e-3
    friction: float | None = None
    names: tuple = field(init=False, default=())

    def __post_init__(self):
        object.__setattr__(self, "names", tuple(o.name() for o in self.outputs))

    def units(self) -> tuple:
        return tuple(o.unit() for o in self.outputs)

    def definition(self) -> dict:
        """JSON-ready: what the study's key is made of."""
        d = asdict(self)
        d.pop("names")
        d["outputs"] = [asdict(o) for o in self.outputs]
        d["kind"] = "vehicle"
        return d

    def seconds_per_sample(self) -> float:
        """The estimated cost of one sample [s] on one core (:data:`COSTS`)."""
        groups = {(o.kind, o.load, o.direction, o.speed_kmh) for o in self.outputs}
        return float(sum(COSTS[k] * (self.duration / 20.0 if k in ("ride-td", "safety") else 1.0)
                         for k, *_ in groups))

    def evaluate(self, samples) -> tuple[np.ndarray, np.ndarray]:
        """(values (k, m), notes (k, m) int: 0, or an :data:`UNDEFINED` code where NaN) of the
        samples (dicts of dotted key -> value)."""
        Y = np.full((len(samples), len(self.outputs)), np.nan)
        notes = np.zeros(Y.shape, dtype=np.int8)
        for i, values in enumerate(samples):
            self._one(tuple(sorted(values.items())), Y[i], notes[i])
        return Y, notes

    # -- one sample -------------------------------------------------------------------------------
    def _one(self, values: tuple, y: np.ndarray, note: np.ndarray):
        cache: dict = {}
        td = [j for j, o in enumerate(self.outputs) if o.kind in ("ride-td", "safety")]
        if td:
            self._time_domain(values, td, y, note)
        for j, o in enumerate(self.outputs):
            if o.kind == "ride":
                self._ride_fd(values, o, cache, j, y, note)
            elif o.kind == "critical-speed":
                self._critical(values, o, cache, j, y, note)
            elif o.kind == "nonlinear-critical-speed":
                self._nonlinear_critical(values, o, cache, j, y, note)

    def _spec(self, values, o, **kw):
        from ..run import RunSpec

        return RunSpec(vehicle=self.vehicle, load=o.load, track=self.track, band=tuple(self.band),
                       speed_kmh=float(o.speed_kmh), direction=o.direction or "lateral",
                       vehicle_values=values, seed=self.seed, dt=self.dt,
                       duration=self.duration, **kw)

    def _ride_fd(self, values, o, cache, j, y, note):
        from ..lateral.stability import margin
        from ..run import evaluation_positions, frequency_domain_ride_index, system_for
        from ..run.inputs import LATERAL_COMPONENTS
        from ..track import get_spectrum

        key = (o.load, o.direction, o.speed_kmh)
        if key not in cache:
            points = tuple(p.point for p in self.outputs
                           if p.kind == "ride" and (p.load, p.direction, p.speed_kmh) == key)
            spec = self._spec(values, o, points=points)
            vehicle, system = system_for(spec, cache.setdefault("systems", {}))
            lateral = o.direction == "lateral"
            if lateral and margin(system) > 0.0:
                cache[key] = None
            else:
                spectrum = ({c: get_spectrum(self.track, c) for c in LATERAL_COMPONENTS}
                            if lateral else get_spectrum(self.track))
                x = evaluation_positions(points, vehicle, system)
                cache[key] = frequency_domain_ride_index(system, system.output_matrix(x), points,
                                                         spectrum, tuple(self.band),
                                                         o.speed_kmh / 3.6, direction=o.direction)
        if cache[key] is None:
            note[j] = 1
        else:
            y[j] = cache[key][o.point]

    def _time_domain(self, values, columns, y, note):
        """The time-domain outputs: one run per (load, direction, speed, model) through the
        sweep engine (:func:`ridesim.run.sweep.run_sweep`, serially in this process)."""
        from ..lateral.stability import margin
        from ..run import system_for
        from ..run.sweep import run_sweep

        runs = {}
        for j in columns:
            o = self.outputs[j]
            nonlinear = o.kind == "safety"
            k = (o.load, o.direction, o.speed_kmh, nonlinear)
            runs.setdefault(k, []).append(j)
        specs, order = [], []
        for (load, direction, speed, nonlinear), cols in runs.items():
            points = tuple(dict.fromkeys(self.outputs[j].point for j in cols if not nonlinear))
            spec = self._spec(values, self.outputs[cols[0]], points=points or ("centre",),
                              contact_model="nonlinear" if nonlinear else "linear",
                              friction=self.friction if nonlinear else None)
            if direction == "lateral" and not nonlinear and margin(system_for(spec, {})[1]) > 0.0:
                for j in cols:
                    note[j] = 1
                continue
            specs.append(spec)
            order.append(cols)
        for spec, cols, result in zip(specs, order, run_sweep(specs, histories=False)):
            for j in cols:
                o = self.outputs[j]
                if o.kind == "safety":
                    y[j] = float(result.quantities[o.quantity])
                else:
                    y[j] = next(r["mean"] for r in result.ride_indices if r["position"] == o.point)

    def _vehicle(self, values, load, cache):
        """The sample's vehicle, shared with its ride outputs' systems through ``cache``."""
        from ..run import RunSpec, vehicle_for

        return vehicle_for(RunSpec(vehicle=self.vehicle, load=load, vehicle_values=values),
                           cache.setdefault("systems", {}))

    def _critical(self, values, o, cache, j, y, note):
        from ..lateral.stability import critical_speed

        top = CRITICAL_SCAN_KMH / 3.6
        c = critical_speed(self._vehicle(values, o.load, cache), v_min=5.0, v_max=top, step=2.0)
        if c.speed is None:
            y[j], note[j] = CRITICAL_SCAN_KMH, 2
        else:
            y[j] = c.speed_kmh
            if c.note.startswith("unstable already"):
                note[j] = 4

    def _nonlinear_critical(self, values, o, cache, j, y, note):
        from ..nonlinear.bifurcation import bifurcation

        d = bifurcation(self._vehicle(values, o.load, cache), [v / 3.6 for v in NONLINEAR_GRID_KMH],
                        friction=self.friction, up=False)
        if d.critical_speed is not None and math.isfinite(d.critical_speed):
            y[j] = d.critical_speed_kmh
        elif any(p.hunting for p in d.down):   # hunting down to the grid's lowest speed
            y[j], note[j] = NONLINEAR_GRID_KMH[0], 4
        else:                                   # the large disturbance decays everywhere
            y[j], note[j] = NONLINEAR_GRID_KMH[-1], 2

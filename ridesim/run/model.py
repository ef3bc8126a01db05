"""The model contract: what a kind of model gives the sweep, and the two linear models.

A **model** turns run definitions into rated outputs. The sweep (:mod:`ridesim.run.sweep`), the store
and comfort know nothing else of it; a model is chosen for each run by :func:`model_for`::

    group(spec) -> tuple              runs with equal groups share a system and a time grid: one batch
    check(spec, cache, lengths)       refuse a run before anything is computed (system, points, track)
    system(spec, cache) -> (vehicle, system)   built and cached first (the sweep times it apart)
    prepare(spec, cache) -> PreparedRun   system (cached), points, output matrix, track inputs
    step(runs, G, etas, eta_dots, on_chunk) -> response
                                      the batch stepped on its stacked inputs (ridesim.run.step.stack):
                                      .acc, .disp (r, p, nt) at the points, .q (r, n, nt) or None
    fd_ride_index(run) -> dict        exact frequency-domain Wz by point name; {} where there is none

``response.acc`` are the **rated outputs**: the car-body accelerations at the run's points in the
run's direction, which :func:`ridesim.run.evaluate.ride_indices` rates. A response may also carry
``extra``, a dict of further histories by name (each ``dict(data=(r, k, nt) array, units=...,
description=...)``) and ``quantities``, a list (one dict per run) of scalar results by name:
the sweep passes both into each :class:`~ridesim.run.spec.RunResult` and the store writes them,
so that a model with more to say (the nonlinear coach's wheel-rail forces, Y/Q, sum of Y) joins
without the sweep, the store or comfort changing.

The linear vertical and lateral coaches are two instances of :class:`LinearModel`: one
:class:`~ridesim.system.LinearSystem` each (built by :mod:`ridesim.run.system`), the track inputs
of their direction (:mod:`ridesim.run.inputs`), the compiled Newmark integrator
(:mod:`ridesim.run.step`) and the exact frequency-domain check (:mod:`ridesim.run.evaluate`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .evaluate import frequency_domain_ride_index
from .curving import (check_alignment, curve_channels, curving_quantities, with_roll_row,
                      without_curve)
from .inputs import check_profile_length, track_inputs
from .spec import DIRECTIONS, RunSpec
from .step import step_linear
from .system import check_stable, evaluation_positions, system_for, vehicle_for


@dataclass
class PreparedRun:
    """A run ready to be stepped: its system, evaluation points and track inputs."""

    spec: RunSpec
    vehicle: object          #: ridesim.vehicle.Vehicle (equipment override applied)
    system: object           #: the model's system (a ridesim.system.LinearSystem for the linear models)
    positions: np.ndarray    #: evaluation points [m from the front end]
    outputs: np.ndarray      #: output matrix (p, n) of the rated accelerations at the points
    inputs: object           #: ridesim.track.excitation.WheelInputs over settle + duration
    spectrum: object         #: the Spectrum (or lateral spectra by component), None if measured
    track: dict              #: the track's description for the result


class LinearModel:
    """The linear coach in one direction: a LinearSystem stepped by the compiled Newmark integrator."""

    def __init__(self, direction: str):
        self.direction = direction
        self.name = f"linear {direction}"

    def __repr__(self):
        return f"LinearModel({self.direction!r})"

    def group(self, spec: RunSpec) -> tuple:
        """Vehicle, load, equipment, direction (for the lateral direction the speed: one system per
        speed), time step, samples, whether states are kept, and the contact from profiles."""
        nt = int(round((spec.settle + spec.duration) / spec.dt)) + 1
        lateral_speed = spec.speed_kmh if spec.direction == "lateral" else None
        return (spec.vehicle, spec.load, spec.equipment, spec.direction, lateral_speed, spec.dt, nt,
                spec.keep_states, spec.contact, spec.alignment, spec.vehicle_values)

    def system(self, spec: RunSpec, cache: dict):
        """(vehicle, LinearSystem) of a run, cached in ``cache``."""
        return system_for(spec, cache)

    def check(self, spec: RunSpec, cache: dict, lengths: dict):
        """The vehicle builds, the points lie on its body, a lateral run is below the critical
        speed, and a measured profile is long enough."""
        vehicle, system = system_for(spec, cache)
        evaluation_positions(spec.points, vehicle, system)
        if spec.direction == "lateral":
            check_stable(vehicle, system, spec.speed_kmh)
        check_profile_length(spec, system, lengths)
        check_alignment(spec, system, vehicle)

    def prepare(self, spec: RunSpec, cache: dict) -> PreparedRun:
        """System (cached in ``cache``), points, output matrix and track inputs of one run."""
        vehicle, system = system_for(spec, cache)
        x = evaluation_positions(spec.points, vehicle, system)
        inputs, spectrum, track = curved_track_inputs(spec, system, vehicle)
        return PreparedRun(spec=spec, vehicle=vehicle, system=system, positions=x,
                           outputs=system.output_matrix(x), inputs=inputs, spectrum=spectrum,
                           track=track)

    def step(self, runs: list, G, etas, eta_dots, on_chunk=None):
        """The batch stepped together on its stacked inputs (:func:`ridesim.run.step.step_linear`)."""
        return step_linear(runs, G, etas, eta_dots, on_chunk)

    def fd_ride_index(self, run: PreparedRun) -> dict:
        """Frequency-domain Wz at each point (named-spectrum runs; {} for a measured profile)."""
        s = run.spec
        if run.spectrum is None:
            return {}
        lateral = s.direction == "lateral"
        band = s.band or (run.spectrum["alignment"] if lateral else run.spectrum).default_band
        # in a curve: the irregularities' part (the curve is deterministic and quasi-static)
        return frequency_domain_ride_index(without_curve(run.system), run.outputs, s.points,
                                           run.spectrum, band, s.speed_kmh / 3.6,
                                           direction=s.direction)


class NonlinearLateralModel:
    """The nonlinear lateral coach (:mod:`ridesim.nonlinear`): the linear coach's suspension on the
    wheel-rail table, stepped by the compiled Newmark-Newton kernel. Its further histories are the
    wheel-rail forces, shifts, element forces and bogie-frame accelerations; its quantities the
    running safety and stability of :func:`ridesim.nonlinear.safety.assess` and the linear coach's
    exact frequency-domain Wz at the table's equivalent conicity (it has no exact FD value itself)."""

    name = "nonlinear lateral"
    direction = "lateral"

    def __repr__(self):
        return "NonlinearLateralModel()"

    def group(self, spec: RunSpec) -> tuple:
        """As the linear lateral model's, with the contact model and the friction."""
        return MODELS["lateral"].group(spec) + (spec.contact_model, spec.friction)

    def system(self, spec: RunSpec, cache: dict):
        """(vehicle, NonlinearCoach) of a run, cached in ``cache``; the wheel-rail table is built
        once per vehicle, load and contact (it does not depend on the speed)."""
        from ..nonlinear.coach import DEFAULT_FRICTION, build_coach, nonlinear_contact

        friction = DEFAULT_FRICTION if spec.friction is None else spec.friction
        k = ("nonlinear", spec.vehicle, spec.load, spec.speed_kmh, spec.contact, friction,
             bool(spec.alignment), spec.vehicle_values)
        if k not in cache:
            tk = ("wheel-rail table", spec.vehicle, spec.load, spec.contact, spec.vehicle_values)
            if tk not in cache:
                vehicle = vehicle_for(spec, cache)
                from ..lateral import require_lateral

                require_lateral(vehicle)
                cache[tk] = (vehicle, *nonlinear_contact(vehicle, **dict(spec.contact)))
            vehicle, contact, table = cache[tk]
            cache[k] = (vehicle, build_coach(vehicle, spec.speed_kmh / 3.6, friction, contact, table,
                                             curve=bool(spec.alignment)))
        return cache[k]

    def check(self, spec: RunSpec, cache: dict, lengths: dict):
        """The vehicle, its table and coach build, the points lie on the body, a measured profile
        is long enough (no stability guard: the nonlinear coach runs above its critical speed)."""
        vehicle, coach = self.system(spec, cache)
        evaluation_positions(spec.points, vehicle, coach)
        check_profile_length(spec, coach, lengths)
        check_alignment(spec, coach, vehicle)

    def prepare(self, spec: RunSpec, cache: dict) -> PreparedRun:
        vehicle, coach = self.system(spec, cache)
        x = evaluation_positions(spec.points, vehicle, coach)
        inputs, spectrum, track = curved_track_inputs(spec, coach, vehicle)
        track = {**track, "wheel_rail_table": coach.table.source}
        return PreparedRun(spec=spec, vehicle=vehicle, system=coach, positions=x,
                           outputs=coach.output_matrix(x), inputs=inputs, spectrum=spectrum,
                           track=track)

    def step(self, runs: list, G, etas, eta_dots, on_chunk=None):
        """The batch through :func:`ridesim.nonlinear.step.step_coach`, then each run's running
        safety and stability over its evaluated part, and the linear twin's FD Wz."""
        from ..nonlinear.safety import assess_coach, dominant_frequency
        from ..nonlinear.step import step_coach

        spec, coach = runs[0].spec, runs[0].system
        curved = bool(spec.alignment)
        res = step_coach(coach, etas, eta_dots, spec.dt, with_roll_row(G, coach) if curved else G,
                         keep_states=spec.keep_states)
        if curved:   # the body's roll row off the rated outputs
            roll = res.disp[:, -1, :]
            res.acc, res.disp = res.acc[:, :-1], res.disp[:, :-1]
        if on_chunk is not None:
            on_chunk(1.0)
        res.quantities = []
        linear_fd = {}   # the linear twin's FD Wz does not depend on the seed: once per track
        for r, run in enumerate(runs):
            s = run.spec
            one = {k: dict(h, data=h["data"][r]) for k, h in res.extra.items()}
            k0 = int(round(s.settle / s.dt))
            # EN 14363's f0: the frequency of the wheelsets' lateral motion (the sum of Y's own
            # PSD peak can be a flange-contact harmonic: docs/nonlinear-stability.md)
            shift = one["wheelset_shift"]["data"][:, k0:]
            lead = int(np.argmax(shift.std(axis=1)))
            f0 = dominant_frequency(shift[lead], 1.0 / s.dt) if shift.shape[1] > 16 else math.nan
            q = assess_coach(coach, runs[0].vehicle, one, s.dt, k0, instability_frequency=f0)
            track = (s.track, s.band, s.profile)
            if track not in linear_fd:
                linear_fd[track] = self._linear_fd(run)
            q.update({"model": "nonlinear", "friction": coach.friction,
                      "equivalent_conicity": coach.contact.conicity,
                      "wheel_rail_table": coach.table.source,
                      "newton_iterations_max": int(res.iterations[r]),
                      "ride_index_fd_linear": dict(linear_fd[track])})
            if curved:
                cq, hist = curving_quantities(s, run.vehicle, coach, run.positions, res.acc[r],
                                              roll[r], one, s.dt)
                q["curving"] = cq
                for name, h in hist.items():
                    res.extra.setdefault(name, dict(h, data=np.zeros((len(runs),) + h["data"].shape)))
                    res.extra[name]["data"][r] = h["data"]
            res.quantities.append(q)
        return res

    @staticmethod
    def _linear_fd(run: PreparedRun) -> dict:
        """The linear coach's exact FD Wz at the table's linearisation, by point ({} without a
        named spectrum)."""
        if run.spectrum is None:
            return {}
        s = run.spec
        band = s.band or run.spectrum["alignment"].default_band
        return frequency_domain_ride_index(without_curve(run.system.linear), run.outputs, s.points,
                                           run.spectrum, band, s.speed_kmh / 3.6, direction="lateral")

    def fd_ride_index(self, run: PreparedRun) -> dict:
        """{}: a nonlinear run has no exact frequency-domain ride index (the linear twin's value is
        in the run's quantities, ``ride_index_fd_linear``)."""
        return {}


def curved_track_inputs(spec: RunSpec, system, vehicle):
    """(WheelInputs, spectrum, track dict) of a run: the track's irregularities
    (:func:`ridesim.run.inputs.track_inputs`), and in a curve the curve channels after them
    (:mod:`ridesim.run.curving`)."""
    inputs, spectrum, _profile, track = track_inputs(spec, without_curve(system))
    if not spec.alignment:
        return inputs, spectrum, track
    c, cd, info = curve_channels(spec, system, vehicle, inputs.t)
    inputs = dataclasses.replace(inputs, eta=np.vstack([inputs.eta, c]),
                                 eta_dot=np.vstack([inputs.eta_dot, cd]))
    return inputs, spectrum, {**track, "alignment": info}


#: The models by direction, and the nonlinear lateral coach.
MODELS = {d: LinearModel(d) for d in DIRECTIONS}
MODELS["nonlinear lateral"] = NonlinearLateralModel()


def model_for(spec: RunSpec):
    """The model that runs ``spec``."""
    if spec.contact_model == "nonlinear":
        return MODELS["nonlinear lateral"]
    try:
        return MODELS[spec.direction]
    except KeyError:
        raise InputError(f"direction {spec.direction!r}: choose one of {', '.join(MODELS)}") from None

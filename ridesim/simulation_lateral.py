"""The lateral direction of a run: system at the run's speed, lateral track inputs, exact FD Wz,
and the stability guard (used by :mod:`ridesim.simulation`).

A lateral run is the same pipeline as a vertical one (the same integrator, comfort and store); what
differs is gathered here:

- the system is :func:`ridesim.lateral.assemble_lateral` at the run's speed (the creep terms
  depend on it), with the lateral floor acceleration at each point as output (the body's lateral
  motion at floor height, so that its roll contributes);
- the track section's alignment [m] and cross-level [rad] are realised with independent seeds
  (:func:`ridesim.track.realise_section`) and each wheelset sees both with its delay
  (:func:`ridesim.excitation.lateral_wheel_inputs`);
- the exact frequency-domain Wz sums the two components' response PSDs
  (:func:`ridesim.frequency.response_psd` with one PSD per input);
- a measured profile feeds a lateral run through its ``alignment`` and ``cross_level`` columns;
- a run above the linear critical speed of the vehicle is refused before anything is stepped:
  a linear model diverges there and its ride index means nothing.
"""

from __future__ import annotations


from .errors import InputError

#: Components of a lateral run's track input, in the order of each wheelset's inputs.
LATERAL_COMPONENTS = ("alignment", "cross-level")


def check_lateral_track(name: str):
    """A lateral run needs a named track with both lateral components (a user table is one PSD)."""
    from .track import get_spectrum, spectrum_names

    both = sorted(set(spectrum_names("alignment")) & set(spectrum_names("cross-level")))
    if str(name).lower().endswith(".csv") or str(name) not in both:
        raise InputError(f"--track {name}: a lateral run needs the track's alignment and "
                         f"cross-level spectra; tracks with both: {', '.join(both)} (or a measured "
                         "profile with alignment and cross_level columns)")
    for c in LATERAL_COMPONENTS:
        get_spectrum(name, c)


def check_stable(vehicle, system, speed_kmh: float):
    """Refuse a lateral run above the vehicle's linear critical speed (naming it)."""
    from .lateral import assemble_lateral
    from .stability import find_critical_speed, margin

    if margin(system) <= 0.0:
        return
    V = speed_kmh / 3.6
    crit = find_critical_speed(lambda v: assemble_lateral(vehicle, v), 1.0, V, max(V / 100.0, 0.5),
                               conicity=vehicle.lateral.contact.conicity)
    where = (f"{crit.speed_kmh:.1f} km/h ({crit.label}, {crit.frequency:.2f} Hz)"
             if crit.speed is not None else "below the scan")
    raise InputError(f"{vehicle.name} is laterally unstable at {speed_kmh:g} km/h: its linear "
                     f"critical speed at conicity {vehicle.lateral.contact.conicity:g} is {where}. "
                     "A linear model diverges above it, so no ride index is computed; see "
                     "`ridesim stability`")


def track_inputs(spec, system):
    """(WheelInputs, spectra by component, track dict) of a lateral run on a named spectrum."""
    from .excitation import interleave, kmh_to_ms, lateral_wheel_inputs
    from .simulation import profile_grid, synthesised_inputs
    from .track import component_seed, default_method, get_spectrum, realise_section

    spectra = {c: get_spectrum(spec.track, c) for c in LATERAL_COMPONENTS}
    band = spec.band or spectra["alignment"].default_band
    seeds = {c: component_seed(spec.seed, c) for c in LATERAL_COMPONENTS}
    axles = system.input_positions[::2]
    common = dict(kind="spectrum", name=str(spec.track), components=list(LATERAL_COMPONENTS),
                  source="; ".join(s.source for s in spectra.values()), seed=spec.seed,
                  component_seeds=seeds)
    if spec.realisation == "wheel-fft":
        (a, info), (c, _) = (synthesised_inputs(spectra[k], spec, axles, band, seeds[k])
                             for k in LATERAL_COMPONENTS)
        return interleave(a, c), spectra, dict(common, **info)
    V = kmh_to_ms(spec.speed_kmh)
    dx, length = profile_grid(spec, system, band)
    method = default_method(length, dx, band)
    section = realise_section(spec.track, length, dx=dx, band=band, seed=spec.seed,
                              components=LATERAL_COMPONENTS, method=method)
    inputs = lateral_wheel_inputs(section["alignment"], section["cross-level"], V, system,
                                  dt=spec.dt, duration=spec.settle + spec.duration)
    p = section["alignment"]
    track = dict(common, band_m=list(p.band), method=p.method, dx_m=p.dx,
                 length_m=float(p.x[-1] - p.x[0]), lead_in_m=float(inputs.s0), speed_ms=float(V))
    return inputs, spectra, track


def profile_inputs(spec, system):
    """(WheelInputs, track dict) of a lateral run on a measured profile with ``alignment`` and
    ``cross_level`` columns (cross-level in mm of height difference is turned into an angle with
    the vehicle's contact distance 2 b0)."""
    from .excitation import kmh_to_ms, lateral_wheel_inputs

    profiles = read_lateral_profile(spec.profile, spec.band, system)
    V = kmh_to_ms(spec.speed_kmh)
    inputs = lateral_wheel_inputs(profiles["alignment"], profiles["cross-level"], V, system,
                                  dt=spec.dt, duration=spec.settle + spec.duration)
    p = profiles["alignment"]
    track = dict(kind="measured", name=str(spec.profile), components=list(LATERAL_COMPONENTS),
                 source=p.source, band_m=list(p.band) if p.band else None, seed=None,
                 method="measured", dx_m=p.dx, length_m=float(p.x[-1] - p.x[0]),
                 lead_in_m=float(inputs.s0), speed_ms=float(V),
                 rail_distance_m=2.0 * system.meta["contact"]["semi_contact_distance"])
    return inputs, track


def read_lateral_profile(path, band, system) -> dict:
    """The alignment and cross-level of a measured profile file, checked for plausibility."""
    from .simulation import _check_plausible_profile
    from .track import read_profile_csv

    rail = 2.0 * system.meta["contact"]["semi_contact_distance"]
    out = {c: read_profile_csv(path, band=band, component=c, rail_distance=rail)
           for c in LATERAL_COMPONENTS}
    _check_plausible_profile(path, out["alignment"], what="alignment")
    return out


def input_psds(spectra: dict, band, n_inputs: int) -> list:
    """One band-limited PSD callable per lateral input (alignment, cross-level per wheelset)."""
    per = [spectra[c].banded(band) for c in LATERAL_COMPONENTS]
    return [per[j % 2] for j in range(n_inputs)]

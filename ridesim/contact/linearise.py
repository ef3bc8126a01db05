"""The contact geometry's linearisation: the numbers the linear lateral model takes.

From the geometry of :mod:`ridesim.contact.geometry` over the shifts |y| <= ``span``:

- **equivalent conicity** lambda_e at the amplitude (default 3 mm, EN 14363 / UIC 518), by the
  integration method of :mod:`ridesim.contact.conicity`;
- r0 = (r_L + r_R) / 2 and b0, half the lateral distance between the contact points, at y = 0;
- Wickens' **contact-angle parameter** epsilon, delta_L - delta_R = 2 epsilon y / b0, which gives the
  gravitational stiffness W epsilon / b0 (Wickens 1965; for coned wheels on knife-edge rails
  epsilon = lambda_e), and the **roll coefficient** sigma, phi = sigma y / b0: both the slopes of
  least-squares lines through the geometry over |y| <= the amplitude (the same linearisation as the
  regression method of the conicity);
- Hertz's ellipse at each wheel's contact at y = 0 under half the wheelset load, and Kalker's
  f11, f22 from it (:mod:`ridesim.contact.hertz`), averaged over the two wheels.

:func:`resolve_contact` turns a vehicle's ``[lateral.contact]`` profile keys, or overrides given by
a command (``--wheel``, ``--rail``, ``--inclination``, ``--gauge``, ``--flange-back``), into the
:class:`~ridesim.contact.linear.Contact` the linear model assembles with.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError, ParameterError
from .conicity import AMPLITUDE_3MM, equivalent_conicity
from .geometry import ContactGeometry, contact_geometry
from .hertz import creep_coefficients, wheel_rail_contact
from .linear import G_ACC, Contact
from .mounting import Mounting, inclination_label, mount, parse_inclination

#: Shifts tabulated for a linearisation: +-12 mm every 0.05 mm.
SPAN, STEP = 12e-3, 0.05e-3
#: The profile keys of ``[lateral.contact]`` and the defaults when neither the file nor the command
#: names them: the Manchester benchmark's pair and set-up (CONTACT user guide).
PROFILE_DEFAULTS = {"wheel": "S1002", "rail": "60E1", "wheel_right": None, "inclination": "1:40",
                    "gauge": 1.435, "flange_back": 1.360, "amplitude": AMPLITUDE_3MM}


@dataclass(frozen=True)
class Linearisation:
    """The linear contact parameters of a profile pair (SI units)."""

    conicity: float
    amplitude: float
    rolling_radius: float
    semi_contact_distance: float
    contact_angle_parameter: float
    roll_coefficient: float
    creep: dict | None          #: Kalker's coefficients per wheel (left, right, mean), or None
    geometry: ContactGeometry | None   #: the geometry linearised (None: a table without one)

    def contact(self, f11: float | None = None, f22: float | None = None,
                gravitational: bool = True, source: str = "") -> Contact:
        """A :class:`Contact` with these values; ``f11``/``f22`` given replace Kalker's."""
        if not self.conicity <= 1.0:
            raise ParameterError(
                f"the equivalent conicity at {self.amplitude * 1e3:g} mm amplitude is "
                f"{self.conicity:.3g}: the flange is reached within the amplitude (too little "
                "flangeway clearance for this gauge and flange-back spacing), beyond what a linear "
                "model represents")
        if f11 is None or f22 is None:
            if self.creep is None:
                raise ParameterError("f11 and f22 are not given and no wheel load was given to "
                                     "compute them from Hertz and Kalker")
        return Contact(conicity=float(self.conicity), rolling_radius=float(self.rolling_radius),
                       semi_contact_distance=float(self.semi_contact_distance),
                       f11=float(self.creep["mean"]["f11"] if f11 is None else f11),
                       f22=float(self.creep["mean"]["f22"] if f22 is None else f22),
                       gravitational=gravitational,
                       contact_angle_parameter=float(self.contact_angle_parameter),
                       roll_coefficient=float(self.roll_coefficient), source=source)


def _slope(x, y) -> float:
    return float(np.polyfit(x, y, 1)[0])


def linearise(wheelset, amplitude: float = AMPLITUDE_3MM, wheel_load: float | None = None,
              span: float = SPAN) -> Linearisation:
    """Linearise a mounted wheelset (:func:`ridesim.contact.mounting.mount`); ``wheel_load`` [N]
    is the normal load on each wheel for Hertz and Kalker (None: no creep coefficients)."""
    if not (math.isfinite(amplitude) and 0.0 < amplitude <= 0.5 * span):
        raise InputError(f"amplitude {amplitude * 1e3:g} mm: must be > 0 and at most "
                         f"{0.5 * span * 1e3:g} mm")
    n = int(round(2 * span / STEP))
    y = np.linspace(-span, span, n + 1)
    return linearise_geometry(contact_geometry(wheelset, y), amplitude, wheel_load)


def linearise_geometry(g: ContactGeometry, amplitude: float = AMPLITUDE_3MM,
                       wheel_load: float | None = None) -> Linearisation:
    """Linearise a contact geometry (from profiles, or read from a contact table,
    :mod:`ridesim.contact.tablefile`) over its shifts; Hertz and Kalker at y = 0 under
    ``wheel_load`` [N] from the profile curvatures there (None: no creep coefficients)."""
    creep = None
    if wheel_load is not None:
        if not (math.isfinite(wheel_load) and wheel_load > 0.0):
            raise InputError(f"wheel load {wheel_load!r} N must be finite and > 0")
        i0 = int(np.argmin(np.abs(g.y)))
        creep = {}
        for side, d in (("left", g.left), ("right", g.right)):
            h = wheel_rail_contact(wheel_load, float(d["r"][i0]), float(d["gamma"][i0]),
                                   float(d["kappa_wheel"][i0]), float(d["kappa_rail"][i0]))
            creep[side] = {k: float(v) for k, v in creep_coefficients(h).items()}
        creep["mean"] = {k: 0.5 * (creep["left"][k] + creep["right"][k]) for k in creep["left"]}
    r0 = 0.5 * float(np.interp(0.0, g.y, g.left["r"]) + np.interp(0.0, g.y, g.right["r"]))
    return linearise_arrays(g.y, g.left["r"], g.right["r"], g.left["gamma"], g.right["gamma"],
                            g.roll, g.semi_contact_distance, r0, amplitude, creep, geometry=g)


def linearise_arrays(y, r_left, r_right, gamma_left, gamma_right, roll, b0: float, r0: float,
                     amplitude: float = AMPLITUDE_3MM, creep: dict | None = None,
                     geometry=None) -> Linearisation:
    """The linearisation of contact quantities tabulated against the shift ``y`` [m] (increasing):
    EN 15302's equivalent conicity at ``amplitude`` from Delta r = r_left - r_right (integration
    method), and epsilon, sigma as least-squares slopes over |y| <= ``amplitude`` (module
    docstring); ``b0``, ``r0`` [m] at y = 0 and Kalker's ``creep`` (per wheel and mean) as given."""
    y = np.asarray(y, dtype=float)
    if not (math.isfinite(amplitude) and amplitude > 0.0):
        raise InputError(f"amplitude {amplitude!r} m must be finite and > 0")
    if not (y[0] <= -amplitude and y[-1] >= amplitude):
        raise InputError(f"the shifts {y[0] * 1e3:g} to {y[-1] * 1e3:g} mm do not cover "
                         f"+-{amplitude * 1e3:g} mm, the amplitude of the equivalent conicity")
    lam = float(equivalent_conicity(y, np.asarray(r_left) - np.asarray(r_right), [amplitude])[0])
    # both ends of the window: a grid's +-amplitude may round either way (linspace(-12, 12, 481)
    # mm puts +3 mm at 3.0000000000000005 mm, which the window without the margin left out)
    near = np.abs(y) <= amplitude * (1.0 + 1e-9)
    eps = 0.5 * b0 * _slope(y[near], (np.asarray(gamma_left) - np.asarray(gamma_right))[near])
    sigma = b0 * _slope(y[near], np.asarray(roll)[near])
    return Linearisation(conicity=lam, amplitude=amplitude, rolling_radius=r0,
                         semi_contact_distance=b0, contact_angle_parameter=eps, roll_coefficient=sigma,
                         creep=creep, geometry=geometry)


def linearise_table(table, amplitude: float = AMPLITUDE_3MM,
                    wheel_load: float | None = None) -> Linearisation:
    """Linearise a contact table read from a file (:func:`ridesim.contact.tablefile.read_contact_table`)
    as the geometry of profiles is: ridesim's CSV through :func:`linearise_geometry` (Hertz at
    ``wheel_load`` from its curvatures); an RSGEO table through :func:`linearise_arrays` with its
    own Kalker coefficients at y = 0, scaled from its normal force to ``wheel_load`` [N] by
    Hertz's (N / n_ref)^(2/3)."""
    try:
        if table.creep is None:
            return linearise_geometry(table.geometry, amplitude, wheel_load)
        g = table.geometry
        i0 = int(np.argmin(np.abs(g.y)))
        creep = None
        if wheel_load is not None:
            creep = {}
            for side in ("left", "right"):
                c = table.creep[side]
                scale = (wheel_load / float(c["n_ref"][i0])) ** (2.0 / 3.0)
                creep[side] = {"f11": float(c["f11"][i0]) * scale, "f22": float(c["f22"][i0]) * scale,
                               "f23": float(c["f23"][i0]) * scale ** 1.5}
            creep["mean"] = {k: 0.5 * (creep["left"][k] + creep["right"][k]) for k in creep["left"]}
        r0 = 0.5 * float(np.interp(0.0, g.y, g.left["r"]) + np.interp(0.0, g.y, g.right["r"]))
        return linearise_arrays(g.y, g.left["r"], g.right["r"], g.left["gamma"], g.right["gamma"],
                                g.roll, g.semi_contact_distance, r0, amplitude, creep, geometry=g)
    except InputError as exc:
        raise InputError(f"{table.path}: {exc}") from None


def contact_from_table(path, wheel_load: float | None, f11=None, f22=None, gravitational: bool = True,
                       amplitude: float = AMPLITUDE_3MM, sha256: str | None = None) -> Contact:
    """The :class:`Contact` of a contact table file (:mod:`ridesim.contact.tablefile`) under
    ``wheel_load`` [N] per wheel; ``f11``/``f22`` given replace the table's. With ``sha256`` the
    file must still be the one of that hash (a run's table, checked when the run is computed)."""
    from .tablefile import read_contact_table

    t = read_contact_table(path)
    if sha256 is not None and t.sha256 != sha256:
        raise InputError(f"contact table {path}: its content changed (sha256 {t.sha256[:12]}, the run "
                         f"was defined on {sha256[:12]}); define the run again on the new table")
    lin = linearise_table(t, amplitude, wheel_load)
    return lin.contact(f11=f11, f22=f22, gravitational=gravitational, source=t.source)


def profile_spec(profiles: dict | None, overrides: dict) -> dict:
    """The profile keys in force: ``overrides``, then ``profiles`` (a file's), then the defaults."""
    spec = dict(PROFILE_DEFAULTS)
    spec.update({k: v for k, v in (profiles or {}).items() if v is not None})
    spec.update({k: v for k, v in overrides.items() if v is not None})
    return spec


def describe_spec(spec: dict) -> str:
    wheel = spec["wheel"] if not spec.get("wheel_right") else f"{spec['wheel']}/{spec['wheel_right']}"
    return (f"{wheel} on {spec['rail']} at {inclination_label(parse_inclination(spec['inclination']))}, "
            f"gauge {spec['gauge'] * 1e3:g} mm, flange backs {spec['flange_back'] * 1e3:g} mm, "
            f"lambda_e at {spec['amplitude'] * 1e3:g} mm")


def mounted(spec: dict, radius: float):
    """The mounted wheelset (:func:`ridesim.contact.mounting.mount`) of a profile spec (keys of
    :data:`PROFILE_DEFAULTS`, SI units) on wheels of nominal ``radius`` [m]."""
    m = Mounting(gauge=float(spec["gauge"]), inclination=parse_inclination(spec["inclination"]),
                 flange_back=float(spec["flange_back"]), radius=float(radius))
    return mount(spec["wheel"], spec["rail"], m, wheel_right=spec.get("wheel_right"))


def contact_from_profiles(spec: dict, radius: float, wheel_load: float | None, f11=None, f22=None,
                          gravitational: bool = True) -> Contact:
    """The :class:`Contact` of a profile spec (keys of :data:`PROFILE_DEFAULTS`, SI units) on
    wheels of nominal ``radius`` [m] under ``wheel_load`` [N] per wheel."""
    lin = linearise(mounted(spec, radius), float(spec["amplitude"]), wheel_load)
    return lin.contact(f11=f11, f22=f22, gravitational=gravitational,
                       source=f"profiles: {describe_spec(spec)}")


def wheel_load(vehicle) -> float:
    """Static load of one wheel [N]: a quarter of the vehicle's weight on each wheelset, halved."""
    lat = vehicle.lateral
    body = vehicle.car_body.mass + sum(e.mass for e in vehicle.equipment) + vehicle.payload.mass
    total = body + 2.0 * vehicle.bogies.mass + 4.0 * lat.wheelset_mass
    return 0.5 * total * G_ACC / 4.0


def resolve_contact(vehicle, wheel=None, rail=None, inclination=None, gauge=None, flange_back=None,
                    amplitude=None, wheel_right=None, table=None, table_sha256=None) -> Contact:
    """The contact a run of ``vehicle`` (a loaded :class:`~ridesim.vehicle.Vehicle`) uses, with optional profile overrides (the public hook of
    ``ridesim stability`` and ``ridesim simulate`` for ``--wheel/--rail/--inclination``).

    With no override it is the vehicle's own ``[lateral.contact]`` (given or from profiles). With
    any override the contact comes from profiles: the ones given, then the vehicle file's profile
    keys, then :data:`PROFILE_DEFAULTS`; ``gauge`` and ``flange_back`` in metres, ``inclination``
    as ``"1:20"``. The file's ``f11``/``f22``, if it gives them, are kept; otherwise Kalker's from
    Hertz at the static wheel load. The rolling radius is the file's ``rolling_radius``.

    ``table`` (a path) takes the contact from a contact table file instead
    (:func:`contact_from_table`; not with the profile keys); ``table_sha256`` is the hash the
    table must have (the run's identity; alone, it checks the vehicle file's own ``table``).
    """
    v = vehicle
    if not hasattr(v, "lateral"):
        raise InputError(f"resolve_contact needs a loaded Vehicle (ridesim.vehicle.load_vehicle), "
                         f"got {type(v).__name__}")
    if v.lateral is None:
        raise ParameterError(f"vehicle {v.name!r} has no [lateral] tables, so no contact")
    overrides = {"wheel": wheel, "rail": rail, "inclination": inclination, "gauge": gauge,
                 "flange_back": flange_back, "amplitude": amplitude, "wheel_right": wheel_right}
    lat = v.lateral
    given = lat.contact_given or {}
    if table is not None:
        named = [k for k, x in overrides.items() if x is not None and k != "amplitude"]
        if named:
            raise InputError(f"a contact table ({table}) and the profile key {named[0]} exclude each "
                             "other: the contact comes from a table or from profiles, not both")
        return contact_from_table(table, wheel_load(v), f11=given.get("f11"), f22=given.get("f22"),
                                  gravitational=lat.contact.gravitational,
                                  amplitude=amplitude or AMPLITUDE_3MM, sha256=table_sha256)
    if table_sha256 is not None and all(x is None for x in overrides.values()):
        own = getattr(lat, "contact_table", None)
        if own is None or own[1] != table_sha256:
            raise InputError(f"vehicle {v.name!r}: the run was defined on a contact table of sha256 "
                             f"{table_sha256[:12]}, and the vehicle's [lateral.contact] table is "
                             f"{'none' if own is None else own[1][:12]}: define the run again")
        return lat.contact
    if all(x is None for x in overrides.values()):
        return v.lateral.contact
    spec = profile_spec(lat.contact_profiles, overrides)
    ct = contact_from_profiles(spec, given.get("rolling_radius", lat.contact.rolling_radius),
                               wheel_load(v), f11=given.get("f11"), f22=given.get("f22"),
                               gravitational=lat.contact.gravitational)
    return ct


def with_profiles(vehicle, **overrides):
    """``vehicle`` (a Vehicle) with its lateral contact from :func:`resolve_contact`."""
    ct = resolve_contact(vehicle, **overrides)
    lat = dataclasses.replace(vehicle.lateral, contact=ct)
    return dataclasses.replace(vehicle, lateral=lat)

"""The lateral parameters of a vehicle: the ``[lateral.*]`` tables of a vehicle file.

The vertical tables (``[car_body]``, ``[bogies]``, ``[primary]``, ``[secondary]``, ...) give the
masses, the longitudinal geometry and the vertical springs and dampers; the lateral model uses them
too (the vertical elements act in roll through their lateral spacing). The ``[lateral.*]`` tables
add what only the lateral model needs:

``[lateral.car_body]``
    ``roll_inertia``, ``yaw_inertia`` [kg m^2] of the body with its equipment, about its centre of
    gravity; ``cog_height`` [m] above the rail; ``floor_height`` [m] above the rail, where lateral
    accelerations are evaluated (default: the centre of gravity).
``[lateral.payload]``
    ``cog_height`` [m] above the rail of the passengers' centre of gravity (needed when the
    payload mass is not zero); ``width`` [m], the lateral extent of the payload, uniform (default 0,
    a line mass).
``[lateral.bogies]``
    ``roll_inertia``, ``yaw_inertia`` [kg m^2] of a bogie frame; ``cog_height`` [m] above the rail.
``[lateral.wheelsets]``
    ``yaw_inertia`` [kg m^2]; ``mass`` [kg] (default ``[wheelsets] mass``); ``spin_inertia``
    [kg m^2], the polar moment of inertia about the axle (optional: only the nonlinear coach, whose
    wheelsets have their spin freedom, uses it; default
    ``ridesim.nonlinear.coach.DEFAULT_SPIN_INERTIA``).
``[lateral.primary]`` (per axlebox, two per axle)
    ``lateral_stiffness``, ``longitudinal_stiffness`` [N/m]; ``lateral_damping``,
    ``longitudinal_damping`` [N s/m] (default 0); ``semi_spacing`` [m], half the lateral distance
    between the two axleboxes' springs; ``height`` [m] above the rail of the lateral elements.
``[lateral.secondary]`` (per side, two per bogie)
    ``lateral_stiffness`` [N/m], ``lateral_damping`` [N s/m], ``longitudinal_stiffness`` [N/m]
    (shear of the air spring or flexicoil, which gives the bogie's yaw stiffness);
    ``semi_spacing`` [m] of the springs; ``height`` [m] above the rail of the lateral elements;
    ``anti_roll_stiffness`` [N m/rad] per bogie (default 0); ``yaw_damping`` [N s/m] per yaw damper
    (default 0), one per side at ``yaw_damper_semi_spacing`` [m] (default ``semi_spacing``).
``[lateral.contact]``
    Either the linear contact **given**: ``conicity`` [-], ``rolling_radius`` [m],
    ``semi_contact_distance`` [m], ``f11``, ``f22`` [N] (and optionally ``contact_angle_parameter``
    epsilon and ``roll_coefficient`` sigma, default the conicity); or **from profiles**: ``wheel`` and
    ``rail`` (a built-in name, ``S1002``, ``60E1``, ``cone:SLOPE``, or a profile file, see
    :mod:`ridesim.contact.profiles`), ``rolling_radius`` [m] (the nominal radius, at the wheel
    profile's origin), and optionally ``wheel_right``, ``inclination`` (``"1:20"``, default
    ``"1:40"``), ``gauge`` [m] (default 1.435), ``flange_back`` [m] (default 1.360),
    ``amplitude`` [m] of the equivalent conicity (default 0.003, EN 14363 / UIC 518), and ``f11``,
    ``f22`` (default: Kalker's from Hertz at the static wheel load). Then the equivalent conicity,
    b0, r0, the contact-angle parameter and the roll coefficient come from the contact geometry
    (:func:`ridesim.contact.linearise.contact_from_profiles`). With ``conicity`` given, profile
    keys may still be written: they state the pair the conicity assumes and are the defaults of
    ``--wheel/--rail/--inclination`` overrides (:func:`ridesim.contact.resolve_contact`), but the
    given numbers are used. Or **from a contact table**: ``table`` (a file, relative to the vehicle
    file; ridesim's contact-table CSV or DYTSI's RSGEO format, :mod:`ridesim.contact.tablefile`),
    optionally ``f11``, ``f22`` (the level at y = 0) and ``amplitude``; the conicity, b0, r0,
    epsilon and sigma come from the table (no other key goes with it).
    ``gravitational`` (true/false, default true) in every case; see :mod:`ridesim.contact`.
``[lateral.nonlinear]`` (optional; only the nonlinear coach, :mod:`ridesim.nonlinear`, uses it)
    ``bump_stop_clearance`` [m], the free play of the secondary lateral bump stop either way, and
    ``bump_stop_stiffness`` [N/m] per bogie beyond it (both or neither); ``yaw_damper_series_stiffness``
    [N/m] (the damper's mounting and rubber bushes, in series with it),
    ``yaw_damper_blow_off_force`` [N] above which the damping coefficient falls to
    ``yaw_damper_blow_off_damping`` [N s/m] (default a tenth of ``yaw_damping``), per damper. Without
    these keys the yaw dampers stay the linear ``yaw_damping`` and there is no bump stop.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..contact import Contact
from .tables import NUMBER, read_table

_NUM = NUMBER
_SCHEMA = {
    "car_body": {
        "roll_inertia": (_NUM, True, "kg m^2", (1e3, 1e7)),
        "yaw_inertia": (_NUM, True, "kg m^2", (1e4, 1e8)),
        "cog_height": (_NUM, True, "m", (0.3, 5.0)),
        "floor_height": (_NUM, False, "m", (0.3, 5.0)),
    },
    "payload": {
        "cog_height": (_NUM, False, "m", (0.3, 5.0)),
        "width": (_NUM, False, "m", (0.0, 5.0)),
    },
    "bogies": {
        "roll_inertia": (_NUM, True, "kg m^2", (10.0, 1e5)),
        "yaw_inertia": (_NUM, True, "kg m^2", (10.0, 1e5)),
        "cog_height": (_NUM, True, "m", (0.1, 2.0)),
    },
    "wheelsets": {
        "mass": (_NUM, False, "kg", (100.0, 1e4)),
        "yaw_inertia": (_NUM, True, "kg m^2", (10.0, 1e4)),
        "spin_inertia": (_NUM, False, "kg m^2", (5.0, 2e3)),
    },
    "primary": {
        "lateral_stiffness": (_NUM, True, "N/m", (1e4, 1e9)),
        "longitudinal_stiffness": (_NUM, True, "N/m", (1e4, 1e9)),
        "lateral_damping": (_NUM, False, "N s/m", (0.0, 1e7)),
        "longitudinal_damping": (_NUM, False, "N s/m", (0.0, 1e7)),
        "semi_spacing": (_NUM, True, "m", (0.2, 2.0)),
        "height": (_NUM, True, "m", (0.1, 2.0)),
    },
    "secondary": {
        "lateral_stiffness": (_NUM, True, "N/m", (1e3, 1e9)),
        "lateral_damping": (_NUM, False, "N s/m", (0.0, 1e7)),
        "longitudinal_stiffness": (_NUM, False, "N/m", (0.0, 1e9)),
        "semi_spacing": (_NUM, True, "m", (0.2, 2.0)),
        "height": (_NUM, True, "m", (0.2, 3.0)),
        "anti_roll_stiffness": (_NUM, False, "N m/rad", (0.0, 1e9)),
        "yaw_damping": (_NUM, False, "N s/m", (0.0, 1e8)),
        "yaw_damper_semi_spacing": (_NUM, False, "m", (0.2, 2.5)),
    },
    "contact": {
        "conicity": (_NUM, False, "-", (0.0, 1.0)),
        "rolling_radius": (_NUM, False, "m", (0.2, 0.8)),
        "semi_contact_distance": (_NUM, False, "m", (0.4, 1.2)),
        "f11": (_NUM, False, "N", (1e5, 1e9)),
        "f22": (_NUM, False, "N", (1e5, 1e9)),
        "gravitational": ("bool", False, "-", None),
        "contact_angle_parameter": (_NUM, False, "-", (0.0, 100.0)),
        "roll_coefficient": (_NUM, False, "-", (0.0, 100.0)),
        "wheel": ("str", False, "-", None),
        "wheel_right": ("str", False, "-", None),
        "rail": ("str", False, "-", None),
        "inclination": ("str", False, "-", None),
        "gauge": (_NUM, False, "m", (0.9, 1.8)),
        "flange_back": (_NUM, False, "m", (0.85, 1.75)),
        "amplitude": (_NUM, False, "m", (0.5e-3, 6e-3)),
        "table": ("str", False, "-", None),
    },
    "nonlinear": {
        "bump_stop_clearance": (_NUM, False, "m", (1e-3, 0.2)),
        "bump_stop_stiffness": (_NUM, False, "N/m", (1e4, 1e9)),
        "yaw_damper_series_stiffness": (_NUM, False, "N/m", (1e5, 1e10)),
        "yaw_damper_blow_off_force": (_NUM, False, "N", (100.0, 1e6)),
        "yaw_damper_blow_off_damping": (_NUM, False, "N s/m", (1e2, 1e8)),
        "normal_contact": ("str", False, "-", None),
    },
}
_REQUIRED_TABLES = ("car_body", "bogies", "wheelsets", "primary", "secondary", "contact")


def lateral_entry(table: str, key: str) -> tuple | None:
    """The schema entry ``(kind, required, unit, plausible range or None)`` of ``[lateral.TABLE]
    KEY``, or None when the schema knows no such key (for the ``[uncertain]`` table's checks)."""
    return _SCHEMA.get(table, {}).get(key)


@dataclass(frozen=True)
class LateralParameters:
    """The resolved ``[lateral.*]`` tables (SI units; see the module docstring)."""

    body_roll_inertia: float
    body_yaw_inertia: float
    body_cog_height: float
    floor_height: float
    payload_cog_height: float | None
    payload_width: float
    bogie_roll_inertia: float
    bogie_yaw_inertia: float
    bogie_cog_height: float
    wheelset_mass: float
    wheelset_yaw_inertia: float
    primary: dict
    secondary: dict
    contact: Contact
    #: the file's profile keys (wheel, rail, inclination, gauge, flange_back, amplitude), or None
    contact_profiles: dict | None = None
    #: the numbers the file gives in [lateral.contact] (conicity, f11, ...), as given
    contact_given: dict | None = None
    #: the [lateral.nonlinear] keys given (bump stop, yaw-damper series stiffness and blow-off)
    nonlinear: dict | None = None
    #: a wheelset's polar moment of inertia [kg m^2] as given, or None (the nonlinear coach's
    #: default, ridesim.nonlinear.coach.DEFAULT_SPIN_INERTIA)
    wheelset_spin_inertia: float | None = None
    #: (path, sha256) of the contact table file of ``[lateral.contact] table``, or None
    contact_table: tuple | None = None


_PROFILE_KEYS = ("wheel", "wheel_right", "rail", "inclination", "gauge", "flange_back", "amplitude")
_GIVEN_KEYS = ("conicity", "semi_contact_distance", "f11", "f22")
_OPTIONAL_GIVEN = ("contact_angle_parameter", "roll_coefficient")


def lateral_from_dict(data, wheelset_mass: float | None, payload_mass: float, errors: list,
                      running_mass: float | None = None):
    """Check the ``lateral`` table of a vehicle file; append problems to ``errors``.

    ``running_mass`` [kg]: the vehicle's mass without its wheelsets (body, equipment, payload,
    bogie frames), for the static wheel load when the contact comes from profiles.

    Returns a :class:`LateralParameters`, or None when the table has problems (then ``errors`` says
    which, each naming its key).
    """
    if not isinstance(data, dict):
        errors.append(f"[lateral] must be a table of tables, got {data!r}")
        return None
    for key in data:
        if key not in _SCHEMA:
            errors.append(f"'lateral.{key}' is not a known table; tables: {', '.join(_SCHEMA)}")
    t = {}
    n0 = len(errors)
    for name in _SCHEMA:
        if name not in data and name in _REQUIRED_TABLES:
            errors.append(f"table [lateral.{name}] is missing")
            continue
        t[name] = read_table(f"lateral.{name}", data.get(name, {}), _SCHEMA[name], errors)
    if len(errors) > n0:
        return None
    mass = t["wheelsets"].get("mass", wheelset_mass)
    if mass is None:
        errors.append("lateral.wheelsets.mass is missing [kg] (and [wheelsets] gives no mass)")
    pl_height = t["payload"].get("cog_height")
    if payload_mass > 0.0 and pl_height is None:
        errors.append("lateral.payload.cog_height is missing [m]: the payload's height is needed "
                      "for the body's roll inertia")
    sec = dict(t["secondary"])
    for key in ("lateral_damping", "longitudinal_stiffness", "anti_roll_stiffness", "yaw_damping"):
        sec.setdefault(key, 0.0)
    sec.setdefault("yaw_damper_semi_spacing", sec["semi_spacing"])
    prim = dict(t["primary"])
    for key in ("lateral_damping", "longitudinal_damping"):
        prim.setdefault(key, 0.0)
    if sec["longitudinal_stiffness"] == 0.0 and sec["yaw_damping"] == 0.0:
        errors.append("lateral.secondary needs longitudinal_stiffness or yaw_damping > 0: without "
                      "either the bogie has no yaw restraint against the body")
    cb = t["car_body"]
    nl = _nonlinear(t["nonlinear"], sec, errors)
    if len(errors) > n0:
        return None
    contact, profiles, given, table = _contact(t["contact"], mass, running_mass, errors)
    if len(errors) > n0:
        return None
    return LateralParameters(
        body_roll_inertia=cb["roll_inertia"], body_yaw_inertia=cb["yaw_inertia"],
        body_cog_height=cb["cog_height"], floor_height=cb.get("floor_height", cb["cog_height"]),
        payload_cog_height=pl_height, payload_width=t["payload"].get("width", 0.0),
        bogie_roll_inertia=t["bogies"]["roll_inertia"], bogie_yaw_inertia=t["bogies"]["yaw_inertia"],
        bogie_cog_height=t["bogies"]["cog_height"],
        wheelset_mass=mass, wheelset_yaw_inertia=t["wheelsets"]["yaw_inertia"],
        primary=prim, secondary=sec,
        contact=contact, contact_profiles=profiles, contact_given=given, nonlinear=nl,
        wheelset_spin_inertia=t["wheelsets"].get("spin_inertia"),
        contact_table=table,
    )


def _nonlinear(t: dict, sec: dict, errors: list) -> dict:
    """The checked [lateral.nonlinear] keys (both bump-stop keys or neither; the yaw-damper
    keys need a yaw damper)."""
    bump = [k for k in ("bump_stop_clearance", "bump_stop_stiffness") if k in t]
    if len(bump) == 1:
        errors.append(f"lateral.nonlinear gives {bump[0]} alone: a bump stop needs both "
                      "bump_stop_clearance [m] and bump_stop_stiffness [N/m]")
    damper = [k for k in t if k.startswith("yaw_damper")]
    if damper and sec["yaw_damping"] == 0.0:
        errors.append(f"lateral.nonlinear gives {', '.join(damper)} but lateral.secondary.yaw_damping "
                      "is 0: there is no yaw damper to make nonlinear")
    if "yaw_damper_blow_off_damping" in t and "yaw_damper_blow_off_force" not in t:
        errors.append("lateral.nonlinear.yaw_damper_blow_off_damping needs yaw_damper_blow_off_force")
    if t.get("normal_contact", "elastic") not in ("elastic", "rigid"):
        errors.append(f"lateral.nonlinear.normal_contact = {t['normal_contact']!r}: give \"elastic\" "
                      "(Hertzian multi-point contact, the default) or \"rigid\" (one contact point "
                      "per wheel)")
    return dict(t)


def _contact(c: dict, wheelset_mass, running_mass, errors: list):
    """(Contact, profile keys or None, given numbers, (table path, sha256) or None) of a checked
    [lateral.contact] table."""
    profiles = {k: c[k] for k in _PROFILE_KEYS if k in c} or None
    given = {k: c[k] for k in (*_GIVEN_KEYS, "rolling_radius") if k in c}
    grav = c.get("gravitational", True)
    from ..contact.linear import G_ACC

    load = None
    if running_mass is not None and wheelset_mass is not None:
        load = 0.5 * (running_mass + 4.0 * wheelset_mass) * G_ACC / 4.0
    if "table" in c:
        other = [k for k in c if k not in ("table", "f11", "f22", "gravitational", "amplitude")]
        if other:
            errors.append(f"lateral.contact gives a contact table, so {', '.join(other)} cannot go "
                          "with it (the table gives the geometry and the rolling radius; f11, f22 "
                          "may set the creep coefficients' level at y = 0)")
            return None, None, None, None
        from ..contact.linearise import contact_from_table
        from ..contact.tablefile import read_contact_table
        from ..errors import RidesimError

        try:
            sha = read_contact_table(c["table"]).sha256
            ct = contact_from_table(c["table"], load, f11=c.get("f11"), f22=c.get("f22"),
                                    gravitational=grav, amplitude=c.get("amplitude", 3e-3),
                                    sha256=sha)
        except RidesimError as exc:
            errors.append(f"lateral.contact.table: {exc}")
            return None, None, None, None
        if "amplitude" in c:
            given["amplitude"] = c["amplitude"]   # the nonlinear coach's linear twin takes it too
        return ct, None, given, (c["table"], sha)
    if "rolling_radius" not in c:
        errors.append("lateral.contact.rolling_radius is missing [m] (needed unless the contact "
                      "comes from a contact table)")
        return None, None, None, None
    if "conicity" in c:
        missing = [k for k in ("semi_contact_distance", "f11", "f22") if k not in c]
        if missing:
            errors.append(f"lateral.contact gives a conicity, so it needs {', '.join(missing)} too "
                          "(or give wheel and rail instead of the conicity)")
            return None, None, None, None
        keys = (*_GIVEN_KEYS, *(k for k in _OPTIONAL_GIVEN if k in c), "rolling_radius")
        return Contact(**{k: c[k] for k in keys}, gravitational=grav), profiles, given, None
    if not (profiles and "wheel" in profiles and "rail" in profiles):
        errors.append("lateral.contact needs either a conicity (with semi_contact_distance, f11, f22), "
                      "the profiles: wheel and rail (e.g. wheel = \"S1002\", rail = \"60E1\"), or a "
                      "contact table (table = \"FILE\")")
        return None, None, None, None
    if "semi_contact_distance" in c:
        errors.append("lateral.contact.semi_contact_distance comes from the profiles' contact points "
                      "when wheel and rail are given; remove it (or give a conicity)")
        return None, None, None, None
    from ..contact.linearise import contact_from_profiles, profile_spec
    from ..errors import RidesimError

    spec = profile_spec(profiles, {})
    try:
        ct = contact_from_profiles(spec, c["rolling_radius"], load, f11=c.get("f11"),
                                   f22=c.get("f22"), gravitational=grav)
    except RidesimError as exc:
        errors.append(f"lateral.contact: {exc}")
        return None, None, None, None
    return ct, profiles, given, None

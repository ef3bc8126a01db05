"""Profiles mounted on a track: gauge, rail inclination, flange-back spacing, nominal radius.

Frames (as :mod:`ridesim.contact.linear`): X forward, Y to the left, Z up; the track frame has its
origin on the track centre line in the plane of the two rails' tops. Each side is described in its
**outward** lateral coordinate v (v = Y on the left, v = -Y on the right), in which both sides look
like the profiles of :mod:`ridesim.contact.profiles` (drawn towards the field side).

- **Rail.** The profile is turned from its built-in cant to the inclination asked for (the field
  side rises: a 1:N inclination tilts the head towards the track centre by atan(1/N)); its highest
  point is put at Z = 0; the **gauge point**, where the gauge face is ``gauge_depth`` below the
  top (14 mm, EN 13848-1 and the Manchester benchmark), is put at v = gauge / 2. The part of the
  turned profile that is still a function Z(v) either side of the top is kept.
- **Wheel.** The flange backs of the two wheels are ``flange_back`` apart; the profile origin is
  then at u = flange_back / 2 - flange_back_y from the wheelset centre (outward), and the rolling
  radius there is the nominal ``radius``: r(u) = radius - (z(y) - z(0)), y = u - u0.

Defaults are the Manchester benchmark's set-up (CONTACT user guide): gauge 1435 mm, 1:40, flange
backs 1360 mm, radius 460 mm. Indian broad gauge: 1676 mm, rail inclination 1:20 (RDSO practice),
wheel gauge (flange-back spacing) 1600 mm +2/-1 mm (Indian Railways' IRIMEE training notes "Wheel
Set / Wheel Defects", as quoted in a public repository; not checked against IRCA Part III):
``Mounting.indian_broad_gauge()``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from ..errors import InputError
from .profiles import Profile, load_profile

#: Depth below the top of rail at which the gauge is measured [m] (EN 13848-1; CONTACT GAUGHT).
GAUGE_DEPTH = 14e-3
#: Indian broad gauge [m] and its wheel gauge (flange-back spacing) [m]; see the module docstring.
BROAD_GAUGE, BROAD_GAUGE_FLANGE_BACK = 1.676, 1.600


def parse_inclination(value) -> float:
    """A rail inclination as an angle [rad]: ``"1:40"``, ``40`` (meaning 1:40), ``0`` / ``"none"``
    (upright) or an angle given as ``"0.025rad"``."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        n = float(value)
        if n == 0.0:
            return 0.0
        if not (math.isfinite(n) and 5.0 <= n <= 1000.0):
            raise InputError(f"inclination {value!r}: give 1:N with N between 5 and 1000, or 0 (upright)")
        return math.atan(1.0 / n)
    text = str(value).strip().lower()
    if text in ("0", "none", "upright", "0:1"):
        return 0.0
    try:
        if text.endswith("rad"):
            angle = float(text[:-3])
            if not (math.isfinite(angle) and 0.0 <= angle <= 0.2):
                raise ValueError
            return angle
        if ":" in text:
            a, b = text.split(":", 1)
            if float(a) != 1.0 or float(b) == 0.0:   # 1:0 is no slope (upright is 0 or none)
                raise ValueError
            return parse_inclination(float(b))
        return parse_inclination(float(text))
    except ValueError:
        raise InputError(f"inclination {value!r}: give 1:N (e.g. 1:40, 1:20), 0 for an upright "
                         "rail, or an angle such as 0.025rad") from None


def inclination_label(angle: float) -> str:
    """``"1:40"`` for atan(1/40), ``"0"`` for upright."""
    return "0" if angle == 0.0 else f"1:{1.0 / math.tan(angle):.4g}"


#: Plausible gauge less flange-back distance [m], generously: twice a flange's thickness and the
#: flangeway clearance, about 75 mm on standard and Indian broad gauge (1435 - 1360, 1676 - 1600).
FLANGEWAY = (0.020, 0.250)


@dataclass(frozen=True)
class Mounting:
    """How the profiles sit on the track (SI units; defaults: the Manchester benchmark)."""

    gauge: float = 1.435                #: track gauge [m], at ``gauge_depth`` below the top
    inclination: float = math.atan(1.0 / 40.0)   #: rail inclination [rad]
    flange_back: float = 1.360          #: distance between the wheels' flange backs [m]
    radius: float = 0.460               #: nominal rolling radius at the wheel profile's origin [m]
    gauge_depth: float = GAUGE_DEPTH    #: [m]

    def __post_init__(self):
        checks = (("gauge", 0.9, 1.8, "m"), ("flange_back", 0.85, 1.75, "m"), ("radius", 0.2, 0.8, "m"),
                  ("inclination", 0.0, 0.2, "rad"), ("gauge_depth", 0.0, 0.03, "m"))
        for name, lo, hi, unit in checks:
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and lo <= v <= hi):
                raise InputError(f"{name} = {v!r} [{unit}] is outside {lo:g}-{hi:g} {unit} (SI units: "
                                 f"a gauge of 1435 mm is 1.435)")
        gap = self.gauge - self.flange_back
        if not (FLANGEWAY[0] <= gap <= FLANGEWAY[1]):
            raise InputError(f"flange_back = {self.flange_back * 1e3:g} mm on a gauge of "
                             f"{self.gauge * 1e3:g} mm: the gauge less the flange-back distance must be "
                             f"{FLANGEWAY[0] * 1e3:g}-{FLANGEWAY[1] * 1e3:g} mm (about 75: 1360 mm on "
                             "1435, 1600 on 1676); give the flange backs with --flange-back MM (or "
                             "flange_back in the vehicle file)")

    @classmethod
    def indian_broad_gauge(cls, **kw) -> "Mounting":
        """1676 mm gauge, 1:20, flange backs 1600 mm (see the module docstring), radius 457.5 mm
        (the LHB coach's 915 mm new wheel, as the ``lhb-tare`` preset)."""
        kw.setdefault("gauge", BROAD_GAUGE)
        kw.setdefault("inclination", math.atan(1.0 / 20.0))
        kw.setdefault("flange_back", BROAD_GAUGE_FLANGE_BACK)
        kw.setdefault("radius", 0.4575)
        return cls(**kw)

    def describe(self) -> dict:
        return {"gauge_mm": self.gauge * 1e3, "inclination": inclination_label(self.inclination),
                "flange_back_mm": self.flange_back * 1e3, "radius_mm": self.radius * 1e3,
                "gauge_depth_mm": self.gauge_depth * 1e3}


@dataclass(frozen=True)
class Side:
    """One side's mounted wheel and rail, in that side's outward coordinates [m]."""

    wheel: Profile
    rail: Profile
    wheel_u: np.ndarray       #: wheel points' outward distance from the wheelset centre
    radius: np.ndarray        #: rolling radius at wheel_u
    rail_v: np.ndarray        #: rail points' outward distance from the track centre
    rail_z: np.ndarray        #: rail height above the top-of-rail plane
    r_spline: CubicSpline
    z_spline: CubicSpline
    wheel_origin: float       #: u of the wheel profile's origin
    rail_offset: tuple        #: (v of the rail profile's origin, angle it was turned by [rad])


@dataclass(frozen=True)
class Wheelset:
    """A wheelset's two wheels on their two rails (the input of :func:`contact_geometry`)."""

    left: Side
    right: Side
    mounting: Mounting

    def describe(self) -> dict:
        return {**self.mounting.describe(), "wheel_left": self.left.wheel.name,
                "wheel_right": self.right.wheel.name, "rail_left": self.left.rail.name,
                "rail_right": self.right.rail.name}


#: Steepest slope kept [-] (84 degrees): contact needs a face less steep than that (a flange is at
#: most about 70 degrees), and near-vertical faces would make the spline of z(y) oscillate.
MAX_SLOPE = 10.0


def _usable(y, z, start: int) -> tuple[int, int]:
    """First and last index of the part around ``start`` that is a function z(y) no steeper than
    MAX_SLOPE (vertical faces, a flange back, an overhang after turning are left out)."""
    def ok(i, j):
        dy = y[j] - y[i]
        return dy > 0.0 and abs(z[j] - z[i]) <= MAX_SLOPE * dy

    lo = start
    while lo > 0 and ok(lo - 1, lo):
        lo -= 1
    hi = start
    while hi < y.size - 1 and ok(hi, hi + 1):
        hi += 1
    return lo, hi


def _rail(rail: Profile, m: Mounting):
    a = m.inclination - rail.built_in_inclination
    c, s = math.cos(a), math.sin(a)
    y = c * rail.y - s * rail.z
    z = s * rail.y + c * rail.z
    top = int(np.argmax(z))
    z = z - z[top]
    # the gauge point: walking from the top towards the track centre, where the face first
    # reaches gauge_depth below the top (on the whole turned profile, steep faces included)
    below = np.flatnonzero(z[:top + 1] <= -m.gauge_depth)
    if below.size == 0:
        raise InputError(f"rail {rail.name!r}: its gauge face does not reach {m.gauge_depth * 1e3:g} mm "
                         "below the top (mounted), so the gauge point is not defined")
    k = below[-1]
    t = (-m.gauge_depth - z[k]) / (z[k + 1] - z[k])
    y_gauge = y[k] + t * (y[k + 1] - y[k])
    lo, hi = _usable(y, z, top)
    y, z = y[lo:hi + 1], z[lo:hi + 1]
    v = 0.5 * m.gauge + (y - y_gauge)
    return v, z, 0.5 * m.gauge - y_gauge, a


def _wheel(wheel: Profile, m: Mounting):
    if not wheel.y[0] <= 0.0 <= wheel.y[-1]:
        raise InputError(f"wheel {wheel.name!r}: its lateral origin y = 0 (where the nominal radius is "
                         f"measured) lies outside the profile ({wheel.y[0] * 1e3:.4g} to "
                         f"{wheel.y[-1] * 1e3:.4g} mm)")
    u0 = 0.5 * m.flange_back - wheel.flange_back_y
    z0 = float(np.interp(0.0, wheel.y, wheel.z))
    lo, hi = _usable(wheel.y, wheel.z, int(np.searchsorted(wheel.y, 0.0)))
    y, z = wheel.y[lo:hi + 1], wheel.z[lo:hi + 1]
    return u0 + y, m.radius - (z - z0), u0


def _side(wheel: Profile, rail: Profile, m: Mounting) -> Side:
    u, r, u0 = _wheel(wheel, m)
    v, z, v0, a = _rail(rail, m)
    return Side(wheel=wheel, rail=rail, wheel_u=u, radius=r, rail_v=v, rail_z=z,
                r_spline=CubicSpline(u, r), z_spline=CubicSpline(v, z), wheel_origin=u0,
                rail_offset=(v0, a))


def mount(wheel, rail, mounting: Mounting | None = None, wheel_right=None, rail_right=None) -> Wheelset:
    """Mount wheel and rail profiles (names, files or :class:`Profile`) on a track.

    ``wheel_right`` / ``rail_right`` give a different right wheel / rail (default: the same as the
    left); all profiles are drawn towards the field side, so no mirroring is asked of the user.
    """
    m = mounting or Mounting()
    wl = load_profile(wheel, "wheel")
    rl = load_profile(rail, "rail")
    wr = wl if wheel_right is None else load_profile(wheel_right, "wheel")
    rr = rl if rail_right is None else load_profile(rail_right, "rail")
    return Wheelset(left=_side(wl, rl, m), right=_side(wr, rr, m), mounting=m)

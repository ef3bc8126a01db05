"""The track's design geometry: curvature and cant along the chainage (issue 32).

Conventions (ridesim's): X forward, Y left, Z up; roll positive when the left side rises. The
curvature ``kappa`` [1/m] is signed, positive for a curve to the LEFT (centre on +Y). The cant is
stored as ``superelevation`` = the RIGHT rail's height above the LEFT rail [m], so a left-hand curve
with ordinary (positive) cant has ``superelevation > 0`` and a right-hand one ``< 0``; the track
plane's roll angle is ``phi_t = -asin(superelevation / s)``, ``s`` the rail-centre distance [m].
Between nodes both vary linearly with chainage: a clothoid transition is a linear ramp of curvature
with the cant ramping with it. File formats and limits: docs/curving-geometry.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..values import positive
from ._design_rows import KINDS, MAX_CANT_MM, MIN_RADIUS, check_cant, check_radius, design_rows  # noqa: F401

#: Indian Railways' broad-gauge (1676 mm) limits on curves, with where each was read. "read": in a
#: stored public source (secondary: textbook and exam-study pages quoting the IRPWM, the Indian
#: Railways Permanent Way Manual); "recalled": from memory of the IRPWM (para 404-407), not
#: confirmed in a stored source. Table and citations: docs/curving-geometry.md#limits.
INDIAN_BG_LIMITS = {
    "dynamic_gauge_mm": (1750.0, "read: V B Sood, Notes on Curves for Railways, IRICEN Pune "
                         "(centre-to-centre of the rail heads, G in C = G V^2/(127 R))"),
    "max_cant_mm": (165.0, "read: sarthaks.com exam answer (BG 16.5 cm below 120 km/h) and "
                    "experts123.com (165 mm on A and B routes, 140 mm on D and E)"),
    "max_cant_above_120_kmh_mm": (185.0, "read: sarthaks.com exam answer (BG 18.5 cm above 120 km/h)"),
    "max_cant_deficiency_mm": (75.0, "read: docslib.org 'Cant deficiency and negative "
                               "superelevation' (textbook table, BG all groups)"),
    "max_cant_deficiency_nominated_mm": (100.0, "read: docslib.org as above (A and B routes, "
                                         "nominated stock, with the Chief Engineer's approval); "
                                         "experts123.com (speeds over 100 km/h)"),
    "max_cant_excess_mm": (75.0, "read: docslib.org as above"),
    "cant_gradient_normal_1_in": (720.0, "read: RDSO committee recommendations (scribd.com doc "
                                  "266314045: 'the cant gradient of 1 in 720 permitted by the Way "
                                  "and Works Manual'); testbook.com L = 7.2 e (e in cm)"),
    "cant_gradient_max_1_in": (360.0, "recalled (IRPWM, exceptional cases)"),
    "rate_of_change_normal_mm_s": (35.0, "recalled; consistent with the read L = 0.008 Ca Vm "
                                   "(curioustab.com): 1 / (3.6 x 0.008) = 34.7 mm/s"),
    "rate_of_change_max_mm_s": (55.0, "read: RDSO committee recommendations as above (46.2 mm/s "
                                "at 120 km/h on 1 in 720 'well within the recommended 55 mm/sec')"),
}
#: The IRPWM's desirable transition length [m] is the largest of 0.008 Ca Vm, 0.008 Cd Vm and
#: 0.72 Ca (Ca, Cd cant and cant deficiency [mm], Vm [km/h]): 35 mm/s and 1 in 720. The 0.008 is
#: read (curioustab.com), the 0.72 (= 1 in 720) read (testbook.com), the "largest of three" recalled.
INDIAN_TRANSITION_LENGTH = "L = max(0.008 Ca Vm, 0.008 Cd Vm, 0.72 Ca)"

__all__ = ["INDIAN_BG_LIMITS", "INDIAN_TRANSITION_LENGTH", "KINDS", "MAX_CANT_MM", "MIN_RADIUS",
           "TrackDesign", "cant_deficiency", "read_design_csv", "steady_curve", "transition_rates",
           "uncompensated_acceleration"]


@dataclass(frozen=True, eq=False)
class TrackDesign:
    """The design alignment: curvature and superelevation at nodes, linear between them.

    Attributes
    ----------
    chainage : ndarray
        Node chainages [m], strictly increasing, at least 2.
    curvature : ndarray
        Curvature at the nodes [1/m], signed: + left-hand curve.
    superelevation : ndarray
        The right rail's height above the left rail at the nodes [m].
    source : str
        The file, or a description (``"steady curve R = 600 m, cant 100 mm"``).
    segments : tuple of (kind, start, end)
        The sections, kind one of :data:`KINDS`; classified from the nodes when not given.

    Equality is identity (the arrays are read-only); compare the arrays to compare two designs.
    """

    chainage: np.ndarray
    curvature: np.ndarray
    superelevation: np.ndarray
    source: str
    segments: tuple = ()

    def __post_init__(self):
        arrays = [np.array(getattr(self, k), dtype=float) for k in
                  ("chainage", "curvature", "superelevation")]
        if arrays[0].ndim != 1 or arrays[0].size < 2:
            raise InputError(f"{self.source}: a track design needs at least 2 nodes; got "
                             f"{arrays[0].size}")
        for name, a in zip(("chainage", "curvature", "superelevation"), arrays):
            if a.shape != arrays[0].shape:
                raise InputError(f"{self.source}: {name} has shape {a.shape}, chainage "
                                 f"{arrays[0].shape}; give one value per node")
            if not np.all(np.isfinite(a)):
                raise InputError(f"{self.source}: {name} has a NaN or infinite value at node "
                                 f"{int(np.argmin(np.isfinite(a)))}; every value must be finite")
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        if np.any(np.diff(arrays[0]) <= 0):
            i = int(np.argmax(np.diff(arrays[0]) <= 0)) + 1
            raise InputError(f"{self.source}: chainage {arrays[0][i]:g} m at node {i} does not "
                             f"increase (previous {arrays[0][i - 1]:g} m); it must increase strictly")
        if not self.segments:
            object.__setattr__(self, "segments", _classify(*arrays))

    @property
    def start(self) -> float:
        """First chainage [m]."""
        return float(self.chainage[0])

    @property
    def end(self) -> float:
        """Last chainage [m]."""
        return float(self.chainage[-1])

    @property
    def length(self) -> float:
        """Length covered [m]."""
        return self.end - self.start

    def _inside(self, s) -> np.ndarray:
        """``s`` checked to lie on the design; a chainage past an end by rounding only (1e-12 of
        the chainages' size: a sum s + a + b of offsets that should land on the end) is taken at
        the end, not refused."""
        s = np.asarray(s, dtype=float)
        tol = 1e-12 * max(1.0, abs(self.start), abs(self.end))
        lo, hi = s < self.start - tol, s > self.end + tol
        if np.all(np.isfinite(s)) and not (lo.any() or hi.any()):
            return np.clip(s, self.start, self.end)
        if not np.all(np.isfinite(s)) or lo.any() or hi.any():
            if not np.all(np.isfinite(s)):
                what = "a NaN or infinite chainage"
            elif lo.any():
                what = f"chainage {s.min():g} m is {self.start - s.min():g} m before its start"
            else:
                what = f"chainage {s.max():g} m is {s.max() - self.end:g} m past its end"
            raise InputError(f"{what}: the track design {self.source} covers {self.start:g} to "
                             f"{self.end:g} m; give a design that covers the whole run")
        return s

    def _segment(self, s, ahead=True) -> np.ndarray:
        side = "right" if ahead else "left"
        j = np.searchsorted(self.chainage, s, side=side) - 1
        return np.clip(j, 0, self.chainage.size - 2)

    def _rates(self):
        dx = np.diff(self.chainage)
        return np.diff(self.curvature) / dx, np.diff(self.superelevation) / dx

    def at(self, s):
        """Curvature [1/m] and superelevation [m] at chainages ``s`` [m] (linear between nodes).

        Raises InputError if any ``s`` lies outside ``[start, end]``, saying by how much.
        """
        s = self._inside(s)
        return (np.interp(s, self.chainage, self.curvature),
                np.interp(s, self.chainage, self.superelevation))

    def slopes(self, s):
        """d curvature / ds [1/m^2] and d superelevation / ds [-] at chainages ``s`` [m].

        Piecewise constant; at a node the segment ahead is taken (at the last node, the last one).
        """
        j = self._segment(self._inside(s))
        dk, de = self._rates()
        return dk[j], de[j]

    def section_at(self, s) -> list[str]:
        """The kind of section ("straight", "transition", "curve") at each chainage ``s`` [m];
        at a boundary the section ahead."""
        s = np.atleast_1d(self._inside(s))
        bounds = np.array([seg[1] for seg in self.segments])
        j = np.clip(np.searchsorted(bounds, s, side="right") - 1, 0, len(self.segments) - 1)
        return [self.segments[i][0] for i in j]

    def offsets(self, s, xi):
        """Lateral offset and direction of the centreline at ``s + xi``, relative to its tangent at ``s``.

        ``theta(xi) = integral of kappa from s to s + xi`` [rad] and ``v(xi) = integral of theta``
        [m, + left]. Exact for the piecewise-linear curvature: the integrals are summed piece by
        piece between the nodes crossed (no differences of large running totals). Small-angle: v is
        measured along the normal of the tangent at ``s`` as a function of arc length, i.e. it is
        the integral of theta rather than of sin(theta): on an arc the true offset is
        R (1 - cos(xi / R)), smaller by a fraction theta^2 / 12 (8e-6 at R = 1000 m, xi = 10 m;
        3e-3 at R = 100 m, xi = 20 m).

        Parameters
        ----------
        s : array_like, shape (n,)
            Chainages [m].
        xi : array_like, shape (k,)
            Forward offsets [m], may be negative.

        Returns
        -------
        v, theta : ndarray, shape (n, k)
            Lateral offset [m] and direction [rad].

        Raises
        ------
        InputError
            Some ``s + xi`` lies outside the design.
        """
        s = np.atleast_1d(np.asarray(s, dtype=float))
        xi = np.atleast_1d(np.asarray(xi, dtype=float))
        if s.ndim != 1 or xi.ndim != 1:
            raise InputError(f"offsets takes s of shape (n,) and xi of shape (k,); got "
                             f"{s.shape} and {xi.shape}")
        self._inside(s)
        t = self._inside(s[:, None] + xi[None, :])
        p = np.broadcast_to(s[:, None], t.shape).copy()
        fwd = t >= p
        x, k = self.chainage, self.curvature
        dk, _ = self._rates()
        theta, v = np.zeros(t.shape), np.zeros(t.shape)
        for _ in range(x.size):   # each pass ends one piece; a path has at most x.size - 1
            if np.all(p == t):
                break
            j = np.where(fwd, self._segment(p, ahead=True), self._segment(p, ahead=False))
            q = np.where(fwd, np.minimum(x[j + 1], t), np.maximum(x[j], t))
            kp, b, h = k[j] + dk[j] * (p - x[j]), dk[j], q - p
            v += theta * h + kp * h * h / 2 + b * h ** 3 / 6   # int_p^q (q - u) kappa(u) du
            theta += kp * h + b * h * h / 2
            p = q
        return v, theta


def _classify(x, k, e) -> tuple:
    """(kind, start, end) per section: equal adjacent pieces merged."""
    out = []
    for i in range(x.size - 1):
        if k[i] == 0 and k[i + 1] == 0 and e[i] == 0 and e[i + 1] == 0:
            kind = "straight"
        elif k[i] == k[i + 1] != 0 and e[i] == e[i + 1]:
            kind = "curve"
        else:
            kind = "transition"
        same = out and out[-1][0] == kind and (kind != "curve" or k[i] == k[i - 1] and e[i] == e[i - 1])
        if same:
            out[-1] = (kind, out[-1][1], float(x[i + 1]))
        else:
            out.append((kind, float(x[i]), float(x[i + 1])))
    return tuple(out)


def steady_curve(radius: float, cant_mm: float, start: float = 0.0, length: float = 1e5) -> TrackDesign:
    """One steady LEFT-hand curve: the ``--radius M --cant MM`` short form.

    Parameters
    ----------
    radius : float
        Radius [m], > 0 and >= :data:`MIN_RADIUS` (the short form's curve turns left; a right-hand
        curve needs a design file with a negative radius).
    cant_mm : float
        Cant [mm]: the outer (right) rail above the inner; negative for adverse cant.
    start, length : float
        First chainage and length [m] of the curve.
    """
    try:
        r, c = float(radius), float(cant_mm)
    except (TypeError, ValueError):
        raise InputError(f"radius [m] and cant [mm] must be numbers; got {radius!r}, {cant_mm!r}") from None
    if not math.isfinite(c):
        raise InputError(f"cant must be a finite number [mm]; got {cant_mm!r}")
    if not (math.isfinite(r) and r > 0):
        raise InputError(f"radius must be a finite number > 0 [m] (the short form's curve turns "
                         f"left; give a design file for a right-hand curve); got {radius!r}")
    check_radius(r, "the short form")
    check_cant(c, 1.0, None, "the short form")
    if not (math.isfinite(float(length)) and length > 0 and math.isfinite(float(start))):
        raise InputError(f"the curve's start and length must be finite and length > 0 [m]; got "
                         f"start {start!r}, length {length!r}")
    x = np.array([start, start + length], dtype=float)
    return TrackDesign(x, np.full(2, 1.0 / r), np.full(2, c * 1e-3),
                       f"steady curve R = {r:g} m, cant {c:g} mm", (("curve", float(x[0]), float(x[1])),))


def cant_deficiency(speed, curvature, superelevation, rail_distance, g=9.81):
    """Cant deficiency [m]: ``s V^2 |kappa| / g - cant``, ``cant = superelevation * sign(kappa)``.

    ``speed`` [m/s], ``curvature`` [1/m], ``superelevation`` [m], ``rail_distance`` s [m]. With V
    in km/h, R in m and s = G this is Indian practice's ``G V^2 / (127 R) - Ca`` (127 = 3.6^2 g,
    g = 9.80 m/s^2; G = 1750 mm on broad gauge; docs/curving-geometry.md). Positive: the curve is
    run faster than its equilibrium speed; negative: cant excess. Zero on straight track.
    """
    k = np.asarray(curvature, dtype=float)
    cant = np.asarray(superelevation, dtype=float) * np.sign(k)
    return rail_distance * np.asarray(speed, dtype=float) ** 2 * np.abs(k) / g - cant


def uncompensated_acceleration(speed, curvature, superelevation, rail_distance, g=9.81):
    """Lateral acceleration in the track plane not balanced by the cant [m/s^2], exact:
    ``V^2 |kappa| cos(phi) - g sin(phi)``, ``phi = asin(cant / s)``, positive towards the
    outside of the curve (arguments as :func:`cant_deficiency`)."""
    k = np.asarray(curvature, dtype=float)
    phi = np.arcsin(np.asarray(superelevation, dtype=float) * np.sign(k) / rail_distance)
    return np.asarray(speed, dtype=float) ** 2 * np.abs(k) * np.cos(phi) - g * np.sin(phi)


def transition_rates(design: TrackDesign, speed, rail_distance, g=9.81) -> dict:
    """Per transition of ``design``: chainages, length, cant gradient and rates at ``speed``.

    ``speed`` [m/s], ``rail_distance`` s [m]. Returns a dict of arrays, one entry per transition:
    ``start_m``, ``end_m``, ``length_m``, ``cant_gradient_1_in`` (N of "1 in N", from the steepest
    piece; inf if the cant does not change), ``cant_rate_mm_s`` and ``deficiency_rate_mm_s`` (the
    rate of change of cant and of cant deficiency seen at ``speed``, largest over the pieces),
    plus ``speed_m_s`` and ``rail_distance_m``. Compare with :data:`INDIAN_BG_LIMITS`.
    """
    V = float(speed)
    dk, de = design._rates()
    mid = (design.chainage[:-1] + design.chainage[1:]) / 2
    rows = []
    for kind, a, b in design.segments:
        if kind != "transition":
            continue
        inside = (mid > a) & (mid < b)
        steep = float(np.max(np.abs(de[inside])))
        # cd = sign(kappa) (s V^2 kappa / g - e): its slope's size is |s V^2 dk / g - de|
        cd = float(np.max(np.abs(rail_distance * V * V * dk[inside] / g - de[inside])))
        rows.append((a, b, b - a, 1.0 / steep if steep else math.inf, V * steep * 1e3, V * cd * 1e3))
    names = ("start_m", "end_m", "length_m", "cant_gradient_1_in", "cant_rate_mm_s",
             "deficiency_rate_mm_s")
    out = {n: np.array([r[i] for r in rows], dtype=float) for i, n in enumerate(names)}
    out.update(speed_m_s=V, rail_distance_m=float(rail_distance))
    return out


def read_design_csv(path, rail_distance=None) -> TrackDesign:
    """Read a track design from CSV: a node table or a segment list (docs/curving-geometry.md).

    Node table: ``chainage_m``, ``curvature_1/m`` or ``radius_m``, ``cant_mm``; values linear
    between nodes. Segment list: ``section`` (straight, transition, curve), ``length_m``,
    ``radius_m``, ``cant_mm``; a transition's cells are empty or ``-`` (it takes its end values
    from its neighbours); the chainage starts at 0 or at a ``# start_m = X`` comment. ``radius_m``
    is signed (+ left-hand curve) or ``straight``; ``cant_mm`` is the outer rail above the inner
    [mm] (negative: adverse), stored as superelevation with the curvature's sign.

    Parameters
    ----------
    path : str or os.PathLike
    rail_distance : float, optional
        Rail-centre distance [m]; with it a cant >= it is refused.

    Raises
    ------
    InputError
        Unknown or missing columns, a value that is not a finite number, chainage out of order or
        repeated (a jump: give a transition), a missing transition, |radius| < 100 m, |cant| > 200
        mm, cant on straight track, fewer than 2 nodes; the message names file, line and value.
    """
    path = Path(path)
    if rail_distance is not None:
        rail_distance = positive(rail_distance, "rail_distance", "m")
    x, k, e, lines = design_rows(path, rail_distance)
    if x.size < 2:
        raise InputError(f"{path}: a track design needs at least 2 nodes; found {x.size}")
    step = np.diff(x)
    if np.any(step <= 0):
        i = int(np.argmax(step <= 0)) + 1
        where = f"{path}, line {lines[i]}"
        if step[i - 1] < 0:
            raise InputError(f"{where}: chainage {x[i]:g} m is out of order (previous node "
                             f"{x[i - 1]:g} m); chainage must increase strictly")
        if k[i] != k[i - 1] or e[i] != e[i - 1]:
            raise InputError(f"{where}: chainage {x[i]:g} m is given twice with different values, "
                             "a jump in curvature or cant: give a transition between them")
        raise InputError(f"{where}: chainage {x[i]:g} m is given twice; give each node once")
    return TrackDesign(x, k, e, str(path))

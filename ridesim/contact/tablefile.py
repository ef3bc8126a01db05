"""Contact tables as input: a wheel-rail contact table from another program (or from ``ridesim
contact --out``) read instead of profiles, told apart by its content.

Two formats (docs/contact-geometry.md, "Contact tables as input"):

- **ridesim's contact-table CSV** (:mod:`ridesim.contact.table`, first line
  ``# ridesim contact table 1``): the rigid contact geometry of both wheels against the shift,
  with the profile curvatures at each contact. It becomes a :class:`~ridesim.contact.geometry.ContactGeometry`
  (without a mounted wheelset), linearised and tabulated exactly as the geometry of profiles is
  (Hertz and Kalker at the vehicle's wheel load from the curvatures).
- **DYTSI's RSGEO format** (DTU's DYTSI simulator, ``src/Application/Input/RSGEOTableReader.cpp``,
  read): blocks that start with a line beginning ``#``, then a header line of quoted column names
  separated by blanks, then one row per lateral shift, values separated by blanks. DYTSI reads the
  columns **by position** (``RSGEOTable::rsgeo_values``); their meaning, from its use in
  ``WheelSetComponent.cpp``:

  ====  ====================  ==========================================================
  0     ``rh(51)``            lateral shift y of the wheelset [m], positive towards this wheel's flange
  1     ``Normalforce``       normal force N under which the row was computed [N] (n_ref)
  2     contact angle [rad]   ``DATAN(TANDJA(1,1))``, positive rising towards the field side
  3, 4  ``a``, ``b``          Hertz semi-axes, rolling and lateral [m]
  5     ``BJA(2,1,1)+0,75``   contact point's lateral distance from the wheelset centre, on the wheel [m]
  6     ``R0J(1,1)``          rolling radius [m]
  7-9   ``c11, c22, c23``     Kalker's dimensionless coefficients: F_x = -G a b c11 xi_x,
                              F_y = -G a b (c22 xi_y + sqrt(a b) c23 xi_sp)
  10    ``BJA(3,1,1)``        contact point's height in the track frame [m] (rail-top level 0)
  11    ``Penetration``       Hertz approach under N [m] (DYTSI's elastic normal force; unused here)
  12    (optional)            DYTSI overwrites it with the contact's position from the track centre
  ====  ====================  ==========================================================

  It is a **one-wheel** table: DYTSI evaluates the left wheel at y and the right wheel at -y
  (``find_rsgeodata``: lat_disp[RIGHT] = -y), so the wheelset is symmetric and the usable
  shifts are those whose mirror is also in the table. Several blocks are DYTSI's several contact
  points (it sums their forces); ridesim has one contact point per wheel, so a file of several
  blocks is refused.

  **Derived** (DYTSI keeps the wheelset's roll and height as states and finds the normal forces
  from the change of penetration; its contact point on the rail is
  y + a_w cos(phi) + r sin(phi), ``find_rsgeodata``): the quasi-static **roll** of a rigid
  wheelset whose both wheels touch at the tabulated points. The contact point (a_w, -r) of the
  wheel, rolled by phi about the axle, lies at height h + s a_w sin(phi) - r cos(phi) (s = +1
  left, -1 right); equal to each rail's contact height z (column 10) on both sides,
  (a_wL + a_wR) sin(phi) - (r_L - r_R) cos(phi) = z_L - z_R, solved exactly for phi. The contact
  points' distances from the track centre are b_L = y + a_wL cos(phi) + r_L sin(phi) and
  b_R = -y + a_wR cos(phi) - r_R sin(phi). Kalker's coefficients in N: f11 = G a b c11,
  f22 = G a b c22, f23 = G (a b)^1.5 c23, with G = E / (2 (1 + nu)) of
  :mod:`ridesim.contact.hertz` (steel, 210 GPa, 0.28: 82 GPa; DYTSI's Cooperrider car uses
  2.1e11 / (2 (1 - 0.27)), which is not the shear modulus). For the linear model they are taken
  at y = 0 and scaled from the table's normal force to the vehicle's wheel load by Hertz's
  (N / n_ref)^(2/3), the scaling the nonlinear coach applies.

Both give the shifts **resampled** (linear interpolation) onto a uniform grid symmetric about
y = 0 when the file's grid is not uniform (or, for RSGEO, not symmetric), at the file's smallest
step (at least 1 micrometre, rounded down to a divisor of 3 mm so that +-3 mm is on the grid); a
uniform grid (for RSGEO a symmetric one) is kept as it is.

Checks (one :class:`~ridesim.errors.InputError` naming the file, what is wrong and what is
allowed, before anything is computed): a missing or unreadable file; neither format; a missing
column or a row of the wrong length (a file cut short); a header without rows; a value that is
not a number or not finite; shifts not strictly increasing (repeated or going back); rolling
radii, normal forces, semi-axes or Kalker's coefficients <= 0; shifts that do not cover
+-:data:`MIN_SPAN` (3 mm, the amplitude of the EN 15302 conicity).
"""

from __future__ import annotations

import hashlib
import math
import os
from dataclasses import dataclass

import numpy as np

from ..errors import InputError

#: The shifts a table must cover either way [m]: the amplitude of the EN 15302 conicity.
MIN_SPAN = 3e-3
#: Smallest grid step a table is resampled to [m], and most shifts it may have.
MIN_STEP, MAX_SHIFTS = 1e-6, 20001
FORMATS = ("ridesim-csv", "rsgeo")
#: DYTSI's RSGEO columns by position (``RSGEOTable::rsgeo_values``), as named here.
RSGEO_COLUMNS = ("y", "normal_force", "contact_angle", "a", "b", "wheel_lateral", "rolling_radius",
                 "c11", "c22", "c23", "contact_height", "penetration")
#: The columns of ridesim's CSV that a contact table as input needs.
CSV_COLUMNS = ("y_mm", "r_left_mm", "r_right_mm", "gamma_left_rad", "gamma_right_rad", "roll_rad",
               "height_mm", "wheel_y_left_mm", "wheel_y_right_mm", "rail_v_left_mm",
               "rail_v_right_mm", "rail_y_left_mm", "rail_y_right_mm", "kappa_wheel_left_1pm",
               "kappa_wheel_right_1pm", "kappa_rail_left_1pm", "kappa_rail_right_1pm",
               "second_gap_left_mm", "second_gap_right_mm")


@dataclass(frozen=True)
class ContactTableFile:
    """A contact table read from a file (SI units, uniform shifts symmetric about y = 0)."""

    path: str
    format: str                 #: one of :data:`FORMATS`
    sha256: str                 #: of the file's bytes: the table's identity in a run's key
    geometry: object            #: a ContactGeometry (ridesim CSV, or RSGEO's derived geometry)
    #: RSGEO: per side, Kalker's coefficients f11, f22 [N], f23 [N m] and the normal force
    #: n_ref [N] against the shifts; None for ridesim's CSV (Hertz at the vehicle's wheel load)
    creep: dict | None
    resampled: bool

    @property
    def source(self) -> str:
        return f"contact table {self.path} ({self.format}, sha256 {self.sha256[:12]})"


def file_sha256(path) -> str:
    try:
        with open(path, "rb") as fh:
            return hashlib.sha256(fh.read()).hexdigest()
    except OSError as exc:
        raise InputError(f"cannot read contact table {os.fspath(path)!r}: "
                         f"{exc.strerror or exc}") from None


def table_identity(path) -> tuple:
    """The sorted (name, value) pairs a run carries for a contact table (``table``: its absolute
    path, ``table_sha256``: its content hash), after the table is read and checked."""
    t = read_contact_table(path)
    return (("table", os.path.abspath(os.fspath(path))), ("table_sha256", t.sha256))


def read_contact_table(path) -> ContactTableFile:
    """Read and check a contact table in either format (module docstring)."""
    path = os.fspath(path)
    sha = file_sha256(path)
    try:
        with open(path, encoding="utf-8") as fh:
            lines = fh.read().splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read contact table {path!r}: "
                         f"{getattr(exc, 'strerror', None) or exc}") from None
    first = next((ln for ln in lines if ln.strip()), "")
    from .table import MAGIC

    if first.strip() == MAGIC:
        g, resampled = _from_csv(path)
        return ContactTableFile(path, "ridesim-csv", sha, g, None, resampled)
    if first.startswith("#"):
        g, creep, resampled = _from_rsgeo(path, lines)
        return ContactTableFile(path, "rsgeo", sha, g, creep, resampled)
    raise InputError(f"{path}: not a contact table: ridesim's CSV starts with {MAGIC!r} "
                     "(`ridesim contact --out`), DYTSI's RSGEO format with a line starting '#' "
                     "and a header of quoted column names")


def _grid(path: str, y: np.ndarray, symmetric: bool, where=lambda i: "") -> tuple[np.ndarray, bool]:
    """The uniform grid the table is used on, and whether it differs from the file's."""
    step = np.diff(y)
    bad = np.flatnonzero(~(step > 0.0))
    if bad.size:
        i = int(bad[0])
        what = "repeats" if step[i] == 0.0 else "goes back to"
        raise InputError(f"{path}{where(i + 1)}: the lateral shifts must be strictly increasing; after "
                         f"y = {y[i] * 1e3:g} mm the next row {what} {y[i + 1] * 1e3:g} mm")
    lo, hi = (-min(-y[0], y[-1]), min(-y[0], y[-1])) if symmetric else (y[0], y[-1])
    if not (lo <= -MIN_SPAN * (1 - 1e-9) and hi >= MIN_SPAN * (1 - 1e-9)):
        mirror = (f" (with the right wheel at -y, {lo * 1e3:g} to {hi * 1e3:g} mm for both wheels)"
                  if symmetric else "")
        raise InputError(f"{path}: the shifts run from {y[0] * 1e3:g} to {y[-1] * 1e3:g} mm{mirror}; "
                         f"a run needs at least -{MIN_SPAN * 1e3:g} to +{MIN_SPAN * 1e3:g} mm (the "
                         "EN 15302 equivalent conicity at 3 mm)")
    uniform = np.allclose(step, step[0], rtol=1e-6, atol=0.0)
    if uniform and (not symmetric or abs(y[0] + y[-1]) <= 1e-6 * step[0]):
        return y, False
    h = max(float(step.min()) if not uniform else float(step[0]), MIN_STEP)
    h = MIN_SPAN / math.ceil(MIN_SPAN / h - 1e-9)   # +-3 mm on the grid: a divisor of 3 mm
    lo, hi = (-min(-y[0], y[-1]), min(-y[0], y[-1])) if symmetric else (y[0], y[-1])
    k0, k1 = math.ceil(lo / h - 1e-9), math.floor(hi / h + 1e-9)
    if k1 - k0 + 1 > MAX_SHIFTS:
        raise InputError(f"{path}: resampling the shifts at the file's smallest step "
                         f"{h * 1e3:.3g} mm gives {k1 - k0 + 1} of them; at most {MAX_SHIFTS}")
    return np.arange(k0, k1 + 1) * h, True


def _finite_positive(path: str, cols: dict, positive, where) -> None:
    for name, v in cols.items():
        bad = np.flatnonzero(~np.isfinite(v))
        if bad.size:
            raise InputError(f"{path}{where(int(bad[0]))}: {name} is {float(v[bad[0]])!r}; every "
                             "value must be a finite number")
    for name in positive:
        v = cols[name]
        bad = np.flatnonzero(~(v > 0.0))
        if bad.size:
            raise InputError(f"{path}{where(int(bad[0]))}: {name} = {v[bad[0]]:g}; it must be > 0 at "
                             "every shift")


def _from_csv(path: str):
    from .geometry import ContactGeometry
    from .table import read_table

    cols, _meta = read_table(path)
    missing = [c for c in CSV_COLUMNS if c not in cols]
    if missing:
        raise InputError(f"{path}: column {missing[0]} is missing; a ridesim contact table as "
                         f"input needs {', '.join(CSV_COLUMNS)}")
    # second_gap is +inf where a wheel has no second local minimum (ridesim.contact.geometry)
    _finite_positive(path, {c: cols[c] for c in CSV_COLUMNS if not c.startswith("second_gap")},
                     ("r_left_mm", "r_right_mm"),
                     lambda i: f" (row of y = {cols['y_mm'][i]:g} mm)")
    y = cols["y_mm"] * 1e-3
    grid, resampled = _grid(path, y, symmetric=False,
                            where=lambda i: f" (row of y = {cols['y_mm'][i]:g} mm)")

    def col(name, scale):
        return np.interp(grid, y, cols[name] * scale) if resampled else cols[name] * scale

    sides = {}
    for side in ("left", "right"):
        sides[side] = {"r": col(f"r_{side}_mm", 1e-3), "gamma": col(f"gamma_{side}_rad", 1.0),
                       "wheel_y": col(f"wheel_y_{side}_mm", 1e-3),
                       "rail_v": col(f"rail_v_{side}_mm", 1e-3), "rail_y": col(f"rail_y_{side}_mm", 1e-3),
                       "kappa_wheel": col(f"kappa_wheel_{side}_1pm", 1.0),
                       "kappa_rail": col(f"kappa_rail_{side}_1pm", 1.0),
                       "second_gap": col(f"second_gap_{side}_mm", 1e-3)}
    g = ContactGeometry(y=grid, roll=col("roll_rad", 1.0), height=col("height_mm", 1e-3),
                        left=sides["left"], right=sides["right"], wheelset=None)
    return g, resampled


def _rsgeo_blocks(path: str, lines: list) -> list:
    """[(header line number, names, [(line number, text), ...]), ...] of an RSGEO file."""
    blocks, i = [], 0
    while i < len(lines):
        if not lines[i].startswith("#"):
            if lines[i].strip() and not blocks:
                raise InputError(f"{path} line {i + 1}: text before the first '#' line of an RSGEO "
                                 "table")
            i += 1
            continue
        while i < len(lines) and lines[i].startswith("#"):
            i += 1
        while i < len(lines) and not lines[i].strip():
            i += 1
        if i >= len(lines):
            raise InputError(f"{path}: a '#' line with no header of column names after it (the "
                             "file is cut short)")
        names = lines[i].split()
        head = i + 1
        rows = []
        i += 1
        while i < len(lines) and not lines[i].startswith("#"):
            if lines[i].strip():
                rows.append((i + 1, lines[i]))
            i += 1
        blocks.append((head, names, rows))
    return blocks


def _from_rsgeo(path: str, lines: list):
    from .geometry import ContactGeometry
    from .hertz import E_STEEL, NU_STEEL

    blocks = _rsgeo_blocks(path, lines)
    if not blocks:
        raise InputError(f"{path}: no RSGEO table in the file")
    if len(blocks) > 1:
        raise InputError(f"{path}: {len(blocks)} RSGEO tables (DYTSI's several contact points, whose "
                         "forces it adds); ridesim's wheel-rail table has one contact point per "
                         "wheel: give a file with one table")
    head, names, rows = blocks[0]
    n = len(RSGEO_COLUMNS)
    if len(names) < n or not all(c.startswith('"') and c.endswith('"') for c in names):
        raise InputError(f"{path} line {head}: the header names {len(names)} columns; an RSGEO "
                         f"table has at least {n} quoted names, read by position as "
                         f"{', '.join(RSGEO_COLUMNS)} (DYTSI's RSGEOTable)")
    if not rows:
        raise InputError(f"{path} line {head}: a header and no rows (the file is cut short)")
    data = np.empty((len(rows), len(names)))
    for k, (ln, text) in enumerate(rows):
        cells = text.split()
        if len(cells) != len(names):
            raise InputError(f"{path} line {ln}: {len(cells)} values, the header names {len(names)} "
                             "columns (a row cut short?)")
        try:
            data[k] = [float(c) for c in cells]
        except ValueError:
            bad = next(c for c in cells if not _is_number(c))
            raise InputError(f"{path} line {ln}: {bad!r} is not a number") from None
    cols = {c: data[:, j] for j, c in enumerate(RSGEO_COLUMNS)}
    line_of = [ln for ln, _ in rows]
    _finite_positive(path, cols, ("rolling_radius", "normal_force", "a", "b", "c11", "c22"),
                     lambda i: f" line {line_of[i]}")
    y = cols["y"]
    grid, resampled = _grid(path, y, symmetric=True, where=lambda i: f" line {line_of[i]}")
    G = E_STEEL / (2.0 * (1.0 + NU_STEEL))
    side = {}
    for name, at in (("left", grid), ("right", -grid)):
        v = {c: np.interp(at, y, cols[c]) for c in RSGEO_COLUMNS}
        ab = v["a"] * v["b"]
        side[name] = v | {"f11": G * ab * v["c11"], "f22": G * ab * v["c22"],
                          "f23": G * ab**1.5 * v["c23"], "n_ref": v["normal_force"]}
    L, R = side["left"], side["right"]
    A = L["wheel_lateral"] + R["wheel_lateral"]
    B = L["rolling_radius"] - R["rolling_radius"]
    C = L["contact_height"] - R["contact_height"]
    roll = np.arctan2(B, A) + np.arcsin(np.clip(C / np.hypot(A, B), -1.0, 1.0))
    c, s = np.cos(roll), np.sin(roll)
    height = L["contact_height"] - L["wheel_lateral"] * s + L["rolling_radius"] * c
    geo = {}
    for name, sg in (("left", 1.0), ("right", -1.0)):
        v = side[name]
        geo[name] = {"r": v["rolling_radius"], "gamma": v["contact_angle"],
                     "rail_v": sg * grid + v["wheel_lateral"] * c + sg * v["rolling_radius"] * s,
                     "u": v["wheel_lateral"], "wheel_y": np.full_like(grid, np.nan),
                     "rail_y": np.full_like(grid, np.nan), "kappa_wheel": np.full_like(grid, np.nan),
                     "kappa_rail": np.full_like(grid, np.nan),
                     "second_gap": np.full_like(grid, np.nan)}
    g = ContactGeometry(y=grid, roll=roll, height=height, left=geo["left"], right=geo["right"],
                        wheelset=None)
    creep = {name: {k: side[name][k] for k in ("f11", "f22", "f23", "n_ref")} for name in side}
    return g, creep, resampled


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def write_rsgeo(geometry, wheel_load: float, path, digits: int = 10) -> None:
    """Write the left wheel of ``geometry`` (a symmetric wheelset's
    :class:`~ridesim.contact.geometry.ContactGeometry` from profiles) as an RSGEO table, with
    Hertz and Kalker under the normal load wheel_load / cos(gamma) at each shift (as
    :func:`ridesim.nonlinear.wheelrail.table_from_profiles`), values with ``digits`` digits after
    the point in exponent form (DYTSI's file has 10). The penetration column is the Hertz approach
    of the equivalent sphere, (9 N^2 / (16 E*^2 R_e))^(1/3) with R_e = 1 / (2 sqrt(A B)): an
    approximation, for DYTSI (ridesim does not read it). For tests and for exchange with DYTSI."""
    from .hertz import creep_coefficients, effective_modulus, wheel_rail_contact

    g, d = geometry, geometry.left
    e_star = effective_modulus()
    header = ('"rh(51)"\t"Normalforce"\t"DATAN(TANDJA(1,1))"\t"a(1,1)"\t"b(1,1)"\t'
              '"BJA(2,1,1)+0,75"\t"R0J(1,1)"\t"c11"\t"c22"\t"c23"\t"BJA(3,1,1)"\t"Penetration"\t'
              '"BJA(2,1,1)+0.75+rh(51)"')
    out = ["#", header]
    for i in range(g.y.size):
        n = wheel_load / math.cos(float(d["gamma"][i]))
        h = wheel_rail_contact(n, float(d["r"][i]), float(d["gamma"][i]), float(d["kappa_wheel"][i]),
                               float(d["kappa_rail"][i]))
        k = creep_coefficients(h)
        pen = (9.0 * n * n * 2.0 * math.sqrt(h.A * h.B) / (16.0 * e_star**2)) ** (1.0 / 3.0)
        u, r, phi = float(d["u"][i]), float(d["r"][i]), float(g.roll[i])
        z = float(g.height[i]) + u * math.sin(phi) - r * math.cos(phi)
        vals = (g.y[i], n, d["gamma"][i], h.a, h.b, u, r, k["C11"], k["C22"], k["C23"], z, pen, u + g.y[i])
        out.append(" ".join(f"{float(v):.{digits}e}" for v in vals))
    tmp = f"{os.fspath(path)}.tmp"
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write("\n".join(out) + "\n")
    os.replace(tmp, path)

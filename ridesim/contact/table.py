"""The contact table: the contact geometry against lateral shift as a CSV file.

This is the interchange format the nonlinear coach reads (docs/contact-geometry.md gives it in
full). The file is UTF-8 text:

- comment lines starting with ``#``: the first is ``# ridesim contact table 1``; then
  ``# key: value`` lines with the mounting and profiles (``wheel_left``, ``wheel_right``,
  ``rail_left``, ``rail_right``, ``gauge_mm``, ``inclination``, ``flange_back_mm``,
  ``radius_mm``, ``gauge_depth_mm``, ``ridesim``);
- one header line of column names, units in the names (``_mm``, ``_rad``, ``_1pm`` for 1/m);
- one row per lateral shift, ``y_mm`` increasing, values as ``repr`` of the floats (round-trip).

Columns: ``y_mm``, ``r_left_mm``, ``r_right_mm``, ``delta_r_mm``, ``gamma_left_rad``,
``gamma_right_rad``, ``roll_rad``, ``height_mm``, then for each side ``wheel_y_*_mm``,
``rail_v_*_mm``, ``rail_y_*_mm``, ``kappa_wheel_*_1pm``, ``kappa_rail_*_1pm``,
``second_gap_*_mm`` (see :class:`ridesim.contact.geometry.ContactGeometry`).
"""

from __future__ import annotations

import os

import numpy as np

from ..errors import InputError

MAGIC = "# ridesim contact table 1"


def write_table(geometry, path, extra_meta: dict | None = None) -> None:
    """Write ``geometry`` (a :class:`~ridesim.contact.geometry.ContactGeometry`) to ``path``."""
    from .. import __version__

    rows = geometry.rows()
    cols = list(rows[0])
    meta = {**geometry.wheelset.describe(), "ridesim": __version__, **(extra_meta or {})}
    lines = [MAGIC] + [f"# {k}: {v}" for k, v in meta.items()] + [",".join(cols)]
    lines += [",".join(repr(r[c]) for c in cols) for r in rows]
    tmp = f"{os.fspath(path)}.tmp"
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write("\n".join(lines) + "\n")
    os.replace(tmp, path)


def read_table(path) -> tuple[dict, dict]:
    """Read a contact table: (columns as float arrays keyed by name, metadata dict of strings)."""
    try:
        with open(path, encoding="utf-8") as fh:
            lines = fh.read().splitlines()
    except OSError as exc:
        raise InputError(f"cannot read contact table {path!r}: {exc.strerror or exc}") from None
    if not lines or lines[0].strip() != MAGIC:
        raise InputError(f"{path}: not a ridesim contact table (the first line must be {MAGIC!r})")
    meta, i = {}, 1
    while i < len(lines) and lines[i].startswith("#"):
        key, _, value = lines[i][1:].partition(":")
        meta[key.strip()] = value.strip()
        i += 1
    if i >= len(lines):
        raise InputError(f"{path}: no header line")
    cols = lines[i].split(",")
    rows = []
    for n, ln in enumerate(lines[i + 1:], start=i + 2):
        if not ln.strip():
            continue
        fields = ln.split(",")
        if len(fields) != len(cols):
            raise InputError(f"{path}: line {n} has {len(fields)} values, the header {len(cols)} "
                             "columns (a file cut short or edited?)")
        try:
            rows.append([float(v) for v in fields])
        except ValueError:
            raise InputError(f"{path}: line {n} is not all numbers") from None
    data = np.array(rows)
    if data.ndim != 2 or data.shape[1] != len(cols) or data.shape[0] < 2:
        raise InputError(f"{path}: rows must have {len(cols)} values each, at least 2 rows")
    return {c: data[:, k] for k, c in enumerate(cols)}, meta

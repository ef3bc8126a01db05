"""Universal File Format mode shapes (dataset 55, with nodes in dataset 15 or 2411) through ``pyuff``.

Dataset 55 ("data at nodes") with analysis type 2 (normal modes) is how modal-test software and
many FE programs export mode shapes: per mode its frequency [Hz], modal mass, modal viscous damping
ratio and the translations at each node; the node coordinates come from dataset 15 or 2411. A
modal mass of 0 means "not given": the shapes are then taken as mass-normalised only when the user
says so. Dataset 58 holds functions (FRFs, time histories), not mode shapes: a file with 58 but no
55 is refused with that explanation (the modes must first be identified from the FRFs).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .modes import BodyModes
from .select import Selection, body_modes

EXTRA = 'reading UFF files needs the optional extra: pip install -e ".[fe]" (pyuff)'


def read_uff(path, selection: Selection, damping_ratio: float | None = None,
             mass_normalised: bool = False) -> BodyModes:
    """Elastic modes of a UFF file's dataset 55 records at the floor stations of ``selection``.

    ``damping_ratio`` [-], when given, replaces the file's modal damping ratios;
    ``mass_normalised`` says that shapes without a modal mass are mass-normalised.
    """
    try:
        import pyuff
    except ImportError:
        raise InputError(EXTRA) from None
    where = str(path)
    try:
        sets = pyuff.UFF(str(path)).read_sets()
    except Exception as exc:   # pyuff raises bare Exceptions for files it cannot parse
        raise InputError(f"{where}: not a readable UFF file ({exc})") from None
    sets = [sets] if isinstance(sets, dict) else list(sets)
    nodes = [s for s in sets if s.get("type") in (15, 2411)]
    modes = [s for s in sets if s.get("type") == 55 and s.get("analysis_type") == 2]
    if not modes:
        kinds = sorted({s.get("type") for s in sets})
        hint = (": dataset 58 holds functions (FRFs), not mode shapes; identify the modes from them "
                "first and export them as dataset 55") if 58 in kinds else ""
        raise InputError(f"{where}: no dataset 55 of normal modes (analysis type 2); datasets found: "
                         f"{', '.join(map(str, kinds)) or 'none'}{hint}")
    if not nodes:
        raise InputError(f"{where}: no node coordinates (dataset 15 or 2411)")
    numbers = np.concatenate([np.asarray(s["node_nums"]) for s in nodes]).astype(int)
    coords = np.concatenate([np.c_[s["x"], s["y"], s["z"]] for s in nodes])
    row = {int(n): i for i, n in enumerate(numbers)}
    modes.sort(key=lambda s: s.get("mode_n", 0))
    masses = np.array([float(s.get("modal_m", 0.0) or 0.0) for s in modes])
    if np.any(masses == 0.0) and not mass_normalised:
        i = int(np.argmax(masses == 0.0))
        raise InputError(f"{where}: mode {i + 1} has no modal mass (modal_m = 0); say whether its shape "
                         "is mass-normalised (--mass-normalised) or export the modal masses")
    if np.any(masses != 0.0) and mass_normalised:
        raise InputError(f"{where}: the file gives modal masses; --mass-normalised applies only to "
                         "shapes without one")
    zeta = np.array([float(s.get("modal_damp_vis", 0.0) or 0.0) for s in modes])
    if damping_ratio is not None:
        zeta = np.full(len(modes), float(damping_ratio))

    def displacements(i):
        s = modes[i]
        d = np.full((numbers.size, 3), np.nan)
        for k, n in enumerate(np.asarray(s["node_nums"]).astype(int)):
            if n in row:
                d[row[n]] = [np.real(s[f"r{j}"][k]) for j in (1, 2, 3)]
        return d

    return body_modes(numbers, coords, [float(s["freq"]) for s in modes], displacements, selection,
                      where, damping_ratios=zeta, modal_masses=None if mass_normalised else masses,
                      description="UFF dataset 55 normal modes")

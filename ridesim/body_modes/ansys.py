"""ANSYS Mechanical APDL modal results (``.rst``) through ``ansys-mapdl-reader`` (extra ``fe``).

The reader takes the frequencies of the result's sets (``Result.time_values``, [Hz] for a modal
analysis) and the nodal translations UX, UY, UZ of each set (``Result.nodal_displacement``), and
hands them to :func:`ridesim.body_modes.select.body_modes` with the user's choice of floor nodes,
axes and units. ANSYS writes mass-normalised mode shapes unless told otherwise (MODOPT with
Nrmkey = OFF, the default): phi^T M phi = 1 in the model's mass unit. A result solved with
Nrmkey = ON (shapes scaled to a largest displacement of 1) carries no modal mass and cannot be
imported. The result holds no modal damping: the user gives the damping ratio.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .modes import BodyModes
from .select import Selection, body_modes

EXTRA = 'reading ANSYS .rst files needs the optional extra: pip install -e ".[fe]" (ansys-mapdl-reader)'


def read_ansys(path, selection: Selection, damping_ratio: float) -> BodyModes:
    """Elastic modes of an ANSYS modal result at the floor stations of ``selection``.

    Parameters
    ----------
    path : str or Path
        The ``.rst`` file of a modal analysis.
    selection : Selection
        Floor nodes, axes, units and modes (:mod:`ridesim.body_modes.select`).
    damping_ratio : float
        Modal damping ratio [-] given to every imported mode (the result holds none).

    Raises
    ------
    InputError
        The extra is missing, the file is no readable result, or a selection value is wrong.
    """
    try:
        from ansys.mapdl import reader as pymapdl_reader
    except ImportError:
        raise InputError(EXTRA) from None
    where = str(path)
    try:
        rst = pymapdl_reader.read_binary(str(path))
        frequencies = np.asarray(rst.time_values, dtype=float)
        numbers = np.asarray(rst.mesh.nnum)
        coords = np.asarray(rst.mesh.nodes, dtype=float)
    except (OSError, RuntimeError, ValueError, KeyError, AttributeError) as exc:
        raise InputError(f"{where}: not a readable ANSYS result file ({exc})") from None
    if not hasattr(rst, "nodal_displacement"):
        raise InputError(f"{where}: not a structural result (no nodal displacements)")

    def displacements(i):
        nnum, d = rst.nodal_displacement(i)
        if not np.array_equal(nnum, numbers):
            row = {int(n): k for k, n in enumerate(nnum)}
            d = np.array([d[row[int(n)]] if int(n) in row else np.full(3, np.nan) for n in numbers])
        return np.asarray(d)[:, :3]

    return body_modes(numbers, coords, frequencies, displacements, selection, where,
                      damping_ratios=np.full(frequencies.size, float(damping_ratio)),
                      description="ANSYS modal result, mass-normalised shapes (MODOPT Nrmkey = OFF)")

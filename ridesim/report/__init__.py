"""Trial reports: one self-contained HTML file from a result file (``ridesim report``).

- :mod:`~ridesim.report.build`: the inputs checked (:func:`check`) and the content gathered
  (:func:`collect`) through the store, comfort, trials and stability;
- :mod:`~ridesim.report.figures`: the figures, as PNG data URIs;
- :mod:`~ridesim.report.html` and :mod:`~ridesim.report.sections`: the page, with inline CSS and
  nothing fetched from outside;
- :mod:`~ridesim.report.sensitivity`: the section of the studies of ``ridesim sensitivity``
  (``--sensitivity STUDY.h5``).

>>> from ridesim.report import build_report
>>> html = build_report("ridesim-results.h5", trials="trials.csv", stability=True)  # doctest: +SKIP
"""

from __future__ import annotations

from .build import CRITERIA, DEFAULT_CONICITIES, DEFAULT_CRITERIA, check, collect  # noqa: F401


def build_report(path, trials=None, stability=False, criteria=DEFAULT_CRITERIA,
                 conicities=DEFAULT_CONICITIES, progress=None, sensitivity=()) -> str:
    """The HTML text of the report of a result file.

    Parameters
    ----------
    path : str or path-like
        Result file of ``ridesim simulate``.
    trials : str or path-like, optional
        Measured ride indices (validation/trial-data.md) drawn and compared with the runs.
    stability : bool
        Add the lateral stability summary of the file's vehicles and load cases.
    criteria : sequence of {"rdso", "lhb", "en12299"}
        Verdict scales; the first Sperling one shades the ride-index figures.
    conicities : sequence of float
        Equivalent conicities of the stability summary [-].
    progress : callable, optional
        ``progress(done, total)`` as the figures and values are made.
    sensitivity : sequence of str or path-like
        Complete study files of ``ridesim sensitivity``, each a section (its parameters,
        distributions, indices and figure; :mod:`ridesim.report.sensitivity`).
    """
    from .sections import render

    return render(collect(check(path, trials, stability, criteria, conicities, sensitivity),
                          progress))


__all__ = ["CRITERIA", "DEFAULT_CONICITIES", "DEFAULT_CRITERIA", "build_report", "check", "collect"]

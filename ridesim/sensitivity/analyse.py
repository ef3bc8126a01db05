"""A study's outputs analysed: Sobol' or Morris indices with their intervals, and each output's
distribution.

``sobol``: SALib's Saltelli/Jansen estimators (``SALib.analyze.sobol``: first-order after
Saltelli et al. 2010, total after Jansen 1999) with bootstrap confidence intervals
(``num_resamples`` resamples, seeded by the study's seed: the same outputs give the same
intervals bit for bit). ``morris``: mu* (the mean absolute elementary effect, on the unit
hypercube: the output's change over a parameter's whole quantile range), its bootstrap interval,
and sigma (Campolongo et al. 2007).

An output with an undefined value in any sample (NaN: a lateral ride index above the sample's
critical speed, a critical speed beyond the scan) gets no indices: the estimators need every row
of the design. It is reported with the count and reason, never with indices of the other rows.
A censored output (a critical speed beyond its scan, taken at the scan's end) gets the indices of
the censored output, with the count and reason beside them.
"""

from __future__ import annotations

import warnings

import numpy as np

#: Bootstrap resamples of the intervals and their confidence level.
RESAMPLES, CONFIDENCE = 1000, 0.95
#: Quantiles of each output's distribution that a study reports.
QUANTILES = (0.025, 0.05, 0.25, 0.5, 0.75, 0.95, 0.975)


def analyse(study, Y: np.ndarray, notes: np.ndarray | None = None, unit: np.ndarray | None = None,
            resamples: int = RESAMPLES) -> list[dict]:
    """One dict per output: name, unit, distribution (mean, sd, quantiles, min, max), and
    ``indices`` (one dict per parameter) or ``undefined`` (count and reason).

    ``Y`` (rows, m) in the design's row order; ``unit`` the design (Morris needs it; default
    :meth:`Study.unit_samples`)."""
    from .outputs import CENSORED, UNDEFINED

    names, units = study.model.names, study.model.units()
    out = []
    for j, name in enumerate(names):
        y = np.asarray(Y[:, j], dtype=float)
        row = {"output": name, "unit": units[j], "samples": int(y.size)}
        bad = ~np.isfinite(y)
        good = y[~bad]
        if good.size:
            row["distribution"] = {"mean": float(good.mean()), "sd": float(good.std(ddof=1)) if good.size > 1 else 0.0,
                                   "min": float(good.min()), "max": float(good.max()),
                                   "quantiles": {f"{q:g}": float(v) for q, v in
                                                 zip(QUANTILES, np.quantile(good, QUANTILES))}}
        codes = np.asarray(notes[:, j]) if notes is not None else np.zeros(y.size, int)
        censored = np.isin(codes, list(CENSORED)) & ~bad
        if censored.any():
            why = sorted({CENSORED[int(c)] for c in codes[censored]})
            row["censored"] = {"count": int(censored.sum()), "reason": "; ".join(why)}
        if bad.any():
            why = sorted({UNDEFINED.get(int(c), "undefined") for c in codes[bad]})
            row["undefined"] = {"count": int(bad.sum()), "reason": "; ".join(why)}
            row["indices"] = []
        elif study.method == "uncertainty":
            row["indices"] = []
        elif np.ptp(y) == 0.0:
            row["indices"] = [dict(parameter=p.key, constant=True) for p in study.parameters]
        else:
            row["indices"] = (_sobol(study, y, resamples) if study.method == "sobol"
                              else _morris(study, y, unit, resamples))
        out.append(row)
    return out


def _sobol(study, y, resamples) -> list[dict]:
    from SALib.analyze import sobol

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = sobol.analyze(study.problem(), y, calc_second_order=False, num_resamples=resamples,
                          conf_level=CONFIDENCE, seed=study.seed)
    return [dict(parameter=p.key, S1=float(r["S1"][i]), S1_conf=float(r["S1_conf"][i]),
                 ST=float(r["ST"][i]), ST_conf=float(r["ST_conf"][i]))
            for i, p in enumerate(study.parameters)]


def _morris(study, y, unit, resamples) -> list[dict]:
    from SALib.analyze import morris

    u = study.unit_samples() if unit is None else unit
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = morris.analyze(study.problem(), u, y, num_resamples=resamples, conf_level=CONFIDENCE,
                           num_levels=study.levels, seed=study.seed)
    return [dict(parameter=p.key, mu_star=float(r["mu_star"][i]),
                 mu_star_conf=float(r["mu_star_conf"][i]), mu=float(r["mu"][i]),
                 sigma=float(r["sigma"][i]))
            for i, p in enumerate(study.parameters)]


def ranking(row: dict) -> list[str]:
    """The parameters of one analysed output, most influential first (total index, or mu*)."""
    key = "ST" if any("ST" in i for i in row["indices"]) else "mu_star"
    ranked = [i for i in row["indices"] if key in i]
    return [i["parameter"] for i in sorted(ranked, key=lambda i: -i[key])]


def widest_interval(rows: list[dict]) -> float:
    """The largest half-width of a total index's interval over the analysed outputs (0 if none)."""
    w = [i["ST_conf"] for r in rows for i in r["indices"] if "ST_conf" in i]
    return float(max(w)) if w else 0.0

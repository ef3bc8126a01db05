"""The sensitivity section of a report (``ridesim report ... --sensitivity STUDY.h5``): a study
file of ``ridesim sensitivity`` (:mod:`ridesim.store.study`) read, checked and laid out.

:func:`read` refuses a file that is not a complete study (its analysis not yet written) before
anything is computed; :func:`content` adds the figure (:func:`ridesim.plotting.plot_sensitivity`
as a data URI); :func:`section` is the HTML: per study its vehicle, method, samples and rows, the
parameters as the vehicle file gives them, and per output its distribution and its indices.
"""

from __future__ import annotations

from ..errors import InputError
from .html import esc, figure, num_cell, table, text_cell


def read(path) -> dict:
    """The study of ``path`` as :meth:`ridesim.sensitivity.StudyResult.to_dict` gives it (with
    ``path``, ``created_utc``, ``software_version`` and the samples' ``values``: (rows, m)).

    Raises
    ------
    InputError
        No such file, not a study file, or a study not complete (analysis not written): how many
        rows are done, and that ``ridesim sensitivity ... --resume`` finishes it.
    """
    from ..sensitivity.analyse import CONFIDENCE
    from ..store.study import read_study

    s = read_study(path)
    if s["analysis"] is None:
        done = int(s["done"].sum())
        damaged = f", {s['damaged']} tasks damaged" if s["damaged"] else ""
        raise InputError(f"--sensitivity {path}: the study is incomplete ({done} of {s['rows']} "
                         f"samples done{damaged}); finish it with `ridesim sensitivity ... "
                         f"--resume --out {path}` (the options that started it), then report it")
    d = s["definition"]
    model = d["model"]
    return dict(path=str(path), vehicle=model.get("vehicle", model.get("function")),
                method=d["method"], samples=d["samples"], rows=s["rows"], seed=d["seed"],
                confidence=CONFIDENCE, parameters=d["parameters"], outputs=s["analysis"],
                created_utc=s["created_utc"], software_version=s["software_version"],
                values=s["outputs"])


def content(study: dict) -> dict:
    """``study`` (of :func:`read`) with its ``figure`` (a PNG data URI) and without the samples."""
    from .figures import sensitivity_figure

    out = {k: v for k, v in study.items() if k != "values"}
    out["figure"] = sensitivity_figure(out, study["values"])
    return out


def _digits(unit: str) -> int:
    return 1 if unit in ("km/h", "kN") else 3


def _g_cell(value, key: str) -> str:
    """A number of any size in 6 significant digits (a stiffness, a conicity), every digit in
    ``data-value``."""
    return (f'<td class="num" data-key="{esc(key)}" data-value="{esc(repr(float(value)))}">'
            f"{float(value):.6g}</td>")


def _parameters(s: dict) -> str:
    rows = [[text_cell(p["key"], "key"), text_cell(p["given"], "given"),
             text_cell(p["unit"], "unit"), _g_cell(p["nominal"], "nominal"),
             text_cell(" - ".join(f"{v:.6g}" for v in p.get("support") or ()), "support"),
             text_cell(p["source"], "source")] for p in s["parameters"]]
    return table(["parameter (vehicle key)", "distribution (as given)", "unit",
                  "the file's value", "support (sampled range)", "source"], rows,
                 css="sensitivity-parameters", attrs={"data-study": s["path"]})


def _distributions(s: dict) -> str:
    rows = []
    for o in s["outputs"]:
        d = o.get("distribution") or {}
        q = d.get("quantiles", {})
        n = _digits(o["unit"])
        und = o.get("undefined") or {}
        rows.append(({"data-output": o["output"]},
                     [text_cell(o["output"], "output"), text_cell(o["unit"], "unit"),
                      num_cell(o["samples"], "samples", 0), num_cell(d.get("mean"), "mean", n),
                      num_cell(d.get("sd"), "sd", n), num_cell(q.get("0.025"), "q025", n),
                      num_cell(q.get("0.5"), "q50", n), num_cell(q.get("0.975"), "q975", n),
                      num_cell(und.get("count", 0), "undefined", 0)]))
    return table(["output", "unit", "samples", "mean", "sd", "2.5 %", "50 %", "97.5 %",
                  "undefined"], rows, css="sensitivity-distribution",
                 attrs={"data-study": s["path"]})


def _censored(o: dict) -> str:
    """A note on the samples taken at the end of their scan (where the analysis marks them)."""
    c = o.get("censored")
    if not c:
        return ""
    return (f'<p class="censored">{c["count"]} of {o["samples"]} samples censored: '
            f"{esc(c['reason'])}; the distribution and indices are of the censored output.</p>")


def _indices(s: dict, o: dict) -> str:
    attrs = {"data-study": s["path"], "data-output": o["output"]}
    if o.get("undefined"):
        u = o["undefined"]
        return (f'<p class="undefined">Indices undefined in {u["count"]} of {o["samples"]} '
                f"samples: {esc(u['reason'])}.</p>")
    if not o["indices"]:
        return "<p>No indices: an uncertainty study gives the distribution only.</p>"
    if any(i.get("constant") for i in o["indices"]):
        return "<p>The output does not vary over the samples: every index is zero.</p>"
    if s["method"] == "sobol":
        rows = [[text_cell(i["parameter"], "parameter"), num_cell(i["S1"], "S1", 3),
                 num_cell(i["S1_conf"], "S1_conf", 3), num_cell(i["ST"], "ST", 3),
                 num_cell(i["ST_conf"], "ST_conf", 3)] for i in o["indices"]]
        head = ["parameter", "S1", "+- (95 %)", "ST", "+- (95 %)"]
    else:
        n = _digits(o["unit"])
        rows = [[text_cell(i["parameter"], "parameter"), num_cell(i["mu_star"], "mu_star", n),
                 num_cell(i["mu_star_conf"], "mu_star_conf", n), num_cell(i["sigma"], "sigma", n)]
                for i in o["indices"]]
        head = ["parameter", f"mu* [{o['unit']}]", "+- (95 %)", f"sigma [{o['unit']}]"]
    return table(head, rows, css="sensitivity-indices", attrs=attrs)


def section(studies: list) -> str:
    """The HTML section of the studies (of :func:`content`); "" for none."""
    if not studies:
        return ""
    parts = ["<h2>Sensitivity and uncertainty</h2>",
             "<p class=\"note\">Studies of <code>ridesim sensitivity</code> over the uncertain "
             "parameters of a vehicle file's [uncertain] table (docs/uncertainty.md), read from "
             "their study files. Sobol': first-order (S1) and total (ST) indices, the share of an "
             "output's variance due to a parameter alone and with its interactions; Morris: mu*, "
             "the mean absolute elementary effect over a parameter's whole range (in the "
             "output's unit), and sigma, its spread (interactions, nonlinearity). Intervals: "
             "bootstrap, 95 %. Each output's distribution is that of its samples' values; an "
             "output undefined in some samples (unstable, or no critical speed within the scan) "
             "gets no indices.</p>"]
    for k, s in enumerate(studies):
        what = {"sobol": f"Sobol' indices, N = {s['samples']}",
                "morris": f"Morris screening, r = {s['samples']} trajectories",
                "uncertainty": f"uncertainty, {s['samples']} samples"}.get(s["method"], s["method"])
        parts.append(f"<h3>{esc(s['path'])}: {esc(s['vehicle'])}</h3>")
        parts.append(f'<p class="sensitivity-study" data-method="{esc(s["method"])}">Vehicle '
                     f"{esc(s['vehicle'])}; {esc(what)}: {s['rows']} samples over "
                     f"{len(s['parameters'])} parameters, seed {s['seed']}; written by ridesim "
                     f"{esc(s['software_version'])} on {esc(s['created_utc'])}.</p>")
        parts.append(_parameters(s))
        parts.append(_distributions(s))
        for o in s["outputs"]:
            parts.append(f"<h4>{esc(o['output'])}</h4>")
            parts.append(_indices(s, o) + _censored(o))
        parts.append(figure(s["figure"], f"{s['vehicle']}: left, the parameters' indices per "
                            "output; right, each output's 2.5-97.5 % and 25-75 % ranges and "
                            "median over its samples, relative to its mean",
                            f"fig-sensitivity-{k}"))
    return "\n".join(parts)

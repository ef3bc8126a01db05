"""The figure of a sensitivity study (``ridesim sensitivity --plot``, the report's section)."""

from __future__ import annotations

import numpy as np

from ._layout import save_figure

#: Most outputs drawn (the first ones, in the study's order); the rest are in --csv / --json.
MAX_OUTPUTS = 40


def plot_sensitivity(out: dict, outputs=None, path=None):
    """Left: each parameter's total index (Sobol') or mu* (Morris, scaled by its largest per
    output) for every output, first-order indices and intervals when there is one output; right:
    each output's distribution (the 2.5-97.5 % and 25-75 % ranges of its samples and the median,
    relative to its mean, so that outputs of any unit share one axis). ``out``: the dict of
    :meth:`ridesim.sensitivity.StudyResult.to_dict`; ``outputs`` (rows, m), the samples' values
    (None: the quantiles stored in ``out``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [o for o in out["outputs"]][:MAX_OUTPUTS]
    keys = [p["key"] for p in out["parameters"]]
    analysed = [o for o in rows if o["indices"] and not any(i.get("constant") for i in o["indices"])]
    fig, (left, right) = plt.subplots(1, 2, figsize=(13.0, max(4.6, 0.28 * len(rows) + 2.0)),
                                      gridspec_kw={"width_ratios": (1.4, 1.0)}, layout="constrained")
    sobol = out["method"] == "sobol"
    if len(analysed) == 1:
        o = analysed[0]
        by = {i["parameter"]: i for i in o["indices"]}
        y = np.arange(len(keys))
        bars = ((("S1", "S1_conf"), "S1"), (("ST", "ST_conf"), "ST")) if sobol else \
            ((("mu_star", "mu_star_conf"), "mu*"), (("sigma", None), "sigma"))
        for shift, ((what, conf), label), colour in zip((-0.18, 0.18), bars,
                                                       ("tab:blue", "tab:orange")):
            left.barh(y + shift, [by[k][what] for k in keys], 0.36, color=colour, label=label,
                      xerr=[by[k][conf] for k in keys] if conf else None, capsize=2)
        left.set_yticks(y, keys, fontsize="small")
        left.invert_yaxis()
        left.set_xlabel("Sobol' index (95 % interval)" if sobol else
                        f"Morris mu* (95 % interval) and sigma [{o['unit']}]")
        left.set_title(o["output"], fontsize="medium")
        left.legend(fontsize="small")
    elif analysed:
        what = "ST" if sobol else "mu_star"
        grid = np.array([[next(i for i in o["indices"] if i["parameter"] == k)[what] for k in keys]
                         for o in analysed])
        if not sobol:   # mu* in each output's unit: scaled to the output's largest
            grid = grid / np.maximum(grid.max(axis=1, keepdims=True), 1e-300)
        im = left.imshow(grid, aspect="auto", cmap="viridis", vmin=0.0,
                         vmax=max(1.0, float(np.nanmax(grid))) if sobol else 1.0)
        if grid.size <= 300:   # the values in the cells
            for (r, c), v in np.ndenumerate(grid):
                left.text(c, r, f"{v:.2f}", ha="center", va="center", fontsize=6,
                          color="white" if v < 0.5 else "black")
        left.set_xticks(range(len(keys)), keys, rotation=60, ha="right", fontsize="x-small")
        left.set_yticks(range(len(analysed)), [o["output"] for o in analysed], fontsize="x-small")
        fig.colorbar(im, ax=left, label="total index ST" if sobol else "mu* / largest mu*")
        left.set_title("total Sobol' indices" if sobol else "Morris mu*, per output",
                       fontsize="medium")
    else:
        left.text(0.5, 0.5, "no indices (see the outputs' notes)", ha="center", transform=left.transAxes)
    names = [o["output"] for o in rows if o.get("distribution")]
    y = np.arange(len(names))
    for k, o in enumerate(o for o in rows if o.get("distribution")):
        d = o["distribution"]
        q = d["quantiles"]
        scale = d["mean"] if d["mean"] else 1.0
        right.plot([q["0.025"] / scale, q["0.975"] / scale], [k, k], color="tab:blue", lw=1.5)
        right.plot([q["0.25"] / scale, q["0.75"] / scale], [k, k], color="tab:blue", lw=5)
        right.plot(q["0.5"] / scale, k, "k|", ms=10)
        if o.get("undefined"):   # the share of samples without a value (e.g. unstable there)
            right.annotate(f"{100.0 * o['undefined']['count'] / o['samples']:.1f} % undefined",
                           (q["0.975"] / scale, k), xytext=(4, 0), textcoords="offset points",
                           va="center", fontsize=6, color="tab:red")
    right.set_yticks(y, names, fontsize="x-small")
    right.invert_yaxis()
    right.axvline(1.0, color="0.6", lw=0.8)
    right.set_xlabel("output / its mean")
    right.set_title("each output: 2.5-97.5 %, 25-75 %, median", fontsize="medium")
    from pathlib import Path

    fig.suptitle(f"{Path(str(out['vehicle'])).name}: {out['method']}, {out['rows']} samples over "
                 f"{len(keys)} parameters")
    if path is not None:
        save_figure(fig, path)
    plt.close(fig)
    return path

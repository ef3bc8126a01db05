"""The report's figures, drawn with matplotlib (Agg) and returned as PNG data URIs.

Each function takes plain rows (the dicts of :func:`ridesim.store.read_summary`, the records of
:func:`ridesim.records.trials.read_trials`, the dicts of :func:`ridesim.store.read_run`) and returns a
``data:image/png;base64,...`` string, so that the HTML file carries its figures in itself.
"""

from __future__ import annotations

import base64
import io

import numpy as np

#: Resolution of the embedded figures [dpi]: readable on screen and in print, small files.
DPI = 80
#: Colours of the palette of an embedded PNG.
COLOURS = 64
#: Colours of the verdict bands, from best to worst.
BAND_COLOURS = ("#d8f0d8", "#f6f0c8", "#f8dcc0", "#f4c4c4")
#: Markers of measured values, one per evaluation point (in the order the points are met).
MARKERS = ("^", "s", "o", "D", "v", "P", "X", "<", ">", "*")


def trial_markers(trials, positions=()) -> dict:
    """Marker of each measured position: ``positions`` (the file's points, in order) first, then
    any other position of ``trials``; distinct as long as there are at most len(MARKERS)."""
    order = list(positions) + sorted({t.position for t in trials} - set(positions))
    return {p: MARKERS[k % len(MARKERS)] for k, p in enumerate(order)}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def data_uri(fig) -> str:
    """A figure as a PNG data URI (the figure is closed).

    The image is reduced to a palette of :data:`COLOURS` colours (line figures need no more; it
    makes the PNG about three times smaller) and carries no metadata (no software name or
    address).
    """
    from ..plotting import save_figure

    plt = _pyplot()
    buf = io.BytesIO()
    save_figure(fig, buf, dpi=DPI, format="png", metadata={"Software": None})
    plt.close(fig)
    return png_uri(buf.getvalue())


def png_uri(png: bytes) -> str:
    """PNG bytes as a data URI, reduced to a palette of :data:`COLOURS` colours, no metadata."""
    from PIL import Image   # pillow: a dependency of matplotlib

    small = io.BytesIO()
    Image.open(io.BytesIO(png)).convert("RGB").quantize(colors=COLOURS).save(small, format="PNG",
                                                                             optimize=True)
    return "data:image/png;base64," + base64.b64encode(small.getvalue()).decode("ascii")


def sensitivity_figure(study: dict, values=None) -> str:
    """The figure of a sensitivity study (:func:`ridesim.plotting.plot_sensitivity` of the dict of
    :meth:`ridesim.sensitivity.StudyResult.to_dict`, ``values`` its samples' outputs) as a data
    URI."""
    from ..plotting import plot_sensitivity

    buf = io.BytesIO()
    plot_sensitivity(study, values, path=buf)
    return png_uri(buf.getvalue())


def _bands(ax, scale: dict, top: float):
    lo = 0.0
    for k, row in enumerate(scale["limits"]):
        ax.axhspan(lo, row["upper"], color=BAND_COLOURS[k % 4], zorder=0, label=row["verdict"])
        lo = row["upper"]
    ax.axhspan(lo, max(top, lo + 0.5), color=BAND_COLOURS[-1], zorder=0, label=scale["above_all"])


def ride_index_figure(rows, direction: str, criteria: tuple, trials=(), positions=()) -> str:
    """Ride index against speed in one direction, over the verdict bands of the first Sperling
    scale in ``criteria`` (the limits of the others as dotted lines).

    Parameters
    ----------
    rows : list of dict
        Simulated values (mean over the seeds) with ``speed_kmh``, ``load``, ``position``,
        ``method``, ``ride_index`` and ``ride_index_fd`` (drawn dashed where finite).
    direction : {"vertical", "lateral"}
    criteria : tuple of str
        Names of ``ridesim/data/criteria.toml`` scales; those rating Wz (rdso, lhb) are drawn.
    trials : list of ridesim.records.trials.TrialRecord
        Measured values of this direction: one marker shape per position, filled for tare, open
        for loaded.
    positions : sequence of str
        Evaluation points in a fixed order (gives each position the same marker in every figure).
    """
    from ..comfort import criteria as scales

    plt = _pyplot()
    known = scales()
    wz_scales = [c for c in criteria if c in ("rdso", "lhb")]
    fig, ax = plt.subplots(figsize=(8.0, 4.8))
    top = max([r["ride_index"] for r in rows] + [t.ride_index for t in trials] + [3.6]) + 0.2
    if wz_scales:
        _bands(ax, known[wz_scales[0]], top)
        for other in wz_scales[1:]:
            for row in known[other]["limits"]:
                ax.axhline(row["upper"], color="0.3", ls=":", lw=1.0)
            ax.plot([], [], color="0.3", ls=":", lw=1.0, label=f"{other.upper()} limits")
    for load, pos, method in sorted({(r["load"], r["position"], r["method"]) for r in rows}):
        sel = sorted((r for r in rows if (r["load"], r["position"], r["method"]) == (load, pos, method)),
                     key=lambda r: r["speed_kmh"])
        v = [r["speed_kmh"] for r in sel]
        line, = ax.plot(v, [r["ride_index"] for r in sel], "o-", lw=1.5, ms=4,
                        label=f"simulated: {load}, {pos}, {method}")
        fd = np.array([r["ride_index_fd"] for r in sel], dtype=float)
        if np.any(np.isfinite(fd)):
            ax.plot(v, fd, "--", color=line.get_color(), lw=1.0, label=f"frequency domain: {load}, {pos}")
    markers = trial_markers(trials, positions)
    for load, pos in sorted({(t.load, t.position) for t in trials}):
        sel = [t for t in trials if (t.load, t.position) == (load, pos)]
        marker = markers[pos]
        ax.plot([t.speed_kmh for t in sel], [t.ride_index for t in sel], marker, ms=8, ls="none",
                color="k", markerfacecolor="k" if load == "tare" else "white",
                label=f"measured: {load}, {pos}")
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel(f"Sperling ride index Wz, {direction} [-]")
    ax.set_ylim(1.0, top)
    bands = f"; bands: {wz_scales[0].upper()}" if wz_scales else ""
    ax.set_title(f"{direction.capitalize()} ride index against speed{bands}", fontsize=10)
    ax.grid(True, alpha=0.4)
    ax.legend(fontsize=6.5, loc="upper left", bbox_to_anchor=(1.01, 1.0), framealpha=0.9)
    fig.tight_layout()
    return data_uri(fig)


def psd_curves(run: dict, nperseg_s: float = 5.0) -> dict:
    """Welch PSDs of the car-body acceleration of one stored run at each point, 0-30 Hz.

    ``run`` is a dict of :func:`ridesim.store.read_run`. One-sided PSD in (m/s^2)^2/Hz, Hann
    windows of ``nperseg_s`` seconds (or the whole record when shorter), half overlapping. Only
    these curves are kept, not the run's histories.
    """
    from scipy.signal import welch

    fs = float(run["fs_hz"])
    n = run["acc"].shape[1]
    f, G = welch(run["acc"], fs=fs, nperseg=min(n, int(nperseg_s * fs)), axis=-1)
    keep = (f > 0) & (f <= 30.0)
    return dict(speed_kmh=float(run["spec"]["speed_kmh"]), seed=int(run["spec"]["seed"]),
                f=f[keep], G=G[:, keep], names=[str(p) for p in run["position_names"]],
                positions_m=[float(x) for x in run["positions_m"]])


def psd_figure(curves, direction: str, load: str) -> str:
    """The PSDs of :func:`psd_curves` of one direction and load case: one panel per point, one
    line per speed (the mean over the seeds run at that speed)."""
    plt = _pyplot()
    names, xs = curves[0]["names"], curves[0]["positions_m"]
    fig, axes = plt.subplots(1, len(names), figsize=(3.2 * len(names) + 1.0, 3.4), squeeze=False,
                             sharey=True)
    for v in sorted({c["speed_kmh"] for c in curves}):
        sel = [c for c in curves if c["speed_kmh"] == v]
        G = np.mean([c["G"] for c in sel], axis=0)
        label = f"{v:g} km/h" + (f" (mean of {len(sel)} seeds)" if len(sel) > 1 else
                                 f", seed {sel[0]['seed']}")
        for i in range(len(names)):
            axes[0][i].semilogy(sel[0]["f"], G[i], lw=0.9, label=label)
    for i, name in enumerate(names):
        ax = axes[0][i]
        ax.set_title(f"{name} ({xs[i]:.2f} m)", fontsize=9)
        ax.set_xlabel("frequency [Hz]")
        ax.set_xlim(0.0, 30.0)
        ax.grid(True, alpha=0.4)
    axes[0][0].set_ylabel(f"{direction} acceleration PSD\n[(m/s^2)^2/Hz]")
    axes[0][-1].legend(fontsize=6.5, loc="upper right")
    fig.suptitle(f"Car-body acceleration PSDs, {direction}, {load}", fontsize=10)
    fig.tight_layout()
    return data_uri(fig)


def damping_figure(stability: list) -> str:
    """Damping ratio of the least-damped lateral mode against speed for each load case, with
    zero damping marked (the summary of :func:`ridesim.report.build.stability_summary`)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.0, 3.6))
    for s in stability:
        ax.plot([m["speed_kmh"] for m in s["least_damped"]],
                [m["damping_ratio"] for m in s["least_damped"]], "o-", ms=3,
                label=f"{s['load']}, conicity {s['conicity_of_vehicle']:g}")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel("damping ratio of the\nleast-damped mode [-]")
    ax.set_title("Lateral stability: least-damped mode against speed", fontsize=10)
    ax.grid(True, alpha=0.4)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return data_uri(fig)

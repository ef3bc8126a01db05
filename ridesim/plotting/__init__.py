"""Matplotlib figures of ridesim results; matplotlib is imported only inside these functions.

Figures are drawn with the non-interactive "Agg" backend and saved as PNG when a path is given.
"""

from __future__ import annotations

import numpy as np

from ._layout import LayoutWarning, fit_layout, layout_problems, save_figure  # noqa: F401

#: Figure size [in] and resolution [dpi] of saved figures (about 100-150 kB as PNG).
FIGSIZE = (11.0, 4.6)
DPI = 110

_XLABEL = {
    "position": "distance of the item from the car-body centre [m]",
    "mass": "equipment mass [kg]",
    "stiffness": "equipment mass [kg]",
    "frequency": "equipment suspension frequency f_e [Hz]",
}
_FIG = {"position": "paper Figs. 7-8", "mass": "paper Fig. 9", "stiffness": "paper Fig. 10",
        "frequency": "paper Fig. 11"}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _shade_uncoupled(ax, x, coupled):
    """Grey bands where the item and the first bending mode are not coupled."""
    first = True
    un = ~np.asarray(coupled, dtype=bool)
    i = 0
    while i < len(x):
        if un[i]:
            j = i
            while j + 1 < len(x) and un[j + 1]:
                j += 1
            lo = x[i] - 0.5 * (x[i] - x[i - 1]) if i > 0 else x[i]
            hi = x[j] + 0.5 * (x[j + 1] - x[j]) if j + 1 < len(x) else x[j]
            ax.axvspan(lo, hi, color="0.88", zorder=0,
                       label="not coupled (< 15 % energy in bending or item)" if first else None)
            first = False
            i = j + 1
        else:
            i += 1


def plot_study(result, path=None):
    """Two panels for a :class:`ridesim.design.studies.StudyResult`: (a) frequencies, (b) transmissibility.

    (a) LF and HF coupled bending frequencies with the item elastic, the first bending frequency
    with it rigid, the bare body's first bending frequency and the item's own suspension frequency
    f_e [Hz]. (b) Transmissibility T = |z_e / w_c(x_e)| of the LF and HF modes [-], log scale, with
    T = 1 marked. Grey bands: the pair is not coupled there. Returns the figure; saves it to ``path``
    (PNG) when given.
    """
    plt = _pyplot()
    r = result
    x = r.values
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=FIGSIZE, constrained_layout=True)
    for ax in (ax1, ax2):
        _shade_uncoupled(ax, x, r.coupled)
        ax.grid(True, color="0.8", lw=0.6)
        ax.set_xlabel(_XLABEL.get(r.study, f"{r.parameter} [{r.unit}]"))
    ax1.plot(x, r.lf, "-o", ms=3, color="tab:blue", label="elastic: LF coupled bending")
    ax1.plot(x, r.hf, "-s", ms=3, color="tab:red", label="elastic: HF coupled bending")
    if np.any(np.isfinite(r.rigid)):
        ax1.plot(x, r.rigid, "-", lw=2, color="k", label="rigid: first bending")
    ax1.axhline(r.bare, color="tab:green", ls="--", label=f"body without the item: {r.bare:.2f} Hz")
    if r.study != "frequency":
        fe = r.suspension
        if np.ptp(fe) < 1e-9 * fe[0]:
            ax1.axhline(fe[0], color="tab:purple", ls=":", label=f"item suspension f_e = {fe[0]:.2f} Hz")
        else:
            ax1.plot(x, fe, ":", color="tab:purple", label="item suspension f_e = sqrt(k/m)/2 pi")
    else:
        ax1.plot(x, x, ":", color="tab:purple", label="f = f_e")
    top = np.nanmax(np.r_[r.lf, r.hf, r.rigid, r.bare])
    ax1.set_ylim(0.0, min(top * 1.05, 3.0 * r.bare))
    ax1.set_ylabel("frequency [Hz]")
    ax1.set_title("(a) first vertical bending frequencies", fontsize=10)
    ax1.legend(fontsize=7.5, loc="best")
    t_lf = np.where(np.isfinite(r.t_lf), r.t_lf, np.nan)
    t_hf = np.where(np.isfinite(r.t_hf), r.t_hf, np.nan)
    ax2.semilogy(x, t_lf, "-o", ms=3, color="tab:blue", label="LF mode")
    ax2.semilogy(x, t_hf, "-s", ms=3, color="tab:red", label="HF mode")
    ax2.axhline(1.0, color="0.3", lw=1, ls="--", label="T = 1 (item moves as its mount)")
    ax2.set_ylabel("transmissibility T = |z_e / w_c(x_e)| [-]")
    ax2.set_title("(b) item-to-mount modal amplitude ratio", fontsize=10)
    ax2.legend(fontsize=7.5, loc="best")
    fig.suptitle(f"{r.title()}  [{_FIG.get(r.study, r.study)}]", fontsize=10.5)
    if path is not None:
        save_figure(fig, path, dpi=DPI)
        plt.close(fig)
    return fig


# --------------------------------------------------------------------------------------------------
# Simulation results
# --------------------------------------------------------------------------------------------------

_BAND_COLOURS = ("#d8f0d8", "#f6f0c8", "#f8dcc0", "#f4c4c4")


def _criteria_bands(ax, scale: str, top: float):
    """Shade the verdict bands of an RDSO / LHB limit scale (ridesim/data/criteria.toml), each
    named by a label inside the band at the right edge (not in the legend)."""
    from ..comfort import criteria

    s = criteria()[scale]
    lo = 0.0
    bands = []
    for k, row in enumerate(s["limits"]):
        bands.append((lo, row["upper"], row["verdict"], _BAND_COLOURS[k % 4]))
        lo = row["upper"]
    bands.append((lo, max(top, lo + 0.5), s["above_all"], _BAND_COLOURS[-1]))
    for lo, hi, verdict, colour in bands:
        ax.axhspan(lo, hi, color=colour, zorder=0)
        mid = 0.5 * (max(lo, 1.0) + min(hi, top))
        if 1.0 < mid < top:
            ax.text(0.99, mid, verdict, transform=ax.get_yaxis_transform(), ha="right",
                    va="center", fontsize=6.5, color="0.35", zorder=1)


#: Marker and line style of each load case (colour is the position).
_LOAD_STYLE = {"tare": ("o", "-"), "loaded": ("s", "-.")}
_MEASURED_MARKER = {"tare": "*", "loaded": "D"}


def _mean_and_scatter(rows):
    """Rows of one curve by speed: the mean ride index, its min and max over the realisations."""
    by_speed: dict = {}
    for r in rows:
        by_speed.setdefault(r["speed_kmh"], []).append(r)
    out = []
    for v in sorted(by_speed):
        w = [r["ride_index"] for r in by_speed[v]]
        n = sum(r.get("realisations", 1) for r in by_speed[v])
        fd = [r.get("ride_index_fd", np.nan) for r in by_speed[v]]
        out.append((v, float(np.mean(w)), float(np.min(w)), float(np.max(w)), n, float(np.nanmean(fd))
                    if np.any(np.isfinite(fd)) else np.nan))
    return out


def position_label(position) -> str:
    """A legend's name of an evaluation point: a named one as it is, one given in metres from the
    front end with its unit ("5.0 m from the front end", not "5.0")."""
    try:
        x = float(position)
    except (TypeError, ValueError):
        return str(position)
    return f"{position} m from the front end" if np.isfinite(x) else str(position)


def ride_index_vs_speed(rows, trials=(), criteria: str = "rdso", path=None, title=None):
    """Ride index against speed over the criteria bands; one panel per direction present.

    Colour is the evaluation point, marker and line style the load case (and the method, when more
    than one); rows of several realisations (seeds) at a speed are drawn as their mean with a bar
    from the lowest to the highest; the exact frequency-domain value is a thin dotted line of the
    same colour; measured values are large markers of their point's colour with a black edge.

    Parameters
    ----------
    rows : iterable of dict
        Simulated values with ``speed_kmh``, ``load``, ``position``, ``method``, ``ride_index``
        (and optionally ``ride_index_fd``, ``realisations``, ``direction``).
    trials : iterable of ridesim.records.trials.TrialRecord
        Measured values, drawn as markers with their load and position.
    criteria : {"rdso", "lhb"}
    """
    from matplotlib.lines import Line2D

    plt = _pyplot()
    rows = list(rows)
    trials = list(trials)
    directions = sorted({r.get("direction", "vertical") for r in rows}, reverse=True)  # vertical first
    fig, axes = plt.subplots(1, len(directions), figsize=(8.0 * len(directions), 5.0), squeeze=False)
    top = max([r["ride_index"] for r in rows] + [t.ride_index for t in trials] + [3.6]) + 0.2
    positions = list(dict.fromkeys([r["position"] for r in rows] + [t.position for t in trials]))
    colour = {p: f"C{k % 10}" for k, p in enumerate(positions)}
    for ax, direction in zip(axes[0], directions):
        _criteria_bands(ax, criteria, top)
        these = [r for r in rows if r.get("direction", "vertical") == direction]
        methods = sorted({r["method"] for r in these})
        styles, spread, fd_drawn = {}, False, False
        for load, pos, method in sorted({(r["load"], r["position"], r["method"]) for r in these}):
            pts = _mean_and_scatter([r for r in these if (r["load"], r["position"], r["method"]) ==
                                     (load, pos, method)])
            v, mean, lo, hi, n, fd = (np.array(c) for c in zip(*pts))
            marker, ls = _LOAD_STYLE.get(load, ("^", ":"))
            if len(methods) > 1:
                ls = ("-", "--", "-.", ":")[methods.index(method) % 4]
            styles[(load, method if len(methods) > 1 else None)] = (marker, ls)
            ax.plot(v, mean, marker=marker, ls=ls, color=colour[pos], lw=1.5, ms=5)
            if np.any(hi > lo):
                spread = True
                ax.errorbar(v, mean, yerr=[mean - lo, hi - mean], fmt="none", ecolor=colour[pos],
                            elinewidth=0.8, capsize=2)
            if np.any(np.isfinite(fd)):
                fd_drawn = True
                ax.plot(v, fd, ":", color=colour[pos], lw=1.0)
        measured = [t for t in trials if getattr(t, "direction", "vertical") == direction]
        for t in measured:
            ax.plot(t.speed_kmh, t.ride_index, _MEASURED_MARKER.get(t.load, "P"), ms=9,
                    color=colour[t.position], mec="k", mew=0.9)
        handles = [Line2D([], [], color=colour[p], lw=2, label=position_label(p)) for p in positions
                   if any(r["position"] == p for r in these) or any(t.position == p for t in measured)]
        handles += [Line2D([], [], color="0.3", marker=m, ls=ls,
                           label=f"simulated, {load}" + (f", {method}" if method else ""))
                    for (load, method), (m, ls) in sorted(styles.items())]
        if spread:
            handles.append(Line2D([], [], color="0.3", marker="|", ls="none", ms=10,
                                  label="bar: lowest to highest realisation"))
        if fd_drawn:
            handles.append(Line2D([], [], color="0.3", ls=":", label="frequency domain (exact)"))
        handles += [Line2D([], [], color="0.6", marker=_MEASURED_MARKER.get(load, "P"), mec="k",
                           ls="none", ms=9, label=f"measured, {load}")
                    for load in sorted({t.load for t in measured})]
        ax.set_xlabel("speed [km/h]")
        ax.set_ylabel(f"Sperling ride index Wz, {direction} [-]")
        ax.set_ylim(1.0, top)
        ax.set_title((title + f" ({direction})") if title else
                     f"{direction.capitalize()} ride index against speed; bands: {criteria.upper()} criteria")
        ax.grid(True, alpha=0.4)
        ax.legend(handles=handles, fontsize=7, loc="upper left", framealpha=0.9)
    fig.tight_layout()
    if path:
        save_figure(fig, path, dpi=DPI)
        plt.close(fig)
    return fig


def run_histories(run: dict, path=None, nperseg_s: float = 5.0):
    """Time histories (wheel inputs, car-body accelerations) and acceleration PSDs of one stored run.

    ``run`` is the dict of :func:`ridesim.store.read_run`. The top panel shows the track under the
    first and last wheelsets: the elevation [mm] of a vertical run, the alignment [mm] and the
    cross-level [mrad] of a lateral one (its inputs are interleaved per wheelset). The PSD is
    Welch's estimate with ``nperseg_s``-second segments, one-sided, in (m/s^2)^2/Hz, drawn over the
    Sperling band 0.5-30 Hz down to 1e-6 of its peak there.
    """
    from scipy.signal import welch

    plt = _pyplot()
    t, acc, eta = run["time"], run["acc"], run["eta"]
    direction = run.get("direction", "vertical")
    fs = 1.0 / (t[1] - t[0])
    fig, axes = plt.subplots(3, 1, figsize=(9.0, 9.0))
    if direction == "lateral":
        last = eta.shape[0] // 2
        for k, (row, what) in enumerate(((0, "alignment [mm]"), (1, "cross-level [mrad]"))):
            for w, style in ((1, "-"), (last, "--")):
                axes[0].plot(t, 1e3 * eta[2 * (w - 1) + row], style, lw=0.6, color=f"C{k}",
                             label=f"{what.split(' ')[0]}, wheelset {w}")
        axes[0].set_ylabel("alignment [mm], cross-level [mrad]")
    else:
        axes[0].plot(t, 1e3 * eta[0], lw=0.6, label="wheelset 1")
        axes[0].plot(t, 1e3 * eta[-1], lw=0.6, label=f"wheelset {eta.shape[0]}")
        axes[0].set_ylabel("track elevation [mm]")
    axes[0].legend(fontsize=8)
    peak = 0.0
    for i, name in enumerate(run["position_names"]):
        axes[1].plot(t, acc[i], lw=0.5, label=f"{name} ({run['positions_m'][i]:.2f} m)")
        f, G = welch(acc[i], fs=fs, nperseg=min(int(nperseg_s * fs), acc.shape[1]))
        band = (f >= 0.5) & (f <= 30.0)
        axes[2].semilogy(f[band], G[band], lw=1.0, label=name)
        peak = max(peak, float(G[band].max(initial=0.0)))
    axes[1].set_ylabel(f"{direction} car-body acceleration [m/s^2]")
    axes[1].set_xlabel("time [s]")
    axes[1].legend(fontsize=8)
    axes[2].set_xlim(0.0, 30.0)
    if peak > 0.0:
        axes[2].set_ylim(peak * 1e-6, peak * 2.0)
    axes[2].set_xlabel("frequency [Hz]")
    axes[2].set_ylabel(f"{direction} acceleration PSD [(m/s^2)^2/Hz]")
    axes[2].legend(fontsize=8)
    for ax in axes:
        ax.grid(True, alpha=0.4)
    spec = run["spec"]
    fig.suptitle(f"{spec['vehicle']} ({spec['load']}), {direction}, {spec['speed_kmh']:g} km/h, "
                 f"track {spec['profile'] or spec['track']}, seed {spec['seed']}")
    fig.tight_layout()
    if path:
        save_figure(fig, path, dpi=DPI)
        plt.close(fig)
    return fig


def plot_stability(results, speeds_kmh, path=None):
    """Three panels of ``ridesim stability``: (a) root locus, (b) least damping, (c) V_crit(lambda).

    (a) Every oscillatory eigenvalue of the first load case over the speeds scanned: damped
    frequency [Hz] against damping ratio [-], coloured by speed. (b) Damping ratio of the
    least-damped mode against speed [km/h], each load case. (c) Linear critical speed [km/h]
    against equivalent conicity, each load case, with the trial speeds 110-180 km/h and the 10 %
    margin above them shaded. Returns the figure; saves it to ``path`` (PNG) when given.
    """
    from ..lateral.stability import OPERATING_KMH, operating_limit_kmh

    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(FIGSIZE[0] * 1.25, FIGSIZE[1]))
    ax = axes[0]
    locus = results[0]["locus"]
    zeta = [m.damping_ratio for ms in locus.modes for m in ms]
    freq = [m.frequency for ms in locus.modes for m in ms]
    spd = [V * 3.6 for V, ms in zip(locus.speeds, locus.modes) for _ in ms]
    sc = ax.scatter(zeta, freq, c=spd, s=6, cmap="viridis")
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_xlim(-0.1, 1.0)
    ax.set_ylim(0.0, 20.0)
    ax.set_xlabel("damping ratio [-]")
    ax.set_ylabel("damped frequency [Hz]")
    ax.set_title(f"(a) root locus, {results[0]['vehicle'].name}, lambda_e = {locus.conicity:g}")
    fig.colorbar(sc, ax=ax, label="speed [km/h]")
    ax = axes[1]
    for r in results:
        lc = r["locus"]
        ax.plot(lc.speeds * 3.6, [m.damping_ratio for m in lc.least_damped], marker=".",
                label=f"{r['load']}, lambda_e = {lc.conicity:g}")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.axvspan(*OPERATING_KMH, color="tab:green", alpha=0.15, label="trial speeds")
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel("damping ratio of the least-damped mode [-]")
    ax.set_ylim(-0.05, 0.3)
    ax.set_title("(b) least-damped mode")
    ax.legend(fontsize=8)
    ax = axes[2]
    for r in results:
        pts = [(c.conicity, c.speed_kmh) for c in r["critical"] if c.speed is not None]
        if pts:
            ax.plot(*zip(*pts), marker="o", label=r["load"])
    ax.axhspan(*OPERATING_KMH, color="tab:green", alpha=0.15, label="trial speeds 110-180 km/h")
    ax.axhspan(OPERATING_KMH[1], operating_limit_kmh(), color="tab:orange", alpha=0.2,
               label="+10 % margin")
    ax.set_xlabel("equivalent conicity [-]")
    ax.set_ylabel("linear critical speed [km/h]")
    ax.set_ylim(0.0, max(speeds_kmh))
    ax.set_title("(c) critical speed")
    ax.legend(fontsize=8)
    fig.tight_layout()
    if path is not None:
        save_figure(fig, path, dpi=DPI)
    return fig


def plot_bifurcation(diagram, path=None, title: str = "", ax=None):
    """The bifurcation diagram of :func:`ridesim.nonlinear.bifurcation.bifurcation`: the leading
    wheelset's limit-cycle amplitude [mm] against speed [km/h], from the large disturbance stepping
    down (filled: hunting, open: decayed) and the small one stepping up, the runs refining the fold,
    the nonlinear critical speed and the linear ones marked. Runs that left the wheel-rail table
    are drawn at the top edge as crosses. Returns the figure; saves it to ``path`` when given."""
    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(figsize=(FIGSIZE[0] * 0.7, FIGSIZE[1]))
    else:
        fig = ax.figure
    finite = [p.amplitude for p in diagram.down + diagram.up + diagram.refinement
              if np.isfinite(p.amplitude)]
    top = 1.15 * max(finite + [5e-3]) * 1e3   # [mm]; runs that left the table are drawn here
    crossed = False
    for pts, colour, name in ((diagram.down, "tab:red", "large disturbance, speed down"),
                              (diagram.up, "tab:blue", "small disturbance, speed up")):
        pts = [p for p in pts if p.outcome != "not converged"]
        if not pts:   # a diagram without its up-branch (up=False)
            continue
        V = np.array([p.speed * 3.6 for p in pts])
        A = np.array([p.amplitude * 1e3 if np.isfinite(p.amplitude) else top for p in pts])
        hunt = np.array([p.hunting for p in pts])
        ax.plot(V, A, color=colour, lw=0.8, label=name + " (filled: hunts, open: decays)")
        ax.plot(V[hunt], A[hunt], "o", color=colour, ms=5)
        ax.plot(V[~hunt], A[~hunt], "o", mfc="none", color=colour, ms=5)
        off = np.array([not np.isfinite(p.amplitude) for p in pts])
        if off.any():
            ax.plot(V[off], A[off], "x", color="k", ms=7,
                    label=None if crossed else "left the wheel-rail table (drawn at the top)")
            crossed = True
    shown = [p for p in diagram.refinement if p.outcome != "not converged"]
    if shown:
        ax.plot([p.speed * 3.6 for p in shown],
                [p.amplitude * 1e3 if np.isfinite(p.amplitude) else top for p in shown],
                "s", color="tab:red", mfc="none", ms=4, label="runs refining the fold")
    if diagram.critical_speed is not None:
        ax.axvline(diagram.critical_speed_kmh, color="tab:red", ls="--", lw=1.0,
                   label=f"nonlinear critical {diagram.critical_speed_kmh:.0f} km/h")
    if diagram.linear.speed is not None:
        ax.axvline(diagram.linear.speed_kmh, color="k", ls=":", lw=1.2,
                   label=f"linear critical {diagram.linear.speed_kmh:.0f} km/h")
    if diagram.linear_maxwell is not None:
        ax.axvline(diagram.linear_maxwell * 3.6, color="tab:green", ls="-.", lw=1.0,
                   label=f"linear, Maxwell yaw dampers {diagram.linear_maxwell * 3.6:.0f} km/h")
    ax.set_ylim(0.0, top * 1.05)
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel("wheelset moving most: half peak-to-peak shift [mm]")
    mu = "no saturation" if np.isinf(diagram.friction) else f"mu = {diagram.friction:g}"
    ax.set_title(title or f"{diagram.table_source}, {mu}", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    if path is not None:
        save_figure(fig, path, dpi=DPI)
    return fig


def plot_curving(table: dict, path):
    """The steady-curving table of :func:`ridesim.nonlinear.curving.curving_table`: the outer
    wheels' largest Y and Y/Q and the leading wheelset's angle of attack against speed, one line
    per radius."""
    from ._layout import save_figure

    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(FIGSIZE[0] * 1.2, FIGSIZE[1] * 0.8))
    radii = sorted({r["radius_m"] for r in table["rows"]})
    for key, ax, label in (("y_qst_max_kn", axes[0], "outer Y [kN]"), ("y_q_max", axes[1], "Y/Q"),
                           ("ws1_attack_mrad", axes[2], "angle of attack, wheelset 1 [mrad]")):
        for R in radii:
            rows = [r for r in table["rows"] if r["radius_m"] == R]
            ax.plot([r["speed_kmh"] for r in rows], [r[key] for r in rows], "o-", label=f"R {R:g} m")
        ax.set_xlabel("speed [km/h]")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize="small")
    fig.suptitle(f"Steady curving, {table['vehicle']}, cant {table['cant_mm']:g} mm")
    save_figure(fig, path)
    plt.close(fig)
    return path


def plot_sensitivity(out: dict, outputs=None, path=None):
    """:func:`ridesim.plotting.sensitivity.plot_sensitivity` (the study's indices and outputs)."""
    from .sensitivity import plot_sensitivity as plot

    return plot(out, outputs, path)

"""Extract small reference tables from DYTSI's output text files.

This script only reads what DYTSI wrote (``<OutputFolder>/<TestName>/output.dat``
and ``<OutputFolder>/<TestName>/Jacobians/jac-N.dat``); it neither builds nor runs
DYTSI. Usage::

    python extract.py linear  RUN_DIR  OUT_PREFIX      # eigenvalues of the stored Jacobians
    python extract.py branch  RUN_DIR [RUN_DIR ...] --window 3 --out FILE.csv
    python extract.py state   RUN_DIR                  # last stored state, for a continuation

``output.dat`` (tab separated, first line a quoted header) holds, per stored time,
``Index Time TimeStep V R Phi_se`` and then, per component in the order car body,
leading bogie frame, trailing bogie frame, wheelsets 1..4, its states followed by
force diagnostics (CONN-*, GRAV-*, CENT-*, C-*, N-*). The 66 states (the same order as
the rows/columns of the Jacobians) are the header entries whose field after ``::``
is one of Y, YDOT, Z, ZDOT, PHI, PHIDOT, CHI, CHIDOT, PSI, PSIDOT, BETA
(PHI roll, CHI pitch, PSI yaw, BETA the wheelset's spin perturbation).
"""
import argparse
import glob
import os
import re
import sys

import numpy as np

STATE_FIELDS = ("Y", "YDOT", "Z", "ZDOT", "PHI", "PHIDOT", "CHI", "CHIDOT", "PSI", "PSIDOT", "BETA")
LATERAL_FIELDS = ("Y", "YDOT", "PHI", "PHIDOT", "PSI", "PSIDOT", "BETA")
SHAPE_STATES = ["CB.Y", "CB.PHI", "CB.PSI", "BF1.Y", "BF1.PHI", "BF1.PSI", "BF2.Y", "BF2.PHI", "BF2.PSI",
                "WS1.Y", "WS1.PSI", "WS2.Y", "WS3.Y", "WS3.PSI", "WS4.Y"]
SHORT = {
    "Car Body[ID 0]": "CB",
    "Leading Bogie Frame[ID 1]": "BF1",
    "Trailing Bogie Frame[ID 2]": "BF2",
    "Leading Bogie - Leading Wheelset[ID 3]": "WS1",
    "Leading Bogie - Trailing Wheelset[ID 4]": "WS2",
    "Trailing Bogie - Leading Wheelset[ID 5]": "WS3",
    "Trailing Bogie - Trailing Wheelset[ID 6]": "WS4",
}


def read_header(path):
    with open(path) as f:
        line = f.readline()
    return [h.strip().strip('"') for h in line.rstrip("\n").split("\t") if h.strip()]


def state_names(header):
    out = []
    for h in header:
        if "::" not in h:
            continue
        comp, field = h.split("::", 1)
        if comp in SHORT and field in STATE_FIELDS:
            out.append(SHORT[comp] + "." + field)
    return out


def load_output(run_dir):
    path = os.path.join(run_dir, "output.dat")
    header = read_header(path)
    data = np.loadtxt(path, skiprows=1, usecols=range(len(header)))
    return header, data


# ---------------------------------------------------------------- linear

def lateral_modes(J, names):
    """Eigenvalues of J with imag >= 0 and their lateral share and dominant states."""
    w, V = np.linalg.eig(J)
    lat = np.array([n.split(".")[1] in LATERAL_FIELDS for n in names])
    pos = np.array([not n.endswith("DOT") for n in names])
    rows = []
    for i in range(len(w)):
        if w[i].imag < 0:
            continue
        v = V[:, i]
        share = np.linalg.norm(v[lat]) ** 2 / np.linalg.norm(v) ** 2
        a = np.abs(v) * pos
        a = a / a.max()
        top = np.argsort(-a)[:3]
        dom = " ".join("%s:%.2f" % (names[t], a[t]) for t in top)
        # shape over a fixed list, relative (amplitude@phase in degrees) to its largest entry
        idx = [names.index(n) for n in SHAPE_STATES]
        ref = v[idx][np.argmax(np.abs(v[idx]))]
        shape = " ".join("%s=%.2f@%+.0f" % (n, abs(v[j] / ref), np.degrees(np.angle(v[j] / ref)))
                         for n, j in zip(SHAPE_STATES, idx))
        rows.append((w[i], share, dom + " | " + shape))
    return rows


def cmd_linear(args):
    header, data = load_output(args.run_dir)
    names = state_names(header)
    assert len(names) == 66, len(names)
    speeds = list(dict.fromkeys(np.round(data[:, header.index("ExternalComponents::V")], 6)))
    jacs = sorted(glob.glob(os.path.join(args.run_dir, "Jacobians", "jac-*.dat")),
                  key=lambda p: int(re.findall(r"jac-(\d+)", p)[0]))
    per = len(jacs) // len(speeds)
    assert per * len(speeds) == len(jacs), (len(jacs), len(speeds))
    # per speed DYTSI wrote `per` Jacobians, in order; take the first (t ~ JacStoreFrequency)
    lines = ["speed_m_s,max_real_lateral_osc_1_s,freq_Hz,damping_ratio,"
             "second_real_1_s,second_freq_Hz,dominant_states_and_shape_of_least_damped"]
    crit = []
    for k, v in enumerate(speeds):
        J = np.loadtxt(jacs[k * per])
        rows = [r for r in lateral_modes(J, names) if r[1] > 0.9 and 1.0 < r[0].imag / (2 * np.pi) < 20.0]
        rows.sort(key=lambda r: -r[0].real)
        best, second = rows[0], rows[1]
        lam = best[0]
        zeta = -lam.real / abs(lam)
        lines.append("%.3f,%.6f,%.5f,%.6f,%.6f,%.5f,%s" % (v, lam.real, lam.imag / 2 / np.pi, zeta,
                     second[0].real, second[0].imag / 2 / np.pi, best[2]))
        crit.append((v, lam.real, lam.imag / 2 / np.pi, second[0].real, second[0].imag / 2 / np.pi))
    with open(args.out_prefix + "_leastdamped.csv", "w") as f:
        f.write("\n".join(lines) + "\n")
    crit = np.array(crit)
    for col, label in ((1, "least-damped lateral mode"), (3, "second lateral mode")):
        for i in range(len(crit) - 1):
            if crit[i, col] < 0 <= crit[i + 1, col]:
                v0, r0, f0 = crit[i, 0], crit[i, col], crit[i, col + 1]
                v1, r1, f1 = crit[i + 1, 0], crit[i + 1, col], crit[i + 1, col + 1]
                vc = v0 + (v1 - v0) * (-r0) / (r1 - r0)
                fc = f0 + (f1 - f0) * (vc - v0) / (v1 - v0)
                print("%s: real part crosses zero at %.3f m/s, frequency %.4f Hz" % (label, vc, fc))
    if args.full is not None:
        k = [i for i, v in enumerate(speeds) if abs(v - args.full) < 1e-6][0]
        J = np.loadtxt(jacs[k * per])
        rows = lateral_modes(J, names)
        rows.sort(key=lambda r: -r[0].real)
        out = ["real_1_s,imag_rad_s,freq_Hz,damping_ratio,lateral_share,dominant_states(|position| normalised; m and rad mixed) | shape(amplitude@phase_deg relative to the largest listed; m and rad mixed)"]
        for lam, share, dom in rows:
            zeta = -lam.real / abs(lam) if abs(lam) > 0 else 0.0
            out.append("%.6f,%.6f,%.5f,%.6f,%.3f,%s" % (lam.real, lam.imag, lam.imag / 2 / np.pi, zeta, share, dom))
        with open(args.out_prefix + "_eig_%g.csv" % args.full, "w") as f:
            f.write("\n".join(out) + "\n")


# ---------------------------------------------------------------- branch

def cycle_stats(t, y, window):
    """Half peak-to-peak, zero-crossing frequency and steadiness over the last `window` s."""
    m = t >= t[-1] - window
    tt, yy = t[m], y[m]
    amp = 0.5 * (yy.max() - yy.min())
    yc = yy - 0.5 * (yy.max() + yy.min())
    s = np.sign(yc)
    idx = np.where((s[:-1] < 0) & (s[1:] >= 0))[0]
    # linear interpolation of the upward crossings
    tc = tt[idx] - yc[idx] * (tt[idx + 1] - tt[idx]) / (yc[idx + 1] - yc[idx])
    freq = (len(tc) - 1) / (tc[-1] - tc[0]) if len(tc) >= 3 else float("nan")
    # steadiness: amplitude in the first vs second half of the window
    half = tt[0] + 0.5 * (tt[-1] - tt[0])
    a1 = 0.5 * np.ptp(yy[tt < half])
    a2 = 0.5 * np.ptp(yy[tt >= half])
    ratio = a2 / a1 if a1 > 0 else float("nan")
    # mean over a whole number of periods (first to last upward crossing)
    if len(tc) >= 2:
        mm = (tt >= tc[0]) & (tt <= tc[-1])
        mean = np.trapezoid(yy[mm], tt[mm]) / (tt[mm][-1] - tt[mm][0])
    else:
        mean = yy.mean()
    return amp, freq, ratio, mean


WS_NAMES = ["Leading Bogie - Leading Wheelset[ID 3]", "Leading Bogie - Trailing Wheelset[ID 4]",
            "Trailing Bogie - Leading Wheelset[ID 5]", "Trailing Bogie - Trailing Wheelset[ID 6]"]


def steadiness(amp, ratio):
    """'yes' = steady cycle (amplitude of the window's two halves within 2 %); 'small' = below
    0.1 mm (no flange-scale cycle on this bogie: a motion forced through the car body by the other
    bogie's cycle); 'centred' = below 1 micrometre."""
    if amp < 1e-6:
        return "centred"
    if amp < 1e-4:
        return "small-steady" if abs(ratio - 1) < 0.02 else ("small-decaying" if ratio < 1 else "small-growing")
    if abs(ratio - 1) < 0.02:
        return "yes"
    return "decaying" if ratio < 1 else "growing"


def emit(rows, path=None):
    """The CSV lines to ``path`` (when given) and to stdout."""
    text = "\n".join(rows) + "\n"
    if path:
        with open(path, "w") as f:
            f.write(text)
    sys.stdout.write(text)


def simulations(run_dirs, logs=None):
    """(run name, header, rows, times, wall-clock text) of each simulation (one speed) in DYTSI's
    output folders, the repeated time stamps dropped (DYTSI stores the first and the last state
    twice); the wall time from the matching stdout log, whose "Elapsed time for the solution: X s"
    DYTSI prints once per simulation."""
    logs = logs or [None] * len(run_dirs)
    for run, log in zip(run_dirs, logs):
        walls = []
        if log:
            walls = [float(m) for m in re.findall(r"Elapsed time for the solution: ([0-9.]+) s",
                                                  open(log).read())]
        header, data = load_output(run)
        it = header.index("Time")
        I = data[:, header.index("Index")]
        starts = [0] + [i for i in range(1, len(I)) if I[i] != I[i - 1]] + [len(I)]   # Index: one per simulation
        for n_blk, (a, b) in enumerate(zip(starts[:-1], starts[1:])):
            blk = data[a:b]
            t = blk[:, it]
            keep = np.concatenate([[True], np.diff(t) > 0])
            yield (os.path.basename(os.path.normpath(run)), header, blk[keep], t[keep],
                   "%.2f" % walls[n_blk] if n_blk < len(walls) else "")


def cmd_branch(args):
    cols = ["run", "speed_m_s", "t_end_s"]
    for w in ("ws1", "ws3"):
        cols += ["amp_%s_y_mm" % w, "freq_%s_Hz" % w, "ratio_%s" % w, "mean_%s_y_mm" % w,
                 "max_%s_y_mm" % w, "min_%s_y_mm" % w, "amp_%s_yaw_mrad" % w, "steady_%s" % w]
    cols += ["amp_ws2_y_mm", "amp_ws4_y_mm", "amp_bf1_y_mm", "amp_bf2_y_mm", "wall_s"]
    out = [",".join(cols)]
    for run, header, blk, t, wall in simulations(args.run_dirs, args.logs):
        win = t >= t[-1] - args.window
        row = [run, "%.3f" % blk[0, header.index("ExternalComponents::V")], "%.3f" % t[-1]]
        for k in (0, 2):
            y = blk[:, header.index(WS_NAMES[k] + "::Y")]
            psi = blk[:, header.index(WS_NAMES[k] + "::PSI")]
            amp, f, ratio, mean = cycle_stats(t, y, args.window)
            ampp = cycle_stats(t, psi, args.window)[0]
            row += ["%.4f" % (amp * 1e3), "%.4f" % f, "%.4f" % ratio, "%.4f" % (mean * 1e3),
                    "%.4f" % (y[win].max() * 1e3), "%.4f" % (y[win].min() * 1e3), "%.4f" % (ampp * 1e3),
                    steadiness(amp, ratio)]
        for name in (WS_NAMES[1], WS_NAMES[3], "Leading Bogie Frame[ID 1]", "Trailing Bogie Frame[ID 2]"):
            y = blk[:, header.index(name + "::Y")]
            row.append("%.4f" % (cycle_stats(t, y, args.window)[0] * 1e3))
        row.append(wall)
        out.append(",".join(row))
    emit(out, args.out)


def envelope_rate(t, y, t0, t1):
    """Least-squares slope of log(|peak|) of y's local extrema between t0 and t1 [1/s]."""
    m = (t >= t0) & (t <= t1)
    tt, yy = t[m], y[m]
    k = np.where((np.abs(yy[1:-1]) >= np.abs(yy[:-2])) & (np.abs(yy[1:-1]) > np.abs(yy[2:])))[0] + 1
    if len(k) < 4:
        return float("nan")
    return np.polyfit(tt[k], np.log(np.abs(yy[k])), 1)[0]


def cmd_up(args):
    cols = ["run", "speed_m_s", "t_end_s", "start_ws1_y_mm"]
    for w in ("ws1", "ws3"):
        cols += ["amp_%s_y_mm_last%gs" % (w, args.window), "freq_%s_Hz" % w, "max_abs_%s_y_mm" % w,
                 "growth_%s_1_s_t%g_%g" % (w, args.t0, args.t1)]
    cols += ["wall_s"]
    out = [",".join(cols)]
    for run, header, blk, t, wall in simulations(args.run_dirs, args.logs):
        row = [run, "%.3f" % blk[0, header.index("ExternalComponents::V")], "%.3f" % t[-1],
               "%.4f" % (blk[0, header.index(WS_NAMES[0] + "::Y")] * 1e3)]
        for k in (0, 2):
            y = blk[:, header.index(WS_NAMES[k] + "::Y")]
            amp, f, ratio, mean = cycle_stats(t, y, args.window)
            row += ["%.5f" % (amp * 1e3), "%.4f" % f, "%.5f" % (np.abs(y).max() * 1e3),
                    "%.4f" % envelope_rate(t, y, args.t0, args.t1)]
        row.append(wall)
        out.append(",".join(row))
    emit(out, args.out)


def cmd_state(args):
    header, data = load_output(args.run_dir)
    names = state_names(header)
    cols = [i for i, h in enumerate(header) if "::" in h and h.split("::")[0] in SHORT
            and h.split("::")[1] in STATE_FIELDS]
    if args.speed is None:
        last = data[-1]
    else:
        # last stored row of the simulation run at this speed (the state a continuation starts from)
        V = data[:, header.index("ExternalComponents::V")]
        last = data[np.where(np.abs(V - args.speed) < 1e-9)[0][-1]]
    for n, c in zip(names, cols):
        print("%s %.10e" % (n, last[c]))


def main():
    p = argparse.ArgumentParser()
    sub = p.add_subparsers(dest="cmd", required=True)
    a = sub.add_parser("linear")
    a.add_argument("run_dir")
    a.add_argument("out_prefix")
    a.add_argument("--full", type=float, default=None, help="also list all lateral eigenvalues at this speed")
    a.set_defaults(func=cmd_linear)
    b = sub.add_parser("branch")
    b.add_argument("run_dirs", nargs="+")
    b.add_argument("--window", type=float, default=3.0)
    b.add_argument("--out", default=None)
    b.add_argument("--logs", nargs="*", default=None, help="DYTSI stdout logs, one per run dir, for per-speed wall times")
    b.set_defaults(func=cmd_branch)
    u = sub.add_parser("up")
    u.add_argument("run_dirs", nargs="+")
    u.add_argument("--window", type=float, default=2.0)
    u.add_argument("--t0", type=float, default=3.0)
    u.add_argument("--t1", type=float, default=10.0)
    u.add_argument("--out", default=None)
    u.add_argument("--logs", nargs="*", default=None)
    u.set_defaults(func=cmd_up)
    c = sub.add_parser("state")
    c.add_argument("run_dir")
    c.add_argument("--speed", type=float, default=None, help="state at the end of this speed's simulation")
    c.set_defaults(func=cmd_state)
    args = p.parse_args()
    args.func(args)


if __name__ == "__main__":
    main()

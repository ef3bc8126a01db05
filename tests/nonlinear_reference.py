"""Slow, obviously correct twins of the nonlinear coach for tests/test_nonlinear_*.py.

- :func:`wheel_rail_twin`: the wheel-rail forces of one wheelset written out per wheel from the
  textbook relations (table values by ``np.interp``, creepages of Kalker's linear theory with spin,
  Shen, Hedrick and Elkins' saturation, the contact-plane forces turned into the track plane), not
  through the kernel's code;
- :func:`first_order_rhs`: the first-order ODE z' = (q', M^-1 (F(q, q') - C q' - K q)) of a nonlinear
  wheelset or bogie with the kernel's own force function (:func:`ridesim.nonlinear.kernel.wheelset_forces`)
  for ``scipy.integrate.solve_ivp``: comparing the two verifies the time integration alone;
- :func:`peak_amplitude`: a limit cycle's amplitude from the last peaks (parabola through each
  sampled maximum, so the sampling adds no O(dt^2) error of its own).

Sources of the relations (the same the kernel's docstrings cite): Kalker's linear creep with spin
phi = (psi' cos gamma -+ V sin gamma / r0) / V (Garg and Dukkipati 1984, ch. 5; Iwnicki (ed.) 2006,
ch. 7); Shen, Hedrick and Elkins (1983) as read in DTU's DYTSI code
(/work/research/nonlinear-refs.md section 1a; values only, no code taken).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ridesim.nonlinear.kernel import wheelset_forces

#: Manchester-benchmark wheelset and bogie (Iwnicki 1998, as tests/test_stability.py uses them).
M_W, J_W, M_B, J_B, SEMI_WHEELBASE = 1813.0, 1120.0, 2615.0, 3067.0, 1.28
PRIMARY_LATERAL, PRIMARY_LONGITUDINAL, PRIMARY_SEMI_SPACING = 3.884e6, 31.391e6, 1.0
#: the benchmark's static wheel load [N] and so its wheelset load W [N]
Q0 = 54.6e3
W = 2.0 * Q0


def wheel_rail_twin(table, yrel, psi, yd, psid, theta, V, mu, load, spind=0.0, roll_rate=False):
    """(lateral force, yaw moment, Y_L, Y_R, Q_L, Q_R, spin moment) on a wheelset with no primary
    roll moment, turning at V / r0 + ``spind``; ``roll_rate``: the roll's rate (its slope in the
    table times y') in the lateral creepage."""
    y = table.y

    def at(name):
        return float(np.interp(yrel, y, table.column(name)))

    r0 = table.rolling_radius
    b = {s: at(f"b_{s}") for s in ("left", "right")}
    # vertical balance and the moments about the track centre of the loads (at +b_L, -b_R) and of
    # the wheelset's weight at its centre, yrel from the track centre
    q_l, q_r = np.linalg.solve([[1.0, 1.0], [b["left"], -b["right"]]], [load, load * yrel])
    Q = {"left": float(q_l), "right": float(q_r)}
    # the roll's slope: the nodes' central differences, interpolated
    slope = float(np.interp(yrel, y, np.gradient(table.column("roll"), y)))
    phid = slope * yd if roll_rate else 0.0
    fy_total, mz, ty, Y = 0.0, 0.0, 0.0, {}
    for side, s in (("left", 1.0), ("right", -1.0)):
        r, g = at(f"r_{side}"), at(f"gamma_{side}")
        N = Q[side] / math.cos(g)
        scale = (N / at(f"n_ref_{side}")) ** table.load_exponent
        f11, f22 = at(f"f11_{side}") * scale, at(f"f22_{side}") * scale
        f23 = at(f"f23_{side}") * scale ** 1.5
        # creepages in the contact plane
        # the contact point's velocities relative to the rail over V: forward V - s b psi' -
        # (V / r0 + beta') r; sideways y' + r phi' (the roll turns it about the axle's centre)
        xi_x = (V - s * b[side] * psid - (V / r0 + spind) * r) / V
        xi_y = ((yd + r * phid) / V - psi) / math.cos(g)
        spin = (psid * math.cos(g) - s * V * math.sin(g) / r0) / V
        lin = np.array([-f11 * xi_x, -f22 * xi_y - f23 * spin])      # (longitudinal, lateral)
        mag = float(np.hypot(*lin))
        u = mag / (mu * N) if mu != math.inf else 0.0
        sat = mu * N * (u - u * u / 3.0 + u ** 3 / 27.0) if u < 3.0 else mu * N
        fx, fl = lin * (sat / mag if mag > 0.0 and u > 0.0 else 1.0)
        # the contact plane of the left wheel rises towards +y (outwards), of the right towards -y:
        # tangent (cos g, s sin g), normal (-s sin g, cos g) in the track's (y, z) plane
        tangent = np.array([math.cos(g), s * math.sin(g)])
        normal = np.array([-s * math.sin(g), math.cos(g)])
        force = fl * tangent + N * normal                       # on the wheel, (y, z)
        Y[side] = float(force[0])
        fy_total += force[0]
        mz += -(s * b[side]) * fx                               # M_z = x F_y - y F_x at y = s b
        # about the axle (y axis): the contact point at z = -r, M_y = z F_x - x F_z = -r F_x
        ty += -r * fx
    return fy_total - theta * load, mz, Y["left"], Y["right"], Q["left"], Q["right"], ty


@njit(cache=False)
def _rhs(t, z, Minv, C, K, wsi, tab, y0, dy, V, r0, mu, load, n_exp):
    n = C.shape[0]
    f = np.zeros(n)
    for i in range(n):
        for k in range(n):
            f[i] -= C[i, k] * z[n + k] + K[i, k] * z[k]
    out = np.empty(8)
    for j in range(wsi.shape[0]):
        iy, ip = wsi[j, 0], wsi[j, 1]
        if not wheelset_forces(tab, y0, dy, z[iy], z[ip], z[n + iy], z[n + ip], 0.0, 0.0, 0.0, V, r0,
                               mu, load, n_exp, 0.0, out):
            f[:] = np.nan
            break
        f[iy] += out[0]
        f[ip] += out[1]
    dz = np.empty(2 * n)
    for i in range(n):
        dz[i] = z[n + i]
        s = 0.0
        for k in range(n):
            s += Minv[i, k] * f[k]
        dz[n + i] = s
    return dz


def first_order_rhs(coach):
    """(fun, args) for ``solve_ivp(fun, span, z0, args=args)`` of a coach from
    :mod:`ridesim.nonlinear.simple` on a straight, perfect track (no inputs)."""
    s, t = coach.system, coach.table
    args = (np.linalg.inv(s.M), np.ascontiguousarray(s.C), np.ascontiguousarray(s.K), coach.wsi,
            np.ascontiguousarray(t.data), float(t.y[0]), t.step, coach.speed, t.rolling_radius,
            coach.friction, coach.wheelset_load, coach.load_exponent)
    return _rhs, args


def peak_amplitude(x, last: int = 3) -> float:
    """Mean of the last ``last`` maxima of |x| (1-D), each refined by a parabola through the
    sampled maximum and its neighbours."""
    a = np.abs(x)
    i = np.flatnonzero((a[1:-1] > a[:-2]) & (a[1:-1] >= a[2:])) + 1
    peaks = []
    for k in i[-last:]:
        y0, y1, y2 = a[k - 1], a[k], a[k + 1]
        den = y0 - 2.0 * y1 + y2
        peaks.append(y1 - 0.125 * (y2 - y0) ** 2 / den if den != 0.0 else y1)
    return float(np.mean(peaks))


def cycle_power_balance(coach, q, a, dt, periods: int):
    """(net work, absolute work) [J] of the wheel-rail forces and dampers over the last
    ``periods`` whole periods of a single-wheelset run, between upward zero crossings of the
    lateral shift located by linear interpolation (so the window is a whole number of periods to
    O(dt^2)). ``q``, ``a`` (2, nt), or (3, nt) with the wheelset's spin beta as the third row:
    displacements and accelerations; the velocities follow from the accelerations by the
    trapezoidal rule, the average-acceleration scheme's own relation. With spin the power of the
    wheel-rail forces includes their moment about the axle times beta'."""
    v = np.concatenate([np.zeros((q.shape[0], 1)),
                        np.cumsum(0.5 * dt * (a[:, 1:] + a[:, :-1]), axis=1)], axis=1)
    y = q[0]
    up = np.flatnonzero((y[:-1] < 0.0) & (y[1:] >= 0.0))
    i0, i1 = up[-1 - periods], up[-1]
    t = coach.table
    out = np.empty(8)
    P = np.empty(i1 - i0 + 2)
    spin = q.shape[0] == 3
    for j, i in enumerate(range(i0, i1 + 2)):
        spind = v[2, i] if spin else 0.0
        wheelset_forces(t.data, float(t.y[0]), t.step, q[0, i], q[1, i], v[0, i], v[1, i], spind, 0.0,
                        0.0, coach.speed, t.rolling_radius, coach.friction, coach.wheelset_load,
                        coach.load_exponent, 0.0, out)
        P[j] = (out[0] * v[0, i] + out[1] * v[1, i] + out[7] * spind
                - v[:2, i] @ coach.system.C @ v[:2, i])
    # fractions of the first and last sample intervals inside the window
    f0 = y[i0 + 1] / (y[i0 + 1] - y[i0])
    f1 = -y[i1] / (y[i1 + 1] - y[i1])

    def integral(p):
        inner = 0.5 * dt * (p[2:-1] + p[1:-2]).sum()
        head = f0 * dt * (p[1] + 0.5 * f0 * (p[0] - p[1]))
        tail = f1 * dt * (p[-2] + 0.5 * f1 * (p[-1] - p[-2]))
        return inner + head + tail

    return float(integral(P)), float(integral(np.abs(P)))

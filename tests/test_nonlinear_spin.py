"""The wheelsets' spin freedom in the nonlinear coach (issue 30): each wheelset's rotation
perturbation beta is a coordinate with its polar moment of inertia, driven by the longitudinal creep
forces' moment about the axle; the creepages take the actual rotation V / r0 + beta'.

References, each independent of the kernel: the closed-form spin-up of a centred wheelset on
wheels of a prescribed mean radius (a first-order linear ODE), the average-acceleration scheme's
exact recursion on it, the symmetry of the centred wheelset (the spin decouples to first order),
and the work of the wheel-rail forces over one period of a limit cycle."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from nonlinear_reference import J_W, M_W, Q0, W, cycle_power_balance
from ridesim.contact.mounting import Mounting, mount
from ridesim.errors import InputError
from ridesim.nonlinear import kernel
from ridesim.nonlinear.coach import DEFAULT_SPIN_INERTIA, build_coach
from ridesim.nonlinear.simple import wheelset_coach
from ridesim.nonlinear.step import CoachState, step_coach
from ridesim.nonlinear.wheelrail import COLUMNS, WheelRailTable, table_from_profiles
from ridesim.vehicle import load_vehicle

F11 = 7.0e6     # [N], about Kalker's for the benchmark's 54.6 kN wheel load
R0 = 0.46


@pytest.fixture(scope="module")
def s1002():
    return table_from_profiles(mount("S1002", "60E1", Mounting()), Q0)


def _offset_table(delta: float) -> WheelRailTable:
    """A flat table (no conicity) whose wheels both roll on r0 + ``delta``: the mean radius the
    wheelset's nominal V / r0 does not match, so each wheel creeps by -delta / r0 until it spins."""
    y = np.linspace(-0.02, 0.02, 401)
    cols = {"r_left": R0 + delta, "r_right": R0 + delta, "gamma_left": 0.0, "gamma_right": 0.0,
            "b_left": 0.75, "b_right": 0.75, "roll": 0.0, "f11_left": F11, "f22_left": F11,
            "f23_left": 0.0, "n_ref_left": Q0, "f11_right": F11, "f22_right": F11,
            "f23_right": 0.0, "n_ref_right": Q0}
    data = np.column_stack([np.full_like(y, cols[c]) for c in COLUMNS])
    return WheelRailTable(y=y, data=data, rolling_radius=R0, source="mean-radius offset",
                          flange=False, load_exponent=0.0)


def _spin_up(delta, V, inertia, dt, T):
    coach = wheelset_coach(_offset_table(delta), M_W, J_W, V, 1e6, 1e6, W, friction=math.inf)
    coach = dataclasses.replace(coach, spin_inertia=inertia)
    nt = int(round(T / dt)) + 1
    res = step_coach(coach, np.zeros((1, 2, nt)), np.zeros((1, 2, nt)), dt, np.eye(3))
    return coach, res


def test_a_wheelset_on_a_larger_mean_radius_spins_up_at_its_closed_form_rate():
    """Both wheels on r = r0 + delta at speed V: each creeps by xi = (r0 - r) / r0 - r beta' / V,
    and I beta'' = -sum r F_x = 2 r f11 xi, so beta' -> V (r0 - r) / (r0 r) (zero creepage) with
    the time constant tau = I V / (2 r^2 f11) (0.79 ms here). The kernel's beta' (its spin
    acceleration integrated by the trapezoidal rule) against the closed form
    beta'_inf (1 - exp(-t / tau)) at dt = tau / 20: measured 7.7e-5 of beta'_inf (the scheme's
    O((dt / tau)^2) error; 3e-4 allowed); against the scheme's own exact recursion on this linear
    ODE, (beta'_{n+1} - beta'_inf) = (beta'_n - beta'_inf) (1 - dt / 2 tau) / (1 + dt / 2 tau):
    8.6e-16 (1e-9 allowed). Breaking the kernel (measured): with r0 for r in the spin creepage the
    rate is 4.3e-4 off (caught by both checks), with the moment's sign flipped it runs away (2e4)."""
    delta, V, inertia = 0.2e-3, 30.0, DEFAULT_SPIN_INERTIA
    r = R0 + delta
    tau = inertia * V / (2.0 * r * r * F11)
    dt = tau / 20.0
    coach, res = _spin_up(delta, V, inertia, dt, 10 * tau)
    a = res.acc[0, 2]
    rate = np.concatenate([[0.0], np.cumsum(0.5 * dt * (a[1:] + a[:-1]))])
    inf = V * (R0 - r) / (R0 * r)
    t = np.arange(rate.size) * dt
    assert np.abs(rate - inf * (1.0 - np.exp(-t / tau))).max() < 3e-4 * abs(inf)
    g = (1.0 - dt / (2 * tau)) / (1.0 + dt / (2 * tau))
    assert np.abs(rate - inf * (1.0 - g ** np.arange(rate.size))).max() < 1e-9 * abs(inf)
    # the final state: the creepage is gone, the lateral and yaw motion untouched
    st = res.final[0]
    assert st.qd[2] == pytest.approx(inf * (1.0 - g ** (rate.size - 1)), rel=1e-9)
    xi = (R0 - r) / R0 - r * st.qd[2] / V
    assert abs(xi) < 1e-4 * abs(delta / R0)
    assert np.all(st.q[:2] == 0.0)


def test_the_spin_decouples_at_the_centred_position(s1002):
    """By symmetry, at y = 0 the two wheels' longitudinal creep moments about the axle cancel to
    first order in y, psi, y', psi', and the spin rate's creep forces cancel in the lateral force and
    the yaw moment: the central differences of the kernel's force function about the centred
    state on S1002 / 60E1 are zero against the direct terms (measured 2.6e-8 of them at most, from the
    table's rounding; the
    table is a mirror image, its cells about y = 0 too, so central differences see the symmetry
    that the piecewise-linear cells' one-sided slopes hide). That is why the linear model, which has
    no spin, is unchanged (tests/test_nonlinear_verify.py: its difference is of second order)."""
    args = (s1002.data, float(s1002.y[0]), s1002.step)
    base, out = np.empty(8), np.empty(8)
    V, h = 40.0, 1e-7

    def forces(y=0.0, psi=0.0, yd=0.0, psid=0.0, spind=0.0, into=out):
        assert kernel.wheelset_forces(*args, y, psi, yd, psid, spind, 0.0, 0.0, V,
                                      s1002.rolling_radius, math.inf, W, s1002.load_exponent, 0.0,
                                      into)
        return into.copy()

    d = {k: (forces(**{k: h}) - forces(**{k: -h}, into=base)) / (2 * h)
         for k in ("y", "psi", "yd", "psid", "spind")}
    # the direct terms: the creep forces' lateral stiffness and damping, the yaw damping, the spin's own
    direct_y, direct_m = abs(d["psi"][0]), abs(d["psid"][1])
    direct_t = abs(d["spind"][7])
    assert direct_y > 1e5 and direct_m > 1e4 and direct_t > 1e4
    for k in ("y", "psi", "yd", "psid"):
        assert abs(d[k][7]) < 1e-7 * direct_t * max(1.0, abs(d[k][0]) / direct_y), (k, d[k][7])
    assert abs(d["spind"][0]) < 1e-7 * direct_y and abs(d["spind"][1]) < 1e-7 * direct_m


def test_the_energy_balance_of_a_steady_cycle_holds_with_spin(s1002):
    """A single wheelset with spin on S1002 / 60E1 at 31 m/s settles on its limit cycle from 1 mm
    (as without spin, tests/test_nonlinear_ivp.py); over one period the work of the wheel-rail
    forces, their moment about the axle times beta' included, and of the dampers is zero relative
    to the absolute work: measured 1.2e-4 after 10 s (dt = 0.5 ms; 7.7e-5 without spin), against
    1.1e-2 in the first second, while the cycle still grows."""
    coach = dataclasses.replace(wheelset_coach(s1002, M_W, J_W, 31.0, 1e6, 1e6, W, friction=0.3),
                                spin_inertia=DEFAULT_SPIN_INERTIA)
    dt = 5e-4
    for T, steady in ((10.0, True), (1.0, False)):
        nt = int(round(T / dt)) + 1
        res = step_coach(coach, np.zeros((1, 2, nt)), np.zeros((1, 2, nt)), dt, np.eye(3),
                         initial=[1e-3, 0.0])
        net, gross = cycle_power_balance(coach, res.disp[0], res.acc[0], dt, 1)
        if steady:
            assert abs(net) < 5e-4 * gross, (net, gross)
        else:
            assert abs(net) > 5e-3 * gross, (net, gross)


def test_a_run_goes_on_from_a_final_state_as_if_it_had_not_stopped(s1002):
    """step_coach's final state restarts a run: 2 s then 1 s from its final state equals 3 s in
    one run (the state is all the kernel carries from step to step but for its Newton matrix,
    formed afresh at a restart, and the acceleration, solved afresh from the state: differences
    within Newton's tolerance, measured 3.3e-11 of the motion), with spin and Maxwell yaw dampers
    (lhb-tare). Before the start took the dampers' force at their own state (it took a
    trapezoidal step from it) the restart was 1.3e-5 off."""
    vehicle = load_vehicle("lhb-tare")
    coach = build_coach(vehicle, 160 / 3.6)
    m = len(coach.input_labels)
    dt = 1e-3
    q0 = np.zeros(coach.n_dof)
    q0[coach.wsi[0, 0]] = 3e-3
    G = np.eye(coach.n_dof)
    whole = step_coach(coach, np.zeros((1, m, 3001)), np.zeros((1, m, 3001)), dt, G, initial=q0)
    first = step_coach(coach, np.zeros((1, m, 2001)), np.zeros((1, m, 2001)), dt, G, initial=q0)
    st = first.final[0]
    assert st.q.shape == (coach.n_dof + 4,) and st.damper_x.shape == (2,)
    rest = step_coach(coach, np.zeros((1, m, 1001)), np.zeros((1, m, 1001)), dt, G, initial=st)
    ref = whole.disp[0, :, 2000:]
    assert np.abs(rest.disp[0] - ref).max() < 1e-7 * np.abs(ref).max()
    assert np.abs(first.disp[0, :, -1] - whole.disp[0, :, 2000]).max() == 0.0


def test_initial_states_of_the_wrong_shape_or_not_finite_are_refused(s1002):
    coach = build_coach(load_vehicle("lhb-tare"), 160 / 3.6)
    m, n = len(coach.input_labels), coach.n_dof
    z = np.zeros((1, m, 10))
    bad = [CoachState(np.zeros(5), np.zeros(5), np.zeros(2), np.zeros(2)),
           CoachState(np.zeros(n + 4), np.zeros(n + 4), np.zeros(1), np.zeros(1)),
           CoachState(np.full(n + 4, np.nan), np.zeros(n + 4), np.zeros(2), np.zeros(2))]
    for st in bad:
        with pytest.raises(InputError, match="initial state"):
            step_coach(coach, z, z, 1e-3, np.eye(n), initial=st)
    good = CoachState(np.zeros(n + 4), np.zeros(n + 4), np.zeros(2), np.zeros(2))
    with pytest.raises(InputError, match="one initial state per run"):
        step_coach(coach, np.zeros((2, m, 10)), np.zeros((2, m, 10)), 1e-3, np.eye(n),
                   initial=[good, good, good])

"""Verification of the nonlinear lateral coach (issue 23) against references that do not come from
its own code: the linear coach in the linear limit, a per-wheel twin of the wheel-rail forces,
force balances of a steady cant, hand values of the running-safety limits, and hostile input.

docs/nonlinear-verification.md says what each test checks and the figures measured; the time
integration against scipy's Radau and the limit cycles are in tests/test_nonlinear_ivp.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from nonlinear_reference import J_W, M_W, Q0, W, wheel_rail_twin
from ridesim.contact.mounting import Mounting, mount
from ridesim.errors import InputError, ParameterError
from ridesim.integrate import newmark_batch
from ridesim.lateral import assemble_lateral
from ridesim.nonlinear import kernel
from ridesim.nonlinear.coach import build_coach, check_friction, nonlinear_contact
from ridesim.nonlinear.safety import assess, nadal_limit, prudhomme_limit
from ridesim.nonlinear.simple import bogie_coach, table_contact, wheelset_coach
from ridesim.nonlinear.step import step_coach
from ridesim.nonlinear.wheelrail import cone_table, table_from_profiles
from ridesim.vehicle import load_vehicle

V160 = 160 / 3.6
#: lhb-tare with linear yaw dampers: its [lateral.nonlinear] replaced by the bump stop alone (30 mm
#: of free play, never reached by the millimetre inputs below)
LINEAR_DAMPERS = """base = "lhb-tare"
replace = ["lateral.nonlinear"]
[lateral.nonlinear]
bump_stop_clearance = 0.030
bump_stop_stiffness = 1.0e6
"""


@pytest.fixture(scope="module")
def s1002():
    """S1002 on 60E1 at 1:40, standard gauge (the Manchester benchmark's mounting), Q0 per wheel."""
    return table_from_profiles(mount("S1002", "60E1", Mounting()), Q0)


def _vehicle(tmp_path, text: str, name: str = "v.toml"):
    p = tmp_path / name
    p.write_text(text)
    return load_vehicle(str(p))


def _sine_inputs(system, V, nt, dt, wavelength=30.0, alignment=2e-3, cross_level=1e-3):
    """Alignment and cross-level sines [m, rad] of one wavelength, each input delayed by its
    wheelset's position, and their exact rates."""
    t = np.arange(nt) * dt
    w = 2.0 * np.pi * V / wavelength
    eta, eta_dot = np.zeros((1, system.n_inputs, nt)), np.zeros((1, system.n_inputs, nt))
    for k, label in enumerate(system.input_labels):
        phase = w * (t - system.input_positions[k] / V) + (0.0 if "alignment" in label else 0.7)
        amp = alignment if "alignment" in label else cross_level
        eta[0, k], eta_dot[0, k] = amp * np.sin(phase), amp * w * np.cos(phase)
    return eta, eta_dot


def _linear_limit_error(vehicle, nt=3000, dt=1e-3):
    """Largest difference of all displacements and accelerations, nonlinear on the equivalent cone
    with unsaturated creep against the linear coach, relative to the largest value."""
    contact, table = nonlinear_contact(vehicle)
    coach = build_coach(vehicle, V160, friction=math.inf, contact=contact, table=table, spin=False)
    linear = assemble_lateral(vehicle, V160, contact)
    eta, eta_dot = _sine_inputs(linear, V160, nt, dt)
    G = np.eye(linear.n_dof)
    ref = newmark_batch(linear, eta, eta_dot, dt, outputs=G, initial="static", disp_vel=True,
                        check_dt=False)
    got = step_coach(coach, eta, eta_dot, dt, G)
    return max(float(np.abs(got.disp - ref.disp).max() / np.abs(ref.disp).max()),
               float(np.abs(got.acc - ref.acc).max() / np.abs(ref.acc).max()))


@pytest.mark.parametrize("preset", ["lhb-tare (linear yaw dampers)", "manchester-benchmark"])
def test_linear_limit_equivalent_cone_gives_the_linear_coach(preset, tmp_path):
    """On the equivalent cone of the file's contact with friction = inf every nonlinear term is
    the linear model's (the cone is linear in y, the creep unsaturated, the loads constant), so the
    histories are the linear kernel's up to Newton's tolerance (1e-10 on q'') and the second-order
    tan/sin of the contact angle (~ (epsilon y / b0)^2 / 3 = 2e-8 of the small gravitational term).
    Reference: ridesim.integrate.newmark_batch on ridesim.lateral.assemble_lateral. Measured
    6.0e-10 (lhb-tare) and 1.2e-10 (manchester-benchmark) at 160 km/h over 3 s. Breaking the kernel
    (measured): without the cant term - theta W 2e-2 / 1.2e-1, without psi' in the longitudinal
    creepage 0.44 / 1.4, without the cos(gamma) of the lateral creepage 9e-8 / 1.2e-8 (caught,
    narrowly); spin and N = Q / cos(gamma) are invisible here (f23 = 0 and gamma ~ 1e-4 rad on the
    cone): test_wheel_rail_forces_against_a_per_wheel_twin catches those."""
    vehicle = (_vehicle(tmp_path, LINEAR_DAMPERS) if preset.startswith("lhb")
               else load_vehicle(preset))
    assert _linear_limit_error(vehicle) < 1e-8


def test_wheelset_spin_is_second_order_on_the_cone(tmp_path):
    """The spin decouples at the centred position (the two wheels' longitudinal creep moments
    about the axle cancel to first order in y, psi' and beta'), so on the equivalent cone without
    saturation the coach with spin differs from the one without (the linear model) by a term of
    second order: relative to the motion it falls by 4 when the track inputs are halved (measured
    4.00 per halving, 8.9e-6 at 4 mm and 1.4e-7 at 0.5 mm of alignment, lhb-tare at 160 km/h), and
    the spin rate it takes up falls by 4 too."""
    vehicle = _vehicle(tmp_path, LINEAR_DAMPERS)
    contact, table = nonlinear_contact(vehicle)
    spun, held = (build_coach(vehicle, V160, math.inf, contact, table, spin=s) for s in (True, False))
    G = np.eye(spun.n_dof)
    errors, rates = [], []
    for amp in (4e-3, 2e-3, 1e-3):
        eta, eta_dot = _sine_inputs(spun.linear, V160, 3000, 1e-3, alignment=amp, cross_level=amp / 2)
        a, b = step_coach(spun, eta, eta_dot, 1e-3, G), step_coach(held, eta, eta_dot, 1e-3, G)
        errors.append(float(np.abs(a.disp - b.disp).max() / np.abs(b.disp).max()))
        rates.append(float(np.abs(a.final[0].qd[spun.n_dof:]).max()))
    assert errors[0] > 1e-6 and errors[2] > 1e-8   # spin is there, and not lost in rounding
    assert np.allclose(np.array(errors[:-1]) / errors[1:], 4.0, rtol=0.02)
    assert np.allclose(np.array(rates[:-1]) / rates[1:], 4.0, rtol=0.02)


def test_maxwell_yaw_damper_tends_to_the_linear_damper_up_to_the_stiffest_series_spring(tmp_path):
    """A spring k_s in series with a damper c is the damper alone as k_s -> inf: at frequency w
    the force differs by the relative amount ~ i w c / k_s, so the difference from the linear
    coach falls tenfold with each tenfold k_s (no blow-off given: the damper stays linear), up to
    the 1e10 N/m the vehicle schema allows. Measured: 2.34e-2 at 1e8 N/m, 2.39e-3 at 1e9, 2.39e-4
    at 1e10 (ratios 9.8, 10.0). Guards the fix of forces.maxwell's bracket (a Newton step landing
    exactly on the solution was bisected away, leaving an error k_s x 1e-15 m in the force, so from
    k_s = 1e8 N/m the step's Newton iterations stalled above their tolerance)."""
    errs = []
    for ks in (1e8, 1e9, 1e10):
        v = _vehicle(tmp_path, LINEAR_DAMPERS + f"yaw_damper_series_stiffness = {ks:g}\n",
                     f"ks{ks:g}.toml")
        errs.append(_linear_limit_error(v))
    assert 7.0 < errs[0] / errs[1] < 13.0 and 8.0 < errs[1] / errs[2] < 12.0
    assert errs[2] < 5e-4


STATES = [  # (y relative to the track [m], psi, y', psi', theta): tread, flange, saturated, cant
    (0.0, 0.0, 0.0, 0.0, 0.0),
    (3.1e-3, -1.2e-3, 0.05, 0.02, 0.0),
    (-2.4e-3, 0.8e-3, -0.1, -0.03, 0.01),
    (6.9e-3, 2e-3, 0.2, 0.05, 0.0),        # left flange contact (S1002/60E1 at 1:40: from 6.3 mm)
    (-7.4e-3, -3e-3, -0.3, 0.1, -0.02),    # right flange contact
    (1.0e-3, 8e-3, 0.0, 0.0, 0.0),         # saturated: yaw creepage 8e-3 against mu = 0.3
]


@pytest.mark.parametrize("state", STATES)
@pytest.mark.parametrize("mu", [0.3, math.inf])
@pytest.mark.parametrize("spind, roll_rate", [(0.0, False), (0.35, False), (-0.2, True)])
def test_wheel_rail_forces_against_a_per_wheel_twin(s1002, state, mu, spind, roll_rate):
    """kernel.wheelset_forces against tests/nonlinear_reference.wheel_rail_twin (the same relations
    written per wheel with contact-plane vectors, np.interp on the table, the wheel loads from a 2 x 2
    solve of the vertical and roll balance) on S1002/60E1, where spin (f23) and the contact angle
    (up to 70 degrees) matter, with the wheelset's spin rate beta' and the roll rate. Measured: 4.5e-13
    of W at worst (the flange states, where the table is steep); 1e-11 allowed. Breaking the kernel
    (measured): without spin 0.9, without the cos(gamma) of the lateral creepage 0.34, with Q for N
    in the normal force's lateral component 0.5, without the cant term 2e-2 (issue 23); without the
    weight's moment W y in the wheel loads 4.3e-2, with r0 for r in the spin rate's creepage
    2.6e-2, with the spin moment's sign flipped 15 (issue 30)."""
    y, psi, yd, psid, theta = state
    V = 40.0
    out = np.empty(8)
    assert kernel.wheelset_forces(s1002.data, float(s1002.y[0]), s1002.step, y, psi, yd, psid, spind,
                                  theta, 0.0, V, s1002.rolling_radius, mu, W, s1002.load_exponent,
                                  1.0 if roll_rate else 0.0, out)
    ref = wheel_rail_twin(s1002, y, psi, yd, psid, theta, V, mu, W, spind=spind, roll_rate=roll_rate)
    got = np.concatenate([out[:6], out[7:8]])
    scale = np.array([W, W * 0.75, W, W, W, W, W * 0.46])
    assert np.all(np.abs(got - ref) <= 1e-11 * scale), (got, ref)


def test_steady_cant_lateral_forces_balance_the_down_slope_weight(s1002):
    """A wheelset held in yaw only (no lateral spring) on a steady cross-level theta: in the
    steady state nothing but the rails holds it laterally, so Y_L + Y_R = W theta (the rails push
    it uphill) and the track-shift force sum Y = -W theta: the statics of a body on an incline.
    The wheel loads are the static split of the weight W at the wheelset's centre, y from the track
    centre, W (b_R + y) / (b_L + b_R) and W (b_L - y) / (b_L + b_R) at the steady shift (read from
    the table by np.interp). Measured: Y_L + Y_R within 7e-11 of W theta after 6 s at
    20 m/s, 1e-14 after 10 s (the transient decays at about 5 per second)."""
    theta, dt, nt, V = 0.02, 1e-3, 8001, 20.0
    coach = wheelset_coach(s1002, M_W, J_W, V, 0.0, 1e7, W, friction=0.3)
    eta = np.zeros((1, 2, nt))
    eta[0, 1] = theta
    res = step_coach(coach, eta, np.zeros_like(eta), dt, np.eye(2))
    Y = res.extra["wheel_lateral_force"]["data"][0]
    Q = res.extra["wheel_vertical_force"]["data"][0]
    assert (Y[0, -1] + Y[1, -1]) == pytest.approx(W * theta, rel=1e-9)
    y = res.extra["wheelset_shift"]["data"][0, 0, -1]
    b_l, b_r = (float(np.interp(y, s1002.y, s1002.column(c))) for c in ("b_left", "b_right"))
    assert Q[:, -1] == pytest.approx([W * (b_r + y) / (b_l + b_r), W * (b_l - y) / (b_l + b_r)],
                                     rel=1e-9)
    start = nt - 1000
    out = assess({k: dict(data=v["data"][0]) for k, v in res.extra.items()}, V, dt, start, Q0,
                 s1002.flange_angle(), 0.3, 0.0)
    assert out["sum_y_max_kn"] == pytest.approx(W * theta / 1e3, rel=1e-9)
    assert y < 0.0                           # it settles downhill (theta > 0: left rail up)


def test_running_safety_quantities_of_prescribed_forces():
    """assess on constant, prescribed wheel forces: Y/Q = outward push / Q, sum Y = -(Y_L + Y_R),
    Delta Q / Q0, each a hand value (EN 14363's definitions as docs/nonlinear-model.md states them)."""
    nt, dt, V = 4000, 1e-3, 30.0
    # wheelset 1: the rail pushes the left wheel rightwards by 12 kN (it pushes the rail outwards)
    # and the right wheel leftwards by 3 kN; wheelset 2 unloaded laterally
    Y = np.array([-12e3, 3e3, 1e3, -1e3])[:, None] * np.ones(nt)
    Q = np.array([40e3, 69.2e3, Q0, Q0])[:, None] * np.ones(nt)
    extra = {"wheel_lateral_force": dict(data=Y), "wheel_vertical_force": dict(data=Q),
             "frame_acceleration": dict(data=np.zeros((2, nt)))}
    out = assess(extra, V, dt, 0, Q0, math.radians(70.0), 0.3, 3000.0)
    assert out["y_q_max"] == pytest.approx(12e3 / 40e3)             # left wheel of wheelset 1
    assert out["sum_y_max_kn"] == pytest.approx(9.0)                # |-(-12 + 3)| kN
    assert out["delta_q_max"] == pytest.approx((Q0 - 40e3) / Q0)
    assert out["sum_y_limit_kn"] == pytest.approx(10.0 + 2.0 * 54.6 / 3.0)


def test_prudhomme_and_nadal_limits_by_hand():
    """Prud'homme: 10 + 2 Q0 / 3 kN with Q0 in kN (54.6 kN: 46.4 kN; 0: 10 kN). Nadal:
    (tan g - mu) / (1 + mu tan g): at 70 degrees tan = 2.747477, mu = 0.3 gives 2.447477 / 1.824243
    = 1.341640; at 45 degrees with mu = 0 it is tan 45 = 1; at tan g = mu it is 0 (hand values)."""
    assert prudhomme_limit(54.6e3) == pytest.approx(46.4e3)
    assert prudhomme_limit(0.0) == pytest.approx(10e3)
    assert nadal_limit(math.radians(70.0), 0.3) == pytest.approx(1.341640, abs=2e-6)
    assert nadal_limit(math.radians(45.0), 0.0) == pytest.approx(1.0)
    assert nadal_limit(math.atan(0.3), 0.3) == pytest.approx(0.0, abs=1e-15)


def test_simple_builders_wire_the_textbook_models(s1002):
    """The wheelset and bogie builders: their suspension has no contact terms, the twin is
    lateral.wheelset_system / bogie_system on the table's linearisation, one wsi row per wheelset,
    zero probes (static wheel loads), frame rows only for the bogie; the cone's linearisation gives
    back the contact it came from."""
    from ridesim.contact import Contact
    from ridesim.lateral import bogie_system, wheelset_system

    ws = wheelset_coach(s1002, M_W, J_W, 30.0, 1e6, 2e6, W)
    ct = table_contact(s1002)
    twin = wheelset_system(ct, M_W, J_W, 30.0, 1e6, 2e6, load=W)
    assert np.array_equal(ws.linear.K, twin.K) and np.array_equal(ws.linear.C, twin.C)
    assert np.array_equal(ws.system.K, np.diag([1e6, 2e6])) and not ws.system.C.any()
    assert ws.wsi.tolist() == [[0, 1, 0, 1]] and ws.frame_acc.shape == (0, 2)
    assert not any(p.any() for p in ws.probes)
    bg = bogie_coach(s1002, 2615.0, 3067.0, M_W, J_W, 1.28, 30.0, 3.9e6, 3.1e7, 1.0, W)
    ref = bogie_system(ct, 2615.0, 3067.0, M_W, J_W, 1.28, 30.0, 3.9e6, 3.1e7, 1.0, load=W)
    assert np.array_equal(bg.linear.K, ref.K)
    assert bg.wsi[:, :2].tolist() == [[2, 3], [4, 5]] and bg.frame_acc.shape == (2, 6)
    cone = Contact(conicity=0.15, rolling_radius=0.46, semi_contact_distance=0.75, f11=1.1e7,
                   f22=1.0e7)
    lin = table_contact(cone_table(cone, Q0))
    assert (lin.conicity, lin.epsilon, lin.sigma, lin.f11) == pytest.approx((0.15, 0.15, 0.15, 1.1e7))


# hostile input ------------------------------------------------------------------------------

def test_a_table_too_narrow_for_the_motion_is_refused_naming_its_span():
    narrow = table_from_profiles(mount("S1002", "60E1", Mounting()), Q0, span=2e-3)
    coach = wheelset_coach(narrow, M_W, J_W, 30.0, 1e6, 1e6, W)
    nt = 500
    with pytest.raises(InputError, match=r"left the wheel-rail table \(-2 to 2 mm\) at 0 s into the run"):
        step_coach(coach, np.zeros((1, 2, nt)), np.zeros((1, 2, nt)), 1e-3, np.eye(2),
                   initial=[3e-3, 0.0])


@pytest.mark.parametrize("friction", [0.0, -0.3, math.nan, math.inf, 2.5, True, "0.3"])
def test_friction_outside_zero_to_two_is_refused(friction):
    with pytest.raises(InputError, match="friction .* must be > 0 and at most 2"):
        check_friction(friction)


def test_friction_zero_is_refused_by_the_builders(s1002):
    with pytest.raises(InputError, match="friction"):
        wheelset_coach(s1002, M_W, J_W, 30.0, 1e6, 1e6, W, friction=0.0)
    with pytest.raises(InputError, match="friction"):
        build_coach(load_vehicle("manchester-benchmark"), 30.0, friction=0.0)


def test_negative_bump_stop_clearance_in_a_vehicle_file_is_one_clear_error(tmp_path):
    with pytest.raises(ParameterError) as err:
        _vehicle(tmp_path, 'base = "lhb-tare"\n[lateral.nonlinear]\nbump_stop_clearance = -0.01\n')
    text = str(err.value)
    assert "lateral.nonlinear.bump_stop_clearance" in text and "-0.01" in text
    assert "problems" not in text            # one error, not a list


def test_initial_displacements_of_the_wrong_shape_are_refused(s1002):
    coach = wheelset_coach(s1002, M_W, J_W, 30.0, 1e6, 1e6, W)
    with pytest.raises(InputError, match=r"initial displacements must be \(2,\)"):
        step_coach(coach, np.zeros((1, 2, 10)), np.zeros((1, 2, 10)), 1e-3, np.eye(2),
                   initial=[1e-3, 0.0, 0.0])

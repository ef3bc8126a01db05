"""Tests of ridesim.track.design: the design alignment (curvature and cant along the chainage).

The offsets are checked against closed forms (arc, clothoid) and against scipy.integrate.quad of the
interpolated curvature; the two file formats against each other; the cant formulas against Indian
practice's G V^2 / (127 R) (docs/curving-geometry.md#limits); every refusal by its message.
Every reference value names its source; every tolerance says why it is what it is.
"""

import math
import os
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st
from hypothesis import example as pinned
from scipy.integrate import IntegrationWarning, quad

from ridesim.errors import InputError
from ridesim.track import design as td
from ridesim.track.design import (TrackDesign, cant_deficiency, read_design_csv, steady_curve,
                                  transition_rates, uncompensated_acceleration)

TRACKS = Path(__file__).resolve().parents[1] / "tracks"
EXAMPLE = TRACKS / "curve-example.csv"
BG = 1.75   # Indian broad gauge's dynamic gauge G [m] (V B Sood, IRICEN Notes on Curves)

#: The example's alignment as a node table: straight 200 m, transition 100 m, curve R = 1000 m and
#: 100 mm cant for 600 m, transition 100 m, straight 200 m.
NODES = """# the alignment of tracks/curve-example.csv, as nodes
chainage_m,radius_m,cant_mm
0,straight,0
200,straight,0
300,1000,100
900,1000,100
1000,inf,0
1200,straight,0
"""


def write(tmp_path, text, name="design.csv"):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def example():
    return read_design_csv(EXAMPLE, rail_distance=BG)


# ---------------------------------------------------------------------------------------------
# offsets: closed forms and quadrature
# ---------------------------------------------------------------------------------------------

def test_offsets_on_a_steady_arc_are_the_parabola():
    """Closed form on an arc of curvature kappa: theta = kappa xi, v = kappa xi^2 / 2 (both
    exact for constant curvature; the tolerance is rounding)."""
    kappa = 1 / 600
    d = steady_curve(600, 100, start=0, length=2000)
    s = np.array([50.0, 1000.0, 1900.0])
    xi = np.array([-45.0, -9.5, -1.25, 0.0, 1.25, 9.5, 45.0])
    v, theta = d.offsets(s, xi)
    assert v.shape == theta.shape == (3, 7)
    np.testing.assert_allclose(theta, np.broadcast_to(kappa * xi, (3, 7)), rtol=1e-13, atol=1e-16)
    np.testing.assert_allclose(v, np.broadcast_to(kappa * xi ** 2 / 2, (3, 7)), rtol=1e-13, atol=1e-16)


def clothoid():
    """Straight to 100 m, a clothoid to 1/1000 1/m at 200 m (c = 1e-5 1/m^2), an arc to 500 m."""
    return TrackDesign(np.array([0.0, 100.0, 200.0, 500.0]), np.array([0.0, 0.0, 1e-3, 1e-3]),
                       np.array([0.0, 0.0, 0.1, 0.1]), "clothoid test")


def test_offsets_into_a_clothoid_from_straight_are_the_cubic():
    """Closed form of a clothoid starting at s: theta = c xi^2 / 2, v = c xi^3 / 6; behind s the
    straight gives 0 (the offset is relative to the tangent at s)."""
    c = 1e-5
    xi = np.array([-30.0, -1.0, 0.0, 1.0, 12.5, 60.0, 100.0])
    v, theta = clothoid().offsets(np.array([100.0]), xi)
    ahead = np.clip(xi, 0, None)
    np.testing.assert_allclose(theta[0], c * ahead ** 2 / 2, rtol=1e-13, atol=1e-18)
    np.testing.assert_allclose(v[0], c * ahead ** 3 / 6, rtol=1e-13, atol=1e-18)


def quad_offsets(d, s, xi):
    """The slow twin: theta and v by quadrature of the interpolated curvature, split at the nodes."""
    kappa = lambda u: np.interp(u, d.chainage, d.curvature)  # noqa: E731
    a, b = sorted((s, s + xi))
    pts = [x for x in d.chainage if a < x < b]
    theta = quad(kappa, s, s + xi, points=pts or None, epsabs=0, epsrel=1e-13, limit=200)[0]
    v = quad(lambda u: (s + xi - u) * kappa(u), s, s + xi, points=pts or None, epsabs=0,
             epsrel=1e-13, limit=200)[0]
    return v, theta


def test_offsets_across_nodes_match_quadrature_of_the_interpolated_curvature():
    """Straight -> clothoid -> arc (and back): the piecewise sums against scipy.integrate.quad,
    1e-9 relative (quad with the nodes as break points is exact for the polynomial pieces to
    ~1e-13; 1e-9 leaves margin and still catches a wrong piece, which errs by percents)."""
    d = clothoid()
    s = np.array([90.0, 150.0, 199.0, 260.0])
    xi = np.array([-160.0, -75.0, -20.0, 15.0, 45.0, 130.0, 230.0])
    xi_ok = lambda si: [x for x in xi if 0 <= si + x <= 500]  # noqa: E731
    for si in s:
        v, theta = d.offsets(np.array([si]), np.array(xi_ok(si)))
        for j, x in enumerate(xi_ok(si)):
            qv, qt = quad_offsets(d, si, x)
            assert theta[0, j] == pytest.approx(qt, rel=1e-9, abs=1e-15), (si, x)
            assert v[0, j] == pytest.approx(qv, rel=1e-9, abs=1e-15), (si, x)


def test_offsets_are_vectorised_over_many_chainages():
    """n = 1e5 chainages by k = 7 offsets in one call; each row equals the row computed alone."""
    d = example()
    s = np.linspace(50, 1150, 100_000)
    xi = np.array([-9.5, -8.25, -1.25, 0.0, 1.25, 8.25, 9.5])
    v, theta = d.offsets(s, xi)
    assert v.shape == theta.shape == (100_000, 7)
    for i in (0, 31_817, 45_454, 99_999):
        v1, t1 = d.offsets(s[i:i + 1], xi)
        np.testing.assert_array_equal(v[i], v1[0])
        np.testing.assert_array_equal(theta[i], t1[0])


def test_offsets_outside_the_design_are_refused_with_the_distance():
    d = example()
    with pytest.raises(InputError, match=r"chainage 1210 m is 10 m past its end.*covers 0 to 1200 m"):
        d.offsets(np.array([1200.0]), np.array([10.0]))
    with pytest.raises(InputError, match=r"chainage -0.5 m is 0.5 m before its start"):
        d.at(np.array([-0.5, 3.0]))
    with pytest.raises(InputError, match=r"a NaN or infinite chainage"):
        d.slopes(np.array([np.nan]))


# ---------------------------------------------------------------------------------------------
# at(), slopes(), sections; the two formats
# ---------------------------------------------------------------------------------------------

def test_at_and_slopes_interpolate_and_take_the_segment_ahead():
    """Hand values in the example: halfway up the first transition the curvature is 0.5e-3 1/m and
    the superelevation 50 mm; its slopes are 1e-3 / 100 m and 0.1 m / 100 m (1 in 1000)."""
    d = example()
    k, e = d.at(np.array([0.0, 250.0, 300.0, 950.0, 1200.0]))
    np.testing.assert_allclose(k, [0, 0.5e-3, 1e-3, 0.5e-3, 0], rtol=1e-15)
    np.testing.assert_allclose(e, [0, 0.05, 0.1, 0.05, 0], rtol=1e-15)
    dk, de = d.slopes(np.array([100.0, 200.0, 250.0, 300.0, 950.0, 1200.0]))
    np.testing.assert_allclose(dk, [0, 1e-5, 1e-5, 0, -1e-5, 0], rtol=1e-12)
    np.testing.assert_allclose(de, [0, 1e-3, 1e-3, 0, -1e-3, 0], rtol=1e-12)
    assert d.section_at(np.array([0.0, 199.9, 200.0, 300.0, 950.0, 1200.0])) == [
        "straight", "straight", "transition", "curve", "transition", "straight"]
    assert (d.start, d.end, d.length) == (0.0, 1200.0, 1200.0)


def test_node_table_and_segment_list_give_the_same_design(tmp_path):
    a = read_design_csv(write(tmp_path, NODES), rail_distance=BG)
    b = example()
    for name in ("chainage", "curvature", "superelevation"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert a.segments == b.segments == (("straight", 0, 200), ("transition", 200, 300),
                                        ("curve", 300, 900), ("transition", 900, 1000),
                                        ("straight", 1000, 1200))
    assert b.source == str(EXAMPLE)
    # nodes inside a straight or a curve split no section: equal adjacent pieces are one section
    extra = NODES.replace("\n200,straight,0\n", "\n100,straight,0\n200,straight,0\n").replace(
        "900,1000,100\n", "600,1000,100\n900,1000,100\n")
    assert read_design_csv(write(tmp_path, extra, "extra.csv")).segments == b.segments


def test_start_comment_shifts_a_segment_list(tmp_path):
    text = EXAMPLE.read_text(encoding="utf-8").replace("# start_m = 0", "# start_m = 5000")
    d = read_design_csv(write(tmp_path, text))
    np.testing.assert_array_equal(d.chainage, [5000, 5200, 5300, 5900, 6000, 6200])


def test_signs_left_right_and_adverse_cant(tmp_path):
    """+ radius: a left-hand curve (kappa > 0), its outer rail the right one, so ordinary cant is
    superelevation > 0; - radius: right-hand, superelevation < 0; adverse cant flips the sign."""
    d = read_design_csv(write(tmp_path, "chainage_m,radius_m,cant_mm\n0,-800,120\n10,-800,120\n"
                                        "20,500,-30\n30,500,-30\n40,1000,0\n"))
    np.testing.assert_allclose(d.curvature, [-1 / 800, -1 / 800, 1 / 500, 1 / 500, 1e-3])
    np.testing.assert_allclose(d.superelevation, [-0.12, -0.12, -0.03, -0.03, 0.0])
    v, theta = d.offsets(np.array([5.0]), np.array([-4.0, 4.0]))   # right-hand arc: v < 0
    assert np.all(v < 0) and theta[0, 1] < 0 < theta[0, 0]
    c = read_design_csv(write(tmp_path, "chainage_m,curvature_1/m,cant_mm\n0,-0.002,60\n5,-0.002,60\n"))
    np.testing.assert_allclose(c.superelevation, [-0.06, -0.06])


def test_steady_curve_is_one_left_hand_curve():
    d = steady_curve(600, 100, start=20.0, length=500)
    assert d.source == "steady curve R = 600 m, cant 100 mm"
    assert d.segments == (("curve", 20.0, 520.0),) and d.section_at(np.array([20.0])) == ["curve"]
    k, e = d.at(np.array([20.0, 300.0, 520.0]))
    np.testing.assert_allclose(k, 1 / 600) and np.testing.assert_allclose(e, 0.1)
    for bad, what in ((-600, "turns left"), (0, "turns left"), (50, "sharper than"),
                      (float("nan"), "turns left")):
        with pytest.raises(InputError, match=what):
            steady_curve(bad, 100)
    with pytest.raises(InputError, match="more than any railway runs"):
        steady_curve(600, 250)


def test_track_design_checks_its_own_arrays():
    with pytest.raises(InputError, match="at least 2 nodes"):
        TrackDesign(np.array([0.0]), np.array([0.0]), np.array([0.0]), "one")
    with pytest.raises(InputError, match="does not increase"):
        TrackDesign(np.array([0.0, 0.0]), np.zeros(2), np.zeros(2), "flat")
    with pytest.raises(InputError, match="curvature has a NaN"):
        TrackDesign(np.array([0.0, 1.0]), np.array([0.0, np.nan]), np.zeros(2), "nan")
    with pytest.raises(InputError, match="one value per node"):
        TrackDesign(np.array([0.0, 1.0]), np.zeros(3), np.zeros(2), "shape")
    d = steady_curve(600, 100)
    with pytest.raises(ValueError):
        d.curvature[0] = 1.0   # read-only: a frozen design stays what it was built as


# ---------------------------------------------------------------------------------------------
# cant deficiency, uncompensated acceleration, transition rates
# ---------------------------------------------------------------------------------------------

def test_cant_deficiency_reproduces_indian_practice():
    """Indian practice: equilibrium cant G V^2 / (127 R) [mm], V in km/h, G = 1750 mm on broad
    gauge (V B Sood, IRICEN Notes on Curves; the GATE 2019 question quoted on edurev.in uses 1750
    mm). 127 is 3.6^2 g rounded: with g = 127 / 3.6^2 the two agree to rounding, with g = 9.81
    to 0.11 % (127.14 / 127)."""
    V, R, cant = 100.0, 875.0, 0.0      # GATE 2019: R = 875 m, 100 km/h
    indian = (1750 * V ** 2 / (127 * R) - cant) * 1e-3   # 157.48 mm
    assert indian == pytest.approx(0.1574803, rel=1e-6)
    exact_g = cant_deficiency(V / 3.6, 1 / R, cant, BG, g=127 / 3.6 ** 2)
    assert exact_g == pytest.approx(indian, rel=1e-12)
    assert cant_deficiency(V / 3.6, 1 / R, 0.0, BG) == pytest.approx(indian, rel=2e-3)
    # the example's curve at 110 km/h with its 100 mm cant: 166.7 - 100 = 66.7 mm (Indian form)
    cd = cant_deficiency(110 / 3.6, 1e-3, 0.1, BG, g=127 / 3.6 ** 2)
    assert cd == pytest.approx(1.75 * 110 ** 2 / 127 / 1000 - 0.1, rel=1e-12)
    # a right-hand curve with ordinary cant (both signs negative) is the same curve mirrored
    assert cant_deficiency(110 / 3.6, -1e-3, -0.1, BG) == cant_deficiency(110 / 3.6, 1e-3, 0.1, BG)
    assert cant_deficiency(30.0, 0.0, 0.0, BG) == 0.0


def test_uncompensated_acceleration_hand_value():
    """V = 30 m/s, R = 1000 m, cant 100 mm, s = 1.75 m: phi = asin(0.1 / 1.75) = 0.057175 rad,
    0.9 cos(phi) - 9.81 sin(phi) = 0.898529 - 0.560571 = 0.337958 m/s^2 (by hand, 6 digits)."""
    a = uncompensated_acceleration(30.0, 1e-3, 0.1, BG)
    assert a == pytest.approx(0.337958, abs=1e-6)
    assert uncompensated_acceleration(30.0, -1e-3, -0.1, BG) == pytest.approx(a, rel=1e-15)
    # small-angle: g cd / s, the cant deficiency's acceleration, within the cos(phi) factor (0.2 %)
    assert a == pytest.approx(9.81 * cant_deficiency(30.0, 1e-3, 0.1, BG) / BG, rel=5e-3)
    # at the equilibrium speed the exact form is zero: V^2 kappa = g tan(phi)
    veq = math.sqrt(9.81 * math.tan(math.asin(0.1 / BG)) / 1e-3)
    assert uncompensated_acceleration(veq, 1e-3, 0.1, BG) == pytest.approx(0.0, abs=1e-14)


def test_transition_rates_hand_case():
    """The example at 110 km/h on broad gauge: each transition ramps 100 mm over 100 m, 1 in 1000;
    run in 100 / 30.556 = 3.273 s, the cant changes at 100 / 3.273 = 30.56 mm/s, the cant
    deficiency (0 -> 1.75 V^2 / (9.81 R) - 0.1 = 66.55 mm) at 20.33 mm/s (by hand)."""
    r = transition_rates(example(), 110 / 3.6, BG)
    np.testing.assert_array_equal(r["start_m"], [200, 900])
    np.testing.assert_array_equal(r["end_m"], [300, 1000])
    np.testing.assert_array_equal(r["length_m"], [100, 100])
    np.testing.assert_allclose(r["cant_gradient_1_in"], [1000, 1000], rtol=1e-12)
    np.testing.assert_allclose(r["cant_rate_mm_s"], 30.5556, atol=1e-4)
    np.testing.assert_allclose(r["deficiency_rate_mm_s"], 20.3353, atol=1e-4)
    assert r["speed_m_s"] == 110 / 3.6 and r["rail_distance_m"] == BG
    limits = td.INDIAN_BG_LIMITS
    assert r["cant_rate_mm_s"].max() < limits["rate_of_change_normal_mm_s"][0]
    assert r["cant_gradient_1_in"].min() > limits["cant_gradient_normal_1_in"][0]
    assert all(src.startswith(("read:", "recalled")) for _, src in limits.values())


# ---------------------------------------------------------------------------------------------
# refusals: one message each, InputError and nothing else, nothing written
# ---------------------------------------------------------------------------------------------

SEG = "section,length_m,radius_m,cant_mm\n"
NOD = "chainage_m,radius_m,cant_mm\n"
REFUSALS = [
    ("out of order", NOD + "0,straight,0\n100,straight,0\n50,straight,0\n",
     r"line 4: chainage 50 m is out of order \(previous node 100 m\)"),
    ("jump", NOD + "0,straight,0\n100,straight,0\n100,600,100\n200,600,100\n",
     r"line 4: chainage 100 m is given twice with different values.*give a transition"),
    ("cant jump", NOD + "0,600,50\n100,600,50\n100,600,80\n200,600,80\n",
     r"line 4: chainage 100 m is given twice with different values"),
    ("repeat", NOD + "0,straight,0\n100,straight,0\n100,straight,0\n", r"line 4: .*given twice; give each node once"),
    ("missing transition", SEG + "straight,100,,0\nstraight,50,straight,0\ncurve,300,600,100\n",
     r"line 4: a transition is missing between section 2 \(straight\) and section 3 \(curve R = 600 m, cant 100 mm\)"),
    ("curve to curve", SEG + "curve,100,600,100\ncurve,100,800,100\n",
     r"line 3: a transition is missing between section 1 \(curve R = 600 m, cant 100 mm\) and section 2 \(curve R = 800 m"),
    ("cant jumps", SEG + "curve,100,600,100\ncurve,100,600,80\n", r"a transition is missing between section 1"),
    ("sharp", NOD + "0,80,0\n10,80,0\n", r"line 2: radius 80 m is sharper than ridesim's models allow.*175 m"),
    ("sharp curvature", "chainage_m,curvature_1/m,cant_mm\n0,-0.02,0\n1,-0.02,0\n", r"radius -50 m is sharper"),
    ("cant", NOD + "0,600,0\n10,600,250\n", r"line 3: cant 250 mm is more than any railway runs.*165 mm"),
    ("adverse cant", NOD + "0,600,-250\n10,600,0\n", r"line 2: cant -250 mm is more than any railway runs"),
    ("cant vs rail distance", NOD + "0,600,150\n10,600,150\n", r"cant 150 mm is not less than the rail distance 100 mm"),
    ("nan", NOD + "0,straight,0\nnan,straight,0\n", r"line 3: chainage 'nan' is not finite"),
    ("inf cant", NOD + "0,600,inf\n10,600,0\n", r"line 2: cant 'inf' is not finite"),
    ("word", NOD + "0,straight,0\n10,tight,0\n", r"line 3: radius 'tight' is not a number"),
    ("one node", NOD + "0,straight,0\n", r"needs at least 2 nodes; found 1"),
    ("unknown column", "chainage_m,radius_m,cant_m\n0,600,0\n", r"unknown column 'cant_m'; did you mean cant_mm\?"),
    ("missing column", "chainage_m,radius_m\n0,600\n10,600\n", r"missing column 'cant_mm'"),
    ("both", "chainage_m,radius_m,curvature_1/m,cant_mm\n0,600,0.001,0\n", r"one of curvature_1/m or radius_m"),
    ("radius 0", NOD + "0,0,0\n10,0,0\n", r"line 2: radius 0: give straight for straight track, or the curve's radius"),
    ("cant on straight", NOD + "0,straight,20\n10,straight,20\n",
     r"line 2: cant 20 mm on straight track has no outer rail: ramp the cant within the transition"),
    ("length", SEG + "straight,0,,0\n", r"line 2: length 0 m; a section's length must be > 0"),
    ("transition with values", SEG + "straight,10,,0\ntransition,10,600,-\ncurve,10,600,50\n",
     r"line 3: a transition takes its radius and cant from its neighbours"),
    ("transition first", SEG + "transition,10,,\ncurve,10,600,50\n",
     r"line 2: section 1 \(transition\) needs a straight or a curve before and after it"),
    ("two transitions", SEG + "straight,10,,0\ntransition,10,,\ntransition,10,,\ncurve,10,600,50\n",
     r"line 3: section 2 \(transition\) needs a straight or a curve before and after"),
    ("section kind", SEG + "straight,10,,0\ntransiton,10,,\n", r"line 3: section 'transiton'.*did you mean transition\?"),
    ("short row", NOD + "0,straight\n", r"line 2: 2 values but the header has 3 columns"),
    ("straight with radius", SEG + "straight,10,600,0\n", r"line 2: a straight section has radius '600'"),
    ("curve called straight", SEG + "curve,10,straight,0\n", r"line 2: a curve with radius 'straight'"),
    ("curve without radius", SEG + "curve,10,,50\n", r"line 2: a curve needs its radius"),
    ("empty", "# nothing\n", r"no header and no data"),
]


@pytest.mark.parametrize("text,message", [r[1:] for r in REFUSALS], ids=[r[0] for r in REFUSALS])
def test_each_bad_file_is_refused_with_its_message(tmp_path, text, message):
    path = write(tmp_path, text, "bad design.csv")
    before = sorted(os.listdir(tmp_path))
    with pytest.raises(InputError, match=message) as err:
        read_design_csv(path, rail_distance=0.1 if "150" in text else BG)
    assert str(path) in str(err.value)
    assert sorted(os.listdir(tmp_path)) == before   # a reader writes nothing


# ---------------------------------------------------------------------------------------------
# properties
# ---------------------------------------------------------------------------------------------

@st.composite
def node_tables(draw):
    n = draw(st.integers(2, 7))
    steps = draw(st.lists(st.floats(0.5, 300.0), min_size=n - 1, max_size=n - 1))
    x = np.concatenate([[draw(st.floats(-1e3, 1e4))], steps]).cumsum()
    radius = draw(st.lists(st.one_of(st.just(math.inf), st.floats(100.0, 1e4),
                                     st.floats(-1e4, -100.0)), min_size=n, max_size=n))
    cant = [0.0 if math.isinf(r) else draw(st.floats(-60.0, 180.0)) for r in radius]
    return x, np.array(radius), np.array(cant)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(table=node_tables())
def test_valid_node_tables_round_trip_through_csv(tmp_path, table):
    """Written with repr (17 significant digits) a node table reads back bit for bit."""
    x, radius, cant = table
    k = np.where(np.isinf(radius), 0.0, 1.0 / radius)
    lines = ["chainage_m,curvature_1/m,cant_mm"] + [f"{float(a)!r},{float(b)!r},{float(c)!r}" for a, b, c in zip(x, k, cant)]
    d = read_design_csv(write(tmp_path, "\n".join(lines) + "\n"))
    np.testing.assert_array_equal(d.chainage, x)
    np.testing.assert_array_equal(d.curvature, k)
    np.testing.assert_array_equal(d.superelevation, cant * 1e-3 * np.sign(k))
    assert d.segments[0][1] == x[0] and d.segments[-1][2] == x[-1]


@settings(max_examples=40, deadline=None)
@given(table=node_tables(), u=st.floats(0, 1), a=st.floats(-1, 1), b=st.floats(-1, 1))
@pinned(table=(np.array([0.0, 7.75, 36.75, 92.25, 164.25]),
                np.array([100.0, 100.0, 2279.0, np.inf, -4632.0]),
                np.array([54.0, -55.0, -55.0, 0.0, -60.0])),
         u=0.6511088995321587, a=-0.318359375, b=0.0)   # quad warned of roundoff (CI-red once)
@pinned(table=(np.array([-1.0, 0.0, 1.0, 127.38583892000001]), np.array([np.inf] * 4), np.zeros(4)),
        u=0.0, a=0.0, b=1.0)   # s + a + b lands 1.4e-14 m past the end by rounding: not refused
def test_offsets_are_consistent(table, u, a, b):
    """theta integrated equals v (quad of theta over the nodes' pieces), and the offsets compose:
    theta(s, a + b) = theta(s, a) + theta(s + a, b), v(s, a + b) = v(s, a) + b theta(s, a) +
    v(s + a, b) (the small-angle offset of a point relative to the tangent at s). 1e-9 of the
    largest term: sums of at most 8 exact polynomial pieces."""
    x, radius, _ = table
    k = np.where(np.isinf(radius), 0.0, 1.0 / radius)
    d = TrackDesign(x, k, np.zeros_like(k), "property")
    s = x[0] + u * (x[-1] - x[0])
    a = a * (s - x[0]) if a < 0 else a * (x[-1] - s)          # s + a inside
    t = s + a
    b = b * (t - x[0]) if b < 0 else b * (x[-1] - t)          # s + a + b inside
    (v_ab,), (th_ab,) = (r[0] for r in d.offsets(np.array([s]), np.array([a + b])))
    (v_a,), (th_a,) = (r[0] for r in d.offsets(np.array([s]), np.array([a])))
    (v_b,), (th_b,) = (r[0] for r in d.offsets(np.array([t]), np.array([b])))
    scale = 1e-9 * (abs(v_a) + abs(b * th_a) + abs(v_b) + 1e-12)
    assert th_ab == pytest.approx(th_a + th_b, abs=1e-9 * (abs(th_a) + abs(th_b) + 1e-12))
    assert v_ab == pytest.approx(v_a + b * th_a + v_b, abs=scale)
    pts = [p for p in x if min(s, t) < p < max(s, t)] or None
    with warnings.catch_warnings():   # quad's roundoff note at 1e-12: the 1e-9 check is below
        warnings.simplefilter("ignore", IntegrationWarning)
        integral = quad(lambda w: d.offsets(np.array([s]), np.array([w - s]))[1][0, 0], s, t,
                        points=pts, epsabs=0, epsrel=1e-12, limit=100)[0]
    assert v_a == pytest.approx(integral, rel=1e-9, abs=1e-12)
    # on a steady arc (constant curvature) theta is odd in xi and v even
    arc = steady_curve(abs(radius[0]) if np.isfinite(radius[0]) else 1e3, 0.0)
    vv, tt = arc.offsets(np.array([5e4]), np.array([-abs(a), abs(a)]))
    assert tt[0, 0] == -tt[0, 1] and vv[0, 0] == vv[0, 1]


CELLS = st.sampled_from(["", "-", "x", "nan", "inf", "-inf", "0", "1e400", "straight", "curve",
                         "transition", "1,2", '"', "-50", "99.9", "250", "1e-300"])


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(which=st.sampled_from(["nodes", "segments"]), row=st.integers(0, 4), col=st.integers(0, 3),
       cell=CELLS)
def test_a_corrupted_file_raises_input_error_or_reads(tmp_path, which, row, col, cell):
    """Any one cell of a valid file replaced by junk: a TrackDesign or an InputError, never another
    exception (a ValueError from float(), an IndexError, a ZeroDivisionError)."""
    text = NODES if which == "nodes" else EXAMPLE.read_text(encoding="utf-8")
    lines = text.splitlines()
    data = [i for i, ln in enumerate(lines) if ln and not ln.startswith("#")][1:]
    cells = lines[data[row]].split(",")
    cells[col % len(cells)] = cell
    lines[data[row]] = ",".join(cells)
    try:
        d = read_design_csv(write(tmp_path, "\n".join(lines) + "\n"), rail_distance=BG)
    except InputError:
        return
    assert isinstance(d, TrackDesign) and np.all(np.diff(d.chainage) > 0)

"""The wheel-rail table's own checks (ridesim.nonlinear.wheelrail.WheelRailTable): what a table
must be for the kernel's uniform-grid interpolation, and the refusal's wording, each case built by
hand; and the equivalent cone's columns against their definitions."""

import math

import numpy as np
import pytest

from ridesim.contact import Contact
from ridesim.errors import InputError
from ridesim.nonlinear.wheelrail import COLUMNS, WheelRailTable, cone_table


def table(y_mm, **change):
    y = np.asarray(y_mm, dtype=float) * 1e-3
    cols = {c: np.full(y.size, 1.0) for c in COLUMNS}
    cols.update({"gamma_left": 0 * y, "gamma_right": 0 * y, "roll": 0 * y, "f23_left": 0 * y,
                 "f23_right": 0 * y})
    cols.update(change)
    return WheelRailTable(y=y, data=np.column_stack([cols[c] for c in COLUMNS]), rolling_radius=0.46,
                          source="hand", flange=False)


def test_two_shifts_either_side_of_zero_make_a_table():
    t = table([-1.0, 1.0])
    assert t.step == pytest.approx(2e-3) and t.span_mm == (-1.0, 1.0)


@pytest.mark.parametrize("y_mm, fragment", [
    ([-1.0], "needs >= 2 shifts"),
    ([-1.0, 0.0, 1.5], "uniform and increasing"),
    ([-1.0, -0.5, 0.0], "the shifts -1 to 0 mm must include y = 0"),
    ([0.0, 1.0], "the shifts 0 to 1 mm must include y = 0"),
    ([1.0, 0.0, -1.0], "uniform and increasing"),
])
def test_a_table_the_kernel_cannot_interpolate_is_refused_naming_why(y_mm, fragment):
    with pytest.raises(InputError, match="wheel-rail table|needs >= 2") as e:
        table(y_mm)
    assert fragment in str(e.value)


@pytest.mark.parametrize("column", ["r_left", "b_right", "f11_left", "f22_right", "n_ref_left"])
def test_a_radius_arm_coefficient_or_load_not_positive_is_refused(column):
    with pytest.raises(InputError, match=f"{column} must be > 0"):
        table([-1.0, 0.0, 1.0], **{column: np.array([1.0, 0.0, 1.0])})


def test_a_value_that_is_not_finite_is_refused():
    with pytest.raises(InputError, match="not finite"):
        table([-1.0, 0.0, 1.0], roll=np.array([0.0, np.nan, 0.0]))


def test_the_equivalent_cone_by_its_definition():
    """r = r0 +- lambda y, gamma = +-epsilon y / b0, roll = sigma y / b0, b = b0, constant f11, f22,
    no spin, the wheel load as reference; no flange, constant coefficients (load exponent 0)."""
    ct = Contact(conicity=0.15, rolling_radius=0.46, semi_contact_distance=0.75, f11=1.1e7, f22=1e7,
                 contact_angle_parameter=4.0, roll_coefficient=0.12)
    t = cone_table(ct, 50e3)
    y = t.y
    np.testing.assert_allclose(t.column("r_left"), 0.46 + 0.15 * y, rtol=1e-15)
    np.testing.assert_allclose(t.column("r_right"), 0.46 - 0.15 * y, rtol=1e-15)
    np.testing.assert_allclose(t.column("gamma_left"), 4.0 * y / 0.75, rtol=1e-15)
    np.testing.assert_allclose(t.column("gamma_right"), -4.0 * y / 0.75, rtol=1e-15)
    np.testing.assert_allclose(t.column("roll"), 0.12 * y / 0.75, rtol=1e-15)
    for side in ("left", "right"):
        assert np.all(t.column(f"b_{side}") == 0.75) and np.all(t.column(f"f23_{side}") == 0.0)
        assert np.all(t.column(f"f11_{side}") == 1.1e7) and np.all(t.column(f"n_ref_{side}") == 50e3)
    assert t.flange is False and t.load_exponent == 0.0 and t.flange_clearance() == (None, None)
    assert t.span_mm == (-100.0, 100.0)
    # without the gravitational stiffness the contact angles are zero
    flat = cone_table(Contact(conicity=0.15, rolling_radius=0.46, semi_contact_distance=0.75,
                              f11=1.1e7, f22=1e7, gravitational=False), 50e3)
    assert np.all(flat.column("gamma_left") == 0.0)
    with pytest.raises(InputError, match="wheel load"):
        cone_table(ct, 0.0)


@pytest.fixture(scope="module")
def s1002():
    from ridesim.contact.mounting import mount
    from ridesim.nonlinear.wheelrail import table_from_profiles

    return table_from_profiles(mount("S1002", "60E1"), 50e3)


def test_a_table_from_profiles_knows_where_each_flange_is(s1002):
    """S1002 on 60E1 at 1435 mm / 1:40 / 1360 mm: the contact jumps to the flange at 6.3 mm either
    way (docs/contact-geometry.md; CONTACT's benchmark solution: 6.0-6.5 mm): the left wheel's
    at +6.3 mm, the right's at -6.3 mm, the innermost shift with flange contact on each side."""
    left, right = s1002.flange_clearance()
    assert left == pytest.approx(6.3e-3, abs=0.11e-3) and right == pytest.approx(-6.3e-3, abs=0.11e-3)
    assert s1002.flange and s1002.source == "profiles" and s1002.load_exponent == pytest.approx(2 / 3)
    assert math.degrees(s1002.flange_angle()) == pytest.approx(70.0, abs=0.5)   # S1002's flange


def test_the_table_step_and_span_limits_are_inclusive():
    from ridesim.contact.mounting import mount
    from ridesim.nonlinear.wheelrail import table_from_profiles

    ws = mount("S1002", "60E1")
    assert table_from_profiles(ws, 50e3, span=10e-3, step=1e-3).y.size == 21
    assert table_from_profiles(ws, 50e3, span=10e-6, step=1e-6).y.size == 21
    for span, step in ((10e-3, 1.01e-3), (10e-6, 0.99e-6), (5e-3, 1e-3), (0.06, 1e-3)):
        with pytest.raises(InputError, match="table st|table span"):
            table_from_profiles(ws, 50e3, span=span, step=step)


def test_a_cone_whose_radius_reaches_zero_within_its_span_is_refused():
    """r_R = r0 - lambda y reaches 0 at y = r0 / lambda: at exactly the span's 100 mm (r0 = 0.1 m,
    lambda = 1) the cone is refused, as inside it; at r0 = 0.11 m it is a table."""
    def ct(r0):
        return Contact(conicity=1.0, rolling_radius=r0, semi_contact_distance=0.75, f11=1e7, f22=1e7)

    for r0 in (0.1, 0.05):
        with pytest.raises(InputError, match=r"turns negative within \+-100 mm"):
            cone_table(ct(r0), 50e3)
    assert cone_table(ct(0.11), 50e3).column("r_right").min() == pytest.approx(0.01)


def test_an_instant_of_conformal_contact_takes_its_neighbours_coefficients():
    """At a contact point's jump the wheel's and the rail's curvatures can meet: no Hertzian
    ellipse there (S1002 / 60E1 1:20 on 1676 mm at 6.25 mm, which a 0.01 mm grid hits). A run of
    such shifts up to 0.1 mm wide takes its creep coefficients from the nearest Hertzian ones
    (linear interpolation); a wider one, a conformal worn pair, is refused, naming the shifts."""
    from ridesim.contact.mounting import Mounting, mount
    from ridesim.nonlinear.wheelrail import _fill_conformal, table_from_profiles

    y = np.arange(-10, 11) * 1e-5
    coef = np.column_stack([1e7 + 1e9 * y, 8e6 + 0 * y, 2e3 + 0 * y])
    gap = coef.copy()
    gap[12:15] = np.nan                                   # 0.03 mm: filled
    np.testing.assert_allclose(_fill_conformal(y, gap, "left"), coef, rtol=1e-12)
    wide = coef.copy()
    wide[3:18] = np.nan                                   # 0.15 mm: refused
    with pytest.raises(InputError, match=r"left contact at y = -0.07 to 0.07 mm is conformal"):
        _fill_conformal(y, wide, "left")
    ws = mount("S1002", "60E1", Mounting(gauge=1.676, inclination=math.atan(1 / 20), flange_back=1.600))
    t = table_from_profiles(ws, 50e3, span=8e-3, step=1e-5)
    assert np.all(np.isfinite(t.data)) and np.all(t.column("f11_left") > 0.0)

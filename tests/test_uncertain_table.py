"""The [uncertain] table of a vehicle file (issue 33): its distributions, their quantile functions
against scipy.stats, both TOML spellings, base merging, and every refusal naming its key."""

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from ridesim.errors import InputError, ParameterError
from ridesim.parameters import load_parameters
from ridesim.run import RunSpec, evaluation_positions, frequency_domain_ride_index, system_for
from ridesim.track import get_spectrum
from ridesim.vehicle import load_vehicle, vehicle_from_dict
from ridesim.vehicle.uncertain import (KEPT_MASS, TRUNCATION, UncertainParameter, number_spec,
                                       read_uncertain, uncertain_of)

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "validation" / "sensitivity" / "lhb-tare-uncertain.toml"
U = np.array([1e-9, 1e-4, 0.01, 0.2, 0.5, 0.77, 0.99, 1 - 1e-6])


def _file(tmp_path, body: str, name="v.toml", base="lhb-tare") -> str:
    path = tmp_path / name
    path.write_text((f'base = "{base}"\n' if base else "") + body, encoding="utf-8")
    return str(path)


def _one(tmp_path, entry: str, key='"lateral.contact.f11"', extra="") -> UncertainParameter:
    (p,) = uncertain_of(_file(tmp_path, f"{extra}[uncertain]\n{key} = {{ {entry} }}\n"))
    return p


def _refusal(tmp_path, body: str) -> str:
    """The message of both checks (every load, and the study's read) for a file of ``body``."""
    path = _file(tmp_path, body)
    with pytest.raises(ParameterError) as load:
        load_vehicle(path)
    with pytest.raises(ParameterError) as read:
        uncertain_of(path)
    assert str(load.value) == str(read.value)
    return str(load.value)


# --- the distributions --------------------------------------------------------------------------

def test_each_distribution_is_read_with_its_key_unit_nominal_and_source(tmp_path):
    u = _one(tmp_path, 'uniform = [0.05, 0.3], source = "assumed"', '"lateral.contact.conicity"')
    assert (u.key, u.distribution, u.parameters, u.unit, u.nominal, u.source, u.given) == (
        "lateral.contact.conicity", "uniform", (0.05, 0.3), "-", 0.1, "assumed", "uniform = [0.05, 0.3]")
    assert u.describe() == "uniform 0.05-0.3 [-], assumed"
    n = _one(tmp_path, 'normal = [4.2e5, 4e4], source = "Smith 2020, Table 2"', '"primary.stiffness"')
    assert (n.distribution, n.parameters, n.unit, n.nominal) == ("normal", (4.2e5, 4e4), "N/m", 0.42375e6)
    assert n.source == "Smith 2020, Table 2"
    g = _one(tmp_path, 'lognormal = [6e6, 0.4], source = "assumed: bushes"',
             '"lateral.nonlinear.yaw_damper_series_stiffness"')
    assert (g.distribution, g.parameters, g.unit, g.nominal) == ("lognormal", (6e6, 0.4), "N/m", 6e6)
    assert g.given == "lognormal = [6000000, 0.4]" and "sigma 0.4" in g.describe()
    e = _one(tmp_path, 'uniform = [200, 280], source = "assumed"', 'equipment."Battery box".mass')
    assert (e.key, e.unit, e.nominal) == ("equipment.Battery box.mass", "kg", 238.8)


def test_percent_is_a_uniform_about_the_files_own_value(tmp_path):
    p = _one(tmp_path, 'percent = 20, source = "assumed"')
    assert p.distribution == "uniform" and p.given == "percent = 20"
    assert p.parameters == pytest.approx((0.8 * 1.02e7, 1.2 * 1.02e7), rel=1e-15)
    assert "+-20 % of 1.02e+07" in p.describe()
    # the file's own value: a file that changes f11 has its percent about the new value
    q = _one(tmp_path, 'percent = 10, source = "assumed"', extra="[lateral.contact]\nf11 = 8e6\n")
    assert q.nominal == 8e6 and q.parameters == pytest.approx((7.2e6, 8.8e6), rel=1e-15)


def test_ppf_matches_scipy_stats_truncation_included(tmp_path):
    u = _one(tmp_path, 'uniform = [0.05, 0.3], source = "assumed"', '"lateral.contact.conicity"')
    assert np.allclose(u.ppf(U), stats.uniform(0.05, 0.25).ppf(U), rtol=1e-14, atol=0)
    n = _one(tmp_path, 'normal = [4.2e5, 4e4], source = "assumed"', '"primary.stiffness"')
    ref = stats.truncnorm(-4.0, 4.0, loc=4.2e5, scale=4e4).ppf(U)
    assert np.allclose(n.ppf(U), ref, rtol=1e-9, atol=0)
    g = _one(tmp_path, 'lognormal = [6e6, 0.4], source = "assumed"',
             '"lateral.nonlinear.yaw_damper_series_stiffness"')
    ln = stats.lognorm(s=0.4, scale=6e6)       # truncated through its own cdf and ppf
    lo, hi = ln.cdf(6e6 * math.exp(-1.6)), ln.cdf(6e6 * math.exp(1.6))
    assert np.allclose(g.ppf(U), ln.ppf(lo + U * (hi - lo)), rtol=1e-9, atol=0)
    assert g.ppf(0.5) == pytest.approx(6e6, rel=1e-14)          # the median
    assert g.ppf(U).shape == U.shape and n.ppf(0.3).shape == ()


def test_support_is_what_ppf_can_reach(tmp_path):
    n = _one(tmp_path, 'normal = [4.2e5, 4e4], source = "assumed"', '"primary.stiffness"')
    assert n.support() == (4.2e5 - 4 * 4e4, 4.2e5 + 4 * 4e4) and TRUNCATION == 4.0
    assert tuple(n.ppf([0.0, 1.0])) == pytest.approx(n.support(), rel=1e-12)
    assert n.support()[0] < n.ppf(1e-12) and n.ppf(1 - 1e-12) < n.support()[1]
    g = _one(tmp_path, 'lognormal = [6e6, 0.4], source = "assumed"',
             '"lateral.nonlinear.yaw_damper_series_stiffness"')
    assert g.support() == pytest.approx((6e6 * math.exp(-1.6), 6e6 * math.exp(1.6)), rel=1e-15)
    assert tuple(g.ppf([0.0, 1.0])) == pytest.approx(g.support(), rel=1e-12)
    assert round(100 * KEPT_MASS, 3) == 99.994
    for bad in (-0.1, 1.5, float("nan")):
        with pytest.raises(InputError, match="primary.stiffness"):
            n.ppf([0.5, bad])


def test_to_dict_is_json_and_records_a_nominal_outside_the_range(tmp_path):
    p = _one(tmp_path, 'uniform = [0.15, 0.3], source = "assumed"', '"lateral.contact.conicity"')
    d = json.loads(json.dumps(p.to_dict()))
    assert d["nominal"] == 0.1 and d["support"] == [0.15, 0.3] and d["truncation_sd"] is None
    assert d["key"] == "lateral.contact.conicity" and d["given"] == "uniform = [0.15, 0.3]"


def test_number_spec_gives_the_schemas_unit_and_range():
    assert number_spec("primary.stiffness") == ("N/m", (1e4, 1e9))
    assert number_spec("lateral.contact.f11") == ("N", (1e5, 1e9))
    assert number_spec("equipment.Transformer.position") == ("m", None)
    assert number_spec("equipment.Transformer.mass") == ("kg", (1.0, 2e4))
    for key in ("lateral.contact.wheel", "car_body.bending_modes", "primary.stifness", "meta.name",
                "lateral.contact"):
        with pytest.raises(ParameterError, match=key.replace(".", r"\.")):
            number_spec(key)


# --- spellings and base merging -----------------------------------------------------------------

def test_nested_and_quoted_spellings_give_the_same_parameters(tmp_path):
    quoted = _file(tmp_path, '[uncertain]\n"lateral.contact.f11" = { percent = 20, source = "a" }\n'
                   '"equipment.Battery box.mass" = { uniform = [200, 280], source = "b" }\n', "q.toml")
    nested = _file(tmp_path, '[uncertain.lateral.contact]\nf11 = { percent = 20, source = "a" }\n'
                   '[uncertain.equipment."Battery box"]\nmass = { uniform = [200, 280], source = "b" }\n',
                   "n.toml")
    mixed = _file(tmp_path, '[uncertain]\nlateral.contact.f11 = { percent = 20, source = "a" }\n'
                  'equipment = { "Battery box" = { mass = { uniform = [200, 280], source = "b" } } }\n',
                  "m.toml")
    a, b, c = (uncertain_of(p) for p in (quoted, nested, mixed))
    assert a == b == c and [p.key for p in a] == ["lateral.contact.f11", "equipment.Battery box.mass"]
    # the same read on a dictionary given directly, not through load_parameters
    data, _ = load_parameters("lhb-tare")
    data["uncertain"] = {"lateral": {"contact": {"f11": {"percent": 20, "source": "a"}}},
                         "equipment.Battery box.mass": {"uniform": [200, 280], "source": "b"}}
    assert read_uncertain(data) == a


def test_one_key_spelt_twice_is_refused(tmp_path):
    path = _file(tmp_path, '[uncertain]\n"lateral.contact.f11" = { percent = 20, source = "a" }\n'
                 '[uncertain.lateral.contact]\nf11 = { percent = 30, source = "a" }\n')
    with pytest.raises(ParameterError, match=r"lateral\.contact\.f11 is given twice"):
        load_vehicle(path)
    data, _ = load_parameters("lhb-tare")
    data["uncertain"] = {"lateral.contact.f11": {"percent": 20, "source": "a"},
                         "lateral": {"contact": {"f11": {"percent": 30, "source": "a"}}}}
    with pytest.raises(ParameterError, match=r"lateral\.contact\.f11 is given twice"):
        vehicle_from_dict(data)


def test_base_merging_replaces_an_entry_whole_and_keeps_the_rest(tmp_path):
    _file(tmp_path, '[uncertain]\n"lateral.contact.f11" = { uniform = [8e6, 1.2e7], source = "p" }\n'
          '"lateral.contact.f22" = { percent = 10, source = "p" }\n', "parent.toml")
    child = _file(tmp_path, '[uncertain.lateral.contact]\nf11 = { percent = 30, source = "c" }\n'
                  'conicity = { uniform = [0.05, 0.2], source = "c" }\n', "child.toml", base="parent.toml")
    out = uncertain_of(child)
    assert [(p.key, p.given, p.source) for p in out] == [
        ("lateral.contact.f11", "percent = 30", "c"), ("lateral.contact.f22", "percent = 10", "p"),
        ("lateral.contact.conicity", "uniform = [0.05, 0.2]", "c")]
    inherited = _file(tmp_path, "", "plain.toml", base="parent.toml")
    assert [p.key for p in uncertain_of(inherited)] == ["lateral.contact.f11", "lateral.contact.f22"]
    dropped = _file(tmp_path, 'replace = ["uncertain"]\n[uncertain]\n"lateral.contact.f22" = '
                    '{ percent = 5, source = "d" }\n', "dropped.toml", base="parent.toml")
    assert [p.given for p in uncertain_of(dropped)] == ["percent = 5"]
    part = _file(tmp_path, 'replace = ["uncertain.lateral"]\n[uncertain.lateral.contact]\n'
                 'f22 = { percent = 5, source = "d" }\n', "part.toml", base="parent.toml")
    with pytest.raises(ParameterError, match=r"replace names \[uncertain.lateral\]"):
        load_vehicle(part)


def test_a_file_with_the_table_is_its_base_vehicle_and_simulates_as_before(tmp_path):
    """The table changes no number: the vehicle, its to_dict (what results store), its vertical and
    lateral systems and its exact ride index are the base's."""
    base = load_vehicle("lhb-tare")
    vehicle = load_vehicle(str(EXAMPLE))
    assert dataclasses.replace(vehicle, origin=base.origin) == base
    assert {**vehicle.to_dict(), "origin": ""} == {**base.to_dict(), "origin": ""}
    for direction in ("vertical", "lateral"):
        a = RunSpec(vehicle=str(EXAMPLE), speed_kmh=140.0, direction=direction)
        b = RunSpec(speed_kmh=140.0, direction=direction)
        (_, sa), (_, sb) = system_for(a, {}), system_for(b, {})
        for m in ("M", "C", "K", "Kin", "Cin"):
            assert np.array_equal(getattr(sa, m), getattr(sb, m)), (direction, m)
    s = RunSpec(vehicle=str(EXAMPLE), speed_kmh=140.0)
    out = []
    for spec in (s, RunSpec(speed_kmh=140.0)):
        v, system = system_for(spec, {})
        x = evaluation_positions(spec.points, v, system)
        out.append(frequency_domain_ride_index(system, system.output_matrix(x), spec.points,
                                               get_spectrum(spec.track), spec.band, 140 / 3.6))
    assert out[0] == out[1]


def test_the_example_file_varies_lhb_tares_assumed_lateral_numbers():
    params = uncertain_of(str(EXAMPLE))
    keys = [p.key for p in params]
    assert len(keys) == 12 and all(k.startswith("lateral.") for k in keys)
    assert all(p.source.startswith("assumed: ") for p in params)
    assert {p.distribution for p in params} == {"uniform", "lognormal"}
    conicity = params[keys.index("lateral.contact.conicity")]
    assert conicity.support() == (0.02, 0.3) and conicity.nominal == 0.1


def test_a_sample_is_not_checked_against_percents_about_itself(tmp_path):
    """A sample is one point of the spread: load_vehicle drops [uncertain] before putting the
    values in. Kept, conicity 0.98 would make the +-40 % entry reach 1.37, past the range's 1."""
    path = _file(tmp_path, '[lateral.contact]\nconicity = 0.7\n[uncertain]\n'
                 '"lateral.contact.conicity" = { percent = 40, source = "assumed" }\n')
    assert uncertain_of(path)[0].support() == pytest.approx((0.42, 0.98))
    v = load_vehicle(path, {"lateral.contact.conicity": 0.98})
    assert v.lateral.contact.conicity == 0.98


# --- refusals -----------------------------------------------------------------------------------

@pytest.mark.parametrize("key, entry, words", [
    ("primary.stiffnes", 'percent = 10, source = "a"', ["gives no value 'stiffnes'"]),
    ("lateral.nowhere.k", 'percent = 10, source = "a"', ["no table [lateral.nowhere]"]),
    ("equipment.Boiler.mass", 'percent = 10, source = "a"', ["no equipment item named 'Boiler'"]),
    ("lateral.contact.wheel", 'percent = 10, source = "a"', ["not a number"]),
    ("car_body.bending_modes", 'uniform = [1, 3], source = "a"', ["int key", "not a number"]),
    ("primary.stiffness", 'percent = 10, source = "a", unit = "N/m"',
     ["unit is not a known key", "allowed: uniform, percent, normal, lognormal, source"]),
    ("primary.stiffness", 'percent = 10', ["source is missing", "assumed"]),
    ("primary.stiffness", 'percent = 10, source = "  "', ["source is '  '"]),
    ("primary.stiffness", 'source = "a"', ["gives no distribution", "exactly one of"]),
    ("primary.stiffness", 'percent = 10, uniform = [1e5, 2e5], source = "a"',
     ["gives uniform and percent"]),
    ("primary.stiffness", 'uniform = [4e5, 4e5], source = "a"', ["empty range"]),
    ("primary.stiffness", 'uniform = [5e5, 3e5], source = "a"', ["reversed", "low 500000 > high 300000"]),
    ("primary.stiffness", 'uniform = [3e5], source = "a"', ["uniform must be [low, high]"]),
    ("primary.stiffness", 'uniform = [3e5, inf], source = "a"', ["two finite numbers"]),
    ("primary.stiffness", 'normal = [4e5, nan], source = "a"', ["two finite numbers"]),
    ("primary.stiffness", 'normal = [4e5, 0], source = "a"', ["sd must be > 0"]),
    ("primary.stiffness", 'normal = [4e5, -1e4], source = "a"', ["sd must be > 0"]),
    ("primary.stiffness", 'lognormal = [4e5, 0], source = "a"', ["sigma must be > 0"]),
    ("primary.damping", 'lognormal = [0, 0.3], source = "a"', ["the median must be > 0"]),
    ("primary.stiffness", 'percent = 0, source = "a"', ["percent must be a number between 0 and 100"]),
    ("primary.stiffness", 'percent = 100, source = "a"', ["between 0 and 100"]),
    ("primary.stiffness", 'percent = -5, source = "a"', ["between 0 and 100"]),
    ("primary.stiffness", 'percent = nan, source = "a"', ["between 0 and 100"]),
    ("lateral.secondary.anti_roll_stiffness", 'percent = 20, source = "a"',
     ["percent of the file's value 0 is no range"]),
    # the hostile case: a distribution that admits negative stiffness
    ("primary.stiffness", 'normal = [4.2e5, 2e5], source = "a"',
     ["low end (mean - 4 sd) is -380000 [N/m], below zero", "1e+09", "lognormal", "sd <= 102500"]),
    ("primary.stiffness", 'uniform = [1e5, 2e9], source = "a"',
     ["high end (high) is 2e+09 [N/m], above 1e+09", "plausible range of primary.stiffness is 10000 to 1e+09"]),
    ("primary.stiffness", 'uniform = [1e3, 5e5], source = "a"', ["low end (low) is 1000 [N/m], below 10000"]),
    ("lateral.nonlinear.yaw_damper_series_stiffness", 'lognormal = [6e6, 2.0], source = "a"',
     ["low end (median exp(-4 sigma))", "below 100000", "use sigma <="]),
    ("lateral.contact.conicity", 'normal = [0.1, 0.05], source = "a"', ["below zero", "lognormal"]),
    ("equipment.Transformer.position", 'normal = [11.79, 4], source = "a"',
     ["below zero", "equipment.Transformer.position must not be negative"]),
])
def test_a_bad_entry_is_refused_naming_its_key(tmp_path, key, entry, words):
    msg = _refusal(tmp_path, f'[uncertain]\n"{key}" = {{ {entry} }}\n')
    assert f"[uncertain] {key}" in msg
    for w in words:
        assert w in msg, (w, msg)


def test_an_entry_that_is_not_a_table_is_refused(tmp_path):
    msg = _refusal(tmp_path, '[uncertain]\n"primary.stiffness" = 5\n')
    assert "[uncertain] primary.stiffness = 5 is not an entry" in msg
    msg = _refusal(tmp_path, 'uncertain = 5\n')
    assert "[uncertain] must be a table" in msg


def test_an_end_outside_the_body_is_refused_by_the_studys_read_only(tmp_path):
    """The vehicles at the ends are built by read_uncertain (the study's check before it samples);
    every load stays cheap and accepts the file."""
    path = _file(tmp_path, '[uncertain]\n"equipment.Battery box.position" = '
                 '{ uniform = [20.0, 25.0], source = "assumed" }\n'
                 '"payload.mass" = { uniform = [0.0, 6000.0], source = "assumed" }\n')
    load_vehicle(path)
    with pytest.raises(ParameterError) as err:
        uncertain_of(path)
    msg = str(err.value)
    assert ("[uncertain] equipment.Battery box.position at its high end 25: equipment[1] "
            "(Battery box).position = 25 m lies outside the car body (0 to 23.54 m)") in msg
    assert "low end 20" not in msg
    # payload.mass at 6000 kg needs lateral.payload.cog_height, which lhb-tare gives: no problem
    assert "payload.mass" not in msg


def test_an_end_that_breaks_a_vehicle_check_is_refused(tmp_path):
    path = _file(tmp_path, '[payload]\nmass = 1000.0\nstart = 2.0\nend = 20.0\n[uncertain]\n'
                 '"payload.end" = { uniform = [10.0, 24.0], source = "assumed" }\n')
    with pytest.raises(ParameterError, match=r"\[uncertain\] payload.end at its high end 24: "
                       r"payload.start = 2 m and payload.end = 24 m must satisfy"):
        uncertain_of(path)


def test_every_problem_of_the_file_is_reported_at_once(tmp_path):
    body = ('[car_body]\nlenght = 23.0\n[uncertain]\n'
            '"primary.stiffness" = { normal = [4.2e5, 2e5], source = "a" }\n'
            '"lateral.contact.f11" = { percent = 20 }\n'
            '"lateral.contact.f22" = { percent = 20, source = "a", sd = 3 }\n'
            '"secondary.stifness" = { percent = 20, source = "a" }\n')
    msg = _refusal(tmp_path, body)
    assert "5 problems" in msg
    for words in ("car_body.lenght is not a known key", "[uncertain] primary.stiffness: its low end",
                  "[uncertain] lateral.contact.f11: source is missing",
                  "[uncertain] lateral.contact.f22: sd is not a known key",
                  "[uncertain] secondary.stifness: vehicle key"):
        assert words in msg, words
    # the study's read: an entry's own problem and another's end, together
    path = _file(tmp_path, '[uncertain]\n"equipment.Battery box.position" = '
                 '{ uniform = [20.0, 25.0], source = "assumed" }\n'
                 '"lateral.contact.f11" = { percent = 20 }\n', "both.toml")
    with pytest.raises(ParameterError) as err:
        uncertain_of(path)
    assert "source is missing" in str(err.value) and "at its high end 25" in str(err.value)


def test_read_uncertain_without_a_table_is_empty():
    data, origin = load_parameters("lhb-tare")
    assert read_uncertain(data, origin) == () and uncertain_of("manchester-benchmark") == ()

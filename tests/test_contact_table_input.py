"""Contact tables as input (issue 30, item 3): ridesim's contact-table CSV and DYTSI's RSGEO
format read into the linear contact and the nonlinear wheel-rail table, their round trips, the
run's identity, and one clear error for each hostile file. The RSGEO files are written here from
ridesim's own S1002 / 60E1 geometry (DYTSI's shipped table is LGPL and is not in the repository)."""

import json
import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ridesim.cli import main
from ridesim.contact.geometry import contact_geometry
from ridesim.contact.linearise import linearise, linearise_table, resolve_contact
from ridesim.contact.mounting import Mounting, mount
from ridesim.contact.table import write_table
from ridesim.contact.tablefile import read_contact_table, table_identity, write_rsgeo
from ridesim.errors import InputError
from ridesim.nonlinear.wheelrail import COLUMNS, table_from_file, table_from_geometry
from ridesim.run import RunSpec
from ridesim.vehicle import load_vehicle

Q0 = 60e3


@pytest.fixture(scope="module")
def geometry():
    return contact_geometry(mount("S1002", "60E1", Mounting()), np.linspace(-0.012, 0.012, 241))


@pytest.fixture(scope="module")
def files(tmp_path_factory, geometry):
    d = tmp_path_factory.mktemp("tables")
    write_table(geometry, d / "t.csv")
    write_rsgeo(geometry, Q0, d / "RSGEO.dat")
    return {"csv": str(d / "t.csv"), "rsgeo": str(d / "RSGEO.dat"), "dir": d}


def test_each_format_is_told_apart_by_its_content(files):
    assert read_contact_table(files["csv"]).format == "ridesim-csv"
    assert read_contact_table(files["rsgeo"]).format == "rsgeo"


def test_csv_round_trip_is_exact(files, geometry):
    """The CSV's values are the floats' repr (in mm): the table read back is the geometry's table
    to the rounding of the mm-to-m conversion (measured 4e-16 relative)."""
    a = table_from_geometry(geometry, Q0)
    b = table_from_file(files["csv"], Q0)
    np.testing.assert_allclose(b.y, a.y, rtol=1e-14, atol=1e-18)
    np.testing.assert_allclose(b.data, a.data, rtol=1e-12, atol=1e-18)


def test_rsgeo_round_trip_within_the_format_digits(files, geometry):
    """Written with 11 significant digits: every column back within 1e-9 relative (measured
    2e-10), the roll (derived from the contact heights, not written) within 1e-10 rad; the right
    wheel comes from the left one by symmetry."""
    a = table_from_geometry(geometry, Q0)
    b = table_from_file(files["rsgeo"], Q0)
    np.testing.assert_allclose(b.y, a.y, rtol=0, atol=1e-15)
    for k, c in enumerate(COLUMNS):
        if c == "roll":
            np.testing.assert_allclose(b.data[:, k], a.data[:, k], rtol=0, atol=1e-10)
        else:
            np.testing.assert_allclose(b.data[:, k], a.data[:, k], rtol=1e-9, err_msg=c)
    assert b.flange == a.flange and b.rolling_radius == pytest.approx(a.rolling_radius, rel=1e-10)


def test_table_linearisation_is_the_profiles_one(files, geometry):
    """One linearisation: EN 15302 conicity at 3 mm, epsilon, sigma, r0, b0 and Kalker's
    coefficients at y = 0 from the table equal those of the geometry it came from."""
    from ridesim.contact.linearise import linearise_geometry

    ref = linearise_geometry(geometry, 3e-3, Q0)
    for fmt, rel in (("csv", 1e-9), ("rsgeo", 1e-8)):
        lin = linearise_table(read_contact_table(files[fmt]), 3e-3, Q0)
        for k in ("conicity", "rolling_radius", "semi_contact_distance", "contact_angle_parameter",
                  "roll_coefficient"):
            assert getattr(lin, k) == pytest.approx(getattr(ref, k), rel=rel, abs=1e-12), (fmt, k)
        for k in ("f11", "f22"):   # RSGEO: under wheel_load / cos(gamma), scaled back to Q0
            assert lin.creep["mean"][k] == pytest.approx(ref.creep["mean"][k], rel=2e-4), (fmt, k)


def test_a_non_uniform_grid_is_resampled(tmp_path, geometry):
    from ridesim.contact.geometry import ContactGeometry

    keep = np.r_[0:100:2, 100:241]   # every other shift below -2 mm
    g = ContactGeometry(y=geometry.y[keep], roll=geometry.roll[keep], height=geometry.height[keep],
                        left={k: v[keep] for k, v in geometry.left.items()},
                        right={k: v[keep] for k, v in geometry.right.items()}, wheelset=geometry.wheelset)
    write_rsgeo(g, Q0, tmp_path / "r.dat")
    t = read_contact_table(tmp_path / "r.dat")
    assert t.resampled and np.allclose(np.diff(t.geometry.y), 1e-4)
    assert t.geometry.y[0] == pytest.approx(-0.012) and t.geometry.y[-1] == pytest.approx(0.012)


def test_resolve_contact_and_vehicle_file_key(files, tmp_path):
    v = load_vehicle("manchester-benchmark")
    ct = resolve_contact(v, table=files["rsgeo"])
    assert ct.source.startswith(f"contact table {files['rsgeo']} (rsgeo, sha256 ")
    assert ct.f11 == v.lateral.contact.f11   # the file's f11 / f22 set the level
    # the vehicle-file key, relative to the vehicle file
    (tmp_path / "tables").mkdir()
    (tmp_path / "tables" / "t.csv").write_bytes(Path(files["csv"]).read_bytes())
    path = tmp_path / "v.toml"
    path.write_text('base = "manchester-benchmark"\nreplace = ["lateral.contact"]\n'
                    '[lateral.contact]\ntable = "tables/t.csv"\n', encoding="utf-8")
    veh = load_vehicle(str(path))
    assert veh.lateral.contact_table[1] == read_contact_table(files["csv"]).sha256
    assert veh.lateral.contact.conicity == pytest.approx(
        linearise_table(read_contact_table(files["csv"]), 3e-3, 1.0).conicity)


def test_the_table_hash_is_part_of_the_run_and_old_keys_stay(files, tmp_path):
    base = RunSpec(direction="lateral")
    assert base.key() == RunSpec(direction="lateral", contact=()).key()
    ident = table_identity(files["csv"])
    a = RunSpec(direction="lateral", contact=ident)
    other = tmp_path / "t2.csv"
    text = Path(files["csv"]).read_text().replace("# ridesim:", "# note: edited\n# ridesim:")
    other.write_text(text, encoding="utf-8")
    b = RunSpec(direction="lateral", contact=(("table", ident[0][1]),
                                              ("table_sha256", read_contact_table(other).sha256)))
    assert a.key() != b.key() != base.key()
    # a table that changed after the run was defined is refused when the run is computed
    with pytest.raises(InputError, match="content changed"):
        resolve_contact(load_vehicle("manchester-benchmark"), table=str(other),
                        table_sha256=ident[1][1])


def test_stability_on_a_table_equals_the_profiles(tmp_path, capsys):
    """`ridesim contact --out` on its default shifts (linearise's grid) then `stability
    --contact-table`: the same linear contact and critical speed as the profiles."""
    setup = ["--wheel", "S1002", "--rail", "60E1", "--inclination", "1:40", "--gauge", "1435",
             "--flange-back", "1360"]
    assert main(["contact", *setup, "--out", str(tmp_path / "t.csv")]) == 0
    capsys.readouterr()
    out = {}
    for name, extra in (("table", ["--contact-table", str(tmp_path / "t.csv")]), ("profiles", setup)):
        assert main(["stability", "--vehicle", "manchester-benchmark", "--speeds", "100:400:20",
                     "--json", *extra]) == 0
        out[name] = json.loads(capsys.readouterr().out)[0]
    a, b = out["table"]["contact"], out["profiles"]["contact"]
    for k in ("conicity", "rolling_radius", "semi_contact_distance", "contact_angle_parameter",
              "roll_coefficient", "f11", "f22"):
        assert a[k] == pytest.approx(b[k], rel=1e-9), k
    ca, cb = out["table"]["critical"][0], out["profiles"]["critical"][0]
    assert ca["critical_speed_kmh"] == pytest.approx(cb["critical_speed_kmh"], rel=1e-9)


def test_cli_refuses_a_table_with_profiles_or_a_conicity(files, capsys):
    for extra in (["--wheel", "S1002"], ["--gauge", "1435"], ["--flange-back", "1360"],
                  ["--conicity", "0.2"]):
        assert main(["stability", "--vehicle", "manchester-benchmark", "--contact-table",
                     files["csv"], *extra, "--speeds", "100,200"]) == 2
        err = capsys.readouterr().err
        assert "exclude each other" in err and "Traceback" not in err
    assert main(["stability", "--nonlinear", "--vehicle", "manchester-benchmark", "--contact-table",
                 files["csv"], "--conicity", "0.2"]) == 2
    assert "exclude each other" in capsys.readouterr().err


# hostile files: each one InputError naming the file and what is wrong, exit 2 at the CLI

def _rsgeo_lines(files):
    return Path(files["rsgeo"]).read_text().splitlines()


def _write(tmp_path, lines, name="bad.dat"):
    p = tmp_path / name
    p.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return str(p)


HOSTILE = {
    "missing": (lambda f, t: str(t / "nope.dat"), "cannot read contact table"),
    "not a table": (lambda f, t: _write(t, ["1 2 3", "4 5 6"]), "not a contact table"),
    "cut short row": (lambda f, t: _write(t, _rsgeo_lines(f)[:-1] + [_rsgeo_lines(f)[-1][:40]]),
                      "values, the header names 13"),
    "header without rows": (lambda f, t: _write(t, _rsgeo_lines(f)[:2]), "a header and no rows"),
    "hash without header": (lambda f, t: _write(t, ["#"]), "no header"),
    "few columns": (lambda f, t: _write(t, ["#", '"y" "N"', "0 1", "1 2"]), "at least 12 quoted"),
    "not a number": (lambda f, t: _write(t, _rsgeo_lines(f)[:5] + [_rsgeo_lines(f)[5].replace(
        _rsgeo_lines(f)[5].split()[3], "x1", 1)] + _rsgeo_lines(f)[6:]), "'x1' is not a number"),
    "nan": (lambda f, t: _write(t, _rsgeo_lines(f)[:5] + [_rsgeo_lines(f)[5].replace(
        _rsgeo_lines(f)[5].split()[6], "nan", 1)] + _rsgeo_lines(f)[6:]), "finite"),
    "radius zero": (lambda f, t: _write(t, _rsgeo_lines(f)[:5] + [" ".join(
        v if k != 6 else "0.0" for k, v in enumerate(_rsgeo_lines(f)[5].split()))]
        + _rsgeo_lines(f)[6:]), "rolling_radius = 0; it must be > 0"),
    "repeated shift": (lambda f, t: _write(t, _rsgeo_lines(f)[:6] + _rsgeo_lines(f)[5:]),
                       "strictly increasing"),
    "too narrow": (lambda f, t: _write(t, _rsgeo_lines(f)[:2] + _rsgeo_lines(f)[2 + 100:-100]),
                   "a run needs at least -3 to +3 mm"),
    "two tables": (lambda f, t: _write(t, _rsgeo_lines(f) + _rsgeo_lines(f)), "2 RSGEO tables"),
    "csv row cut short": (lambda f, t: _write(t, [ln if k != 12 else ",".join(
        ln.split(",")[:-1]) for k, ln in enumerate(Path(f["csv"]).read_text().splitlines())],
        "b0.csv"), "line 13 has 19 values, the header 20 columns"),
    "csv missing column": (lambda f, t: _write(t, [ln.replace("kappa_rail_left_1pm", "kappa_rail_lft")
                                                   for ln in Path(f["csv"]).read_text().splitlines()],
                                               "b.csv"), "column kappa_rail_left_1pm is missing"),
    "csv narrow": (lambda f, t: _write(t, [ln for ln in Path(f["csv"]).read_text().splitlines()
                                           if ln.startswith(("#", "y_mm")) or abs(float(ln.split(",")[0])) < 2.05],
                                       "c.csv"), "the shifts run from -2 to 2 mm"),
}


@pytest.mark.parametrize("case", list(HOSTILE))
def test_hostile_files_are_one_clear_error(files, tmp_path, case, capsys):
    make, words = HOSTILE[case]
    path = make(files, tmp_path)
    with pytest.raises(InputError, match=None) as exc:
        read_contact_table(path)
    assert words in str(exc.value) and os.path.basename(path) in str(exc.value), str(exc.value)
    out = tmp_path / "r.h5"
    assert main(["simulate", "--vehicle", "manchester-benchmark", "--direction", "lateral",
                 "--contact-table", path, "--speeds", "120", "--duration", "5", "--out",
                 str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0] and "Traceback" not in err[0]
    assert not out.exists()   # refused before anything is written


@settings(max_examples=25, deadline=None)
@given(st.lists(st.integers(-300, 300), min_size=2, max_size=40))
def test_any_shift_sequence_is_accepted_or_refused_clearly(tmp_path_factory, shifts):
    """Whatever shifts a file has: either a table on a uniform grid covering +-3 mm, or an
    InputError (never another exception)."""
    d = tmp_path_factory.mktemp("h")
    rows = [" ".join(f"{v:.10e}" for v in (s * 1e-4, 6e4, 0.02, 6e-3, 4e-3, 0.75 - s * 1e-5,
                                            0.46 + s * 1e-6, 4.0, 3.5, 1.3, -5e-5, 1e-4, 0.0))
            for s in shifts]
    p = d / "h.dat"
    p.write_text("#\n" + " ".join(f'"c{k}"' for k in range(13)) + "\n" + "\n".join(rows) + "\n")
    try:
        t = read_contact_table(p)
    except InputError as exc:
        assert str(p) in str(exc)
        return
    y = t.geometry.y
    assert y[0] <= -3e-3 + 1e-12 and y[-1] >= 3e-3 - 1e-12
    assert np.allclose(np.diff(y), y[1] - y[0]) and np.all(np.isfinite(t.geometry.roll))


@pytest.mark.slow
def test_nonlinear_stability_on_a_table_is_that_tables(tmp_path, capsys):
    """`stability --nonlinear --contact-table` on `ridesim contact --out`'s table of S1002 / 60E1
    1:40: the command's diagram is the one of the coach on that table (the API on the same file,
    to the bit), with the profiles' linearisation. Its fold is not the profiles' own: the CSV's
    0.05 mm steps against the profiles' default 0.1 mm (the fold converges at first order in the
    step: 160.6 against 170.0 km/h, docs/nonlinear-stability.md)."""
    from ridesim.nonlinear.bifurcation import bifurcation
    from ridesim.nonlinear.coach import nonlinear_contact

    setup = ["--wheel", "S1002", "--rail", "60E1", "--inclination", "1:40", "--gauge", "1435",
             "--flange-back", "1360"]
    table = str(tmp_path / "t.csv")
    assert main(["contact", *setup, "--out", table]) == 0
    capsys.readouterr()
    assert main(["stability", "--nonlinear", "--vehicle", "manchester-benchmark", "--speeds",
                 "160,200,240,320", "--json", "--contact-table", table]) == 0
    got = json.loads(capsys.readouterr().out)
    v = load_vehicle("manchester-benchmark")
    ref = bifurcation(v, [s / 3.6 for s in (160, 200, 240, 320)], *nonlinear_contact(v, table=table),
                      0.3).to_dict()
    assert got["contact_source"].startswith(f"contact table {table}")
    assert got["nonlinear_critical_speed_kmh"] == ref["nonlinear_critical_speed_kmh"]
    assert got["branches"]["large_disturbance_down"] == json.loads(json.dumps(
        ref["branches"]["large_disturbance_down"]))
    lin = resolve_contact(v, wheel="S1002", rail="60E1", inclination="1:40", gauge=1.435,
                          flange_back=1.36)
    assert got["equivalent_conicity"] == pytest.approx(lin.conicity, rel=1e-9)


def test_a_table_that_stops_before_the_flanges_is_refused_for_nonlinear_runs(tmp_path, capsys):
    """A table cut to +-4 mm covers the EN 15302 linearisation (linear runs take it) but not the
    motion of a nonlinear run, whose wheelsets would leave it at the first large cycle and count as
    hunting: one line naming its span, exit 2, before anything is run (found in review)."""
    setup = ["--wheel", "S1002", "--rail", "60E1", "--inclination", "1:40", "--gauge", "1435",
             "--flange-back", "1360"]
    full = tmp_path / "t.csv"
    assert main(["contact", *setup, "--out", str(full)]) == 0
    lines = full.read_text(encoding="utf-8").splitlines()
    body = [ln for ln in lines if not ln.startswith("#")]
    cut = [ln for ln in lines if ln.startswith("#")] + body[:1] + [
        r for r in body[1:] if abs(float(r.split(",")[0])) <= 4.0]
    (tmp_path / "pm4.csv").write_text("\n".join(cut) + "\n", encoding="utf-8")
    capsys.readouterr()
    assert main(["stability", "--vehicle", "manchester-benchmark", "--contact-table",
                 str(tmp_path / "pm4.csv"), "--speeds", "100:200:50"]) == 0
    capsys.readouterr()
    assert main(["stability", "--nonlinear", "--vehicle", "manchester-benchmark", "--contact-table",
                 str(tmp_path / "pm4.csv"), "--speeds", "100,200"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "(-4 to 4 mm) reach no flange contact" in err[0]


def test_the_vehicle_files_amplitude_reaches_the_nonlinear_twin(files, tmp_path):
    """`[lateral.contact] amplitude` beside `table`: the linear runs' conicity (EN 15302 at that
    amplitude) is the nonlinear coach's linear twin's too (it fell back to 3 mm: found in review)."""
    from ridesim.nonlinear.coach import nonlinear_contact

    path = tmp_path / "v.toml"
    path.write_text('base = "manchester-benchmark"\nreplace = ["lateral.contact"]\n'
                    f'[lateral.contact]\ntable = "{files["csv"]}"\namplitude = 0.002\n',
                    encoding="utf-8")
    v = load_vehicle(str(path))
    ct, _ = nonlinear_contact(v)
    assert ct.conicity == v.lateral.contact.conicity
    assert ct.conicity == pytest.approx(
        linearise_table(read_contact_table(files["csv"]), 2e-3, 1.0).conicity)

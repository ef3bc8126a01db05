"""``--flange-back MM`` on ``simulate`` and ``stability`` (issue 30, item 4): a broad-gauge preset
(lhb-tare states 1600 mm flange backs on 1676 mm gauge) run on standard gauge needs the standard
wheel gauge, and no option gave it before."""

import json

import pytest

from ridesim.cli import main

STANDARD = ["--wheel", "S1002", "--rail", "60E1", "--inclination", "1:40", "--gauge", "1435"]


def test_standard_gauge_on_a_broad_gauge_preset_is_refused_without_the_option(capsys):
    assert main(["stability", "--vehicle", "lhb-tare", *STANDARD, "--speeds", "100,200"]) == 2
    err = capsys.readouterr().err
    assert "flange_back = 1600 mm on a gauge of 1435 mm" in err and "--flange-back MM" in err
    # and a flange-back distance a few mm inside the gauge, which the old check let through into
    # nonsense (a 487 mm rolling radius, found in review), is refused too
    assert main(["stability", "--vehicle", "lhb-tare", *STANDARD, "--flange-back", "1420",
                 "--speeds", "100,200"]) == 2
    assert "must be 20-250 mm" in capsys.readouterr().err


def test_flange_back_mends_it_and_reaches_the_mounting(capsys):
    assert main(["stability", "--vehicle", "lhb-tare", *STANDARD, "--flange-back", "1360",
                 "--speeds", "100,200", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)[0]
    assert "flange backs 1360 mm" in d["contact"]["source"]
    # the benchmark set-up's conicity (docs/contact-geometry.md: 0.184 at 3 mm)
    assert d["contact"]["conicity"] == pytest.approx(0.184, abs=5e-4)


def test_flange_back_changes_the_geometry(capsys):
    out = []
    for fb in ("1360", "1358"):
        assert main(["stability", "--vehicle", "manchester-benchmark", *STANDARD, "--flange-back",
                     fb, "--speeds", "100,200", "--json"]) == 0
        out.append(json.loads(capsys.readouterr().out)[0]["contact"]["conicity"])
    assert out[0] != out[1]


@pytest.mark.parametrize("value", ["1.36", "13600", "nan"])
def test_flange_back_in_the_wrong_unit_is_one_line(capsys, value):
    assert main(["stability", "--vehicle", "lhb-tare", "--gauge", "1435", "--flange-back", value,
                 "--speeds", "100,200"]) == 2
    err = capsys.readouterr().err
    assert "--flange-back" in err and "in mm" in err and "Traceback" not in err


def test_simulate_passes_it_into_the_run(tmp_path, capsys):
    out = tmp_path / "r.h5"
    assert main(["simulate", "--vehicle", "lhb-tare", "--direction", "lateral", *STANDARD,
                 "--flange-back", "1360", "--speeds", "120", "--duration", "5", "--out", str(out),
                 "--store", "summary", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["rows"] and all(r["direction"] == "lateral" for r in d["rows"])

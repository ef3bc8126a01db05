"""Wiring of ``ridesim comfort``: files in, the same numbers as the API out, clear errors."""

import json

import h5py
import numpy as np
import pytest

from ridesim import comfort
from ridesim.cli import main


def _record(fs, duration, f=3.0, b=0.5):
    t = np.arange(int(round(duration * fs))) / fs
    rng = np.random.default_rng(7)
    return t, b * np.sin(2 * np.pi * f * t) + 0.05 * rng.standard_normal(t.size)


def _write_csv(path, columns):
    names = list(columns)
    rows = np.column_stack([columns[n] for n in names])
    with open(path, "w") as fh:
        fh.write(",".join(names) + "\n")
        for r in rows:
            fh.write(",".join(f"{v:.9g}" for v in r) + "\n")


def _run_json(argv, capsys):
    assert main(["comfort"] + argv + ["--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_csv_with_time_column_gives_the_api_values(tmp_path, capsys):
    t, az = _record(500.0, 20.0)
    path = tmp_path / "trial.csv"
    _write_csv(path, {"time": t, "az": az, "ay": 0.5 * az})
    out = _run_json([str(path), "--column", "az"], capsys)   # two signals: --column says which
    ref = comfort.sperling(np.loadtxt(path, delimiter=",", skiprows=1)[:, 1], 500.0)
    assert out["channel"] == "az" and out["fs"] == pytest.approx(500.0)
    np.testing.assert_allclose(out["sperling"]["values"], ref.values, rtol=1e-12)
    assert out["sperling"]["verdicts"]["max"]["rdso"] == comfort.rating(ref.max, "rdso")
    assert out["en12299"]["weighting"] == "Wb" and out["iso2631"]["weighting"] == "Wk"
    lat = _run_json([str(path), "--column", "ay", "--direction", "lateral"], capsys)
    assert lat["en12299"]["weighting"] == "Wd" and lat["sperling"]["direction"] == "lateral"


def test_units_are_converted(tmp_path, capsys):
    t, az = _record(500.0, 10.0)
    _write_csv(tmp_path / "si.csv", {"az": az})
    _write_csv(tmp_path / "g.csv", {"az": az / 9.80665})
    si = _run_json([str(tmp_path / "si.csv"), "--fs", "500"], capsys)
    g = _run_json([str(tmp_path / "g.csv"), "--fs", "500", "--units", "g"], capsys)
    assert g["sperling"]["max"] == pytest.approx(si["sperling"]["max"], rel=1e-6)


def test_hdf5_with_fs_attribute_and_mean_comfort(tmp_path, capsys):
    fs = 250.0
    _, a = _record(fs, 60.0)
    path = tmp_path / "run.h5"
    with h5py.File(path, "w") as h5:
        for name, scale in (("ax", 0.3), ("ay", 0.5), ("az", 1.0)):
            h5.create_dataset(f"car/{name}", data=scale * a).attrs["fs"] = fs
    out = _run_json([f"{path}:/car/az", "--xyz", "/car/ax", "/car/ay", "/car/az",
                     "--period", "30"], capsys)
    expect = comfort.en12299_mean_comfort(0.3 * a, 0.5 * a, a, fs, period=30.0)
    np.testing.assert_allclose(out["n_mv"]["values"], expect, rtol=1e-12)
    same = _run_json([str(path), "--dataset", "/car/az"], capsys)
    assert same["sperling"]["values"] == out["sperling"]["values"]


def test_text_output_and_low_rate(tmp_path, capsys):
    # At 100 Hz Sperling (band to 30 Hz) works, and so do EN 12299 / ISO 2631 (the record is
    # upsampled before weighting, issue 11); at 50 Hz neither can and they say why instead of
    # failing the whole command.
    _, az = _record(100.0, 12.0)
    _write_csv(tmp_path / "r.csv", {"az": az})
    assert main(["comfort", str(tmp_path / "r.csv"), "--fs", "100"]) == 0
    text = capsys.readouterr().out
    assert "Sperling Wz, vertical, spectral" in text and "RDSO:" in text
    assert "EN 12299 continuous comfort" in text and "ISO 2631-1 weighted rms" in text
    _, az = _record(50.0, 12.0)
    _write_csv(tmp_path / "r.csv", {"az": az})
    assert main(["comfort", str(tmp_path / "r.csv"), "--fs", "50", "--method", "all"]) == 2
    assert "fs must exceed 60" in capsys.readouterr().err


@pytest.mark.parametrize("content, argv, message", [
    ("az\n" + "0.1\n" * 100, ["--fs", "500"], "shorter than one block"),
    ("az\n" + "0.1\n" * 3000 + "nan\n", ["--fs", "500"], "NaN or infinite"),
    ("az\n" + "0.1\n" * 3000, [], "give the sampling rate with --fs"),
    ("t,az\n0,1\n0.002,1\n0.0052,1\n0.006,1\n", [], "uniform grid"),
    ("az\n" + "0.1\n" * 3000, ["--fs", "500", "--column", "ax"], "columns are: az"),
])
def test_bad_records_give_one_line_errors(tmp_path, capsys, content, argv, message):
    path = tmp_path / "bad.csv"
    path.write_text(content)
    assert main(["comfort", str(path)] + argv) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_the_parser_offers_exactly_the_sperling_methods():
    """`ridesim comfort --method` lists the methods without importing them (fast --help)."""
    from ridesim._cli.comfort import METHOD_NAMES
    from ridesim.comfort import SPERLING_METHODS

    assert METHOD_NAMES == tuple(SPERLING_METHODS)

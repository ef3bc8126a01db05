"""Every ``--csv`` of every command writes plain numbers (issue 34, defect 2: the nonlinear
diagram's ``frequency_hz`` column held ``np.float64(1.19...)``, NumPy 2's repr, in 25 of 37 rows).

A cell is a number Python's ``float`` reads (``nan`` included), an empty cell (None), ``True`` /
``False`` (the bool columns), or the text of a column that holds text (named below per command);
nested values are JSON."""

import csv
import json
import re
from pathlib import Path

import numpy as np
import pytest

from ridesim._cli._table import write_csv
from ridesim.cli import main

from results_fixture import TRIALS, make_results

#: Columns that hold text, per command (everything else is a number, empty or a bool).
TEXT = {"branch", "vehicle", "load", "contact_source", "start", "outcome", "table", "mode",
        "note", "label", "direction", "position", "method", "run", "seed_source", "source",
        "criteria", "verdict_simulated", "verdict_measured", "verdict",
        # sensitivity, and the uncertainty rows of stability --uncertainty
        "output", "unit", "parameter", "nominal_from", "undefined_reason", "censored_reason"}
#: Columns that hold JSON text (a list or dict in one cell).
JSON_COLUMNS = {"scanned_ms", "energy_shares", "eigenvalue"}
BOOLS = {"True", "False"}
#: A Python repr of a NumPy value (``np.float64(1.2)``, ``array([...])``) anywhere in a cell.
REPR = re.compile(r"\bnp\.\w+\(|\bnumpy\.|\barray\(")


def _csv_commands():
    """Every subcommand with a --csv option, from the parser itself (so a new one is not missed)."""
    from ridesim.cli import build_parser

    return sorted(name for name, p in build_parser().commands.items()
                  if any("--csv" in a.option_strings for a in p._actions))


def _check_cells(path: Path):
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    assert rows, path
    bad = []
    for i, row in enumerate(rows):
        for col, cell in row.items():
            if cell == "" or cell in BOOLS:
                continue
            if col in JSON_COLUMNS:
                json.loads(cell)
                assert not REPR.search(cell), (col, cell)
                continue
            try:
                float(cell)
            except ValueError:
                if col not in TEXT:
                    bad.append((i, col, cell))
            else:
                continue
            assert not REPR.search(cell), (col, cell)
    assert not bad, f"{path.name}: cells that are not plain numbers: {bad[:5]}"
    return rows


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    folder = tmp_path_factory.mktemp("csvcells")
    return make_results(folder / "r.h5", store="summary")


def test_every_command_with_csv_is_covered():
    # a new command with --csv gets a run in test_every_csv_cell_is_a_plain_number below
    assert _csv_commands() == ["compare", "conicity", "curve", "info", "modes", "sensitivity",
                               "stability"]


@pytest.mark.parametrize("argv", [
    ["stability", "--speeds", "100:300:50", "--conicity", "0.1,0.2"],
    ["stability", "--nonlinear", "--vehicle", "manchester-benchmark", "--speeds", "100,120",
     "--conicity", "0.1"],
    ["info", "RESULTS"],
    ["compare", "--runs", "RESULTS", "--trials", "TRIALS"],
    ["modes"],
    ["modes", "--direction", "lateral", "--speed", "160"],
    ["conicity", "--delta-r", "DELTA_R", "--amplitudes", "1,1.5,2,3"],
    ["curve", "--radius", "800", "--cant", "60", "--speeds", "80,100"],
    ["sensitivity", "--vehicle", "UNCERTAIN", "--speeds", "160", "--points", "centre",
     "--outputs", "ride,critical-speed", "--samples", "8", "--out", "STUDY"],
    ["stability", "--vehicle", "UNCERTAIN", "--speeds", "100:300:50", "--conicity", "0.1",
     "--uncertainty", "8"],
], ids=["stability", "stability-nonlinear", "info", "compare", "modes", "modes-lateral", "conicity",
        "curve", "sensitivity", "stability-uncertainty"])
def test_every_csv_cell_is_a_plain_number(argv, results, tmp_path, capsys):
    trials = tmp_path / "t.csv"
    trials.write_text(TRIALS)
    # EN 15302's case E4 (a flat Delta r at 1.0-1.7 mm: the rows with a note) as y_mm, delta_r_mm
    dr = np.loadtxt(Path(__file__).resolve().parent / "data" / "en15302" / "dr_E4.txt")
    delta_r = tmp_path / "e4.csv"
    np.savetxt(delta_r, np.column_stack([np.linspace(-7.1, 7.1, dr.size), dr]), delimiter=",")
    uncertain = tmp_path / "uncertain.toml"   # lhb-tare with two of its numbers uncertain
    uncertain.write_text('base = "lhb-tare"\n[uncertain]\n'
                         '"lateral.contact.conicity" = { uniform = [0.05, 0.25], source = "assumed" }\n'
                         '"lateral.secondary.yaw_damping" = { percent = 30, source = "assumed" }\n')
    names = {"RESULTS": results, "TRIALS": trials, "DELTA_R": delta_r, "UNCERTAIN": uncertain,
             "STUDY": tmp_path / "s.h5"}
    argv = [str(names[a]) if a in names else a for a in argv]
    out = tmp_path / "out.csv"
    assert main([*argv, "--csv", str(out)]) == 0
    capsys.readouterr()
    _check_cells(out)


def test_numpy_scalars_are_written_as_plain_numbers(tmp_path):
    """The writer itself: NumPy 2's repr of a float64 is ``np.float64(1.19...)``; every NumPy
    scalar, array and nested value is written as the Python number it holds, every digit kept."""
    out = tmp_path / "np.csv"
    rows = [{"frequency_hz": np.float64(1.1916358024691358), "n": np.int64(3),
             "f32": np.float32(0.5), "ok": np.bool_(True), "none": None, "nan": np.float64("nan"),
             "list": np.array([1.5, 2.0]), "nested": {"a": np.float64(0.25), "b": [np.int32(2)]}}]
    write_csv(out, rows)
    with open(out, newline="", encoding="utf-8") as f:
        got = list(csv.DictReader(f))[0]
    assert got == {"frequency_hz": "1.1916358024691358", "n": "3", "f32": "0.5", "ok": "True",
                   "none": "", "nan": "nan", "list": "[1.5, 2.0]",
                   "nested": '{"a": 0.25, "b": [2]}'}
    assert float(got["frequency_hz"]) == 1.1916358024691358

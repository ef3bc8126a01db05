"""``--uncertainty N`` of ``ridesim simulate`` and ``ridesim stability``, ``ridesim sensitivity``
through the command line (its outputs, its resume, hostile input) and the sensitivity section of
``ridesim report`` (issue 33; docs/uncertainty.md)."""

import base64
import csv
import json
import shutil

import html5lib
import numpy as np
import pytest

from ridesim.cli import main

pytest.importorskip("SALib")

NS = "{http://www.w3.org/1999/xhtml}"
#: The LHB tare coach with its conicity and secondary yaw damping uncertain (the file's own
#: values, 0.1 and 2.5e5 N s/m, inside both ranges).
VEHICLE = '''base = "lhb-tare"

[uncertain]
"lateral.contact.conicity" = { uniform = [0.05, 0.25], source = "assumed" }
"lateral.secondary.yaw_damping" = { uniform = [1e5, 4e5], source = "assumed" }
'''
SMALL = ["--speeds", "160", "--duration", "10", "--direction", "lateral", "--points", "centre"]
STUDY = ["--speeds", "160", "--points", "centre", "--samples", "8"]
CENTRE = "Wz lateral FD tare 160 km/h centre"


def _vehicle(folder, text=VEHICLE, name="v.toml"):
    path = folder / name
    path.write_text(text)
    return str(path)


def _listing(folder) -> dict:
    """Every file under ``folder`` with its size and modification time."""
    return {str(p.relative_to(folder)): (p.stat().st_size, p.stat().st_mtime_ns)
            for p in sorted(folder.rglob("*"))}


def _refused(capsys, folder, argv, *words):
    """``argv`` exits 2 with one line on stderr holding each of ``words``, no traceback, and
    leaves ``folder`` as it was."""
    before = _listing(folder)
    capsys.readouterr()
    assert main(argv) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    assert "Traceback" not in captured.err and all(w in lines[0] for w in words), lines[0]
    assert captured.out == ""
    assert _listing(folder) == before


def _direct(vehicle, kinds, samples, **outputs):
    """The study --uncertainty runs, run here through the API (the same outputs, seed 1)."""
    from ridesim.sensitivity import Study, VehicleOutputs, outputs_of, run_study
    from ridesim.vehicle.uncertain import uncertain_of

    model = VehicleOutputs(vehicle, outputs_of(kinds, **outputs))
    study = Study(model, uncertain_of(vehicle), method="uncertainty", samples=samples, seed=1)
    return model, run_study(study).to_dict()


# -- simulate --uncertainty -----------------------------------------------------------------------

def test_simulate_prints_the_spread_of_its_fd_ride_index_and_puts_it_in_the_json(tmp_path, capsys):
    vehicle = _vehicle(tmp_path)
    out = str(tmp_path / "r.h5")
    assert main(["simulate", "--vehicle", vehicle, *SMALL, "--uncertainty", "8", "--out", out]) == 0
    captured = capsys.readouterr()
    text = captured.out
    head = "uncertainty over the [uncertain] table (8 samples)"
    assert head in text and text.index(head) > text.index("verdict (RDSO)")   # after the table
    assert "--uncertainty 8: 8 samples of 1 outputs over 2 parameters" in captured.err
    line = next(x for x in text.splitlines() if x.strip().startswith(CENTRE))
    assert main(["simulate", "--vehicle", vehicle, *SMALL, "--uncertainty", "8", "--out", out,
                 "--overwrite", "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    u = got["uncertainty"]
    assert (u["method"], u["samples"], u["rows"], u["vehicle"]) == ("uncertainty", 8, 8, vehicle)
    assert [p["key"] for p in u["parameters"]] == ["lateral.contact.conicity",
                                                  "lateral.secondary.yaw_damping"]
    (o,) = u["outputs"]
    fd = got["rows"][0]["ride_index_fd"]
    assert o["output"] == CENTRE and o["nominal"] == fd and o["nominal_from"] == "command"
    q = o["distribution"]["quantiles"]
    # the nominal's conicity (0.1) and damping lie inside the ranges: so does its ride index
    assert q["0.025"] <= o["nominal"] <= q["0.975"]
    assert 0.02 < q["0.975"] - q["0.025"] < 2.0
    nominal, median, lo, hi = (float(x) for x in line.split()[-4:])
    assert (nominal, median, lo, hi) == tuple(round(v, 3) for v in (fd, q["0.5"], q["0.025"],
                                                                     q["0.975"]))
    # the samples are the study the API runs with the command's outputs, and the command's Wz FD
    # is the evaluator's at the file's values
    model, direct = _direct(vehicle, ("ride",), 8, speeds=(160.0,), points=("centre",))
    assert direct["outputs"][0]["distribution"] == o["distribution"]
    assert model.evaluate([{}])[0][0, 0] == pytest.approx(fd, rel=1e-12)


def test_simulate_with_nonlinear_contact_says_the_interval_is_the_linear_coachs(tmp_path, capsys):
    vehicle = _vehicle(tmp_path)
    assert main(["simulate", "--vehicle", vehicle, *SMALL, "--contact", "nonlinear",
                 "--uncertainty", "8", "--out", str(tmp_path / "r.h5"), "--json"]) == 0
    u = json.loads(capsys.readouterr().out)["uncertainty"]
    assert any("linear coach's exact frequency-domain ride index" in n for n in u["notes"])
    (o,) = u["outputs"]
    # the nonlinear run has no FD value: the nominal is the linear coach's at the file's values
    assert o["nominal_from"] == "file"
    model, _ = _direct(vehicle, ("ride",), 8, speeds=(160.0,), points=("centre",))
    assert o["nominal"] == model.evaluate([{}])[0][0, 0]


@pytest.mark.parametrize("extra, words", [
    (["--uncertainty", "100"], "--uncertainty 100: give a power of 2 of at least 8"),
    (["--uncertainty", "4"], "--uncertainty 4: give a power of 2 of at least 8"),
    (["--uncertainty", "16", "--wheel", "S1002"], "--uncertainty with --wheel"),
    (["--uncertainty", "16", "--equipment", "rigid"], "vehicle file's own mounting"),
    (["--uncertainty", "16", "--radius", "1000", "--cant", "50"], "on straight track"),
])
def test_simulate_refuses_bad_uncertainty_options_before_the_file_is_touched(tmp_path, capsys,
                                                                              extra, words):
    vehicle = _vehicle(tmp_path)
    _refused(capsys, tmp_path, ["simulate", "--vehicle", vehicle, *SMALL,
                                "--out", str(tmp_path / "r.h5"), *extra], words)


def test_uncertainty_of_a_vehicle_without_an_uncertain_table_is_refused(tmp_path, capsys):
    argv = ["--vehicle", "lhb-tare", "--uncertainty", "8"]
    _refused(capsys, tmp_path, ["simulate", *argv, *SMALL, "--out", str(tmp_path / "r.h5")],
             "lhb-tare has no [uncertain] table")
    _refused(capsys, tmp_path, ["stability", *argv, "--csv", str(tmp_path / "s.csv")],
             "lhb-tare has no [uncertain] table")


# -- stability --uncertainty ----------------------------------------------------------------------

def test_stability_prints_the_spread_of_the_linear_critical_speed(tmp_path, capsys):
    vehicle = _vehicle(tmp_path)
    table = tmp_path / "s.csv"
    assert main(["stability", "--vehicle", vehicle, "--uncertainty", "8", "--csv", str(table)]) == 0
    text = capsys.readouterr().out
    assert "uncertainty over the [uncertain] table (8 samples)" in text
    assert text.index("uncertainty over") > text.index("Least-damped mode")
    assert main(["stability", "--vehicle", vehicle, "--uncertainty", "8", "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    (o,) = got["uncertainty"]["outputs"]
    # the nominal: the command's own critical speed at the file's conicity 0.1 (one of --conicity's)
    own = next(c for c in got["results"][0]["critical"] if c["conicity"] == 0.1)
    assert o["output"] == "critical speed tare [km/h]" and o["unit"] == "km/h"
    assert (o["nominal"], o["nominal_from"]) == (own["critical_speed_kmh"], "command")
    q = o["distribution"]["quantiles"]
    assert q["0.025"] <= o["nominal"] <= q["0.975"]
    _, direct = _direct(vehicle, ("critical-speed",), 8)
    assert direct["outputs"][0]["distribution"] == o["distribution"]
    with open(table, newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["table"] == "uncertainty"]
    assert len(rows) == 1 and rows[0]["output"] == o["output"]
    assert float(rows[0]["nominal"]) == o["nominal"] and float(rows[0]["q975"]) == q["0.975"]
    assert rows[0]["nominal_from"] == "command" and rows[0]["load"] == "tare"


def test_stability_takes_the_nominal_from_the_file_when_its_scan_misses_the_files_conicity(
        tmp_path, capsys):
    vehicle = _vehicle(tmp_path)
    assert main(["stability", "--vehicle", vehicle, "--uncertainty", "8", "--conicity", "0.3"]) == 0
    text = capsys.readouterr().out
    assert "*: the nominal is the output at the file's own values" in text
    assert "--conicity sets the command's own scan only" in text
    model, _ = _direct(vehicle, ("critical-speed",), 8)
    line = next(x for x in text.splitlines() if x.strip().startswith("critical speed tare"))
    assert line.split()[-4] == f"{model.evaluate([{}])[0][0, 0]:.1f}*"


@pytest.mark.parametrize("extra, words", [
    (["--uncertainty", "12"], "--uncertainty 12: give a power of 2"),
    (["--uncertainty", "8", "--wheel", "S1002"], "--uncertainty with --wheel"),
    (["--uncertainty", "8", "--nonlinear", "--conicity", "0.2"], "leave --conicity out"),
])
def test_stability_refuses_bad_uncertainty_options(tmp_path, capsys, extra, words):
    vehicle = _vehicle(tmp_path)
    _refused(capsys, tmp_path, ["stability", "--vehicle", vehicle, "--csv",
                                str(tmp_path / "s.csv"), *extra], words)


@pytest.mark.slow
def test_stability_nonlinear_gives_both_critical_speeds_spread(tmp_path, capsys):
    vehicle = _vehicle(tmp_path)
    table = tmp_path / "nl.csv"
    assert main(["stability", "--nonlinear", "--vehicle", vehicle, "--uncertainty", "8",
                 "--speeds", "200:440:40", "--json", "--csv", str(table)]) == 0
    captured = capsys.readouterr()
    assert "estimated" in captured.err and "--uncertainty 8" in captured.err
    got = json.loads(captured.out)
    linear, nonlinear = got["uncertainty"]["outputs"]
    assert nonlinear["kind"] == "nonlinear-critical-speed"
    assert nonlinear["nominal"] == got["nonlinear_critical_speed_kmh"]
    assert nonlinear["nominal_from"] == "command"
    assert linear["nominal"] == got["critical_speed_kmh"]
    for o in (linear, nonlinear):
        q = o["distribution"]["quantiles"]
        assert q["0.025"] <= o["nominal"] <= q["0.975"]
    with open(table, newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["branch"] == "uncertainty"]
    assert [r["output"] for r in rows] == [linear["output"], nonlinear["output"]]


@pytest.mark.slow
def test_simulate_uncertainty_on_dask_workers_equals_the_serial_one(tmp_path, capsys, monkeypatch):
    """The samples go to simulate's own executor (the sweep engine's run_tasks: the sweep's runs
    and the study's tasks alike), and give the serial values."""
    pytest.importorskip("distributed")
    import ridesim.run.sweep as sweep

    tasks = []
    real = sweep.run_tasks

    def counted(executor, fn, items, *a, **kw):
        tasks.append(fn.__name__)
        return real(executor, fn, items, *a, **kw)

    monkeypatch.setattr(sweep, "run_tasks", counted)
    vehicle = _vehicle(tmp_path)
    got = []
    for extra in ([], ["--workers", "2"]):
        assert main(["simulate", "--vehicle", vehicle, *SMALL, "--uncertainty", "8", "--json",
                     "--out", str(tmp_path / f"r{len(got)}.h5"), *extra]) == 0
        got.append(json.loads(capsys.readouterr().out)["uncertainty"])
        assert ("evaluate_task" in tasks) == bool(extra)
    assert got[0] == got[1]


# -- ridesim sensitivity through the command line -------------------------------------------------

def _with_uncertain(entry):
    return f'base = "lhb-tare"\n\n[uncertain]\n{entry}\n'


@pytest.mark.parametrize("entry, words", [
    ('"primary.bogus" = { uniform = [1, 2], source = "assumed" }', "primary.bogus"),
    ('"primary.stiffness" = { uniform = [1, 1], source = "assumed" }', "empty range"),
    ('"primary.stiffness" = { normal = [4e5, 2e5], source = "assumed" }', "below zero"),
])
def test_sensitivity_refuses_a_bad_uncertain_table(tmp_path, capsys, entry, words):
    vehicle = _vehicle(tmp_path, _with_uncertain(entry))
    _refused(capsys, tmp_path, ["sensitivity", "--vehicle", vehicle, *STUDY,
                                "--out", str(tmp_path / "s.h5")], words)


def test_sensitivity_refuses_bad_sample_counts(tmp_path, capsys):
    vehicle = _vehicle(tmp_path)
    _refused(capsys, tmp_path, ["sensitivity", "--vehicle", vehicle, "--speeds", "160",
                                "--samples", "100", "--out", str(tmp_path / "s.h5")],
             "samples 100: a Sobol' design needs a power of 2")
    four = _vehicle(tmp_path, VEHICLE + '"primary.stiffness" = { percent = 20, source = "assumed" }\n'
                    '"secondary.stiffness" = { percent = 20, source = "assumed" }\n', "v4.toml")
    _refused(capsys, tmp_path, ["sensitivity", "--vehicle", four, "--speeds", "160",
                                "--samples", "8388608", "--out", str(tmp_path / "s.h5")],
             "the study has 50,331,648 samples")


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """A tiny Sobol' study (N = 8, 2 parameters: 32 samples) through the command line."""
    folder = tmp_path_factory.mktemp("study")
    vehicle = _vehicle(folder)
    paths = {k: folder / f"s.{k}" for k in ("h5", "csv", "png")}
    argv = ["sensitivity", "--vehicle", vehicle, *STUDY, "--outputs", "ride,critical-speed",
            "--out", str(paths["h5"])]
    return dict(folder=folder, vehicle=vehicle, argv=argv, **paths)


def test_sensitivity_writes_json_csv_and_plot_and_a_resume_computes_nothing(study, tmp_path,
                                                                            capsys):
    from ridesim._cli.sensitivity import csv_rows

    out = tmp_path / "s.h5"
    argv = [*study["argv"][:-1], str(out)]
    assert main([*argv, "--json", "--csv", str(tmp_path / "s.csv"),
                 "--plot", str(tmp_path / "s.png")]) == 0
    first = json.loads(capsys.readouterr().out)
    assert (first["rows"], first["computed"]) == (32, 32)
    with open(tmp_path / "s.csv", newline="") as f:
        reader = csv.reader(f)
        header, body = next(reader), list(reader)
    expected = csv_rows(first)
    assert header == list(expected[0]) and len(body) == len(expected) == 2 * 2
    assert (tmp_path / "s.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main([*argv, "--resume", "--json"]) == 0
    captured = capsys.readouterr()
    again = json.loads(captured.out)
    assert "32/32 samples" in captured.err and again.pop("computed") == 0
    first.pop("computed")
    assert again == first


def test_sensitivity_resume_of_a_file_of_another_study_is_refused(tmp_path, capsys):
    vehicle = _vehicle(tmp_path)
    out = tmp_path / "s.h5"
    assert main(["sensitivity", "--vehicle", vehicle, *STUDY, "--out", str(out)]) == 0
    content = out.read_bytes()
    _refused(capsys, tmp_path, ["sensitivity", "--vehicle", vehicle, *STUDY, "--seed", "2",
                                "--out", str(out), "--resume"], "holds another study")
    assert out.read_bytes() == content


# -- the report's sensitivity section -------------------------------------------------------------

@pytest.fixture(scope="module")
def reported(study, tmp_path_factory):
    folder = tmp_path_factory.mktemp("report")
    assert main(study["argv"]) == 0
    results = folder / "r.h5"
    assert main(["simulate", "--speeds", "160", "--duration", "5", "--direction", "vertical",
                 "--points", "centre", "--store", "summary", "--out", str(results)]) == 0
    return dict(folder=folder, results=results, study=study["h5"])


def _cells(tr):
    return {td.get("data-key"): td for td in tr.iter(f"{NS}td") if td.get("data-key")}


def test_the_report_has_the_studys_section_with_its_parameters_and_figure(reported, capsys):
    from ridesim.store.study import read_study

    html = reported["folder"] / "report.html"
    assert main(["report", str(reported["results"]), "--criteria", "rdso",
                 "--sensitivity", str(reported["study"]), "--out", str(html)]) == 0
    tree = html5lib.parse(html.read_text(encoding="utf-8"), treebuilder="etree")
    assert any(h.text == "Sensitivity and uncertainty" for h in tree.iter(f"{NS}h2"))
    tables = {t.get("class"): t for t in tree.iter(f"{NS}table") if t.get("data-study")}
    params = [_cells(tr) for tr in tables["sensitivity-parameters"].iter(f"{NS}tr")][1:]
    assert [p["key"].text for p in params] == ["lateral.contact.conicity",
                                               "lateral.secondary.yaw_damping"]
    assert [p["given"].text for p in params] == ["uniform = [0.05, 0.25]",
                                                 "uniform = [100000, 400000]"]
    assert [float(p["nominal"].get("data-value")) for p in params] == [0.1, 2.5e5]
    assert [p["unit"].text for p in params] == ["-", "N s/m"]
    assert {p["source"].text for p in params} == {"assumed"}
    analysis = read_study(reported["study"])["analysis"]
    dist = [_cells(tr) for tr in tables["sensitivity-distribution"].iter(f"{NS}tr")][1:]
    for cells, o in zip(dist, analysis, strict=True):
        assert cells["output"].text == o["output"]
        assert float(cells["q975"].get("data-value")) == o["distribution"]["quantiles"]["0.975"]
        assert float(cells["mean"].get("data-value")) == o["distribution"]["mean"]
    indices = [t for t in tree.iter(f"{NS}table") if t.get("class") == "sensitivity-indices"]
    assert len(indices) == len(analysis) == 2
    for t, o in zip(indices, analysis):
        rows = [_cells(tr) for tr in t.iter(f"{NS}tr")][1:]
        assert [float(r["ST"].get("data-value")) for r in rows] == [i["ST"] for i in o["indices"]]
    img = next(i for f in tree.iter(f"{NS}figure") if f.get("id") == "fig-sensitivity-0"
               for i in f.iter(f"{NS}img"))
    src = img.get("src")
    assert src.startswith("data:image/png;base64,")
    assert base64.b64decode(src.split(",", 1)[1])[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_report_says_why_an_output_has_no_indices(reported, tmp_path, capsys):
    """A study whose ride index is undefined in some samples (above their critical speed)."""
    vehicle = _vehicle(tmp_path, VEHICLE.replace("[0.05, 0.25]", "[0.05, 0.6]"))
    path = tmp_path / "u.h5"
    assert main(["sensitivity", "--vehicle", vehicle, "--speeds", "250", "--points", "centre",
                 "--samples", "8", "--out", str(path)]) == 0
    html = tmp_path / "report.html"
    assert main(["report", str(reported["results"]), "--criteria", "rdso", "--sensitivity",
                 str(path), "--out", str(html)]) == 0
    tree = html5lib.parse(html.read_text(encoding="utf-8"), treebuilder="etree")
    (p,) = [p for p in tree.iter(f"{NS}p") if p.get("class") == "undefined"]
    assert "Indices undefined in" in p.text and "laterally unstable" in p.text
    assert not [t for t in tree.iter(f"{NS}table") if t.get("class") == "sensitivity-indices"]


def test_the_report_refuses_an_incomplete_study(reported, tmp_path, capsys):
    from ridesim.store.study import StudyFile, read_study

    whole = read_study(reported["study"])
    part = tmp_path / "part.h5"
    with StudyFile(part, whole["definition"], whole["key"], whole["rows"], whole["names"]) as f:
        rows = np.arange(8)
        f.write_task(rows, whole["unit"][rows], whole["values"][rows], whole["outputs"][rows],
                     whole["notes"][rows])
    shutil.copy(reported["results"], tmp_path / "r.h5")
    _refused(capsys, tmp_path, ["report", str(tmp_path / "r.h5"), "--criteria", "rdso",
                                "--sensitivity", str(part), "--out", str(tmp_path / "x.html")],
             "the study is incomplete (8 of 32 samples done)", "--resume")
    assert main(["info", str(part)]) == 0
    assert "incomplete: 8 of 32 samples done" in capsys.readouterr().out


def test_censored_samples_are_said_in_the_section_the_csv_and_the_report():
    """An analysis that marks samples censored (a critical speed taken at its scan's end) says
    so wherever the output is shown (the analysis of the main line does; the rows here are
    made by hand)."""
    from ridesim._cli import _uncertainty
    from ridesim.report.sensitivity import section

    q = {"0.025": 250.0, "0.05": 251.0, "0.25": 260.0, "0.5": 270.0, "0.75": 280.0,
         "0.95": 530.0, "0.975": 540.0}
    o = {"output": "critical speed tare [km/h]", "unit": "km/h", "samples": 8, "load": "tare",
         "distribution": {"mean": 300.0, "sd": 90.0, "min": 250.0, "max": 540.0, "quantiles": q},
         "indices": [], "censored": {"count": 2, "reason": "beyond the scan: taken at 540 km/h"},
         "nominal": 286.9, "nominal_from": "command"}
    p = {"key": "lateral.contact.conicity", "given": "uniform = [0.05, 0.25]", "unit": "-",
         "nominal": 0.1, "source": "assumed", "support": [0.05, 0.25]}
    u = {"samples": 8, "seed": 1, "parameters": [p], "outputs": [o], "notes": []}
    assert "2 of 8 samples censored (beyond the scan: taken at 540 km/h)" in _uncertainty.section(u)
    (row,) = _uncertainty.csv_rows(u, table="uncertainty")
    assert (row["censored"], row["censored_reason"]) == (2, o["censored"]["reason"])
    html = section([{"path": "s.h5", "vehicle": "v.toml", "method": "uncertainty", "samples": 8,
                     "rows": 8, "seed": 1, "parameters": [p], "outputs": [o],
                     "software_version": "0", "created_utc": "", "figure": "data:,"}])
    assert '<p class="censored">2 of 8 samples censored: beyond the scan' in html

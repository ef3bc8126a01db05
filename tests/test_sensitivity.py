"""Global sensitivity studies (ridesim.sensitivity, issue 33): the whole path (design, tasks,
sweep engine, study file, analysis) against closed-form indices, a parameter the output cannot
depend on, resuming, extending and running on Dask."""

import json
import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from ridesim.errors import InputError
from ridesim.sensitivity import (Analytic, Study, VehicleOutputs, ishigami_indices, linear_indices,
                                 outputs_of, run_study)
from ridesim.store.study import read_study
from ridesim.vehicle.uncertain import UncertainParameter

pytest.importorskip("SALib")


def _param(key, distribution, parameters, nominal=0.0):
    return UncertainParameter(key=key, distribution=distribution, parameters=tuple(parameters),
                              source="test", unit="-", nominal=nominal, given="test")


ISHIGAMI = tuple(_param(f"x{i}", "uniform", (-math.pi, math.pi)) for i in (1, 2, 3))


def _within(estimate, exact, conf):
    return abs(estimate - exact) <= conf


def test_ishigami_indices_lie_within_their_intervals(tmp_path):
    """Ishigami and Homma (1990); exact S1 = (0.314, 0.442, 0), ST = (0.558, 0.442, 0.244)
    (Saltelli et al. 2008), through run_study with a file, as a vehicle study runs."""
    study = Study(Analytic("ishigami", ("x1", "x2", "x3")), ISHIGAMI, samples=2048, seed=3)
    result = run_study(study, tmp_path / "ishigami.h5", grain=512)
    exact = ishigami_indices()
    rows = result.analysis[0]["indices"]
    for i, row in enumerate(rows):
        assert _within(row["S1"], exact["S1"][i], row["S1_conf"]), row
        assert _within(row["ST"], exact["ST"][i], row["ST_conf"]), row
        assert row["ST_conf"] < 0.08      # the intervals measure something (0.02-0.065 here)
    assert abs(exact["ST"][2] - 0.2437) < 1e-4 and abs(exact["S1"][0] - 0.3139) < 1e-4
    stored = read_study(tmp_path / "ishigami.h5")
    assert stored["done"].all() and stored["analysis"] == result.analysis


def test_a_linear_model_gives_its_variance_shares_for_every_distribution():
    """Y = sum c_i x_i: S_i = ST_i = c_i^2 Var x_i / sum (closed form), with uniform, truncated
    normal and truncated lognormal parameters (their variances from scipy.stats), and a zero
    coefficient whose indices are zero within their intervals."""
    params = (_param("a", "uniform", (1.0, 3.0)), _param("b", "normal", (10.0, 0.5)),
              _param("c", "lognormal", (2.0, 0.3)), _param("d", "uniform", (0.0, 5.0)))
    coefficients = (1.0, 2.0, 1.5, 0.0)
    study = Study(Analytic("linear", tuple(p.key for p in params), coefficients), params,
                  samples=2048, seed=5)
    result = run_study(study)
    exact = linear_indices(coefficients, params)
    for i, row in enumerate(result.analysis[0]["indices"]):
        assert _within(row["S1"], exact["S1"][i], row["S1_conf"]), (row, exact["S1"][i])
        assert _within(row["ST"], exact["ST"][i], row["ST_conf"]), (row, exact["ST"][i])
    zero = result.analysis[0]["indices"][3]
    assert zero["ST"] == 0.0 and abs(zero["S1"]) <= zero["S1_conf"]


def test_the_linear_models_exact_variance_is_the_samples():
    """The closed form's variances (distribution_variance) against the sampled outputs': the
    lognormal's truncated moments are right (a plain lognormal's would differ by 2e-3)."""
    from ridesim.sensitivity.analytic import distribution_variance

    p = _param("c", "lognormal", (2.0, 0.5))
    u = (np.arange(200_000) + 0.5) / 200_000
    assert distribution_variance(p) == pytest.approx(np.var(p.ppf(u)), rel=2e-4)
    n = _param("b", "normal", (10.0, 0.5))
    assert distribution_variance(n) == pytest.approx(np.var(n.ppf(u)), rel=2e-4)


def test_a_lateral_key_has_no_influence_on_a_vertical_ride_index():
    """The vertical model does not read lateral.contact.conicity: its total index is exactly 0
    and its first-order index within its interval of 0, while the primary stiffness's is not."""
    params = (_param("primary.stiffness", "uniform", (3e5, 6e5), 0.42375e6),
              _param("lateral.contact.conicity", "uniform", (0.05, 0.3), 0.1))
    model = VehicleOutputs("lhb-tare", outputs_of(("ride",), directions=("vertical",),
                                                  speeds=(160.0,), points=("centre",)))
    result = run_study(Study(model, params, samples=64, seed=2))
    primary, conicity = result.analysis[0]["indices"]
    assert conicity["ST"] == 0.0 and abs(conicity["S1"]) <= conicity["S1_conf"]
    assert primary["ST"] > 0.5 and primary["ST"] - primary["ST_conf"] > 0.0


def test_an_extended_study_computes_only_its_new_rows_and_equals_a_fresh_one(tmp_path):
    study = Study(Analytic("ishigami", ("x1", "x2", "x3")), ISHIGAMI, samples=64, seed=1)
    path = tmp_path / "s.h5"
    first = run_study(study, path)
    assert first.computed == 64 * 5
    bigger = run_study(study.extended(128), path, resume=True)
    assert bigger.computed == 64 * 5
    fresh = run_study(study.extended(128))
    assert np.array_equal(bigger.outputs, fresh.outputs)
    assert bigger.analysis == fresh.analysis
    again = run_study(study.extended(128), path, resume=True)
    assert again.computed == 0 and again.analysis == fresh.analysis


def test_a_file_of_another_study_is_refused_and_left_as_it_was(tmp_path):
    path = tmp_path / "s.h5"
    run_study(Study(Analytic("ishigami", ("x1", "x2", "x3")), ISHIGAMI, samples=16, seed=1), path)
    before = path.read_bytes()
    other = Study(Analytic("ishigami", ("x1", "x2", "x3")), ISHIGAMI, samples=16, seed=2)
    with pytest.raises(InputError, match="holds another study"):
        run_study(other, path, resume=True)
    with pytest.raises(InputError, match="exists"):
        run_study(other, path)
    assert path.read_bytes() == before


@pytest.mark.parametrize("kw, words", [
    (dict(samples=100), "power of 2"),
    (dict(samples=1), "whole number >= 2"),
    (dict(method="fast"), "choose sobol"),
    (dict(seed=-1), "seed"),
])
def test_a_bad_study_definition_is_refused(kw, words):
    with pytest.raises(InputError, match=words):
        Study(Analytic("ishigami", ("x1", "x2", "x3")), ISHIGAMI, **kw)


def test_a_study_too_large_for_the_machine_is_refused_on_its_estimate(tmp_path):
    from ridesim.sensitivity import check_size

    study = Study(Analytic("ishigami", ("x1", "x2", "x3")), ISHIGAMI, samples=1 << 16)
    with pytest.raises(InputError, match="arrays need about"):
        check_size(study, budget_bytes=1e6)
    huge = Study(Analytic("ishigami", ("x1", "x2", "x3")), ISHIGAMI, samples=1 << 22)
    with pytest.raises(InputError, match="at most 2,000,000 samples"):
        run_study(huge, tmp_path / "s.h5")
    assert not os.listdir(tmp_path)


def test_morris_screening_ranks_the_ishigami_parameters():
    """mu* of Ishigami: x2 and x1 dominate x3's first-order effect, but x3 interacts (sigma > 0)
    (Campolongo et al. 2007's reading of mu* and sigma)."""
    from ridesim.sensitivity import ranking

    study = Study(Analytic("ishigami", ("x1", "x2", "x3")), ISHIGAMI, method="morris", samples=100,
                  seed=4)
    result = run_study(study)
    row = result.analysis[0]
    assert ranking(row)[-1] == "x3"
    assert all(i["sigma"] > 0 for i in row["indices"])


def test_an_uncertainty_sample_gives_the_distribution_only():
    params = (_param("a", "uniform", (0.0, 1.0)),)
    result = run_study(Study(Analytic("linear", ("a",), (1.0,)), params, method="uncertainty",
                             samples=1024, seed=1))
    row = result.analysis[0]
    assert row["indices"] == []
    assert row["distribution"]["quantiles"]["0.5"] == pytest.approx(0.5, abs=2e-3)
    assert row["distribution"]["quantiles"]["0.975"] == pytest.approx(0.975, abs=2e-3)


@pytest.mark.slow
def test_a_study_on_dask_workers_equals_the_serial_one():
    distributed = pytest.importorskip("distributed")
    from ridesim.run.cluster import local_cluster

    params = (_param("lateral.contact.conicity", "uniform", (0.05, 0.2), 0.1),
              _param("lateral.secondary.yaw_damping", "uniform", (1e5, 4e5), 2.5e5))
    model = VehicleOutputs("lhb-tare", outputs_of(("ride", "critical-speed"), speeds=(160.0,),
                                                  points=("centre",)))
    study = Study(model, params, samples=8, seed=1)
    serial = run_study(study, grain=3)
    with local_cluster(2) as cluster, distributed.Client(cluster) as client:
        dask = run_study(study, executor=client.get_executor(), grain=3)
    assert np.array_equal(serial.outputs, dask.outputs)
    assert serial.analysis == dask.analysis


_KILLED = """
import sys
from ridesim.sensitivity import Study, VehicleOutputs, outputs_of, run_study
from ridesim.vehicle.uncertain import UncertainParameter as P
params = (P("lateral.contact.conicity", "uniform", (0.05, 0.2), "t", "-", 0.1, "t"),
          P("lateral.secondary.yaw_damping", "uniform", (1e5, 4e5), "t", "N s/m", 2.5e5, "t"),
          P("lateral.contact.f11", "uniform", (8e6, 1.2e7), "t", "N", 1.02e7, "t"))
model = VehicleOutputs("lhb-tare", outputs_of(("ride", "critical-speed"), speeds=(120.0, 160.0),
                                              points=("centre",)))
run_study(Study(model, params, samples=16, seed=7), sys.argv[1], resume=True, grain=4)
"""


@pytest.mark.slow
def test_a_study_killed_and_resumed_gives_the_same_indices_bit_for_bit(tmp_path):
    path = tmp_path / "killed.h5"
    script = tmp_path / "study.py"
    script.write_text(_KILLED)
    proc = subprocess.Popen([sys.executable, str(script), str(path)])
    deadline = time.time() + 120
    while time.time() < deadline:   # kill -9 once some tasks landed, before the end
        if path.exists():
            try:
                if 0 < read_study(path)["done"].sum() < 80:
                    break
            except InputError:
                pass
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    kept = read_study(path)
    assert 0 < kept["done"].sum() < kept["rows"] and kept["analysis"] is None
    subprocess.run([sys.executable, str(script), str(path)], check=True)
    resumed = read_study(path)
    fresh = tmp_path / "fresh.h5"
    subprocess.run([sys.executable, str(script), str(fresh)], check=True)
    whole = read_study(fresh)
    assert resumed["done"].all()
    assert np.array_equal(resumed["outputs"], whole["outputs"])
    assert json.dumps(resumed["analysis"]) == json.dumps(whole["analysis"])


@pytest.mark.slow
def test_target_width_extends_the_design_until_the_intervals_are_narrow(tmp_path, capsys):
    """--target-width doubles N (keeping the rows computed) until every total index's interval
    is within it: the interval at the final N is, the one at the first was not."""
    from ridesim.cli import main

    vehicle = tmp_path / "v.toml"
    vehicle.write_text('base = "lhb-tare"\n[uncertain]\n'
                       '"primary.stiffness" = { percent = 20, source = "assumed" }\n'
                       '"secondary.damping" = { percent = 30, source = "assumed" }\n')
    argv = ["sensitivity", "--vehicle", str(vehicle), "--direction", "vertical", "--speeds",
            "160", "--points", "centre", "--samples", "8", "--out", str(tmp_path / "s.h5"),
            "--json"]
    assert main(argv + ["--target-width", "0.15"]) == 0
    cap = capsys.readouterr()
    out = json.loads(cap.out)
    widest = max(i["ST_conf"] for i in out["outputs"][0]["indices"])
    assert 8 < out["samples"] <= 256 and widest <= 0.15
    assert "extending to N =" in cap.err
    assert main(argv + ["--overwrite"]) == 0          # N = 8 alone: wider than the target
    first = json.loads(capsys.readouterr().out)
    assert max(i["ST_conf"] for i in first["outputs"][0]["indices"]) > 0.15


def test_censored_rows_keep_their_indices_and_undefined_rows_have_none():
    """A value at its scan's end (note 2 or 4) is counted as censored and the output analysed; a
    NaN (note 1) leaves the output without indices, with its count and reason."""
    from ridesim.sensitivity import analyse

    class Twice(Analytic):    # the Ishigami output twice, to be noted in two ways
        names = ("a", "b")

        def units(self):
            return ("-", "-")

    study = Study(Twice("ishigami", ("x1", "x2", "x3")), ISHIGAMI, samples=64, seed=1)
    y = run_study(Study(Analytic("ishigami", ("x1", "x2", "x3")), ISHIGAMI, samples=64)).outputs
    Y = np.column_stack([y[:, 0], y[:, 0]])
    notes = np.zeros(Y.shape, dtype=np.int8)
    notes[:5, 0] = 2
    Y[:3, 1], notes[:3, 1] = np.nan, 1
    rows = analyse(study, Y, notes)
    assert rows[0]["censored"]["count"] == 5 and "top" in rows[0]["censored"]["reason"]
    assert len(rows[0]["indices"]) == 3 and "undefined" not in rows[0]
    assert rows[1]["undefined"]["count"] == 3 and rows[1]["indices"] == []
    assert "unstable" in rows[1]["undefined"]["reason"]

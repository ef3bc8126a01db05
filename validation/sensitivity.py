"""Which assumed lateral parameters decide lhb-tare's lateral ride and stability (validation row
30, issue 33): global sensitivity over the twelve assumed numbers of
validation/sensitivity/lhb-tare-uncertain.toml (their ranges and reasons are in that file).

Run:  python3 validation/sensitivity.py [--workers 2] [--quick]

1. Sobol' (first-order and total indices, 95 % bootstrap intervals, SALib through ridesim's study
   engine): the exact frequency-domain lateral ride index at the three points at 110-180 km/h
   (ORE B176 high, 1-100 m) and the linear critical speed, tare; N = 256 base samples, N (d + 2)
   = 3584 samples (``--quick``: N = 32).
2. Morris screening (r = 12 trajectories, r (d + 1) = 168 samples; ``--quick``: 4) of the
   nonlinear critical speed (the fold of the down-branch by continuation, the file's equivalent
   cone at its sampled conicity, friction 0.3): seconds a sample, too costly for Sobol' here.
3. The parameters a trial should measure first: ranked by their largest total index over the
   ride outputs and the linear critical speed, and by mu* of the nonlinear critical speed.

Writes validation/figures/sensitivity.png, sensitivity_nonlinear.png and sensitivity.json; the
study files go to a temporary folder (``--keep DIR`` keeps them).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from ridesim.plotting import plot_sensitivity  # noqa: E402
from ridesim.run.cluster import executor  # noqa: E402
from ridesim.sensitivity import Study, VehicleOutputs, outputs_of, ranking, run_study  # noqa: E402
from ridesim.vehicle.uncertain import uncertain_of  # noqa: E402

VEHICLE = str(HERE / "sensitivity" / "lhb-tare-uncertain.toml")
SPEEDS = tuple(float(v) for v in range(110, 181, 10))
POINTS = ("front-bogie", "centre", "rear-bogie")


def table(out: dict, title: str):
    print(f"\n{title}: {out['method']}, {out['rows']} samples (N or r = {out['samples']}), "
          f"95 % bootstrap intervals")
    for o in out["outputs"]:
        d = o.get("distribution", {})
        q = d.get("quantiles", {})
        head = (f"{o['output']}: mean {d['mean']:.4g}, 95 % of samples {q['0.025']:.4g}-"
                f"{q['0.975']:.4g}" if d else o["output"])
        if o.get("censored"):
            head += f" (censored in {o['censored']['count']}: {o['censored']['reason']})"
        if o.get("undefined"):
            print(f"{head}; no indices: {o['undefined']['count']} undefined ({o['undefined']['reason']})")
            continue
        by = {i["parameter"]: i for i in o["indices"]}
        top = ranking(o)[:3]
        if out["method"] == "sobol":
            cells = ", ".join(f"{k.split('.', 1)[1]} ST {by[k]['ST']:.2f}+-{by[k]['ST_conf']:.2f}"
                              for k in top)
        else:
            cells = ", ".join(f"{k.split('.', 1)[1]} mu* {by[k]['mu_star']:.3g}+-"
                              f"{by[k]['mu_star_conf']:.2g} sigma {by[k]['sigma']:.3g}" for k in top)
        print(f"{head}; {cells}")


def largest_totals(out: dict) -> list:
    """(parameter, largest ST, its interval, the output where it is largest), most first."""
    best = {}
    for o in out["outputs"]:
        for i in o["indices"]:
            if "ST" in i and i["ST"] > best.get(i["parameter"], (-1,))[0]:
                best[i["parameter"]] = (i["ST"], i["ST_conf"], o["output"])
    return sorted(((k, *v) for k, v in best.items()), key=lambda r: -r[1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--workers", type=int, default=None, help="Dask workers on this machine")
    ap.add_argument("--quick", action="store_true", help="N = 32, r = 4 (a check of the path)")
    ap.add_argument("--keep", metavar="DIR", help="keep the study files in DIR")
    args = ap.parse_args()
    params = uncertain_of(VEHICLE)
    folder = Path(args.keep) if args.keep else Path(tempfile.mkdtemp())
    folder.mkdir(parents=True, exist_ok=True)
    ride = VehicleOutputs(VEHICLE, outputs_of(("ride", "critical-speed"), directions=("lateral",),
                                              speeds=SPEEDS, points=POINTS))
    sobol = Study(ride, params, method="sobol", samples=32 if args.quick else 256, seed=1)
    nonlinear = Study(VehicleOutputs(VEHICLE, outputs_of(("nonlinear-critical-speed",))), params,
                      method="morris", samples=4 if args.quick else 12, seed=1)
    results, seconds = {}, {}
    with executor(args.workers) as ex:
        for name, study in (("sobol", sobol), ("morris", nonlinear)):
            t0 = time.perf_counter()
            r = run_study(study, folder / f"{name}.h5", executor=ex, resume=True)
            seconds[name] = time.perf_counter() - t0
            results[name] = r
            print(f"{name}: {study.rows} samples, {r.computed} computed in {seconds[name]:.0f} s "
                  f"({'%d workers' % args.workers if args.workers else 'serial'})")
    out = {k: r.to_dict() for k, r in results.items()}
    table(out["sobol"], "lateral ride index (FD) and linear critical speed")
    table(out["morris"], "nonlinear critical speed")
    print("\nlargest total index of each parameter over the ride outputs and the linear critical speed:")
    for key, st, conf, where in largest_totals(out["sobol"]):
        print(f"  {key:<46} ST {st:.3f} +-{conf:.3f}  ({where})")
    print("nonlinear critical speed, Morris mu* [km/h] (sigma: interactions / nonlinearity):")
    for i in sorted(out["morris"]["outputs"][0]["indices"], key=lambda i: -i.get("mu_star", 0)):
        if "mu_star" in i:
            print(f"  {i['parameter']:<46} mu* {i['mu_star']:7.1f} +-{i['mu_star_conf']:5.1f}  "
                  f"sigma {i['sigma']:7.1f}")
    figures = HERE / "figures"
    if not args.quick:
        plot_sensitivity(out["sobol"], results["sobol"].outputs, path=figures / "sensitivity.png")
        plot_sensitivity(out["morris"], results["morris"].outputs,
                         path=figures / "sensitivity_nonlinear.png")
        (figures / "sensitivity.json").write_text(json.dumps(
            {"vehicle": "validation/sensitivity/lhb-tare-uncertain.toml", "seconds": seconds,
             "workers": args.workers, **out}, indent=1, default=str))
        print(f"wrote {figures / 'sensitivity.png'}, sensitivity_nonlinear.png, sensitivity.json")
    if args.keep:
        print(f"study files in {folder}")


if __name__ == "__main__":
    main()

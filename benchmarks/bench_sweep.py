"""The RDSO trial matrix as a sweep: stage costs, kernel share, file writing, scaling.

Run from the repository root:  python3 benchmarks/bench_sweep.py [--quick] [--skip-cli]

The matrix: lhb-tare, tare and loaded, 8 speeds (110-180 km/h) x 10 seeds, ORE B176 high over
1-100 m, 5 s settling + 60 s, dt = 1 ms, three points: 160 runs, 10.4 million run-steps
(``--quick``: 2 seeds, 32 runs). Every figure below comes from this one invocation:

1. API, no file (``run_sweep(..., keep=False)``), serial, on both cores (the compiled kernel's
   threads) and on one core (a child process pinned to CPU 0): the seconds of each stage of
   :class:`ridesim.run.sweep.SweepTimes`, the kernel's share, the non-kernel time against the kernel's,
   run-steps per second.
2. API on a Dask ``LocalCluster`` of 1 and 2 worker processes (one thread each), without the time
   histories: wall time of the sweep (the cluster's start-up is given apart); bench_dask.py has
   the repeated study figures.
3. ``ridesim simulate ... --timings`` with a file, at each store level, with gzip, and with
   ``--workers 2``: compute, write, wall, file size.
4. The frequency-domain ride index of one design at one speed, without and with the cache.

Nothing is asserted; the machine is shared, so read the ratios (measured in the same run) rather
than the absolute times, and see the load average printed at the start.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

SPEEDS = tuple(range(110, 181, 10))
#: This process's environment as it started: a Dask nanny writes its workers' pre-spawn environment
#: (glibc's MALLOC_TRIM_THRESHOLD_, ...) into the environment of the process that starts a
#: cluster, and the commands run after the cluster figures must not inherit it.
START_ENV = dict(os.environ)


def specs(seeds):
    from ridesim.run import sweep_specs

    return sweep_specs(loads=("tare", "loaded"), speeds=SPEEDS, seeds=range(1, seeds + 1))


def api(seeds, executor=None, warm=True, histories=True) -> dict:
    """One sweep through the API (no file): wall time and stage times. ``histories=False`` as a
    study or ``--store summary`` runs it: only the ride indices come back (from a worker too)."""
    from ridesim.run.sweep import SweepTimes, run_sweep

    runs = specs(seeds)
    if warm:
        run_sweep(runs[:2], keep=False, executor=executor, histories=histories)   # compile / load
    times = SweepTimes()
    t0 = time.perf_counter()
    run_sweep(runs, keep=False, executor=executor, times=times, histories=histories)
    return dict(wall=time.perf_counter() - t0, seconds=times.seconds, runs=times.runs,
                run_steps=times.run_steps)


def child_one_core(seeds) -> dict:
    """The serial API sweep in a child process restricted to CPU 0."""
    code = ("import json, os, sys; os.sched_setaffinity(0, {0}); sys.path.insert(0, %r); "
            "sys.argv = ['bench']; import benchmarks.bench_sweep as b; "
            "print(json.dumps(b.api(%d)))" % (str(ROOT), seeds))
    env = dict(START_ENV, NUMBA_NUM_THREADS="1", OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True, cwd=ROOT)
    return json.loads(out.stdout.strip().splitlines()[-1])


def dask(seeds, workers) -> dict:
    """The sweep on a LocalCluster, without the histories (nothing here uses them; with them the
    workers would send 1.15 GB to this process: benchmarks/bench_dask.py measures both)."""
    import distributed

    from ridesim.run.cluster import local_cluster

    t0 = time.perf_counter()
    with local_cluster(workers) as cluster, distributed.Client(cluster) as client:
        start = time.perf_counter() - t0
        from ridesim.run.sweep import run_sweep

        client.run(run_sweep, specs(1)[:1], keep=False)   # every worker compiles before timing
        r = api(seeds, executor=client.get_executor(), warm=False, histories=False)
    r["startup"] = start
    return r


_TIMINGS = re.compile(r"timings: (\d+) runs, (\d+) run-steps; compute \[s\]: (.*) \(total ([\d.]+); "
                      r"kernel ([\d.e+]+) run-steps/s\); write ([\d.]+) s; wall ([\d.]+) s; "
                      r"file ([\d.]+) MB")


def cli(seeds, *extra) -> dict:
    """``ridesim simulate`` with a file and --timings; its compute, write and wall figures."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "bench.h5")
        cmd = [sys.executable, "-m", "ridesim.cli", "simulate", "--direction", "vertical",
               "--load", "both", "--realisations", str(seeds), "--timings", "--out", out, *extra]
        t0 = time.perf_counter()
        done = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, env=START_ENV)
        wall = time.perf_counter() - t0
    m = _TIMINGS.search(done.stderr)
    if done.returncode or not m:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{done.stderr}")
    stages = dict((k, float(v)) for k, v in (s.split() for s in m.group(3).split(", ")))
    return dict(stages=stages, compute=float(m.group(4)), write=float(m.group(6)),
                sweep_wall=float(m.group(7)), size_mb=float(m.group(8)), process_wall=wall)


def fd_per_design() -> dict:
    import numpy as np

    from ridesim import frequency
    from ridesim.run import RunSpec, evaluation_positions, frequency_domain_ride_index, system_for
    from ridesim.track import get_spectrum

    spec = RunSpec(speed_kmh=160.0)
    vehicle, system = system_for(spec, {})
    x = evaluation_positions(spec.points, vehicle, system)
    G, spectrum = system.output_matrix(x), get_spectrum(spec.track)
    cold, warm = [], []
    for _ in range(7):
        frequency.clear_cache()
        t0 = time.perf_counter()
        frequency_domain_ride_index(system, G, spec.points, spectrum, spec.band, 160 / 3.6)
        cold.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        frequency_domain_ride_index(system, G, spec.points, spectrum, spec.band, 160 / 3.6)
        warm.append(time.perf_counter() - t0)
    # the same without the modal path: one LU solve per frequency
    f = np.arange(0.25, 31.0, 0.005)
    t0 = time.perf_counter()
    frequency._direct(system, f, G)
    return dict(cold_ms=1e3 * float(np.median(cold)), cached_ms=1e3 * float(np.median(warm)),
                direct_response_ms=1e3 * (time.perf_counter() - t0))


def stage_table(title, r):
    s = r["seconds"]
    kernel = s["kernel"]
    other = sum(s.values()) - kernel
    print(f"\n{title}: {r['runs']} runs, wall {r['wall']:.2f} s")
    print("| stage | s | share |")
    print("|---|---|---|")
    for k, v in s.items():
        print(f"| {k} | {v:.3f} | {100 * v / sum(s.values()):.1f} % |")
    print(f"kernel share {100 * kernel / sum(s.values()):.1f} %; non-kernel / kernel = "
          f"{other / kernel:.2f}; {r['run_steps'] / kernel:.3g} run-steps/s in the kernel, "
          f"{r['run_steps'] / r['wall']:.3g} overall")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="2 seeds instead of 10")
    ap.add_argument("--skip-cli", action="store_true", help="only the API and Dask figures")
    args = ap.parse_args()
    seeds = 2 if args.quick else 10
    import numba

    print(f"bench_sweep: {2 * len(SPEEDS) * seeds} runs; {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, numba {numba.__version__} ({numba.config.NUMBA_NUM_THREADS} "
          f"threads), load average {os.getloadavg()[0]:.2f}")
    fd = fd_per_design()
    print(f"\nFD ride index of one design at one speed (3 points, 6150 frequencies): "
          f"{fd['cold_ms']:.1f} ms uncached, {fd['cached_ms']:.2f} ms cached; the response by "
          f"direct solves alone {fd['direct_response_ms']:.0f} ms")
    two = api(seeds)
    stage_table("API, serial, both cores", two)
    one = child_one_core(seeds)
    stage_table("API, serial, one core", one)
    for w in (1, 2):
        r = dask(seeds, w)
        print(f"\nAPI on a LocalCluster of {w} worker(s): wall {r['wall']:.2f} s "
              f"(cluster start-up {r['startup']:.1f} s apart); stage seconds summed over the "
              f"workers: {sum(r['seconds'].values()):.2f}; x{one['wall'] / r['wall']:.2f} the "
              "one-core serial sweep")
    if args.skip_cli:
        return
    print("\nridesim simulate with a file (--timings), each row one command:")
    print("| options | compute s | write s | write / compute | sweep wall s | file MB |")
    print("|---|---|---|---|---|---|")
    for extra in (["--store", "summary"], [], ["--store", "all"], ["--compression", "gzip"],
                  ["--workers", "2"], ["--store", "summary", "--workers", "2"]):
        r = cli(seeds, *extra)
        print(f"| {' '.join(extra) or '(default: --store outputs)'} | {r['compute']:.2f} | "
              f"{r['write']:.2f} | {r['write'] / r['compute']:.2f} | {r['sweep_wall']:.2f} | "
              f"{r['size_mb']:.0f} |")


if __name__ == "__main__":
    main()

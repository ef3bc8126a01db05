"""Throughput of a study on Dask workers against the serial path (issue 33, "Scale").

Run from the repository root:  python3 benchmarks/bench_dask.py [--quick] [--repeats N]

Two workloads, each serially on one core (a child process pinned to CPU 0, one thread) and on a
``LocalCluster`` of 1 and of 2 worker processes (``ridesim.run.cluster.local_cluster``: one thread
each), in this one invocation:

1. **The sweep**: bench_sweep.py's RDSO matrix (lhb-tare tare and loaded, 8 speeds 110-180 km/h,
   10 seeds, 5 s settling + 60 s at 1 ms, 3 points, vertical: 160 runs; ``--quick`` 32) through
   ``run_sweep(..., keep=False)`` in batches of 8, without the time histories (what a study or
   ``--store summary`` asks for), then once with them (what ``--store outputs`` moves from the
   workers to the writer). Printed: each wall time, a worker's per-run cost against the serial
   path (1-worker wall / serial wall), the 2-worker speedup over one worker, and the stage
   seconds of :class:`ridesim.run.sweep.SweepTimes` summed over the batches wherever they ran.
2. **Many small tasks**, as a global sensitivity study submits them: ``--calls`` (2000) calls of
   the frequency-domain ride index of a vertical lhb-tare design at 160 km/h (3 points; each
   call a new design, its damping scaled, so that the response cache cannot serve it), through
   ``client.get_executor()`` in tasks of 1, 10 and 50 calls. Printed: the cost per call and per
   task, and from Dask's task stream (``client.get_task_stream()``) the compute time per task and
   the worker's idle time between tasks.

Each cluster is started afresh for each repetition and warmed (every worker loads the compiled
kernel and builds a system) before it is timed; its start-up is not in the figures. Nothing is
asserted; the machine is shared, so the repetitions alternate serial, 1 worker and 2 workers and
the medians are printed with the range; see the load average printed at the start and the end.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path
from statistics import median

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from benchmarks import bench_sweep  # noqa: E402

#: Calls per task of the small-task workload.
GRAINS = (1, 10, 50)
#: The one-core child's environment: the compiled kernel, OpenMP and BLAS on one thread.
ONE_THREAD = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
              "MKL_NUM_THREADS": "1"}
#: This process's environment as it started. A Dask nanny writes its workers' pre-spawn
#: environment (MALLOC_TRIM_THRESHOLD_, ...) into the environment of the process that starts the
#: cluster, so a serial child started after a cluster would inherit the workers' glibc settings.
START_ENV = dict(os.environ)


# ------------------------------------------------------------------------------ the workloads

def sweep(seeds: int, histories: bool, executor=None) -> dict:
    """The RDSO matrix once through ``run_sweep`` (warmed first): wall time and stage seconds."""
    return bench_sweep.api(seeds, executor=executor, histories=histories)


_design: dict = {}


def _fd_design():
    """(system, output matrix, points, spectrum, band, speed) of the vertical lhb-tare design at
    160 km/h, built once per process."""
    if not _design:
        from ridesim.run import RunSpec, evaluation_positions, system_for
        from ridesim.track import get_spectrum

        spec = RunSpec(speed_kmh=160.0)
        vehicle, system = system_for(spec, {})
        G = system.output_matrix(evaluation_positions(spec.points, vehicle, system))
        _design.update(args=(system, G, spec.points, get_spectrum(spec.track), spec.band,
                             spec.speed_kmh / 3.6))
    return _design["args"]


def fd_calls(first: int, n: int) -> list:
    """Designs ``first`` to ``first + n - 1`` of a sampled study: the design's damping scaled by a
    factor in 0.75-1.25 (a low-discrepancy sequence of the design's number), and its
    frequency-domain ride index (the response cache cannot serve it: it is keyed by the
    matrices). The unit of work of a sensitivity study; returns each design's Wz by point."""
    import dataclasses

    from ridesim.run import frequency_domain_ride_index

    system, *rest = _fd_design()
    out = []
    for i in range(first, first + n):
        factor = 0.75 + 0.5 * ((0.6180339887 * (i + 1)) % 1.0)
        out.append(frequency_domain_ride_index(dataclasses.replace(system, C=system.C * factor),
                                               *rest))
    return out


def fd_serial(calls: int) -> dict:
    """``calls`` FD ride indices here, one after the other (warmed first): wall time."""
    fd_calls(-2, 2)
    t0 = time.perf_counter()
    fd_calls(0, calls)
    return dict(wall=time.perf_counter() - t0)


def fd_on(client, calls: int, grain: int) -> dict:
    """``calls`` FD ride indices in tasks of ``grain`` calls through the client's executor: wall
    time, and from the task stream each task's compute time and each worker's idle gaps."""
    # by its module's name: a function of __main__ is pickled by value with its globals, so each
    # task would unpickle an empty _design and build the system again (about 7 ms a task)
    from benchmarks.bench_dask import fd_calls as work

    ex = client.get_executor()
    client.run(work, -2, 2)                               # every worker builds the design first
    client.get_task_stream()                              # the scheduler records from now on
    start = time.time()
    t0 = time.perf_counter()
    futures = [ex.submit(work, k, min(grain, calls - k)) for k in range(0, calls, grain)]
    n = sum(len(f.result()) for f in futures)
    wall = time.perf_counter() - t0
    assert n == calls
    return dict(wall=wall, tasks=len(futures), **task_stream(client, start, time.time()))


def task_stream(client, start: float, stop: float) -> dict:
    """Dask's task stream between two times: the median compute seconds of a task, their sum, and
    the median idle seconds of a worker between the end of one task and the start of its next."""
    by_worker: dict = {}
    for t in client.get_task_stream(start=start, stop=stop):
        for s in t["startstops"]:
            if s["action"] == "compute":
                by_worker.setdefault(t["worker"], []).append((s["start"], s["stop"]))
    compute, gaps = [], []
    for spans in by_worker.values():
        spans.sort()
        compute += [b - a for a, b in spans]
        gaps += [spans[i + 1][0] - spans[i][1] for i in range(len(spans) - 1)]
    return dict(compute=median(compute) if compute else float("nan"), busy=sum(compute),
                gap=median(gaps) if gaps else float("nan"))


# ------------------------------------------------------------------------------ where they run

def one_core(expression: str) -> dict:
    """``expression`` (a call of this module's functions, giving a dict) in a child process pinned
    to CPU 0 with one thread, in the environment this process started with: the serial
    reference."""
    code = ("import json, os, sys; os.sched_setaffinity(0, {0}); sys.path.insert(0, %r); "
            "from benchmarks import bench_dask as b; print(json.dumps(b.%s))"
            % (str(ROOT), expression))
    out = subprocess.run([sys.executable, "-c", code], env=dict(START_ENV, **ONE_THREAD),
                         capture_output=True, text=True, check=True, cwd=ROOT)
    return json.loads(out.stdout.strip().splitlines()[-1])


def on_cluster(workers: int, job) -> dict:
    """``job(client)`` on a fresh LocalCluster of ``workers`` processes, every worker warmed."""
    import distributed

    from ridesim.run.cluster import local_cluster
    from ridesim.run.sweep import run_sweep

    with local_cluster(workers) as cluster, distributed.Client(cluster) as client:
        client.run(run_sweep, bench_sweep.specs(1)[:1], keep=False)   # load the compiled kernel
        return job(client)


def sweep_on(workers: int, seeds: int, histories: bool) -> dict:
    return on_cluster(workers, lambda c: sweep(seeds, histories, c.get_executor()))


# ------------------------------------------------------------------------------ printing

def spread(values) -> str:
    """Median and range of repeated measurements."""
    return (f"{median(values):.2f}" if len(values) == 1 else
            f"{median(values):.2f} ({min(values):.2f}-{max(values):.2f})")


def stage_table(columns: dict):
    """The stage seconds of several sweeps side by side (each summed over its batches)."""
    from ridesim.run.sweep import STAGES

    print("| stage | " + " | ".join(columns) + " |")
    print("|---|" + "---|" * len(columns))
    for k in STAGES:
        print(f"| {k} | " + " | ".join(f"{r['seconds'][k]:.3f}" for r in columns.values()) + " |")
    print("| sum | " + " | ".join(f"{sum(r['seconds'].values()):.2f}" for r in columns.values())
          + " |")
    print("| wall | " + " | ".join(f"{r['wall']:.2f}" for r in columns.values()) + " |")


def report_sweep(seeds: int, repeats: int):
    runs = 2 * len(bench_sweep.SPEEDS) * seeds
    walls: dict = {"serial": [], "1 worker": [], "2 workers": []}
    last = {}
    for rep in range(repeats):
        last["serial"] = one_core(f"sweep({seeds}, False)")
        last["1 worker"] = sweep_on(1, seeds, False)
        last["2 workers"] = sweep_on(2, seeds, False)
        for k, r in last.items():
            walls[k].append(r["wall"])
        print(f"  repetition {rep + 1}: " + ", ".join(f"{k} {r['wall']:.2f} s" for k, r in last.items()),
              flush=True)
    s, w1, w2 = walls["serial"], walls["1 worker"], walls["2 workers"]
    cost = [a / b for a, b in zip(w1, s)]
    speedup = [a / b for a, b in zip(w1, w2)]
    print(f"\nSweep, {runs} runs without histories, wall s (median and range of {repeats}): serial "
          f"one core {spread(s)}, 1 worker {spread(w1)}, 2 workers {spread(w2)}")
    print(f"  a worker's per-run cost / serial one core: {spread(cost)}; 2 workers / 1 worker "
          f"throughput: {spread(speedup)}")
    print("\nStages of the last repetition (seconds summed over the batches, wherever they ran):")
    stage_table({f"{k}, s": r for k, r in last.items()})
    full = {"serial": one_core(f"sweep({seeds}, True)"), "1 worker": sweep_on(1, seeds, True),
            "2 workers": sweep_on(2, seeds, True)}
    print(f"\nThe same sweep with the time histories (what --store outputs moves to the writer; "
          f"{runs * 7.2e-3:.2f} GB): "
          + ", ".join(f"{k} {r['wall']:.2f} s" for k, r in full.items())
          + f"; per-run cost {full['1 worker']['wall'] / full['serial']['wall']:.2f}, "
          f"2 workers / 1 worker {full['1 worker']['wall'] / full['2 workers']['wall']:.2f}")
    stage_table({f"{k}, s": r for k, r in full.items()})


def report_small_tasks(calls: int):
    serial = one_core(f"fd_serial({calls})")
    per_call = serial["wall"] / calls
    print(f"\n{calls} FD ride indices (designs of lhb-tare at 160 km/h, each new): serial one core "
          f"{serial['wall']:.2f} s, {1e3 * per_call:.2f} ms a call")
    print("(wall per call; x serial = throughput against the serial path; computing = the task "
          "stream's compute time per call; not computing = a worker's time outside its tasks per "
          "task: Dask's own cost per task, and the tail)")
    print("| workers | calls a task | tasks | wall s | ms a call | x serial | computing ms a call | "
          "compute ms a task | not computing ms a task | idle ms between tasks |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for workers in (1, 2):
        for grain in GRAINS:
            r = on_cluster(workers, lambda c, g=grain: fd_on(c, calls, g))
            outside = workers * r["wall"] - r["busy"]      # worker-seconds outside the tasks
            print(f"| {workers} | {grain} | {r['tasks']} | {r['wall']:.2f} | "
                  f"{1e3 * r['wall'] / calls:.2f} | {per_call * calls / r['wall']:.2f} | "
                  f"{1e3 * r['busy'] / calls:.2f} | {1e3 * r['compute']:.2f} | "
                  f"{1e3 * outside / r['tasks']:.2f} | {1e3 * r['gap']:.2f} |", flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="2 seeds (32 runs) and 400 calls")
    ap.add_argument("--repeats", type=int, default=3, help="repetitions of the sweep (default 3)")
    ap.add_argument("--calls", type=int, default=None, help="FD calls (default 2000)")
    ap.add_argument("--skip-small", action="store_true", help="only the sweep")
    ap.add_argument("--skip-sweep", action="store_true", help="only the small tasks")
    args = ap.parse_args()
    seeds = 2 if args.quick else 10
    calls = args.calls or (400 if args.quick else 2000)
    import distributed
    import numba

    print(f"bench_dask: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
          f"numba {numba.__version__}, distributed {distributed.__version__}, load average "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())}", flush=True)
    if not args.skip_sweep:
        report_sweep(seeds, args.repeats)
    if not args.skip_small:
        report_small_tasks(calls)
    print(f"\nload average at the end {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()

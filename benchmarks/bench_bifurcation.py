"""A bifurcation diagram's wall time: ridesim's continuation against DYTSI on the same car and speeds.

Run from the repository root:

    python3 benchmarks/bench_bifurcation.py --table PATH/RSGEO.dat [--dytsi-bin DYTSI --dytsi-input RUN.xml]

DYTSI's Cooperrider car (validation/dytsi/cooperrider-dytsi.toml) on DYTSI's own contact table
(input/RSGEO/1o40/RSGEO.dat of daniele-bigoni/dytsi, not redistributed), friction 0.15: the
down-branch by continuation (a 5 mm start at the top speed, each lower speed from the previous
final state, 8 s per speed as DYTSI's runs in validation/dytsi/README.md), over ``--speeds``
(default 120 to 110 m/s by 2, DYTSI's first six). With ``--dytsi-bin`` and ``--dytsi-input`` (a
DYTSI input over the same speeds, made from its shipped straight-track bifurcation input as that
README says) DYTSI runs the same branch right after, and both wall times are printed with their
ratio. ridesim also runs its whole branch (120-60 m/s by 2, 60-50 by 1: DYTSI's 42 speeds, whose
wall time validation/dytsi/README.md gives: 16 min 09 s + 6 min 30 s). Nothing is asserted.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

FULL = [*range(120, 59, -2), *range(59, 49, -1)]
DYTSI_FULL_S = 16 * 60 + 9 + 6 * 60 + 30     # validation/dytsi/README.md, down1 + down2


def ridesim_branch(vehicle, contact, table, speeds, compile_first=True):
    from ridesim.nonlinear.bifurcation import bifurcation

    if compile_first:   # numba's compilation (cached on disk after the first run) apart
        bifurcation(vehicle, [60.0, 61.0], contact, table, 0.15, up=False, duration=7.0,
                    first_duration=7.0, tolerance_kmh=1e9)
    t0 = time.perf_counter()
    b = bifurcation(vehicle, [float(v) for v in speeds], contact, table, 0.15, up=False,
                    duration=8.0, large=5e-3, tolerance_kmh=1e9)
    return b, time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--table", required=True, help="DYTSI's input/RSGEO/1o40/RSGEO.dat")
    ap.add_argument("--speeds", default="120:110:2", help="START:STOP:STEP [m/s], descending")
    ap.add_argument("--dytsi-bin", help="DYTSI's executable (built outside the repository)")
    ap.add_argument("--dytsi-input", help="DYTSI input over the same speeds")
    args = ap.parse_args()
    from ridesim.nonlinear.coach import nonlinear_contact
    from ridesim.vehicle import load_vehicle

    a, b, step = (float(x) for x in args.speeds.split(":"))
    speeds = [a - k * step for k in range(int(round((a - b) / step)) + 1)]
    vehicle = load_vehicle(str(ROOT / "validation" / "dytsi" / "cooperrider-dytsi.toml"))
    contact, table = nonlinear_contact(vehicle, table=args.table)
    print(f"bench_bifurcation: {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}; "
          f"{table.source}")
    diagram, t_rs = ridesim_branch(vehicle, contact, table, speeds)
    sim = 8.0 * len(speeds) + 7.0    # the first run's 15 s
    print(f"\n| program | speeds | simulated s | wall s | x ridesim |")
    print("|---|---|---|---|---|")
    print(f"| ridesim (continuation, dt 1 ms) | {len(speeds)} | {sim:.0f} | {t_rs:.2f} | 1.0 |")
    if args.dytsi_bin and args.dytsi_input:
        work = Path(args.dytsi_input).resolve().parent.parent
        t0 = time.perf_counter()
        subprocess.run([args.dytsi_bin, "-T", "-nt", str(Path(args.dytsi_input).resolve())],
                       cwd=work, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        t_dy = time.perf_counter() - t0
        print(f"| DYTSI (BDF, GSL; as shipped) | {len(speeds)} | {8.0 * len(speeds):.0f} | {t_dy:.1f} | "
              f"{t_dy / t_rs:.0f} |")
    full, t_full = ridesim_branch(vehicle, contact, table, FULL, compile_first=False)
    print(f"\nwhole down-branch (DYTSI's 42 speeds, 8 s each): ridesim {t_full:.1f} s; DYTSI "
          f"{DYTSI_FULL_S} s as validation/dytsi/README.md records it ({DYTSI_FULL_S / t_full:.0f}x)")
    print("amplitudes [mm] of the short branch: " +
          ", ".join(f"{p.speed:g} m/s {p.amplitude * 1e3:.2f}" for p in diagram.down))


if __name__ == "__main__":
    main()

"""Benchmark of the runs inside one critical-speed search on worker processes (issue 15, item 5): wall
time of the same search with 1 and N workers, one after the other in this process, their ratio, and
the v_n of each (they may differ within the resolution: with N workers a bisection round tries N
speeds).

    python benchmarks/bench_parallel_search.py [--workers 2] [--case sweep|truck|all]

Cases: ``sweep``, the Cooperrider wheelset's sweep over six start states (``extended``; DOPRI5, 3 s runs);
``truck``, the Cooperrider truck (published model) continuation on straight track from 115 m/s
(4 s runs, 5 m/s steps, 0.25 m/s, implicit ``step="auto"``). The workers' time includes assembling
their own copy of the model.
"""

from __future__ import annotations

import argparse
import time

from railmbs.vehicles import cooperrider

from railmbs.engine import assemble
from railmbs.stability import CriticalSpeedOptions, nonlinear_critical_speed


def _wheelset():
    opt = CriticalSpeedOptions(t_run=3.0, speed_step=10.0, resolution=0.25, max_extensions=3, extended=True)
    return assemble(cooperrider.wheelset(), 30.0), "sweep", 60.0, opt


def _truck():
    opt = CriticalSpeedOptions(t_run=4.0, speed_step=5.0, resolution=0.25, v_min=20.0, solver="implicit", step="auto")
    return assemble(cooperrider.truck(), 50.0), "continuation", 115.0, opt


CASES = {"sweep": _wheelset, "truck": _truck}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--case", choices=(*CASES, "all"), default="all")
    args = ap.parse_args(argv)
    for name in CASES if args.case == "all" else (args.case,):
        model, method, v_start, opt = CASES[name]()
        walls, res = {}, {}
        for workers in (1, args.workers):
            t0 = time.perf_counter()
            res[workers] = nonlinear_critical_speed(model, method, v_start=v_start, options=opt, workers=workers)
            walls[workers] = time.perf_counter() - t0
        one, many = res[1], res[args.workers]
        print(f"{name} ({method}): 1 worker {walls[1]:.1f} s, {len(one.speeds)} runs, v_n {one.v_nonlinear:.3f} m/s "
              f"({one.status}); {args.workers} workers {walls[args.workers]:.1f} s, {len(many.speeds)} runs, "
              f"v_n {many.v_nonlinear:.3f} m/s ({many.status}); ratio {walls[1] / walls[args.workers]:.2f}")


if __name__ == "__main__":
    main()

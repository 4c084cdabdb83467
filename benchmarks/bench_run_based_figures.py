"""Run-based figures the validation page quotes that no CI test recomputes (each takes minutes):

* ``factor18``: the Cooperrider truck on the published model's RSGEO table, continuation from 4.5 mm
  at 120 m/s with 4 s and with 10 s runs (the run length changes v_n by a factor of 1.6: measured 61.25
  and 100.00 m/s; the
  orbit method gives one fold whatever the seeding run, tests/test_orbits_truck.py);
* ``fade``: the default truck (our S1002/UIC60 table, elastic two-point contact) by continuation with
  10 s runs at the fade rates 0.25, 0.5, 1 and 2 m/m of second contact points (a model uncertainty of
  the discrete two-point contact; measured 67.66 / 64.06 / 62.19 / 61.09 m/s, 302 s for all six
  searches on 2 jobs).

    python benchmarks/bench_run_based_figures.py [--case factor18|fade ...] [--jobs 2]

Prints each v_n (m/s) with its status; the validation page's figures are these outputs. Run-based
speeds move by a resolution step or more under round-off near a fold (benchmarks/bench_roundoff.py),
so a rerun on another machine may differ by that much.
"""

from __future__ import annotations

import argparse
import time

from joblib import Parallel, delayed
from railmbs.vehicles import cooperrider

from railmbs.engine import assemble
from railmbs.stability import CriticalSpeedOptions, nonlinear_critical_speed

FADES = (0.25, 0.5, 1.0, 2.0)  # m/m


def _factor18(t_run: float) -> tuple[str, object]:
    m = assemble(cooperrider.truck(table="rsgeo", G=cooperrider.DYTSI_G), 120.0)
    opt = CriticalSpeedOptions(t_run=t_run, resolution=0.25, speed_step=5.0, v_min=20.0)
    return f"RSGEO truck, continuation from 120 m/s, {t_run:g} s runs", nonlinear_critical_speed(
        m, "continuation", v_start=120.0, options=opt)


def _fade(fade: float) -> tuple[str, object]:
    m = assemble(cooperrider.truck(table="railmbs", G=cooperrider.G_PHYSICAL, fade=fade), 80.0)
    opt = CriticalSpeedOptions(t_run=10.0, resolution=0.25, speed_step=5.0, v_min=20.0, solver="implicit",
                               step=2.5e-4)
    return f"our-table truck, fade {fade:g} m/m, 10 s runs from 80 m/s", nonlinear_critical_speed(
        m, "continuation", v_start=80.0, options=opt)


CASES = {"factor18": [(_factor18, 4.0), (_factor18, 10.0)], "fade": [(_fade, f) for f in FADES]}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", nargs="*", default=list(CASES), choices=list(CASES))
    ap.add_argument("--jobs", type=int, default=2, help="searches in parallel")
    args = ap.parse_args(argv)
    tasks = [t for c in args.case for t in CASES[c]]
    t0 = time.perf_counter()
    results = Parallel(n_jobs=args.jobs)(delayed(f)(x) for f, x in tasks)
    for label, res in results:
        print(f"{label}: v_n {res.v_nonlinear:.3f} m/s, {res.status}; {res.message}")
    print(f"{len(tasks)} searches, {time.perf_counter() - t0:.0f} s wall on {args.jobs} jobs")


if __name__ == "__main__":
    main()

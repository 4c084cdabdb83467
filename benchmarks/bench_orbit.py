"""v_n by orbits in several configurations, one after the other in this process, the first the
baseline: orbits, one-period runs, runs per orbit, simulated and wall time, v_n and the fold's leading
multipliers, and the ratios. A configuration is ``MODE/EVERY``: the monodromy (``full``, every column
by differences, ``subspace``, the dominant subspace with the carried complement in the corrector's
Jacobian, or ``picard``, the dominant subspace with Newton-Picard's zero complement) and
``OrbitOptions.multipliers_every`` (1: the multipliers at every orbit; 4: at every fourth and
wherever they decide).

    python benchmarks/bench_orbit.py [--case truck] [--workers 1] [--configs full/1,full/4] [--margin 2]

Cases: ``truck``, the Cooperrider truck on the published model's RSGEO table smoothed over 0.1 mm,
its flange-contact branch from a run at 65 m/s from 7.5 mm (the README's tuned seeds; measured
before: 62 orbits, 4 882 runs, 10.5 min, fold 51.449 m/s on 2 workers); ``flanged``, the flanged
Wickens wheelset (test_orbits' closed-form case, fold = V_c 46.2706 m/s); ``wheelset``, the S1002
wheelset (test_orbits' fixture: seeds at 60 and 50 m/s); ``car``, the Cooperrider car (targeted search).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from railmbs.vehicles import cooperrider as cr

from railmbs.engine import assemble
from railmbs.stability import OrbitOptions, ShootingOptions, nonlinear_critical_speed


def truck(mode: str, every: int, workers: int, margin: int = 2, max_points: int = 150):
    model = assemble(cr.truck(table="rsgeo", G=cr.DYTSI_G, smoothing=1e-4), 65.0)
    opt = OrbitOptions(seed_speeds=(65.0,), seed_amplitudes=(7.5e-3,), seed_time=6.0, v_min=45.0, v_max=66.0,
                       max_points=max_points, multipliers_every=every,
                       shooting=shooting(mode, workers, margin))
    return nonlinear_critical_speed(model, "orbit", v_start=65.0, orbit=opt)


def flanged(mode: str, every: int, workers: int, margin: int = 2, max_points: int = 60):
    model = assemble(cr.wickens_a_flanged(), 48.0)
    opt = OrbitOptions(seed_speeds=(48.0,), seed_amplitudes=(12e-3,), v_min=45.0, v_max=49.0, multipliers_every=every,
                       shooting=shooting(mode, workers, margin, step=1e-4))
    return nonlinear_critical_speed(model, "orbit", v_start=48.0, orbit=opt)


def wheelset(mode: str, every: int, workers: int, margin: int = 2, max_points: int = 60):
    model = assemble(cr.wheelset(), 60.0)
    opt = OrbitOptions(seed_speeds=(60.0, 50.0), seed_amplitudes=(4.5e-3,), seed_time=3.0, v_min=35.0, v_max=62.0,
                       multipliers_every=every,
                       shooting=shooting(mode, workers, margin))
    return nonlinear_critical_speed(model, "orbit", v_start=60.0, orbit=opt)


def car(mode: str, every: int, workers: int, margin: int = 2, max_points: int = 60):
    """The Cooperrider car (published model, table smoothed over 0.1 mm), targeted search from a
    continuation from 7.5 mm at 65 m/s (2 m/s steps, 6 s runs, implicit auto), no further seeds: measured
    2026-12-22 with full/4 on 2 workers, 17 792 runs, about 37 min, unreliable 57.814 m/s (the stable
    branch ends at a Neimark-Sacker point, and the exploration followed); since such ends are decided by
    runs (railmbs.stability.stable_end): converged 57.783 m/s, 37 orbits, 5 064 runs, 1 030 s."""
    from railmbs.stability import CriticalSpeedOptions

    model = assemble(cr.car(smoothing=1e-4), 65.0)
    runs = CriticalSpeedOptions(t_run=6.0, v_min=45.0, speed_step=2.0, disturbance=7.5e-3, solver="implicit",
                                step="auto")
    opt = OrbitOptions(search="targeted", seed_time=6.0, v_min=45.0, v_max=66.0, seed_speeds=(), seed_amplitudes=(),
                       max_switches=0, max_points=max_points, multipliers_every=every,
                       shooting=shooting(mode, workers, margin))
    return nonlinear_critical_speed(model, "orbit", v_start=65.0, options=runs, orbit=opt)


CASES = {"truck": truck, "flanged": flanged, "wheelset": wheelset, "car": car}


def shooting(mode: str, workers: int, margin: int, **kw) -> ShootingOptions:
    """ShootingOptions of a configuration's MODE (see the module docstring)."""
    complement = "picard" if mode == "picard" else "carried"
    return ShootingOptions(workers=workers, monodromy="full" if mode == "full" else "subspace",
                           subspace_margin=margin, complement=complement, **kw)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="truck", choices=list(CASES))
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--configs", default="full/1,full/4", help="MODE/EVERY, comma-separated; the first is the baseline")
    ap.add_argument("--margin", type=int, default=2, help="subspace_margin of the subspace mode")
    ap.add_argument("--max-points", type=int, default=None, help="OrbitOptions.max_points (orbits per branch "
                    "direction; default: the case's)")
    a = ap.parse_args(argv)
    rows = []
    for mode in a.configs.split(","):
        kind, every = mode.split("/")
        t0 = time.perf_counter()
        extra = {} if a.max_points is None else {"max_points": a.max_points}
        res = CASES[a.case](kind, int(every), a.workers, a.margin, **extra)
        wall = time.perf_counter() - t0
        orbits = sum(len(b.points) for b in res.branches)
        runs = res.run.get("orbit_runs", 0)
        folds = [b for br in res.branches for b in br.bifurcations if b.kind == "fold"]
        fold = min(folds, key=lambda b: abs(b.speed - res.v_nonlinear)) if folds else None
        mu = "" if fold is None else ", ".join(f"{m:.4f}" for m in np.asarray(fold.multipliers)[:5])
        rows.append((mode, orbits, runs, res.run.get("simulated_s", 0.0), wall, res.v_nonlinear))
        print(f"{a.case} {mode}: {res.status}, v_n {res.v_nonlinear:.4f} m/s; {orbits} orbits, {runs} runs "
              f"({runs / max(orbits, 1):.1f} per orbit), {res.run.get('simulated_s', 0.0):.0f} s simulated, "
              f"{wall:.0f} s wall; fold multipliers {mu}\n  {res.message}")
    base = rows[0]
    for mode, _orbits, runs, _sim, wall, vn in rows[1:]:
        print(f"{mode} / {base[0]}: runs {runs / base[2]:.3f}, wall {wall / base[4]:.3f}, "
              f"v_n {vn - base[5]:+.4f} m/s")


if __name__ == "__main__":
    main()

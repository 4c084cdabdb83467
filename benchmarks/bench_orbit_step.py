"""Which fixed-step flow map gives the orbits' leading multipliers at larger steps (issue 28, item 3).

One hunting orbit at a fixed speed, solved with the reference map (RK44, 2.5e-4 s) and with each
candidate (solver, step), each from the reference orbit; printed: period, amplitude, the five
leading nontrivial multipliers and their largest difference from the reference, the runs and the
wall time of the solve (monodromy matrix included), and the wall ratio against the reference.

    python benchmarks/bench_orbit_step.py [--case truck] [--speed 60] [--candidates rk4:5e-4,implicit:1e-3]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from railmbs.vehicles import cooperrider as cr

from railmbs.engine import assemble
from railmbs.stability import OrbitProblem, ShootingOptions
from railmbs.stability.runs import disturbed_everywhere
from railmbs.stability.seeding import seed_from_run, solve_at_speed

CASES = {
    # vehicle, seeding disturbance (m), seeding run (s)
    "truck": (lambda: cr.truck(table="rsgeo", G=cr.DYTSI_G, smoothing=1e-4), 7.5e-3, 6.0),
    "car": (lambda: cr.car(smoothing=1e-4), 4.5e-3, 10.0),
}


def solve(model, opt: ShootingOptions, z, T, V):
    prob = OrbitProblem(model, None, opt, period_scale=T)
    t0 = time.perf_counter()
    try:
        p = solve_at_speed(prob, z, T, V)
    finally:
        prob.close()
    return p, prob.runs, time.perf_counter() - t0


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="truck", choices=list(CASES))
    ap.add_argument("--speed", type=float, default=60.0, help="m/s")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--candidates", default="rk4:5e-4,implicit:5e-4,implicit:1e-3,implicit:2e-3")
    a = ap.parse_args(argv)
    build, dist, t_seed = CASES[a.case]
    model = assemble(build(), a.speed)
    ref_opt = ShootingOptions(workers=a.workers)
    prob = OrbitProblem(model, None, ref_opt)
    seed = seed_from_run(prob, a.speed, disturbed_everywhere(model, dist), t_seed, 1e-4)
    prob.close()
    if isinstance(seed, str):
        raise SystemExit(seed)
    z, T, _ = seed
    ref, runs, wall = solve(model, ref_opt, z, T, a.speed)
    z0 = prob.reduce(ref.state)
    print(f"{a.case} at {a.speed} m/s, reference rk4 2.5e-4 s: period {ref.period:.5f} s, amplitude "
          f"{ref.amplitude * 1e3:.4f} mm, {runs} runs, {wall:.1f} s; multipliers "
          f"{', '.join(f'{m:.5f}' for m in ref.multipliers[:5])}")
    for cand in a.candidates.split(","):
        solver, step = cand.split(":")
        opt = ShootingOptions(solver=solver, step=float(step), workers=a.workers)
        try:
            p, runs_c, wall_c = solve(model, opt, z0, ref.period, a.speed)
        except Exception as exc:  # noqa: BLE001 - a candidate that fails is a result
            print(f"{solver} {step} s: failed ({type(exc).__name__}: {exc})")
            continue
        k = min(5, p.multipliers.size, ref.multipliers.size)
        # pair each reference multiplier with the nearest candidate one
        dmu = max(float(np.min(np.abs(p.multipliers - m))) for m in ref.multipliers[:k])
        print(f"{solver} {step} s: period {p.period:.5f} s ({p.period / ref.period - 1:+.2e}), amplitude "
              f"{p.amplitude * 1e3:.4f} mm ({p.amplitude / ref.amplitude - 1:+.2e}), max |dmu| of the leading {k} "
              f"{dmu:.2e}; {runs_c} runs, {wall_c:.1f} s, wall ratio {wall_c / wall:.3f}; monodromy error "
              f"{p.monodromy_error:.2e}, kink {p.kink:.2e}; multipliers "
              f"{', '.join(f'{m:.5f}' for m in p.multipliers[:5])}")


if __name__ == "__main__":
    main()

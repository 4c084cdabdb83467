"""UQ benchmark (run on demand: ``python benchmarks/bench_uq.py [--workers 2]``): model
evaluations and wall time of Monte Carlo against the polynomial chaos expansion for the same
accuracy of the mean and standard deviation, on the Cooperrider truck's linear critical speed with
K1, K2, D6 uniform +-10 % (the nonlinear critical speed by orbits costs 6-13 min per evaluation and
is not a smooth function of these parameters: see docs/ARCHITECTURE.md, "UQ of the truck").

1. Chaos with order convergence (tol 1e-3 of the std): its evaluations and wall time; the reference
   mean and std are the highest order's.
2. Monte Carlo: ``--mc`` samples (default 64) run; the sample count N that a 99 % interval of the
   mean as narrow as the chaos' last change of the mean would need is N = (2.58 sigma / eps)^2.
Printed as ratios (MC / chaos) of evaluations and of wall time, measured in this process.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))

from uq_critical_speed import TRUCK_LINEAR_OPTIONS, truck_parameters  # noqa: E402

from railmbs import uq  # noqa: E402


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--mc", type=int, default=64)
    args = ap.parse_args(argv)
    params = truck_parameters()
    with tempfile.TemporaryDirectory() as tmp:
        def model(sub):
            return uq.CriticalSpeedModel("cooperrider:truck", method="linear", params={"smoothing": 1e-4},
                                         options=TRUCK_LINEAR_OPTIONS, quantity="v_linear", store=Path(tmp) / sub,
                                         executor="local", workers=args.workers)

        t0 = time.perf_counter()
        c = uq.chaos_with_convergence(model("chaos"), params, orders=range(1, 4), tol=1e-3)
        t_chaos = time.perf_counter() - t0
        t0 = time.perf_counter()
        mc = uq.monte_carlo(model("mc"), params, args.mc, seed=1)
        t_mc = time.perf_counter() - t0
    per_eval = t_mc / mc.n_evaluations
    hist = [(o, n, round(m, 4), round(sd, 4)) for o, n, m, sd in c.history]
    print(f"chaos: {c.status}, order {c.order}, {c.n_evaluations} evaluations, {t_chaos:.1f} s wall; mean "
          f"{c.mean:.4f} m/s, std {c.std:.4f} m/s; history (order, evaluations, mean, std) {hist}")
    print("Sobol total: " + ", ".join(f"{k} {v:.4f}" for k, v in c.sobol_total.items()))
    print(f"Monte Carlo: {mc.n_evaluations} evaluations, {t_mc:.1f} s wall ({per_eval:.2f} s each); mean "
          f"{mc.mean:.4f} ({mc.mean_interval[0]:.4f}-{mc.mean_interval[1]:.4f}), std {mc.std:.4f} "
          f"({mc.std_interval[0]:.4f}-{mc.std_interval[1]:.4f}) m/s")
    print("accuracy eps (m/s) | chaos: evaluations of the lowest order with mean and std within eps of the "
          "highest | MC: N for a 99 % interval of the mean of half-width eps | ratio of evaluations")
    for eps in (0.1, 0.05, 0.01):
        n_chaos = next((sum(h[1] for h in c.history[:i + 1]) for i, h in enumerate(c.history)
                        if abs(h[2] - c.mean) < eps and abs(h[3] - c.std) < eps), c.n_evaluations)
        n_mc = int((2.5758 * c.std / eps) ** 2) + 1
        print(f"{eps:g} | {n_chaos} | {n_mc} | {n_mc / n_chaos:.0f}x (MC wall at {per_eval:.2f} s each: "
              f"{n_mc * per_eval / 3600:.1f} h)")


if __name__ == "__main__":
    main()

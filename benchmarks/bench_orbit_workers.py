"""Monodromy matrix on worker processes (run on demand: ``python benchmarks/bench_orbit_workers.py``).

The Cooperrider truck on the RSGEO table smoothed over 0.1 mm, at its flange-contact orbit near
65 m/s (n = 28 unknowns: 2 n + 5 one-period runs per matrix). Times the Jacobian (monodromy matrix,
period and speed columns) in this process (the baseline) and on 2 worker processes, the same
matrices bit for bit, and prints the ratio. The workers' start-up (each assembles its own model) is
timed separately: it is paid once per search.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from railmbs.engine import assemble
from railmbs.stability import OrbitProblem, ShootingOptions, disturbed_everywhere
from railmbs.stability.seeding import seed_from_run

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "vehicles"))
import cooperrider as cr  # noqa: E402


def main(repeats: int = 3) -> None:
    model = assemble(cr.truck(table="rsgeo", G=cr.DYTSI_G, smoothing=1e-4), 65.0)
    serial = OrbitProblem(model, options=ShootingOptions())
    z, T, amp = seed_from_run(serial, 65.0, disturbed_everywhere(model, 7.5e-3), 6.0, 1e-4)
    u, N = serial.pack(z, T, 65.0), serial.steps(T)
    print(f"truck at 65 m/s: period {T:.4f} s, amplitude {amp * 1e3:.2f} mm, n = {serial.n}, {N} steps per run")
    t0 = time.perf_counter()
    for _ in range(repeats):
        M1 = serial.jacobian(u, N)[1]
    base = (time.perf_counter() - t0) / repeats
    print(f"  serial (baseline): {base:.2f} s per matrix")
    t0 = time.perf_counter()
    pool = OrbitProblem(model, options=ShootingOptions(workers=2))
    try:
        M2 = pool.jacobian(u, N)[1]  # the first call waits for the workers' models
        start = time.perf_counter() - t0
        t0 = time.perf_counter()
        for _ in range(repeats):
            M2 = pool.jacobian(u, N)[1]
        par = (time.perf_counter() - t0) / repeats
    finally:
        pool.close()
    print(f"  2 workers: {par:.2f} s per matrix = {par / base:.2f} x baseline (speed-up {base / par:.2f}); "
          f"first matrix incl. start-up {start:.1f} s; identical: {np.array_equal(M1, M2)}")


if __name__ == "__main__":
    main()

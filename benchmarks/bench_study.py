"""Benchmark of the study runner on the five-class table: wall time with 1 and 2 workers (their
ratio, measured in this process one after the other), the cost per point by class and track, and the
estimated time on a 64-worker dask cluster (the points are independent: the larger of the longest
point and the summed cost over 64).

    python benchmarks/bench_study.py [--tracks straight|quick|full] [--workers 2]

Target (issue 13): the full table (six classes x nine tracks) in under 15 minutes with 2 workers.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parents[1] / "examples"))

import five_classes  # noqa: E402

from railmbs.study import StudySpec, run_study  # noqa: E402


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tracks", choices=("straight", "quick", "full"), default="straight")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    spec = five_classes.study_spec(quick=args.tracks != "full")
    if args.tracks == "straight":
        spec = StudySpec(spec.vehicles, ("straight",), spec.methods, options=spec.options, name=spec.name)
    walls, tables = {}, {}
    for workers in (1, args.workers):
        with tempfile.TemporaryDirectory() as out:
            t0 = time.perf_counter()
            res = run_study(spec, out, executor="local", workers=workers)
            walls[workers] = time.perf_counter() - t0
            tables[workers] = res.table
    t = tables[1]
    print(t[["vehicle", "track", "status", "v_linear_m_s", "v_nonlinear_m_s", "runs", "simulated_s", "wall_s"]]
          .to_string(index=False, float_format=lambda v: f"{v:.2f}"))
    total, longest = t["wall_s"].sum(), t["wall_s"].max()
    print(f"\n{len(t)} points; wall with 1 worker {walls[1]:.0f} s, with {args.workers} workers "
          f"{walls[args.workers]:.0f} s: ratio {walls[1] / walls[args.workers]:.2f}")
    print(f"cost per point: mean {t['wall_s'].mean():.0f} s, longest {longest:.0f} s; "
          f"simulated {t['simulated_s'].sum() / max(total, 1e-9):.2f} s per wall second")
    print(f"estimated on 64 dask workers: {max(longest, total / 64):.0f} s (longest point {longest:.0f} s, "
          f"sum/64 {total / 64:.0f} s)")
    same = (t["v_nonlinear_m_s"].fillna(-1).to_numpy() == tables[args.workers]["v_nonlinear_m_s"].fillna(-1)
            .to_numpy()).all()
    print(f"1 and {args.workers} workers give the same v_n: {bool(same)}")


if __name__ == "__main__":
    main()

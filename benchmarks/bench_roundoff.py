"""How far run-based critical speeds move under round-off: the searches that the tests compare, each
repeated with its start disturbance changed by a relative 1e-12 and 1e-10 (both signs), i.e. with
start states that differ at the level at which two machines' arithmetic differs (numba compiles
for the host CPU, BLAS picks its kernels by CPU).

    python benchmarks/bench_roundoff.py [--case NAME ...] [--jobs 2] [--eps 0,1e-12,-1e-12,1e-10,-1e-10]

(``wheelset_workers`` starts worker processes of its own: run it with ``--jobs 1``.)

Near a fold of the periodic branch the outcome of a run (hunting or decayed) flips under such
changes, so the v_n of a bisection moves by one or more resolution steps: the spread printed here
(largest minus smallest v_n over the perturbations, m/s) is what a test comparing these speeds must
allow beyond the resolution. The tests' tolerances quote these figures.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from dataclasses import replace

from railmbs.vehicles import cooperrider

from railmbs.engine import assemble
from railmbs.stability import CriticalSpeedOptions, linear_critical_speed, nonlinear_critical_speed
from railmbs.vehicle import CreepLawSpec, TableContact, Wheelset, restrained_wheelset

# the S1002 wheelset of tests/test_stability.py and its options
WS_OPT = CriticalSpeedOptions(t_run=3.0, speed_step=10.0, resolution=0.5, max_extensions=3)


def _s1002_wheelset():
    tab = cooperrider.contact_table(2e-5)
    ws = Wheelset("ws", 1022.0, (678.0, 80.0, 678.0), (0, 0, 0.425), free=("y", "yaw", "pitch"), r0=0.425)
    veh = restrained_wheelset(ws, TableContact(tab, nu=0.27),
                              CreepLawSpec("she", G=cooperrider.G_PHYSICAL, nu=0.27, mu=0.15),
                              ky=3.646e6, kpsi=2.803e6, wheel_load=66602.3)
    return assemble(veh, 30.0)


def _perturbed(opt: CriticalSpeedOptions, eps: float) -> CriticalSpeedOptions:
    return replace(opt, disturbance=opt.disturbance * (1.0 + eps))


def truck_auto_step(eps: float) -> dict:
    """tests/test_wheelrail_group.py::test_auto_step_search_gives_the_fixed_step_v_n."""
    out = {}
    for step in ("auto", 2.5e-4):
        m = assemble(cooperrider.truck(), 80.0)
        opt = CriticalSpeedOptions(resolution=0.25, speed_step=5.0, t_run=4.0, v_min=20.0, solver="implicit",
                                   step=step)
        out[str(step)] = nonlinear_critical_speed(m, "continuation", v_start=80.0, options=_perturbed(opt, eps))
    return out


def wheelset_methods(eps: float) -> dict:
    """tests/test_stability.py (continuation fixture, sweep) and tests/test_parallel_search.py (1 and 2
    workers, from 60 m/s)."""
    m = _s1002_wheelset()
    v_lin = linear_critical_speed(m, 20.0, 200.0, n=10).v_linear
    opt = _perturbed(WS_OPT, eps)
    out = {"continuation": nonlinear_critical_speed(m, "continuation", v_linear=v_lin, options=opt),
           "sweep": nonlinear_critical_speed(m, "sweep", v_linear=v_lin, options=opt)}
    w = assemble(cooperrider.wheelset(), 30.0)
    for method in ("sweep", "continuation"):
        out[f"cooperrider wheelset {method}"] = nonlinear_critical_speed(w, method, v_start=60.0, options=opt)
    return out


def wheelset_workers(eps: float) -> dict:
    """tests/test_parallel_search.py: the Cooperrider wheelset with 2 workers (run with --jobs 1: the
    searches start processes of their own)."""
    w = assemble(cooperrider.wheelset(), 30.0)
    opt = _perturbed(WS_OPT, eps)
    return {f"{method} 2 workers": nonlinear_critical_speed(w, method, v_start=60.0, options=opt, workers=2)
            for method in ("sweep", "continuation")}


def wheelset_resumed(eps: float) -> dict:
    """tests/test_stability.py::test_a_bracket_that_still_hunts_at_the_reference_step_resumes_the_continuation:
    the hunting state at 44 m/s (1 ms implicit step, from the run at 50 m/s), then the continuation
    resumed at 0.25 ms from 44 m/s."""
    from railmbs.stability import disturbed_everywhere
    from railmbs.stability.continuation import resume_continuation
    from railmbs.stability.runs import CriticalSpeedResult, Runner

    m = _s1002_wheelset()
    coarse, ref_opt = replace(WS_OPT, solver="implicit", step=1e-3), replace(WS_OPT, solver="implicit", step=2.5e-4)
    r = Runner(m, "ws.y", coarse, CriticalSpeedResult(math.nan, math.nan, "", 1.0))
    x50 = r.run(50.0, disturbed_everywhere(m, 4.5e-3 * (1.0 + eps)))[2]
    st, _, x44, _ = r.run(44.0, x50)
    res = CriticalSpeedResult(math.nan, math.nan, "continuation", WS_OPT.resolution)
    resume_continuation(Runner(m, "ws.y", ref_opt, res), 44.0, x44)
    return {f"resumed from 44 m/s ({st} there)": res}


def regression_rows(eps: float) -> dict:
    """tests/test_reference_vn.py::test_regression_rows_marked_ci_are_reproduced."""
    import pandas as pd

    from railmbs.study import StudySpec, VehicleCase, run_study

    rows = pd.read_csv("tests/data/reference_vn/regression.csv", comment="#", keep_default_na=False)
    rows = rows[rows["ci"] == "yes"]
    out = {}
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as tmp:
        for i, row in rows.reset_index(drop=True).iterrows():
            opts = json.loads(row["options"])
            opts["disturbance"] = CriticalSpeedOptions().disturbance * (1.0 + eps)
            spec = StudySpec((VehicleCase(row["target"], row["vehicle"], tuple(json.loads(row["params"]).items())),),
                             (row["track"],), (row["method"],), options=tuple(opts.items()), name=f"row{i}")
            t = run_study(spec, Path(tmp) / f"row{i}", executor="serial").table.iloc[0]
            out[f"{row['vehicle']} on {row['track']} (table {row['v_nonlinear_m_s']})"] = (
                float(t["v_nonlinear_m_s"]), t["status"])
    return out


def flanged_wickens(eps: float) -> dict:
    """tests/test_uq.py and tests/test_study.py: the flanged Wickens wheelset (v_n = V_c = 46.271 m/s, a
    Hopf point, no fold), 8 s and 2 s runs from 50 m/s."""
    m = assemble(cooperrider.wickens_a_flanged(), 40.0)
    out = {}
    for t_run, res in ((8.0, 0.1), (2.0, 0.5)):
        opt = _perturbed(CriticalSpeedOptions(t_run=t_run, speed_step=2.0, resolution=res, v_min=10.0), eps)
        out[f"{t_run:g} s runs"] = nonlinear_critical_speed(m, "continuation", v_start=50.0, options=opt)
    return out


CASES = {"truck_auto_step": truck_auto_step, "flanged_wickens": flanged_wickens, "wheelset_methods": wheelset_methods,
         "wheelset_workers": wheelset_workers, "wheelset_resumed": wheelset_resumed,
         "regression_rows": regression_rows}


def _one(case: str, eps: float) -> tuple[str, float, dict, float]:
    t0 = time.perf_counter()
    res = CASES[case](eps)
    vals = {k: (v if isinstance(v, tuple) else
                (float(v.v_nonlinear), v.status if v.status != "failed" else f"failed: {v.message}"))
            for k, v in res.items()}
    return case, eps, vals, time.perf_counter() - t0


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", nargs="*", default=list(CASES), choices=list(CASES))
    ap.add_argument("--eps", type=lambda t: [float(v) for v in t.split(",")],
                    default=[0.0, 1e-12, -1e-12, 1e-10, -1e-10],
                    help="relative changes of the start disturbance, comma-separated (--eps=-1e-12,1e-12)")
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args(argv)
    from joblib import Parallel, delayed

    done = Parallel(n_jobs=a.jobs)(delayed(_one)(c, e) for c in a.case for e in a.eps)
    for case in a.case:
        rows = [d for d in done if d[0] == case]
        print(f"\n{case} ({sum(d[3] for d in rows):.0f} s of searches)")
        for key in rows[0][2]:
            got = [(e, *vals[key]) for _, e, vals, _ in rows]
            vs = [v for _, v, _ in got if math.isfinite(v)]
            spread = max(vs) - min(vs) if vs else math.nan
            print(f"  {key}: spread {spread:.4f} m/s; " +
                  ", ".join(f"{e:+.0e}: {v:.4f} {s}" for e, v, s in got))


if __name__ == "__main__":
    main()

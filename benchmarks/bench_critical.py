"""Critical-speed benchmark (run on demand: ``python benchmarks/bench_critical.py [wheelset|truck]``).

Wall time and simulated seconds of the nonlinear critical speed by each method at 0.1 m/s
resolution:

* ``wheelset``: the Cooperrider wheelset on its primary suspension (kinematic contact, DOPRI5);
* ``flanged``: Wickens case A with a flange stop (v_n = V_c = 46.271 m/s in closed form; seconds);
* ``truck`` (default): the Cooperrider truck on straight track as in the reference test
  (tests/test_cooperrider_reference.py): DYTSI's RSGEO table, elastic Hertz contact, the DTU code's
  G = E/(2(1-nu)), implicit solver with a 2.5e-4 s step; plus continuation from 90 m/s with every
  hunting run sustained for 16 s (the setting that rejects motions lingering near the fold).

``orbit`` (periodic orbits by shooting and continuation) runs beside the run-based methods on each
model (on the truck with the RSGEO table smoothed over 0.1 mm, ``smoothing=1e-4``): its runs are
one-period shooting runs, so compare simulated seconds and wall time.

The baseline printed alongside is one linear-critical-speed scan of the same model, timed in the
same run; every method's wall time is also given as a multiple of it.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from railmbs.engine import assemble
from railmbs.stability import (
    CriticalSpeedOptions,
    OrbitOptions,
    ShootingOptions,
    linear_critical_speed,
    nonlinear_critical_speed,
)
from railmbs.vehicle.loader import load_script


def main(which: str = "truck") -> None:
    cr = load_script(Path(__file__).parents[1] / "vehicles" / "cooperrider.py")
    if which == "flanged":
        veh = cr.wickens_a_flanged()
        opt = CriticalSpeedOptions(t_run=8.0, speed_step=2.0, resolution=0.1, ramp_rates=(-0.4, -0.2, -0.1))
        starts = {"continuation": 50.0, "sweep": 50.0, "ramping": 50.0, "orbit": 48.0}
        orbit = OrbitOptions(shooting=ShootingOptions(step=1e-4), seed_speeds=(48.0,), seed_amplitudes=(12e-3,),
                             v_min=45.0, v_max=50.0)
    elif which == "wheelset":
        veh = cr.wheelset()
        opt = CriticalSpeedOptions(resolution=0.1, speed_step=10.0, t_run=3.0, max_extensions=3, v_min=20.0)
        starts = {"continuation": None, "sweep": None, "ramping": None, "orbit": 60.0}
        orbit = OrbitOptions(seed_speeds=(60.0, 50.0), seed_time=3.0, v_min=35.0, v_max=62.0)
    else:
        veh = cr.truck(table="rsgeo", G=cr.DYTSI_G)
        opt = CriticalSpeedOptions(resolution=0.1, speed_step=5.0, v_min=20.0, solver="implicit", step=2.5e-4)
        starts = {"continuation": 115.0, "sweep": 115.0, "ramping": 115.0, "orbit": 65.0}
        orbit = OrbitOptions(seed_speeds=(65.0,), seed_amplitudes=(7.5e-3,), seed_time=6.0, v_min=45.0, v_max=66.0,
                             max_points=48)
    cases = [(m, m, v, opt) for m, v in starts.items()]
    if which == "truck":
        cases.append(("cont. 16 s", "continuation", 90.0,
                      CriticalSpeedOptions(resolution=0.1, speed_step=5.0, v_min=20.0, solver="implicit", step=2.5e-4,
                                           t_sustain=16.0)))
    model = assemble(veh, 30.0)
    # the orbit method runs on the RSGEO table smoothed over 0.1 mm (ContactTable.smoothed)
    orbit_model = assemble(cr.truck(table="rsgeo", G=cr.DYTSI_G, smoothing=1e-4), 30.0) if which == "truck" else model
    t0 = time.perf_counter()
    lin = linear_critical_speed(model, 20.0, 160.0, n=29)
    t_lin = time.perf_counter() - t0
    print(f"{veh.name}: {lin.message}; eigenvalue scan (baseline) {t_lin:.2f} s wall")
    for label, method, v_start, o in cases:
        res = nonlinear_critical_speed(orbit_model if method == "orbit" else model, method, v_start=v_start,
                                       v_linear=lin.v_linear, options=o, orbit=orbit)
        wall, sim = res.run["wall_s"], res.run["simulated_s"]
        runs = res.run.get("orbit_runs", len(res.speeds))
        print(f"  {label:12s}: v_n {res.v_nonlinear:7.2f} m/s ({res.status}); {runs} runs, "
              f"{sim:.0f} s simulated, wall {wall:.0f} s = {wall / t_lin:.1f} x baseline "
              f"({sim / wall:.2f} sim-s/wall-s); {res.message}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "truck")

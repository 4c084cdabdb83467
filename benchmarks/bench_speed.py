"""Simulation speed and the implicit step-size study (run on demand: ``python benchmarks/bench_speed.py
[truck|car|all] [--quick]``).

For the Cooperrider truck and car (published model: RSGEO table, elastic Hertz contact, SHE) hunting
on straight track at 120 m/s and in the R = 1800 m curve (cant 52.3 mm) at 40 m/s:

1. a state on the limit cycle (8 s from a 4.5 mm disturbance, implicit 2.5e-4 s);
2. from it, 3 s by DOPRI5 at rtol 1e-8 (the reference) and by the implicit solver at steps of 0.25,
   0.5, 1 and 2 ms; envelope (half the peak-to-peak of the leading wheelset's lateral displacement over
   the last 2 s) and hunting frequency (zero crossings) against the reference;
3. the same implicit runs on the baseline layout kept in the code (one wheel-rail object per wheelset,
   Jacobian by Exudyn's numerical differentiation: ``assemble(..., wheel_rail_objects="wheelset")``);
4. simulated seconds per wall second of each, and the ratios new / baseline measured in this process.

Targets (issue 15; benchmark figures, not tests): car >= 5 and truck >= 10 simulated s per wall s on
straight track with the envelope within 0.5 % of the DOPRI5 reference.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from railmbs.engine import assemble, simulate
from railmbs.engine.stepsize import envelope_and_frequency
from railmbs.track import CircularCurve, Route
from railmbs.vehicle.loader import load_script

STEPS = (2.5e-4, 5e-4, 1e-3, 2e-3, 3e-3, 4e-3)
T_RUN = 3.0  # s from the cycle state
CASES = {"straight": (None, 120.0), "R1800": (Route((CircularCurve(1e5, 1800.0, superelevation=0.0523),)), 40.0)}


def timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def study(name: str, build, case: str, quick: bool = False) -> None:
    route, V = CASES[case]
    new = assemble(build(), V, route=route)
    base = assemble(build(), V, route=route, wheel_rail_objects="wheelset")
    ws = next(n for n in new.coordinate_names if "leading wheelset" in n and n.endswith(".y"))
    x0 = new.disturbed_state(**{ws.replace(".y", "__y"): 4.5e-3})
    on_cycle = simulate(new, 8.0, x0, speed=V, solver="implicit", max_step=2.5e-4)
    xs = on_cycle.final_state
    print(f"\n{name}, {case} at {V:g} m/s: state after 8 s from 4.5 mm: {on_cycle.status}, "
          f"envelope {envelope_and_frequency(on_cycle, ws, 2.0)[0] * 1e3:.3f} mm")
    ref, w_ref = timed(lambda: simulate(new, T_RUN, xs, speed=V, solver="dopri5", rtol=1e-8, atol=1e-10,
                                        max_step=1e-3, output_step=0.002))
    e0, f0 = envelope_and_frequency(ref, ws, 2.0)
    print(f"  DOPRI5 rtol 1e-8: {T_RUN / w_ref:6.2f} sim-s/wall-s, envelope {e0 * 1e3:.4f} mm, {f0:.4f} Hz")
    print("  step (ms) | sim-s/wall-s new | baseline | ratio | envelope vs DOPRI5 | frequency vs DOPRI5")
    for h in STEPS[:2] if quick else STEPS:
        tr, w = timed(lambda h=h: simulate(new, T_RUN, xs, speed=V, solver="implicit", max_step=h, output_step=0.002))
        trb, wb = timed(lambda h=h: simulate(base, T_RUN, xs, speed=V, solver="implicit", max_step=h,
                                             output_step=0.002))
        e, f = envelope_and_frequency(tr, ws, 2.0)
        eb, _ = envelope_and_frequency(trb, ws, 2.0)
        print(f"  {h * 1e3:9.2f} | {T_RUN / w:16.2f} | {T_RUN / wb:8.2f} | {wb / w:5.2f} | {(e / e0 - 1):+17.3%} | "
              f"{(f / f0 - 1):+.3%}   ({tr.status}; baseline envelope {(eb / e0 - 1):+.3%})")


def main(which: str = "all", quick: bool = False) -> None:
    cr = load_script(Path(__file__).parents[1] / "vehicles" / "cooperrider.py")
    vehicles = {"truck": cr.truck, "car": cr.car}
    for name, build in vehicles.items():
        if which in (name, "all"):
            for case in CASES:
                study(f"Cooperrider {name}", build, case, quick)


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    main(args[0] if args else "all", "--quick" in sys.argv)

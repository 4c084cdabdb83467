"""Track benchmark (run on demand: ``python benchmarks/bench_track.py [--short]``).

Wall time of the Cooperrider truck (S1002/UIC60, SHE creep, kinematic normal forces) at 40 m/s on
the five-objects route, 500 m straight + 100 m clothoid + 500 m circular curve (R = 1800 m, 2 deg
cant), against the same length of straight track in the same process; printed as a ratio. The
route costs one track-geometry lookup per wheelset and one inertial load per body and call. The
flexible track (illustrative values: 200 kg, 40 MN/m, 200 kN s/m laterally per wheelset; the truck
has quasi-static normal forces, so no vertical track mass) adds one DOF per wheelset and a stiff
track mode. ``--short`` runs a tenth of the length.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

from railmbs.engine import assemble, simulate
from railmbs.track import CircularCurve, FlexibleTrack, Route, Straight, Transition
from railmbs.vehicle.loader import load_script

V = 40.0


def run(route: Route | None, length: float) -> tuple[float, str]:
    coop = load_script(Path(__file__).parents[1] / "vehicles" / "cooperrider.py")
    model = assemble(coop.truck(table="railmbs", G=coop.G_PHYSICAL, normal="kinematic", table_dy=1e-4), V, route=route)
    t0 = time.perf_counter()
    tr = simulate(model, length / V, output_step=0.05)
    return time.perf_counter() - t0, tr.status


def main(scale: float = 1.0) -> None:
    h = 1.5 * math.sin(math.radians(2.0))
    st, tc, cc = 500.0 * scale, 100.0 * scale, 500.0 * scale
    length = st + tc + cc
    sections = (Straight(st), Transition(tc), CircularCurve(cc, 1800.0, h))
    flex = FlexibleTrack(200.0, 4e7, 2e5)
    t_straight, s1 = run(None, length)
    t_route, s2 = run(Route(sections), length)
    t_flex_straight, s3 = run(Route.straight(flexible=flex), length)
    t_flex, s4 = run(Route(sections, flexible=flex), length)
    print(f"Cooperrider truck at {V} m/s over {length:g} m ({length / V:g} s simulated); ratio to rigid straight")
    print(f"  rigid straight track        {t_straight:8.1f} s wall  ({s1})  1.00")
    print(f"  rigid ST + TC + CC          {t_route:8.1f} s wall  ({s2})  {t_route / t_straight:.2f}")
    print(f"  flexible straight track     {t_flex_straight:8.1f} s wall  ({s3})  {t_flex_straight / t_straight:.2f}")
    print(f"  flexible ST + TC + CC       {t_flex:8.1f} s wall  ({s4})  {t_flex / t_straight:.2f}")


if __name__ == "__main__":
    main(0.1 if "--short" in sys.argv else 1.0)

"""The Cooperrider truck entering a curve: straight track, clothoid, circular curve with cant.

Run: ``python examples/curving_truck.py`` (about half a minute). Prints the cant deficiency, the
wheelsets' lateral position and yaw in the curve, and the stationary curving
state found from the run's end; writes ``curving.png`` (lateral displacement over the route) into
``--out DIR`` (default ``curving_truck/``).
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from railmbs.engine import accelerations, assemble, simulate, steady_state  # noqa: E402
from railmbs.track import CircularCurve, Route, Straight, Transition, cant_deficiency  # noqa: E402
from railmbs.vehicle.loader import load_vehicle  # noqa: E402

HERE = Path(__file__).parent


def main(speed: float = 30.0, radius: float = 1800.0, cant_deg: float = 2.0, out: Path = Path("."),
         t_end: float = 5.0):
    h = 1.5 * math.sin(math.radians(cant_deg))  # superelevation (m) on a 1.5 m cant base
    route = Route((Straight(20.0), Transition(60.0), CircularCurve(1000.0, radius, h)))
    print(f"R = {radius:g} m, h = {h * 1e3:.1f} mm: cant deficiency {cant_deficiency(radius, speed, h) * 1e3:.1f} mm "
          f"at {speed:g} m/s")
    vehicle = load_vehicle(str(HERE.parent / "vehicles" / "cooperrider.py") + ":truck", normal="kinematic",
                           table="railmbs", G=2.1e11 / (2 * 1.27), table_dy=1e-4)  # our table, shear modulus
    model = assemble(vehicle, speed, route=route)
    tr = simulate(model, t_end, output_step=0.01)
    print(f"run: {tr.status}, {tr.position[-1]:.0f} m travelled")
    q, v = steady_state(model, position=tr.position[-1], state=tr.final_state)
    residual = abs(accelerations(model, list(q) + list(v))[model.free]).max()
    fig, ax = plt.subplots(figsize=(7, 3.5))
    for ws in vehicle.wheelsets:
        ax.plot(tr.position, tr[ws.name + ".y"] * 1e3, label=f"{ws.name} (vehicle frame)")
        y = q[model.index(ws.name + ".y")]
        y_rel = model.elements[ws.name].relative_y(0.0, y)  # relative to the track under the wheelset
        print(f"{ws.name}: y = {y * 1e3:.3f} mm, yaw = {q[model.index(ws.name + '.yaw')] * 1e3:.3f} mrad in the "
              f"vehicle frame; {y_rel * 1e3:.3f} mm relative to the track under it")
    print(f"stationary curving state: residual {residual:.2g} m/s^2")
    ax.set_xlabel("route position s (m)")
    ax.set_ylabel("lateral displacement (mm)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "curving.png", dpi=120)
    plt.close(fig)
    return tr, residual


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("curving_truck"), help="output folder (made if missing)")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    main(out=args.out)

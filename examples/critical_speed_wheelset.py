"""Linear and nonlinear critical speed of the Cooperrider wheelset, with the library API.

Run: ``python examples/critical_speed_wheelset.py [--out DIR]`` (about a minute). Writes
``bifurcation.png`` and ``locus.png`` into ``DIR`` (default ``critical_speed_wheelset/``).
"""

from __future__ import annotations

from pathlib import Path

from railmbs.engine import assemble
from railmbs.plots import plot_bifurcation, plot_root_locus
from railmbs.stability import CriticalSpeedOptions, bifurcation_diagram, linear_critical_speed, nonlinear_critical_speed
from railmbs.vehicle.loader import load_vehicle

HERE = Path(__file__).parent


def main(resolution: float = 0.5, t_run: float = 3.0, out: Path = Path(".")):
    vehicle = load_vehicle(str(HERE.parent / "vehicles" / "cooperrider.py") + ":wheelset", mu=0.15)
    model = assemble(vehicle, 30.0)
    lin = linear_critical_speed(model, 20.0, 160.0, n=29)
    print(lin.message)
    opt = CriticalSpeedOptions(resolution=resolution, speed_step=10.0, t_run=t_run, max_extensions=3)
    res = nonlinear_critical_speed(model, "continuation", v_linear=lin.v_linear, options=opt)
    print(f"v_n = {res.v_nonlinear:.2f} m/s ({res.status}: {res.message})")
    diagram = bifurcation_diagram(model, 40.0, 160.0, speed_step=20.0, options=opt)
    plot_bifurcation(diagram, out / "bifurcation.png", title=vehicle.name)
    plot_root_locus(lin, out / "locus.png", title=vehicle.name)
    return lin, res


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("critical_speed_wheelset"), help="output folder (made if missing)")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    main(out=args.out)

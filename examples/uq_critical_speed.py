"""Uncertainty of critical speeds, two studies (railmbs.uq):

1. The dry-friction UQ wheelset (vehicles/uq_wheelset.py): the distribution of its linear critical
   speed when the lateral spring stiffness K_s is uncertain (uniform +-20 %), by Monte Carlo (the
   study of the UQ paper) and by a polynomial chaos expansion of the same quantity.
2. The Cooperrider truck (published model, RSGEO table smoothed over 0.1 mm) with uncertain primary
   lateral and longitudinal stiffnesses K1, K2 and yaw-damper coefficient D6 (uniform +-10 %): a chaos
   expansion of its linear critical speed (``--truck linear``, minutes) or of its nonlinear critical
   speed by periodic orbits (``--truck orbit``, 6-13 min per evaluation; order 1 = 8 evaluations),
   with Sobol indices.

    python examples/uq_critical_speed.py [--out uq_out] [--workers 2] [--truck linear|orbit|none]
                                         [--order 1] [--samples 2000]

Truck evaluations are stored under OUT/truck_<quantity> (resumable). Writes
``OUT/wheelset_v_linear.png`` and ``OUT/truck_<quantity>.png`` and prints the statistics.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from railmbs.vehicles import cooperrider as coop

from railmbs import uq
from railmbs.friction_wheelset import FrictionWheelset

#: the truck's orbit search (as the README's truck command): seeded at 65 m/s from 7.5 mm, 6 s runs
TRUCK_ORBIT_OPTIONS = {"v_start": 65.0, "seed_speeds": (65.0,), "disturbance": 7.5e-3, "t_run": 6.0, "v_min": 45.0,
                       "v_max": 66.0, "hopf": False}
TRUCK_LINEAR_OPTIONS = {"v_min": 10.0, "v_max": 160.0}


def truck_parameters(fraction: float = 0.1) -> list:
    return [uq.relative("primary_lateral_stiffness", coop.K1, fraction, "N/m"),
            uq.relative("primary_longitudinal_stiffness", coop.K2, fraction, "N/m"),
            uq.relative("yaw_damping", coop.D6, fraction, "N s/m")]


def wheelset_study(samples: int, seed: int = 0) -> tuple:
    """(Monte Carlo result, chaos result) of the UQ wheelset's linear critical speed (m/s)."""
    params = [uq.relative("Ks", FrictionWheelset().Ks, 0.2, "N/m")]

    def v_linear(Ks):
        return FrictionWheelset(Ks=Ks).linear_critical_speed(50.0, 200.0, 16)

    mc = uq.monte_carlo(v_linear, params, samples, seed=seed)
    chaos = uq.chaos_with_convergence(v_linear, params, orders=range(1, 8), tol=1e-4)
    return mc, chaos


def truck_study(quantity: str, out: Path, order: int, workers: int):
    """Chaos expansion of the truck's ``quantity`` (v_linear or v_nonlinear by orbits)."""
    search, opts = ("linear", TRUCK_LINEAR_OPTIONS) if quantity == "v_linear" else ("orbit", TRUCK_ORBIT_OPTIONS)
    model = uq.CriticalSpeedModel("cooperrider:truck", method=search, params={"smoothing": 1e-4}, options=opts,
                                  quantity=quantity, store=out, executor="local", workers=workers)
    params = truck_parameters()
    if quantity == "v_linear":
        return uq.chaos_with_convergence(model, params, orders=range(1, order + 1), tol=1e-3), model
    return uq.polynomial_chaos(model, params, order), model


def _plot_wheelset(mc, chaos, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from scipy.stats import gaussian_kde

    fig, ax = plt.subplots(figsize=(6.5, 4))
    v = mc.values[np.isfinite(mc.values)]
    ax.hist(v, bins=40, density=True, alpha=0.5, label=f"Monte Carlo ({v.size} eigenvalue searches)")
    s = chaos.sample(100_000)
    grid = np.linspace(s.min(), s.max(), 300)
    ax.plot(grid, gaussian_kde(s)(grid), "C1", label=f"chaos order {chaos.order} ({chaos.n_evaluations} evaluations)")
    ax.set_xlabel("linear critical speed of the UQ wheelset (m/s)")
    ax.set_ylabel("probability density (s/m)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("uq_out"))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--truck", choices=("linear", "orbit", "none"), default="linear")
    ap.add_argument("--order", type=int, default=3, help="truck: highest chaos order (orbit: the order)")
    ap.add_argument("--samples", type=int, default=2000, help="Monte Carlo samples of the wheelset")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    mc, chaos = wheelset_study(args.samples)
    print(f"UQ wheelset, K_s uniform +-20 %: v_linear mean {mc.mean:.3f} m/s (99 % interval {mc.mean_interval[0]:.3f}-"
          f"{mc.mean_interval[1]:.3f}), std {mc.std:.3f} m/s ({mc.std_interval[0]:.3f}-{mc.std_interval[1]:.3f}), "
          f"5/50/95 % {mc.quantiles[0.05][0]:.2f}/{mc.quantiles[0.5][0]:.2f}/{mc.quantiles[0.95][0]:.2f} m/s "
          f"from {mc.n_evaluations} runs; chaos order {chaos.order}: mean {chaos.mean:.3f}, std {chaos.std:.3f} m/s "
          f"from {chaos.n_evaluations} evaluations")
    _plot_wheelset(mc, chaos, args.out / "wheelset_v_linear.png")
    if args.truck == "none":
        return
    quantity = "v_linear" if args.truck == "linear" else "v_nonlinear"
    res, model = truck_study(quantity, args.out / f"truck_{quantity}", args.order, args.workers)
    print(f"Cooperrider truck, K1, K2, D6 uniform +-10 %, {quantity}: {res.status} ({res.message}); mean "
          f"{res.mean:.3f} m/s, std {res.std:.3f} m/s")
    for n in res.names:
        print(f"  {n}: Sobol first {res.sobol_first[n]:.3f}, total {res.sobol_total[n]:.3f}")
    if res.expansion is not None:
        from railmbs.uq.plots import plot_sobol

        spec = uq.UQSpec(f"truck {quantity}", "chaos", quantity, "cooperrider:truck", tuple(truck_parameters()))
        plot_sobol(res, spec, args.out / f"truck_{quantity}.png")
    for r in model.rows:
        print(f"  {r['params']}: v_linear {r['v_linear_m_s']:.2f}, v_n {r['v_nonlinear_m_s']:.3f} m/s, {r['status']}")


if __name__ == "__main__":
    main()

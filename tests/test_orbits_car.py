"""v_n of the Cooperrider car (published model, n = 66) by orbits: the targeted search, whose stable
branch ends at a Neimark-Sacker point, decided by long runs below it (railmbs.stability.stable_end),
against 30 s holds at constant speed (docs/validation.md: the flange cycle is kept at 57.90 m/s and
lost at 57.75 m/s)."""

import pytest

from railmbs.engine import assemble
from railmbs.stability import CriticalSpeedOptions, OrbitOptions, ShootingOptions, nonlinear_critical_speed

HOLDS = (57.75, 57.90)  # m/s: 30 s holds from the stable orbit lose the cycle at the first, keep it at the second


@pytest.mark.slow
@pytest.mark.validation  # on demand: about 17 min on 2 workers; measured results in its docstring
def test_car_v_n_by_orbits_ends_at_a_neimark_sacker_point_and_runs_below_die(cooperrider):
    """Table smoothed over 0.1 mm; a continuation from 7.5 mm at 65 m/s (2 m/s steps, 6 s runs, implicit,
    automatic step) hunts down to 59 m/s; the branch through its hunting state at 61 m/s, followed down,
    turns at 57.676 m/s on its unstable part; its stable part ends at a Neimark-Sacker point at
    57.783 m/s, and two 20 s runs 0.5 m/s below it from the stable orbit next to it (7.70 mm), kicked
    +-0.5 mm, die out (the unstable orbit at 57.68 m/s departs at 0.50 1/s): v_n = 57.783 m/s, between
    the holds. Measured: 37 orbits, 5 064 runs, 739 s on 2 workers (benchmarks/bench_orbit.py --case
    car, the same options: 1 030 s)."""
    model = assemble(cooperrider.car(smoothing=1e-4), 65.0)
    runs = CriticalSpeedOptions(t_run=6.0, v_min=45.0, speed_step=2.0, disturbance=7.5e-3, solver="implicit",
                                step="auto")
    orbit = OrbitOptions(search="targeted", seed_time=6.0, v_min=45.0, v_max=66.0, seed_speeds=(), seed_amplitudes=(),
                         max_switches=0, shooting=ShootingOptions(workers=2))
    res = nonlinear_critical_speed(model, "orbit", v_start=65.0, options=runs, orbit=orbit)
    print(res.message)
    assert res.status == "converged", res.message
    assert HOLDS[0] - 0.05 <= res.v_nonlinear <= HOLDS[1]  # holds: implicit 2 ms; orbits: RK44 0.25 ms
    assert "neimark-sacker" in res.message and "both die out" in res.message
    below = res.run["end_by_runs"]
    assert [r["verdict"] for r in below] == ["decayed", "decayed"]
    assert all(r["speed_m_s"] < res.v_nonlinear for r in below)
    assert res.resolution == pytest.approx(0.5)

"""The implicit (generalized-alpha, fixed step) solver against the reference ODE and against DOPRI5."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from test_curving import _no_spin_angles, _two_axle_car
from test_engine_closed_forms import BOGIE, BOGIE_ORDER, _bogie_model

from railmbs import reference as ref
from railmbs.engine import assemble, simulate
from railmbs.stability import CriticalSpeedOptions
from railmbs.track import Route, balance_speed


def _bogie_error(h: float) -> float:
    m = _bogie_model()
    x0 = m.disturbed_state(**{"frame wheelset 1__y": 1e-4})
    tr = simulate(m, 1.0, x0, speed=30.0, solver="implicit", max_step=h, rtol=1e-10, atol=1e-14)
    assert tr.status == "completed", tr.message
    A = ref.first_order(*ref.bogie_matrices(BOGIE, 30.0))
    z0 = np.zeros(12)
    z0[0] = 1e-4
    sol = solve_ivp(lambda t, z: A @ z, (0, 1.0), z0, t_eval=tr.t, rtol=1e-11, atol=1e-16)
    return max(float(np.max(np.abs(sol.y[k] - tr[name]))) for k, name in enumerate(BOGIE_ORDER))


def test_implicit_solver_converges_to_the_reference_bogie_at_second_order():
    """Linear conical bogie at 30 m/s, 0.1 mm disturbance: the error against the numpy reference
    falls by 4 when the step halves (generalized-alpha is second order)."""
    e1, e2 = _bogie_error(2e-3), _bogie_error(1e-3)
    print(f"max error: h = 2 ms {e1:.3e} m, h = 1 ms {e2:.3e} m, ratio {e1 / e2:.2f}")
    assert 3.5 < e1 / e2 < 4.5
    assert e2 < 0.01 * 1e-4


def test_implicit_solver_keeps_the_stationary_curving_state():
    """The case where Exudyn's DOPRI5 drifts (held car-body roll under lateral primary forces, see
    test_curving.py): the implicit solver keeps the stationary curving state."""
    R, h = 800.0, 0.10
    m = assemble(_two_axle_car(), 0.7 * balance_speed(R, h), route=Route.constant_curve(R, h))
    state = m.state_vector()
    tr = simulate(m, 1.0, state=state, output_step=0.1, solver="implicit", max_step=1e-3)
    assert tr.success
    drift = np.max(np.abs(tr.final_state[:m.n_coordinates] - state[:m.n_coordinates])[_no_spin_angles(m)])
    print(f"drift {drift:.3g} m")
    assert drift < 1e-8


def test_implicit_solver_matches_dopri5_on_the_hunting_cooperrider_truck(cooperrider):
    """S1002/UIC60 truck, elastic contact, 70 m/s, 3 mm disturbance of the leading wheelset: the
    oscillation envelope over 0.5-1.0 s with a 2.5e-4 s implicit step agrees with DOPRI5 (rtol 1e-6)."""
    m = assemble(cooperrider.truck(table="railmbs", G=cooperrider.G_PHYSICAL, table_dy=2e-5, two_point=False), 70.0)
    x0 = m.disturbed_state(**{"truck leading wheelset__y": 3e-3})
    env = {}
    for solver, h in (("dopri5", 0.01), ("implicit", 2.5e-4)):
        tr = simulate(m, 1.0, x0, speed=70.0, solver=solver, max_step=h, output_step=0.002)
        assert tr.success, tr.message
        y = tr["truck leading wheelset.y"]
        env[solver] = 0.5 * np.ptp(y[tr.t >= 0.5])
    dev = env["implicit"] / env["dopri5"] - 1
    print(f"envelope DOPRI5 {env['dopri5'] * 1e3:.4f} mm, implicit {env['implicit'] * 1e3:.4f} mm ({dev:+.2%})")
    assert env["dopri5"] > 5e-4  # a real oscillation, not the centred state
    assert abs(dev) < 0.01


def test_bad_solver_settings_are_refused():
    m = _bogie_model()
    with pytest.raises(ValueError, match="solver"):
        simulate(m, 0.1, solver="rk4")
    with pytest.raises(ValueError, match="max_step.*s"):
        simulate(m, 0.1, solver="implicit", max_step=0.0)
    with pytest.raises(ValueError, match="solver"):
        CriticalSpeedOptions(solver="euler")
    with pytest.raises(ValueError, match="step.*s"):
        CriticalSpeedOptions(solver="implicit", step=-1e-3)


def test_implicit_solver_on_an_established_flange_contact_cycle(cooperrider):
    """Cooperrider S1002 wheelset (quasi-static contact) on its 6.3 mm flange cycle at 126.6 m/s: the
    implicit solver's amplitude converges with the step, to within 0.5 % of DOPRI5's. (Measured:
    6.3508 mm at 1e-4 s, 6.3654 mm at 2e-4 s, DOPRI5 6.3503 mm. With the spin as the Rxyz node's
    middle angle the two solvers differed by 0.75 %: 6.341 against 6.389 mm.)"""
    from railmbs.stability import disturbed_everywhere

    m = assemble(cooperrider.wheelset(), 126.61)
    cycle = simulate(m, 6.0, disturbed_everywhere(m, 4.5e-3), speed=126.61, output_step=0.005).final_state
    amp = {}
    for solver, h in (("dopri5", 0.01), ("implicit", 1e-4), ("implicit", 2e-4)):
        tr = simulate(m, 2.0, cycle, speed=126.61, solver=solver, max_step=h, output_step=0.002)
        assert tr.success, tr.message
        amp[(solver, h)] = 0.5 * np.ptp(tr["wheelset.y"][tr.t >= 1.0])
    ref_amp, fine, coarse = amp[("dopri5", 0.01)], amp[("implicit", 1e-4)], amp[("implicit", 2e-4)]
    print(f"flange cycle: DOPRI5 {ref_amp * 1e3:.4f} mm, implicit 1e-4 s {fine * 1e3:.4f} mm, "
          f"2e-4 s {coarse * 1e3:.4f} mm")
    assert ref_amp > 5e-3  # on the flange
    assert abs(fine / ref_amp - 1) < 0.005
    assert abs(fine - coarse) < 0.01 * fine

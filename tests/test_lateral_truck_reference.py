"""The nonlinear engine against the numpy reference: the lateral/yaw Cooperrider truck
(vehicles/cooperrider.py:lateral_truck) on our S1002/UIC60 table with quasi-static contact and
Shen-Hedrick-Elkins creep, and the same equations written as a plain ODE
(railmbs.reference.bogie_rhs: the suspension as numpy matrices, the wheel-rail forces of the Python
reference element). The truck hunts on a subcritical limit cycle of about 1 mm at 70 m/s, below its
Hopf point (80.4 m/s), so the comparison runs through the nonlinear range."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from railmbs import reference as ref
from railmbs.engine import assemble, linearise, simulate

V = 70.0
NAMES = ["frame wheelset 1.y", "frame wheelset 1.yaw", "frame wheelset 2.y", "frame wheelset 2.yaw", "frame.y",
         "frame.yaw"]  # the order of railmbs.reference.bogie_matrices


@pytest.fixture(scope="module")
def lateral(cooperrider):
    m = assemble(cooperrider.lateral_truck(), V)
    els = [m.elements["frame wheelset 1"], m.elements["frame wheelset 2"]]

    def contact(i, y, psi, yd, psid):
        F, M = els[i].evaluate(0.0, (0.0, y, 0.0), (0.0, 0.0, psi), (0.0, yd, 0.0), (0.0, 0.0, psid), record=False)
        return F[1], M[2]

    return m, ref.bogie_rhs(cooperrider.lateral_truck_data(), V, contact)


def test_nonlinear_time_history_matches_the_numpy_reference(lateral):
    m, f = lateral
    x0 = m.disturbed_state(**{"frame wheelset 1__y": 3e-3})
    z0 = np.zeros(12)
    z0[0] = 3e-3
    tr = simulate(m, 1.0, x0, speed=V, rtol=1e-8, atol=1e-11, output_step=0.01)
    sol = solve_ivp(f, (0.0, 1.0), z0, rtol=1e-8, atol=1e-11, method="DOP853")
    assert tr.status == "completed" and sol.success
    end = np.array([tr[n][-1] for n in NAMES])
    y = tr["frame wheelset 1.y"]
    print(f"end-state difference {np.abs(end - sol.y[:6, -1]).max():.2e}; amplitude 0.5-1 s "
          f"{0.5 * np.ptp(y[tr.t >= 0.5]) * 1e3:.3f} mm")
    assert 0.5 * np.ptp(y[tr.t >= 0.5]) > 0.5e-3  # still hunting: the run is nonlinear throughout
    assert np.abs(end - sol.y[:6, -1]).max() < 2e-8


def test_linearisation_matches_the_numpy_reference(lateral):
    """Exudyn's linearisation (wheel-rail forces included) against a central-difference Jacobian of
    the reference right-hand side at the centred state."""
    m, f = lateral
    lm = linearise(m, speed=V)
    assert [n for n in lm.state_names[:6]] == ["frame.y", "frame.yaw", *NAMES[:4]]
    h = 1e-7
    J = np.column_stack([(f(0.0, h * e) - f(0.0, -h * e)) / (2 * h) for e in np.eye(12)])
    ev_ref = np.sort_complex(np.linalg.eigvals(J))
    ev = np.sort_complex(lm.eigenvalues)
    assert np.abs(ev - ev_ref).max() / np.abs(ev_ref).max() < 1e-6
    assert ev.real.max() < 0  # linearly stable at 70 m/s: the hunting above is the subcritical cycle

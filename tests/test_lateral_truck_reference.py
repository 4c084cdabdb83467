"""The nonlinear engine against the numpy reference: the lateral/yaw Cooperrider truck
(vehicles/cooperrider.py:lateral_truck) on our S1002/UIC60 table with quasi-static contact and
Shen-Hedrick-Elkins creep, and the same equations written as a plain ODE
(railmbs.reference.bogie_rhs: the suspension as numpy matrices, the wheel-rail forces of
railmbs.reference_wheelrail, written again from the equations and sharing no code with the engine's
kernel or the contact library). The truck hunts on a subcritical limit cycle of about 1 mm at 70 m/s,
below its Hopf point (80.4 m/s), so the comparison runs through the nonlinear range."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from railmbs import reference as ref
from railmbs.engine import assemble, linearise, simulate

V = 70.0
NAMES = ["frame wheelset 1.y", "frame wheelset 1.yaw", "frame wheelset 2.y", "frame wheelset 2.yaw", "frame.y",
         "frame.yaw"]  # the order of railmbs.reference.bogie_matrices


def _pair(cooperrider, spin: bool):
    m = assemble(cooperrider.lateral_truck(spin=spin), V)
    wr = cooperrider.lateral_truck_wheel_rail()  # the independent wheel-rail forces, no engine code

    def contact(i, y, psi, yd, psid, beta_dot=None):
        Fy, Mz, Ms = wr.forces(V, y, psi, yd, psid, 0.0 if beta_dot is None else beta_dot)
        return (Fy, Mz) if beta_dot is None else (Fy, Mz, Ms)

    f = ref.bogie_rhs(cooperrider.lateral_truck_data(), V, contact, cooperrider.I_WS[1] if spin else None)
    return m, f


@pytest.fixture(scope="module", params=[False, True], ids=["spin held", "spin free"])
def lateral(cooperrider, request):
    return (*_pair(cooperrider, request.param), request.param)


def test_nonlinear_time_history_matches_the_numpy_reference(lateral):
    """With the spin free, the wheelsets' mean rolling speed drifts from the nominal one while they
    hunt (spin angle -0.089 rad after 1 s): the engine keeps the spin as a coordinate of its own, so
    the angle does not tilt the wheelset node's yaw axis (it did when the spin was the Rxyz node's
    middle angle, and DOPRI5 and the implicit solver then differed by 4 %)."""
    m, f, spin = lateral
    x0 = m.disturbed_state(**{"frame wheelset 1__y": 3e-3})
    z0 = np.zeros(16 if spin else 12)
    z0[0] = 3e-3
    tr = simulate(m, 1.0, x0, speed=V, rtol=1e-8, atol=1e-11, output_step=0.01)
    # the reference converged (rtol 1e-10: 7.5e-12 from rtol 1e-12, spin free); at rtol 1e-8 its own
    # error was what the comparison saw (2.05e-8 with scipy 1.17.1, numpy 2.4.6)
    sol = solve_ivp(f, (0.0, 1.0), z0, rtol=1e-10, atol=1e-13, method="DOP853")
    assert tr.status == "completed" and sol.success
    names = NAMES + (["frame wheelset 1.pitch", "frame wheelset 2.pitch"] if spin else [])
    end = np.array([tr[n][-1] for n in names])
    y = tr["frame wheelset 1.y"]
    print(f"end-state difference {np.abs(end[:6] - sol.y[:6, -1]).max():.2e}; amplitude 0.5-1 s "
          f"{0.5 * np.ptp(y[tr.t >= 0.5]) * 1e3:.3f} mm; spin angle {end[-1]:.4f}")
    assert 0.5 * np.ptp(y[tr.t >= 0.5]) > 0.5e-3  # still hunting: the run is nonlinear throughout
    assert np.abs(end[:6] - sol.y[:6, -1]).max() < 2e-8
    if spin:  # the spin angles (-0.09 rad) to a relative 1e-6
        assert np.abs(end[6:] - sol.y[6:8, -1]).max() < 1e-6 * np.abs(end[6:]).max()
        assert abs(end[-1]) > 0.05  # the spin angle has drifted far: the test would see a tilted axis
        imp = simulate(m, 1.0, x0, speed=V, solver="implicit", max_step=2.5e-5, output_step=0.01)
        assert abs(imp["frame wheelset 1.y"][-1] - sol.y[0, -1]) < 2e-7


def test_linearisation_matches_the_numpy_reference(lateral):
    """Exudyn's linearisation (wheel-rail forces included) against a central-difference Jacobian of
    the reference right-hand side at the centred state. With the spin free, the two spin-creep
    modes (-863.48 1/s) come out 2.1e-5 (relative) smaller in Exudyn: not the reference's difference
    step (stable to 1e-7 for steps of 1e-5 to 1e-7, one- or two-sided); cause not found. All other
    eigenvalues agree to 1e-6 of the largest."""
    m, f, spin = lateral
    lm = linearise(m, speed=V)
    n = 8 if spin else 6
    h = 1e-7
    J = np.column_stack([(f(0.0, h * e) - f(0.0, -h * e)) / (2 * h) for e in np.eye(2 * n)])
    ev_ref = np.sort_complex(np.linalg.eigvals(J))
    ev = np.sort_complex(lm.eigenvalues)
    fast = ev_ref.real < -500.0 if spin else np.zeros(ev.size, bool)  # the spin-creep pair
    assert np.abs(ev - ev_ref)[~fast].max() / np.abs(ev_ref[~fast]).max() < 1e-6
    assert np.all(np.abs(ev - ev_ref)[fast] < 5e-5 * np.abs(ev_ref[fast]))
    assert ev.real.max() < 1e-9  # linearly stable at 70 m/s: the hunting above is the subcritical cycle


@pytest.mark.parametrize("law", ["she", "kalker"])
@pytest.mark.parametrize("spin", [False, True], ids=["spin held", "spin free"])
def test_contact_forces_match_the_independent_reference(cooperrider, spin, law):
    """The engine's wheel-rail forces on one wheelset (lateral force, yaw moment, moment about the
    axle) against railmbs.reference_wheelrail at random states from the tread to hard flange contact
    with one wheel unloaded (|y| up to 9 mm, yaw 3 mrad, rates 0.1 m/s, 0.05 rad/s, spin 0.2 rad/s).
    Measured, Shen-Hedrick-Elkins: 1.4e-10 (force), 5.8e-10 (yaw moment), 4.6e-10 (axle moment) of the
    largest value; Kalker's linear law 7.5e-9 (unsaturated, it carries the rest fully): the engine's
    Hertz cache rounds B/A to 7 digits. Kalker's law is compared on the tread (|y| <= 4 mm) only:
    unsaturated, its flange creep forces exceed the normal load several times and the load transfer
    has no fixed point (the two codes stop at different iterates, 5 % apart). The reference found
    three defects, now mended: the quasi-static load transfer stopped after 3 fixed-point steps
    (2.5e-4 of the flange load, 90 N), the table's roll rate replaced the spin perturbation's roll
    component instead of adding to it, and the gyroscopic couple lacked the table's roll rate (up to
    a quarter of the yaw moment in flange contact) and was linear in the angles."""
    el = assemble(cooperrider.lateral_truck(law=law, spin=spin), V).elements["frame wheelset 1"]
    wr = cooperrider.lateral_truck_wheel_rail(law=law)
    rng = np.random.default_rng(1)
    worst, scale, lifted = np.zeros(3), np.zeros(3), 0
    y_max = 9e-3 if law == "she" else 4e-3  # unsaturated flange forces: see the docstring
    for _ in range(200):
        y, psi = rng.uniform(-y_max, y_max), rng.normal(0, 3e-3)
        yd, psid, bd = rng.normal(0, 0.1), rng.normal(0, 0.05), rng.normal(0, 0.2) if spin else 0.0
        axle = (-np.sin(psi), np.cos(psi))
        F, M = el.evaluate(0.0, (0.0, y, 0.0), (0.0, 0.0, psi), (0.0, yd, 0.0), (bd * axle[0], bd * axle[1], psid),
                           record=False)
        e = np.array([F[1], M[2], M[0] * axle[0] + M[1] * axle[1]])
        r = np.array(wr.forces(V, y, psi, yd, psid, bd))
        worst, scale = np.maximum(worst, np.abs(e - r)), np.maximum(scale, np.abs(e))
        lifted += min(p["N"] for p in wr.points(V, y, psi, yd, psid, bd)) == 0.0
    print(f"largest difference / largest value: {worst / scale}; states with a wheel unloaded: {lifted}")
    if law == "she":
        assert scale[0] > 3e5 and lifted > 5  # flange contact with a wheel unloaded was reached
    assert np.all(worst < 1e-8 * scale)

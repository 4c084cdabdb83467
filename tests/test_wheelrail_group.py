"""One Exudyn object for all wheel-rail contacts (WheelRailGroup) and the implicit step choice.

The group must give the forces of the per-wheelset objects it replaced (kept as
``assemble(..., wheel_rail_objects="wheelset")``), a Jacobian equal to finite differences of those
forces, the same linearisation and the same trajectories; the Python path (curves) must give the
same as before too."""

from __future__ import annotations

import numpy as np
import pytest

from railmbs.engine import assemble, choose_implicit_step, linearise, simulate
from railmbs.engine import wheelrail_kernel as wk
from railmbs.stability import CriticalSpeedOptions
from railmbs.track import CircularCurve, Route, parse_track

V = 120.0


@pytest.fixture(scope="module")
def trucks(cooperrider):
    spec = cooperrider.truck()
    return assemble(spec, V), assemble(spec, V, wheel_rail_objects="wheelset")


def _group_state(model, rng):
    """Group coordinates at the model's equilibrium plus random lateral, yaw and small vertical
    displacements and velocities."""
    group = model.info["wheel_rail"]
    q = np.zeros(group.dim)
    v = np.zeros(group.dim)
    for el, s in zip(group.elements, group.starts, strict=True):
        i0 = model.index(f"{el.wheelset.name}.x")
        q[s:s + 6] = model.equilibrium[i0:i0 + 6] + rng.normal(0, [1e-3, 3e-3, 5e-6, 1e-4, 0.0, 2e-3])
        q[s + 1] = rng.uniform(-7e-3, 7e-3)
        v[s:s + 6] = rng.normal(0, [0.01, 0.1, 0.005, 0.01, 0.0, 0.05])
    return q, v


def test_group_forces_equal_the_per_wheelset_objects(trucks):
    new, _ = trucks
    g = new.info["wheel_rail"]
    assert g.compiled and len(g.elements) == 2 and g.dim == 14  # 6 node coordinates + spin per wheelset
    rng = np.random.default_rng(1)
    worst = 0.0
    for _ in range(50):
        q, v = _group_state(new, rng)
        f = np.array(g.force(None, 0.0, 0, q, v))
        parts = [np.asarray(el.generic_user_function(None, 0.0, 0, q[s:s + d], v[s:s + d]))
                 for el, s, d in zip(g.elements, g.starts, g.dims, strict=True)]
        ref = np.concatenate(parts)
        assert np.max(np.abs(ref)) > 1e4  # loaded wheels
        worst = max(worst, float(np.max(np.abs(f - ref)) / np.max(np.abs(ref))))
    assert worst < 1e-12


def test_group_jacobian_equals_finite_differences_of_its_forces(trucks):
    new, _ = trucks
    g = new.info["wheel_rail"]
    rng = np.random.default_rng(2)
    q, v = _group_state(new, rng)
    f_q, f_v = 0.7, 0.003
    jac = g.jacobian(None, 0.0, 0, q, v, f_q, f_v)
    num = np.zeros_like(jac)
    for c in range(g.dim):
        for x, fac in ((q, f_q), (v, f_v)):
            h = 1e-7 * max(abs(x[c]), 1e-2)
            x0 = x[c]
            x[c] = x0 + h
            fp = np.array(g.force(None, 0.0, 0, q, v))
            x[c] = x0 - h
            fm = np.array(g.force(None, 0.0, 0, q, v))
            x[c] = x0
            num[:, c] -= fac * (fp - fm) / (2 * h)
    scale = np.max(np.abs(num))
    assert scale > 1e5
    assert np.max(np.abs(jac - num)) < 1e-5 * scale
    # block diagonal: no wheelset's forces depend on the other's coordinates
    assert np.all(jac[:7, 7:] == 0.0) and np.all(jac[7:, :7] == 0.0)


def test_linearisation_and_trajectory_equal_the_per_wheelset_layout(trucks):
    new, base = trucks
    a, b = linearise(new, speed=V), linearise(base, speed=V)
    ea, eb = np.sort_complex(a.eigenvalues), np.sort_complex(b.eigenvalues)
    # the hunting mode's real part (growth rate, 1/s) and its frequency
    assert a.max_real == pytest.approx(b.max_real, rel=1e-4, abs=1e-4)
    low_a = ea[np.abs(ea) < 200]
    low_b = eb[np.abs(eb) < 200]
    assert low_a.size == low_b.size and np.max(np.abs(low_a - low_b)) < 1e-3 * np.max(np.abs(low_a))
    x0 = new.disturbed_state(**{"truck leading wheelset__y": 3e-3})
    ta = simulate(new, 0.5, x0, speed=V, solver="implicit", max_step=2.5e-4, rtol=1e-9, atol=1e-11)
    tb = simulate(base, 0.5, x0, speed=V, solver="implicit", max_step=2.5e-4, rtol=1e-9, atol=1e-11)
    i = new.index("truck leading wheelset.y")
    assert np.ptp(ta.q[:, i]) > 1e-3
    assert np.max(np.abs(ta.q[:, i] - tb.q[:, i])) < 1e-8  # m, Newton tolerance level


@pytest.mark.parametrize("route", [
    Route((CircularCurve(1e5, 1800.0, superelevation=0.0523),)),
    parse_track("entry:R=600,h=0.1,ST=30,TC=40,CC=200"),
], ids=["curve", "entry"])
def test_compiled_curve_path_equals_the_python_path(cooperrider, route):
    """On curves the kernel samples the track tables itself; forces equal the Python path (per
    element, TrackSampler in Python) at states spread over the route, and so does a trajectory."""
    spec = cooperrider.truck()
    new = assemble(spec, 30.0, route=route)
    base = assemble(spec, 30.0, route=route, wheel_rail_objects="wheelset")
    g = new.info["wheel_rail"]
    assert g.compiled
    np.testing.assert_allclose(new.equilibrium, base.equilibrium, rtol=0, atol=1e-9)
    rng = np.random.default_rng(4)
    worst = 0.0
    for k in range(40):
        new.set_speed(30.0, 0.0, 0.0, position=float(route.length) * k / 40)
        q, v = _group_state(new, rng)
        f = np.array(g.force(None, 0.0, 0, q, v))
        ref = np.concatenate([np.asarray(el.generic_user_function(None, 0.0, 0, q[s:s + d].tolist(),
                                                                  v[s:s + d].tolist()))
                              for el, s, d in zip(g.elements, g.starts, g.dims, strict=True)])
        worst = max(worst, float(np.max(np.abs(f - ref)) / np.max(np.abs(ref))))
    assert worst < 1e-11
    x0 = new.disturbed_state(**{"truck leading wheelset__y": 2e-3})
    ta = simulate(new, 0.3, x0, speed=30.0, solver="implicit", max_step=2.5e-4, rtol=1e-9, atol=1e-11, position=0.0)
    tb = simulate(base, 0.3, x0, speed=30.0, solver="implicit", max_step=2.5e-4, rtol=1e-9, atol=1e-11, position=0.0)
    i = new.index("truck leading wheelset.y")
    assert np.ptp(ta.q[:, i]) > 1e-4
    assert np.max(np.abs(ta.q[:, i] - tb.q[:, i])) < 1e-8


def test_irregular_route_samples_the_track_in_python(cooperrider):
    """The irregularity sampler is Python: the group takes its samples once per call and passes them
    to the kernel (the forced responses are validated in test_irregularity.py)."""
    m = assemble(cooperrider.truck(), 30.0, route=parse_track("straight+sin:lateral=0.001,wavelength=20"))
    assert m.info["wheel_rail"].compiled and m.info["wheel_rail"]._python_track
    x0 = m.state_vector()
    tr = simulate(m, 0.2, x0, speed=30.0, solver="implicit", max_step=2.5e-4)
    assert tr.status == "completed" and m.info["wheel_rail"].jacobian_calls > 0


def test_the_layout_option_is_checked(cooperrider):
    with pytest.raises(ValueError, match="wheel_rail_objects"):
        assemble(cooperrider.truck(), V, wheel_rail_objects="each")


@pytest.mark.skipif(not wk.HAVE_NUMBA, reason="numba not installed")
def test_chosen_step_keeps_the_hunting_envelope(trucks):
    """On the truck hunting at 120 m/s the 2 ms step keeps envelope and frequency within 0.5 % of
    0.25 ms (benchmarks/bench_speed.py: -0.03 % and -0.11 % against DOPRI5 at rtol 1e-8); with a
    tolerance below its error the choice falls to a smaller step or the reference."""
    new, _ = trucks
    choice = choose_implicit_step(new, V, t_settle=3.0, t_compare=2.0)
    print(choice.message, choice.errors)
    assert choice.status == "converged"
    assert choice.step == 2e-3
    de, df = choice.errors[2e-3]
    assert de < 0.005 and df < 0.005
    strict = choose_implicit_step(new, V, t_settle=3.0, t_compare=2.0, tolerance=min(df, de) / 2 if min(df, de) > 0
                                  else 1e-9)
    assert strict.step < 2e-3
    assert all(max(e) > min(df, de) / 2 for h, e in strict.errors.items() if h > strict.step)


def test_a_vehicle_with_dry_friction_keeps_the_reference_step():
    """Measured on the laden two-axle wagon (leaf-spring and link friction): 2 ms passed the check at
    the start speed, but its continuation gave 22.11 m/s ('unreliable') where 0.25 ms keeps the
    friction-sustained motion down to 10 m/s (not_found). Friction vehicles keep 0.25 ms, without runs."""
    from railmbs.vehicles import freight

    m = assemble(freight.two_axle_wagon(), 20.0)
    choice = choose_implicit_step(m, 30.0)
    assert choice.step == 2.5e-4 and choice.status == "reference" and not choice.errors
    assert "dry friction (12 element(s)" in choice.message


def test_auto_step_needs_the_implicit_solver():
    with pytest.raises(ValueError, match="implicit"):
        CriticalSpeedOptions(step="auto")
    with pytest.raises(ValueError, match="'auto'"):
        CriticalSpeedOptions(step="fast", solver="implicit")
    with pytest.raises(ValueError, match="step_tolerance"):
        CriticalSpeedOptions(step="auto", solver="implicit", step_tolerance=0.0)
    with pytest.raises(ValueError, match="resolved"):
        CriticalSpeedOptions(step="auto", solver="implicit").integrator()


#: m/s, how far this run-based v_n of the truck moves under round-off (benchmarks/bench_roundoff.py,
#: case truck_auto_step: the start disturbance changed by a relative 1e-13 to 1e-9, 15 perturbations
#: on one machine): step='auto' 56.16-56.72, 2.5e-4 s 56.25-57.03 m/s; the two searches from the same
#: perturbed start differ by up to 0.78 m/s. Near the fold the motion lingers for longer than the 4 s
#: runs, so a run's outcome flips with the last bits of the state (another CPU: 56.25 here against
#: 56.41 m/s on the machine whose CI passed, with the same packages)
ROUNDOFF_SPREAD = 0.8


@pytest.mark.slow
def test_auto_step_search_gives_the_fixed_step_v_n(cooperrider):
    """Continuation v_n of the truck (4 s runs, 0.25 m/s) with step='auto' equals the one with the
    validated 2.5e-4 s step within the resolution plus the round-off spread of both (ROUNDOFF_SPREAD;
    the 0.25 m/s asserted before failed on another CPU: 56.25 against 56.5625). Measured on the car
    (docs/ARCHITECTURE.md, Speed): 60.156 m/s both, 25 s against 67 s wall."""
    from railmbs.stability import nonlinear_critical_speed

    res = {}
    for step in ("auto", 2.5e-4):
        m = assemble(cooperrider.truck(), 80.0)
        opt = CriticalSpeedOptions(resolution=0.25, speed_step=5.0, t_run=4.0, v_min=20.0, solver="implicit",
                                   step=step)
        res[step] = nonlinear_critical_speed(m, "continuation", v_start=80.0, options=opt)
    auto, fixed = res["auto"], res[2.5e-4]
    print(auto.message, auto.v_nonlinear, fixed.v_nonlinear)
    assert auto.status == fixed.status == "converged"
    assert auto.run["step_choice"]["step_s"] > 2.5e-4
    assert "implicit step" in auto.message
    assert abs(auto.v_nonlinear - fixed.v_nonlinear) <= 0.25 + ROUNDOFF_SPREAD
    assert 55.5 < auto.v_nonlinear < 57.5 and 55.5 < fixed.v_nonlinear < 57.5  # 56.16-57.03 measured


def test_wheelsets_with_different_tables_are_evaluated_one_by_one(cooperrider):
    """A group whose wheelsets have differently laid-out tables cannot share one compiled loop: it
    calls each element and forms the block Jacobian by forward differences; forces equal the
    elements', the Jacobian equals central differences of the forces."""
    from railmbs.engine.wheelrail_group import WheelRailGroup

    a = assemble(cooperrider.truck(), V).info["wheel_rail"].elements[0]
    b = assemble(cooperrider.truck(table="railmbs", G=cooperrider.G_PHYSICAL, table_dy=2e-5),
                 V).info["wheel_rail"].elements[0]
    assert a._kernel_coef.shape != b._kernel_coef.shape
    g = WheelRailGroup([a, b], [0, 7])
    assert not g.compiled
    rng = np.random.default_rng(6)
    q, v = np.zeros(14), np.zeros(14)
    for s, el in ((0, a), (7, b)):
        q[s + 2] = el.rigid_contact(0.0)[0] - 5e-5
        q[s + 1] = rng.uniform(-3e-3, 3e-3)
        v[s + 1], v[s + 5] = rng.normal(0, 0.05, 2)
    f = np.array(g.force(None, 0.0, 0, q, v))
    np.testing.assert_array_equal(f[:7], a.generic_user_function(None, 0.0, 0, q[:7], v[:7]))
    np.testing.assert_array_equal(f[7:], b.generic_user_function(None, 0.0, 0, q[7:], v[7:]))
    assert np.max(np.abs(f)) > 1e4
    jac = g.jacobian(None, 0.0, 0, q, v, 1.0, 0.0)
    num = np.zeros_like(jac)
    for c in range(14):
        h = 1e-7 * max(abs(q[c]), 1e-2)
        qp, qm = q.copy(), q.copy()
        qp[c] += h
        qm[c] -= h
        num[:, c] = -(np.array(g.force(None, 0.0, 0, qp, v)) - np.array(g.force(None, 0.0, 0, qm, v))) / (2 * h)
    assert np.max(np.abs(jac - num)) < 1e-3 * np.max(np.abs(num))
    assert np.all(jac[:7, 7:] == 0.0)

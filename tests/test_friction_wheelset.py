"""The dry-friction UQ wheelset (../shared/references/uq_wheelset.md): its linear limit is Wickens'
wheelset, its stick phases obey the friction limit, and the UQ of its linear critical speed."""

from __future__ import annotations

import numpy as np
import pytest
from railmbs.vehicles import uq_wheelset

from railmbs import reference as ref
from railmbs import uq
from railmbs.friction_wheelset import FrictionWheelset, amplitude


def _wickens(w: FrictionWheelset) -> float:
    d = ref.ConicalWheelsetData(w.m, w.I, w.f11, w.f22, w.l0, w.r0, w.conicity)
    return ref.wickens_critical_speed(d, 2 * w.Ks, 0.0)


def test_hopf_speed_of_the_centred_motion_is_wickens_closed_form():
    w = uq_wheelset.wheelset()
    v = w.linear_critical_speed()
    assert v == pytest.approx(_wickens(w), rel=1e-6)
    assert v == pytest.approx(106.796, abs=1e-3)
    re = [np.max(np.linalg.eigvals(w.jacobian(f * v)).real) for f in (0.99, 1.01)]
    assert re[0] < 0 < re[1]
    # the jacobian of the kernel is the textbook matrix
    d = ref.ConicalWheelsetData(w.m, w.I, w.f11, w.f22, w.l0, w.r0, w.conicity)
    A = ref.first_order(*ref.wheelset_matrices(d, 80.0, ky=2 * w.Ks))[np.ix_([0, 2, 1, 3], [0, 2, 1, 3])]
    np.testing.assert_allclose(w.jacobian(80.0), A, rtol=1e-6, atol=1e-6)


def test_creep_law_linear_limit_saturation_and_continuity():
    w = FrictionWheelset()
    fx, fy = w.creep(1e-9, 2e-9)
    assert fx == pytest.approx(w.f11 * 1e-9, rel=1e-5) and fy == pytest.approx(w.f22 * 2e-9, rel=1e-5)
    big = w.creep(0.05, 0.0)
    assert big[0] == pytest.approx(w.mu_t)
    nu = 3 * w.mu_t / w.C * w.psi_x  # C nu_r = 3 mu_t: with the source's typo F_r would jump here
    below, above = w.creep(nu * (1 - 1e-9), 0.0)[0], w.creep(nu * (1 + 1e-9), 0.0)[0]
    assert above == pytest.approx(below, rel=1e-6) and above == pytest.approx(w.mu_t)


@pytest.mark.parametrize("factor, grows", [(0.95, False), (1.05, True)])
def test_frictionless_centred_motion_decays_below_and_grows_above_the_hopf_speed(factor, grows):
    w = FrictionWheelset().without_friction()
    v = w.linear_critical_speed()
    tr = w.simulate(factor * v, 4.0, (1e-4, 0.0, 0.0, 0.0))
    n = tr.y.shape[1] // 4
    first, last = np.ptp(tr.y[0][:n]), np.ptp(tr.y[0][-n:])
    assert (last > 1.5 * first) if grows else (last < 0.5 * first)


def test_the_wheelset_sticks_while_the_force_is_below_the_static_friction_limit():
    """From 0.4 mm off centre at rest (spring force 1.46 kN < mu_s N = 2 kN) the damper holds the
    wheelset while the yaw builds up lateral creep; it slips when |F_in| reaches mu_s N."""
    w = FrictionWheelset()
    V, lim = 50.0, w.mu_s * w.N
    tr = w.simulate(V, 0.1, (4e-4, 0.0, 0.0, 0.0), dt=1e-5, every=1)
    F_in = np.array([w.forces(t, x, V)["F_in"] for t, x in zip(tr.t, tr.y.T, strict=True)])
    yd = tr.y[1]
    first_slip = int(np.argmax(np.abs(yd) > 1e-3))
    assert first_slip > 0
    crossing = int(np.argmax(np.abs(F_in) > lim))
    assert 0 < crossing < first_slip
    assert np.all(np.abs(yd[:crossing]) < 1e-4)  # stuck while |F_in| < mu_s N
    assert np.ptp(tr.y[0][:crossing]) < 1e-2 * 4e-4
    assert abs(F_in[first_slip]) == pytest.approx(lim, rel=0.05)  # and slips once it is exceeded
    # without friction the same start slides at once: 10 ms in, 30 times the stuck bound
    free = FrictionWheelset(N=0.0).simulate(V, 0.01, (4e-4, 0.0, 0.0, 0.0), dt=1e-5, every=1)
    assert abs(free.y[1][-1]) > 3e-3 and tr.t[crossing] > 0.01


def test_irregular_track_forces_the_wavelength_of_the_irregularity():
    w = FrictionWheelset(N=0.0, a=1e-3, l=25.0)
    V = 40.0  # well below the Hopf speed: the steady response is the forced one
    tr = w.simulate(V, 12.0, (0.0, 0.0, 0.0, 0.0), every=20)
    y = tr.y[0][tr.t > 6.0]
    dt = tr.t[1] - tr.t[0]
    spec = np.abs(np.fft.rfft(y - y.mean()))
    f = np.fft.rfftfreq(y.size, dt)[np.argmax(spec)]
    assert f == pytest.approx(V / 25.0, rel=0.05)
    assert 0.2e-3 < amplitude(tr) < 5e-3


def test_rk4_step_converges():
    w = FrictionWheelset(a=5e-4)
    a = w.simulate(90.0, 1.0, (2e-3, 0, 0, 0), dt=1e-4).y[:, -1]
    b = w.simulate(90.0, 1.0, (2e-3, 0, 0, 0), dt=5e-5, every=20).y[:, -1]
    np.testing.assert_allclose(a, b, rtol=1e-5, atol=1e-9)


@pytest.mark.parametrize("kwargs, match", [
    ({"Ks": -1.0}, r"Ks must be zero or positive \(N/m\)"),
    ({"m": 0.0}, r"m must be positive \(kg\)"),
    ({"mu_s": 0.1, "mu_d": 0.2}, "must not exceed the static"),
])
def test_bad_parameters_name_the_parameter_and_unit(kwargs, match):
    with pytest.raises(ValueError, match=match):
        FrictionWheelset(**kwargs)


def test_step_above_the_friction_switch_limit_is_refused():
    with pytest.raises(ValueError, match="explicit stability limit"):
        FrictionWheelset(alpha=1e5).simulate(50.0, 0.1, dt=1e-4)


def test_chaos_of_the_linear_critical_speed_converges_with_the_order_and_agrees_with_monte_carlo():
    """Uncertain spring stiffness K_s (uniform +-20 %) and conicity (uniform 0.04-0.06): the chaos
    statistics converge with the order (differences shrink by at least 10x per order) and the
    Monte Carlo mean and standard deviation hold the chaos values in their 99 % intervals."""
    w = FrictionWheelset()
    params = [uq.relative("Ks", w.Ks, 0.2, "N/m"), uq.uniform("conicity", 0.04, 0.06, "-")]
    model = uq.FunctionModel(lambda **p: FrictionWheelset(**p).linear_critical_speed(50.0, 200.0, 16))
    c = uq.chaos_with_convergence(model, params, orders=range(1, 7), tol=1e-6)
    assert c.status == "converged", c.message
    d_mean = [abs(a[2] - b[2]) for a, b in zip(c.history, c.history[1:], strict=False)]
    d_std = [abs(a[3] - b[3]) for a, b in zip(c.history, c.history[1:], strict=False)]
    assert all(x2 < 0.1 * x1 for x1, x2 in zip(d_std, d_std[1:], strict=False))
    assert d_mean[-1] < 1e-6 * c.std
    mc = uq.monte_carlo(model, params, 400, rule="latin_hypercube", seed=5)
    assert mc.mean_interval[0] < c.mean < mc.mean_interval[1]
    assert mc.std_interval[0] < c.std < mc.std_interval[1]
    # the Hopf speed is Wickens' formula (k_y = 2 K_s, k_psi = 0): the same expansion of the formula
    d0 = ref.ConicalWheelsetData(w.m, w.I, w.f11, w.f22, w.l0, w.r0, w.conicity)

    def formula(Ks, conicity):
        d = ref.ConicalWheelsetData(d0.m, d0.I, d0.f11, d0.f22, d0.l0, d0.r0, conicity)
        return ref.wickens_critical_speed(d, 2 * Ks, 0.0)

    f = uq.polynomial_chaos(formula, params, c.order)
    assert c.mean == pytest.approx(f.mean, rel=1e-6) and c.std == pytest.approx(f.std, rel=1e-5)
    for k in ("Ks", "conicity"):
        assert c.sobol_first[k] == pytest.approx(f.sobol_first[k], abs=1e-5)


def test_frictionless_bifurcation_is_supercritical_so_v_n_is_the_hopf_speed():
    """With the source's constant conicity and saturating creep the hunting branch grows from the
    Hopf point (0.70 mm at V_c, 3.6 mm at 1.02 V_c in 20 s runs): from 8 mm at 0.98 V_c the motion
    dies out, so no hunting exists below V_c and v_n = v_linear for this model."""
    w = FrictionWheelset().without_friction()
    vc = w.linear_critical_speed()
    above = amplitude(w.simulate(1.02 * vc, 20.0, (8e-3, 0, 0, 0), every=20))
    below = amplitude(w.simulate(0.98 * vc, 20.0, (8e-3, 0, 0, 0), every=20))
    assert 2e-3 < above < 6e-3
    assert below < 1e-4


@pytest.mark.slow
def test_chaos_and_monte_carlo_agree_on_the_limit_cycle_amplitude():
    """A nonlinear quantity of the dry-friction wheelset: its hunting amplitude at 125 m/s (above
    the Hopf speed for every parameter value) with uncertain K_s (+-10 %) and mu_d (0.1-0.2). The
    chaos expansion converges (tol 1e-3 of the std) and its mean and standard deviation lie in the
    99 % intervals of 200 Latin hypercube runs (measured: chaos 11.759 mm / 2.017 mm from 29 runs)."""
    from railmbs.friction_wheelset import hunting_amplitude

    w0 = FrictionWheelset()
    params = [uq.relative("Ks", w0.Ks, 0.1, "N/m"), uq.uniform("mu_d", 0.1, 0.2, "-")]

    def amp(Ks, mu_d):
        return hunting_amplitude(FrictionWheelset(Ks=Ks, mu_d=mu_d), 125.0)

    c = uq.chaos_with_convergence(amp, params, orders=range(1, 6), tol=1e-3)
    assert c.status == "converged", c.message
    mc = uq.monte_carlo(amp, params, 200, rule="latin_hypercube", seed=2)
    assert mc.mean_interval[0] < c.mean < mc.mean_interval[1]
    assert mc.std_interval[0] < c.std < mc.std_interval[1]
    assert c.sobol_total["Ks"] > 0.9  # the spring sets the distance from the Hopf point


def test_uq_example_wheelset_part(tmp_path, capsys):
    import importlib.util
    from pathlib import Path

    path = Path(__file__).parents[1] / "examples" / "uq_critical_speed.py"
    spec = importlib.util.spec_from_file_location("uq_example", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    mod.main(["--truck", "none", "--samples", "400", "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert "UQ wheelset, K_s uniform +-20 %" in out and "from 400 runs" in out
    assert (tmp_path / "wheelset_v_linear.png").stat().st_size > 0
    mc, chaos = mod.wheelset_study(400, seed=3)
    assert mc.mean_interval[0] < chaos.mean < mc.mean_interval[1]
    assert chaos.std == pytest.approx(6.880, abs=0.01)  # 30-point Gauss quadrature of the Hopf speed: 6.8804

"""The Cooperrider truck (../shared/vehicles/cooperrider.md §5) against True et al.
(../shared/references/critical_speeds.md §1: linear 117.3 m/s, v_n 53.97 m/s; +-10 % counts as
reproduction because the published model's extra pitch/yaw dampers and profile modification are not
known). Single-point elastic contact, as the RSGEO-based published model.

Two contact tables: our S1002/UIC60 1:40 geometry at gauge 1435 mm and flange-back spacing 1360 mm
(flange contact from 6.3 mm), and the RSGEO table the published model used (shipped with DYTSI,
flange contact from about 7.9 mm), with the shear modulus of the DTU code, G = E/(2(1-nu))."""

import numpy as np
import pytest
from scipy.optimize import brentq

from railmbs.engine import assemble, linearise, simulate
from railmbs.stability import (
    CriticalSpeedOptions,
    disturbed_everywhere,
    linear_critical_speed,
    nonlinear_critical_speed,
)

V_LINEAR_REF = 117.3
V_N_REF = 53.97


@pytest.fixture(scope="module")
def truck(cooperrider):
    return assemble(cooperrider.truck(table_dy=2e-5, two_point=False), 50.0)


def _band_growth(model, V, lo=8.5, hi=30.0):
    ev = linearise(model, speed=V).eigenvalues
    f = np.abs(ev.imag) / (2 * np.pi)
    return float(ev[(f > lo) & (f < hi)].real.max())


@pytest.mark.slow
def test_hunting_mode_hopf_speed_within_10_percent(truck):
    """The wheelset hunting mode (wheelsets against the frame, 8.5-30 Hz)."""
    v = brentq(lambda s: _band_growth(truck, s), 80.0, 150.0, xtol=0.01)
    print(f"hunting-mode Hopf {v:.2f} m/s vs {V_LINEAR_REF} ({v / V_LINEAR_REF - 1:+.1%})")
    assert v == pytest.approx(V_LINEAR_REF, rel=0.10)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured 53.83 m/s (-54 %): with the data sheet's parameters (no primary "
                                       "dampers) the lower sway mode of frame and wheelsets (4.8 Hz) loses stability "
                                       "first; the published model had added yaw and pitch dampers of unknown size")
def test_lowest_hopf_speed_within_10_percent(truck):
    lin = linear_critical_speed(truck, 20.0, 160.0, n=29)
    print(lin.message)
    assert lin.v_linear == pytest.approx(V_LINEAR_REF, rel=0.10)


# --- the published model's table (RSGEO) and shear modulus -----------------------------------------
IMPLICIT = {"solver": "implicit", "max_step": 2.5e-4, "output_step": 0.005}


@pytest.fixture(scope="module")
def published_truck(cooperrider):
    return assemble(cooperrider.truck(table="rsgeo", G=cooperrider.DYTSI_G), 50.0)


@pytest.fixture(scope="module")
def published_linear(published_truck):
    return linear_critical_speed(published_truck, 20.0, 160.0, n=29)


@pytest.mark.slow
def test_published_table_truck_linear_speed_within_10_percent(published_linear):
    lin = published_linear
    print(f"{lin.message}: {lin.v_linear / V_LINEAR_REF - 1:+.1%} against {V_LINEAR_REF} m/s")
    assert lin.v_linear == pytest.approx(V_LINEAR_REF, rel=0.10)


def _amplitude(tr, name, t0, t1):
    y = tr[name][(tr.t >= t0) & (tr.t <= t1)]
    return 0.5 * float(np.ptp(y))


@pytest.mark.slow
def test_published_table_truck_leaves_the_steady_motion_only_above_the_linear_speed(published_truck,
                                                                                    published_linear):
    """10 s below the linear speed (100 m/s) a 4.5 mm lateral displacement of every body dies away;
    5 s above it (115 m/s) a 0.5 mm one grows into an oscillation of millimetres."""
    m, v_lin, ws = published_truck, published_linear.v_linear, "truck leading wheelset.y"
    below = simulate(m, 10.0, disturbed_everywhere(m, 4.5e-3), speed=v_lin - 10.0, **IMPLICIT)
    above = simulate(m, 5.0, disturbed_everywhere(m, 0.5e-3), speed=v_lin + 5.0, **IMPLICIT)
    assert below.success and above.success
    a_first, a_last = _amplitude(below, ws, 0.0, 1.0), _amplitude(below, ws, 9.0, 10.0)
    a_grown = _amplitude(above, ws, 4.0, 5.0)
    print(f"{v_lin - 10:.1f} m/s: {a_first * 1e3:.2f} -> {a_last * 1e3:.2f} mm in 10 s; "
          f"{v_lin + 5:.1f} m/s: 0.5 -> {a_grown * 1e3:.2f} mm in 5 s")
    assert a_last < 0.6 * a_first
    assert a_grown > 5 * 0.5e-3


@pytest.fixture(scope="module")
def published_continuation(published_truck, published_linear):
    opt = CriticalSpeedOptions(speed_step=5.0, resolution=0.1, v_min=20.0, solver="implicit", step=2.5e-4)
    return nonlinear_critical_speed(published_truck, "continuation", v_start=115.0,
                                    v_linear=published_linear.v_linear, options=opt)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured v_n = 109.92 m/s by continuation (+104 %): with the data sheet's "
                                       "suspension the published-table truck has a nearly supercritical Hopf point "
                                       "at 110.2 m/s (4.7 Hz) and no flange-contact branch below it (8 mm "
                                       "disturbances decay at 70-100 m/s); the published model's added yaw and pitch "
                                       "dampers are not known")
def test_published_table_truck_nonlinear_speed_within_10_percent(published_continuation):
    res = published_continuation
    print(f"continuation: {res.message}; {res.run['simulated_s']:.0f} s simulated, {res.run['wall_s']:.0f} s wall")
    assert res.status == "converged"
    assert res.v_nonlinear == pytest.approx(V_N_REF, rel=0.10)


@pytest.mark.slow
def test_published_table_truck_hunting_ends_at_its_hopf_point(published_continuation, published_linear):
    """What this model does instead: the periodic branch followed down from 115 m/s ends within
    1 m/s of the Hopf point (a nearly supercritical bifurcation), with the result's status."""
    res = published_continuation
    assert res.status == "converged", res.message
    assert abs(res.v_nonlinear - published_linear.v_linear) < 1.0

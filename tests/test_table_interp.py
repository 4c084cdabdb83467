"""The contact table's interpolation between rows (railmbs.engine.table_interp): C2 cubic splines
between a column's jumps, PCHIP's monotone C1 cubic across them, and what it does to the shooting's
flow map (issue 28, item 2)."""

import dataclasses

import numpy as np
import pytest

from railmbs.engine import table_interp as ti
from railmbs.vehicle.specs import SpecError, TableContact

Y = np.linspace(-2e-3, 2e-3, 401)  # 10 um rows
DY = Y[1] - Y[0]


def _table(col: np.ndarray, method: str) -> np.ndarray:
    return ti.hermite_coefficients(Y, col[:, None], method)


def _second_derivative_jumps(coef: np.ndarray) -> np.ndarray:
    """|f''| just right of each interior row minus just left of it."""
    left = ti.evaluate(coef, Y[0], DY, Y[1:-1] - 1e-3 * DY, 2)[:, 0]
    right = ti.evaluate(coef, Y[0], DY, Y[1:-1] + 1e-3 * DY, 2)[:, 0]
    return np.abs(right - left)


def test_spline_is_c2_and_pchip_is_not_on_a_smooth_column():
    """A rolling-radius-like smooth column: the spline's second derivative is continuous at the rows
    (the jumps left are the 1e-3-row offset of the probe times f'''), PCHIP's jumps at every row by
    orders more; both reproduce the function between rows, the spline to 1e-12 m."""
    col = 1e-4 * np.sin(Y / 7e-4) + 0.05 * Y**2
    exact = lambda y: 1e-4 * np.sin(y / 7e-4) + 0.05 * y**2  # noqa: E731
    mid = 0.5 * (Y[1:] + Y[:-1])[5:-5]
    spline, pchip = _table(col, "spline"), _table(col, "pchip")
    scale = np.abs(np.diff(col, 2)).max() / DY**2  # |f''|
    js, jp = _second_derivative_jumps(spline)[5:-5], _second_derivative_jumps(pchip)[5:-5]
    print(f"f'' jumps at rows / max f'': spline {js.max() / scale:.2e}, pchip {jp.max() / scale:.2e}")
    assert js.max() < 1e-4 * scale
    assert jp.max() > 100 * js.max()
    assert np.abs(ti.evaluate(spline, Y[0], DY, mid)[:, 0] - exact(mid)).max() < 1e-12
    assert np.abs(ti.evaluate(pchip, Y[0], DY, mid)[:, 0] - exact(mid)).max() > 1e-12


@pytest.mark.parametrize("step", [1.0, 2e-4])
def test_a_jump_stays_a_monotone_jump_without_ringing(step):
    """A column that jumps between two rows (an inactive contact slot's 1 m gap; a contact point moving
    to the flange, 2e-4 m) on top of a smooth part: across the jump the interpolant stays between the
    two rows' values (PCHIP's cubic), and the splines on either side do not ring: between rows the
    interpolant stays within 1e-9 of the smooth part."""
    smooth = 1e-4 * np.cos(Y / 5e-4)
    k = 250
    col = smooth + np.where(np.arange(Y.size) > k, step, 0.0)
    coef = _table(col, "spline")
    assert ti._jumps(col).tolist() == [k]
    fine = np.linspace(Y[k], Y[k + 1], 50)
    v = ti.evaluate(coef, Y[0], DY, fine)[:, 0]
    assert v.min() >= min(col[k], col[k + 1]) - 1e-15 and v.max() <= max(col[k], col[k + 1]) + 1e-15
    for rows in (slice(3, k - 1), slice(k + 2, Y.size - 4)):
        mid = 0.5 * (Y[1:] + Y[:-1])[rows]
        off = col[rows.start + 1] - smooth[rows.start + 1]
        dev = ti.evaluate(coef, Y[0], DY, mid)[:, 0] - (1e-4 * np.cos(mid / 5e-4) + off)
        assert np.abs(dev).max() < 1e-9


def test_a_kink_is_held_at_pchip_slopes_so_a_gap_stays_positive():
    """A two-point slot's gap growing from 0 at a fading rate (a kink): a spline through the kink would
    dip below zero (a wheel in contact where it is not); the slopes there are held at PCHIP's."""
    col = np.maximum(0.0, 0.5 * (Y - 3e-4))
    coef = _table(col, "spline")
    fine = np.linspace(Y[0], Y[-1], 20001)
    assert ti.evaluate(coef, Y[0], DY, fine)[:, 0].min() >= -1e-15
    from scipy.interpolate import CubicSpline

    assert CubicSpline(Y, col)(fine).min() < -1e-9  # what the guard prevents


def test_the_interpolation_is_checked_and_named():
    with pytest.raises(SpecError, match="interpolation must be 'pchip' or 'spline'.*'cubic'"):
        TableContact(table=None, interpolation="cubic")
    with pytest.raises(ValueError, match="interpolation must be one of pchip, spline"):
        ti.row_slopes(Y, Y[:, None], "linear")


def test_spline_tables_make_the_monodromy_matrix_converge_at_fourth_order(cooperrider):
    """The lateral/yaw truck on our S1002/UIC60 table smoothed over 0.1 mm (a subcritical 1.07 mm
    hunting cycle at 70 m/s), one orbit solved with RK44 at 2.5e-4 s and 5e-4 s: with PCHIP the
    monodromy error |M f - f| / |f| is 2.6e-3 and 4.6e-3, with the spline 5.1e-6 and 1.8e-4 (before the
    gyroscopic couple of the table's roll rate: 1.7e-3 / 4.0e-3 and 1.3e-5 / 3.3e-4, and the leading
    multipliers within 1.7e-4 of their 6.25e-5 s values at 5e-4 s). On
    the unsmoothed table both give 0.31 at 2.5e-4 s: the contact jump at 0.2-0.3 mm is crossed within
    about one step, and no interpolation between rows removes that."""
    from railmbs.engine import assemble
    from railmbs.stability import OrbitProblem, ShootingOptions
    from railmbs.stability.runs import disturbed_everywhere
    from railmbs.stability.seeding import seed_from_run, solve_at_speed

    spec = cooperrider.lateral_truck()
    contact = dataclasses.replace(spec.contact, table=spec.contact.table.smoothed(1e-4))
    errors, amplitudes = {}, {}
    for how in ("pchip", "spline"):
        model = assemble(dataclasses.replace(spec, contact=dataclasses.replace(contact, interpolation=how)), 70.0)
        prob = OrbitProblem(model, None, ShootingOptions())
        seed = seed_from_run(prob, 70.0, disturbed_everywhere(model, 3e-3), 2.0, 1e-4)
        prob.close()
        assert not isinstance(seed, str), seed
        z, T, _ = seed
        for h in (2.5e-4, 5e-4):
            prob = OrbitProblem(model, None, ShootingOptions(step=h), period_scale=T)
            try:
                p = solve_at_speed(prob, z, T, 70.0)
            finally:
                prob.close()
            errors[how, h] = p.monodromy_error
            amplitudes[how, h] = p.amplitude
    print({k: f"{v:.2e}" for k, v in errors.items()}, {k: f"{v * 1e3:.5f} mm" for k, v in amplitudes.items()})
    # one orbit whatever the interpolation and step (measured 1.0737 mm; 1.0879 mm before the gyroscopic
    # couple of the table's roll rate entered the quasi-static model)
    best = amplitudes["spline", 2.5e-4]
    assert 0.5e-3 < best < 2e-3 and all(a == pytest.approx(best, rel=1e-3) for a in amplitudes.values())
    assert errors["spline", 2.5e-4] < 1e-4 < errors["pchip", 2.5e-4]
    assert errors["spline", 5e-4] < 1e-3 < errors["pchip", 5e-4]
    # fourth order (ratio 16) against PCHIP's second (4): measured 35 and 1.8
    assert errors["spline", 5e-4] / errors["spline", 2.5e-4] > 8.0

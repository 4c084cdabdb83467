"""Nonlinear suspension elements in the engine: bump stop, dry friction damper, preloads, yaw damper."""

import numpy as np
import pytest

from railmbs.engine import accelerations, assemble
from railmbs.vehicle import (
    BumpStop,
    ConicalContact,
    DryFrictionDamper,
    LinearCreep,
    LoadProportionalFriction,
    SpecError,
    SpringDamper,
    TabulatedStop,
    Wheelset,
    YawDamper,
    restrained_wheelset,
)


def _model(*elements):
    ws = Wheelset("ws", 1000.0, (500.0, 100.0, 500.0), (0, 0, 0.46), free=("y", "yaw"), r0=0.46)
    veh = restrained_wheelset(ws, ConicalContact(0.1, 0.75), LinearCreep(1e7, 1e7))
    veh = type(veh)(veh.name, veh.bodies, tuple(elements), veh.contact, veh.creep, veh.normal)
    return assemble(veh, 30.0)


def _lateral_force(m, y, ydot=0.0):
    x = m.state_vector()
    x[m.index("ws.y")] = y
    x[m.n_coordinates + m.index("ws.y")] = ydot
    a = accelerations(m, x)[m.index("ws.y")]
    # subtract the creep force of the same state without the elements
    return a * 1000.0


def test_bump_stop_acts_only_beyond_its_clearance():
    stop = BumpStop("stop", "ground", "ws", (0, 0, 0.46), axis="y", clearance=0.01, stiffness=2e6)
    m = _model(stop)
    free = _model()
    for y in (0.005, 0.015, -0.02):
        f = _lateral_force(m, y) - _lateral_force(free, y)
        expected = -np.sign(y) * 2e6 * max(0.0, abs(y) - 0.01)
        assert f == pytest.approx(expected, rel=1e-8, abs=1e-6), y


def test_dry_friction_damper_law():
    fd = DryFrictionDamper("friction", "ground", "ws", (0, 0, 0.46), axis="y", F_stick=3000.0, F_slip=2000.0,
                           alpha=20.0)
    m = _model(fd)
    free = _model()
    for v in (0.05, -0.2, 1.0):
        f = _lateral_force(m, 0.0, v) - _lateral_force(free, 0.0, v)
        sech = 1 / np.cosh(20.0 * v)
        expected = -np.tanh(v / 1e-3) * (3000.0 * sech + 2000.0 * (1 - sech))
        assert f == pytest.approx(expected, rel=1e-6), v
    assert abs(_lateral_force(m, 0.0, 1e-7) - _lateral_force(free, 0.0, 1e-7)) < 1.0  # smooth through v = 0


def test_spring_preload_and_offset_points():
    """A spring between points 0.3 m apart exerts no force in the nominal geometry, plus its preload."""
    sd = SpringDamper("lateral", "ground", "ws", (0, 0.45, 0.46), (0, 0.75, 0.46), stiffness=(0, 1e6, 0),
                      preload=(0, 500.0, 0))
    m = _model(sd)
    free = _model()
    assert _lateral_force(m, 0.0) - _lateral_force(free, 0.0) == pytest.approx(500.0, abs=1e-6)
    assert _lateral_force(m, 1e-3) - _lateral_force(free, 1e-3) == pytest.approx(500.0 - 1e3, abs=1e-6)


def test_yaw_damper_and_its_limits():
    yd = YawDamper("yaw damper", "ground", "ws", (0, 1.2, 0.46), damping=1e5)
    m = _model(yd)
    x = m.state_vector()
    x[m.n_coordinates + m.index("ws.yaw")] = 0.01
    free = _model()
    moment = (accelerations(m, x) - accelerations(free, x))[m.index("ws.yaw")] * 500.0
    assert moment == pytest.approx(-1e5 * 1.2**2 * 0.01, rel=1e-6)
    with pytest.raises(SpecError, match=r"series_stiffness must not be negative \(N/m\)|series_stiffness"):
        YawDamper("maxwell", "ground", "ws", (0, 1.2, 0.46), damping=1e5, series_stiffness=-1e7)
    with pytest.raises(SpecError, match=r"needs a positive damping \(N s/m\)"):
        YawDamper("maxwell", "ground", "ws", (0, 1.2, 0.46), damping=0.0, series_stiffness=1e7)
    with pytest.raises(SpecError, match=r"clearance must not be negative \(m\)"):
        BumpStop("b", "ground", "ws", (0, 0, 0), axis="y", clearance=-1.0, stiffness=1.0)


def _yaw_oscillator(series_stiffness):
    """A body free in yaw only (no creep), on a yaw spring, with two yaw dampers at y = +-1.2 m."""
    ws = Wheelset("ws", 1000.0, (500.0, 100.0, 800.0), (0, 0, 0.46), free=("yaw",), r0=0.46)
    dampers = tuple(YawDamper(f"yd {s}", "ground", "ws", (0, s * 1.2, 0.46), damping=1e5,
                              series_stiffness=series_stiffness) for s in (1, -1))
    spring = SpringDamper("yaw spring", "ground", "ws", (0, 0, 0.46), rot_stiffness=(0, 0, 1e6))
    veh = restrained_wheelset(ws, ConicalContact(0.1, 0.75), LinearCreep(0.0, 0.0))
    veh = type(veh)(veh.name, veh.bodies, dampers + (spring,), veh.contact, veh.creep, veh.normal)
    return assemble(veh, 30.0)


def test_maxwell_yaw_damper_follows_the_ideal_series_spring_damper():
    """Yaw oscillator (I = 800 kg m^2, k = 1e6 N m/rad, 5.6 Hz) with two Maxwell yaw dampers
    (c = 1e5 N s/m, k_s = 1e7 N/m) at y = +-1.2 m, released from 10 mrad. Reference: the ideal
    Maxwell element, I psi'' = -k psi + sum y_i S_i, S_i = k_s (-y_i psi - u_i) = c u_i', integrated
    by scipy. The series stiffness lets the damper relax (k_s / c = 100 1/s against 35 rad/s), so the
    motion differs visibly from a rigidly connected damper."""
    from scipy.integrate import solve_ivp

    from railmbs.engine import linearise, simulate

    I, k, c, ks, arm = 800.0, 1e6, 1e5, 1e7, 1.2

    def rhs(t, x, ks=ks):
        psi, w, u1, u2 = x
        s1, s2 = ks * (-arm * psi - u1), ks * (arm * psi - u2)
        return [w, (-k * psi + arm * s1 - arm * s2) / I, s1 / c, s2 / c]

    m = _yaw_oscillator(ks)
    assert m.n_coordinates == 8 and "yd 1.u" in m.free_names
    x0 = m.state_vector()
    x0[m.index("ws.yaw")] = 0.01
    tr = simulate(m, 1.0, x0, output_step=0.005)
    assert tr.success
    ref = solve_ivp(rhs, (0, 1.0), [0.01, 0, 0, 0], t_eval=tr.t, rtol=1e-10, atol=1e-13, method="LSODA")
    err = np.max(np.abs(tr["ws.yaw"] - ref.y[0]))
    plain = _yaw_oscillator(0.0)
    x1 = plain.state_vector()
    x1[plain.index("ws.yaw")] = 0.01
    tr_plain = simulate(plain, 1.0, x1, output_step=0.005)
    diff = np.max(np.abs(np.interp(tr.t, tr_plain.t, tr_plain["ws.yaw"]) - ref.y[0]))
    print(f"Maxwell yaw damper: max error {err:.3g} rad against the ideal element; a plain damper differs "
          f"by {diff:.3g} rad")
    assert err < 0.01 * 0.01
    assert diff > 10 * err
    # the linearisation contains the element: the oscillator's eigenvalue against the ideal Maxwell system
    A = np.array([[0, 1, 0, 0], [-(k + 2 * ks * arm**2) / I, 0, -arm * ks / I, arm * ks / I],
                  [-arm * ks / c, 0, -ks / c, 0], [arm * ks / c, 0, 0, -ks / c]])
    ev_ref = np.linalg.eigvals(A)
    osc_ref = ev_ref[np.argmax(ev_ref.imag)]
    ev = linearise(m).eigenvalues
    osc = ev[np.argmin(np.abs(ev - osc_ref))]
    print(f"oscillator eigenvalue {osc:.4f} vs ideal {osc_ref:.4f}")
    assert abs(osc - osc_ref) < 0.01 * abs(osc_ref)


# the lateral bump stop of Manchester vehicle 1 (../shared/vehicles/manchester_vehicle1.md)
MANCHESTER_STOP = ((0.025, 0.030, 0.035, 0.040, 0.045, 0.050, 0.055, 0.060, 0.065),
                   (0.0, 600.0, 1760.0, 3730.0, 6870.0, 11580.0, 17170.0, 29200.0, 230000.0))


def test_tabulated_stop_follows_its_curve_in_the_engine():
    d, f = MANCHESTER_STOP
    stop = TabulatedStop("stop", "ground", "ws", (0, 0, 0.46), axis="y", deflections=d, forces=f)
    m, free = _model(stop), _model()
    for y, expected in ((0.02, 0.0), (0.0325, -1180.0), (-0.0475, 9225.0), (0.065, -230000.0),
                        (0.066, -230000.0 - (230000.0 - 29200.0) / 0.005 * 0.001)):
        got = _lateral_force(m, y) - _lateral_force(free, y)
        assert got == pytest.approx(expected, rel=1e-8, abs=1e-6), y
    with pytest.raises(SpecError, match=r"deflections must increase strictly \(m\)"):
        TabulatedStop("s", "ground", "ws", (0, 0, 0), "y", (0.03, 0.02), (0.0, 1.0))
    with pytest.raises(SpecError, match=r"forces must start at 0 and not decrease \(N\)"):
        TabulatedStop("s", "ground", "ws", (0, 0, 0), "y", (0.02, 0.03, 0.04), (0.0, 2.0, 1.0))
    with pytest.raises(SpecError, match="same length"):
        TabulatedStop("s", "ground", "ws", (0, 0, 0), "y", (0.02, 0.03), (0.0,))


def test_load_proportional_friction_follows_the_spring_load():
    """Lenoir-type friction between a wheelset and a frame above it: the lateral friction force on
    the frame is coefficient x (preload - k_z dz), against the relative lateral velocity."""
    from railmbs.vehicle import BogieFrame, VehicleSpec

    ws = Wheelset("ws", 1000.0, (500.0, 100.0, 500.0), (0, 0, 0.46), free=("y", "yaw"), r0=0.46)
    fr = BogieFrame("frame", 1600.0, (800.0, 800.0, 800.0), (0.0, 0.0, 0.7), free=("y", "z"))
    fric = LoadProportionalFriction("lenoir", "ws", "frame", (0.0, 0.8, 0.6), axis="y", coefficient=0.1,
                                    preload=40_000.0, vertical_stiffness=1.0e6)
    base = restrained_wheelset(ws, ConicalContact(0.1, 0.75), LinearCreep(1e7, 1e7))
    m = assemble(VehicleSpec("lenoir", (ws, fr), (fric,), base.contact, base.creep), 30.0)
    iy, iz = m.index("frame.y"), m.index("frame.z")
    for dz, vy in ((0.0, 0.1), (-0.01, 0.1), (0.01, -0.05), (0.05, 0.1)):
        x = m.state_vector()
        x[iz] = dz
        x[m.n_coordinates + iy] = vy
        got = accelerations(m, x)[iy] * 1600.0
        expected = -np.tanh(vy / 1e-3) * 0.1 * max(0.0, 40_000.0 - 1.0e6 * dz)
        assert got == pytest.approx(expected, rel=1e-9, abs=1e-6), (dz, vy)
    assert fric.normal_force(0.05) == 0.0  # the spring has lifted off: no friction
    with pytest.raises(SpecError, match=r"lenoir.coefficient must not be negative \(-\)"):
        LoadProportionalFriction("lenoir", "ws", "frame", (0, 0, 0), "y", -0.1, 1.0, 1.0)

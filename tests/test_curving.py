"""Curving dynamics: the vehicle follows a route with curvature and cant (railmbs.engine + railmbs.track)."""

import math

import numpy as np
import pytest

from railmbs.engine import accelerations, assemble, linearise, simulate, steady_state
from railmbs.track import CircularCurve, Route, Straight, Transition, balance_speed, uncompensated_acceleration
from railmbs.vehicle import (
    BogieFrame,
    CarBody,
    ConicalContact,
    LinearCreep,
    SpringDamper,
    Wheelset,
    restrained_wheelset,
    two_axle_bogie,
    two_axle_car,
)

R0, L0, LAM, M_WS = 0.45, 0.75, 0.15, 1500.0


def _wheelset(free=("y", "yaw")):
    return Wheelset("ws", M_WS, (800, 100.0, 800), (0, 0, R0), free=free, r0=R0)


def _no_spin_angles(model):
    return [i for i, nm in enumerate(model.coordinate_names) if not nm.endswith(".pitch")]


def test_free_conical_wheelset_runs_at_the_pure_rolling_offset():
    """No suspension, large creep coefficients, R = 1000 m without cant at 20 m/s: the stationary
    curving state is the pure-rolling offset y = -r0 l0 / (lambda R) (towards the outer rail, -y
    in a left curve). Started centred, the (weakly unstable, undamped) kinematic oscillation of the
    free wheelset runs about that offset: its mean over whole periods is the offset too."""
    R = 1000.0
    y_pure = -R0 * L0 / (LAM * R)
    veh = restrained_wheelset(_wheelset(), ConicalContact(LAM, L0), LinearCreep(1e8, 1e8))
    m = assemble(veh, 20.0, route=Route.constant_curve(R))
    y_eq = m.equilibrium[m.index("ws.y")]
    print(f"stationary offset {y_eq * 1e3:.6f} mm, pure rolling {y_pure * 1e3:.6f} mm")
    assert y_eq == pytest.approx(y_pure, rel=0.02)
    assert y_eq == pytest.approx(y_pure, rel=1e-6)
    assert np.max(np.abs(accelerations(m, m.state_vector())[m.free])) < 1e-6
    tr = simulate(m, 3.0, state=np.zeros(2 * m.n_coordinates), output_step=0.002)
    assert tr.success
    lm = linearise(m)
    period = 2 * np.pi / np.max(np.abs(lm.eigenvalues.imag))
    n = int(tr.t[-1] // period)
    sel = tr.t >= tr.t[-1] - n * period
    y_mean = np.trapezoid(tr["ws.y"][sel], tr.t[sel]) / (tr.t[sel][-1] - tr.t[sel][0])
    print(f"mean over {n} periods {y_mean * 1e3:.4f} mm ({(y_mean / y_pure - 1) * 100:+.2f} %)")
    assert y_mean == pytest.approx(y_pure, rel=0.02)
    assert np.ptp(tr["ws.y"][sel]) > abs(y_pure)  # it did oscillate about the offset


def test_suspended_wheelset_curving_matches_the_linear_quasi_static_solution():
    """Wheelset on a frame that follows the track (lateral ky, yaw kpsi, with dampers), conical wheels
    and linear creep (f11, f22, no spin creep), left curve of radius R without cant, speed V.

    Steady creepages: xi_x = -+(lambda y / r0 + l0 / R) (rolling-radius difference against the longer
    outer rail), xi_y = -psi. Lateral: -ky y + 2 f22 psi - m V^2 / R = 0. Yaw:
    -kpsi psi - 2 f11 l0 (lambda y / r0 + l0 / R) = 0. So
    [[ky, -2 f22], [2 f11 l0 lambda / r0, kpsi]] (y, psi) = (-m V^2 / R, -2 f11 l0^2 / R)."""
    R, V, f, ky, kpsi = 1000.0, 20.0, 1e7, 1e6, 1e6
    veh = restrained_wheelset(_wheelset(), ConicalContact(LAM, L0), LinearCreep(f, f), ky=ky, kpsi=kpsi,
                              cy=2e4, cpsi=2e4)
    m = assemble(veh, V, route=Route.constant_curve(R))
    A = np.array([[ky, -2 * f], [2 * f * L0 * LAM / R0, kpsi]])
    y, psi = np.linalg.solve(A, [-M_WS * V**2 / R, -2 * f * L0**2 / R])
    iy, ipsi = m.index("ws.y"), m.index("ws.yaw")
    print(f"quasi-static y = {y * 1e3:.5f} mm, psi = {psi * 1e3:.5f} mrad; "
          f"model {m.equilibrium[iy] * 1e3:.5f} mm, {m.equilibrium[ipsi] * 1e3:.5f} mrad")
    assert m.equilibrium[iy] == pytest.approx(y, rel=1e-6)
    assert m.equilibrium[ipsi] == pytest.approx(psi, rel=1e-6)
    tr = simulate(m, 8.0, state=np.zeros(2 * m.n_coordinates))  # the curving position comes out of the run
    assert tr.success
    assert tr["ws.y"][-1] == pytest.approx(y, rel=1e-3)
    assert tr["ws.yaw"][-1] == pytest.approx(psi, rel=1e-3)


def _two_axle_car():
    ws = Wheelset("ws", M_WS, (800, 100.0, 800), (0, 0, R0), free=("y", "yaw"), r0=R0)
    body = CarBody("body", 12000.0, (1e4, 5e4, 1e5), (0, 0, 1.5), free=("y", "yaw"))
    return two_axle_car(ws, body, 3.0, ConicalContact(LAM, L0), LinearCreep(1e7, 1e7), suspension_half_spacing=1.0,
                        stiffness=(2e6, 1e6, 0.0), damping=(1e4, 1e4, 0.0))


@pytest.mark.parametrize("factor", [1.0, 0.7, 1.3])
def test_net_lateral_track_force_vanishes_at_the_balance_speed(factor):
    """A symmetric two-axle car in a left curve R = 800 m with 100 mm superelevation: in the stationary
    curving state the wheel-rail forces carry the whole uncompensated lateral force,
    sum F_y = m_total (V^2 / R cos(phi) - g sin(phi)) (checked at 0.7, 1 and 1.3 x the balance
    speed), which is zero at the balance speed; there a run from that state keeps the net force at zero."""
    R, h = 800.0, 0.10
    V = factor * balance_speed(R, h)
    veh = _two_axle_car()
    m = assemble(veh, V, route=Route.constant_curve(R, h))
    state = m.state_vector()
    assert np.max(np.abs(accelerations(m, state)[m.free])) < 1e-6
    weight = veh.total_mass * 9.81
    expected = veh.total_mass * uncompensated_acceleration(R, V, h)
    n = m.n_coordinates
    net0 = sum(el.evaluate(0.0, *el.wheelset_state(state[:n], state[n:], m.index(f"{name}.x"))).force[1]
               for name, el in m.elements.items())
    print(f"V = {V:.2f} m/s ({factor:g} x balance): sum F_y = {net0:.6f} N, expected {expected:.6f} N")
    assert abs(net0 - expected) < 1e-9 * weight
    if factor == 1.0:
        assert abs(expected) < 1e-9 * weight
        tr = simulate(m, 1.0, state=state, output_step=0.1)
        assert tr.success
        net = sum(c["force_y"] for c in tr.contact.values())
        print(f"along 1 s at the balance speed: max |sum F_y| = {np.max(np.abs(net)):.3g} N")
        # within what the integrator's tolerances allow (creep forces ~ f22 * atol / V)
        assert np.max(np.abs(net)) < 1e-6 * weight


@pytest.mark.xfail(strict=True, reason="Exudyn's multistage explicit integrators (RK44, DOPRI5) are inconsistent "
                   "when generalised forces act on held Rxyz rotations (here the car body's roll, loaded by the "
                   "lateral primary forces below its centre of mass): measured drift 2.85e-6 m of the body's 3.24 mm "
                   "offset in 1 s at 0.7 x balance speed; TrapezoidalIndex2 and ExplicitEuler keep the state exactly")
def test_stationary_curving_state_is_kept_by_the_explicit_integrator():
    R, h = 800.0, 0.10
    m = assemble(_two_axle_car(), 0.7 * balance_speed(R, h), route=Route.constant_curve(R, h))
    state = m.state_vector()
    tr = simulate(m, 1.0, state=state, output_step=0.1)
    drift = np.max(np.abs(tr.final_state[:m.n_coordinates] - state[:m.n_coordinates])[_no_spin_angles(m)])
    print(f"drift {drift:.3g} m")
    assert drift < 1e-8


def _conical_bogie():
    ws = Wheelset("ws", 1022, (678, 100, 678), (0, 0, 0.4572), free=("y", "yaw"), r0=0.4572)
    fr = BogieFrame("frame", 2918.9, (6780, 6780, 6780), (0, 0, 0.5012), free=("y", "yaw"))
    sec = (SpringDamper("secondary", "ground", "frame", (0, 0, 0.5012), stiffness=(0, 364600, 0), damping=(0, 58400, 0),
                        rot_stiffness=(0, 0, 4.065e6), rot_damping=(0, 0, 750010)),)
    return two_axle_bogie(ws, fr, 1.074, ConicalContact(0.05, 0.7163), LinearCreep(1.2e7, 1.1e7),
                          primary_half_spacing=0.62, primary_stiffness=(3.646e6, 1.823e6, 0.0), secondary=sec)


def test_bogie_below_critical_speed_reaches_the_stationary_curving_state_after_the_transition():
    """Conical Cooperrider-type bogie at 20 m/s over 20 m straight, a 40 m clothoid and a circular curve
    R = 600 m with 100 mm superelevation: after the transition the motion settles onto the stationary
    curving state, which the Newton solver finds as an equilibrium with a residual below 1e-6 m/s^2
    and which is stable when linearised there."""
    route = Route((Straight(20.0), Transition(40.0), CircularCurve(400.0, 600.0, 0.10)))
    m = assemble(_conical_bogie(), 20.0, route=route)
    tr = simulate(m, 8.0, output_step=0.02)
    assert tr.success and tr.position[-1] == pytest.approx(160.0)
    q, v = steady_state(m, position=tr.position[-1], state=tr.final_state)
    x = np.concatenate([q, v])
    assert np.max(np.abs(accelerations(m, x)[m.free])) < 1e-6
    gap = np.max(np.abs(q - tr.final_state[:m.n_coordinates]))
    ws_y = q[m.index("frame wheelset 1.y")]
    print(f"leading wheelset y = {ws_y * 1e3:.3f} mm in the frame; simulation - stationary state {gap:.2e} m/rad")
    assert gap < 1e-5 * max(1.0, abs(ws_y) / 1e-3)
    assert abs(ws_y) > 1e-4  # a real curving offset, not the centred state
    lm = linearise(m, x)
    assert lm.max_real < 0
    # the steady state really changed through the transition: it is not the straight-track one
    assert np.max(np.abs(q - m.equilibrium)) > 1e-4


@pytest.mark.slow
def test_cooperrider_truck_settles_in_a_curve_after_the_transition(cooperrider):
    """S1002/UIC60 truck on the published model's RSGEO table (kinematic normal forces, SHE creep) at
    30 m/s entering a curve R = 1800 m with 2 deg cant (True's case) through a 60 m clothoid: the
    motion in the curve decays onto a stationary curving state that is an equilibrium of the model.
    (On our table, with its contact jump 0.2 mm off centre, a small oscillation persists at 30 m/s.)"""
    veh = cooperrider.truck(normal="kinematic", table_dy=1e-4, table="rsgeo", G=cooperrider.G_PHYSICAL)
    h = 1.5 * math.sin(math.radians(2.0))
    route = Route((Straight(20.0), Transition(60.0), CircularCurve(500.0, 1800.0, h)))
    m = assemble(veh, 30.0, route=route)
    tr = simulate(m, 6.0, output_step=0.01)
    assert tr.success
    names = [n for n in m.coordinate_names if n.endswith((".y", ".yaw"))]
    rate = lambda sel: max(np.max(np.abs(tr[n + "_dot"][sel])) for n in names)  # noqa: E731
    early, late = rate((tr.t > 2.7) & (tr.t < 3.2)), rate(tr.t > 5.5)
    print(f"max lateral/yaw rate after the transition {early:.3g}, at the end {late:.3g}")
    assert late < 0.2 * early
    q, v = steady_state(m, position=tr.position[-1], state=tr.final_state)
    assert np.max(np.abs(accelerations(m, np.concatenate([q, v]))[m.free])) < 1e-5
    assert np.max(np.abs(q - tr.final_state[:m.n_coordinates])[_no_spin_angles(m)]) < 5e-5


def test_route_position_follows_the_speed_program():
    """s(t) = s0 + v0 t + a t^2 / 2 until the speed reaches v_min, then v_min t."""
    from railmbs.engine import SpeedProgram

    sp = SpeedProgram(30.0, accel=-2.0, s0=100.0)
    assert sp.distance(5.0) == pytest.approx(100.0 + 150.0 - 25.0)
    assert sp.acceleration(5.0) == -2.0
    slow = SpeedProgram(10.0, accel=-2.0, v_min=0.1)
    t_min = (0.1 - 10.0) / -2.0
    assert slow.distance(10.0) == pytest.approx(10.0 * t_min - t_min**2 + 0.1 * (10.0 - t_min))
    assert slow(10.0) == 0.1 and slow.acceleration(10.0) == 0.0


def test_search_start_states_are_the_curving_state_at_the_run_speed():
    """A search's start disturbance on a curve displaces the stationary curving state at the run's
    speed, not the model's equilibrium at its assembly speed: for the suspended conical wheelset of
    the test above (assembled at 10 m/s), the runner's steady state at 20 m/s is the closed-form
    quasi-static (y, psi) at 20 m/s, and the start state adds the disturbance to it."""
    import math as _math

    from railmbs.stability.runs import CriticalSpeedOptions, CriticalSpeedResult, Runner

    R, f, ky, kpsi = 1000.0, 1e7, 1e6, 1e6
    veh = restrained_wheelset(_wheelset(), ConicalContact(LAM, L0), LinearCreep(f, f), ky=ky, kpsi=kpsi,
                              cy=2e4, cpsi=2e4)
    m = assemble(veh, 10.0, route=Route.constant_curve(R))
    A = np.array([[ky, -2 * f], [2 * f * L0 * LAM / R0, kpsi]])
    iy, ipsi = m.index("ws.y"), m.index("ws.yaw")
    r = Runner(m, "ws.y", CriticalSpeedOptions(), CriticalSpeedResult(_math.nan, _math.nan, "", 0.1))
    for V in (10.0, 20.0):
        y, psi = np.linalg.solve(A, [-M_WS * V**2 / R, -2 * f * L0**2 / R])
        x = r.steady(V)
        assert x[iy] == pytest.approx(y, rel=1e-6) and x[ipsi] == pytest.approx(psi, rel=1e-6)
    y10 = np.linalg.solve(A, [-M_WS * 10.0**2 / R, -2 * f * L0**2 / R])[0]
    assert m.equilibrium[iy] == pytest.approx(y10, rel=1e-6)  # the model's own equilibrium is untouched
    start = r.disturbed(20.0, 1e-3)
    assert start[iy] == pytest.approx(r.steady(20.0)[iy] + 1e-3, abs=1e-12)
    assert start[ipsi] == r.steady(20.0)[ipsi]


def test_a_singular_newton_jacobian_is_reported_and_the_settling_run_tried():
    """A cylindrical wheelset (conicity 0) without lateral spring: nothing holds its lateral position,
    so Newton's Jacobian is singular. On straight track the centred state has no residual force and is
    the steady state; in a curve (no steering, residual 11 kN) the search fails with a RuntimeError
    that says so (it was numpy's LinAlgError, which skipped the settling run and ended a study point as
    'failed' at assembly: the tare two-axle wagon at R = 1200 m) and the settling run is tried first."""
    veh = restrained_wheelset(_wheelset(), ConicalContact(0.0, L0), LinearCreep(1e7, 1e7), ky=0.0, kpsi=1e6)
    q, v = steady_state(assemble(veh, 20.0), settle=0.0)
    assert not np.any(q) and not np.any(v)
    m = assemble(veh, 20.0, route=Route.constant_curve(1000.0), find_equilibrium=False)
    with pytest.raises(RuntimeError, match=r"Jacobian is singular at Newton step 1 \(residual 1.1\de\+04 N\)$"):
        steady_state(m, settle=0.0)
    with pytest.raises(RuntimeError, match=r"singular .*; again after a 1 s run at 20 m/s: .*Jacobian is singular"):
        steady_state(m, settle=1.0)

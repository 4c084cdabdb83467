"""Engine with the S1002/UIC60 contact table: steady states, linearisation, limit cycles, derailment."""

import numpy as np
import pytest
from scipy.optimize import brentq

from railmbs.engine import accelerations, assemble, linearise, simulate
from railmbs.vehicle import (
    ConicalContact,
    CreepLawSpec,
    SpecError,
    SpringDamper,
    TableContact,
    VehicleSpec,
    Wheelset,
    restrained_wheelset,
)

TABLE_DY = 2e-5


@pytest.fixture(scope="module")
def wheelset_model(cooperrider):
    """A Cooperrider wheelset (y, yaw, spin) restrained by the primary stiffness to a frame moving
    with the vehicle; S1002/UIC60 1:40, Shen-Hedrick-Elkins, quasi-static normal loads."""
    tab = cooperrider.contact_table(TABLE_DY)
    ws = Wheelset("ws", 1022.0, (678.0, 80.0, 678.0), (0, 0, 0.425), free=("y", "yaw", "pitch"), r0=0.425)
    veh = restrained_wheelset(ws, TableContact(tab, nu=0.27), CreepLawSpec("she", G=cooperrider.G_PHYSICAL, nu=0.27,
                                                                           mu=0.15),
                              ky=3.646e6, kpsi=2.803e6, wheel_load=66602.3)
    return assemble(veh, 30.0)


def _max_real(model, V):
    ev = linearise(model, speed=V).eigenvalues
    return ev[np.abs(ev) > 1e-6].real.max()


@pytest.fixture(scope="module")
def hopf(wheelset_model):
    return brentq(lambda v: _max_real(wheelset_model, v), 60.0, 200.0, xtol=1e-3)


def test_hunting_in_flange_contact_above_the_linear_critical_speed(wheelset_model, hopf):
    """At 1.1 times the linear critical speed 0.5 mm grow into a sustained flange-contact cycle
    (measured: peaks of the last five 0.6 s windows 6.32-6.34 mm; before the spin became a
    coordinate of its own they varied irregularly between 6.33 and 6.74 mm)."""
    print(f"restrained S1002 wheelset: linear critical speed {hopf:.2f} m/s")
    tr = simulate(wheelset_model, 6.0, wheelset_model.disturbed_state(ws__y=5e-4), speed=1.1 * hopf,
                  output_step=0.002)
    assert tr.status == "completed", tr.message
    y = tr["ws.y"]
    windows = [np.abs(w).max() for w in np.array_split(y[len(y) // 2:], 5)]
    print("amplitude in the last five windows (mm):", np.round(np.array(windows) * 1e3, 3))
    assert min(windows) > 6.3e-3  # grown from 0.5 mm into flange contact (from 6.3 mm) in every window
    assert max(windows) < 7.5e-3  # and held there by the flange, far from climbing it
    assert max(windows) / min(windows) < 1.05  # and steady: a limit cycle
    c = tr.contact["ws"]
    assert c["angle_left"].max() > 1.0  # the flange (70 deg flank) is reached
    # quasi-static normal forces: the two wheels carry twice the static load together ...
    both = (c["normal_left"] > 0) & (c["normal_right"] > 0)
    # (to the tolerance of the three secant iterations on the creep forces: 2e-5 measured)
    assert np.allclose(c["vertical_left"][both] + c["vertical_right"][both], 2 * 66602.3, rtol=1e-4)
    # ... and the flange force loads the flanging wheel
    flange = c["angle_left"] > 1.0
    assert c["normal_left"][flange].max() > 2 * 66602.3
    assert np.all(c["normal_left"] >= 0) and np.all(c["normal_right"] >= 0)


@pytest.mark.parametrize("normal", ["kinematic", "elastic"])
def test_longitudinal_creepage_is_the_rolling_radius_difference(cooperrider, normal):
    """A wheelset displaced laterally by y in rigid contact (elastic: placed at the table's height and
    roll, pressed 20 um into the rails; kinematic: its z and roll held, the contact points taken in
    rigid contact), rolling at the
    nominal spin V / r_c without yaw: the longitudinal creepage of each wheel is (r_c - r(y)) / r_c with
    the table's rolling radius r(y), for our table and the RSGEO one. (Quasi-static contact once missed
    the roll of the spin axis, which reversed the sign on the RSGEO table.)"""
    for table in ("railmbs", "rsgeo"):
        m = assemble(cooperrider.truck(table=table, normal=normal, table_dy=TABLE_DY, G=cooperrider.G_PHYSICAL), 50.0)
        el = next(iter(m.elements.values()))
        t = el.contact.table
        for y in (-4e-3, -1e-3, 1e-3, 2.5e-3, 4e-3):
            z_r, phi_r = el.rigid_contact(y)
            # elastic: 20 um below rigid contact, so that the wheels carry load
            pose = (0.0, y, z_r - 2e-5 if normal == "elastic" else 0.0), (phi_r if normal == "elastic" else 0.0, 0, 0)
            st = el.evaluate(0.0, *pose, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
            for k, side in enumerate(("left", "right")):
                expected = (el.r_centre - t(f"{side}_r", y)) / el.r_centre
                assert st.creepage[k][0] == pytest.approx(expected, rel=2e-3, abs=1e-7), (table, y, side)


def test_disturbance_decays_at_low_speed_but_not_below_the_linear_critical_speed(wheelset_model, hopf):
    """At 40 m/s a 0.5 mm disturbance dies out. At 0.7 of the linear critical speed it does not: the
    S1002 wheelset hunts there already (subcritical Hopf bifurcation, the nonlinear critical speed
    lies below the linear one)."""
    tr = simulate(wheelset_model, 2.0, wheelset_model.disturbed_state(ws__y=5e-4), speed=40.0)
    assert np.abs(tr["ws.y"][-50:]).max() < 0.1 * 5e-4
    tr = simulate(wheelset_model, 2.0, wheelset_model.disturbed_state(ws__y=5e-4), speed=0.7 * hopf)
    late = np.abs(tr["ws.y"][-100:]).max()
    print(f"at {0.7 * hopf:.1f} m/s the oscillation settles at {late * 1e3:.2f} mm")
    assert late > 5e-4


def test_linearisation_contains_the_wheel_rail_forces(cooperrider):
    """Exudyn's linearisation against a finite-difference Jacobian of the full right-hand side
    (accelerations computed by Exudyn with the connector user functions) at the truck's steady state."""
    m = assemble(cooperrider.truck(table="railmbs", G=cooperrider.G_PHYSICAL, table_dy=TABLE_DY), 50.0)
    lm = linearise(m, speed=50.0)
    x0 = m.state_vector()
    n, f = m.n_coordinates, m.free
    cols = list(f) + [n + i for i in f]
    J = np.zeros((len(f), len(cols)))
    for k, c in enumerate(cols):
        h = 1e-7 if c < n else 1e-5
        xp, xm = x0.copy(), x0.copy()
        xp[c] += h
        xm[c] -= h
        J[:, k] = (accelerations(m, xp)[f] - accelerations(m, xm)[f]) / (2 * h)
    A_lower = lm.A[len(f):, :]
    rel = np.linalg.norm(A_lower - J) / np.linalg.norm(J)
    print(f"relative difference of the linearisation: {rel:.2e}")
    assert rel < 1e-4
    # and the creep forces matter: without them the wheelset yaw would not couple to its lateral motion
    iy, ipsi = m.free_names.index("truck leading wheelset.y"), m.free_names.index("truck leading wheelset.yaw")
    assert abs(A_lower[ipsi, iy]) > 1e3


def test_full_car_static_wheel_loads_equal_the_weight_distribution(cooperrider):
    m = assemble(cooperrider.car(table="railmbs", G=cooperrider.G_PHYSICAL, table_dy=TABLE_DY), 50.0)
    x = m.state_vector()
    loads = []
    for name, el in m.elements.items():
        i = m.index(f"{name}.x")
        n = m.n_coordinates
        st = el.evaluate(0.0, *el.wheelset_state(x[:n], x[n:], i))
        loads += list(st.vertical)
    weight = m.vehicle.total_mass * m.vehicle.gravity
    print("wheel loads (N):", np.round(loads, 2), "weight / 8 =", weight / 8)
    assert sum(loads) == pytest.approx(weight, rel=1e-7)
    assert np.allclose(loads, weight / 8, rtol=1e-6)  # a symmetric car: every wheel the same


def test_truck_steady_state_is_an_equilibrium(cooperrider):
    m = assemble(cooperrider.truck(table="railmbs", G=cooperrider.G_PHYSICAL, table_dy=TABLE_DY), 50.0)
    acc = accelerations(m, m.state_vector())
    assert np.max(np.abs(acc[m.free])) < 1e-5
    # the centred wheelsets sink by the Hertz approach below rigid contact
    z = m.equilibrium[m.index("truck leading wheelset.z")]
    assert -4e-4 < z < -1e-4


def test_derailment_is_a_status_not_a_crash(cooperrider):
    tab = cooperrider.contact_table(TABLE_DY)
    keep = np.abs(tab.y) <= 6e-3  # the table ends before the flange (contact from 6.2 mm)
    short = type(tab)(tab.y[keep], tab.data[keep], tab.columns, tab.r0, tab.description)
    ws = Wheelset("ws", 1022.0, (678.0, 80.0, 678.0), (0, 0, 0.425), free=("y", "yaw", "pitch"), r0=0.425)
    veh = restrained_wheelset(ws, TableContact(short, nu=0.27), CreepLawSpec("she", mu=0.15), ky=3.646e6,
                              kpsi=2.803e6, wheel_load=66602.3)
    m = assemble(veh, 30.0)
    tr = simulate(m, 2.0, m.disturbed_state(ws__y=5.5e-3), speed=180.0)
    assert tr.status == "derailed"
    assert "left its contact table" in tr.message
    assert tr.t[-1] < 2.0


def test_simulation_continues_from_its_final_state(wheelset_model):
    x0 = wheelset_model.disturbed_state(ws__y=5e-4)
    tol = dict(rtol=1e-9, atol=1e-12)
    a = simulate(wheelset_model, 0.4, x0, speed=40.0, **tol)
    b = simulate(wheelset_model, 0.4, a.final_state, speed=40.0, **tol)
    whole = simulate(wheelset_model, 0.8, x0, speed=40.0, **tol)
    iy = wheelset_model.index("ws.y")
    assert abs(b.q[0][iy] - a.q[-1][iy]) == 0.0
    assert b.q[-1][iy] == pytest.approx(whole.q[-1][iy], abs=1e-7)  # 2e-4 of the disturbance
    assert a.run["exudyn"] and a.run["railmbs"]


@pytest.mark.parametrize(
    "build, match",
    [
        (lambda: Wheelset("w", -1.0, (1, 1, 1)), r"w\.mass must be positive \(kg\)"),
        (lambda: Wheelset("w", 1000.0, (1, 1, 1), r0=460.0), r"r0 must be given in m"),
        (lambda: SpringDamper("s", "ground", "b", (0, 0, 0), stiffness=(-1, 0, 0)), r"s\.stiffness .*N/m"),
        (lambda: VehicleSpec("v", (Wheelset("w", 1e3, (1, 1, 1)),), (SpringDamper("s", "ground", "x", (0, 0, 0)),),
                             ConicalContact(0.1, 0.75), CreepLawSpec()), "unknown body 'x'"),
        (lambda: VehicleSpec("v", (Wheelset("w", 1e3, (1, 1, 1)),), (), ConicalContact(0.1, 0.75), CreepLawSpec()),
         "use LinearCreep"),
    ],
)
def test_bad_vehicle_input_fails_at_build_time(build, match):
    with pytest.raises(SpecError, match=match):
        build()


def _chain_eigenvalues(m1, m2, k1, c1, k2):
    """Two masses in a chain: m1 on (k1, c1) to m2, m2 on k2 to ground; first-order eigenvalues."""
    M = np.diag([m1, m2])
    K = np.array([[k1, -k1], [-k1, k1 + k2]])
    C = np.array([[c1, -c1], [-c1, c1]])
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    return np.linalg.eigvals(A)


def test_full_car_body_bounce_and_pitch_match_the_suspension_chain(cooperrider):
    """Four-axle car: the car body's bounce and pitch eigenvalues from the Exudyn linearisation
    against two-mass chains built from the data sheet (car body on the secondary springs and
    dampers, frames on the primary springs, wheelsets on the much stiffer Hertz contact taken as
    ground). Pitch also gets the secondary longitudinal springs h2 below the body's centre of mass
    and the frames' antisymmetric bounce. Assembly errors (a missing spring, a wrong lever arm, a
    wrong inertia) move these by far more than the tolerance."""
    cr = cooperrider
    m = assemble(cr.car(table="railmbs", G=cr.G_PHYSICAL, table_dy=TABLE_DY), 20.0)
    ev = linearise(m, speed=20.0).eigenvalues
    ks, cs, kp = 4 * cr.K5, 4 * cr.D1, 8 * cr.K3  # whole car
    bounce = _chain_eigenvalues(cr.M_CAR, 2 * cr.M_FRAME, ks, cs, kp)
    klong, clong = 4 * cr.K6 * cr.H2**2, 4 * cr.D6 * cr.H2**2
    u = cr.U1
    # pitch theta of the body and antisymmetric frame bounce w (front +w, rear -w), in units of u1 theta
    M = np.diag([cr.I_CAR[1] / u**2, 2 * cr.M_FRAME])
    K = np.array([[ks + klong / u**2, -ks], [-ks, ks + kp]])
    C = np.array([[cs + clong / u**2, -cs], [-cs, cs]])
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    pitch = np.linalg.eigvals(A)
    for name, ref_ev in (("bounce", bounce), ("pitch", pitch)):
        body = ref_ev[np.argmin(np.abs(ref_ev))]  # the low (car-body) mode of the chain
        got = ev[np.argmin(np.abs(ev - body))]
        rel = abs(got - body) / abs(body)
        print(f"car body {name}: Exudyn {got:.5f}, chain {body:.5f} 1/s ({abs(body.imag) / (2 * np.pi):.3f} Hz), "
              f"relative difference {rel:.2e}")
        assert rel < 2e-3


def _wheel_loads_across(cooperrider, fade: float, ys: np.ndarray) -> np.ndarray:
    """Track-vertical force on each wheel of the truck's leading wheelset (N) held at each lateral
    displacement of ``ys`` (m) at its rigid-contact height and roll plus the static sink."""
    m = assemble(cooperrider.truck(table="railmbs", G=cooperrider.G_PHYSICAL, table_dy=1e-5, fade=fade), 50.0)
    name = "truck leading wheelset"
    el, i, n = m.elements[name], m.index(f"{name}.x"), m.n_coordinates
    x = m.state_vector()
    q, v = x[:n].copy(), x[n:].copy()
    sink = q[i + 2] - el.rigid_contact(0.0)[0]
    loads = []
    for y in ys:
        z_r, phi_r = el.rigid_contact(y)
        q[i + 1], q[i + 2], q[i + 3] = y, z_r + sink, phi_r
        loads.append(el.evaluate(0.0, *el.wheelset_state(q, v, i)).vertical)
    return np.array(loads)


def test_second_contact_points_leave_the_two_point_table_without_a_force_jump(cooperrider):
    """Our S1002/UIC60 table loses its second contact point at y = +-0.49 mm with a gap of 10 um, less
    than the static approach (70 um): without the fade the load on it drops out within one row (a
    jump of 85 kN in the wheel's vertical force, measured, which stopped Newton's method on the
    truck's periodic orbits); with the default fade the force changes by at most 1.5 kN per 0.5 um."""
    ys = np.arange(-0.8e-3, 0.8e-3, 5e-7)
    steps = {fade: np.abs(np.diff(_wheel_loads_across(cooperrider, fade, ys), axis=0)).max()
             for fade in (0.0, TableContact.__dataclass_fields__["fade"].default)}
    print("largest change of a wheel's vertical force per 0.5 um (N):", {k: round(v, 1) for k, v in steps.items()})
    assert steps[0.0] > 5e4  # the jump is there without the fade
    assert max(steps.values()) == steps[0.0]
    assert min(steps.values()) < 3e3


def test_normal_damping_fades_in_with_the_approach():
    """The damping weight is 0 at first touch and 1 from DAMPING_ONSET on, continuous in value and
    slope (C1), so a point entering contact with a nonzero approach rate takes no force at once."""
    from railmbs.engine import wheelrail_kernel as wk

    d = wk.DAMPING_ONSET
    assert wk.damping_onset(0.0) == 0.0
    assert wk.damping_onset(d) == pytest.approx(1.0)
    assert wk.damping_onset(2 * d) == 1.0
    h = 1e-9 * d
    assert (wk.damping_onset(h) - wk.damping_onset(0.0)) / h < 1e-6 / d  # zero slope at touch
    assert abs(wk.damping_onset(d - h) - 1.0) / h < 1e-6 / d  # and at the onset
    s = np.linspace(0, d, 101)
    w = np.array([wk.damping_onset(p) for p in s])
    assert np.all(np.diff(w) >= 0)


def test_fade_must_not_be_negative(cooperrider):
    with pytest.raises(SpecError, match="fade"):
        TableContact(cooperrider.contact_table(TABLE_DY), fade=-0.1)

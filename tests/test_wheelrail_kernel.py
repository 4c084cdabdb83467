"""The compiled wheel-rail equations (railmbs.engine.wheelrail_kernel), the one implementation.

Checked against things computed independently of the kernel: the inputs each contact point hands
to the contact library's creep laws (validated against Kalker's tables and CONTACT in test_creep.py;
the whole quasi-static chain against railmbs.reference_wheelrail in
test_lateral_truck_reference.py), the sum of
the point forces, the Rxyz mapping of force and moment onto the node coordinates written out here,
the closed-form linear forces of a conical wheelset, and the out-of-table flag. Random wheelset
states span flange contact on both sides, two-point contact, lift-off and the edge of the table."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from railmbs.contact import creep_forces
from railmbs.engine import assemble, linearise, simulate
from railmbs.engine import wheelrail_kernel as wk
from railmbs.track import FlexibleTrack, Route
from railmbs.vehicle import BogieFrame, ConicalContact, CreepLawSpec, LinearCreep, Wheelset, two_axle_bogie


def _states(n: int, seed: int = 3, y_max: float = 9e-3):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        disp = [rng.normal(0, 1e-3), rng.uniform(-y_max, y_max), rng.normal(0, 6e-5)]
        rot = [rng.normal(0, 1e-3), rng.normal(0, 1e-2), rng.normal(0, 4e-3)]
        vel = list(rng.normal(0, [0.05, 0.1, 0.01]))
        angvel = list(rng.normal(0, [0.02, 0.5, 0.05]))
        yield disp, rot, vel, angvel


def _truck_element(cooperrider, **params):
    m = assemble(cooperrider.truck(table="railmbs", G=cooperrider.G_PHYSICAL, table_dy=2e-5, **params), 70.0)
    return m, next(iter(m.elements.values()))


LAWS = {
    "she": {},
    "kalker": {},
    "vermeulen_johnson": {},
    "polach": {"kA": 0.6, "kS": 0.3, "A_fric": 0.4, "B_fric": 0.6, "speed": 70.0},
    "fastsim": {"nx": 12, "ny": 12, "bound": "elliptic"},
}


@pytest.mark.parametrize("law", list(LAWS))
@pytest.mark.parametrize("normal", ["elastic", "kinematic"])
def test_kernel_passes_each_point_to_the_contact_library_law(cooperrider, law, normal):
    """Plumbing: at every contact point the kernel gives the library law its point's creepages,
    semi-axes, load and Kalker coefficients (the kernel calls the laws' compiled cores, so this cannot
    check the laws themselves: test_creep.py holds them against Kalker's tables and CONTACT, and the
    whole chain of quasi-static contact is checked against an implementation of its own in
    test_lateral_truck_reference.py)."""
    spec = cooperrider.truck(table="railmbs", G=cooperrider.G_PHYSICAL, table_dy=2e-5, normal=normal)
    creep = CreepLawSpec(law, G=cooperrider.G_PHYSICAL, mu=0.3, options=LAWS[law])
    m = assemble(dataclasses.replace(spec, creep=creep), 70.0)
    el = next(iter(m.elements.values()))
    points, two_point, worst = 0, 0, 0.0
    n = 60 if law == "fastsim" else 200
    for disp, rot, vel, angvel in _states(n):
        rows = el.points(0.0, disp, rot, vel, angvel)
        two_point += int(np.sum(rows[:, wk.D_WHEEL] == 0) > 1 or np.sum(rows[:, wk.D_WHEEL] == 1) > 1)
        for d in rows:
            if d[wk.D_N] <= 0:
                continue
            points += 1
            ref = creep_forces(law, d[wk.D_XIX], d[wk.D_XIY], d[wk.D_SPIN], d[wk.D_A], d[wk.D_B], d[wk.D_N], 0.3,
                               G=cooperrider.G_PHYSICAL, nu=creep.nu,
                               coefficients=(d[wk.D_C11], d[wk.D_C22], d[wk.D_C23]), **LAWS[law])
            got = np.array([d[wk.D_FX], d[wk.D_FY], d[wk.D_MZ]])
            want = np.array(ref.as_tuple(), dtype=float)
            worst = max(worst, float(np.max(np.abs(got - want)) / max(np.max(np.abs(want)), 1.0)))
        F, _ = el.forces(0.0, disp, rot, vel, angvel)
        # on straight track the totals are the sums of the point forces in the track axes
        assert F[1] == pytest.approx(float(np.sum(rows[:, wk.D_LAT])), rel=1e-12, abs=1e-6)
        assert F[2] == pytest.approx(float(np.sum(rows[:, wk.D_VERT])), rel=1e-12, abs=1e-6)
    assert points > n  # the states load the wheels
    if normal == "elastic":
        assert two_point > 5  # the states reach second contact points
    assert worst < 1e-12


def test_semi_axes_follow_hertz_scaling(cooperrider):
    """a and b grow as N^(1/3) at a fixed contact point (Hertz)."""
    _, el = _truck_element(cooperrider)
    z0 = el.rigid_contact(0.0)[0]
    rows = [el.points(0.0, [0.0, 0.0, z0 - dz], [0.0] * 3, [0.0] * 3, [0.0] * 3) for dz in (3e-5, 9e-5)]
    (n1, a1, b1), (n2, a2, b2) = [(r[0, wk.D_N], r[0, wk.D_A], r[0, wk.D_B]) for r in rows]
    assert n2 > 2 * n1 > 0
    assert a2 / a1 == pytest.approx((n2 / n1) ** (1 / 3), rel=1e-9)
    assert b2 / b1 == pytest.approx((n2 / n1) ** (1 / 3), rel=1e-9)


@pytest.mark.parametrize("flexible", [None, "lateral", "both"])
def test_generalised_forces_map_force_and_moment_onto_the_coordinates(cooperrider, flexible):
    """The object's user function over (wheelset node, spin, track masses) equals the force and
    moment of ``evaluate`` mapped by hand: forces on x, y, z, G^T M on the Rxyz angles (zero on held
    coordinates), the moment about the rolled and yawed axle on the spin, and the reactions -Fy, -Fz
    on the track masses."""
    route = None
    if flexible is not None:
        ft = FlexibleTrack(200.0, 4e7, 2e5, *((300.0, 1e8, 5e5) if flexible == "both" else (None, None, None)))
        route = Route.straight(flexible=ft)
    m = assemble(cooperrider.truck(table="railmbs", G=cooperrider.G_PHYSICAL, table_dy=2e-5), 70.0, route=route)
    el = next(iter(m.elements.values()))
    assert el.spin_dofs == 1 and el.track_dofs == {None: 0, "lateral": 1, "both": 2}[flexible]
    n = 7 + el.track_dofs
    rng = np.random.default_rng(5)
    worst = 0.0
    for disp, rot, vel, angvel in _states(100):
        q, q_t = np.zeros(n), np.zeros(n)
        q[:3], q[3], q[4], q[5], q[6] = disp, rot[0], 0.0, rot[2], rot[1]
        q_t[:3], q_t[3], q_t[5], q_t[6] = vel, angvel[0], angvel[2], angvel[1]
        q[7:] = rng.normal(0, 2e-4, n - 7)
        q_t[7:] = rng.normal(0, 1e-2, n - 7)
        got = np.asarray(el.generic_user_function(None, 0.0, 0, q, q_t))
        # the same by hand: state relative to the track masses, angular velocity of the Rxyz node plus spin
        rel_q, rel_v = q[:3].copy(), q_t[:3].copy()
        rel_q[1:1 + el.track_dofs] -= q[7:]
        rel_v[1:1 + el.track_dofs] -= q_t[7:]
        a, b = q[3], q[4]
        G = np.array([[1, 0, math.sin(b)], [0, math.cos(a), -math.sin(a) * math.cos(b)],
                      [0, math.sin(a), math.cos(a) * math.cos(b)]])
        axle = np.array([-math.sin(q[5]) * math.cos(a), math.cos(q[5]) * math.cos(a), math.sin(a)])
        w = G @ q_t[3:6] + q_t[6] * axle
        F, M = el.forces(0.0, rel_q, (q[3], q[6], q[5]), rel_v, w)
        want = np.concatenate([np.concatenate([F, G.T @ np.array(M)]) * np.array(el.free_mask), [np.dot(M, axle)],
                               [-F[1], -F[2]][:el.track_dofs]])
        worst = max(worst, float(np.max(np.abs(got - want)) / max(np.max(np.abs(want)), 1.0)))
    assert worst < 1e-12


def test_conical_wheelset_gives_the_linear_creep_forces_in_closed_form():
    """Conical wheels, linear creep, small motion: Fy = -2 f22 (ydot / V - psi) and Mz = -2 f11 l0
    (l0 psidot / V + lambda y / r0) (Wickens), to first order."""
    f11, f22, lam, l0, r0, V = 1.2e7, 1.1e7, 0.15, 0.7163, 0.4572, 50.0
    ws = Wheelset("ws", 1022, (678, 80, 678), (0, 0, r0), free=("y", "yaw"), r0=r0)
    fr = BogieFrame("frame", 2918.9, (6780, 6780, 6780), (0, 0, 0.5), free=("y", "yaw"))
    veh = two_axle_bogie(ws, fr, 1.074, ConicalContact(lam, l0), LinearCreep(f11, f22),
                         primary_half_spacing=0.62, primary_stiffness=(3.6e6, 1.8e6, 0.0))
    el = next(iter(assemble(veh, V).elements.values()))
    y, psi, yd, psid = 1e-5, 5e-6, 1e-4, 3e-5
    F, M = el.forces(0.0, (0.0, y, 0.0), (0.0, 0.0, psi), (0.0, yd, 0.0), (0.0, 0.0, psid))
    assert F[1] == pytest.approx(-2 * f22 * (yd / V - psi), rel=1e-3)
    # the gyroscopic couple of the nominal spin acts in roll only for a yaw rate: yaw moment from creep
    assert M[2] == pytest.approx(-2 * f11 * l0 * (l0 * psid / V + lam * y / r0), rel=1e-3)
    with pytest.raises(ValueError, match="LinearCreep"):
        bad = dataclasses.replace(veh, creep=CreepLawSpec("she"))
        assemble(bad, V)


def test_out_of_table_flag_on_a_canted_curve(cooperrider):
    m = assemble(cooperrider.truck(table="railmbs", G=cooperrider.G_PHYSICAL, table_dy=2e-5), 40.0,
                 route=Route.constant_curve(600.0, 0.1))
    el = next(iter(m.elements.values()))
    assert el.track is not None
    el.out_of_table = False
    el.forces(0.0, [0.0, 0.0, 0.0], [0.0] * 3, [0.0] * 3, [0.0] * 3)
    assert not el.out_of_table
    el.forces(0.0, [0.0, 0.05, 0.0], [0.0] * 3, [0.0] * 3, [0.0] * 3)  # 50 mm: beyond the table
    assert el.out_of_table


def test_fastsim_truck_runs_compiled_and_converges_with_the_grid(cooperrider):
    """FASTSIM is compiled into the wheel-rail kernel too (before, it fell back to a Python path): the
    truck runs with it, and its hunting eigenvalue at 70 m/s converges with the FASTSIM grid
    (measured: 6.4247 Hz on 12 x 12, 6.4029 Hz on 40 x 40; SHE 6.189 Hz, Kalker linear 6.130 Hz)."""
    freq = {}
    for n in (12, 40):
        spec = cooperrider.truck(table="railmbs", G=cooperrider.G_PHYSICAL, table_dy=2e-5)
        spec = dataclasses.replace(spec, creep=CreepLawSpec("fastsim", G=cooperrider.G_PHYSICAL, mu=0.3,
                                                            options={"nx": n, "ny": n}))
        m = assemble(spec, 70.0)
        assert m.info["wheel_rail"].elements[0]._kernel_params[wk.P_LAW] == wk.LAW_CODES["fastsim"]
        ev = linearise(m, speed=70.0).eigenvalues
        f = np.abs(ev.imag) / (2 * np.pi)
        k = np.argmax(np.where((f > 1) & (f < 10), ev.real, -np.inf))
        freq[n] = f[k]
    assert 5.5 < freq[40] < 7.5
    assert abs(freq[12] / freq[40] - 1) < 0.01
    x0 = m.disturbed_state(**{"truck leading wheelset__y": 3e-3})
    tr = simulate(m, 0.3, x0, speed=70.0, solver="implicit", max_step=5e-4, output_step=0.01)
    assert tr.status == "completed" and np.ptp(tr["truck leading wheelset.y"]) > 1e-3


@pytest.mark.parametrize("case", ["entry", "flexible"])
def test_trajectory_contact_history_equals_evaluate_at_every_output(cooperrider, case):
    """``simulate`` fills the contact history in one compiled call per wheelset
    (``WheelRailElement.history``); it equals :meth:`evaluate` (via ``observe``) at every output time,
    on a curve entry (track samples along the route) and on flexible track (relative coordinates)."""
    from railmbs.track import parse_track

    if case == "entry":
        m = assemble(cooperrider.truck(), 30.0, route=parse_track("entry:R=600,h=0.1,ST=20,TC=40,CC=200"))
        V = 30.0
    else:
        ft = FlexibleTrack(200.0, 4e7, 2e5, 300.0, 1e8, 5e5)
        m = assemble(cooperrider.truck(table="railmbs", G=cooperrider.G_PHYSICAL, table_dy=2e-5), 70.0,
                     route=Route.straight(flexible=ft))
        V = 70.0
    x0 = m.disturbed_state(**{"truck leading wheelset__y": 4.5e-3})
    tr = simulate(m, 0.4, x0, speed=V, solver="implicit", max_step=5e-4, output_step=0.005, position=0.0)
    assert tr.status == "completed"
    m.speed.s0 = 0.0  # observe at the run's route positions
    for name, el in m.elements.items():
        i0 = m.index(f"{name}.x")
        h = tr.contact[name]
        assert h["normal_left"].size == tr.t.size and np.median(h["normal_left"] + h["normal_right"]) > 1e5
        for k in range(0, tr.t.size, 7):
            st = el.observe(tr.t[k], tr.q[k], tr.v[k], i0)
            for j, side in enumerate(("left", "right")):
                assert h[f"normal_{side}"][k] == st.normal[j]
                assert h[f"lateral_{side}"][k] == st.lateral[j]
                assert h[f"y_over_q_{side}"][k] == st.y_over_q[j]
                assert h[f"xi_y_{side}"][k] == st.creepage[j][1]
                np.testing.assert_array_equal(h[f"angle_{side}"][k], st.contact_angle[j])
            assert h["force_y"][k] == st.force[1]

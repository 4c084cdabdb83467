"""Flexible track: lateral (and vertical) track masses under each wheelset (railmbs.track.FlexibleTrack)."""

import numpy as np
import pytest
from scipy.optimize import brentq

from railmbs.engine import accelerations, assemble, linearise, simulate
from railmbs.track import FlexibleTrack, Route, TrackSpecError
from railmbs.vehicle import ConicalContact, LinearCreep, Wheelset, restrained_wheelset

R0, L0, LAM, M_WS = 0.45, 0.75, 0.15, 1500.0


def _wheelset(**kw):
    ws = Wheelset("ws", M_WS, (800, 100.0, 800), (0, 0, R0), free=("y", "yaw"), r0=R0)
    return restrained_wheelset(ws, ConicalContact(LAM, L0), LinearCreep(1e7, 1e7), **kw)


@pytest.mark.parametrize("kwargs, match", [
    (dict(lateral_mass=-1.0, lateral_stiffness=4e7), "lateral_mass must be a positive number \\(kg\\)"),
    (dict(lateral_mass=200.0, lateral_stiffness=0.0), "lateral_stiffness must be a positive number \\(N/m\\)"),
    (dict(lateral_mass=200.0, lateral_stiffness=4e7, lateral_damping=-5.0), "lateral_damping .*\\(N s/m\\)"),
    (dict(lateral_mass=200.0, lateral_stiffness=4e7, vertical_mass=300.0), "together"),
])
def test_bad_track_parameters_name_the_parameter_and_unit(kwargs, match):
    with pytest.raises(TrackSpecError, match=match):
        FlexibleTrack(**kwargs)


def test_lateral_track_mass_carries_the_curving_force():
    """Free conical wheelset in a constant curve (R = 1000 m, no cant, 20 m/s) on a laterally flexible
    track (k = 40 MN/m): the track spring carries the centrifugal force, y_track = -m V^2 / (R k), and
    the wheelset keeps the pure-rolling offset relative to the displaced track."""
    R, V, k = 1000.0, 20.0, 4e7
    m = assemble(_wheelset(), V, route=Route.constant_curve(R, flexible=FlexibleTrack(200.0, k, 2e5)))
    assert m.n_coordinates == 7 and "ws track.y" in m.free_names  # one extra DOF per wheelset
    y_track = m.equilibrium[m.index("ws track.y")]
    y_rel = m.equilibrium[m.index("ws.y")] - y_track
    print(f"track deflection {y_track * 1e6:.4f} um, wheelset relative offset {y_rel * 1e3:.6f} mm")
    assert y_track == pytest.approx(-M_WS * V**2 / (R * k), rel=1e-9)
    assert y_rel == pytest.approx(-R0 * L0 / (LAM * R), rel=1e-9)
    assert np.max(np.abs(accelerations(m, m.state_vector())[m.free])) < 1e-9


def test_stiff_flexible_track_reproduces_rigid_track_and_a_soft_one_shifts_the_critical_speed():
    """Wickens case A (ky = kpsi = 1e6): linear critical speed on rigid track, on a very stiff track
    (1e10 N/m) and on a soft one (4e7 N/m, 200 kg)."""
    def vcrit(route):
        m = assemble(_wheelset(ky=1e6, kpsi=1e6), 20.0, route=route)
        return brentq(lambda v: linearise(m, speed=v).max_real, 20.0, 80.0, xtol=1e-7)

    rigid = vcrit(None)
    stiff = vcrit(Route.straight(flexible=FlexibleTrack(200.0, 1e10, 2e5)))
    soft = vcrit(Route.straight(flexible=FlexibleTrack(200.0, 4e7, 2e5)))
    print(f"Wickens A: rigid {rigid:.5f}, stiff track {stiff:.5f}, soft track {soft:.5f} m/s")
    assert rigid == pytest.approx(46.2706, rel=1e-5)
    assert stiff == pytest.approx(rigid, rel=1e-5)
    assert abs(soft - rigid) > 10 * abs(stiff - rigid)


def test_vertical_track_mass_carries_the_wheel_loads(cooperrider):
    """Elastic S1002 truck on a laterally and vertically flexible track: in the static equilibrium
    each vertical track mass deflects by the wheelset's vertical contact force over its stiffness;
    a vertical mass with quasi-static normal forces is refused."""
    kv = 1e8
    ft = FlexibleTrack(200.0, 4e7, 2e5, 300.0, kv, 5e5)
    veh = cooperrider.truck(table="railmbs", G=cooperrider.G_PHYSICAL, normal="elastic", table_dy=1e-4)
    m = assemble(veh, 30.0, route=Route.straight(flexible=ft))
    assert m.n_coordinates == 18 + 2 + 4  # bodies, two spin coordinates, two track masses per wheelset
    x = m.state_vector()
    n = m.n_coordinates
    for name, el in m.elements.items():
        st = el.evaluate(0.0, *el.wheelset_state(x[:n], x[n:], m.index(f"{name}.x")))
        z_track = x[m.index(f"{name} track.z")]
        print(f"{name}: track z {z_track * 1e3:.4f} mm, vertical force {sum(st.vertical):.1f} N")
        assert z_track == pytest.approx(-sum(st.vertical) / kv, rel=1e-6)
    tr = simulate(m, 0.2)
    assert tr.success
    with pytest.raises(ValueError, match="vertical track mass needs elastic normal contact"):
        assemble(cooperrider.truck(table="railmbs", G=cooperrider.G_PHYSICAL, normal="kinematic", table_dy=1e-4), 30.0,
                 route=Route.straight(flexible=ft))

"""The compiled wheel-rail kernel gives the forces of the Python reference (WheelRailElement.evaluate).

Random wheelset states span flange contact on both sides, two-point contact, lift-off and the edge of
the table; every creep law the kernel covers, both normal-force models, conical wheels and a canted
curve are compared. The two paths compute the same equations in a different order, so they agree to
rounding (relative 1e-11 of the largest component here)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from railmbs.engine import assemble, simulate
from railmbs.engine import wheelrail_kernel as wk
from railmbs.track import Route
from railmbs.vehicle import BogieFrame, ConicalContact, CreepLawSpec, LinearCreep, Wheelset, two_axle_bogie

pytestmark = pytest.mark.skipif(not wk.HAVE_NUMBA, reason="numba not installed: the Python path is used")


def _states(n: int, seed: int = 3, y_max: float = 9e-3):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        disp = [rng.normal(0, 1e-3), rng.uniform(-y_max, y_max), rng.normal(0, 6e-5)]
        rot = [rng.normal(0, 1e-3), rng.normal(0, 1e-2), rng.normal(0, 4e-3)]
        vel = list(rng.normal(0, [0.05, 0.1, 0.01]))
        angvel = list(rng.normal(0, [0.02, 0.5, 0.05]))
        yield disp, rot, vel, angvel


def _worst(el, t: float = 0.0, n: int = 400, **kw) -> tuple[float, int]:
    worst, contacts = 0.0, 0
    for disp, rot, vel, angvel in _states(n, **kw):
        F1, M1 = el.evaluate(t, disp, rot, vel, angvel, record=False)
        F2, M2 = el.forces(t, disp, rot, vel, angvel)
        a, b = np.array(F1 + M1), np.array(F2 + M2)
        worst = max(worst, float(np.max(np.abs(a - b)) / max(np.max(np.abs(a)), 1.0)))
        contacts += int(abs(F1[2]) > 1.0)
    return worst, contacts


@pytest.mark.parametrize("law", ["she", "kalker", "vermeulen_johnson", "polach"])
@pytest.mark.parametrize("normal", ["elastic", "kinematic"])
def test_kernel_matches_python_reference_on_the_truck(cooperrider, law, normal):
    m = assemble(cooperrider.truck(table="railmbs", G=cooperrider.G_PHYSICAL, law=law, table_dy=2e-5, normal=normal),
                 70.0)
    el = next(iter(m.elements.values()))
    assert el._kernel_params is not None
    worst, contacts = _worst(el)
    assert contacts > 100  # the states do load the wheels
    assert worst < 1e-11


def test_kernel_covers_polach_options_and_linear_creep_on_a_table(cooperrider):
    spec = cooperrider.truck(table="railmbs", G=cooperrider.G_PHYSICAL, table_dy=2e-5)
    for creep in (CreepLawSpec("polach", mu=0.3, options={"kA": 0.6, "kS": 0.3, "A_fric": 0.4, "B_fric": 0.6,
                                                            "speed": 70.0}),
                  LinearCreep(1e7, 9e6, 1.2e3, 15.0)):
        m = assemble(dataclasses.replace(spec, creep=creep), 70.0)
        el = next(iter(m.elements.values()))
        assert _worst(el)[0] < 1e-11


def test_kernel_on_a_canted_curve_and_out_of_table(cooperrider):
    m = assemble(cooperrider.truck(table="railmbs", G=cooperrider.G_PHYSICAL, table_dy=2e-5), 40.0,
                 route=Route.constant_curve(600.0, 0.1))
    el = next(iter(m.elements.values()))
    assert el.track is not None
    assert _worst(el, t=0.3)[0] < 1e-11
    el.out_of_table = False
    el.forces(0.0, [0.0, 0.05, 0.0], [0.0] * 3, [0.0] * 3, [0.0] * 3)  # 50 mm: beyond the table
    assert el.out_of_table


def test_kernel_conical_wheelset_and_fastsim_stays_on_python(cooperrider):
    ws = Wheelset("ws", 1022, (678, 80, 678), (0, 0, 0.4572), free=("y", "yaw"), r0=0.4572)
    fr = BogieFrame("frame", 2918.9, (6780, 6780, 6780), (0, 0, 0.5), free=("y", "yaw"))
    veh = two_axle_bogie(ws, fr, 1.074, ConicalContact(0.15, 0.7163), LinearCreep(1.2e7, 1.1e7),
                         primary_half_spacing=0.62, primary_stiffness=(3.6e6, 1.8e6, 0.0))
    el = next(iter(assemble(veh, 50.0).elements.values()))
    assert el._kernel_params is not None
    assert _worst(el)[0] < 1e-11
    m = assemble(cooperrider.truck(table="railmbs", G=cooperrider.G_PHYSICAL, law="fastsim", table_dy=2e-5), 70.0)
    assert next(iter(m.elements.values()))._kernel_params is None


def test_simulation_with_and_without_kernel_agree(cooperrider):
    """A 0.3 s hunting run of the truck: the same trajectory from both paths (DOPRI5, rtol 1e-8)."""
    m = assemble(cooperrider.truck(table="railmbs", G=cooperrider.G_PHYSICAL, table_dy=2e-5), 70.0)
    x0 = m.disturbed_state(**{"truck leading wheelset__y": 3e-3})
    fast = simulate(m, 0.3, x0, speed=70.0, rtol=1e-8, atol=1e-10, output_step=0.01)
    for el in m.elements.values():
        el._kernel_params = None
    slow = simulate(m, 0.3, x0, speed=70.0, rtol=1e-8, atol=1e-10, output_step=0.01)
    y1, y2 = fast["truck leading wheelset.y"], slow["truck leading wheelset.y"]
    assert fast.status == slow.status == "completed"
    assert np.ptp(y1) > 1e-3
    # the adaptive steps (hence the output times, taken at steps) may differ; the end state may not
    assert fast.t[-1] == slow.t[-1] == pytest.approx(0.3)
    assert abs(y1[-1] - y2[-1]) < 1e-8
    assert abs(fast["truck trailing wheelset.yaw"][-1] - slow["truck trailing wheelset.yaw"][-1]) < 1e-8


@pytest.mark.parametrize("flexible", [None, "lateral", "both"])
def test_compiled_generalised_forces_match_the_python_path(cooperrider, flexible):
    """The wheel-rail object's user function over (wheelset node, spin, track masses): compiled on
    straight track, against the same function with the Python reference forces."""
    from railmbs.track import FlexibleTrack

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
    for disp, rot, vel, angvel in _states(200):
        q = np.zeros(n)
        q_t = np.zeros(n)
        q[:3], q[3], q[5], q[6] = disp, rot[0], rot[2], rot[1]
        q_t[:3], q_t[3], q_t[5], q_t[6] = vel, angvel[0], angvel[2], angvel[1]
        q[7:] = rng.normal(0, 2e-4, n - 7)
        q_t[7:] = rng.normal(0, 1e-2, n - 7)
        fast = np.asarray(el.generic_user_function(None, 0.0, 0, q, q_t))
        params, el._kernel_params = el._kernel_params, None
        slow = np.asarray(el.generic_user_function(None, 0.0, 0, q, q_t))
        el._kernel_params = params
        worst = max(worst, float(np.max(np.abs(fast - slow)) / max(np.max(np.abs(slow)), 1.0)))
    assert worst < 1e-11

"""The Cooperrider model's reductions and the DYTSI code's quirks as builder options (issue 16).

A car whose body is held must be two copies of the truck (the truck model is the truck under a held
body, sheet §5); the quirks of the published code (sheet §6) are options whose effect is exactly the
one documented, so their effect on the fold can be measured one by one."""

import math

import numpy as np
import pytest

from railmbs.engine import assemble, simulate
from railmbs.stability import disturbed_everywhere
from railmbs.vehicle import SpecError, Wheelset


def test_car_with_its_body_held_is_two_trucks(cooperrider):
    """Measured: 2 s at 90 m/s from 6 mm on the RSGEO table, leading and trailing trucks of the held
    car against the truck alone: largest difference 1.6e-8 m in wheelset lateral displacement (peak to
    peak 11.5 mm), 2e-9 rad in frame yaw; the static states agree to 1e-12 m."""
    truck = assemble(cooperrider.truck(table="rsgeo", G=cooperrider.DYTSI_G), 90.0)
    car = assemble(cooperrider.car(table="rsgeo", G=cooperrider.DYTSI_G, body="held"), 90.0)
    xt, xc = disturbed_everywhere(truck, 6e-3), disturbed_everywhere(car, 6e-3)
    for tag in ("leading", "trailing"):
        for name in ("frame.z", "leading wheelset.z", "trailing wheelset.roll"):
            assert xc[car.index(f"{tag} {name}")] == pytest.approx(xt[truck.index(f"truck {name}")], abs=1e-10)
    a = simulate(truck, 2.0, xt, speed=90.0, solver="implicit", max_step=2.5e-4, output_step=1e-3)
    b = simulate(car, 2.0, xc, speed=90.0, solver="implicit", max_step=2.5e-4, output_step=1e-3)
    assert a.status == b.status == "completed"
    for tag in ("leading", "trailing"):
        for name, tol in (("leading wheelset.y", 1e-6), ("trailing wheelset.y", 1e-6), ("frame.yaw", 1e-7),
                          ("leading wheelset.z", 1e-7)):
            d = np.abs(a[f"truck {name}"] - b[f"{tag} {name}"]).max()
            assert d < tol, (tag, name, d)
    assert np.ptp(a["truck leading wheelset.y"]) > 5e-3  # it hunts: the comparison is not of two rest states


def test_dytsi_gyroscopic_couple_is_the_codes(cooperrider):
    """``gyroscopic="dytsi"``: the wheel-rail element's moments change by the spin's gyroscopic couple
    -dJ (Omega + omega.e_a) (omega x e_a) with dJ = J - Iy, J = Iy - Iz = -598 kg m^2 (to first order
    dJ Omega (yaw rate) in roll and -dJ Omega (roll rate) in yaw), and by nothing else."""
    V = 50.0
    mods = {g: assemble(cooperrider.truck(gyroscopic=g), V) for g in ("physical", "dytsi")}
    els = {g: m.elements["truck leading wheelset"] for g, m in mods.items()}
    disp, rot, vel = [0.0, 1e-3, 0.0], [0.0, 0.0, 1e-3], [V, 0.0, 0.0]
    angvel = [0.02, 0.0, -0.05]  # roll rate, spin perturbation, yaw rate (rad/s)
    F_p, M_p = els["physical"].forces(0.0, disp, rot, vel, angvel)
    F_d, M_d = els["dytsi"].forces(0.0, disp, rot, vel, angvel)
    omega = V / els["physical"].r_centre
    dJ = (80.0 - 678.0) - 80.0
    w, e_a = np.array(angvel), np.array([-math.sin(rot[2]), math.cos(rot[2]), 0.0])  # no roll
    couple = -dJ * (omega + w @ e_a) * np.cross(w, e_a)
    assert np.allclose(F_d, F_p, rtol=0, atol=1e-9)
    assert np.allclose(np.subtract(M_d, M_p), couple, rtol=1e-9, atol=1e-9)
    assert couple[0] == pytest.approx(dJ * omega * angvel[2], rel=1e-5)  # the first-order terms
    assert couple[2] == pytest.approx(-dJ * omega * angvel[0], rel=1e-5)
    assert math.isclose(cooperrider.GYROSCOPIC["dytsi"], -598.0)


@pytest.mark.parametrize("y", [2e-3, 8.5e-3])  # tread, flange contact of the left wheel
def test_dytsi_roll_moment_puts_the_lateral_forces_at_axle_height(cooperrider, y):
    """``roll_moment="dytsi"`` (TableContact.roll_lever="axle"): the roll moment takes the lateral contact
    forces at the height of the rolled axle, ry tan(roll) (sheet §3.6: M_x = a_w [(Fz + Nz) - (Fy + Ny) roll]),
    so it loses the rolling radius's lever, about r0 times the total lateral force; forces and the other
    moments are unchanged. (Both wheels loaded, no rotation rates, so the gyroscopic couple is zero.)"""
    from railmbs.engine import wheelrail_kernel as wk

    V = 50.0
    els = {g: assemble(cooperrider.truck(roll_moment=g), V).elements["truck leading wheelset"]
           for g in ("physical", "dytsi")}
    z, roll = els["physical"].rigid_contact(y)
    state = ([0.0, y, z - 5e-5], [roll, 0.0, 1e-3], [V, 0.0, 0.0], [0.0, 0.0, 0.0])
    F_p, M_p = els["physical"].forces(0.0, *state)
    F_d, M_d = els["dytsi"].forces(0.0, *state)
    pts = els["dytsi"].points(0.0, *state)
    assert len(pts) == 2 and pts[:, wk.D_N].min() > 1e4
    ry, f1, f2 = pts[:, wk.D_RAIL_Y] - y, pts[:, wk.D_LAT], pts[:, wk.D_VERT]
    assert np.array_equal(F_d, F_p) and M_d[1:] == M_p[1:]
    assert M_d[0] == pytest.approx(np.sum(ry * f2 - ry * math.tan(roll) * f1), rel=1e-12)
    assert M_p[0] - M_d[0] == pytest.approx(cooperrider.R0 * np.sum(f1), rel=0.02)  # -rz f1, rz = -r about -r0
    assert abs(M_p[0] - M_d[0]) > 100.0
    with pytest.raises(ValueError, match="roll_moment"):
        cooperrider.car(roll_moment="code")


def test_variant_options_reject_bad_input(cooperrider):
    with pytest.raises(ValueError, match="gyroscopic"):
        cooperrider.truck(gyroscopic="dtu")
    with pytest.raises(ValueError, match="body"):
        cooperrider.car(body="fixed")
    with pytest.raises(SpecError, match=r"car body.inertia .*kg m\^2"):
        cooperrider.car(body_pitch_inertia=-1.0)
    with pytest.raises(SpecError, match=r"gyroscopic_inertia .*kg m\^2"):
        Wheelset("w", 1000.0, (600.0, 80.0, 600.0), r0=0.46, gyroscopic_inertia=float("nan"))
    assert cooperrider.car(body_pitch_inertia=2.8e5).bodies[0].inertia == (2.8e5, 2.8e5, 5.0e5)
    assert cooperrider.car(body="held").bodies[0].free == ()


def _hold_chain(model, speeds, t_hold=30.0):
    """Runs at the given speeds (m/s), each from the previous run's end (the first from every body
    displaced 7.5 mm, 20 s); returns the leading wheelset's lateral amplitude (m) over the last 4 s
    of each run."""
    obs = next(n for n in model.coordinate_names if n.endswith("leading wheelset.y"))
    x, amps = disturbed_everywhere(model, 7.5e-3), []
    for k, v in enumerate(speeds):
        tr = simulate(model, 20.0 if k == 0 else t_hold, x, speed=v, solver="implicit", max_step=2.5e-4,
                      output_step=1e-3)
        assert tr.status == "completed", tr.message
        amps.append(0.5 * float(np.ptp(tr[obs][tr.t >= tr.t[-1] - 4.0])))
        x = tr.final_state
    return amps


@pytest.mark.slow
@pytest.mark.validation  # on demand: 270-394 s of CI time; measured results in its docstring
def test_car_flange_cycle_ends_where_the_trucks_does(cooperrider):
    """Issue 16: our car's run-based v_n (63.44 m/s in 10 s runs from 120 m/s) lay above the truck's
    and more than 10 % above the DYTSI code's. Followed down from the flange cycle at 65 m/s (7.5 mm,
    20 s) in 30 s holds, each from the last one's end, car and truck behave alike: both keep the
    7.5-8.1 mm cycle down to 58 m/s and lose it at 57.5 m/s (measured at 65 / 61 / 58 / 57.5 m/s: car
    7.52 / 8.01 / 7.77 / 0.076 mm, still dying at the end of the hold; truck 7.56 / 8.09 / 8.12 / 0.000
    mm; 400 s wall for both). So the car's body does not raise the fold; the
    63.44 m/s came from the run length and the start (the motion that continuation follows down from
    120 m/s), the method defect the orbit method removes."""
    speeds = [65.0, 61.0, 58.0, 57.5]
    car = _hold_chain(assemble(cooperrider.car(), 65.0), speeds)
    truck = _hold_chain(assemble(cooperrider.truck(), 65.0), speeds)
    print("car", np.round(np.array(car) * 1e3, 3), "truck", np.round(np.array(truck) * 1e3, 3))
    for amps in (car, truck):
        assert min(amps[:3]) > 6e-3  # hunting in flange contact down to 58 m/s
        assert amps[3] < 1e-3  # gone (or going) at 57.5 m/s


def test_uq_suspension_parameters_reach_the_model(cooperrider):
    """The truck's UQ parameters (K1, K2, D6) are the springs and dampers of the model: a 10 % stiffer
    primary longitudinal spring raises the linear critical speed (109.3 -> 112.5 m/s measured with the
    smoothed table), the lateral one barely moves it, and bad values name parameter and unit."""
    from railmbs.stability import linear_critical_speed

    def v_lin(**kw):
        model = assemble(cooperrider.truck(smoothing=1e-4, **kw), 10.0)
        return linear_critical_speed(model, 90.0, 130.0, n=9).v_linear

    base = v_lin()
    assert v_lin(primary_longitudinal_stiffness=1.1 * cooperrider.K2) > base + 1.5
    assert abs(v_lin(primary_lateral_stiffness=1.1 * cooperrider.K1) - base) < 0.5
    for name, unit in (("primary_lateral_stiffness", "N/m"), ("yaw_damping", r"N s/m")):
        with pytest.raises(ValueError, match=rf"{name} must be zero or positive \({unit}\)"):
            cooperrider.truck(**{name: -1.0})

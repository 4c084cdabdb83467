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
    """``gyroscopic="dytsi"``: the roll and yaw moments of the wheel-rail element change by
    (J - Iy) Omega (yaw rate) and -(J - Iy) Omega (roll rate) with J = Iy - Iz = -598 kg m^2, and
    by nothing else."""
    V = 50.0
    mods = {g: assemble(cooperrider.truck(gyroscopic=g), V) for g in ("physical", "dytsi")}
    els = {g: m.elements["truck leading wheelset"] for g, m in mods.items()}
    disp, rot, vel = [0.0, 1e-3, 0.0], [0.0, 0.0, 1e-3], [V, 0.0, 0.0]
    angvel = [0.02, 0.0, -0.05]  # roll rate, spin perturbation, yaw rate (rad/s)
    F_p, M_p = els["physical"].forces(0.0, disp, rot, vel, angvel)
    F_d, M_d = els["dytsi"].forces(0.0, disp, rot, vel, angvel)
    omega = V / els["physical"].r_centre
    dJ = (80.0 - 678.0) - 80.0
    assert np.allclose(F_d, F_p, rtol=0, atol=1e-9)
    assert M_d[0] - M_p[0] == pytest.approx(dJ * omega * angvel[2], rel=1e-9)
    assert M_d[2] - M_p[2] == pytest.approx(-dJ * omega * angvel[0], rel=1e-9)
    assert M_d[1] == pytest.approx(M_p[1], abs=1e-9)
    assert math.isclose(cooperrider.GYROSCOPIC["dytsi"], -598.0)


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

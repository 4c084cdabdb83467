"""The vehicle library beyond the Cooperrider family: static wheel loads against the weight shares,
suspension eigenfrequencies against hand calculations from the springs and masses of the data
sheets (../shared/vehicles/), and the builders' input checks."""

from __future__ import annotations

import numpy as np
import pytest

from railmbs.engine import assemble, linearise, simulate
from railmbs.vehicle.loader import library, load_vehicle

G = 9.81


@pytest.fixture(scope="module")
def manchester_bogie():
    return assemble(load_vehicle("manchester:bogie"), 30.0)


@pytest.fixture(scope="module")
def manchester_car():
    return assemble(load_vehicle("manchester:car"), 30.0)


def vertical_wheel_loads(model) -> np.ndarray:
    """Vertical contact forces (N) of every wheel at the model's steady state (at its assembly speed:
    the steady spin rates belong to it)."""
    tr = simulate(model, 0.005, model.state_vector(), speed=model.speed.v0, solver="implicit", max_step=2.5e-4,
                  output_step=0.005)
    return np.array([[c["vertical_left"][0], c["vertical_right"][0]] for c in tr.contact.values()])


def mode_frequency(model, coordinate: str, f_max: float = 30.0) -> float:
    """Natural frequency |lambda| / 2 pi (Hz) of the mode with the largest share of its kinetic
    energy (diagonal of the mass matrix times squared amplitude) in ``coordinate``, at 5 m/s."""
    lm = linearise(model, speed=5.0)
    n = lm.M.shape[0]
    j = lm.state_names.index(coordinate)
    best, f_best = -1.0, float("nan")
    for k, lam in enumerate(lm.eigenvalues):
        if lam.imag <= 0 or abs(lam) / (2 * np.pi) > f_max:
            continue
        energy = np.diag(lm.M) * np.abs(lm.modes[:n, k]) ** 2
        share = energy[j] / energy.sum()
        if share > best:
            best, f_best = share, abs(lam) / (2 * np.pi)
    assert best > 0.5, f"no mode dominated by {coordinate} (best share {best:.2f})"
    return f_best


def test_library_lists_the_manchester_vehicles():
    names = dict(library())
    assert "manchester:bogie" in names and "manchester:car" in names
    assert "Manchester" in names["manchester:car"]


def test_manchester_car_wheel_loads_equal_the_sheets_weight_share(manchester_car):
    # sheet: total mass 32 000 + 2 x 2 615 + 4 x 1 813 = 44 482 kg, static wheel load 54 546 N
    assert manchester_car.vehicle.total_mass == pytest.approx(44_482.0)
    q = vertical_wheel_loads(manchester_car)
    assert q.shape == (4, 2)
    assert np.allclose(q, 44_482.0 * G / 8, rtol=0, atol=1.0), q


def test_manchester_bogie_wheel_loads_carry_frame_wheelsets_and_the_held_body(manchester_bogie):
    """The held body pushes through the two secondary springs: their preload 78 480 N each, less
    k_z (430 kN/m) times the frame's settlement on the Hertz contacts (the springs lengthen)."""
    m = manchester_bogie
    q = vertical_wheel_loads(m)
    dz = m.equilibrium[m.index("bogie frame.z")]
    assert -5e-4 < dz < 0  # the frame settles by a fraction of a millimetre
    expected = (2615.0 + 2 * 1813.0) * G + 2 * (32_000.0 * G / 4 + 430_000.0 * dz)
    assert q.sum() == pytest.approx(expected, rel=1e-9)
    assert np.allclose(q, q.mean(), rtol=1e-9)


def test_manchester_bogie_frame_bounce_and_pitch_match_hand_calculations(manchester_bogie):
    """Frame bounce: 4 primary k_z (1.22 MN/m) and 2 secondary k_z (430 kN/m) on 2 615 kg.
    Frame pitch: primary k_z at +-1.28 m, primary k_x (31.39 MN/m) 0.14 m below the frame CoM
    (springs at the axle, 0.46 m; frame at 0.6 m), secondary k_x (160 kN/m) 0.2275 m above it, on
    I_y = 1 476 kg m^2. The contact compliance (Hertz, ~1e9 N/m) and damping shift both by < 0.5 %."""
    f_bounce = np.sqrt((4 * 1.22e6 + 2 * 430e3) / 2615.0) / (2 * np.pi)
    k_pitch = 4 * 1.22e6 * 1.28**2 + 4 * 31.391e6 * 0.14**2 + 2 * 160e3 * 0.2275**2
    f_pitch = np.sqrt(k_pitch / 1476.0) / (2 * np.pi)
    assert f_bounce == pytest.approx(7.457, abs=1e-3) and f_pitch == pytest.approx(13.406, abs=1e-3)
    assert mode_frequency(manchester_bogie, "bogie frame.z") == pytest.approx(f_bounce, rel=5e-3)
    assert mode_frequency(manchester_bogie, "bogie frame.pitch") == pytest.approx(f_pitch, rel=5e-3)


def test_manchester_car_body_bounce_and_pitch_match_hand_calculations(manchester_car):
    """Two-mass hand calculations: the body (32 000 kg; I_y 1.97e6 kg m^2) on 4 secondary springs
    (430 kN/m) to the frames (2 x 2 615 kg), the frames on 8 primary springs (1.22 MN/m); for pitch
    the frames bounce in antiphase, bogie pivots at +-9.5 m, plus the secondary k_x (160 kN/m) 0.9725 m
    below the body CoM. Left out: the frames' own pitch, the contact compliance (< 1 %)."""
    ks, kp = 2 * 430e3, 4 * 1.22e6  # per bogie
    bounce = np.linalg.eigvals(np.linalg.solve(np.diag([32_000.0, 2 * 2615.0]),
                                               np.array([[2 * ks, -2 * ks], [-2 * ks, 2 * ks + 2 * kp]])))
    k_theta = 2 * ks * 9.5**2 + 4 * 160e3 * 0.9725**2
    pitch = np.linalg.eigvals(np.linalg.solve(np.diag([1.97e6, 2 * 2615.0]),
                                              np.array([[k_theta, -2 * ks * 9.5], [-2 * ks * 9.5, 2 * ks + 2 * kp]])))
    f_bounce, f_pitch = (np.sqrt(np.min(ev.real)) / (2 * np.pi) for ev in (bounce, pitch))
    assert f_bounce == pytest.approx(1.0739, abs=1e-4) and f_pitch == pytest.approx(1.3020, abs=1e-4)
    assert mode_frequency(manchester_car, "car body.z") == pytest.approx(f_bounce, rel=1e-2)
    assert mode_frequency(manchester_car, "car body.pitch") == pytest.approx(f_pitch, rel=1e-2)


def test_manchester_builders_take_the_sheets_alternatives_and_check_units():
    alt = load_vehicle("manchester:bogie", half_wheelbase=1.25, secondary_cx=25_000.0,
                       secondary_upper_height=1.14, secondary_lower_height=0.525)
    xs = sorted(w.position[0] for w in alt.wheelsets)
    assert xs == [-1.25, 1.25]
    sec = next(s for s in alt.suspensions if s.name == "bogie secondary left")
    assert sec.damping[0] == 25_000.0 and sec.point_a[2] == 1.14 and sec.point_b[2] == 0.525
    with pytest.raises(ValueError, match=r"half_wheelbase must be positive \(m\)"):
        load_vehicle("manchester:car", half_wheelbase=-1.28)
    with pytest.raises(ValueError, match=r"secondary_cx must be zero or positive \(N s/m\)"):
        load_vehicle("manchester:car", secondary_cx=-1.0)


@pytest.fixture(scope="module")
def wagon_laden():
    return assemble(load_vehicle("freight:two_axle_wagon"), 20.0)


def test_library_lists_the_freight_vehicles():
    names = dict(library())
    assert {"freight:y25_bogie", "freight:two_axle_wagon"} <= set(names)


@pytest.mark.parametrize("laden, axle_load", [(True, 22_500.0), (False, 6_000.0)])
def test_two_axle_wagon_wheel_loads_equal_half_the_axle_load(laden, axle_load):
    m = assemble(load_vehicle("freight:two_axle_wagon", laden=laden), 20.0)
    assert m.vehicle.total_mass == pytest.approx(2 * axle_load)
    q = vertical_wheel_loads(m)
    assert np.allclose(q, axle_load * G / 2, rtol=0, atol=1.0), q


def test_y25_wheel_loads_carry_the_axle_load_less_the_primary_settlement():
    """The frame sits on the held body, so the wheelsets' settlement on the Hertz contacts lengthens
    the primary springs (k_z 2 280 kN/m laden per axle box): wheel load = axle load / 2 + k_z dz."""
    m = assemble(load_vehicle("freight:y25_bogie"), 20.0)
    q = vertical_wheel_loads(m)
    for i, ws in enumerate(m.vehicle.wheelsets):
        dz = m.equilibrium[m.index(f"{ws.name}.z")]
        assert -5e-4 < dz < 0
        assert q[i] == pytest.approx(22_500.0 * G / 2 + 2_280e3 * dz, rel=1e-9)


def test_two_axle_wagon_body_modes_match_hand_calculations():
    """Without friction: bounce on 4 leaf springs (1.6 MN/m laden) in series with the Hertz contacts
    (~1e9 N/m, < 0.2 %); pitch on the same springs at +-4.5 m plus the links' longitudinal stiffness
    W / l (l = 0.1 m) 1.14 m below the body CoM (springs at the axle, 0.46 m; body CoM 1.6 m)."""
    m = assemble(load_vehicle("freight:two_axle_wagon", leaf_friction=0.0, link_friction=0.0), 20.0)
    body = m.vehicle.body("wagon body")
    k_link = body.mass * G / 4 / 0.1
    f_bounce = np.sqrt(4 * 1.6e6 / body.mass) / (2 * np.pi)
    f_pitch = np.sqrt((4 * 1.6e6 * 4.5**2 + 4 * k_link * 1.14**2) / body.inertia[1]) / (2 * np.pi)
    assert mode_frequency(m, "wagon body.z") == pytest.approx(f_bounce, rel=5e-3)
    assert mode_frequency(m, "wagon body.pitch") == pytest.approx(f_pitch, rel=5e-3)


def test_y25_yaw_lock_keeps_the_wheelsets_square_in_the_frame():
    m = assemble(load_vehicle("freight:y25_bogie", lock_yaw=True, friction=False), 30.0)
    free = assemble(load_vehicle("freight:y25_bogie", friction=False), 30.0)
    rel = []
    for model in (m, free):
        x = model.state_vector()
        for ws in model.vehicle.wheelsets:
            x[model.index(f"{ws.name}.y")] += 3e-3
        tr = simulate(model, 1.0, x, speed=30.0, solver="implicit", max_step=2.5e-4, output_step=0.005)
        assert tr.status == "completed"
        ws = model.vehicle.wheelsets[0].name
        rel.append(float(np.max(np.abs(tr[f"{ws}.yaw"] - tr["y25 frame.yaw"]))))
    # the penalty spring (1e9 N m/rad, 100 times the primary's 1e7 N m/rad) keeps the wheelsets square
    # within 10 urad while the free ones turn by 0.3 mrad in the frame (measured ratio 1/47)
    assert rel[0] < 1e-5 and rel[0] < 0.05 * rel[1], rel
    with pytest.raises(ValueError, match=r"lenoir .* must be zero or positive \(-\)"):
        load_vehicle("freight:y25_bogie", lenoir=-0.1)
    with pytest.raises(ValueError, match=r"link_length must be positive \(m\)"):
        load_vehicle("freight:two_axle_wagon", link_length=0.0)


def _regression_row(target: str) -> dict:
    from pathlib import Path

    import pandas as pd

    t = pd.read_csv(Path(__file__).parent / "data" / "reference_vn" / "regression.csv", comment="#",
                    keep_default_na=False)
    row = t[(t["target"] == target) & (t["track"] == "straight")].iloc[0]
    return {"v_n": float(row["v_nonlinear_m_s"]), "options": __import__("json").loads(row["options"])}


def _hunts_above_decays_below(target: str, v_start: float) -> None:
    """From a hunting state at v_start (m/s), runs at v_n + 1 m/s keep hunting and at v_n - 1 m/s the
    motion dies out (v_n from the regression table; the same options: implicit, 4 s runs)."""
    from railmbs.stability.runs import classify, disturbed_everywhere

    ref = _regression_row(target)
    m = assemble(load_vehicle(target), 30.0)
    kw = {"solver": "implicit", "max_step": 2.5e-4, "output_step": 0.005}
    obs = f"{m.vehicle.wheelsets[0].name}.y"
    tr = simulate(m, 4.0, disturbed_everywhere(m, 4.5e-3), speed=v_start, **kw)
    assert classify(tr, obs, 1e-4)[0] == "hunting"
    states = {}
    for dv in (1.0, -1.0):
        x = tr.final_state
        for _ in range(3):  # 12 s: the lingering near the fold is over
            run = simulate(m, 4.0, x, speed=ref["v_n"] + dv, **kw)
            x = run.final_state
        states[dv] = classify(run, obs, 1e-4)
    assert states[1.0][0] == "hunting" and states[1.0][1] > 1e-4, states
    assert states[-1.0][0] == "decayed", states


@pytest.mark.slow
def test_manchester_bogie_hunts_above_and_decays_below_its_v_n():
    _hunts_above_decays_below("manchester:bogie", 90.0)


@pytest.mark.slow
@pytest.mark.validation
def test_y25_bogie_hunts_above_and_decays_below_its_v_n():
    _hunts_above_decays_below("freight:y25_bogie", 100.0)


def test_bogie_subsystem_places_names_and_orders_its_parts():
    """The builders' bogie template: two copies of the prototype wheelset at the centre +- the half
    wheelbase, named from the pattern, and the vehicle file's elements per wheel, per wheelset and per
    side in that order (the Cooperrider, Manchester and freight builders made with it give the same
    bodies and elements as their hand-written loops did: checked field by field for ten variants)."""
    from railmbs.vehicle import SpecError, Wheelset, bogie_subsystem

    proto = Wheelset("w", 1000.0, (600.0, 80.0, 600.0), (0.0, 0.0, 0.45), r0=0.45)
    ws, el = bogie_subsystem(proto, 1.25, 10.0, "b {} wheelset", per_wheel=lambda w, side, s: [(w.name, side, s)],
                             per_wheelset=lambda w: [w.name], per_side=lambda side, s: [side])
    assert [w.name for w in ws] == ["b leading wheelset", "b trailing wheelset"]
    assert [w.position for w in ws] == [(11.25, 0.0, 0.45), (8.75, 0.0, 0.45)]
    assert ws[0].mass == proto.mass and ws[1].free == proto.free
    lead, trail = (w.name for w in ws)
    assert el == [(lead, "left", 1.0), (lead, "right", -1.0), lead, (trail, "left", 1.0), (trail, "right", -1.0), trail,
                  "left", "right"]
    with pytest.raises(SpecError, match="half_wheelbase"):
        bogie_subsystem(proto, 0.0)

"""Route geometry (railmbs.track): curvature, cant and heading along the distance, frame geometry,
superelevation rules and the validation of bad routes."""

import math

import numpy as np
import pytest

from railmbs.track import (
    CircularCurve,
    Route,
    RouteError,
    Straight,
    Transition,
    balance_speed,
    balance_superelevation,
    cant_deficiency,
    parse_track,
    uncompensated_acceleration,
)


@pytest.mark.parametrize("shape", ["clothoid", "bloss"])
def test_transition_ramps_curvature_and_cant_continuously(shape):
    route = Route((Straight(50), Transition(100, shape), CircularCurve(200, 1200, 0.09, "right"), Transition(80, shape),
                   Straight(30)))
    s = np.linspace(-20, 480, 100001)
    kap, phi = route.curvature(s), route.cant(s)
    assert np.max(np.abs(np.diff(kap))) < 2e-7 and np.max(np.abs(np.diff(phi))) < 1e-5  # no steps
    assert route.curvature(300) == pytest.approx(-1 / 1200) and route.curvature(10) == 0.0
    # right curve: the left (outer) rail is lifted, phi > 0, h = b sin(phi)
    assert route.cant(300) == pytest.approx(math.asin(0.09 / 1.5)) and route.superelevation(300) == pytest.approx(0.09)
    # half-way up the ramp both shapes reach half the curve values
    assert route.curvature(100) == pytest.approx(-0.5 / 1200)
    assert route.cant(100) == pytest.approx(0.5 * route.cant(300))
    # rates against central differences away from the section ends
    h = 1e-3
    inner = s[(np.abs(s - 50) > 0.1) & (np.abs(s - 150) > 0.1) & (np.abs(s - 350) > 0.1) & (np.abs(s - 430) > 0.1)]
    fd = (route.curvature(inner + h) - route.curvature(inner - h)) / (2 * h)
    assert np.max(np.abs(fd - route.curvature_rate(inner))) < 1e-9
    fd = (route.cant(inner + h) - route.cant(inner - h)) / (2 * h)
    assert np.max(np.abs(fd - route.cant_rate(inner))) < 1e-7
    if shape == "bloss":  # Bloss: curvature rate vanishes at both ends of the ramp
        assert abs(route.curvature_rate(50.001)) < 1e-9 and abs(route.curvature_rate(149.999)) < 1e-9
    else:  # clothoid: constant rate over the ramp
        assert route.curvature_rate(60) == pytest.approx(-1 / (1200 * 100)) == route.curvature_rate(140)
    # heading is the integral of the curvature
    th = route.heading(s)
    num = np.concatenate([[0.0], np.cumsum(0.5 * (kap[1:] + kap[:-1]) * np.diff(s))])
    assert np.max(np.abs(th - th[0] - num)) < 1e-9


def test_frame_geometry_of_a_circular_curve_is_the_exact_circle():
    R, h = 600.0, 0.12
    route = Route.constant_curve(R, h)
    phi = -math.asin(h / 1.5)
    for d in (-9.5, -1.25, 2.5, 9.5):
        g = route.local_geometry(np.array([100.0]), d)
        y_plane = (1 - math.cos(d / R)) * R  # chord offset of the point at arc length d
        assert g["y"][0] == pytest.approx(y_plane * math.cos(phi), rel=1e-9)
        assert g["z"][0] == pytest.approx(-y_plane * math.sin(phi), rel=1e-9)
        assert g["psi"][0] == pytest.approx(d / R, rel=1e-12)
        assert g["phi"][0] == pytest.approx(0.0, abs=1e-15) and g["kappa"][0] == pytest.approx(1 / R)


def test_superelevation_rules_and_cant_deficiency():
    # balance: tan(phi) = V^2/(g R); capped at 150 mm
    h = balance_superelevation(2000.0, 25.0)
    assert h == pytest.approx(1.5 * math.sin(math.atan(25.0**2 / (9.81 * 2000.0))))
    assert balance_superelevation(300.0, 40.0) == 0.150
    assert balance_speed(2000.0, h) == pytest.approx(25.0)
    assert uncompensated_acceleration(2000.0, 25.0, h) == pytest.approx(0.0, abs=1e-12)
    # True's R = 1800 m, 2 deg case: below the speed allowed at 0.67 m/s^2 (about 41 m/s), hunting at 33 m/s
    h2 = 1.5 * math.sin(math.radians(2.0))
    a33 = uncompensated_acceleration(1800.0, 33.0, h2)
    assert a33 == pytest.approx(33.0**2 / 1800 * math.cos(math.radians(2)) - 9.81 * math.sin(math.radians(2)))
    assert 0 < a33 < 0.67
    # usual small-cant forms: h_d = b V^2 / (g R) - h and a = g h_d / b to within the cos/sin terms
    hd = cant_deficiency(1800.0, 33.0, h2)
    assert hd == pytest.approx(1.5 * 33.0**2 / (9.81 * 1800) - h2)
    assert a33 == pytest.approx(9.81 * hd / 1.5, rel=0.01)


@pytest.mark.parametrize("sections, match", [
    ((Straight(-5.0),), "length must be a positive number \\(m\\)"),
    ((CircularCurve(100.0, 0.0),), "radius must be a positive number \\(m\\)"),
    ((CircularCurve(100.0, -300.0),), "radius"),
    ((Straight(100.0), CircularCurve(100.0, 500.0)), "step of 0.002 1/m in curvature.*insert a Transition"),
    ((Transition(50.0, "spiral"), CircularCurve(100.0, 500.0)), "shape must be one of"),
    ((CircularCurve(100.0, 500.0, superelevation=1.6),), "superelevation must be in"),
    ((CircularCurve(100.0, 500.0, 0.1, cant=0.05),), "not both"),
    ((CircularCurve(100.0, 500.0, direction="up"),), "direction"),
    ((Straight(10.0), Transition(20.0), Transition(20.0), CircularCurve(10.0, 500.0)), "two transitions"),
    ((), "at least one section"),
])
def test_bad_routes_fail_with_the_parameter_and_unit(sections, match):
    with pytest.raises(RouteError, match=match):
        Route(sections)


def test_jumps_are_allowed_when_asked_for_and_parse_track():
    route = Route((Straight(100.0), CircularCurve(100.0, 500.0)), allow_jumps=True)
    assert route.curvature(150.0) == pytest.approx(1 / 500)
    r = parse_track("curve:R=1800,h=0.045,dir=right")
    assert r.curvature(10.0) == pytest.approx(-1 / 1800) and r.superelevation(10.0) == pytest.approx(0.045)
    e = parse_track("entry:R=600,h=0.15,ST=100,TC=50,CC=200")
    assert e.length == pytest.approx(350.0) and e.curvature(50.0) == 0.0
    assert e.curvature(300.0) == pytest.approx(1 / 600)
    assert parse_track("straight").is_straight
    for bad in ("curve:h=0.1", "curve:R=abc", "curve:R=100,x=1", "spiral:R=100"):
        with pytest.raises(RouteError):
            parse_track(bad)


@pytest.mark.parametrize("text, says", [
    ("straight:R=5", "straight takes no parameters"),
    ("strait", "kind must be straight, curve or entry"),
    ("bend:R=600", "kind must be straight, curve or entry"),
])
def test_a_track_string_with_junk_is_an_error(text, says):
    """straight:R=5 was accepted (R ignored) and a misspelt kind said 'give the radius R'."""
    with pytest.raises(RouteError, match=says):
        parse_track(text)


def test_the_vehicle_library_lists_only_families_with_vehicles():
    """uq_wheelset (a closed-form model without VEHICLES) was listed as a family, then raised
    AttributeError when used."""
    from railmbs.vehicle.loader import library_families

    assert library_families() == ["cooperrider", "freight", "manchester"]

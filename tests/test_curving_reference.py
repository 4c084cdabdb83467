"""The Cooperrider truck in a circular curve against True et al. (../shared/references/critical_speeds.md
§1: R = 1800 m, superelevation 2 deg, v_n = 33 m/s; +-10 % counts as reproduction, as on straight track).
The published model's RSGEO table and shear modulus, elastic contact, implicit solver at 2.5e-4 s.

In the curve the stationary curving state (wheelsets 2.5-2.8 mm towards the outer rail) loses
stability at a Hopf point near 32 m/s, and the periodic branch born there is supercritical: its
amplitude is a tenth of a millimetre and shrinks to zero at the Hopf point, so v_n equals the
linear speed and a continuation has to look at motions far smaller than on straight track (decay
threshold 1 um). The data sheet's frame pitch/bounce mode (7.9 Hz, no damper) grows at about
1e-3 1/s in the curve; the eigenvalue scan must be told to pass over it."""

import math

import numpy as np
import pytest

from railmbs.engine import assemble, static_equilibrium, steady_state
from railmbs.stability import CriticalSpeedOptions, linear_critical_speed, nonlinear_critical_speed
from railmbs.track import CircularCurve, Route

V_N_REF = 33.0
# 2 deg of cant is h = 52.35 mm on the 1.5 m cant base; the figures below were measured with h = 52.3 mm
# (1.998 deg); the stationary curving states of the two agree to 1 um (test below)
RADIUS, H = 1800.0, 0.0523


def truck_in_curve(cooperrider, radius: float, **params):
    """The truck on the published model's table and G in a constant curve of ``radius`` (m), cant H."""
    route = Route((CircularCurve(1e5, radius, superelevation=H),))
    return assemble(cooperrider.truck(table="rsgeo", G=cooperrider.DYTSI_G, **params), 30.0, route=route)


@pytest.fixture(scope="module")
def curve_truck(cooperrider):
    return truck_in_curve(cooperrider, RADIUS)


@pytest.fixture(scope="module")
def curve_linear(curve_truck):
    return linear_critical_speed(curve_truck, 25.0, 60.0, n=15, neutral=0.01)


@pytest.mark.slow
def test_curve_linear_speed_of_the_hunting_mode(curve_truck, curve_linear):
    """With the default neutral band (1e-5 1/s) the scan reports the slowly growing frame pitch mode
    (measured: 7.93 Hz at 1.4e-3 1/s at 25 m/s); passing over modes slower than 0.01 1/s it finds the
    hunting Hopf point: measured 32.08 m/s at 3.47 Hz (-2.8 % against the published v_n)."""
    strict = linear_critical_speed(curve_truck, 25.0, 30.0, n=2)
    print(strict.message)
    assert "unstable already at v_min" in strict.message and "7.9" in strict.message
    lin = curve_linear
    print(f"{lin.message}: {lin.v_linear / V_N_REF - 1:+.1%} against {V_N_REF} m/s")
    assert lin.status == "converged"
    assert lin.v_linear == pytest.approx(V_N_REF, rel=0.10)
    assert lin.v_linear == pytest.approx(32.08, abs=0.01)  # the README's figure (32.0848), to its accuracy
    h = min((h for h in lin.hopf if h.direction > 0), key=lambda h: h.speed)
    assert 2.5 < h.frequency < 4.5  # the hunting mode (straight track: 4.71 Hz at 110 m/s)


# continuation in the curves: 2 m/s steps, 8 s runs with one confirming run, decay threshold 1 um
CURVE_OPTIONS = CriticalSpeedOptions(speed_step=2.0, resolution=0.1, v_min=25.0, solver="implicit", step=2.5e-4,
                                     t_run=8.0, confirm_runs=1, decay_threshold=1e-6)


@pytest.fixture(scope="module")
def curve_continuation(curve_truck):
    return nonlinear_critical_speed(curve_truck, "continuation", v_start=40.0, options=CURVE_OPTIONS)


@pytest.mark.slow
def test_curve_nonlinear_speed_within_10_percent_on_a_supercritical_branch(curve_continuation, curve_linear):
    """Continuation from 40 m/s (CURVE_OPTIONS).
    Measured: v_n = 33.38 m/s (+1.1 %); branch amplitudes 0.129 mm at 40 m/s, 0.108 at 38, 0.089 at 36,
    0.067 at 34: the squared amplitude falls linearly and reaches zero at 31.8 m/s, next to the Hopf
    point (32.08 m/s), as a supercritical branch does. The continuation stops above the Hopf point
    because decays there are too slow to finish within the runs (counted and reported)."""
    opt, res = CURVE_OPTIONS, curve_continuation
    print(f"{res.message}; {res.run['simulated_s']:.0f} s simulated; {res.v_nonlinear / V_N_REF - 1:+.1%} against "
          f"{V_N_REF} m/s")
    assert res.status == "converged"
    assert res.v_nonlinear == pytest.approx(V_N_REF, rel=0.10)
    v_lin = curve_linear.v_linear
    assert res.v_nonlinear >= v_lin - opt.resolution  # no stable cycle below a supercritical Hopf point
    branch = sorted((v, a) for v, st, a in zip(res.speeds, res.states, res.amplitudes, strict=True)
                    if st.startswith("hunting") and v >= 34.0)
    vs, amps = np.array([b[0] for b in branch]), np.array([b[1] for b in branch])
    print([(round(v, 2), round(a * 1e3, 4)) for v, a in branch])
    assert len(vs) >= 3 and np.all(np.diff(amps) > 0) and amps.max() < 0.5e-3
    slope, icpt = np.polyfit(vs, amps**2, 1)
    v_birth = -icpt / slope
    print(f"squared amplitude reaches zero at {v_birth:.2f} m/s; Hopf point {v_lin:.2f} m/s")
    assert abs(v_birth - v_lin) < 1.0


@pytest.mark.slow
def test_stationary_curving_state_found_after_a_settling_run(cooperrider, curve_truck):
    """At exactly 2 deg of cant, from the bodies lowered onto the rails over the track centre line
    under them, Newton's method converges directly (until the centre-line start it did not: residual
    about 1e5 N after 30 steps), to the curving state found at 52.3 mm. Held to 3 steps it fails
    (last correction 1.6 mm); a 10 s run at constant speed then settles the truck and 3 steps
    converge from there, to the same state."""
    route = Route((CircularCurve(1e5, RADIUS, cant=math.radians(2.0)),))
    m = assemble(cooperrider.truck(table="rsgeo", G=cooperrider.DYTSI_G), 30.0, route=route, find_equilibrium=False)
    names = [f"truck {p}.y" for p in ("leading wheelset", "trailing wheelset", "frame")]
    ref = np.array([curve_truck.equilibrium[curve_truck.index(n)] for n in names])
    direct = static_equilibrium(m, settle=0.0)[0]
    with pytest.raises(RuntimeError, match="steady state not found"):
        static_equilibrium(m, settle=0.0, max_iter=3)
    q, v = steady_state(m, state=np.concatenate(static_equilibrium(m, max_iter=3)))
    for state in (direct, q):
        ours = np.array([state[m.index(n)] for n in names])
        print("curving state y (mm):", np.round(ours * 1e3, 4), "at 52.3 mm:", np.round(ref * 1e3, 4))
        assert np.all(ours < -2e-3) and np.abs(ours - ref).max() < 1e-6


@pytest.fixture(scope="module")
def curve_1400(cooperrider):
    return truck_in_curve(cooperrider, 1400.0)


@pytest.fixture(scope="module")
def linear_1400(curve_1400):
    return linear_critical_speed(curve_1400, 25.0, 80.0, n=23, neutral=0.01)


@pytest.mark.slow
def test_curve_hopf_speed_at_1400_m(linear_1400, curve_linear):
    """R = 1400 m, 2 deg: published v_n about 38 m/s, above the 33 m/s of R = 1800 m. Measured: the
    stationary curving state (leading wheelset 3.09 mm towards the outer rail) loses stability at
    38.86 m/s, 4.37 Hz (+2.3 %); the speed rises from R = 1800 to 1400 m as published."""
    lin = linear_1400
    print(f"R = 1400 m: {lin.message}: {lin.v_linear / 38.0 - 1:+.1%} against 38 m/s")
    assert lin.status == "converged"
    assert lin.v_linear == pytest.approx(38.0, rel=0.10)
    assert lin.v_linear == pytest.approx(38.86, abs=0.01)  # the README's figure, to its own accuracy
    assert lin.v_linear > curve_linear.v_linear + 3.0  # published: 5 m/s above R = 1800 m's (measured 6.8)


@pytest.mark.slow
@pytest.mark.validation  # on demand: minutes of CI time; measured results in its docstring
def test_curve_nonlinear_speed_at_1400_m_on_a_subcritical_branch(curve_1400, linear_1400, curve_continuation):
    """R = 1400 m, 2 deg (published v_n about 38 m/s), continuation from 46 m/s with CURVE_OPTIONS.
    Measured: v_n = 36.19 m/s (-4.8 %), 2.7 m/s below the Hopf point (38.86 m/s), where the curving
    state decays at 0.4 1/s: unlike at R = 1800 m the branch is subcritical. The cycle keeps the
    hunting frequency (4.0-4.5 Hz) and shrinks from 1.28 mm at 46 m/s to 0.09 mm at the fold. With
    2 kN s/m primary vertical dampers (frame pitch damped) the fold moves to 36.06 m/s, so it is not
    the undamped frame pitch mode. 48 s runs from the cycle at 36.5 m/s settle at 0.107 mm (36.5 m/s)
    and 0.096 mm (36.25 m/s) and decay at 36.0 m/s. v_n rises from R = 1800 to 1400 m as published
    (33 -> 38)."""
    res = nonlinear_critical_speed(curve_1400, "continuation", v_start=46.0, options=CURVE_OPTIONS)
    lin = linear_1400
    print(f"R = 1400 m: {res.message}; {res.run['simulated_s']:.0f} s simulated; "
          f"{res.v_nonlinear / 38.0 - 1:+.1%} against 38 m/s; Hopf {lin.v_linear:.2f} m/s")
    assert res.status == "converged"
    assert res.v_nonlinear == pytest.approx(38.0, rel=0.10)
    assert res.v_nonlinear > curve_continuation.v_nonlinear + 1.0
    # a stable cycle well below the Hopf point: at the first scanned speed above v_n the linearised
    # curving state decays faster than 0.1 1/s (measured 0.26 1/s at 37.5 m/s)
    assert res.v_nonlinear < lin.v_linear - 1.0
    k = np.searchsorted(lin.speeds, res.v_nonlinear)
    print(f"growth at {lin.speeds[k]:.2f} m/s: {lin.growth()[k]:.3f} 1/s")
    assert lin.growth()[k] < -0.1


@pytest.mark.slow
@pytest.mark.validation  # on demand: 8 continuation runs of 8 s plus confirmations, ~10 min
def test_route_with_straight_and_transition_gives_the_constant_curve_v_n(cooperrider, curve_continuation):
    """Route shortening: studies search a constant curve from its stationary curving state. The
    route the published method runs, straight -> transition -> circular curve (here ST 50 m, a
    100 m clothoid, then the R = 1800 m curve; 50 m of straight so that the first 8 s run's
    classification window already lies in the curve), with the same continuation from 40 m/s gives the same
    v_n: measured 33.375 m/s on the route against 33.38 on the constant curve, with the same branch
    amplitudes (0.128 mm at 40 m/s, 0.108 at 38, 0.089 at 36, 0.067 mm at 34 m/s)."""
    from railmbs.track import Straight, Transition

    route = Route((Straight(50.0), Transition(100.0), CircularCurve(1e5, RADIUS, superelevation=H)))
    m = assemble(cooperrider.truck(table="rsgeo", G=cooperrider.DYTSI_G), 30.0, route=route)
    res = nonlinear_critical_speed(m, "continuation", v_start=40.0, options=CURVE_OPTIONS)
    print(f"route: {res.message}; constant curve: {curve_continuation.message}")
    assert res.status == curve_continuation.status == "converged"
    assert abs(res.v_nonlinear - curve_continuation.v_nonlinear) <= CURVE_OPTIONS.resolution


@pytest.mark.slow
def test_primary_vertical_dampers_damp_the_frame_pitch_mode(cooperrider, curve_linear):
    """The published model added pitch dampers of unknown size. 2 kN s/m in each primary vertical
    damper is enough: the default neutral band then finds the hunting Hopf point (measured 32.06 m/s
    against 32.08 without dampers and neutral = 0.01 1/s)."""
    with pytest.raises(ValueError, match=r"primary_vertical_damping.*N s/m"):
        cooperrider.truck(table="railmbs", G=cooperrider.G_PHYSICAL, primary_vertical_damping=-1.0)
    m = truck_in_curve(cooperrider, RADIUS, primary_vertical_damping=2e3)
    lin = linear_critical_speed(m, 25.0, 60.0, n=15)
    print(lin.message)
    assert lin.status == "converged"
    assert lin.v_linear == pytest.approx(curve_linear.v_linear, abs=0.2)  # the damper hardly moves it



def test_linear_speed_on_a_very_large_radius_tends_to_the_straight_track_one():
    """R -> infinity must give straight track: at R = 100 km (h = 0.9 mm) the RSGEO truck's curving
    offset is about r0 l0 / (lambda R) = 0.1 mm, and its linear critical speed lies within 1 % of
    the straight-track 110.22 m/s. (At R = 10 km it is 103.38 m/s, -6.2 %: the 1 mm offset of this
    low-conicity table, dr/2y = 0.03, already changes the local conicity; on our own table the
    default truck falls from 94.00 to 52.77 m/s there, docs/ARCHITECTURE.md.)"""
    from railmbs.track import parse_track
    from railmbs.vehicle.loader import load_vehicle

    veh = load_vehicle("cooperrider:truck", table="rsgeo", G=1.43836e11)
    straight = linear_critical_speed(assemble(veh, 10.0), 10.0, 160.0, n=31).v_linear
    curve = linear_critical_speed(assemble(veh, 10.0, route=parse_track("curve:R=100000,h=0.0009")), 10.0, 160.0,
                                  n=31).v_linear
    print(f"linear critical speed straight {straight:.2f} m/s, R = 100 km {curve:.2f} m/s")
    assert curve == pytest.approx(straight, rel=0.01)

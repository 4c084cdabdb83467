"""Track irregularities: generated samples against their spectra, the sampler, and the wheel-rail
forces seeing the irregularity under each wheelset (a forced linear wheelset against its transfer
function)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from railmbs.vehicles import cooperrider
from scipy.signal import welch

from railmbs import reference as ref
from railmbs.engine import assemble, linearise, simulate
from railmbs.engine.trackframe import PSI, TrackSampler, Y
from railmbs.track import IrregularityError, Route, erri_spectrum, fra_spectrum, from_psd, sinusoidal


def _psd(y: np.ndarray, ds: float):
    f, P = welch(y, fs=1.0 / ds, nperseg=8192)
    return 2 * math.pi * f, P / (2 * math.pi)  # one-sided in Omega (rad/m)


@pytest.mark.parametrize("spectrum, direction", [(fra_spectrum(5, "lateral"), "lateral"),
                                                 (erri_spectrum("high", "vertical"), "vertical"),
                                                 (fra_spectrum(4, "cross_level"), "cross_level")])
def test_generated_sample_has_the_target_spectrum_and_variance(spectrum, direction):
    irr = from_psd(**{direction: spectrum}, length=20_000.0, ds=0.1, seed=4, wavelength_min=2.0,
                   wavelength_max=200.0)
    y = np.asarray(getattr(irr, direction))
    om, P = _psd(y, irr.ds)
    band = (om > 2 * math.pi / 100) & (om < 2 * math.pi / 3)
    ratio = P[band] / spectrum(om[band])
    assert np.median(ratio) == pytest.approx(1.0, abs=0.05)
    # in log-spaced bins (each averaging many Welch estimates) within 15 %
    edges = np.geomspace(2 * math.pi / 100, 2 * math.pi / 3, 8)
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        m = (om[band] >= lo) & (om[band] < hi)
        assert np.mean(ratio[m]) == pytest.approx(1.0, abs=0.15)
    grid = np.linspace(2 * math.pi / 200, 2 * math.pi / 2, 400_001)
    assert np.std(y) == pytest.approx(math.sqrt(np.trapezoid(spectrum(grid), grid)), rel=0.02)


def test_samples_are_reproducible_from_the_seed():
    S = fra_spectrum(6, "lateral")
    a = from_psd(lateral=S, length=1000.0, seed=7)
    b = from_psd(lateral=S, length=1000.0, seed=7)
    c = from_psd(lateral=S, length=1000.0, seed=8)
    assert a.lateral == b.lateral and a.lateral != c.lateral
    assert not any(a.vertical) and not any(a.cross_level)


def test_spectra_levels_are_ordered():
    om = np.array([0.1, 0.5, 2.0])
    assert np.all(fra_spectrum(1, "vertical")(om) > fra_spectrum(6, "vertical")(om))
    assert np.all(erri_spectrum("high", "lateral")(om) > erri_spectrum("low", "lateral")(om))


def test_sampler_values_derivatives_fade_in_and_period():
    irr = sinusoidal(lateral=2e-3, vertical=1e-3, wavelength=25.0, ds=0.01, start=10.0, fade_in=20.0)
    f = irr.sampler()
    assert f(5.0) == (0.0,) * 7  # before the start: the design track
    s = 47.3  # after the fade-in: the sinusoid itself
    y, z, phi, dy, dz, dphi, ddy = f(s)
    k = 2 * math.pi / 25.0
    assert y == pytest.approx(2e-3 * math.sin(k * (s - 10.0)), abs=1e-8)
    assert dy == pytest.approx(2e-3 * k * math.cos(k * (s - 10.0)), rel=1e-3)
    assert ddy == pytest.approx(-2e-3 * k**2 * math.sin(k * (s - 10.0)), rel=1e-3)
    assert z == pytest.approx(0.5 * y, abs=1e-8) and phi == 0.0
    assert f(s + 25.0)[0] == pytest.approx(y, abs=1e-9)  # periodic
    # inside the fade-in the derivative is that of the faded signal
    h = 1e-4
    assert f(20.0)[3] == pytest.approx((f(20.0 + h)[0] - f(20.0 - h)[0]) / (2 * h), rel=1e-3)


@pytest.mark.parametrize("call, match", [
    (lambda: sinusoidal(lateral=1e-3, wavelength=-2.0), r"wavelength must be positive \(m\)"),
    (lambda: from_psd(lateral=fra_spectrum(5, "lateral"), ds=1.0), "needs ds <= wavelength_min / 4"),
    (lambda: from_psd(lateral=fra_spectrum(5, "lateral"), length=200.0), "at least twice wavelength_max"),
    (lambda: fra_spectrum(7, "lateral"), "FRA track class must be 1-6"),
    (lambda: erri_spectrum("medium", "lateral"), "'low' or 'high'"),
    # found by the fuzz test: numpy's 'expected non-negative integer' from deep inside the sampling
    (lambda: from_psd(lateral=fra_spectrum(5, "lateral"), seed=-1), r"seed must be a whole number >= 0"),
])
def test_bad_irregularity_input_is_named(call, match):
    with pytest.raises(IrregularityError, match=match):
        call()


def test_each_wheelset_sees_the_irregularity_at_its_own_position():
    irr = sinusoidal(lateral=1e-3, wavelength=30.0, fade_in=0.0)
    route = Route.straight().with_irregularity(irr)
    lead, trail = TrackSampler(route, 1.074), TrackSampler(route, -1.074)
    f = irr.sampler()
    for s in (40.0, 52.5, 61.0):
        assert lead(s)[0][Y] == pytest.approx(f(s + 1.074)[0], abs=1e-12)
        assert trail(s + 2.148)[0][Y] == pytest.approx(lead(s)[0][Y], abs=1e-12)  # one wheelbase later
        assert lead(s)[0][PSI] == pytest.approx(f(s + 1.074)[3], abs=1e-12)  # the rails' heading
    lead.use_irregularity = False
    assert lead(40.0)[0][Y] == 0.0


def test_forced_wheelset_matches_its_linear_transfer_function():
    """Wickens case A (conical, linear creep) at 30 m/s on a 1 mm, 20 m alignment sinusoid: only the
    rolling-radius difference lambda (y - y_r) / r0 sees the alignment (the lateral creepage of a
    wheel rolling along the rail's heading does not), so M q'' + C q' + (K_c + K_s) q = K_c[:, y] y_r."""
    V, wavelength, a = 30.0, 20.0, 1e-3
    route = Route.straight().with_irregularity(sinusoidal(lateral=a, wavelength=wavelength, fade_in=20.0))
    model = assemble(cooperrider.wickens_a(), V, route=route)
    tr = simulate(model, 8.0, speed=V, output_step=0.002)
    assert tr.status == "completed"
    names = list(model.coordinate_names)
    late = tr.t > 5.0
    amp_y = np.ptp(tr.q[late, names.index("wheelset.y")]) / 2
    amp_psi = np.ptp(tr.q[late, names.index("wheelset.yaw")]) / 2
    w = ref.ConicalWheelsetData(1500.0, 800.0, 1e7, 1e7, 0.75, 0.45, 0.15)
    M, C, K = ref.wheelset_matrices(w, V, ky=1e6, kpsi=1e6)
    omega = 2 * math.pi * V / wavelength
    forcing = np.array([0.0, 2 * w.f11 * w.l0 * w.conicity / w.r0]) * a
    Q = np.abs(np.linalg.solve(-omega**2 * M + 1j * omega * C + K, forcing))
    assert amp_y == pytest.approx(Q[0], rel=2e-3)
    assert amp_psi == pytest.approx(Q[1], rel=2e-3)
    assert amp_y > 1.2 * a  # amplified: the check is not of a wheelset sitting still or copying the rail


def test_steady_states_and_linearisations_use_the_design_track():
    route = Route.straight().with_irregularity(sinusoidal(lateral=2e-3, wavelength=20.0, start=-50.0, fade_in=0.0))
    irregular = assemble(cooperrider.wickens_a(), 30.0, route=route)
    design = assemble(cooperrider.wickens_a(), 30.0)
    np.testing.assert_allclose(irregular.equilibrium, design.equilibrium, atol=1e-15)
    np.testing.assert_allclose(linearise(irregular, speed=40.0).eigenvalues, linearise(design, speed=40.0).eigenvalues,
                               rtol=1e-9)
    # but a run sees it: the wheelset moves from rest
    tr = simulate(irregular, 0.5, speed=30.0, output_step=0.01)
    assert np.ptp(tr.q[:, list(irregular.coordinate_names).index("wheelset.y")]) > 1e-4


def test_track_strings_carry_an_irregularity():
    from railmbs.track import RouteError, parse_track

    r = parse_track("straight+sin:lateral=0.002,wavelength=25")
    assert r.is_straight and r.irregularity.sampler()(25.0 / 4)[0] == pytest.approx(2e-3, rel=1e-6)
    c = parse_track("curve:R=1800,h=0.05+fra:class=5,seed=3,directions=lateral")
    assert not c.is_straight and any(c.irregularity.lateral) and not any(c.irregularity.vertical)
    assert c.irregularity.lateral == from_psd(lateral=fra_spectrum(5, "lateral"), seed=3).lateral
    e = parse_track("straight+erri:level=low,seed=1,length=1000")
    assert e.irregularity.length == pytest.approx(1000.0) and any(e.irregularity.vertical)
    for bad, match in (("straight+fra:seed=1", "give the FRA track class"), ("straight+sin:lateral=x", "a number"),
                       ("straight+erri:level=high,directions=gauge", "directions must be among"),
                       ("straight+sin:amplitude=1", r"unknown parameter\(s\) \['amplitude'\]"),
                       ("straight+bumps:a=1", "kind must be sin, fra or erri")):
        with pytest.raises(RouteError, match=match):
            parse_track(bad)

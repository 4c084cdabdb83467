"""Periodic orbits by shooting and their continuation in speed (railmbs.stability.shooting, .orbit):
v_n read off the folds of the periodic branches, not off runs.

References: the closed form of Wickens' case A (its flanged variant is linear inside the flangeway, so
its cycles exist only at V_c = 46.271 m/s below the flange); an independent periodic-orbit solver in
scipy on the numpy form of the lateral truck's equations (railmbs.reference); long runs at constant
speed on both sides of a fold."""

import numpy as np
import pytest
from conftest import solved_orbit as _orbit

from railmbs import reference as ref
from railmbs.engine import assemble, simulate
from railmbs.stability import (
    CriticalSpeedOptions,
    OrbitOptions,
    OrbitProblem,
    ShootingOptions,
    disturbed_everywhere,
    nonlinear_critical_speed,
    orbit_search,
)
from railmbs.stability.seeding import seed_from_run

V_C_WICKENS_A = 46.271  # m/s, closed form (tests/test_engine_closed_forms.py)


@pytest.fixture(scope="module")
def smooth_flange(cooperrider):
    return assemble(cooperrider.wickens_a_flanged(smoothing=1e-3), 50.0)



def test_trivial_multiplier_is_one_on_a_smooth_case(smooth_flange):
    """Wickens A with a smooth flange (stiffness rising over 1 mm; the vector field has no kink): the
    monodromy matrix maps the flow direction onto itself, so one Floquet multiplier is 1."""
    prob, p = _orbit(smooth_flange, 50.0, 12e-3, 1e-4)
    print(f"T {p.period:.6f} s, amplitude {p.amplitude * 1e3:.4f} mm, trivial multiplier {p.trivial_multiplier}, "
          f"monodromy error {p.monodromy_error:.2e}, kink {p.kink:.2e}, multipliers {np.abs(p.multipliers)}")
    assert abs(p.trivial_multiplier - 1) < 1e-6
    assert p.monodromy_error < 1e-6 and p.reliable and p.stable
    # the orbit is a fixed point of the flow over one period, on the section
    z = prob.reduce(p.state)
    zT, _ = prob.propagate(z, p.period, p.speed)  # the step count of the orbit's own period
    assert np.abs((zT - z) / prob.scale).max() < 1e-7
    assert z[prob.k] == 0.0
    # an independent check of the period and amplitude: a long run settles on the same cycle
    tr = simulate(smooth_flange, 8.0, disturbed_everywhere(smooth_flange, 12e-3), speed=50.0, rtol=1e-9,
                  atol=1e-12, output_step=1e-4)
    y, t = tr["wheelset.y"], tr.t
    last = t >= 8.0 - p.period
    assert 0.5 * np.ptp(y[last]) == pytest.approx(p.amplitude, rel=1e-4)
    up = np.flatnonzero((y[:-1] < 0) & (y[1:] >= 0))
    assert np.diff(t[up])[-3:].mean() == pytest.approx(p.period, abs=2e-4)


def test_flanged_wickens_v_n_by_orbits_is_the_closed_form(cooperrider):
    """The flanged case A: from a cycle in flange contact at 48 m/s the branch is followed down to
    where the flange is no longer touched; below the flange the wheelset is linear, its cycles exist
    at V_c only and shrink there to the stationary solution. v_n = V_c."""
    model = assemble(cooperrider.wickens_a_flanged(), 48.0)
    opt = OrbitOptions(shooting=ShootingOptions(step=1e-4), seed_speeds=(48.0,), seed_amplitudes=(12e-3,),
                       v_min=45.0, v_max=49.0)
    res = orbit_search(model, 48.0, opt)
    print(res.message)
    assert res.status == "converged"
    assert res.v_nonlinear == pytest.approx(V_C_WICKENS_A, abs=2e-3)
    (br,) = res.branches
    assert br.stable.all()  # the flange cycles are stable, the linear ones at V_c neutral
    assert any("stationary solution" in e for e in br.ends)
    assert br.amplitudes.min() < 1e-3 < 9.1e-3 < br.amplitudes.max()
    # the default multipliers_every = 4: the ends have their multipliers, orbits between do not (their
    # stability carried from the evaluated ones)
    assert br.points[0].stability == br.points[-1].stability == "multipliers"
    assert any(p.stability == "inferred" for p in br.points)


@pytest.mark.parametrize("bad", [{"multipliers_every": 0}, {"multipliers_every": 2.5}, {"search": "nearby"},
                                 {"past_fold": 0.0}, {"confirm_dv": -0.5}, {"confirm_time": 0.0}])
def test_orbit_options_are_checked(bad):
    with pytest.raises(ValueError, match=next(iter(bad))):
        OrbitOptions(**bad)


def test_grazing_orbit_is_flagged_unreliable(cooperrider):
    """Non-smooth contact: an orbit whose extremum just touches the flange (grazing) has a flow map
    with a kink there, and its forward and backward difference monodromy matrices differ: the orbit
    is flagged unreliable instead of reporting its multipliers as if they were exact."""
    model = assemble(cooperrider.wickens_a_flanged(), 48.0)
    prob, p = _orbit(model, 48.0, 12e-3, 1e-4)
    assert p.reliable
    # the orbit whose section value (its largest y) is the clearance
    u = p.u.copy()
    u[prob.section_unknown] = 9.1e-3 / prob.scale[prob.j]
    N = prob.steps(p.period)
    ug, it, N = prob.solve(u, p.jacobian, prob.hold(prob.section_unknown), N)
    g = prob.evaluate(ug, N, it)
    print(f"grazing orbit at {g.speed:.4f} m/s, kink {g.kink:.3g} (smooth orbit {p.kink:.2g})")
    assert g.speed == pytest.approx(V_C_WICKENS_A, abs=1e-3)
    assert g.kink > prob.opt.kink_tol and not g.reliable


LATERAL = ["frame wheelset 1.y", "frame wheelset 1.yaw", "frame wheelset 2.y", "frame wheelset 2.yaw", "frame.y",
           "frame.yaw"]  # the coordinate order of railmbs.reference.bogie_matrices


def _reference_rhs(cooperrider):
    """The lateral truck's equations in numpy (railmbs.reference.bogie_rhs): the suspension as numpy
    matrices, the wheel-rail forces of railmbs.reference_wheelrail (its own Hertz, Kalker, creep law,
    kinematics and load transfer; no engine or contact-library code); rhs_at(V) -> f(t, x)."""
    wr = cooperrider.lateral_truck_wheel_rail()

    def rhs_at(V):
        return ref.bogie_rhs(cooperrider.lateral_truck_data(), V, lambda i, *state: wr.forces(V, *state)[:2])

    return rhs_at


@pytest.mark.slow
@pytest.mark.validation  # on demand: minutes of CI time; measured results in its docstring
@pytest.mark.xfail(raises=RuntimeError, reason="measured: railmbs' fold 51.615 m/s; the stable orbit at 53.023 m/s "
                   "agrees with the independent solver (period 0.0862890 s, amplitude 0.368184 mm, both to all "
                   "printed digits), but the reference's MINPACK stalls at scaled residual 3e-6 / 5.6e-6 in the "
                   "fold minimisation (from the last orbit and from the branch's own)")
def test_lateral_truck_orbits_and_fold_match_an_independent_solver(cooperrider):
    """The lateral/yaw truck on our S1002 table (subcritical Hopf point at 80.4 m/s): its small hunting
    cycle (0.3-0.5 mm) is followed down to its fold and back up the unstable part. The same orbits
    and the fold from scipy (DOP853 at 1e-10, MINPACK, the fold as the minimum of V over the section
    value, with the wheel-rail forces of railmbs.reference_wheelrail) agree to 1e-4. Measured before
    the spin's gyroscopic couple was made exact (and with the engine's own wheel-rail forces in the
    reference): railmbs' fold 51.549278 m/s, scipy's 51.549288 m/s; 507 s of CI time. Since: railmbs'
    fold 51.615 m/s, the orbit at 53.023 m/s equal in period and amplitude to 1e-7, the reference's
    fold not located (xfail: MINPACK stalls; 327 s)."""
    model = assemble(cooperrider.lateral_truck(), 54.0)
    # onto the cycle at 70 m/s, then carried down by runs at constant speed (its basin is small at 54 m/s)
    x = disturbed_everywhere(model, 3e-3)
    for V in (70.0, 64.0, 59.0, 55.0):
        x = simulate(model, 2.0, x, speed=V, solver="implicit", max_step=2.5e-4).final_state
    opt = OrbitOptions(shooting=ShootingOptions(step=6.25e-5), seed_speeds=(54.0,), seed_amplitudes=(),
                       v_min=50.0, v_max=54.5, max_points=14, seed_time=1.0)
    res = orbit_search(model, 54.0, opt, seeds=[(54.0, x)])
    print(res.message)
    assert res.status == "converged"
    (br,) = res.branches
    (fold,) = br.folds()
    assert fold.speed == pytest.approx(res.v_nonlinear)
    # stable above the fold, unstable below it on the way back up, and one multiplier near +1 there
    seg = br.segments()
    assert [s[0] for s in seg] == [False, True] or [s[0] for s in seg] == [True, False]
    assert abs(fold.multipliers[np.argmin(np.abs(fold.multipliers - 1))] - 1) < 0.02

    rhs_at = _reference_rhs(cooperrider)
    idx = [model.index(n) for n in LATERAL]
    nc = model.n_coordinates

    def ref_state(p):
        return np.concatenate([p.state[idx], p.state[nc + np.array(idx)]])

    # one stable orbit at a fixed speed: period and amplitude
    p = min((q for q in br.points if q.stable), key=lambda q: abs(q.speed - 53.0))
    x, T, V = ref.periodic_orbit(rhs_at, ref_state(p), p.period, p.speed, section=6)
    amp = ref.orbit_amplitude(rhs_at(V), x, T, 0)
    print(f"orbit at {p.speed:.3f} m/s: period {p.period:.7f} / {T:.7f} s, amplitude {p.amplitude * 1e3:.6f} / "
          f"{amp * 1e3:.6f} mm")
    assert p.period == pytest.approx(T, rel=1e-4)
    assert p.amplitude == pytest.approx(amp, rel=1e-4)

    # the fold: V as a function of the section value y1 (a regular parameter through it), minimised
    from scipy.optimize import minimize_scalar

    k = min(range(len(br.points)), key=lambda i: br.points[i].speed)
    start = {"x": ref_state(br.points[k]), "T": br.points[k].period, "V": br.points[k].speed}

    first = dict(start)

    def v_of(a):
        # from the last orbit found; where MINPACK stalls from there (a far probe of the bounded
        # search moved it: measured once, scaled residual 4.9e-6), again from the branch's own orbit
        def solve(s0):
            x0 = s0["x"].copy()
            x0[0] = a
            return ref.periodic_orbit(rhs_at, x0, s0["T"], s0["V"], section=6, fixed=0)

        try:
            x, T, V = solve(start)
        except RuntimeError:
            x, T, V = solve(first)
        start.update(x=x, T=T, V=V)
        return V

    a0 = start["x"][0]
    r = minimize_scalar(v_of, bounds=(a0 - 2e-5, a0 + 2e-5), method="bounded", options={"xatol": 1e-6})
    print(f"fold: railmbs {fold.speed:.6f} m/s, reference {r.fun:.6f} m/s")
    assert fold.speed == pytest.approx(r.fun, rel=1e-4)


@pytest.fixture(scope="module")
def wheelset_branches(cooperrider):
    """The S1002 wheelset (kinematic contact, Shen-Hedrick-Elkins): its tread hunting branch from
    seeding runs at 60 and 50 m/s."""
    model = assemble(cooperrider.wheelset(), 60.0)
    opt = OrbitOptions(seed_speeds=(60.0, 50.0), seed_amplitudes=(4.5e-3,), seed_time=3.0, v_min=35.0, v_max=62.0)
    return model, orbit_search(model, 60.0, opt)


@pytest.mark.slow
def test_wheelset_fold_is_bracketed_by_long_runs(wheelset_branches):
    """v_n of the S1002 wheelset is the fold of its tread hunting branch; 48 s at constant speed from
    the orbit next to the fold: 0.5 m/s below it the motion dies out, 0.5 m/s above it stays."""
    model, res = wheelset_branches
    print(res.message)
    assert res.status == "converged"
    br = next(b for b in res.branches if b.folds())
    fold = br.folds()[0]
    assert fold.speed == pytest.approx(res.v_nonlinear)
    near = min((p for p in br.points if p.stable), key=lambda p: p.speed)
    amps = {}
    for dv in (-0.5, 0.5):
        tr = simulate(model, 48.0, near.state, speed=fold.speed + dv, output_step=0.005)
        assert tr.status == "completed"
        y = tr["wheelset.y"]
        amps[dv] = 0.5 * np.ptp(y[tr.t >= 44.0])
    print(f"fold {fold.speed:.3f} m/s ({fold.amplitude * 1e3:.3f} mm): after 48 s {amps[-0.5] * 1e3:.4f} mm at "
          f"-0.5 m/s, {amps[0.5] * 1e3:.4f} mm at +0.5 m/s")
    assert amps[-0.5] < 0.1 * fold.amplitude
    assert amps[0.5] > 0.5 * fold.amplitude


@pytest.mark.slow
def test_wheelset_v_n_does_not_depend_on_the_seeding(cooperrider, wheelset_branches):
    """Other seeding speeds, disturbances and seeding-run lengths (within the documented options)
    reach the same branch and the same fold, to the fold tolerance."""
    model, res = wheelset_branches
    opt = OrbitOptions(seed_speeds=(55.0, 45.0), seed_amplitudes=(3e-3, 6e-3), seed_time=6.0, v_min=35.0,
                       v_max=56.0)
    other = nonlinear_critical_speed(model, "orbit", v_start=55.0, orbit=opt)
    print(other.message)
    assert other.status == "converged" and other.method == "orbit"
    assert other.v_nonlinear == pytest.approx(res.v_nonlinear, abs=5e-3)
    assert other.branches and other.run["orbit_runs"] > 0 and other.run["simulated_s"] > 0
    # the default options made from the run-based ones (t_run, disturbance) also find it
    default = nonlinear_critical_speed(model, "orbit", v_start=55.0,
                                       options=CriticalSpeedOptions(t_run=3.0, v_min=35.0))
    print(default.message)
    assert default.v_nonlinear == pytest.approx(res.v_nonlinear, abs=5e-3)


@pytest.mark.slow
def test_targeted_search_from_the_continuation_finds_the_explored_fold(cooperrider, wheelset_branches):
    """search="targeted": the run-based continuation (implicit, automatic step) ends hunting at 42.5 m/s;
    from its lowest hunting states the branch followed downwards (lean orbits) turns at the fold the
    exploration found (42.5355 m/s; measured 42.5356), and a 20 s run 0.5 m/s below it from the stable
    orbit next to it dies out. About 50 s alone, 538 runs (the exploration: 574 runs)."""
    model, res = wheelset_branches
    opt = CriticalSpeedOptions(t_run=3.0, v_min=35.0, speed_step=2.5, solver="implicit", step="auto")
    orbit = OrbitOptions(search="targeted", seed_time=3.0, v_min=35.0, v_max=62.0)
    got = nonlinear_critical_speed(model, "orbit", v_start=60.0, options=opt, orbit=orbit)
    print(got.message)
    assert got.status == "converged"
    assert got.v_nonlinear == pytest.approx(res.v_nonlinear, abs=2e-3)
    assert "targeted search" in got.message and "(died out)" in got.message
    cont = got.run["seeding_continuation"]
    assert cont["states"][-1].startswith("decayed") and min(cont["speeds_m_s"]) < got.v_nonlinear
    assert all(s.endswith("orbit") or "orbit (" in s for s in got.states)  # the result's states are orbits



def test_crossing_kind_is_read_from_the_multiplier_that_left_the_unit_circle():
    """Measured on the RSGEO truck at 59.3 m/s: a complex pair met on the negative real axis and split
    into -1.134 and -0.650 while another pair sat at modulus 0.92; the crossing is a period doubling,
    although the pair inside lies nearer the circle."""
    from railmbs.stability.events import classify_crossing

    pair = 0.92 * np.exp(1j * np.array([2.15, -2.15]))
    assert classify_crossing(np.array([-1.134, *pair, -0.650])) == "period-doubling"
    assert classify_crossing(np.array([1.05 * np.exp(0.4j), 1.05 * np.exp(-0.4j), 0.5])) == "neimark-sacker"
    assert classify_crossing(np.array([1.2, -0.3, 0.1])) == "branch-point"


@pytest.mark.slow
@pytest.mark.validation  # on demand: 86 s of CI time; measured results in its docstring
def test_rsgeo_wheelset_fold_extrapolates_to_the_raw_table(cooperrider):
    """The Cooperrider wheelset on the RSGEO table. Smoothing the table raises the fold quadratically in
    its width (measured 99.097 m/s at 0.1 mm, 99.907 m/s at 0.2 mm; at 0.05 mm the branch does not reach
    the fold in 60 orbits); extrapolated to zero width (98.827 m/s) it agrees with continuation on the
    raw table (hunting down to 98.91 m/s, none at 98.83 m/s), on which the orbits do not converge."""
    from railmbs.stability import linear_critical_speed

    folds = {}
    for width in (1e-4, 2e-4):
        model = assemble(cooperrider.wheelset(table="rsgeo", smoothing=width), 30.0)
        v_lin = linear_critical_speed(model, 20.0, 400.0, n=39).v_linear
        opt = OrbitOptions(seed_speeds=(0.95 * v_lin, 0.8 * v_lin), seed_time=3.0, v_min=25.0, v_max=v_lin + 5.0)
        res = nonlinear_critical_speed(model, "orbit", v_start=0.95 * v_lin, orbit=opt)
        print(width, res.message)
        assert res.status == "converged"
        folds[width] = res.v_nonlinear
    v_zero = folds[1e-4] - (folds[2e-4] - folds[1e-4]) / 3.0
    raw = assemble(cooperrider.wheelset(table="rsgeo"), 30.0)
    v_lin = linear_critical_speed(raw, 20.0, 400.0, n=39).v_linear
    cont = nonlinear_critical_speed(raw, "continuation", v_linear=v_lin,
                                    options=CriticalSpeedOptions(resolution=0.1, speed_step=10.0, t_run=3.0,
                                                                 max_extensions=3, v_min=20.0))
    print(f"folds {folds}, extrapolated {v_zero:.3f} m/s; raw table: {cont.message}")
    assert folds[2e-4] - folds[1e-4] > 0.3
    assert v_zero == pytest.approx(cont.v_nonlinear, abs=0.15)


def test_worker_processes_give_the_serial_monodromy_matrix(cooperrider):
    """The monodromy runs on two worker processes (each assembles its own copy of the model) give the
    serial result bit for bit: the runs depend only on the model, the start state, T, V and the steps."""
    from railmbs.engine.pool import FlowPool

    model = assemble(cooperrider.wheelset(), 60.0)
    serial = OrbitProblem(model, options=ShootingOptions())
    z, T, _ = seed_from_run(serial, 60.0, disturbed_everywhere(model, 4.5e-3), 2.0, 1e-4)
    u = serial.pack(z, T, 60.0)
    N = serial.steps(T)
    before = serial.runs
    J1, M1, *_ = serial.jacobian(u, N)
    parallel = OrbitProblem(model, options=ShootingOptions(workers=2))
    try:
        J2, M2, *_ = parallel.jacobian(u, N)
        assert parallel.runs == serial.runs - before + 1  # the base run once more, on the workers
    finally:
        parallel.close()
    assert np.array_equal(M1, M2) and np.array_equal(J1, J2)
    with pytest.raises(ValueError, match="workers >= 2"):
        FlowPool(model, 1)
    with pytest.raises(ValueError, match="workers must be a whole number"):
        ShootingOptions(workers=0)


def test_a_branch_that_turns_back_onto_its_own_orbits_is_told_from_a_fold():
    """Measured on the RSGEO truck (speed m/s, period s, amplitude mm, largest |multiplier|): going up
    towards the branch point at 71.18 m/s the corrector turned back along the same orbits; at the fold
    at 51.45 m/s the two sides are as close in speed and amplitude but a multiplier lies on either
    side of 1."""
    from types import SimpleNamespace

    from railmbs.stability.arclength import retraced

    def orbit(v, T, a, mu):
        return SimpleNamespace(speed=v, period=T, amplitude=a * 1e-3, section_value=a * 1e-3, stable=mu < 1,
                               multipliers=np.array([mu]))

    up = [orbit(70.7842, 0.20434, 7.3603, 0.994798), orbit(70.9447, 0.20429, 7.3583, 0.994703),
          orbit(71.0550, 0.20425, 7.3570, 0.994629), orbit(71.1535, 0.20422, 7.3560, 0.999000),
          orbit(71.1072, 0.20424, 7.3564, 0.994593), orbit(71.0680, 0.20425, 7.3569, 0.994621),
          orbit(71.0189, 0.20427, 7.3574, 0.994655)]
    assert all(retraced(up[:k]) is None for k in range(4, 7))
    assert retraced(up) is up[2]
    # larger steps: the way back passes between the orbits of the way up
    wide = [orbit(70.2977, 0.20451, 7.3673, 0.995019), orbit(70.5690, 0.20441, 7.3634, 0.994913),
            orbit(70.7842, 0.20434, 7.3603, 0.994798), orbit(70.9447, 0.20429, 7.3583, 0.994703),
            orbit(71.1535, 0.20422, 7.3560, 0.999000), orbit(70.8942, 0.20430, 7.3589, 0.994734),
            orbit(70.6938, 0.20437, 7.3615, 0.994853)]
    assert retraced(wide[:6]) is None
    assert retraced(wide) is wide[2]
    fold = [orbit(51.4875, 0.21374, 7.9747, 0.989264), orbit(51.4621, 0.21391, 7.9705, 0.994155),
            orbit(51.4498, 0.21406, 7.9660, 0.996852), orbit(51.4518, 0.21420, 7.9615, 1.176655),
            orbit(51.4663, 0.21432, 7.9567, 1.354128), orbit(51.4807, 0.21440, 7.9531, 1.446976)]
    assert all(retraced(fold[:k]) is None for k in range(4, 7))


def test_branches_are_told_apart_by_section_value_and_mirror_images_merged():
    """Measured on the RSGEO truck at 66.7 m/s: the symmetric orbit (7.56 mm, maximum 7.56 mm) and the
    asymmetric one (7.46 mm, maximum 7.42 mm) differ by 1.3 % in amplitude; the asymmetric orbit's
    mirror image (maximum 7.50 mm) is the same branch."""
    from types import SimpleNamespace

    from railmbs.stability.branches import same_branch

    def branch(name, rows):
        pts = [SimpleNamespace(speed=v, period=T, amplitude=a, section_value=s) for v, T, a, s in rows]
        return SimpleNamespace(name=name, points=pts, speeds=np.array([p.speed for p in pts]),
                               amplitudes=np.array([p.amplitude for p in pts]))

    asym = branch("asymmetric", [(66.0, 0.2060, 7.49e-3, 7.45e-3), (67.4, 0.2057, 7.44e-3, 7.40e-3)])
    assert same_branch([asym], 66.7, 7.56e-3, 0.2059, 7.56e-3, tol=0.05) == "asymmetric"  # the old test
    assert same_branch([asym], 66.7, 7.56e-3, 0.2059, 7.56e-3, tol=0.005, mirror=0.0) is None
    assert same_branch([asym], 66.7, 7.465e-3, 0.20585, 7.425e-3, tol=0.005, mirror=0.0) == "asymmetric"
    mirrored = 2 * 7.465e-3 - 7.425e-3
    assert same_branch([asym], 66.7, 7.465e-3, 0.20585, mirrored, tol=0.005, mirror=0.0) == \
        "asymmetric (mirror image)"
    assert same_branch([asym], 66.7, 7.465e-3, 0.20585, mirrored, tol=0.005) is None

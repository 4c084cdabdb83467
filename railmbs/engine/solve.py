"""Static equilibrium, linearisation and time simulation of an assembled :class:`Model`."""

from __future__ import annotations

from dataclasses import dataclass, field

import exudyn as exu
import numpy as np

from .. import __version__
from ..options import REFERENCE_STEP, SOLVERS  # noqa: F401 - re-exported
from .model import Model


def _settings(model: Model) -> exu.SimulationSettings:
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.show.computationTime = False
    ss.show.statistics = False
    ss.timeIntegration.verboseMode = 0
    ss.staticSolver.verboseMode = 0
    return ss


def _set_state(model: Model, x: np.ndarray) -> None:
    n = model.n_coordinates
    sd = model.mbs.systemData
    for cfg in (exu.ConfigurationType.Initial, exu.ConfigurationType.Current):
        sd.SetODE2Coordinates(list(x[:n]), configuration=cfg)
        sd.SetODE2Coordinates_t(list(x[n:]), configuration=cfg)
        sd.SetTime(0.0, cfg)  # user functions see t = 0, i.e. the speed program's start (v0, s0)


def _matrices(model: Model, ss) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mass, stiffness and damping matrices of all ODE2 coordinates at the current state (Exudyn's
    numerical linearisation, constraints not applied)."""
    M, K, D = model.mbs.ComputeLinearizedSystem(ss, projectIntoConstraintNullspace=False)[:3]
    return np.asarray(M), np.asarray(K), np.asarray(D)


def static_equilibrium(model: Model, tol: float = 1e-10, max_iter: int = 50,
                       settle: float = 10.0) -> tuple[np.ndarray, np.ndarray]:
    """Steady state on straight track at the model's speed: coordinates (m, rad) in static
    equilibrium under gravity and the steady spin rates of the wheelsets (rad/s; non-zero when a
    wheel runs on two points of different radius).

    Starts with every body lowered onto rigid contact (on a curved route: over the track centre line
    under it, :func:`on_track_centre`); see :func:`steady_state` for the method and
    ``settle`` (s). ``max_iter`` (Newton steps per attempt): the start on rigid contact is far from the
    solution (measured: the tare two-axle wagon at R = 1200 m, 10 m/s, after the settling run, 40 steps,
    most of them halved near the contact tables' kinks).
    Returns (q, v) for all coordinates; raises ``RuntimeError`` if it does not converge."""
    q = np.zeros(model.n_coordinates)
    # start with every body lowered onto rigid contact (plus 10 um) so the contact stiffness is active
    z0 = min((el.rigid_contact_height() for el in model.elements.values()), default=0.0) - 1e-5
    free = set(model.free)
    for b in model.vehicle.bodies:
        i = model.index(f"{b.name}.z")
        if i in free:
            q[i] = z0
    q = on_track_centre(model, q)  # on a route: each body over the track under it
    return _newton_or_settle(model, q, np.zeros(model.n_coordinates), tol, max_iter, settle)


def steady_state(model: Model, speed: float | None = None, position: float | None = None,
                 state: np.ndarray | None = None, tol: float = 1e-10,
                 max_iter: int = 40, settle: float = 10.0) -> tuple[np.ndarray, np.ndarray]:
    """Stationary state at constant ``speed`` (m/s) with the vehicle's reference point at route
    ``position`` (m; defaults: the model's current speed and position): on straight track the static
    equilibrium, in a circular curve the stationary curving state (the quasi-static curving position
    comes out of the equations, it is not imposed).

    Newton's method on the free coordinates except the wheelset spins (they have no stiffness) and on
    the spin rates, with Exudyn's linearised stiffness and damping matrices, starting from ``state``
    (default: the model's equilibrium). With real profiles several stationary states can exist near
    the contact jump; ``state`` chooses the one reached (e.g. a run's final state). In a transition the result
    is the state the vehicle would keep if the track stayed as it is at ``position``.

    Newton's method iterates to corrections below ``tol`` (m); where the contact tables' kinks stall it
    (corrections near 1e-7 m that no longer shrink), a state whose last full Newton correction is
    below :data:`NEWTON_STALL` (1 um) is accepted. Where Newton's method fails from the starting state
    and the track stays the same over the next
    ``settle`` (s) of running, the vehicle runs that long at constant speed (implicit solver) and
    Newton's method starts again from where it settled; the error names both attempts."""
    model.set_speed(model.speed.v0 if speed is None else speed, 0.0, 0.0, position)
    x = model.state_vector() if state is None else np.asarray(state, float)
    n = model.n_coordinates
    return _newton_or_settle(model, x[:n].copy(), x[n:].copy(), tol, max_iter, settle)


def on_track_centre(model: Model, q: np.ndarray, position: float | None = None) -> np.ndarray:
    """Coordinates ``q`` (m, rad) with every free body moved onto the track centre line under it at
    route ``position`` (m; default the model's): lateral and vertical offset of the track at the
    body's longitudinal position, and its relative heading (yaw) and cant (roll), in the frame that
    follows the reference point. All bodies live in that one frame, so on a curve the track under a
    body 9.5 m ahead lies x^2 / (2 R) = 75 mm to the side at R = 600 m: a straight-track equilibrium
    put there presses the wheels deep into the flanges (residual forces near 1e8 N) and Newton's
    method diverges. A car body rides on the chord through the bodies it rests on (its bogie frames or
    wheelsets), not on the centre line under its own centre: its lateral offset and heading are those
    of the straight line through the track's offsets under them (the Manchester car at R = 300 m: its
    bogie centres 9.5 m out lie 150 mm to the side, and a body put on the centre line under its centre
    loaded the secondary suspension with 7.4 MN). The curving start state of :func:`assemble` begins
    from here."""
    q = np.asarray(q, float).copy()
    if model.route is None or model.route.is_straight:
        return q
    s = np.atleast_1d(float(model.position if position is None else position))
    free = set(int(i) for i in model.free)

    def track(x: float) -> dict:
        g = model.route.local_geometry(s, float(x))
        return {k: float(np.asarray(g[k]).ravel()[0]) for k in ("y", "z", "psi", "phi")}

    for b in model.vehicle.bodies:
        g = track(b.position[0])
        below = _supports(model, b.name) if b.kind == "carbody" else []
        if len(below) >= 2:  # the chord through the track under its supports
            xs = np.array(below)
            slope, offset = np.polyfit(xs, [track(x)["y"] for x in xs], 1)
            g["y"], g["psi"] = float(offset + slope * b.position[0]), float(np.arctan(slope))
        for coord, key in (("y", "y"), ("z", "z"), ("yaw", "psi"), ("roll", "phi")):
            name = f"{b.name}.{coord}"
            if name in model.coordinate_names and model.index(name) in free:
                q[model.index(name)] += g[key]
    return q


def _supports(model: Model, body: str) -> list[float]:
    """Longitudinal positions (m) of the distinct bodies that suspension elements connect ``body`` to
    (not the ground)."""
    bodies = {b.name: b for b in model.vehicle.bodies}
    xs = set()
    for e in model.vehicle.suspensions:
        pair = {getattr(e, "body_a", None), getattr(e, "body_b", None)}
        if body in pair:
            other = (pair - {body}).pop() if len(pair) == 2 else None
            if other in bodies:
                xs.add(float(bodies[other].position[0]))
    return sorted(xs)


def _newton_or_settle(model: Model, q: np.ndarray, v: np.ndarray, tol: float, max_iter: int,
                      settle: float) -> tuple[np.ndarray, np.ndarray]:
    """Newton's method from (q, v); if it fails and the track stays the same over the next ``settle``
    s of running, a run of that length at the model's constant speed, then Newton's method again.
    Both see the design track (without the route's irregularity)."""
    with model.design_track():
        return _newton_or_settle_design(model, q, v, tol, max_iter, settle)


def _newton_or_settle_design(model: Model, q: np.ndarray, v: np.ndarray, tol: float, max_iter: int,
                             settle: float) -> tuple[np.ndarray, np.ndarray]:
    V, s0 = model.speed.v0, model.position
    try:
        return _newton(model, q, v, tol, max_iter)
    except RuntimeError as first:
        if not (settle > 0 and _track_constant(model, s0, s0 + V * settle)):
            raise
        run = simulate(model, settle, np.concatenate([q, v]), speed=V, position=s0, solver="implicit",
                       max_step=REFERENCE_STEP, output_step=0.05)
        model.set_speed(V, 0.0, 0.0, s0)
        if run.status != "completed":
            raise RuntimeError(f"{first}; a {settle:g} s run at {V:g} m/s to settle ended {run.status}: "
                               f"{run.message}") from first
        n = model.n_coordinates
        xs = run.final_state
        try:
            return _newton(model, xs[:n].copy(), xs[n:].copy(), tol, max_iter)
        except RuntimeError as second:
            raise RuntimeError(f"{first}; again after a {settle:g} s run at {V:g} m/s: {second}") from second


def _track_constant(model: Model, s_a: float, s_b: float) -> bool:
    """True when curvature and cant under every body are the same at route positions s_a and s_b (m)."""
    if model.route is None:
        return True
    xs = np.array([b.position[0] for b in model.vehicle.bodies])
    r = model.route
    return bool(np.allclose(r.curvature(xs + s_a), r.curvature(xs + s_b), rtol=0, atol=1e-12)
                and np.allclose(r.cant(xs + s_a), r.cant(xs + s_b), rtol=0, atol=1e-12))


def _newton(model: Model, q: np.ndarray, v: np.ndarray, tol: float, max_iter: int) -> tuple[np.ndarray, np.ndarray]:
    """Damped Newton on the residual forces of the free coordinates (spin rates as unknowns for the
    spin coordinates); steps are halved until the residual norm decreases (contact geometry of
    real profiles is strongly nonlinear near the centred position)."""
    free = set(model.free)
    spins = np.array(sorted(i for i in (model.index(f"{w.name}.pitch") for w in model.vehicle.wheelsets)
                            if i in free), dtype=int)
    f = np.array([i for i in model.free if i not in set(spins)], dtype=int)
    rows = np.concatenate([f, spins])
    v = v.copy()
    rest = np.ones(model.n_coordinates, bool)
    rest[spins] = False
    v[rest] = 0.0
    ss = _settings(model)

    _set_state(model, np.concatenate([q, v]))
    M0 = _matrices(model, ss)[0]  # mass matrix of the starting state, turns accelerations into forces

    def residual(q, v):
        return (M0 @ accelerations(model, np.concatenate([q, v])))[rows]  # generalised forces

    step = full = np.inf
    r = residual(q, v)
    for it in range(max_iter):
        if not np.any(r):
            return q, v  # no residual force: stationary (also where the Jacobian is singular)
        _set_state(model, np.concatenate([q, v]))
        _, K, D = _matrices(model, ss)
        # F(q + dq, v + dv) ~ F - K dq - D dv
        J = np.hstack([K[np.ix_(rows, f)], D[np.ix_(rows, spins)]])
        try:
            d = np.linalg.solve(J, r)
        except np.linalg.LinAlgError:
            # a diverged iterate (the tare wagon at R = 1200 m: residual inf at step 30) or a coordinate that
            # nothing holds; a RuntimeError lets the caller try its settling run
            raise RuntimeError(f"steady state not found: the Jacobian is singular at Newton step {it + 1} "
                               f"(residual {float(np.linalg.norm(r)):.3g} N)") from None
        full = _correction(d, f.size)  # the whole Newton correction, before any halving
        norm0 = float(np.linalg.norm(r))
        for _halving in range(12):
            q_new, v_new = q.copy(), v.copy()
            q_new[f] += d[:f.size]
            v_new[spins] += d[f.size:]
            r_new = residual(q_new, v_new)
            if np.all(np.isfinite(r_new)) and np.linalg.norm(r_new) < norm0:
                break
            d *= 0.5
        q, v, r = q_new, v_new, r_new
        step = _correction(d, f.size)
        if step < tol:
            return q, v
    if full < NEWTON_STALL:
        # the contact tables' kinks (10 um rows, the faded two-point contact) stop Newton's method short
        # of ``tol`` with corrections of 1e-7 m: the state is known to better than NEWTON_STALL
        return q, v
    raise RuntimeError(f"steady state not found in {max_iter} Newton steps (last correction {step:.3g} m, "
                       f"last full Newton correction {full:.3g} m, residual {float(np.linalg.norm(r)):.3g} N)")


NEWTON_STALL = 1e-6  # m: a steady state whose last full Newton correction is below this is accepted


def _correction(d: np.ndarray, nq: int) -> float:
    """Size of a Newton correction: the largest coordinate change (m, rad) and 1e-3 of the largest
    spin-rate change (rad/s)."""
    return max(float(np.max(np.abs(d[:nq]), initial=0.0)), float(np.max(np.abs(d[nq:]), initial=0.0)) * 1e-3)


def accelerations(model: Model, state: np.ndarray) -> np.ndarray:
    """ODE2 accelerations (m/s^2, rad/s^2) of all coordinates at ``state`` (constraints not applied)."""
    _set_state(model, np.asarray(state, float))
    return _accelerations(model)


def _accelerations(model: Model) -> np.ndarray:
    """Unconstrained ODE2 accelerations of the current state, from one explicit Euler step of zero size."""
    ss = _settings(model)
    ss.timeIntegration.numberOfSteps = 1
    ss.timeIntegration.endTime = 1e-12
    ss.timeIntegration.startTime = 0.0
    exu.SolveDynamic(model.mbs, ss, solverType=exu.DynamicSolverType.ExplicitEuler, updateInitialValues=False)
    return np.asarray(model.mbs.systemData.GetODE2Coordinates_tt())


@dataclass
class LinearModel:
    """First-order linearisation x' = A x over the free coordinates and their velocities.

    ``eigenvalues`` (1/s) are sorted by decreasing real part; ``frequencies`` (Hz) and
    ``damping_ratios`` (-) belong to them; ``modes`` are the eigenvectors (columns) over
    ``state_names``.
    """

    A: np.ndarray
    eigenvalues: np.ndarray
    modes: np.ndarray
    state_names: tuple[str, ...]
    speed: float
    M: np.ndarray
    K: np.ndarray
    D: np.ndarray

    @property
    def frequencies(self) -> np.ndarray:
        return np.abs(self.eigenvalues.imag) / (2 * np.pi)

    @property
    def damping_ratios(self) -> np.ndarray:
        lam = self.eigenvalues
        mag = np.abs(lam)
        return np.where(mag > 0, -lam.real / np.where(mag > 0, mag, 1.0), 0.0)

    @property
    def max_real(self) -> float:
        return float(self.eigenvalues.real.max())


def linearise(model: Model, state: np.ndarray | None = None, speed: float | None = None) -> LinearModel:
    """Linearise ``model`` at ``state`` (default: equilibrium) and constant speed ``speed`` (m/s).

    The wheel-rail forces are connector user functions, so Exudyn's numerical linearisation contains
    them (tests check this against an independent numpy model). It sees the design track (without
    the route's irregularity).
    """
    with model.design_track():
        return _linearise(model, state, speed)


def _linearise(model: Model, state: np.ndarray | None, speed: float | None) -> LinearModel:
    if speed is not None:
        model.set_speed(speed)
    x = model.state_vector() if state is None else np.asarray(state, float)
    saved_accel = model.speed.accel
    model.speed.accel = 0.0
    _set_state(model, x)
    ss = _settings(model)
    M, K, D = _matrices(model, ss)
    model.speed.accel = saved_accel
    f = model.free
    Mf, Kf, Df = M[np.ix_(f, f)], K[np.ix_(f, f)], D[np.ix_(f, f)]
    nf = f.size
    Minv = np.linalg.inv(Mf)
    A = np.block([[np.zeros((nf, nf)), np.eye(nf)], [-Minv @ Kf, -Minv @ Df]])
    lam, vec = np.linalg.eig(A)
    order = np.argsort(-lam.real, kind="stable")
    names = model.free_names + tuple(nm + "_dot" for nm in model.free_names)
    return LinearModel(A, lam[order], vec[:, order], names, model.speed(0.0), Mf, Kf, Df)


@dataclass
class Trajectory:
    """Result of :func:`simulate`.

    ``t`` (s); ``q``, ``v``: coordinates and velocities (m, rad, m/s, rad/s) of all coordinates, rows
    per output time, columns by ``names``; ``speed`` (m/s) and route ``position`` (m) of the vehicle
    reference point per output time; ``contact``: per wheelset a dict of arrays
    (``normal_left``/``_right`` N, ``creepage_*``, ``lateral_*`` N, ``y_over_q_*``, ``angle_*`` rad,
    ``rail_y_*`` m); ``status`` in ``completed``, ``derailed``, ``failed`` and a human ``message``;
    ``final_state`` continues a run; ``run`` describes it (speeds, tolerances, versions).
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    names: tuple[str, ...]
    status: str
    message: str
    final_state: np.ndarray
    speed: np.ndarray
    position: np.ndarray | None = None
    contact: dict = field(default_factory=dict)
    run: dict = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return self.status == "completed"

    def __getitem__(self, name: str) -> np.ndarray:
        """Time history of ``"body.coordinate"`` (or ``"body.coordinate_dot"``)."""
        if name.endswith("_dot"):
            return self.v[:, self.names.index(name[:-4])]
        return self.q[:, self.names.index(name)]


IMPLICIT_SPECTRAL_RADIUS = 0.9  # generalized-alpha: slight numerical damping of the fastest (contact) modes


def simulate(model: Model, t_end: float, state: np.ndarray | None = None, speed: float | None = None,
             accel: float = 0.0, rtol: float = 1e-6, atol: float = 1e-8, output_step: float = 0.01,
             max_step: float = 0.01, y_over_q_limit: float | None = None,
             position: float | None = None, solver: str = "dopri5") -> Trajectory:
    """Integrate from ``state`` (default: equilibrium) over ``t_end`` (s) at speed V(t) = speed + accel t,
    starting at route ``position`` (m; default: where the previous run ended, 0 for a new model).

    ``solver="dopri5"`` (default): Exudyn's explicit adaptive DOPRI5 with relative/absolute
    tolerances ``rtol``/``atol``; ``max_step`` (s) caps the step. ``solver="implicit"``: Exudyn's
    generalized-alpha (spectral radius 0.9) with the fixed step ``max_step`` (s) and modified Newton
    iterations to ``rtol``/``atol``. The implicit solver steps over the stiff wheel-rail contact modes
    (elastic contact: 200-300 Hz) that hold DOPRI5 to steps near 1e-4 s; on the Cooperrider truck
    hunting at 70 m/s a step of 2.5e-4 s keeps the limit-cycle envelope within 0.3 % of DOPRI5 at a
    quarter of the wall time (tests/test_solvers.py, benchmarks/bench_engine.py).

    The run stops as ``derailed`` when a wheelset leaves its contact table (flange
    climbed, ``|y|`` beyond the table) and reports ``failed`` when the integrator fails; a Y/Q above
    ``y_over_q_limit`` (Nadal) is reported in the message but does not stop the run.
    """
    if not (t_end > 0):
        raise ValueError(f"t_end must be positive (s), got {t_end}")
    if solver not in SOLVERS:
        raise ValueError(f"solver must be one of {SOLVERS}, got {solver!r}")
    if not (max_step > 0):
        raise ValueError(f"max_step must be positive (s), got {max_step}")
    if speed is None:
        speed = model.speed.v0
    model.set_speed(speed, accel, 0.0, position)
    s_start = model.position
    x0, ss = start_run(model, model.state_vector() if state is None else state)
    ti = ss.timeIntegration
    ti.startTime = 0.0
    ti.endTime = float(t_end)
    ti.numberOfSteps = max(1, int(np.ceil(t_end / max_step)))
    ti.relativeTolerance = rtol
    ti.absoluteTolerance = atol
    ti.automaticStepSize = True
    ti.minimumStepSize = 1e-10
    ss.solution.sensors.writePeriod = output_step
    if solver == "dopri5":
        # the accelerations at the end of each step are not used (sensors record q and q_t): one
        # right-hand side less per step, same trajectory
        ti.explicit.computeEndOfStepAccelerations = False
        kind = exu.DynamicSolverType.DOPRI5
    else:
        kind = implicit_settings(ti, rtol, atol, modified_newton=True)
    status, message = solve_watched(model, ss, kind, f"integrated {t_end:g} s",
                                    f"Exudyn's {solver} solver did not complete (step size or Newton failure)")
    t, q, v = _sensor_history(model, x0)
    traj = Trajectory(t, q, v, model.coordinate_names, status, message,
                      np.concatenate([q[-1], v[-1]]), np.array([model.speed(tt) for tt in t]),
                      position=np.array([model.speed.distance(tt) for tt in t]))
    traj.contact = contact_history(model, traj)
    model.speed.s0 = float(traj.position[-1])  # a later run continues along the route
    if y_over_q_limit is not None:
        worst = max((float(np.max(c["y_over_q_left"].max(initial=0), c["y_over_q_right"].max(initial=0)))
                     for c in traj.contact.values()), default=0.0)
        if worst > y_over_q_limit:
            traj.message += f"; Y/Q reached {worst:.2f} > {y_over_q_limit:.2f}"
    traj.run = {"t_end_s": t_end, "speed_m_s": speed, "accel_m_s2": accel, "position_m": s_start,
                "route": repr(model.route) if model.route is not None else "straight", "rtol": rtol, "atol": atol,
                "max_step_s": max_step, "railmbs": __version__,
                "solver": "Exudyn DOPRI5" if solver == "dopri5" else "Exudyn generalized-alpha, fixed step",
                "exudyn": exu.config.Version()}
    return traj


def implicit_settings(ti, rtol: float, atol: float, modified_newton: bool):
    """Generalized-alpha with a fixed step (spectral radius IMPLICIT_SPECTRAL_RADIUS) and Newton
    tolerances ``rtol``/``atol`` on Exudyn's time-integration settings ``ti``; returns the solver type."""
    ti.automaticStepSize = False
    ti.generalizedAlpha.spectralRadius = IMPLICIT_SPECTRAL_RADIUS
    ti.newton.relativeTolerance = rtol
    ti.newton.absoluteTolerance = atol
    ti.newton.useModifiedNewton = modified_newton
    return exu.DynamicSolverType.GeneralizedAlpha


def start_run(model: Model, state) -> tuple[np.ndarray, exu.SimulationSettings]:
    """The checked start state (length 2 n, SI) set into Exudyn, the contact tables' out-of-range flags
    cleared, and fresh quiet simulation settings."""
    x0 = np.asarray(state, float)
    n = model.n_coordinates
    if x0.shape != (2 * n,):
        raise ValueError(f"state must have {2 * n} entries (coordinates and velocities), got {x0.shape}")
    for el in model.elements.values():
        el.out_of_table = False
    _set_state(model, x0)
    return x0, _settings(model)


def solve_watched(model: Model, ss, kind, done: str, failed: str) -> tuple[str, str]:
    """Exudyn's SolveDynamic with solver ``kind`` on the prepared settings ``ss``, watched: a wheelset
    leaving its contact table (``|y|`` beyond the table: flange climbed) stops the run as ``derailed``;
    a solver failure is ``failed`` (message ``failed``), never an exception. Exudyn's console output
    is off during the run (it prints a performance warning on every run whose user functions
    allocate memory, which all Python user functions do). Returns (status, message)."""
    limits = [(model.index(f"{name}.y"), el.y_range, el) for name, el in model.elements.items() if el.y_range]
    derailed = []

    def prestep(mbs, t):
        q = mbs.systemData.GetODE2Coordinates()
        for i, (lo, hi), el in limits:
            if not lo <= el.relative_y(t, q[i], q[el.track_index] if el.track_dofs else 0.0) <= hi:
                derailed.append(t)
                return False
        return True

    model.mbs.SetPreStepUserFunction(prestep)
    status, message = "completed", done
    print_to_console, exu.config.printToConsole = exu.config.printToConsole, False
    try:
        ok = exu.SolveDynamic(model.mbs, ss, solverType=kind, updateInitialValues=False)
        if not ok and not derailed:
            status, message = "failed", failed
    except Exception as exc:  # noqa: BLE001 - report, never crash
        status, message = "failed", f"solver failed: {exc}"
    finally:
        exu.config.printToConsole = print_to_console
        model.mbs.SetPreStepUserFunction(0)
    if derailed:
        status = "derailed"
        message = f"a wheelset left its contact table (flange climb / |y| beyond the table) at t = {derailed[0]:.4f} s"
    return status, message


def _sensor_history(model: Model, x0: np.ndarray):
    """Stored coordinates and velocities of all nodes (sensors added at assembly), led by the start
    state ``x0`` at t = 0 when the sensors did not record it."""
    n = model.n_coordinates
    sens = model.info["sensors"]
    cols_q, cols_v, t = [], [], None
    for k in range(0, len(sens), 2):
        dq = np.asarray(model.mbs.GetSensorStoredData(sens[k]))
        dv = np.asarray(model.mbs.GetSensorStoredData(sens[k + 1]))
        if dq.ndim != 2 or dq.shape[0] == 0:
            t, cols_q, cols_v = np.zeros(0), [np.zeros((0, n))], [np.zeros((0, n))]
            break
        t = dq[:, 0]
        cols_q.append(dq[:, 1:])
        cols_v.append(dv[:, 1:])
    q, v = np.hstack(cols_q), np.hstack(cols_v)
    if t.size == 0 or t[0] > 0:
        t, q, v = np.concatenate([[0.0], t]), np.vstack([x0[:n], q]), np.vstack([x0[n:], v])
    return t, q, v


def contact_history(model: Model, traj: Trajectory) -> dict:
    """Wheel-rail quantities of every wheelset along a trajectory (evaluated at the output times; see
    :meth:`~railmbs.engine.wheelrail.WheelRailElement.history`)."""
    return {name: el.history(traj.t, traj.q, traj.v, model.index(f"{name}.x")) for name, el in model.elements.items()}
